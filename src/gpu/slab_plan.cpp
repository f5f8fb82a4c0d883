#include "slab_plan.hpp"

#include <config.h>
#include <vkiso/tables.hpp>

#include <algorithm>
#include <cmath>
#include <iterator>

namespace vkiso::gpu {

PerPoint per_point_maximum(Method m) {
    if (std::size_t(m) >= kMethodCount) throw Error("invalid method");
    return {tables::kMethodSlots[std::size_t(m)].size(), std::uint64_t(tables::kMethodMaxTriangles[std::size_t(m)])};
}

SlabPlanes slab_planes(std::uint64_t k0, std::uint64_t k1, std::uint64_t nz) {
    return {k0, k1, k0 > 0 ? k0 - 1 : 0, std::min(nz, k1 + 1), k0 >= 3 ? k0 - 3 : 0, std::min(nz, k1 + 3)};
}

std::uint64_t padded_row(std::uint64_t nx) { return (nx + VKISO_SEGMENT - 1) / VKISO_SEGMENT * VKISO_SEGMENT; }

std::uint64_t max_planes_per_slab(const SlabLimits& limits, std::uint64_t nx, std::uint64_t ny, Method method,
                                  const std::string& device, std::uint64_t sample_bytes, PointBuffers buffers,
                                  std::uint64_t most_triangles) {
    const std::uint64_t plane = nx * ny, binding = limits.binding_bytes;
    const std::uint64_t counted = padded_row(nx) * ny;  // points a plane holds in the counts
    const std::uint64_t segments = counted / VKISO_SEGMENT;
    PerPoint most = per_point_maximum(method);
    if (most_triangles) most.triangles = most_triangles;
    // Each bound in planes a slab may own: owning P planes, it scans up to
    // P + 2 planes (plus one element for the totals) and reads P + 6.
    const std::int64_t words_fit = std::int64_t(binding / 8 / counted) - 2;
    const struct {
        const char* what;
        std::int64_t planes;
    } bounds[] = {
        {"the point words (8 bytes a point) must fit in one storage binding",
         buffers == PointBuffers::every_point || words_fit < 1 ? words_fit : INT64_MAX},
        // (COMPACT lists every span the slab's extended planes hold, where
        // all are active: 16 bytes a span of 8 points.)
        {"the list of active spans (2 bytes a point) must fit in one storage binding",
         std::int64_t(binding / (sizeof(ActiveSpan) / VKISO_SPAN) / counted) - 2},
        {sample_bytes == 1   ? "the samples (1 byte each) must fit in one storage binding"
         : sample_bytes == 2 ? "the samples (2 bytes each) must fit in one storage binding"
                             : "the samples (4 bytes each) must fit in one storage binding",
         std::int64_t(binding / sample_bytes / plane) - 6},
        {"no 32-bit sum of the scan may wrap",
         std::int64_t(std::uint64_t(UINT32_MAX) / std::max(most.vertices, 3 * most.triangles) / counted) - 2},
        {"the segments must be dispatchable (maxComputeWorkGroupCount[1])",
         std::int64_t(std::uint64_t(VKISO_MAX_GROUPS_X) * limits.max_groups_y / segments) - 2},
        {"the test's cap on points per slab must hold",
         limits.max_slab_points ? std::int64_t(limits.max_slab_points / plane) - 2 : INT64_MAX},
    };
    const auto tightest = std::min_element(std::begin(bounds), std::end(bounds),
                                           [](const auto& a, const auto& b) { return a.planes < b.planes; });
    if (tightest->planes < 1)
        throw Error("volume: a z-plane of " + std::to_string(nx) + "x" + std::to_string(ny) + " samples is too large for '" +
                    device + "': a slab of one plane scans 3 planes and reads 7, and " + tightest->what +
                    " (storage binding: " + std::to_string(binding) + " bytes)");
    return std::uint64_t(tightest->planes);
}

std::uint64_t planes_within(std::uint64_t working_bytes, std::uint64_t counted, double active_per_plane, std::uint64_t most) {
    const double points = std::max(active_per_plane, double(counted) / VKISO_SEGMENT);
    const double planes = std::floor(double(working_bytes) / (double(kWorkingBytesPerPoint) * std::max(points, 1.0))) - 2;
    return std::clamp<std::uint64_t>(planes < 1 ? 1 : planes > double(most) ? most : std::uint64_t(planes), 1, std::max<std::uint64_t>(most, 1));
}

}  // namespace vkiso::gpu
