// SCAN: an exclusive prefix sum of uvec2 counts, in place, reduce-then-scan
// over levels of VKISO_SCAN_BLOCK elements (scan_blocks.comp, scan_add.comp).
// Level 0 is the data; level L+1 holds the block totals of level L. Down the
// levels each block is scanned; back up, the scanned totals are added in.
//
// Each level's element count and dispatch come from a Work block
// (config.h), written by the host or by an earlier pass on the device, so a
// scan can be recorded before its size is known. Several independent scans
// ("instances") keep their own block totals.
#pragma once

#include "pass.hpp"

#include <array>
#include <vector>

namespace vkiso::gpu {

class Scan {
public:
    // `texels`: read each level through a texel view (on a CPU device,
    // where that is faster) wherever its elements fit one.
    Scan(Context& context, const PipelineCache& cache, std::uint32_t instances, bool texels);

    // Readies `instance` for at most `max_count` elements of `data`, sized by
    // `work`: its block totals are allocated and its sets bound. Between
    // submissions only. `data` is a storage and uniform texel buffer.
    void prepare(std::uint32_t instance, const Buffer& data, const Buffer& work, std::uint64_t max_count);
    void record(VkCommandBuffer cmd, std::uint32_t instance, const Buffer& work);
    // Whether prepare() readies instances for texel reads from now on.
    void set_texels(bool texels) { texels_ = texels; }
    // The Work block of a scan of `count` elements, for a host-sized scan.
    static Work host_work(std::uint64_t count);
    std::size_t pipelines_built() const { return blocks_.pipelines_built() + add_.pipelines_built(); }
    void release_buffers();

private:
    Context& context_;
    Pass blocks_, add_;  // each with a descriptor set per instance and level
    std::vector<Bindings> bindings_;  // per instance and level: the level, its block totals and the Work block
    std::vector<std::array<Buffer, VKISO_SCAN_LEVELS>> sums_;
    std::vector<std::array<BufferView, VKISO_SCAN_LEVELS>> views_;  // of each level's data (after the sums: destroyed first)
    std::vector<std::uint32_t> levels_;
    std::vector<char> reads_texels_;  // per instance
    bool texels_;
};

}  // namespace vkiso::gpu
