// SMOOTH: Taubin smoothing of a mesh that stays on the device (a
// gpu::DrawTarget that Extractor::record wrote), the same bytes as
// vkiso::smooth_taubin on lavapipe. Its passes, in the order they run:
//
//   PLAN     the counts from the target's status word; the dispatches
//   COUNT    per triangle: each vertex's neighbour and triangle slots (atomics)
//   BOUNDS   per vertex: the mesh's box, the grid faces each vertex is on
//   SCAN     the slots into row starts (the extractor's scan)
//   FILL     per triangle: the rows (atomics, in no fixed order)
//   ROWS     per vertex: each row sorted (the CPU's canonical order, by
//            index), neighbours made distinct and kept as smooth.cpp keeps
//            them; the first iterate
//   STEP     per vertex, 2 x iterations: a Jacobi step of lambda, then mu,
//            from one iterate into the other (ping-pong)
//   or SINC  per vertex, a pass per term of the windowed-sinc filter's
//            Chebyshev sum (three iterates in a ring, and the sum)
//   STORE    per vertex: the positions back into the target, grid faces restored
//   NORMALS  per vertex: recomputed from the smoothed triangles
//
// Everything is sized on the device: nothing comes back to the host.
#pragma once

#include "pass.hpp"
#include "scan.hpp"

#include <vkiso/gpu.hpp>

#include <vector>

namespace vkiso::gpu {

class Smoother {
public:
    // Throws vkiso::Error where the context's device has no shaderFloat64
    // enabled (DeviceInfo::float64): call before making a Smoother.
    static void check_device(const Context& context);
    Smoother(Context& context, const PipelineCache& cache);
    void record(VkCommandBuffer cmd, const DrawTarget& target, const TaubinOptions& options, const GridFaces* faces);
    void record(VkCommandBuffer cmd, const DrawTarget& target, const SincOptions& options, const GridFaces* faces);

private:
    // PLAN to ROWS, with `factors` (the doubles the steps read) uploaded.
    void record_rows(VkCommandBuffer cmd, const DrawTarget& target, const std::vector<double>& factors, const GridFaces* faces);
    // STORE of iterate `from`, then NORMALS.
    void record_store(VkCommandBuffer cmd, std::uint32_t from);
    void check(VkCommandBuffer cmd, const DrawTarget& target) const;
    // Working buffers for a target of `vertices` and `triangles` at most.
    void ensure(std::uint64_t vertices, std::uint64_t triangles);

    Context& context_;
    Pass plan_, count_, bounds_, fill_, rows_, step_, sinc_, store_, normals_;
    Scan scan_;
    Bindings bindings_;
    std::uint64_t vertex_room_ = 0, triangle_room_ = 0;
    Buffer work_, counts_, filled_, neighbours_, around_, faces_, positions_, params_, bounds_box_;
    Buffer factors_, factors_upload_;
    std::size_t factor_room_ = 0;
};

}  // namespace vkiso::gpu
