// The pass driver. Mirrors reference/extract.cpp: PASS 1 (vertices) and
// PASS 2 (triangles) become CLASSIFY (what each point owns), SCAN (where it
// writes) and GENERATE (the writing), so every vertex and triangle lands at
// the index the reference gives it. RANGES, SELECT and COMPACT come first
// and keep the other passes to the spans (of 8 points) that can hold
// surface; spans stay in grid order, so the order of the output does not
// change.
//
// Slabs: points are taken in runs of whole z-planes, [own_begin, own_end).
// A triangle refers to vertices owned by points one plane away, so each slab
// classifies and scans its extended planes, one more on each side; their
// offsets are global because the slab starts from the counts before its
// first extended plane, which the previous slab measured.
//
// run() reads as its stages, a function each: PLAN a slab, SEARCH it for
// active spans, COUNT what their points own, then GENERATE and READ its
// mesh part by part; a slab attempt returns an outcome (SlabOutcome) that
// the slab loop acts on. The passes bind their buffers from bindings_ and
// are timed by name (PassTimer).
#include "extractor.hpp"

#include "label_cuts.hpp"

#include "vulkan.hpp"

#include <core/denormal.hpp>
#include <core/host_pages.hpp>
#include <core/sizes.hpp>

#include <config.h>
#include <vkiso/spirv.hpp>
#include <vkiso/mc33_cuts.hpp>
#include <vkiso/tables.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <iterator>
#include <span>
#include <string>
#include <vector>

namespace vkiso::gpu {

namespace {

// Vulkan lets every device's texel buffers hold 65,536 elements.
constexpr std::size_t kMostTableWords = 65536;
static_assert(sizeof(PointPass) == 128 && offsetof(PointPass, nx) == 48 && offsetof(PointPass, index_capacity) == 108 &&
                  offsetof(PointPass, near_rows) == 116 && offsetof(PointPass, label_faces) == 124 &&
                  sizeof(PointPass) <= 128,  // (128: what Vulkan promises)
              "PointPass must match the GLSL std430 push-constant layout");
static_assert(sizeof(Work) == 124, "Work must match the GLSL std430 layout");

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

constexpr VkBufferUsageFlags kStorage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT;
// Samples, and their ranges and neighbourhoods, are read as storage buffers
// or as uniform texel buffers (config.h).
constexpr VkBufferUsageFlags kTexels = VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT;
constexpr VkBufferUsageFlags kSamples = kStorage | kTexels;
constexpr VkBufferUsageFlags kTransfers = VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT;
constexpr VkPipelineStageFlags kCompute = VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, kTransfer = VK_PIPELINE_STAGE_TRANSFER_BIT,
                               kHost = VK_PIPELINE_STAGE_HOST_BIT, kIndirect = VK_PIPELINE_STAGE_DRAW_INDIRECT_BIT;
constexpr VkAccessFlags kShaderRW = VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT;

// The per-method shaders by Method: cmake/embed_shaders.cmake compiles
// classify_<method> and generate_<method> for each name in methods.txt.
#define VKISO_CLASSIFY(m) spirv::classify_##m,
#define VKISO_GENERATE(m) spirv::generate_##m,
constexpr std::array<std::span<const std::uint32_t>, kMethodCount> kClassify = {VKISO_METHODS(VKISO_CLASSIFY)};
constexpr std::array<std::span<const std::uint32_t>, kMethodCount> kGenerate = {VKISO_METHODS(VKISO_GENERATE)};
#undef VKISO_CLASSIFY
#undef VKISO_GENERATE

// At the start of a submission: everything earlier on the queue (the last
// slab's shaders and copies) is done and its writes are visible before this
// one's copies, shaders and indirect dispatches touch the same buffers.
// Queue submission order alone orders nothing.
void submission_barrier(VkCommandBuffer cmd) {
    barrier(cmd, kCompute | kTransfer, VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_WRITE_BIT,
            kCompute | kTransfer | kIndirect,
            kShaderRW | VK_ACCESS_TRANSFER_READ_BIT | VK_ACCESS_TRANSFER_WRITE_BIT | VK_ACCESS_INDIRECT_COMMAND_READ_BIT);
}

// Before the host reads what `stage` wrote: a fence makes the work complete,
// not its writes visible to the host.
void host_read_barrier(VkCommandBuffer cmd, VkPipelineStageFlags stage, VkAccessFlags access) {
    barrier(cmd, stage, access, kHost, VK_ACCESS_HOST_READ_BIT);
}

void transfer_to_compute_barrier(VkCommandBuffer cmd) {
    barrier(cmd, kTransfer, VK_ACCESS_TRANSFER_WRITE_BIT, kCompute | kIndirect,
            kShaderRW | VK_ACCESS_INDIRECT_COMMAND_READ_BIT);
}

// vkiso::SampleType as the shaders number it (config.h).
int device_type(SampleType t) {
    static_assert(int(SampleType::u8) == VKISO_SAMPLE_U8 && int(SampleType::i8) == VKISO_SAMPLE_I8 &&
                  int(SampleType::u16) == VKISO_SAMPLE_U16 && int(SampleType::i16) == VKISO_SAMPLE_I16 &&
                  int(SampleType::f32) == VKISO_SAMPLE_F32);
    return int(t);
}

// Where the plane counts sit in the readback buffer: after the number of
// active spans, 16-byte aligned.
constexpr VkDeviceSize kTotalsAt = 16;

std::uint64_t groups_of(std::uint64_t n, std::uint64_t per_group) { return (n + per_group - 1) / per_group; }

// Segments of a slab's extended planes (bindings.glsl extended_segments).
std::uint64_t extended_segments(const PointPass& pc) { return std::uint64_t(pc.ext_end - pc.ext_begin) * pc.ny * pc.segments; }
// Bricks of a plane of `segments_per_plane` segments (bindings.glsl bricks_per_plane).
std::uint64_t bricks_per_plane(std::uint64_t segments_per_plane) { return groups_of(segments_per_plane, VKISO_BRICK); }
// Bricks of a slab's extended planes (select.glsl extended_bricks).
std::uint64_t extended_bricks(const PointPass& pc) {
    return std::uint64_t(pc.ext_end - pc.ext_begin) * bricks_per_plane(std::uint64_t(pc.ny) * pc.segments);
}
// RANGES's element a segment row: its range and its spans' steps (span_steps.glsl).
constexpr std::uint64_t kRangeBytes = 16;
// The neighbourhood buffer's elements for `planes` sample planes: a range
// per segment, then one per brick (bricks.comp).
std::uint64_t neighbourhood_ranges(std::uint64_t planes, std::uint64_t segments_per_plane) {
    return planes * (segments_per_plane + bricks_per_plane(segments_per_plane));
}

std::uint64_t sample_bytes(int type) { return sample_size(SampleType(type)); }
// A texel of samples of `type`: their bits, zero-extended (lattice.glsl
// sample_value restores the sign).
VkFormat texel_format(int type) {
    const std::uint64_t bytes = sample_bytes(type);
    return bytes == 1 ? VK_FORMAT_R8_UINT : bytes == 2 ? VK_FORMAT_R16_UINT : VK_FORMAT_R32_UINT;
}
bool reads_uniform_texels(VkPhysicalDevice device, VkFormat format) {
    VkFormatProperties props{};
    vkGetPhysicalDeviceFormatProperties(device, format, &props);
    return (props.bufferFeatures & VK_FORMAT_FEATURE_UNIFORM_TEXEL_BUFFER_BIT) != 0;
}
// Sample buffers hold whole 16-byte blocks (the shaders read 32-bit words,
// and RANGES blocks).
std::uint64_t block_bytes(std::uint64_t bytes) { return (bytes + VKISO_SAMPLE_BLOCK_BYTES - 1) / VKISO_SAMPLE_BLOCK_BYTES * VKISO_SAMPLE_BLOCK_BYTES; }

// SELECT's margin around the iso-value (select.comp): a CCL centre, the
// rounded mean of up to 8 samples, passes their extremes by at most 8 ulps
// of the larger magnitude, and a centre that rounds into the denormals is
// flushed to a zero. 2^-16 relative plus 2^-100 absolute covers both with
// room to spare; it only costs work on spans that stay empty.
std::pair<float, float> select_margin(float iso) {
    const double m = std::abs(double(iso)) * 0x1p-16 + 0x1p-100;
    return {std::nextafter(float(double(iso) - m), -INFINITY), std::nextafter(float(double(iso) + m), INFINITY)};
}

// Texel reads where the device is the host's CPU: llvmpipe gathers a texel
// fetch's lanes as one vector but loads a storage buffer lane by lane. A
// GPU's storage loads are its native vector loads, and no one has measured
// texel fetches beating them there, so GPUs keep those. EngineOptions
// (VKISO_TEXEL_READS=1 or 0) picks either way (scripts/gpu-check.sh times both).
bool default_texel_reads(const Context& context, const EngineOptions& options) {
    return options.texel_reads.value_or(context.info().type == DeviceType::cpu);
}

// The workgroup width of CLASSIFY and GENERATE (classify.comp). A GPU
// takes a batch's points at once. On a CPU device one subgroup takes
// them in turns: llvmpipe runs a subgroup as one SIMD vector, so GENERATE
// runs as many vectors as a batch's writing points fill, not eight
// whatever they are. EngineOptions (VKISO_POINT_LANES=N) picks N (a power
// of two from 2, as CLASSIFY keeps a bit per turn in 32, up to
// VKISO_SEGMENT), as the tests do to run a GPU's workgroups on lavapipe.
std::uint32_t point_lanes(const Context& context, const EngineOptions& options) {
    if (const std::uint32_t n = options.point_lanes) {
        if (n < 2 || n > VKISO_SEGMENT || (n & (n - 1)) != 0)
            throw Error("point lanes " + std::to_string(n) + ": expected a power of two from 2 to " + std::to_string(VKISO_SEGMENT));
        return n;
    }
    const std::uint32_t s = context.info().subgroup_size;
    if (context.info().type == DeviceType::cpu && s > 1 && s < VKISO_SEGMENT && VKISO_SEGMENT % s == 0) return s;
    return VKISO_SEGMENT;
}

}  // namespace

Engine::Engine(Context& context, const EngineOptions& options)
    : Engine(context, PipelineCache::default_path(context), options) {}

Engine::Engine(Context& context, const std::filesystem::path& pipeline_cache, const EngineOptions& options)
    : context_(context),
      cache_(std::make_unique<PipelineCache>(context, pipeline_cache)),
      texel_samples_(default_texel_reads(context, options)),
      point_lanes_(point_lanes(context, options)),
      scan_(context, *cache_, 2, texel_samples_),
      timer_(context) {
    for (std::size_t m = 0; m < kMethodCount; ++m) {
        classify_pass_[m] = &passes_.add(kClassify[m], point_lanes_);
        generate_pass_[m] = &passes_.add(kGenerate[m], point_lanes_);
    }
    // Built now: every extraction runs them, whatever its method and type.
    neighbourhood_pass_.pipeline({VKISO_SAMPLE_F32, texel_samples_});  // as every volume's slabs read them where they fit
    bricks_pass_.pipeline({VKISO_SAMPLE_F32, texel_samples_});
    select_pass_.pipeline({VKISO_SAMPLE_F32, texel_samples_});
    compact_pass_.pipeline();
    totals_pass_.pipeline();

    const VkPhysicalDevice pd = context_.physical_device();
    // The tables' format and the views' that the passes bind whatever they
    // read (unread_texels_ below): formats Vulkan requires of every device's
    // uniform texel buffers. R8 and R16 samples are read as texels where the
    // device offers them too.
    for (const VkFormat f : {VK_FORMAT_R32_SINT, VK_FORMAT_R32_UINT, VK_FORMAT_R32G32_UINT, VK_FORMAT_R32G32B32A32_UINT})
        if (!reads_uniform_texels(pd, f))
            throw Error("'" + context_.info().name + "' cannot read uniform texel buffers of format " + std::to_string(int(f)) +
                        ", which Vulkan requires of every device");
    for (int type = 0; type < VKISO_SAMPLE_TYPES; ++type) texel_types_[std::size_t(type)] = reads_uniform_texels(pd, texel_format(type));
    // The case tables, mc33's cuts, then the label cuts (vkiso/mc33_cuts.glsl).
    std::vector<std::int32_t> words(tables::kGpuTables.begin(), tables::kGpuTables.end());
    words.insert(words.end(), tables::kMc33Cuts.begin(), tables::kMc33Cuts.end());
    const std::vector<std::int32_t> cuts = label_cuts();
    words.insert(words.end(), cuts.begin(), cuts.end());
    if (words.size() > kMostTableWords) throw Error("internal: the tables exceed the least maxTexelBufferElements");
    const VkDeviceSize table_bytes = words.size() * sizeof(std::int32_t);
    tables_ = Buffer(context_, table_bytes, VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT | kTransfers);
    context_.submit_and_wait([&](VkCommandBuffer cmd) { record_upload(cmd, tables_, words.data(), table_bytes); });
    upload_.release();
    tables_view_ = make_view(context_.device(), tables_.handle(), VK_FORMAT_R32_SINT, table_bytes);
    bindings_.set(VKISO_BINDING_TABLES, tables_view_.get());
    // What the texel bindings hold while the passes read their storage
    // buffers: a shader that reads a buffer either way (a specialization
    // constant picks) uses both bindings, and a descriptor a pipeline uses
    // must be valid even where it is never read.
    unread_texels_.samples = make_view(context_.device(), tables_.handle(), VK_FORMAT_R32_UINT, sizeof tables::kGpuTables);
    unread_texels_.blocks = make_view(context_.device(), tables_.handle(), VK_FORMAT_R32G32B32A32_UINT, VKISO_SAMPLE_BLOCK_BYTES);
    unread_texels_.ranges = make_view(context_.device(), tables_.handle(), VK_FORMAT_R32G32B32A32_UINT, kRangeBytes);
    unread_texels_.neighbourhood = make_view(context_.device(), tables_.handle(), VK_FORMAT_R32G32_UINT, sizeof(vec2));
    unread_point_texels_.point_words = make_view(context_.device(), tables_.handle(), VK_FORMAT_R32G32_UINT, sizeof(uvec2));
    unread_point_texels_.batch_prefix = make_view(context_.device(), tables_.handle(), VK_FORMAT_R32G32_UINT, sizeof(uvec2));
    unread_point_texels_.list = make_view(context_.device(), tables_.handle(), VK_FORMAT_R32G32B32A32_UINT, sizeof(ActiveSpan));
    unread_point_texels_.segment_rank = make_view(context_.device(), tables_.handle(), VK_FORMAT_R32G32_UINT, sizeof(uvec2));
    unread_point_texels_.surface = make_view(context_.device(), tables_.handle(), VK_FORMAT_R32_UINT, sizeof(std::uint32_t));
    indirect_ = Buffer(context_, 5 * sizeof(std::uint32_t), kStorage | kTransfers | VK_BUFFER_USAGE_INDIRECT_BUFFER_BIT);
    status_ = Buffer(context_, sizeof(DrawStatus), kStorage | kTransfers);
    work_ = Buffer(context_, sizeof(Work), kStorage | kTransfers | VK_BUFFER_USAGE_INDIRECT_BUFFER_BIT);
    segment_work_ = Buffer(context_, sizeof(Work), kStorage | kTransfers | VK_BUFFER_USAGE_INDIRECT_BUFFER_BIT);
}

// Nothing may be destroyed while the device still runs this extractor's
// work (an exception can leave a submission in flight).
Engine::~Engine() {
    if (context_.device()) vkDeviceWaitIdle(context_.device());
}

void Engine::prepare(Method method, SampleType type) {
    // The texel reads, which every slab of a volume of this type takes
    // where its samples fit maxTexelBufferElements.
    const SampleRead read{device_type(type), reads_texels(type)};
    ranges_pass_.pipeline(read);
    classify_pass_[std::size_t(method)]->pipeline(read);
    generate_pass_[std::size_t(method)]->pipeline(read);
}

SlabTexels Engine::slab_texels(const Buffer& samples, int type, std::uint64_t bytes, const Buffer& ranges,
                               const Buffer& neighbourhood, std::uint64_t segments, std::uint64_t neighbourhoods) const {
    const std::uint64_t texel = sample_bytes(type), blocks = block_bytes(bytes);
    // The shaders index texels with ints. (A slab has fewer segments than samples.)
    const std::uint64_t most = texel_elements(context_);
    if (!reads_texels(SampleType(type)) || bytes == 0 || blocks > samples.size() || bytes / texel > most ||
        segments * kRangeBytes > ranges.size() || neighbourhoods * sizeof(vec2) > neighbourhood.size() || neighbourhoods > most)
        return {};
    const VkDevice device = context_.device();
    return {make_view(device, samples.handle(), texel_format(type), bytes / texel * texel),
            make_view(device, samples.handle(), VK_FORMAT_R32G32B32A32_UINT, blocks),
            make_view(device, ranges.handle(), VK_FORMAT_R32G32B32A32_UINT, segments * kRangeBytes),
            make_view(device, neighbourhood.handle(), VK_FORMAT_R32G32_UINT, neighbourhoods * sizeof(vec2))};
}

std::size_t Engine::pipelines_built() const { return passes_.pipelines_built() + scan_.pipelines_built(); }

bool Engine::reads_point_texels(const SlabTexels& texels, std::uint64_t ext_segments) const {
    return texels && ext_segments * VKISO_SEGMENT + 1 <= texel_elements(context_);
}

// The largest buffer one descriptor may cover on this device. (Capped at
// 2 GiB even where the device allows more, e.g. 4 GiB on NVIDIA: shader
// indices into a binding are 32-bit and count words, bytes stay in range.)
std::size_t Engine::binding_limit() const {
    const auto& info = context_.info();
    std::uint64_t limit = info.max_storage_buffer_range;
    if (info.max_memory_allocation_size) limit = std::min(limit, info.max_memory_allocation_size);
    if (binding_cap_) limit = std::min<std::uint64_t>(limit, binding_cap_);
    return std::size_t(std::min<std::uint64_t>(limit, std::uint64_t(1) << 31));
}

SlabLimits Engine::slab_limits() const {
    return {binding_limit(), context_.limits().maxComputeWorkGroupCount[1], max_slab_points_};
}

void Engine::ensure(Buffer& buffer, VkDeviceSize bytes, VkBufferUsageFlags usage, MemoryUse use, FirstTouch touch) {
    if (buffer.handle() && buffer.size() >= bytes) return;
    buffer = {};  // free first: the old contents are not needed
    const VkBufferUsageFlags flags = use == MemoryUse::working ? kStorage | kTransfers | usage
                                     : use == MemoryUse::upload ? VkBufferUsageFlags(VK_BUFFER_USAGE_TRANSFER_SRC_BIT)
                                                                : VkBufferUsageFlags(VK_BUFFER_USAGE_TRANSFER_DST_BIT);
    // Half again as much, so slowly growing outputs do not reallocate each
    // slab; where that much does not fit, exactly what is needed.
    const VkDeviceSize roomy = std::min<VkDeviceSize>(bytes + bytes / 2, binding_limit());
    if (roomy > bytes) try {
            buffer = Buffer(context_, roomy, flags, use, touch);
            return;
        } catch (const OutOfDeviceMemory&) {
        }
    buffer = Buffer(context_, bytes, flags, use, touch);
}

void Engine::release_slab_buffers() {
    samples_ = {};
    ranges_ = {};
    neighbourhood_ = {};
    active_ = {};
    segment_rank_ = {};
    list_ = {};
    point_words_ = {};
    batch_prefix_ = {};
    surface_ = {};
    totals_ = {};
    vertices_ = {};
    indices_ = {};
    upload_.release();
    readback_ = {};
    scan_.release_buffers();
}

void Engine::record_upload(VkCommandBuffer cmd, const Buffer& dst, const void* src, VkDeviceSize bytes) {
    if (bytes == 0) return;
    if (dst.data()) {  // host-visible working memory: the submission makes the write visible
        std::memcpy(dst.data(), src, bytes);
        return;
    }
    // Submitted ahead of cmd, piece by piece through two staging buffers;
    // the barrier in cmd orders those transfers before its passes.
    upload_.copy(dst, src, bytes);
    transfer_to_compute_barrier(cmd);
}

void Engine::bind_points(const Buffer& samples, const SlabTexels& texels, const Buffer& ranges, const Buffer& neighbourhood,
                         const DrawTarget* out) {
    Bindings& b = bindings_;
    b.set(VKISO_BINDING_SAMPLES, samples);
    b.set(VKISO_BINDING_RANGES, ranges);
    b.set(VKISO_BINDING_NEIGHBOURHOOD, neighbourhood);
    b.set(VKISO_BINDING_POINT_WORDS, point_words_);
    b.set(VKISO_BINDING_BATCH_PREFIX, batch_prefix_);
    b.set(VKISO_BINDING_ACTIVE, active_);
    b.set(VKISO_BINDING_SEGMENT_RANK, segment_rank_);
    b.set(VKISO_BINDING_LIST, list_);
    b.set(VKISO_BINDING_WORK, work_);
    b.set(VKISO_BINDING_TOTALS, totals_);
    b.set(VKISO_BINDING_SURFACE, surface_);
    if (out) {  // the caller's buffers take the outputs' places
        b.set(VKISO_BINDING_VERTICES, {out->vertices.buffer, out->vertices.offset, out->vertices.size});
        b.set(VKISO_BINDING_INDICES, {out->indices.buffer, out->indices.offset, out->indices.size});
        b.set(VKISO_BINDING_INDIRECT, {out->draw.buffer, out->draw.offset, out->draw.size});
        b.set(VKISO_BINDING_STATUS, {out->status.buffer, out->status.offset, out->status.size});
    } else {
        b.set(VKISO_BINDING_VERTICES, vertices_);
        b.set(VKISO_BINDING_INDICES, indices_);
        b.set(VKISO_BINDING_INDIRECT, indirect_);
        b.set(VKISO_BINDING_STATUS, status_);
    }
    const SlabTexels& bound = texels ? texels : unread_texels_;
    b.set(VKISO_BINDING_SAMPLE_TEXELS, bound.samples.get());
    b.set(VKISO_BINDING_SAMPLE_BLOCKS, bound.blocks.get());
    b.set(VKISO_BINDING_RANGE_TEXELS, bound.ranges.get());
    b.set(VKISO_BINDING_NEIGHBOURHOOD_TEXELS, bound.neighbourhood.get());
    // The per-point buffers as texels wherever the samples are: the passes
    // read them so where the slab's points fit (reads_point_texels), and
    // never past what fits.
    point_texels_ = {};
    const bool points_bound = point_words_.handle() && batch_prefix_.handle() && list_.handle() && segment_rank_.handle() &&
                              surface_.handle();
    if (texels && points_bound) {
        const VkDevice device = context_.device();
        const VkDeviceSize most = texel_elements(context_);
        const auto view = [&](const Buffer& b, VkFormat format, VkDeviceSize texel) {
            return make_view(device, b.handle(), format, std::min(b.size() / texel, most) * texel);
        };
        point_texels_.point_words = view(point_words_, VK_FORMAT_R32G32_UINT, sizeof(uvec2));
        point_texels_.batch_prefix = view(batch_prefix_, VK_FORMAT_R32G32_UINT, sizeof(uvec2));
        point_texels_.list = view(list_, VK_FORMAT_R32G32B32A32_UINT, sizeof(ActiveSpan));
        point_texels_.segment_rank = view(segment_rank_, VK_FORMAT_R32G32_UINT, sizeof(uvec2));
        point_texels_.surface = view(surface_, VK_FORMAT_R32_UINT, sizeof(std::uint32_t));
    }
    const PointTexels& points = point_texels_.point_words ? point_texels_ : unread_point_texels_;
    b.set(VKISO_BINDING_POINT_WORDS_TEXELS, points.point_words.get());
    b.set(VKISO_BINDING_BATCH_PREFIX_TEXELS, points.batch_prefix.get());
    b.set(VKISO_BINDING_LIST_TEXELS, points.list.get());
    b.set(VKISO_BINDING_SEGMENT_RANK_TEXELS, points.segment_rank.get());
    b.set(VKISO_BINDING_SURFACE_TEXELS, points.surface.get());
}

void Engine::record_ranges(VkCommandBuffer cmd, const PointPass& pc, SampleRead read) {
    const std::uint64_t segments = std::uint64_t(pc.sample_end - pc.sample_begin) * pc.ny * pc.segments;
    const Groups groups = Groups::direct((segments + VKISO_POINT_GROUP - 1) / VKISO_POINT_GROUP);
    ranges_pass_.record(cmd, bindings_, &pc, groups, read);
    compute_barrier(cmd);
    neighbourhood_pass_.record(cmd, bindings_, &pc, groups, {VKISO_SAMPLE_F32, read.texels});  // (reads no samples)
    compute_barrier(cmd);
    const std::uint64_t bricks = std::uint64_t(pc.sample_end - pc.sample_begin) * bricks_per_plane(std::uint64_t(pc.ny) * pc.segments);
    bricks_pass_.record(cmd, bindings_, &pc, Groups::direct(groups_of(bricks, VKISO_POINT_GROUP)), {VKISO_SAMPLE_F32, read.texels});
    compute_barrier(cmd);
}

Mesh Engine::extract(const VolumeView& volume, float iso, Method method, PassReport* report,
                     std::vector<PlaneOffset>* planes, std::uint64_t mesh_limit) {
    volume.validate();
    const Source source{device_type(volume.type), static_cast<const unsigned char*>(volume.data), nullptr};
    return run(source, {volume.nx, volume.ny, volume.nz, volume.spacing, volume.origin, volume.first_plane}, iso, method, report, planes,
               nullptr, mesh_limit);
}

Mesh Engine::extract(const ResidentVolume& volume, float iso, Method method, PassReport* report,
                     std::vector<PlaneOffset>* planes) {
    const ResidentData& data = resident_data(volume);
    const Source source{data.sample_type, nullptr, &data};
    return run(source, {volume.nx, volume.ny, volume.nz, volume.spacing, volume.origin, volume.first_plane}, iso, method, report, planes);
}

Mesh Engine::extract_label(const VolumeView& volume, const LabelCut& cut, PassReport* report) {
    volume.validate();
    const Source source{device_type(volume.type), static_cast<const unsigned char*>(volume.data), nullptr};
    return run(source, {volume.nx, volume.ny, volume.nz, volume.spacing, volume.origin, volume.first_plane}, 0.5f, Method::mc, report,
               nullptr, &cut);
}

Mesh Engine::extract_label(const ResidentVolume& volume, const LabelCut& cut, PassReport* report) {
    const ResidentData& data = resident_data(volume);
    const Source source{data.sample_type, nullptr, &data};
    return run(source, {volume.nx, volume.ny, volume.nz, volume.spacing, volume.origin, volume.first_plane}, 0.5f, Method::mc, report,
               nullptr, &cut);
}

const ResidentData& Engine::resident_data(const ResidentVolume& volume) {
    if (!volume.data_ || volume.data_->chunks.empty()) throw Error("resident volume: empty (moved from, or never uploaded)");
    return *volume.data_;
}

ResidentVolume Engine::upload(const VolumeView& volume) {
    volume.validate();
    const int type = device_type(volume.type);
    const unsigned char* host = static_cast<const unsigned char*>(volume.data);
    const std::uint64_t plane = std::uint64_t(volume.nx) * volume.ny, nz = volume.nz, bytes = sample_bytes(type);
    // As many planes a chunk as one binding holds with a slab's 6 extra
    // sample planes (the samples' bound in slab_plan.cpp).
    const std::int64_t per_chunk = std::int64_t(binding_limit() / bytes / plane) - 6;
    if (per_chunk < 1)
        throw Error("volume: a z-plane of " + std::to_string(volume.nx) + "x" + std::to_string(volume.ny) +
                    " samples is too large for '" + context_.info().name + "': a slab reads 7 planes of samples");
    ResidentVolume r;
    r.nx = volume.nx, r.ny = volume.ny, r.nz = volume.nz;
    r.spacing = volume.spacing, r.origin = volume.origin;
    r.first_plane = volume.first_plane;
    r.type = volume.type;
    r.data_ = std::make_unique<ResidentData>();
    ResidentData& d = *r.data_;
    d.planes_per_chunk = std::uint64_t(per_chunk);
    d.sample_type = type;
    PointPass pc{};
    pc.nx = std::uint32_t(volume.nx);
    pc.ny = std::uint32_t(volume.ny);
    pc.nz = std::uint32_t(volume.nz);
    pc.segments = std::uint32_t(padded_row(volume.nx) / VKISO_SEGMENT);
    try {
        for (std::uint64_t k0 = 0; k0 < nz; k0 += d.planes_per_chunk) {
            const SlabPlanes sp = slab_planes(k0, std::min(nz, k0 + d.planes_per_chunk), nz);
            ResidentData::Chunk c{sp.k0, sp.k1, sp.s0, sp.s1, {}, {}, {}, {}};
            const std::uint64_t chunk_bytes = (sp.s1 - sp.s0) * plane * bytes;
            c.samples = Buffer(context_, block_bytes(chunk_bytes), kSamples | kTransfers);
            const std::uint64_t segments = (sp.s1 - sp.s0) * volume.ny * pc.segments;
            const std::uint64_t neighbourhoods = neighbourhood_ranges(sp.s1 - sp.s0, std::uint64_t(volume.ny) * pc.segments);
            c.ranges = Buffer(context_, segments * kRangeBytes, kSamples | kTransfers);
            c.neighbourhood = Buffer(context_, neighbourhoods * sizeof(vec2), kSamples | kTransfers);
            c.texels = slab_texels(c.samples, type, chunk_bytes, c.ranges, c.neighbourhood, segments, neighbourhoods);
            pc.sample_begin = std::uint32_t(sp.s0);
            pc.sample_end = std::uint32_t(sp.s1);
            bind_points(c.samples, c.texels, c.ranges, c.neighbourhood);
            context_.submit_and_wait([&](VkCommandBuffer cmd) {
                submission_barrier(cmd);
                record_upload(cmd, c.samples, host + sp.s0 * plane * bytes, chunk_bytes);
                record_ranges(cmd, pc, {type, bool(c.texels)});
            });
            d.chunks.push_back(std::move(c));
        }
    } catch (const OutOfDeviceMemory& e) {
        throw Error(std::string("volume: does not fit on the device to stay resident (") + e.what() + ")");
    }
    upload_.release();  // the staging buffers are not needed until the next upload
    return r;
}

PointPass Engine::grid_pass(const Grid& grid, float iso, Method method) {
    PointPass pc{};
    pc.origin = {grid.origin.x, grid.origin.y, grid.origin.z, 0};
    pc.spacing = {grid.spacing.x, grid.spacing.y, grid.spacing.z, 0};
    pc.nx = std::uint32_t(grid.nx);
    pc.ny = std::uint32_t(grid.ny);
    pc.nz = std::uint32_t(grid.nz);
    pc.segments = std::uint32_t(padded_row(grid.nx) / VKISO_SEGMENT);
    pc.first_plane = std::uint32_t(grid.first_plane);
    pc.iso = iso;
    std::tie(pc.iso_low, pc.iso_high) = select_margin(iso);
    pc.near_rows = 0;
    for (int n = 0; n < 4; ++n)
        pc.near_rows |= std::uint32_t(std::uint8_t(std::int8_t(tables::kMethodNearRows[std::size_t(method)][std::size_t(n)])))
                        << (8 * n);
    return pc;
}

void Engine::ensure_select_buffers(const PointPass& pc) {
    const std::uint64_t ext_segments = extended_segments(pc), ext_bricks = extended_bricks(pc);
    ensure(active_, (ext_bricks + 1) * sizeof(uvec2), kTexels);  // (the scan reads it as texels)
    // Both written for the active segments and spans only (the list has
    // room for every span: whole batches, which CLASSIFY reads).
    ensure(segment_rank_, ext_segments * sizeof(uvec2), kTexels, MemoryUse::working, FirstTouch::sparse);
    ensure(list_, ext_segments * VKISO_SEGMENT_SPANS * sizeof(ActiveSpan), kTexels, MemoryUse::working, FirstTouch::sparse);
    ensure(totals_, (pc.ext_end - pc.ext_begin + 1) * sizeof(PlaneTotals));
    scan_.prepare(0, active_, segment_work_, ext_bricks + 1);
}

void Engine::ensure_point_buffers(std::uint64_t batches, FirstTouch touch) {
    const std::uint64_t points = batches * VKISO_SEGMENT;
    ensure(point_words_, points * sizeof(uvec2), kTexels, MemoryUse::working, touch);
    ensure(surface_, points * sizeof(std::uint32_t), kTexels, MemoryUse::working, touch);
    ensure(batch_prefix_, (batches + 1) * sizeof(uvec2), kTexels, MemoryUse::working, touch);
    scan_.prepare(1, batch_prefix_, work_, batches + 1);
}

// --- The stages every extraction records (run() and record()) ----------------

// SEARCH: SELECT, the bricks' SCAN and COMPACT for the slab `pc` describes
// (RANGES, NEIGHBOURHOOD and BRICKS first where `ranges`), timed as "ranges"
// and "select". The per-point passes may follow in the same submission, or
// in the next once the host has sized their buffers by the active spans.
void Engine::record_search(VkCommandBuffer cmd, const PointPass& pc, SampleRead read, bool ranges) {
    const std::uint64_t ext_bricks = extended_bricks(pc);
    const Work segment_work = Scan::host_work(ext_bricks + 1);
    const std::uint64_t select_groups = groups_of(ext_bricks, VKISO_POINT_GROUP);
    // SELECT writes a count per brick; the element after them starts at
    // zero and ends as the number of active spans.
    vkCmdFillBuffer(cmd, active_.handle(), ext_bricks * sizeof(uvec2), sizeof(uvec2), 0);
    vkCmdUpdateBuffer(cmd, segment_work_.handle(), 0, sizeof segment_work, &segment_work);
    transfer_to_compute_barrier(cmd);
    if (ranges) timer_.time(cmd, "ranges", [&] { record_ranges(cmd, pc, read); });
    timer_.time(cmd, "select", [&] {
        select_pass_.record(cmd, bindings_, &pc, Groups::direct(select_groups), {VKISO_SAMPLE_F32, read.texels});  // (reads no samples)
        compute_barrier(cmd);
        scan_.record(cmd, 0, segment_work_);
        compact_pass_.record(cmd, bindings_, &pc, Groups::direct(select_groups));
        compute_barrier(cmd);
    });
}

// COUNT: CLASSIFY, timed as "classify", then the batches' SCAN and TOTALS,
// timed as "scan": the counts at plane boundaries and the draw command.
void Engine::record_count(VkCommandBuffer cmd, const PointPass& pc, Pass& classify, SampleRead read) {
    const std::uint64_t boundaries = pc.ext_end - pc.ext_begin + 1;
    timer_.time(cmd, "classify", [&] {
        classify.record(cmd, bindings_, &pc, Groups::from(work_, offsetof(Work, classify)), read);
        compute_barrier(cmd);
    });
    timer_.time(cmd, "scan", [&] {
        scan_.record(cmd, 1, work_);
        totals_pass_.record(cmd, bindings_, &pc, Groups::direct(groups_of(boundaries, VKISO_POINT_GROUP)));
    });
}

// GENERATE over `groups`, timed as "generate".
void Engine::record_generate(VkCommandBuffer cmd, const PointPass& pc, Pass& generate, SampleRead read, Groups groups) {
    timer_.time(cmd, "generate", [&] {
        generate.record(cmd, bindings_, &pc, groups, read);
    });
}

// --- run(): an extraction read back to the host, slab by slab ----------------

// What one extraction keeps from slab to slab.
struct Engine::Extraction {
    const Source& source;
    std::uint64_t nx, ny, nz, plane, segments_per_plane, bytes_per_sample, limit;
    Pass& classify;
    Pass& generate;
    PointPass pc;
    // As many planes a slab as the device allows (most_planes), and as keep
    // its per-point buffers within working_bytes at the density of active
    // points the slabs so far measured (active_points over extended_planes
    // of their `counted` points a plane): memory the device and, on
    // lavapipe, the host hold.
    std::uint64_t most_planes, working_bytes, counted, planes_per_slab;
    std::uint64_t active_points = 0, extended_planes = 0;
    // cum[k] = global (vertices, triangles) before plane k, for the planes
    // the slabs so far measured.
    std::vector<std::array<std::uint64_t, 2>> cum;
    Mesh mesh{};
    std::uint64_t mesh_limit = 0;  // ExtractOptions::mesh_limit: the host's mesh never grows past it
};

// One attempt at a slab: its planes, where its samples are read and how.
struct Engine::Slab {
    SlabPlanes sp{};
    const ResidentData::Chunk* chunk = nullptr;  // a resident volume's (else the host's samples)
    std::uint64_t ext_segments = 0, sample_count = 0;
    std::uint64_t boundaries = 0;       // the counts before each extended plane, and the total
    const unsigned char* host = nullptr;  // the host's samples of the slab
    Buffer imported;                      // those samples in place, where the device reads host memory
    const Buffer* samples = nullptr;
    const Buffer* ranges = nullptr;
    const Buffer* neighbourhood = nullptr;
    SlabTexels views;  // made for this slab (not a resident volume's)
    const SlabTexels* texels = nullptr;
    SampleRead read;
    // The per-point buffers sized by the active spans, which come back
    // first, rather than for every point of the slab.
    bool by_active = false;
    std::uint32_t active_spans = 0;
    std::vector<std::uint32_t> spans_before;  // active spans before each extended plane
};

// A part of GENERATE: whole own planes [k0, k1) with their share of the mesh.
struct Engine::MeshPart {
    std::uint64_t k0, k1, v_begin, t_begin, vertex_bytes, index_bytes;
    std::uint32_t spans[2];  // its active spans: the first's place in the list, and their number
};

template <class Record>
void Engine::submit(Record record) {
    context_.submit_and_wait([&](VkCommandBuffer cmd) {
        submission_barrier(cmd);
        timer_.start(cmd);
        record(cmd);
    });
    timer_.collect();
}

Engine::Extraction Engine::begin_extraction(const Source& source, const Grid& grid, float iso, Method method,
                                            const LabelCut* label) {
    const std::uint64_t plane = grid.nx * grid.ny, segments_per_plane = padded_row(grid.nx) / VKISO_SEGMENT * grid.ny;
    const std::uint64_t bytes_per_sample = sample_bytes(source.type), limit = binding_limit();
    const std::uint64_t most_planes = max_planes_per_slab(slab_limits(), grid.nx, grid.ny, method, context_.info().name,
                                                          bytes_per_sample, PointBuffers::active_points,
                                                          label ? kLabelMostTriangles : 0);
    // The budget grows with the input (a quarter of its own bytes), so a
    // large volume on a discrete GPU takes a few slabs, not hundreds: each
    // slab costs the host a round trip. Each per-point buffer (the point
    // words, 8 bytes a point, the largest) stays within one binding.
    const std::uint64_t working_bytes =
        std::min<std::uint64_t>(std::max<std::uint64_t>(kSlabWorkingBytes, grid.nz * plane * bytes_per_sample / 4),
                                limit / sizeof(uvec2) * kWorkingBytesPerPoint);
    const std::uint64_t counted = segments_per_plane * VKISO_SEGMENT;
    Extraction x{.source = source,
                 .nx = grid.nx,
                 .ny = grid.ny,
                 .nz = grid.nz,
                 .plane = plane,
                 .segments_per_plane = segments_per_plane,
                 .bytes_per_sample = bytes_per_sample,
                 .limit = limit,
                 .classify = label ? classify_labels_pass_ : *classify_pass_[std::size_t(method)],
                 .generate = label ? generate_labels_pass_ : *generate_pass_[std::size_t(method)],
                 .pc = grid_pass(grid, iso, method),
                 .most_planes = most_planes,
                 .working_bytes = working_bytes,
                 .counted = counted,
                 // The first slab as thick as a sparse surface allows: one
                 // that is denser is planned again by its own count before
                 // CLASSIFY (SlabOutcome::denser), at the cost of its SELECT;
                 // a thin first slab would cost every sparse volume a second
                 // slab's round trips and dispatches.
                 .planes_per_slab = planes_within(working_bytes, counted, 0.0, most_planes),
                 .cum = std::vector<std::array<std::uint64_t, 2>>(grid.nz + 1, {~0ull, ~0ull})};
    x.cum[0] = {0, 0};
    if (label) {
        // The indicator's iso is 0.5 (lattice.glsl); the search reads the
        // stored samples' ranges, which hold surface of the label only
        // where they reach it.
        x.pc.label = label->label;
        x.pc.label_faces = label->shared_faces ? 1u : 0u;
        std::tie(x.pc.iso_low, x.pc.iso_high) = select_margin(label->label);
    }
    x.pc.vertex_capacity = x.pc.index_capacity = UINT32_MAX;  // the host sizes the outputs to the counts
    return x;
}

// PLAN: the next slab's planes from plane k0 (a resident volume's stay
// inside one chunk), and the push constants that place it.
SlabPlanes Engine::plan_slab(Extraction& x, std::uint64_t k0) {
    const ResidentData::Chunk* chunk = x.source.resident ? &x.source.resident->chunk_of(k0) : nullptr;
    const SlabPlanes sp = slab_planes(k0, std::min(chunk ? chunk->own_end : x.nz, k0 + x.planes_per_slab), x.nz);
    if (sp.k1 <= sp.k0) throw Error("internal: slab planning made no progress at plane " + std::to_string(k0));
    if (x.cum[sp.e0][0] == ~0ull) throw Error("internal: slab starts at a plane no slab measured");
    PointPass& pc = x.pc;
    pc.sample_begin = std::uint32_t(chunk ? chunk->sample_begin : sp.s0);
    pc.sample_end = std::uint32_t(chunk ? chunk->sample_end : sp.s1);
    pc.ext_begin = std::uint32_t(sp.e0);
    pc.ext_end = std::uint32_t(sp.e1);
    pc.own_begin = std::uint32_t(sp.k0);
    pc.own_end = std::uint32_t(sp.k1);
    pc.ext_base = {std::uint32_t(x.cum[sp.e0][0]), std::uint32_t(x.cum[sp.e0][1])};
    return sp;
}

Mesh Engine::run(const Source& source, const Grid& grid, float iso_value, Method method, PassReport* report,
                 std::vector<PlaneOffset>* planes, const LabelCut* label, std::uint64_t mesh_limit) {
    validate_iso(iso_value);
    PassReport r;
    for (const char* name : kReportedPasses) r.passes.emplace_back(name, 0.0);
    r.counts = {{"slabs", 0}, {"active_points", 0}};
    timer_.attach(report ? &r : nullptr);
    struct Detach {
        PassTimer& timer;
        ~Detach() { timer.attach(nullptr); }
    } detach{timer_};
    Extraction x = begin_extraction(source, grid, flush_denormal(iso_value), method, label);  // iso as the reference's Lattice reads it
    x.mesh_limit = mesh_limit;

    for (std::uint64_t k0 = 0; k0 < x.nz;) {
        const SlabPlanes sp = plan_slab(x, k0);
        const SlabOutcome outcome = extract_slab(x, sp);
        switch (outcome.kind) {
        case SlabOutcome::done:
            add_count(r, "slabs", 1);
            add_count(r, "active_points", outcome.active_spans * VKISO_SPAN);
            x.active_points += outcome.active_spans * VKISO_SPAN;
            x.extended_planes += sp.e1 - sp.e0;
            x.planes_per_slab = planes_within(x.working_bytes, x.counted, double(x.active_points) / double(x.extended_planes),
                                              x.most_planes);
            k0 = sp.k1;
            break;
        case SlabOutcome::denser:  // the same slab again, as thin as its own count asks
            x.planes_per_slab = outcome.planes;
            break;
        case SlabOutcome::out_of_device_memory:  // free what the slab held and try thinner slabs
            release_slab_buffers();
            if (sp.k1 - sp.k0 == 1)
                throw Error("volume: not enough device memory for a slab of one z-plane (" + outcome.error + ")");
            x.planes_per_slab = x.most_planes = std::max<std::uint64_t>(1, (sp.k1 - sp.k0) / 2);
            break;
        }
    }
    if (report) *report = std::move(r);
    if (planes) {  // every plane's counts were measured by the slab that owns it
        planes->resize(x.nz + 1);
        for (std::uint64_t k = 0; k <= x.nz; ++k) (*planes)[k] = {x.cum[k][0], x.cum[k][1]};
    }
    return std::move(x.mesh);
}

// One slab, from its samples to its share of the host's mesh, or why it
// must be planned again.
Engine::SlabOutcome Engine::extract_slab(Extraction& x, const SlabPlanes& sp) {
    try {
        Slab slab;
        prepare_slab(x, sp, slab);
        search(x, slab);
        if (slab.by_active && slab.active_spans > 0) {
            if (const std::uint64_t planes = replanned(x, slab)) return {SlabOutcome::denser, planes, 0, {}};
            count(x, slab);
        }
        read_plane_counts(x, slab);
        const std::vector<MeshPart> parts = plan_parts(x, slab);
        ready_outputs(x, slab, parts);
        for (const MeshPart& part : parts) {
            if (part.vertex_bytes == 0 && part.index_bytes == 0) continue;
            generate_part(x, slab, part);
            read_part(x, part);
        }
        return {SlabOutcome::done, 0, slab.active_spans, {}};
    } catch (const OutOfDeviceMemory& e) {
        return {SlabOutcome::out_of_device_memory, 0, 0, e.what()};
    }
}

// The slab's buffers: its samples (in place where the device reads the
// host's memory, else copied into the slab buffer; a resident volume's
// chunk), their ranges, texel views where the device reads them so, and
// the search's and (where they fit every point) the per-point buffers.
void Engine::prepare_slab(Extraction& x, const SlabPlanes& sp, Slab& slab) {
    slab.sp = sp;
    slab.chunk = x.source.resident ? &x.source.resident->chunk_of(sp.k0) : nullptr;
    slab.ext_segments = (sp.e1 - sp.e0) * x.segments_per_plane;
    slab.sample_count = (sp.s1 - sp.s0) * x.plane;
    slab.boundaries = sp.e1 - sp.e0 + 1;
    const std::uint64_t sample_bytes = slab.sample_count * x.bytes_per_sample;
    if (const ResidentData::Chunk* chunk = slab.chunk) {
        x.pc.sample_offset = 0;
        slab.samples = &chunk->samples;
        slab.ranges = &chunk->ranges;
        slab.neighbourhood = &chunk->neighbourhood;
        slab.texels = &chunk->texels;
    } else {
        slab.host = x.source.host + sp.s0 * x.plane * x.bytes_per_sample;
        slab.imported = Buffer::import_host(context_, slab.host, sample_bytes, kSamples);
        // sample_offset counts whole samples: memory a sample straddles
        // is copied, never read from a truncated offset.
        if (slab.imported.handle() && (slab.imported.size() > x.limit || slab.imported.offset() % x.bytes_per_sample != 0))
            slab.imported = {};
        x.pc.sample_offset = std::uint32_t(slab.imported.offset() / x.bytes_per_sample);
        if (!slab.imported.handle()) ensure(samples_, block_bytes(sample_bytes), kSamples);
        const std::uint64_t sample_planes = sp.s1 - sp.s0;
        ensure(ranges_, sample_planes * x.segments_per_plane * kRangeBytes, kTexels);
        ensure(neighbourhood_, neighbourhood_ranges(sample_planes, x.segments_per_plane) * sizeof(vec2), kTexels);
        slab.samples = slab.imported.handle() ? &slab.imported : &samples_;
        slab.ranges = &ranges_;
        slab.neighbourhood = &neighbourhood_;
        slab.views = slab_texels(*slab.samples, x.source.type, (x.pc.sample_offset + slab.sample_count) * x.bytes_per_sample,
                                 ranges_, neighbourhood_, sample_planes * x.segments_per_plane,
                                 neighbourhood_ranges(sample_planes, x.segments_per_plane));
        slab.texels = &slab.views;
    }
    slab.read = {x.source.type, reads_point_texels(*slab.texels, slab.ext_segments)};
    // The per-point buffers for every point of the slab where that is
    // within working_bytes, CLASSIFY then following SELECT in one
    // submission; else for its active spans, whose number comes back first
    // (and, where it is none, CLASSIFY has nothing to do).
    slab.by_active = slab.ext_segments * VKISO_SEGMENT * kWorkingBytesPerPoint > x.working_bytes;
    ensure_select_buffers(x.pc);
    ensure(readback_, kTotalsAt + slab.boundaries * sizeof(PlaneTotals), 0, MemoryUse::readback);
    if (slab.by_active) {
        ensure(point_words_, sizeof(uvec2), kTexels);  // bound, not yet sized
        ensure(surface_, sizeof(std::uint32_t), kTexels);
        ensure(batch_prefix_, sizeof(uvec2), kTexels);
    } else {
        ensure_point_buffers(slab.ext_segments, FirstTouch::sparse);  // room for every span to be active (a batch a segment)
    }
    ensure(vertices_, 6 * sizeof(float), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT);  // bound, not yet written
    ensure(indices_, 3 * sizeof(std::uint32_t), VK_BUFFER_USAGE_INDEX_BUFFER_BIT);
    bind_slab(slab);
}

void Engine::bind_slab(const Slab& slab) { bind_points(*slab.samples, *slab.texels, *slab.ranges, *slab.neighbourhood); }

// COUNT's commands and the copy of the counts at plane boundaries into the
// readback buffer. (TOTALS's status word is the caller's concern in
// record(); here the capacities are unbounded.)
void Engine::record_counts(VkCommandBuffer cmd, Extraction& x, const Slab& slab) {
    // CLASSIFY and TOTALS write Work, which the copy of the number of
    // active spans may have read just before.
    barrier(cmd, kTransfer, 0, kCompute, 0);
    record_count(cmd, x.pc, x.classify, slab.read);
    barrier(cmd, kCompute, VK_ACCESS_SHADER_WRITE_BIT, kTransfer, VK_ACCESS_TRANSFER_READ_BIT);
    const VkBufferCopy region{0, kTotalsAt, slab.boundaries * sizeof(PlaneTotals)};
    vkCmdCopyBuffer(cmd, totals_.handle(), readback_.handle(), 1, &region);
    host_read_barrier(cmd, kTransfer, VK_ACCESS_TRANSFER_WRITE_BIT);
}

// SEARCH (RANGES first unless resident) and the number of active spans
// back on the host; COUNT in the same submission where the per-point
// buffers hold every point.
void Engine::search(Extraction& x, Slab& slab) {
    submit([&](VkCommandBuffer cmd) {
        if (!slab.chunk && !slab.imported.handle()) {
            const auto t0 = Clock::now();
            record_upload(cmd, samples_, slab.host, slab.sample_count * x.bytes_per_sample);
            timer_.add("upload", seconds_since(t0));
        }
        record_search(cmd, x.pc, slab.read, !slab.chunk);
        barrier(cmd, kCompute, VK_ACCESS_SHADER_WRITE_BIT, kTransfer, VK_ACCESS_TRANSFER_READ_BIT);
        const VkBufferCopy active{offsetof(Work, active_spans), 0, sizeof(std::uint32_t)};
        vkCmdCopyBuffer(cmd, work_.handle(), readback_.handle(), 1, &active);
        if (slab.by_active) {
            host_read_barrier(cmd, kTransfer, VK_ACCESS_TRANSFER_WRITE_BIT);
        } else {
            // The next transfer writes elsewhere in readback_; the barrier
            // in record_counts orders the shaders' writes.
            record_counts(cmd, x, slab);
        }
    });
    readback_.invalidate();
    std::memcpy(&slab.active_spans, readback_.data(), sizeof slab.active_spans);
}

// Where the slab's surface is denser than the slabs before planned for:
// the planes it should own, as thin as its own count asks; else 0.
// (working_bytes holds at most a binding's point words, so a slab whose
// words would pass the binding always comes out thinner, and one of a
// single plane fits: max_planes_per_slab.)
std::uint64_t Engine::replanned(const Extraction& x, const Slab& slab) const {
    const std::uint64_t points_here = VKISO_BATCHES_OF(std::uint64_t(slab.active_spans)) * VKISO_SEGMENT;
    const std::uint64_t fits =
        planes_within(x.working_bytes, x.counted, double(points_here) / double(slab.sp.e1 - slab.sp.e0), x.most_planes);
    return points_here * kWorkingBytesPerPoint > x.working_bytes && fits < slab.sp.k1 - slab.sp.k0 ? fits : 0;
}

// COUNT in a submission of its own, into per-point buffers sized by the
// active spans.
void Engine::count(Extraction& x, Slab& slab) {
    ensure_point_buffers(VKISO_BATCHES_OF(std::uint64_t(slab.active_spans)), FirstTouch::dense);
    bind_slab(slab);
    submit([&](VkCommandBuffer cmd) { record_counts(cmd, x, slab); });
    readback_.invalidate();
}

// The global counts before each extended plane (none active: nothing
// before any plane), the active spans before each, and room for the
// slab's share of the mesh.
void Engine::read_plane_counts(Extraction& x, Slab& slab) {
    const SlabPlanes& sp = slab.sp;
    const bool counted = !slab.by_active || slab.active_spans > 0;
    const std::array<std::uint64_t, 2> base = x.cum[sp.e0];
    slab.spans_before.assign(slab.boundaries, 0);
    for (std::uint64_t k = sp.e0; k <= sp.e1; ++k) {
        PlaneTotals p{};
        if (counted) std::memcpy(&p, readback_.as<unsigned char>() + kTotalsAt + (k - sp.e0) * sizeof p, sizeof p);
        x.cum[k] = {base[0] + p.vertices, base[1] + p.triangles};
        slab.spans_before[k - sp.e0] = p.spans;
    }
    const std::uint64_t v_end = x.cum[sp.k1][0], t_end = x.cum[sp.k1][1];
    if (v_end > UINT32_MAX || 3 * t_end > UINT32_MAX)
        throw Error("the mesh has more than 2^32 vertices or indices; 32-bit indices cannot hold it");
    if (x.mesh_limit && mesh_bytes(v_end, t_end) > x.mesh_limit) {
        std::vector<PlaneOffset> counted(sp.k1 + 1);  // the planes measured so far: through this slab's own
        for (std::uint64_t k = 0; k <= sp.k1; ++k) counted[k] = {x.cum[k][0], x.cum[k][1]};
        throw MeshOverLimit("the mesh of " + std::to_string(mesh_bytes(v_end, t_end)) + " bytes by plane " + std::to_string(sp.k1) +
                                " passes its limit of " + std::to_string(x.mesh_limit),
                            std::move(counted));
    }
    // The host's copy of the mesh so far must fit in memory.
    require_memory(std::size_t(mesh_bytes(v_end, t_end)), "volume", "its mesh");
}

// GENERATE's parts: whole own planes of about mesh_part_bytes of mesh, each
// copied into the host's mesh before the next is written, so the device
// holds one part, not a second whole mesh.
std::vector<Engine::MeshPart> Engine::plan_parts(const Extraction& x, const Slab& slab) const {
    const auto part_bytes = [&](std::uint64_t a, std::uint64_t b) {
        return std::array<std::uint64_t, 2>{(x.cum[b][0] - x.cum[a][0]) * 6 * sizeof(float),
                                            (x.cum[b][1] - x.cum[a][1]) * 3 * sizeof(std::uint32_t)};
    };
    const auto part_fits = [&](std::uint64_t a, std::uint64_t b) {
        const auto [vb, ib] = part_bytes(a, b);
        return vb <= x.limit && ib <= x.limit && vb + ib <= mesh_part_bytes();
    };
    std::vector<MeshPart> parts;
    const SlabPlanes& sp = slab.sp;
    for (std::uint64_t a = sp.k0; a < sp.k1;) {
        std::uint64_t b = a + 1;
        while (b < sp.k1 && part_fits(a, b + 1)) ++b;
        const auto [vb, ib] = part_bytes(a, b);
        if (vb > x.limit || ib > x.limit) throw Error("one z-plane's mesh is too large for this device's storage buffers");
        // The part's active spans, in the order of the list COMPACT wrote.
        const std::uint32_t first = slab.spans_before[a - sp.e0], spans = slab.spans_before[b - sp.e0] - first;
        parts.push_back({a, b, x.cum[a][0], x.cum[a][1], vb, ib, {first, spans}});
        a = b;
    }
    return parts;
}

// The device's room for the largest part (and the readback buffer where
// it is not mapped), and the host mesh grown to the slab's end.
void Engine::ready_outputs(Extraction& x, const Slab& slab, std::span<const MeshPart> parts) {
    std::uint64_t most_vertex_bytes = 0, most_index_bytes = 0;
    for (const MeshPart& p : parts) {
        most_vertex_bytes = std::max(most_vertex_bytes, p.vertex_bytes);
        most_index_bytes = std::max(most_index_bytes, p.index_bytes);
    }
    ensure(vertices_, most_vertex_bytes, VK_BUFFER_USAGE_VERTEX_BUFFER_BIT);
    ensure(indices_, most_index_bytes, VK_BUFFER_USAGE_INDEX_BUFFER_BIT);
    if (!(vertices_.data() && indices_.data())) ensure(readback_, most_vertex_bytes + most_index_bytes, 0, MemoryUse::readback);
    bind_slab(slab);
    // Where the mesh must grow, room for as much again per plane as the
    // planes so far had, so that it seldom grows (and holds its old and new
    // copies at once) again; room not written to stays address space on the
    // systems we know. All of the room advised as huge pages before any of
    // it is touched: a fresh page is most of what a copy into it costs
    // (core/host_pages.hpp), and a huge page a slab has begun in 4 KiB pages
    // stays so. (Advising only each slab's part left ch2's mesh, 8 slabs, on
    // 7 K small pages.)
    const std::uint64_t k1 = slab.sp.k1, nz = x.nz;
    const auto grow = [&](auto& v, std::uint64_t n) {
        if (v.capacity() < n) {
            std::remove_reference_t<decltype(v)> room;
            std::uint64_t want = k1 == nz ? n : n + n / k1 * (nz - k1) + n / 16;
            if (x.mesh_limit) want = std::max<std::uint64_t>(n, std::min<std::uint64_t>(want, x.mesh_limit / sizeof v[0]));
            room.reserve(want);
            advise_huge_pages(room.data(), room.capacity() * sizeof v[0]);
            room.assign(v.begin(), v.end());  // (into the advised room)
            v.swap(room);
        }
        v.resize(n);
    };
    grow(x.mesh.positions, x.cum[k1][0]);
    grow(x.mesh.normals, x.cum[k1][0]);
    grow(x.mesh.indices, 3 * x.cum[k1][1]);
}

// GENERATE of one part, its vertices and indices copied to the readback
// buffer where the working buffers are not mapped.
void Engine::generate_part(Extraction& x, const Slab& slab, const MeshPart& part) {
    x.pc.out_base = {std::uint32_t(part.v_begin), std::uint32_t(part.t_begin)};
    const bool mapped = vertices_.data() && indices_.data();
    const std::uint64_t batches = VKISO_BATCHES_HOLDING(std::uint64_t(part.spans[0]), std::uint64_t(part.spans[1]));
    submit([&](VkCommandBuffer cmd) {
        static_assert(offsetof(Work, generate_count) == offsetof(Work, generate_first) + sizeof(std::uint32_t));
        vkCmdUpdateBuffer(cmd, work_.handle(), offsetof(Work, generate_first), sizeof part.spans, part.spans);
        transfer_to_compute_barrier(cmd);
        record_generate(cmd, x.pc, x.generate, slab.read, Groups::direct(groups_of(batches, VKISO_GENERATE_BATCHES(point_lanes_))));
        if (mapped) {
            host_read_barrier(cmd, kCompute, VK_ACCESS_SHADER_WRITE_BIT);
            return;
        }
        barrier(cmd, kCompute, VK_ACCESS_SHADER_WRITE_BIT, kTransfer, VK_ACCESS_TRANSFER_READ_BIT);
        const VkBufferCopy v_region{0, 0, part.vertex_bytes}, i_region{0, part.vertex_bytes, part.index_bytes};
        if (part.vertex_bytes) vkCmdCopyBuffer(cmd, vertices_.handle(), readback_.handle(), 1, &v_region);
        if (part.index_bytes) vkCmdCopyBuffer(cmd, indices_.handle(), readback_.handle(), 1, &i_region);
        host_read_barrier(cmd, kTransfer, VK_ACCESS_TRANSFER_WRITE_BIT);
    });
}

// READ: a part's vertices (position and normal apart) and indices into
// the host's mesh, timed as "readback".
void Engine::read_part(Extraction& x, const MeshPart& part) {
    const auto t0 = Clock::now();
    const bool mapped = vertices_.data() && indices_.data();
    if (!mapped) readback_.invalidate();
    vertices_.invalidate();
    indices_.invalidate();
    const float* v = mapped ? vertices_.as<float>() : readback_.as<float>();
    const auto* idx = mapped ? indices_.as<std::uint8_t>() : readback_.as<std::uint8_t>() + part.vertex_bytes;
    const std::uint64_t part_vertices = part.vertex_bytes / (6 * sizeof(float));
    for (std::uint64_t i = 0; i < part_vertices; ++i) {
        std::memcpy(&x.mesh.positions[part.v_begin + i], v + 6 * i, 12);
        std::memcpy(&x.mesh.normals[part.v_begin + i], v + 6 * i + 3, 12);
    }
    if (part.index_bytes) std::memcpy(x.mesh.indices.data() + 3 * part.t_begin, idx, part.index_bytes);
    timer_.add("readback", seconds_since(t0));
}
}  // namespace vkiso::gpu

namespace vkiso::gpu {

namespace {

// Throws unless `range` can be bound as a storage buffer of at least
// `least` bytes on this device.
void check_range(const Context& context, const BufferRange& range, const char* name, VkDeviceSize least) {
    const auto& limits = context.limits();
    const std::string what = std::string("draw target: ") + name;
    if (!range.buffer) throw Error(what + " has no buffer");
    if (range.size < least) throw Error(what + " holds " + std::to_string(range.size) + " bytes; it needs at least " + std::to_string(least));
    if (range.offset % limits.minStorageBufferOffsetAlignment)
        throw Error(what + " offset " + std::to_string(range.offset) + " is not a multiple of minStorageBufferOffsetAlignment (" +
                    std::to_string(limits.minStorageBufferOffsetAlignment) + ")");
    if (range.size > limits.maxStorageBufferRange)
        throw Error(what + " size " + std::to_string(range.size) + " is beyond maxStorageBufferRange (" +
                    std::to_string(limits.maxStorageBufferRange) + ")");
}

}  // namespace

// Mirrors run() for a volume of one slab, with the caller's buffers as the
// outputs and the counts left on the device: the draw command and the status
// word that TOTALS writes stand in for the readback of the plane counts.
void Engine::record(VkCommandBuffer cmd, const ResidentVolume& volume, float iso_value, Method method, const DrawTarget& target) {
    validate_iso(iso_value);
    if (!cmd) throw Error("record: no command buffer");
    const ResidentData& data = resident_data(volume);
    check_range(context_, target.vertices, "vertices", 6 * sizeof(float));
    check_range(context_, target.indices, "indices", 3 * sizeof(std::uint32_t));
    check_range(context_, target.draw, "draw", sizeof(VkDrawIndexedIndirectCommand));
    check_range(context_, target.status, "status", sizeof(DrawStatus));
    const std::uint64_t nx = volume.nx, ny = volume.ny, nz = volume.nz;
    const std::uint64_t planes = max_planes_per_slab(slab_limits(), nx, ny, method, context_.info().name, sample_bytes(data.sample_type));
    if (data.chunks.size() != 1 || planes < nz)
        throw Error("record: a " + std::to_string(nx) + "x" + std::to_string(ny) + "x" + std::to_string(nz) + " volume needs " +
                    std::to_string(std::max<std::uint64_t>(data.chunks.size(), (nz + planes - 1) / std::max<std::uint64_t>(planes, 1))) +
                    " slabs on '" + context_.info().name + "' (one slab holds " + std::to_string(planes) +
                    " z-planes of it); record() extracts volumes of one slab, extract() any");
    const ResidentData::Chunk& chunk = data.chunks.front();
    Pass& classify = *classify_pass_[std::size_t(method)];
    Pass& generate = *generate_pass_[std::size_t(method)];

    PointPass pc = grid_pass({nx, ny, nz, volume.spacing, volume.origin, volume.first_plane}, flush_denormal(iso_value), method);
    const SlabPlanes sp = slab_planes(0, nz, nz);
    pc.sample_begin = std::uint32_t(chunk.sample_begin);
    pc.sample_end = std::uint32_t(chunk.sample_end);
    pc.ext_begin = std::uint32_t(sp.e0);
    pc.ext_end = std::uint32_t(sp.e1);
    pc.own_begin = std::uint32_t(sp.k0);
    pc.own_end = std::uint32_t(sp.k1);
    pc.vertex_capacity = std::uint32_t(std::min<VkDeviceSize>(target.vertices.size / (6 * sizeof(float)), UINT32_MAX));
    pc.index_capacity = std::uint32_t(std::min<VkDeviceSize>(target.indices.size / (3 * sizeof(std::uint32_t)), UINT32_MAX / 3) * 3);

    const std::uint64_t ext_segments = extended_segments(pc);
    ensure_select_buffers(pc);
    ensure_point_buffers(ext_segments, FirstTouch::sparse);  // as many as may be active: nothing comes back
    bind_points(chunk.samples, chunk.texels, chunk.ranges, chunk.neighbourhood, &target);
    const SampleRead read{data.sample_type, reads_point_texels(chunk.texels, ext_segments)};
    generate.pipeline(read);  // built now, not inside the caller's recording
    classify.pipeline(read);

    submission_barrier(cmd);
    record_search(cmd, pc, read, false);
    record_count(cmd, pc, classify, read);
    compute_barrier(cmd);
    record_generate(cmd, pc, generate, read, Groups::from(work_, offsetof(Work, generate)));
}

DrawStatus Engine::read_status(const BufferRange& status) {
    check_range(context_, status, "status", sizeof(DrawStatus));
    ensure(readback_, sizeof(DrawStatus), 0, MemoryUse::readback);
    context_.submit_and_wait([&](VkCommandBuffer cmd) {
        submission_barrier(cmd);
        const VkBufferCopy region{status.offset, 0, sizeof(DrawStatus)};
        vkCmdCopyBuffer(cmd, status.buffer, readback_.handle(), 1, &region);
        host_read_barrier(cmd, kTransfer, VK_ACCESS_TRANSFER_WRITE_BIT);
    });
    readback_.invalidate();
    DrawStatus s;
    std::memcpy(&s, readback_.data(), sizeof s);
    return s;
}

namespace {

template <class Options>
void smooth_with(Context& context, const PipelineCache& cache, std::unique_ptr<Smoother>& smoother, VkCommandBuffer cmd,
                 const DrawTarget& target, const Options& options, const GridFaces* faces) {
    check_range(context, target.vertices, "vertices", 6 * sizeof(float));
    check_range(context, target.indices, "indices", 3 * sizeof(std::uint32_t));
    check_range(context, target.status, "status", sizeof(DrawStatus));
    // Before its pipelines exist: a shader module that declares Float64 is
    // invalid on a device without the feature.
    Smoother::check_device(context);
    if (!smoother) smoother = std::make_unique<Smoother>(context, cache);
    smoother->record(cmd, target, options, faces);
}

}  // namespace

void Engine::smooth(VkCommandBuffer cmd, const DrawTarget& target, const TaubinOptions& options, const GridFaces* faces) {
    smooth_with(context_, *cache_, smoother_, cmd, target, options, faces);
}
void Engine::smooth(VkCommandBuffer cmd, const DrawTarget& target, const SincOptions& options, const GridFaces* faces) {
    smooth_with(context_, *cache_, smoother_, cmd, target, options, faces);
}

Mesh Engine::read_mesh(const DrawTarget& target) {
    const DrawStatus s = read_status(target.status);
    Mesh mesh;
    if (s.overflow) return mesh;
    const VkDeviceSize vertex_bytes = VkDeviceSize(s.vertices) * 6 * sizeof(float);
    const VkDeviceSize index_bytes = VkDeviceSize(s.triangles) * 3 * sizeof(std::uint32_t);
    ensure(readback_, std::max<VkDeviceSize>(vertex_bytes + index_bytes, sizeof(DrawStatus)), 0, MemoryUse::readback);
    context_.submit_and_wait([&](VkCommandBuffer cmd) {
        submission_barrier(cmd);
        if (vertex_bytes) {
            const VkBufferCopy region{target.vertices.offset, 0, vertex_bytes};
            vkCmdCopyBuffer(cmd, target.vertices.buffer, readback_.handle(), 1, &region);
        }
        if (index_bytes) {
            const VkBufferCopy region{target.indices.offset, vertex_bytes, index_bytes};
            vkCmdCopyBuffer(cmd, target.indices.buffer, readback_.handle(), 1, &region);
        }
        host_read_barrier(cmd, kTransfer, VK_ACCESS_TRANSFER_WRITE_BIT);
    });
    readback_.invalidate();
    const unsigned char* bytes = readback_.as<const unsigned char>();
    mesh.positions.resize(s.vertices);
    mesh.normals.resize(s.vertices);
    for (std::size_t v = 0; v < s.vertices; ++v) {
        std::memcpy(&mesh.positions[v], bytes + 24 * v, 12);
        std::memcpy(&mesh.normals[v], bytes + 24 * v + 12, 12);
    }
    mesh.indices.resize(std::size_t(s.triangles) * 3);
    if (index_bytes) std::memcpy(mesh.indices.data(), bytes + vertex_bytes, index_bytes);
    return mesh;
}

}  // namespace vkiso::gpu
