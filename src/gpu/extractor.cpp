// The pass driver. Mirrors reference/extract.cpp: PASS 1 (vertices) and
// PASS 2 (triangles) become CLASSIFY (what each point owns), SCAN (where it
// writes) and GENERATE (the writing), so every vertex and triangle lands at
// the index the reference gives it.
//
// Slabs: points are taken in runs of whole z-planes, [own_begin, own_end).
// A triangle refers to vertices owned by points one plane away, so each slab
// classifies and scans its extended planes, one more on each side; their
// offsets are global because the slab starts from the counts before its
// first extended plane, which the previous slab measured.
#include "extractor.hpp"

#include "slab_plan.hpp"
#include "spirv_patch.hpp"
#include "vk_check.hpp"

#include <core/denormal.hpp>
#include <core/samples.hpp>
#include <core/sizes.hpp>

#include <config.h>
#include <vkiso/spirv.hpp>
#include <vkiso/tables.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <span>
#include <string>

namespace vkiso::gpu {

namespace {

static_assert(VKISO_BINDING_TABLES == 6, "bind_point_buffers() binds the buffers in binding order");
static_assert(sizeof(PointPass) == 84, "PointPass must match the GLSL std430 push-constant layout");

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

constexpr VkBufferUsageFlags kStorage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT;
constexpr VkBufferUsageFlags kTransfers = VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT;

VkShaderModule make_module(VkDevice device, const std::uint32_t* words, std::size_t count) {
    auto ci = vk_struct<VkShaderModuleCreateInfo>(VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO);
    ci.codeSize = count * 4;
    ci.pCode = words;
    VkShaderModule m = VK_NULL_HANDLE;
    VKISO_VK_CHECK(vkCreateShaderModule(device, &ci, nullptr, &m));
    return m;
}

// Where the device can keep fp32 denormals, the shaders ask it to, so that
// denormal intermediates round as on the CPU (core/denormal.hpp says why
// topology never needs it).
VkPipeline make_pipeline(const Context& context, VkPipelineCache cache, VkPipelineLayout layout,
                         std::span<const std::uint32_t> spirv) {
    const VkDevice device = context.device();
    std::vector<std::uint32_t> patched;
    if (context.info().denorm_preserve) patched = with_denorm_preserve(spirv);
    VkShaderModule module = patched.empty() ? make_module(device, spirv.data(), spirv.size())
                                            : make_module(device, patched.data(), patched.size());
    auto ci = vk_struct<VkComputePipelineCreateInfo>(VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO);
    ci.stage = vk_struct<VkPipelineShaderStageCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO);
    ci.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
    ci.stage.module = module;
    ci.stage.pName = "main";
    ci.layout = layout;
    VkPipeline pipeline = VK_NULL_HANDLE;
    const VkResult r = vkCreateComputePipelines(device, cache, 1, &ci, nullptr, &pipeline);
    vkDestroyShaderModule(device, module, nullptr);
    VKISO_VK_CHECK(r);
    return pipeline;
}

VkDescriptorSetLayout make_set_layout(VkDevice device, std::uint32_t bindings) {
    std::vector<VkDescriptorSetLayoutBinding> b(bindings);
    for (std::uint32_t i = 0; i < bindings; ++i)
        b[i] = {i, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, VK_SHADER_STAGE_COMPUTE_BIT, nullptr};
    auto ci = vk_struct<VkDescriptorSetLayoutCreateInfo>(VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO);
    ci.bindingCount = bindings;
    ci.pBindings = b.data();
    VkDescriptorSetLayout layout = VK_NULL_HANDLE;
    VKISO_VK_CHECK(vkCreateDescriptorSetLayout(device, &ci, nullptr, &layout));
    return layout;
}

VkPipelineLayout make_pipeline_layout(VkDevice device, VkDescriptorSetLayout set, std::uint32_t push_bytes) {
    VkPushConstantRange range{VK_SHADER_STAGE_COMPUTE_BIT, 0, push_bytes};
    auto ci = vk_struct<VkPipelineLayoutCreateInfo>(VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO);
    ci.setLayoutCount = 1;
    ci.pSetLayouts = &set;
    ci.pushConstantRangeCount = 1;
    ci.pPushConstantRanges = &range;
    VkPipelineLayout layout = VK_NULL_HANDLE;
    VKISO_VK_CHECK(vkCreatePipelineLayout(device, &ci, nullptr, &layout));
    return layout;
}

void barrier(VkCommandBuffer cmd, VkPipelineStageFlags src_stage, VkAccessFlags src_access,
             VkPipelineStageFlags dst_stage, VkAccessFlags dst_access) {
    auto b = vk_struct<VkMemoryBarrier>(VK_STRUCTURE_TYPE_MEMORY_BARRIER);
    b.srcAccessMask = src_access;
    b.dstAccessMask = dst_access;
    vkCmdPipelineBarrier(cmd, src_stage, dst_stage, 0, 1, &b, 0, nullptr, 0, nullptr);
}

constexpr VkPipelineStageFlags kCompute = VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, kTransfer = VK_PIPELINE_STAGE_TRANSFER_BIT,
                               kHost = VK_PIPELINE_STAGE_HOST_BIT;
constexpr VkAccessFlags kShaderRW = VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT;

// Makes shader writes of one dispatch visible to the next.
void compute_barrier(VkCommandBuffer cmd) {
    barrier(cmd, kCompute, VK_ACCESS_SHADER_WRITE_BIT, kCompute, kShaderRW);
}

// At the start of a submission: everything earlier on the queue (the last
// slab's shaders and copies) is done and its writes are visible before this
// one's copies and shaders touch the same buffers. Queue submission order
// alone orders nothing.
void submission_barrier(VkCommandBuffer cmd) {
    barrier(cmd, kCompute | kTransfer, VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_WRITE_BIT, kCompute | kTransfer,
            kShaderRW | VK_ACCESS_TRANSFER_READ_BIT | VK_ACCESS_TRANSFER_WRITE_BIT);
}

// Before the host reads what `stage` wrote: a fence makes the work complete,
// not its writes visible to the host.
void host_read_barrier(VkCommandBuffer cmd, VkPipelineStageFlags stage, VkAccessFlags access) {
    barrier(cmd, stage, access, kHost, VK_ACCESS_HOST_READ_BIT);
}

// One scan workgroup per block, folded into y past VKISO_MAX_GROUPS_X (the
// scan shaders unfold it the same way).
void dispatch_blocks(VkCommandBuffer cmd, std::uint32_t groups) {
    if (groups == 0) return;
    const std::uint32_t x = std::min<std::uint32_t>(groups, VKISO_MAX_GROUPS_X);
    const std::uint32_t y = std::uint32_t((groups + x - 1) / x);
    vkCmdDispatch(cmd, x, y, 1);
}

// One invocation per point of `planes` z-planes (the per-point passes).
void dispatch_planes(VkCommandBuffer cmd, std::uint64_t nx, std::uint64_t ny, std::uint64_t planes) {
    vkCmdDispatch(cmd, std::uint32_t((nx + VKISO_POINT_GROUP - 1) / VKISO_POINT_GROUP), std::uint32_t(ny),
                  std::uint32_t(planes));
}

std::uint32_t blocks_of(std::uint64_t count) { return std::uint32_t((count + VKISO_SCAN_BLOCK - 1) / VKISO_SCAN_BLOCK); }

}  // namespace

Extractor::Extractor(Context& context) : Extractor(context, PipelineCache::default_path(context)) {}

Extractor::Extractor(Context& context, const std::filesystem::path& pipeline_cache) : context_(context) {
    try {
        cache_ = std::make_unique<PipelineCache>(context, pipeline_cache);
        create_pipelines();
    } catch (...) {
        release();
        throw;
    }
}

void Extractor::create_pipelines() {
    const VkDevice d = context_.device();
    point_layout_ = make_set_layout(d, 7);
    scan_layout_ = make_set_layout(d, 2);
    point_pipeline_layout_ = make_pipeline_layout(d, point_layout_, sizeof(PointPass));
    scan_pipeline_layout_ = make_pipeline_layout(d, scan_layout_, sizeof(ScanPass));
    // The per-method pipelines are built on first use (point_pipeline).
    scan_blocks_ = make_pipeline(context_, cache_->handle(), scan_pipeline_layout_, spirv::scan_blocks);
    scan_add_ = make_pipeline(context_, cache_->handle(), scan_pipeline_layout_, spirv::scan_add);

    VkDescriptorPoolSize size{VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 7 + 2 * kMaxScanLevels};
    auto pci = vk_struct<VkDescriptorPoolCreateInfo>(VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO);
    pci.maxSets = 1 + kMaxScanLevels;
    pci.poolSizeCount = 1;
    pci.pPoolSizes = &size;
    VKISO_VK_CHECK(vkCreateDescriptorPool(d, &pci, nullptr, &pool_));
    std::array<VkDescriptorSetLayout, 1 + kMaxScanLevels> layouts;
    layouts.fill(scan_layout_);
    layouts[0] = point_layout_;
    std::array<VkDescriptorSet, 1 + kMaxScanLevels> sets{};
    auto ai = vk_struct<VkDescriptorSetAllocateInfo>(VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO);
    ai.descriptorPool = pool_;
    ai.descriptorSetCount = std::uint32_t(layouts.size());
    ai.pSetLayouts = layouts.data();
    VKISO_VK_CHECK(vkAllocateDescriptorSets(d, &ai, sets.data()));
    point_set_ = sets[0];
    std::copy(sets.begin() + 1, sets.end(), scan_sets_.begin());

    tables_ = Buffer(context_, sizeof tables::kGpuTables, kStorage | kTransfers);
    context_.submit_and_wait([&](VkCommandBuffer cmd) {
        record_upload(cmd, tables_, tables::kGpuTables.data(), sizeof tables::kGpuTables);
    });
    upload_ = {};

    if (context_.has_timestamps()) {
        auto qci = vk_struct<VkQueryPoolCreateInfo>(VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO);
        qci.queryType = VK_QUERY_TYPE_TIMESTAMP;
        qci.queryCount = 5;
        VKISO_VK_CHECK(vkCreateQueryPool(d, &qci, nullptr, &timestamps_));
    }
}

Extractor::~Extractor() { release(); }

void Extractor::release() {
    const VkDevice d = context_.device();
    if (!d) return;
    vkDeviceWaitIdle(d);
    release_slab_buffers();
    indirect_ = {};
    tables_ = {};
    if (timestamps_) vkDestroyQueryPool(d, timestamps_, nullptr);
    for (VkPipeline p : classify_) vkDestroyPipeline(d, p, nullptr);
    for (VkPipeline p : generate_) vkDestroyPipeline(d, p, nullptr);
    vkDestroyPipeline(d, scan_blocks_, nullptr);
    vkDestroyPipeline(d, scan_add_, nullptr);
    if (pool_) vkDestroyDescriptorPool(d, pool_, nullptr);
    vkDestroyPipelineLayout(d, point_pipeline_layout_, nullptr);
    vkDestroyPipelineLayout(d, scan_pipeline_layout_, nullptr);
    vkDestroyDescriptorSetLayout(d, point_layout_, nullptr);
    vkDestroyDescriptorSetLayout(d, scan_layout_, nullptr);
    timestamps_ = VK_NULL_HANDLE;
    classify_ = {};
    generate_ = {};
    scan_blocks_ = scan_add_ = VK_NULL_HANDLE;
    pool_ = VK_NULL_HANDLE;
    point_pipeline_layout_ = scan_pipeline_layout_ = VK_NULL_HANDLE;
    point_layout_ = scan_layout_ = VK_NULL_HANDLE;
    cache_.reset();  // written back to disk
}

// Built when first asked for: a fresh process compiles only the method it
// runs (on lavapipe each pipeline costs a few hundred milliseconds).
VkPipeline Extractor::point_pipeline(Method m, bool generate) {
    VkPipeline& p = (generate ? generate_ : classify_)[std::size_t(m)];
    if (p) return p;
    const VkPipelineCache c = cache_->handle();
    const VkPipelineLayout l = point_pipeline_layout_;
    switch (m) {
        case Method::mc: p = make_pipeline(context_, c, l, generate ? std::span<const std::uint32_t>(spirv::generate_mc) : spirv::classify_mc); break;
        case Method::mt5: p = make_pipeline(context_, c, l, generate ? std::span<const std::uint32_t>(spirv::generate_mt5) : spirv::classify_mt5); break;
        case Method::mt6: p = make_pipeline(context_, c, l, generate ? std::span<const std::uint32_t>(spirv::generate_mt6) : spirv::classify_mt6); break;
        case Method::ccl: p = make_pipeline(context_, c, l, generate ? std::span<const std::uint32_t>(spirv::generate_ccl) : spirv::classify_ccl); break;
    }
    return p;
}

std::size_t Extractor::pipelines_built() const {
    std::size_t n = (scan_blocks_ != VK_NULL_HANDLE) + (scan_add_ != VK_NULL_HANDLE);
    for (VkPipeline p : classify_) n += p != VK_NULL_HANDLE;
    for (VkPipeline p : generate_) n += p != VK_NULL_HANDLE;
    return n;
}

// The largest buffer one descriptor may cover on this device. (Capped at
// 2 GiB even where the device allows more, e.g. 4 GiB on NVIDIA: shader
// indices into a binding are 32-bit and count words, bytes stay in range.)
std::size_t Extractor::binding_limit() const {
    const auto& info = context_.info();
    std::uint64_t limit = info.max_storage_buffer_range;
    if (info.max_memory_allocation_size) limit = std::min(limit, info.max_memory_allocation_size);
    if (binding_cap_) limit = std::min<std::uint64_t>(limit, binding_cap_);
    return std::size_t(std::min<std::uint64_t>(limit, std::uint64_t(1) << 31));
}

void Extractor::ensure(Buffer& buffer, VkDeviceSize bytes, VkBufferUsageFlags usage, MemoryUse use) {
    if (buffer.handle() && buffer.size() >= bytes) return;
    buffer = {};  // free first: the old contents are not needed
    const VkBufferUsageFlags flags = use == MemoryUse::working ? kStorage | kTransfers | usage
                                     : use == MemoryUse::upload ? VkBufferUsageFlags(VK_BUFFER_USAGE_TRANSFER_SRC_BIT)
                                                                : VkBufferUsageFlags(VK_BUFFER_USAGE_TRANSFER_DST_BIT);
    // Half again as much, so slowly growing outputs do not reallocate each
    // slab; where that much does not fit, exactly what is needed.
    const VkDeviceSize roomy = std::min<VkDeviceSize>(bytes + bytes / 2, binding_limit());
    if (roomy > bytes) try {
            buffer = Buffer(context_, roomy, flags, use);
            return;
        } catch (const OutOfDeviceMemory&) {
        }
    buffer = Buffer(context_, bytes, flags, use);
}

void Extractor::release_slab_buffers() {
    samples_ = {};
    cut_ = {};
    prefix_ = {};
    vertices_ = {};
    indices_ = {};
    upload_ = {};
    readback_ = {};
    for (Buffer& b : sums_) b = {};
}

void Extractor::record_upload(VkCommandBuffer cmd, const Buffer& dst, const void* src, VkDeviceSize bytes) {
    if (bytes == 0) return;
    if (dst.data()) {  // host-visible working memory: the submission makes the write visible
        std::memcpy(dst.data(), src, bytes);
        return;
    }
    ensure(upload_, bytes, 0, MemoryUse::upload);
    std::memcpy(upload_.data(), src, bytes);
    const VkBufferCopy region{0, 0, bytes};
    vkCmdCopyBuffer(cmd, upload_.handle(), dst.handle(), 1, &region);
    barrier(cmd, kTransfer, VK_ACCESS_TRANSFER_WRITE_BIT, kCompute, kShaderRW);
}

void Extractor::record_sample_upload(VkCommandBuffer cmd, const Buffer& dst, const VolumeView& volume,
                                     std::size_t first, std::size_t count) {
    const VkDeviceSize bytes = count * sizeof(float);
    if (bytes == 0) return;
    if (dst.data()) {  // host-visible working memory: the submission makes the write visible
        copy_as_float(volume, first, count, static_cast<float*>(dst.data()));
        return;
    }
    ensure(upload_, bytes, 0, MemoryUse::upload);
    copy_as_float(volume, first, count, static_cast<float*>(upload_.data()));
    const VkBufferCopy region{0, 0, bytes};
    vkCmdCopyBuffer(cmd, upload_.handle(), dst.handle(), 1, &region);
    barrier(cmd, kTransfer, VK_ACCESS_TRANSFER_WRITE_BIT, kCompute, kShaderRW);
}

// CLASSIFY or GENERATE over `planes` z-planes of points: bind, push, dispatch.
void Extractor::record_point_pass(VkCommandBuffer cmd, VkPipeline pipeline, const Buffer& samples, const PointPass& pc,
                                  std::uint64_t planes) {
    bind_point_buffers(samples);
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline);
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, point_pipeline_layout_, 0, 1, &point_set_, 0, nullptr);
    vkCmdPushConstants(cmd, point_pipeline_layout_, VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof pc, &pc);
    dispatch_planes(cmd, pc.nx, pc.ny, planes);
}

void Extractor::bind_point_buffers(const Buffer& samples) {
    const Buffer* bufs[7] = {&samples, &cut_, &prefix_, &vertices_, &indices_, &indirect_, &tables_};
    VkDescriptorBufferInfo infos[7];
    VkWriteDescriptorSet writes[7];
    for (std::uint32_t b = 0; b < 7; ++b) {
        infos[b] = {bufs[b]->handle(), 0, VK_WHOLE_SIZE};
        writes[b] = vk_struct<VkWriteDescriptorSet>(VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET);
        writes[b].dstSet = point_set_;
        writes[b].dstBinding = b;
        writes[b].descriptorCount = 1;
        writes[b].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
        writes[b].pBufferInfo = &infos[b];
    }
    vkUpdateDescriptorSets(context_.device(), 7, writes, 0, nullptr);
}

// SCAN: reduce-then-scan over levels of VKISO_SCAN_BLOCK elements. Level 0 is
// `prefix`; level L+1 holds the block totals of level L. Down the levels,
// each block is scanned in place; back up, scanned totals are added in.
void Extractor::record_scan(VkCommandBuffer cmd, std::uint32_t count) {
    std::vector<std::uint32_t> counts{count};
    while (counts.back() > VKISO_SCAN_BLOCK) counts.push_back(blocks_of(counts.back()));
    if (counts.size() > std::size_t(kMaxScanLevels))
        throw Error("scan of " + std::to_string(count) + " elements needs more than " + std::to_string(kMaxScanLevels) +
                    " levels");
    for (std::size_t level = 0; level < counts.size(); ++level)
        ensure(sums_[level], VkDeviceSize(blocks_of(counts[level])) * sizeof(uvec2));
    for (std::size_t level = 0; level < counts.size(); ++level) {
        const Buffer& data = level == 0 ? prefix_ : sums_[level - 1];
        VkDescriptorBufferInfo infos[2] = {{data.handle(), 0, VK_WHOLE_SIZE}, {sums_[level].handle(), 0, VK_WHOLE_SIZE}};
        VkWriteDescriptorSet w[2];
        for (std::uint32_t b = 0; b < 2; ++b) {
            w[b] = vk_struct<VkWriteDescriptorSet>(VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET);
            w[b].dstSet = scan_sets_[level];
            w[b].dstBinding = b;
            w[b].descriptorCount = 1;
            w[b].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
            w[b].pBufferInfo = &infos[b];
        }
        vkUpdateDescriptorSets(context_.device(), 2, w, 0, nullptr);
    }
    auto run_level = [&](std::size_t level) {
        vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, scan_pipeline_layout_, 0, 1, &scan_sets_[level], 0,
                                nullptr);
        const ScanPass sp{counts[level]};
        vkCmdPushConstants(cmd, scan_pipeline_layout_, VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof sp, &sp);
        dispatch_blocks(cmd, blocks_of(counts[level]));
        compute_barrier(cmd);
    };
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, scan_blocks_);
    for (std::size_t level = 0; level < counts.size(); ++level) run_level(level);
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, scan_add_);
    for (std::size_t level = counts.size() - 1; level-- > 0;) run_level(level);
}

SlabLimits Extractor::slab_limits() const {
    return {binding_limit(), context_.limits().maxComputeWorkGroupCount[2], max_slab_points_};
}

std::uint64_t ResidentVolume::device_bytes() const {
    std::uint64_t bytes = 0;
    for (const Chunk& c : chunks_) bytes += c.samples.size();
    return bytes;
}

Mesh Extractor::extract(const VolumeView& volume, float iso, Method method, PassTimes* times) {
    volume.validate();
    return run(Source{&volume, nullptr}, volume.nx, volume.ny, volume.nz, volume.spacing, volume.origin, iso, method,
               times);
}

Mesh Extractor::extract(const ResidentVolume& volume, float iso, Method method, PassTimes* times) {
    return run(Source{nullptr, &volume}, volume.nx, volume.ny, volume.nz, volume.spacing, volume.origin, iso, method,
               times);
}

ResidentVolume Extractor::upload(const VolumeView& volume) {
    volume.validate();
    const std::uint64_t plane = std::uint64_t(volume.nx) * volume.ny, nz = volume.nz;
    // As many planes a chunk as one binding holds with a slab's 6 extra
    // sample planes (the samples' bound in slab_plan.cpp).
    const std::int64_t per_chunk = std::int64_t(binding_limit() / sizeof(float) / plane) - 6;
    if (per_chunk < 1)
        throw Error("volume: a z-plane of " + std::to_string(volume.nx) + "x" + std::to_string(volume.ny) +
                    " samples is too large for '" + context_.info().name + "': a slab reads 7 planes of samples");
    ResidentVolume r;
    r.nx = volume.nx, r.ny = volume.ny, r.nz = volume.nz;
    r.spacing = volume.spacing, r.origin = volume.origin;
    r.planes_per_chunk_ = std::uint64_t(per_chunk);
    try {
        for (std::uint64_t k0 = 0; k0 < nz; k0 += r.planes_per_chunk_) {
            const SlabPlanes sp = slab_planes(k0, std::min(nz, k0 + r.planes_per_chunk_), nz);
            ResidentVolume::Chunk c{sp.k0, sp.k1, sp.s0, sp.s1, {}};
            const std::uint64_t bytes = (sp.s1 - sp.s0) * plane * sizeof(float);
            c.samples = Buffer(context_, bytes, kStorage | kTransfers);
            context_.submit_and_wait([&](VkCommandBuffer cmd) {
                submission_barrier(cmd);
                record_sample_upload(cmd, c.samples, volume, sp.s0 * plane, (sp.s1 - sp.s0) * plane);
            });
            r.chunks_.push_back(std::move(c));
        }
    } catch (const OutOfDeviceMemory& e) {
        throw Error(std::string("volume: does not fit on the device to stay resident (") + e.what() + ")");
    }
    upload_ = {};  // the staging buffer is not needed until the next upload
    return r;
}

Mesh Extractor::run(const Source& source, std::uint64_t nx, std::uint64_t ny, std::uint64_t nz, glm::vec3 spacing,
                    glm::vec3 origin, float iso_value, Method method, PassTimes* times) {
    const auto start = Clock::now();
    validate_iso(iso_value);
    const float iso = flush_denormal(iso_value);  // as the reference's Lattice reads it
    PassTimes t;
    const std::uint64_t plane = nx * ny;

    const auto& groups = context_.limits().maxComputeWorkGroupCount;
    if (ny > groups[1] || (nx + VKISO_POINT_GROUP - 1) / VKISO_POINT_GROUP > groups[0])
        throw Error("volume: " + std::to_string(nx) + "x" + std::to_string(ny) +
                    " samples per plane is more than this device can dispatch (maxComputeWorkGroupCount: " +
                    std::to_string(groups[0]) + " groups of " + std::to_string(VKISO_POINT_GROUP) + " along x, " +
                    std::to_string(groups[1]) + " along y)");
    const std::uint64_t limit = binding_limit();
    std::uint64_t planes_per_slab = max_planes_per_slab(slab_limits(), nx, ny, method, context_.info().name);

    Mesh mesh;
    const double ts_period = context_.timestamp_period_ns() * 1e-9;
    // cum[k] = global (vertices, triangles) before plane k, for the planes the
    // last slab measured.
    std::vector<std::array<std::uint64_t, 2>> cum(nz + 1, {~0ull, ~0ull});
    cum[0] = {0, 0};

    PointPass pc{};
    pc.origin = {origin.x, origin.y, origin.z, 0};
    pc.spacing = {spacing.x, spacing.y, spacing.z, 0};
    pc.nx = std::uint32_t(nx);
    pc.ny = std::uint32_t(ny);
    pc.nz = std::uint32_t(nz);
    pc.iso = iso;

    for (std::uint64_t k0 = 0; k0 < nz;) {
        // A resident volume's slabs stay inside one chunk.
        const ResidentVolume::Chunk* chunk = source.resident ? &source.resident->chunk_of(k0) : nullptr;
        const SlabPlanes sp = slab_planes(k0, std::min(chunk ? chunk->own_end : nz, k0 + planes_per_slab), nz);
        if (sp.k1 <= sp.k0) throw Error("internal: slab planning made no progress at plane " + std::to_string(k0));
        const std::uint64_t ext_points = (sp.e1 - sp.e0) * plane, sample_bytes = (sp.s1 - sp.s0) * plane * sizeof(float);
        const std::uint64_t ext_planes = sp.e1 - sp.e0 + 1;  // the counts before each extended plane, and the total
        pc.sample_begin = std::uint32_t(chunk ? chunk->sample_begin : sp.s0);
        const Buffer& samples = chunk ? chunk->samples : samples_;
        pc.ext_begin = std::uint32_t(sp.e0);
        pc.ext_end = std::uint32_t(sp.e1);
        pc.own_begin = std::uint32_t(sp.k0);
        pc.own_end = std::uint32_t(sp.k1);
        try {
            // CLASSIFY and SCAN. The element after the last point starts at
            // zero and ends as the totals.
            if (!chunk) ensure(samples_, sample_bytes);
            ensure(cut_, ext_points * sizeof(std::uint32_t));
            ensure(prefix_, (ext_points + 1) * sizeof(uvec2));
            ensure(readback_, ext_planes * sizeof(uvec2), 0, MemoryUse::readback);
            ensure(indirect_, 5 * sizeof(std::uint32_t), VK_BUFFER_USAGE_INDIRECT_BUFFER_BIT);
            ensure(vertices_, 6 * sizeof(float), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT);  // bound, not yet written
            ensure(indices_, 3 * sizeof(std::uint32_t), VK_BUFFER_USAGE_INDEX_BUFFER_BIT);
            context_.submit_and_wait([&](VkCommandBuffer cmd) {
                submission_barrier(cmd);
                if (!chunk) {
                    const auto t0 = Clock::now();
                    record_sample_upload(cmd, samples_, *source.host, sp.s0 * plane, (sp.s1 - sp.s0) * plane);
                    t.upload_s += seconds_since(t0);
                }
                vkCmdFillBuffer(cmd, prefix_.handle(), ext_points * sizeof(uvec2), sizeof(uvec2), 0);
                barrier(cmd, kTransfer, VK_ACCESS_TRANSFER_WRITE_BIT, kCompute, kShaderRW);
                if (timestamps_) {
                    vkCmdResetQueryPool(cmd, timestamps_, 0, 5);
                    vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, timestamps_, 0);
                }
                record_point_pass(cmd, point_pipeline(method, false), samples, pc, sp.e1 - sp.e0);
                compute_barrier(cmd);
                if (timestamps_) vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, timestamps_, 1);
                record_scan(cmd, std::uint32_t(ext_points + 1));
                if (timestamps_) vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, timestamps_, 2);
                // Only the counts at plane boundaries come back to the host.
                barrier(cmd, kCompute, VK_ACCESS_SHADER_WRITE_BIT, kTransfer, VK_ACCESS_TRANSFER_READ_BIT);
                std::vector<VkBufferCopy> regions(ext_planes);
                for (std::uint64_t k = 0; k < ext_planes; ++k)
                    regions[k] = {k * plane * sizeof(uvec2), k * sizeof(uvec2), sizeof(uvec2)};
                vkCmdCopyBuffer(cmd, prefix_.handle(), readback_.handle(), std::uint32_t(ext_planes), regions.data());
                host_read_barrier(cmd, kTransfer, VK_ACCESS_TRANSFER_WRITE_BIT);
            });

            // Global counts before each extended plane, and the slab's own share.
            readback_.invalidate();
            const uvec2* at_plane = readback_.as<uvec2>();
            if (cum[sp.e0][0] == ~0ull) throw Error("internal: slab starts at a plane no slab measured");
            const std::array<std::uint64_t, 2> base = cum[sp.e0];
            for (std::uint64_t k = sp.e0; k <= sp.e1; ++k) {
                const uvec2 p = at_plane[k - sp.e0];
                cum[k] = {base[0] + p.x, base[1] + p.y};
            }
            const std::uint64_t v_begin = cum[sp.k0][0], v_end = cum[sp.k1][0];
            const std::uint64_t t_begin = cum[sp.k0][1], t_end = cum[sp.k1][1];
            if (v_end > UINT32_MAX || 3 * t_end > UINT32_MAX)
                throw Error("the mesh has more than 2^32 vertices or indices; 32-bit indices cannot hold it");
            // The host's copy of the mesh so far must fit in memory.
            require_memory(std::size_t(v_end * 24 + t_end * 12), "volume", "its mesh");
            const std::uint64_t slab_vertices = v_end - v_begin, slab_triangles = t_end - t_begin;
            const std::uint64_t vertex_bytes = slab_vertices * 6 * sizeof(float),
                                index_bytes = slab_triangles * 3 * sizeof(std::uint32_t);
            if (vertex_bytes > limit || index_bytes > limit) {
                if (sp.k1 - sp.k0 == 1) throw Error("one z-plane's mesh is too large for this device's storage buffers");
                planes_per_slab = std::max<std::uint64_t>(1, (sp.k1 - sp.k0) / 2);  // retry the slab, thinner
                continue;
            }
            ensure(vertices_, vertex_bytes, VK_BUFFER_USAGE_VERTEX_BUFFER_BIT);
            ensure(indices_, index_bytes, VK_BUFFER_USAGE_INDEX_BUFFER_BIT);
            const bool mapped = vertices_.data() && indices_.data();
            if (!mapped) ensure(readback_, vertex_bytes + index_bytes, 0, MemoryUse::readback);

            // GENERATE.
            pc.ext_base = {std::uint32_t(base[0]), std::uint32_t(base[1])};
            pc.out_base = {std::uint32_t(v_begin), std::uint32_t(t_begin)};
            context_.submit_and_wait([&](VkCommandBuffer cmd) {
                submission_barrier(cmd);
                if (timestamps_) vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, timestamps_, 3);
                record_point_pass(cmd, point_pipeline(method, true), samples, pc, sp.k1 - sp.k0);
                if (timestamps_) vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, timestamps_, 4);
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
            if (timestamps_) {
                std::uint64_t ts[5];
                VKISO_VK_CHECK(vkGetQueryPoolResults(context_.device(), timestamps_, 0, 5, sizeof ts, ts, sizeof ts[0],
                                                     VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT));
                t.classify_s += double(ts[1] - ts[0]) * ts_period;
                t.scan_s += double(ts[2] - ts[1]) * ts_period;
                t.generate_s += double(ts[4] - ts[3]) * ts_period;
            }

            const auto t1 = Clock::now();
            if (!mapped) readback_.invalidate();
            const float* v = mapped ? vertices_.as<float>() : readback_.as<float>();
            const auto* idx = mapped ? indices_.as<std::uint8_t>() : readback_.as<std::uint8_t>() + vertex_bytes;
            mesh.positions.resize(v_end);
            mesh.normals.resize(v_end);
            for (std::uint64_t i = 0; i < slab_vertices; ++i) {
                std::memcpy(&mesh.positions[v_begin + i], v + 6 * i, 12);
                std::memcpy(&mesh.normals[v_begin + i], v + 6 * i + 3, 12);
            }
            mesh.indices.resize(3 * t_end);
            if (index_bytes) std::memcpy(mesh.indices.data() + 3 * t_begin, idx, index_bytes);
            t.readback_s += seconds_since(t1);
        } catch (const OutOfDeviceMemory& e) {
            // A full device: free what the slab held and try thinner slabs.
            release_slab_buffers();
            if (sp.k1 - sp.k0 == 1)
                throw Error(std::string("volume: not enough device memory for a slab of one z-plane (") + e.what() + ")");
            planes_per_slab = std::max<std::uint64_t>(1, (sp.k1 - sp.k0) / 2);
            continue;
        }
        ++t.slabs;
        k0 = sp.k1;
    }
    t.total_s = seconds_since(start);
    if (times) *times = t;
    return mesh;
}

}  // namespace vkiso::gpu
