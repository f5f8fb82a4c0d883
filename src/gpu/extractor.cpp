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
#include "extractor.hpp"

#include "vulkan.hpp"

#include <core/denormal.hpp>
#include <core/host_pages.hpp>
#include <core/sizes.hpp>

#include <config.h>
#include <vkiso/spirv.hpp>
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

static_assert(VKISO_BINDING_SURFACE_TEXELS == VKISO_POINT_BINDINGS - 1, "bind_points() binds every binding in order");
// Vulkan lets every device's texel buffers hold 65,536 elements.
static_assert(tables::kGpuTables.size() <= 65536, "the tables must fit the least maxTexelBufferElements");
static_assert(sizeof(PointPass) == 120 && offsetof(PointPass, nx) == 48 && offsetof(PointPass, index_capacity) == 108 &&
                  offsetof(PointPass, near_rows) == 116 && sizeof(PointPass) <= 128,  // (128: what Vulkan promises)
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
      layout_(context, point_binding_types(), sizeof(PointPass), 1),
      ranges_pass_(context, *cache_, layout_, spirv::ranges),
      neighbourhood_pass_(context, *cache_, layout_, spirv::neighbourhood),
      bricks_pass_(context, *cache_, layout_, spirv::bricks),
      select_pass_(context, *cache_, layout_, spirv::select),
      compact_pass_(context, *cache_, layout_, spirv::compact, point_lanes_),
      totals_pass_(context, *cache_, layout_, spirv::totals),
      scan_(context, *cache_, 2, texel_samples_) {
    for (std::size_t m = 0; m < kMethodCount; ++m) {
        classify_pass_[m] = Pass(context, *cache_, layout_, kClassify[m], point_lanes_);
        generate_pass_[m] = Pass(context, *cache_, layout_, kGenerate[m], point_lanes_);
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
    tables_ = Buffer(context_, sizeof tables::kGpuTables, VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT | kTransfers);
    context_.submit_and_wait([&](VkCommandBuffer cmd) {
        record_upload(cmd, tables_, tables::kGpuTables.data(), sizeof tables::kGpuTables);
    });
    upload_ = {};
    tables_view_ = make_view(context_.device(), tables_.handle(), VK_FORMAT_R32_SINT, sizeof tables::kGpuTables);
    layout_.bind_texels(0, VKISO_BINDING_TABLES, tables_view_.get());
    // What the sample texel bindings hold while the passes read samples from
    // their storage buffer: a descriptor the pipeline names must be valid
    // even where it is never read.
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

    if (context_.has_timestamps()) {
        auto qci = vk_struct<VkQueryPoolCreateInfo>(VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO);
        qci.queryType = VK_QUERY_TYPE_TIMESTAMP;
        qci.queryCount = 8;
        VkQueryPool pool = VK_NULL_HANDLE;
        VKISO_VK_CHECK(vkCreateQueryPool(context_.device(), &qci, nullptr, &pool));
        timestamps_ = {context_.device(), pool};
    }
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
    classify_pass_[std::size_t(method)].pipeline(read);
    generate_pass_[std::size_t(method)].pipeline(read);
}

std::vector<VkDescriptorType> Engine::point_binding_types() {
    std::vector<VkDescriptorType> types(VKISO_POINT_BINDINGS, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER);
    constexpr int texels[] = {VKISO_BINDING_TABLES,         VKISO_BINDING_SAMPLE_TEXELS,       VKISO_BINDING_SAMPLE_BLOCKS,
                              VKISO_BINDING_RANGE_TEXELS,   VKISO_BINDING_NEIGHBOURHOOD_TEXELS, VKISO_BINDING_POINT_WORDS_TEXELS,
                              VKISO_BINDING_BATCH_PREFIX_TEXELS,  VKISO_BINDING_LIST_TEXELS,   VKISO_BINDING_SEGMENT_RANK_TEXELS,
                              VKISO_BINDING_SURFACE_TEXELS};
    static_assert(std::size(texels) == VKISO_POINT_TEXEL_BINDINGS);
    for (const int b : texels) types[std::size_t(b)] = VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER;
    return types;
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

std::size_t Engine::pipelines_built() const {
    std::size_t n = scan_.pipelines_built() + ranges_pass_.pipelines_built() + neighbourhood_pass_.pipelines_built() +
                    bricks_pass_.pipelines_built() + select_pass_.pipelines_built() + compact_pass_.pipelines_built() +
                    totals_pass_.pipelines_built();
    for (const Pass& p : classify_pass_) n += p.pipelines_built();
    for (const Pass& p : generate_pass_) n += p.pipelines_built();
    return n;
}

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
    upload_ = {};
    readback_ = {};
    scan_.release_buffers();
}

void Engine::record_upload(VkCommandBuffer cmd, const Buffer& dst, const void* src, VkDeviceSize bytes) {
    if (bytes == 0) return;
    if (dst.data()) {  // host-visible working memory: the submission makes the write visible
        std::memcpy(dst.data(), src, bytes);
        return;
    }
    ensure(upload_, bytes, 0, MemoryUse::upload);
    std::memcpy(upload_.data(), src, bytes);
    const VkBufferCopy region{0, 0, bytes};
    vkCmdCopyBuffer(cmd, upload_.handle(), dst.handle(), 1, &region);
    transfer_to_compute_barrier(cmd);
}

void Engine::bind_points(const Buffer& samples, const SlabTexels& texels, const Buffer& ranges, const Buffer& neighbourhood,
                         const DrawTarget* out) {
    // (The tables' and the samples' texel bindings are not storage buffers:
    // bind() leaves them, bind_texels() sets them.)
    const Buffer* buffers[VKISO_POINT_BINDINGS] = {&samples, &point_words_, &batch_prefix_, &vertices_, &indices_,
                                                   &indirect_, &tables_, &ranges,  &active_,   &list_,
                                                   &work_,   &totals_, &neighbourhood, &surface_, &status_, &samples, &samples,
                                                   &ranges,  &neighbourhood, &segment_rank_, &point_words_, &batch_prefix_, &list_,
                                                   &segment_rank_, &surface_};
    std::array<VkDescriptorBufferInfo, VKISO_POINT_BINDINGS> infos{};
    for (std::size_t b = 0; b < infos.size(); ++b)
        if (buffers[b]->handle()) infos[b] = {buffers[b]->handle(), 0, VK_WHOLE_SIZE};
    if (out) {  // the caller's buffers take the outputs' places
        infos[VKISO_BINDING_VERTICES] = {out->vertices.buffer, out->vertices.offset, out->vertices.size};
        infos[VKISO_BINDING_INDICES] = {out->indices.buffer, out->indices.offset, out->indices.size};
        infos[VKISO_BINDING_INDIRECT] = {out->draw.buffer, out->draw.offset, out->draw.size};
        infos[VKISO_BINDING_STATUS] = {out->status.buffer, out->status.offset, out->status.size};
    }
    layout_.bind(0, infos);
    const SlabTexels& bound = texels ? texels : unread_texels_;
    layout_.bind_texels(0, VKISO_BINDING_SAMPLE_TEXELS, bound.samples.get());
    layout_.bind_texels(0, VKISO_BINDING_SAMPLE_BLOCKS, bound.blocks.get());
    layout_.bind_texels(0, VKISO_BINDING_RANGE_TEXELS, bound.ranges.get());
    layout_.bind_texels(0, VKISO_BINDING_NEIGHBOURHOOD_TEXELS, bound.neighbourhood.get());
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
    layout_.bind_texels(0, VKISO_BINDING_POINT_WORDS_TEXELS, points.point_words.get());
    layout_.bind_texels(0, VKISO_BINDING_BATCH_PREFIX_TEXELS, points.batch_prefix.get());
    layout_.bind_texels(0, VKISO_BINDING_LIST_TEXELS, points.list.get());
    layout_.bind_texels(0, VKISO_BINDING_SEGMENT_RANK_TEXELS, points.segment_rank.get());
    layout_.bind_texels(0, VKISO_BINDING_SURFACE_TEXELS, points.surface.get());
}

void Engine::record_ranges(VkCommandBuffer cmd, const PointPass& pc, SampleRead read) {
    const std::uint64_t segments = std::uint64_t(pc.sample_end - pc.sample_begin) * pc.ny * pc.segments;
    const Groups groups = Groups::direct((segments + VKISO_POINT_GROUP - 1) / VKISO_POINT_GROUP);
    layout_.use(cmd, 0, &pc);
    ranges_pass_.record(cmd, groups, read);
    compute_barrier(cmd);
    neighbourhood_pass_.record(cmd, groups, {VKISO_SAMPLE_F32, read.texels});  // (reads no samples)
    compute_barrier(cmd);
    const std::uint64_t bricks = std::uint64_t(pc.sample_end - pc.sample_begin) * bricks_per_plane(std::uint64_t(pc.ny) * pc.segments);
    bricks_pass_.record(cmd, Groups::direct(groups_of(bricks, VKISO_POINT_GROUP)), {VKISO_SAMPLE_F32, read.texels});
    compute_barrier(cmd);
}

Mesh Engine::extract(const VolumeView& volume, float iso, Method method, PassTimes* times,
                     std::vector<PlaneOffset>* planes) {
    volume.validate();
    const Source source{device_type(volume.type), static_cast<const unsigned char*>(volume.data), nullptr};
    return run(source, {volume.nx, volume.ny, volume.nz, volume.spacing, volume.origin, volume.first_plane}, iso, method, times, planes);
}

Mesh Engine::extract(const ResidentVolume& volume, float iso, Method method, PassTimes* times,
                     std::vector<PlaneOffset>* planes) {
    const ResidentData& data = resident_data(volume);
    const Source source{data.sample_type, nullptr, &data};
    return run(source, {volume.nx, volume.ny, volume.nz, volume.spacing, volume.origin, volume.first_plane}, iso, method, times, planes);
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
    upload_ = {};  // the staging buffer is not needed until the next upload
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

void Engine::record_select(VkCommandBuffer cmd, const PointPass& pc, SampleRead read, bool ranges, VkQueryPool queries) {
    const std::uint64_t ext_bricks = extended_bricks(pc);
    const Work segment_work = Scan::host_work(ext_bricks + 1);
    const std::uint64_t select_groups = groups_of(ext_bricks, VKISO_POINT_GROUP);
    // SELECT writes a count per brick; the element after them starts at
    // zero and ends as the number of active spans.
    vkCmdFillBuffer(cmd, active_.handle(), ext_bricks * sizeof(uvec2), sizeof(uvec2), 0);
    vkCmdUpdateBuffer(cmd, segment_work_.handle(), 0, sizeof segment_work, &segment_work);
    transfer_to_compute_barrier(cmd);
    if (queries) {
        vkCmdResetQueryPool(cmd, queries, 0, 8);
        vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, queries, 0);
    }
    if (ranges) record_ranges(cmd, pc, read);
    if (queries) vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, queries, 1);
    layout_.use(cmd, 0, &pc);
    select_pass_.record(cmd, Groups::direct(select_groups), {VKISO_SAMPLE_F32, read.texels});  // (reads no samples)
    compute_barrier(cmd);
    scan_.record(cmd, 0, segment_work_);
    layout_.use(cmd, 0, &pc);
    compact_pass_.record(cmd, Groups::direct(select_groups));
    compute_barrier(cmd);
    if (queries) vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, queries, 2);
}

void Engine::record_classify(VkCommandBuffer cmd, const PointPass& pc, Pass& classify, SampleRead read, VkQueryPool queries) {
    const std::uint64_t boundaries = pc.ext_end - pc.ext_begin + 1;
    if (queries) vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, queries, 7);
    layout_.use(cmd, 0, &pc);
    classify.record(cmd, Groups::from(work_, offsetof(Work, classify)), read);
    compute_barrier(cmd);
    if (queries) vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, queries, 3);
    scan_.record(cmd, 1, work_);
    layout_.use(cmd, 0, &pc);
    totals_pass_.record(cmd, Groups::direct(groups_of(boundaries, VKISO_POINT_GROUP)));
    if (queries) vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, queries, 4);
}

Mesh Engine::run(const Source& source, const Grid& grid, float iso_value, Method method, PassTimes* times,
                 std::vector<PlaneOffset>* planes) {
    const auto start = Clock::now();
    validate_iso(iso_value);
    const float iso = flush_denormal(iso_value);  // as the reference's Lattice reads it
    PassTimes t;
    const std::uint64_t nx = grid.nx, ny = grid.ny, nz = grid.nz, plane = nx * ny;
    const std::uint64_t segments_per_row = padded_row(nx) / VKISO_SEGMENT, segments_per_plane = segments_per_row * ny;
    const std::uint64_t bytes_per_sample = sample_bytes(source.type);
    const std::uint64_t limit = binding_limit();
    // As many planes a slab as the device allows (most_planes), and as keep
    // its per-point buffers within working_bytes at the density of
    // active points the slabs so far measured: memory the device and, on
    // lavapipe, the host hold.
    std::uint64_t most_planes = max_planes_per_slab(slab_limits(), nx, ny, method, context_.info().name, bytes_per_sample,
                                                    PointBuffers::active_points);
    // The budget grows with the input (a quarter of its own bytes), so a
    // large volume on a discrete GPU takes a few slabs, not hundreds: each
    // slab costs the host a round trip. Each per-point buffer (the point
    // words, 8 bytes a point, the largest) stays within one binding.
    const std::uint64_t working_bytes = std::min<std::uint64_t>(
        std::max<std::uint64_t>(kSlabWorkingBytes, nz * plane * bytes_per_sample / 4), limit / sizeof(uvec2) * kWorkingBytesPerPoint);
    const std::uint64_t counted = segments_per_plane * VKISO_SEGMENT;
    // The first slab as thick as a sparse surface allows: one that is denser
    // is planned again by its own count before CLASSIFY (below), at the cost
    // of its SELECT; a thin first slab would cost every sparse volume a
    // second slab's round trips and dispatches.
    std::uint64_t planes_per_slab = planes_within(working_bytes, counted, 0.0, most_planes);
    std::uint64_t active_points = 0, extended_planes = 0;  // over the slabs so far
    Pass& classify = classify_pass_[std::size_t(method)];
    Pass& generate = generate_pass_[std::size_t(method)];

    Mesh mesh;
    const double ts_period = context_.timestamp_period_ns() * 1e-9;
    const VkQueryPool queries = timestamps_.get();
    // cum[k] = global (vertices, triangles) before plane k, for the planes the
    // last slab measured.
    std::vector<std::array<std::uint64_t, 2>> cum(nz + 1, {~0ull, ~0ull});
    cum[0] = {0, 0};

    PointPass pc = grid_pass(grid, iso, method);
    pc.vertex_capacity = pc.index_capacity = UINT32_MAX;  // the host sizes the outputs to the counts

    for (std::uint64_t k0 = 0; k0 < nz;) {
        // A resident volume's slabs stay inside one chunk.
        const ResidentData::Chunk* chunk = source.resident ? &source.resident->chunk_of(k0) : nullptr;
        const SlabPlanes sp = slab_planes(k0, std::min(chunk ? chunk->own_end : nz, k0 + planes_per_slab), nz);
        if (sp.k1 <= sp.k0) throw Error("internal: slab planning made no progress at plane " + std::to_string(k0));
        const std::uint64_t ext_segments = (sp.e1 - sp.e0) * segments_per_plane;
        const std::uint64_t sample_count = (sp.s1 - sp.s0) * plane;
        const std::uint64_t boundaries = sp.e1 - sp.e0 + 1;  // the counts before each extended plane, and the total
        pc.sample_begin = std::uint32_t(chunk ? chunk->sample_begin : sp.s0);
        pc.sample_end = std::uint32_t(chunk ? chunk->sample_end : sp.s1);
        pc.ext_begin = std::uint32_t(sp.e0);
        pc.ext_end = std::uint32_t(sp.e1);
        pc.own_begin = std::uint32_t(sp.k0);
        pc.own_end = std::uint32_t(sp.k1);
        if (cum[sp.e0][0] == ~0ull) throw Error("internal: slab starts at a plane no slab measured");
        const std::array<std::uint64_t, 2> base = cum[sp.e0];
        pc.ext_base = {std::uint32_t(base[0]), std::uint32_t(base[1])};
        std::uint64_t active_spans_of_slab = 0;
        try {
            // The host's samples in place where the device reads host memory,
            // else copied into the slab buffer.
            const unsigned char* slab_host = chunk ? nullptr : source.host + sp.s0 * plane * bytes_per_sample;
            Buffer imported = chunk ? Buffer{}
                                    : Buffer::import_host(context_, slab_host, sample_count * bytes_per_sample, kSamples);
            // sample_offset counts whole samples: memory a sample straddles
            // is copied, never read from a truncated offset.
            if (imported.handle() && (imported.size() > limit || imported.offset() % bytes_per_sample != 0)) imported = {};
            pc.sample_offset = std::uint32_t(imported.offset() / bytes_per_sample);
            if (!chunk) {
                if (!imported.handle()) ensure(samples_, block_bytes(sample_count * bytes_per_sample), kSamples);
                ensure(ranges_, (sp.s1 - sp.s0) * segments_per_plane * kRangeBytes, kTexels);
                ensure(neighbourhood_, neighbourhood_ranges(sp.s1 - sp.s0, segments_per_plane) * sizeof(vec2), kTexels);
            }
            const Buffer& samples = chunk ? chunk->samples : imported.handle() ? imported : samples_;
            const Buffer& ranges = chunk ? chunk->ranges : ranges_;
            const Buffer& neighbourhood = chunk ? chunk->neighbourhood : neighbourhood_;
            // The slab's buffers as texels where the device can read them so.
            const SlabTexels slab_views =
                chunk ? SlabTexels{}
                      : slab_texels(samples, source.type, (pc.sample_offset + sample_count) * bytes_per_sample, ranges,
                                    neighbourhood, (sp.s1 - sp.s0) * segments_per_plane,
                                    neighbourhood_ranges(sp.s1 - sp.s0, segments_per_plane));
            const SlabTexels& texels = chunk ? chunk->texels : slab_views;
            const SampleRead read{source.type, reads_point_texels(texels, ext_segments)};
            // The per-point buffers for every point of the slab where that is
            // within working_bytes, CLASSIFY then following SELECT in one
            // submission; else for its active spans, whose number comes
            // back first (and, where it is none, CLASSIFY has nothing to do).
            const bool by_active = ext_segments * VKISO_SEGMENT * kWorkingBytesPerPoint > working_bytes;
            ensure_select_buffers(pc);
            ensure(readback_, kTotalsAt + boundaries * sizeof(PlaneTotals), 0, MemoryUse::readback);
            if (by_active) {
                ensure(point_words_, sizeof(uvec2), kTexels);  // bound, not yet sized
                ensure(surface_, sizeof(std::uint32_t), kTexels);
                ensure(batch_prefix_, sizeof(uvec2), kTexels);
            } else {
                ensure_point_buffers(ext_segments, FirstTouch::sparse);  // room for every span to be active (a batch a segment)
            }
            ensure(vertices_, 6 * sizeof(float), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT);  // bound, not yet written
            ensure(indices_, 3 * sizeof(std::uint32_t), VK_BUFFER_USAGE_INDEX_BUFFER_BIT);
            bind_points(samples, texels, ranges, neighbourhood);

            // CLASSIFY, SCAN, TOTALS: only the counts at plane boundaries come back.
            // (TOTALS's status word is the caller's concern in record(); here
            // the capacities are unbounded and the host reads the plane counts.)
            const auto record_counts = [&](VkCommandBuffer cmd) {
                // CLASSIFY and TOTALS write Work, which the copy of the
                // number of active spans may have read just before.
                barrier(cmd, kTransfer, 0, kCompute, 0);
                record_classify(cmd, pc, classify, read, queries);
                barrier(cmd, kCompute, VK_ACCESS_SHADER_WRITE_BIT, kTransfer, VK_ACCESS_TRANSFER_READ_BIT);
                const VkBufferCopy region{0, kTotalsAt, boundaries * sizeof(PlaneTotals)};
                vkCmdCopyBuffer(cmd, totals_.handle(), readback_.handle(), 1, &region);
                host_read_barrier(cmd, kTransfer, VK_ACCESS_TRANSFER_WRITE_BIT);
            };
            // RANGES (unless resident), SELECT, COMPACT, and the number of active spans.
            context_.submit_and_wait([&](VkCommandBuffer cmd) {
                submission_barrier(cmd);
                if (!chunk && !imported.handle()) {
                    const auto t0 = Clock::now();
                    record_upload(cmd, samples_, slab_host, sample_count * bytes_per_sample);
                    t.upload_s += seconds_since(t0);
                }
                record_select(cmd, pc, read, !chunk, queries);
                barrier(cmd, kCompute, VK_ACCESS_SHADER_WRITE_BIT, kTransfer, VK_ACCESS_TRANSFER_READ_BIT);
                const VkBufferCopy active{offsetof(Work, active_spans), 0, sizeof(std::uint32_t)};
                vkCmdCopyBuffer(cmd, work_.handle(), readback_.handle(), 1, &active);
                if (by_active) {
                    host_read_barrier(cmd, kTransfer, VK_ACCESS_TRANSFER_WRITE_BIT);
                } else {
                    // The next transfer writes elsewhere in readback_; the
                    // barrier in record_counts orders the shaders' writes.
                    record_counts(cmd);
                }
            });
            readback_.invalidate();
            std::uint32_t active_spans = 0;
            std::memcpy(&active_spans, readback_.data(), sizeof active_spans);
            active_spans_of_slab = active_spans;
            const bool counted_now = !by_active || active_spans > 0;
            if (by_active && active_spans > 0) {
                // A surface denser than the slabs before planned for: this
                // slab again, as thin as its own count asks. (working_bytes
                // holds at most a binding's point words, so a slab whose
                // words would pass the binding always comes out thinner, and
                // one of a single plane fits: max_planes_per_slab.)
                const std::uint64_t points_here = VKISO_BATCHES_OF(std::uint64_t(active_spans)) * VKISO_SEGMENT;
                const std::uint64_t fits = planes_within(working_bytes, counted, double(points_here) / double(sp.e1 - sp.e0), most_planes);
                if (points_here * kWorkingBytesPerPoint > working_bytes && fits < sp.k1 - sp.k0) {
                    planes_per_slab = fits;
                    continue;
                }
                ensure_point_buffers(VKISO_BATCHES_OF(std::uint64_t(active_spans)), FirstTouch::dense);
                bind_points(samples, texels, ranges, neighbourhood);
                context_.submit_and_wait([&](VkCommandBuffer cmd) {
                    submission_barrier(cmd);
                    record_counts(cmd);
                });
                readback_.invalidate();
            }

            // Global counts before each extended plane, and the slab's own share.
            std::vector<std::uint32_t> spans_before(boundaries, 0);  // active spans before each extended plane
            for (std::uint64_t k = sp.e0; k <= sp.e1; ++k) {
                PlaneTotals p{};  // no active span: nothing before any plane
                if (counted_now) std::memcpy(&p, readback_.as<unsigned char>() + kTotalsAt + (k - sp.e0) * sizeof p, sizeof p);
                cum[k] = {base[0] + p.vertices, base[1] + p.triangles};
                spans_before[k - sp.e0] = p.spans;
            }
            if (queries) {
                std::uint64_t ts[8];
                const std::uint32_t written = counted_now ? 5 : 3;
                VKISO_VK_CHECK(vkGetQueryPoolResults(context_.device(), queries, 0, written, sizeof ts, ts, sizeof ts[0],
                                                     VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT));
                t.ranges_s += double(ts[1] - ts[0]) * ts_period;
                t.select_s += double(ts[2] - ts[1]) * ts_period;
                if (counted_now) {
                    VKISO_VK_CHECK(vkGetQueryPoolResults(context_.device(), queries, 7, 1, sizeof ts[7], ts + 7, sizeof ts[0],
                                                         VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT));
                    t.classify_s += double(ts[3] - ts[7]) * ts_period;
                    t.scan_s += double(ts[4] - ts[3]) * ts_period;
                }
            }
            const std::uint64_t v_end = cum[sp.k1][0], t_end = cum[sp.k1][1];
            if (v_end > UINT32_MAX || 3 * t_end > UINT32_MAX)
                throw Error("the mesh has more than 2^32 vertices or indices; 32-bit indices cannot hold it");
            // The host's copy of the mesh so far must fit in memory.
            require_memory(std::size_t(v_end * 24 + t_end * 12), "volume", "its mesh");

            // GENERATE, in parts of whole own planes of about mesh_part_bytes
            // of mesh, each copied into the host's mesh before the next is
            // written: the device holds one part, not a second whole mesh.
            const auto part_bytes = [&](std::uint64_t a, std::uint64_t b) {
                return std::array<std::uint64_t, 2>{(cum[b][0] - cum[a][0]) * 6 * sizeof(float),
                                                    (cum[b][1] - cum[a][1]) * 3 * sizeof(std::uint32_t)};
            };
            const auto part_fits = [&](std::uint64_t a, std::uint64_t b) {
                const auto [vb, ib] = part_bytes(a, b);
                return vb <= limit && ib <= limit && vb + ib <= mesh_part_bytes();
            };
            std::vector<std::uint64_t> part_ends;  // each part is [previous end, end) of the own planes
            std::uint64_t most_vertex_bytes = 0, most_index_bytes = 0;
            for (std::uint64_t a = sp.k0; a < sp.k1;) {
                std::uint64_t b = a + 1;
                while (b < sp.k1 && part_fits(a, b + 1)) ++b;
                const auto [vb, ib] = part_bytes(a, b);
                if (vb > limit || ib > limit) throw Error("one z-plane's mesh is too large for this device's storage buffers");
                most_vertex_bytes = std::max(most_vertex_bytes, vb);
                most_index_bytes = std::max(most_index_bytes, ib);
                part_ends.push_back(b);
                a = b;
            }
            ensure(vertices_, most_vertex_bytes, VK_BUFFER_USAGE_VERTEX_BUFFER_BIT);
            ensure(indices_, most_index_bytes, VK_BUFFER_USAGE_INDEX_BUFFER_BIT);
            const bool mapped = vertices_.data() && indices_.data();
            if (!mapped) ensure(readback_, most_vertex_bytes + most_index_bytes, 0, MemoryUse::readback);
            bind_points(samples, texels, ranges, neighbourhood);
            // Where the mesh must grow, room for as much again per plane as
            // the planes so far had, so that it seldom grows (and holds its
            // old and new copies at once) again; room not written to stays
            // address space on the systems we know. All of the room advised
            // as huge pages before any of it is touched: a fresh page is
            // most of what a copy into it costs (core/host_pages.hpp), and a
            // huge page a slab has begun in 4 KiB pages stays so. (Advising
            // only each slab's part left ch2's mesh, 8 slabs, on 7 K small
            // pages.)
            const auto grow = [&](auto& v, std::uint64_t n) {
                if (v.capacity() < n) {
                    std::remove_reference_t<decltype(v)> room;
                    room.reserve(sp.k1 == nz ? n : n + n / sp.k1 * (nz - sp.k1) + n / 16);
                    advise_huge_pages(room.data(), room.capacity() * sizeof v[0]);
                    room.assign(v.begin(), v.end());  // (into the advised room)
                    v.swap(room);
                }
                v.resize(n);
            };
            grow(mesh.positions, v_end);
            grow(mesh.normals, v_end);
            grow(mesh.indices, 3 * t_end);

            for (std::uint64_t a = sp.k0; const std::uint64_t b : part_ends) {
                const auto [vertex_bytes, index_bytes] = part_bytes(a, b);
                const std::uint64_t v_begin = cum[a][0], t_begin = cum[a][1];
                // The part's active spans, in the order of the list COMPACT wrote.
                const std::uint32_t spans[2] = {spans_before[a - sp.e0], spans_before[b - sp.e0] - spans_before[a - sp.e0]};
                const std::uint64_t part_batches = VKISO_BATCHES_HOLDING(std::uint64_t(spans[0]), std::uint64_t(spans[1]));
                a = b;
                if (vertex_bytes == 0 && index_bytes == 0) continue;
                pc.out_base = {std::uint32_t(v_begin), std::uint32_t(t_begin)};
                context_.submit_and_wait([&](VkCommandBuffer cmd) {
                    submission_barrier(cmd);
                    if (queries) {
                        vkCmdResetQueryPool(cmd, queries, 5, 2);
                        vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, queries, 5);
                    }
                    static_assert(offsetof(Work, generate_count) == offsetof(Work, generate_first) + sizeof(std::uint32_t));
                    vkCmdUpdateBuffer(cmd, work_.handle(), offsetof(Work, generate_first), sizeof spans, spans);
                    transfer_to_compute_barrier(cmd);
                    layout_.use(cmd, 0, &pc);
                    generate.record(cmd, Groups::direct(groups_of(part_batches, VKISO_GENERATE_BATCHES(point_lanes_))), read);
                    if (queries) vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, queries, 6);
                    if (mapped) {
                        host_read_barrier(cmd, kCompute, VK_ACCESS_SHADER_WRITE_BIT);
                        return;
                    }
                    barrier(cmd, kCompute, VK_ACCESS_SHADER_WRITE_BIT, kTransfer, VK_ACCESS_TRANSFER_READ_BIT);
                    const VkBufferCopy v_region{0, 0, vertex_bytes}, i_region{0, vertex_bytes, index_bytes};
                    if (vertex_bytes) vkCmdCopyBuffer(cmd, vertices_.handle(), readback_.handle(), 1, &v_region);
                    if (index_bytes) vkCmdCopyBuffer(cmd, indices_.handle(), readback_.handle(), 1, &i_region);
                    host_read_barrier(cmd, kTransfer, VK_ACCESS_TRANSFER_WRITE_BIT);
                });
                if (queries) {
                    std::uint64_t ts[2];
                    VKISO_VK_CHECK(vkGetQueryPoolResults(context_.device(), queries, 5, 2, sizeof ts, ts, sizeof ts[0],
                                                         VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT));
                    t.generate_s += double(ts[1] - ts[0]) * ts_period;
                }

                const auto t1 = Clock::now();
                if (!mapped) readback_.invalidate();
                vertices_.invalidate();
                indices_.invalidate();
                const float* v = mapped ? vertices_.as<float>() : readback_.as<float>();
                const auto* idx = mapped ? indices_.as<std::uint8_t>() : readback_.as<std::uint8_t>() + vertex_bytes;
                const std::uint64_t part_vertices = vertex_bytes / (6 * sizeof(float));
                for (std::uint64_t i = 0; i < part_vertices; ++i) {
                    std::memcpy(&mesh.positions[v_begin + i], v + 6 * i, 12);
                    std::memcpy(&mesh.normals[v_begin + i], v + 6 * i + 3, 12);
                }
                if (index_bytes) std::memcpy(mesh.indices.data() + 3 * t_begin, idx, index_bytes);
                t.readback_s += seconds_since(t1);
            }
        } catch (const OutOfDeviceMemory& e) {
            // A full device: free what the slab held and try thinner slabs.
            release_slab_buffers();
            if (sp.k1 - sp.k0 == 1)
                throw Error(std::string("volume: not enough device memory for a slab of one z-plane (") + e.what() + ")");
            planes_per_slab = most_planes = std::max<std::uint64_t>(1, (sp.k1 - sp.k0) / 2);
            continue;
        }
        ++t.slabs;
        t.active_points += active_spans_of_slab * VKISO_SPAN;
        active_points += active_spans_of_slab * VKISO_SPAN;
        extended_planes += sp.e1 - sp.e0;
        planes_per_slab = planes_within(working_bytes, counted, double(active_points) / double(extended_planes), most_planes);
        k0 = sp.k1;
    }
    t.total_s = seconds_since(start);
    if (times) *times = t;
    if (planes) {  // every plane's counts were measured by the slab that owns it
        planes->resize(nz + 1);
        for (std::uint64_t k = 0; k <= nz; ++k) (*planes)[k] = {cum[k][0], cum[k][1]};
    }
    return mesh;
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
    Pass& classify = classify_pass_[std::size_t(method)];
    Pass& generate = generate_pass_[std::size_t(method)];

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
    record_select(cmd, pc, read, false, VK_NULL_HANDLE);
    record_classify(cmd, pc, classify, read, VK_NULL_HANDLE);
    compute_barrier(cmd);
    layout_.use(cmd, 0, &pc);
    generate.record(cmd, Groups::from(work_, offsetof(Work, generate)), read);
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

}  // namespace vkiso::gpu
