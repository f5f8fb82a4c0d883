#include "scan.hpp"

#include <vkiso/spirv.hpp>

#include <algorithm>
#include <cstddef>
#include <string>
#include <vector>

namespace vkiso::gpu {

namespace {

std::uint64_t blocks_of(std::uint64_t count) { return (count + VKISO_SCAN_BLOCK - 1) / VKISO_SCAN_BLOCK; }

constexpr VkBufferUsageFlags kSumsUsage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_UNIFORM_TEXEL_BUFFER_BIT;

}  // namespace

Scan::Scan(Context& context, const PipelineCache& cache, std::uint32_t instances, bool texels)
    : context_(context),
      blocks_(context, cache, spirv::scan_blocks, sizeof(ScanPass), 0, instances * VKISO_SCAN_LEVELS),
      add_(context, cache, spirv::scan_add, sizeof(ScanPass), 0, instances * VKISO_SCAN_LEVELS),
      bindings_(instances * VKISO_SCAN_LEVELS),
      sums_(instances),
      views_(instances),
      levels_(instances, 0),
      reads_texels_(instances, 0),
      texels_(texels) {
    blocks_.pipeline({VKISO_SAMPLE_F32, texels});
    add_.pipeline({VKISO_SAMPLE_F32, texels});
}

Work Scan::host_work(std::uint64_t count) {
    Work w{};
    for (int level = 0; level < VKISO_SCAN_LEVELS; ++level) {
        w.scan_count[level] = std::uint32_t(count);
        count = blocks_of(count);
        w.scan[level] = folded(count);
    }
    return w;
}

void Scan::prepare(std::uint32_t instance, const Buffer& data, const Buffer& work, std::uint64_t max_count) {
    std::vector<std::uint64_t> counts{max_count};
    while (counts.back() > VKISO_SCAN_BLOCK) counts.push_back(blocks_of(counts.back()));
    if (counts.size() > std::size_t(VKISO_SCAN_LEVELS))
        throw Error("scan of " + std::to_string(max_count) + " elements needs more than " +
                    std::to_string(VKISO_SCAN_LEVELS) + " levels");
    levels_[instance] = std::uint32_t(counts.size());
    // Every level's data as texels (the shaders index them with ints), read
    // so only where the largest level fits a view.
    const VkDeviceSize most = texel_elements(context_);
    reads_texels_[instance] = texels_ && max_count <= most;
    auto& sums = sums_[instance];
    auto& views = views_[instance];
    for (std::size_t level = 0; level < counts.size(); ++level) {
        const VkDeviceSize bytes = blocks_of(counts[level]) * sizeof(uvec2);
        if (!sums[level].handle() || sums[level].size() < bytes) sums[level] = Buffer(context_, bytes, kSumsUsage);
        const Buffer& level_data = level == 0 ? data : sums[level - 1];
        views[level] = make_view(context_.device(), level_data.handle(), VK_FORMAT_R32G32_UINT,
                                 std::min<VkDeviceSize>(level_data.size() / sizeof(uvec2), most) * sizeof(uvec2));
        Bindings& b = bindings_[instance * VKISO_SCAN_LEVELS + level];
        b.set(VKISO_SCAN_BINDING_DATA, level_data);
        b.set(VKISO_SCAN_BINDING_SUMS, sums[level]);
        b.set(VKISO_SCAN_BINDING_WORK, work);
        b.set(VKISO_SCAN_BINDING_DATA_TEXELS, views[level].get());
    }
}

void Scan::record(VkCommandBuffer cmd, std::uint32_t instance, const Buffer& work) {
    const std::uint32_t levels = levels_[instance];
    auto run_level = [&](Pass& pass, std::uint32_t level) {
        const ScanPass sp{level};
        const std::uint32_t set = instance * VKISO_SCAN_LEVELS + level;
        pass.record(cmd, bindings_[set], &sp, Groups::from(work, offsetof(Work, scan) + level * sizeof(Dispatch)),
                    {VKISO_SAMPLE_F32, reads_texels_[instance] != 0}, set);
        compute_barrier(cmd);
    };
    for (std::uint32_t level = 0; level < levels; ++level) run_level(blocks_, level);
    for (std::uint32_t level = levels - 1; level-- > 0;) run_level(add_, level);
}

void Scan::release_buffers() {
    for (Bindings& b : bindings_) b = {};
    for (auto& views : views_)
        for (BufferView& v : views) v = {};
    for (auto& sums : sums_)
        for (Buffer& b : sums) b = {};
}

}  // namespace vkiso::gpu
