// Slab planning: how many z-planes one slab of the GPU path may own. Pure
// arithmetic on the device's limits, so it can be tested for any device.
#pragma once

#include <vkiso/vkiso.hpp>

#include <cstdint>
#include <string>

namespace vkiso::gpu {

// The most vertices and triangles one grid point can own (the reference's
// PASS 1 and PASS 2): its slots, and two triangles per tetrahedron it owns.
struct PerPoint {
    std::uint64_t vertices, triangles;
};
PerPoint per_point_maximum(Method m);

// What bounds a slab on a device.
struct SlabLimits {
    std::uint64_t binding_bytes = 0;    // the largest storage binding vkiso uses
    std::uint64_t max_groups_y = 0;     // maxComputeWorkGroupCount[1], which folded dispatches use
    std::uint64_t max_slab_points = 0;  // a test's cap on a slab's extended points (0: none)
};

// A slab's planes: those it owns [k0, k1), those it classifies and scans
// [e0, e1) (one more on each side: triangles name vertices owned one plane
// away) and those it reads samples from [s0, s1) (three more: CCL's
// face-centre slot reaches the centre below, whose gradient reaches two on).
struct SlabPlanes {
    std::uint64_t k0, k1, e0, e1, s0, s1;
};
SlabPlanes slab_planes(std::uint64_t k0, std::uint64_t k1, std::uint64_t nz);

// Points a row holds in the sparse passes: nx, rounded up to whole segments.
std::uint64_t padded_row(std::uint64_t nx);

// Which points a slab's per-point buffers (point words, the surface list)
// hold: every point of its segments (record(), where nothing
// comes back before CLASSIFY), or only those of its active spans (run(),
// which keeps them within a binding by the count SELECT returns).
enum class PointBuffers { every_point, active_points };

// The most z-planes one slab may own for an nx x ny grid of samples of
// `sample_bytes` and `method`, at least 1: its samples fit in one binding,
// and so do its point words (per point of whole segments; for
// active_points, those of a slab of one plane only) and its list of active
// spans (room for all), no 32-bit sum of the scan can wrap (nor three
// indices a triangle), and its segments can be dispatched. Throws vkiso::Error naming the bound when not even one plane
// fits (`device` names the device in the message). `most_triangles`, where
// not 0, is what one point owns at most in place of the method's (a label
// map's cells: label_cuts.hpp).
std::uint64_t max_planes_per_slab(const SlabLimits& limits, std::uint64_t nx, std::uint64_t ny, Method method,
                                  const std::string& device, std::uint64_t sample_bytes = 4,
                                  PointBuffers buffers = PointBuffers::every_point, std::uint64_t most_triangles = 0);

// A point of a slab's active spans holds its point words (its cut word
// and its batch's counts before it, 8 bytes) and a place in the surface
// list (4) while the slab is extracted (and each batch of 64 its scanned
// counts, 8 bytes).
constexpr std::uint64_t kWorkingBytesPerPoint = 12;

// The z-planes the next slab should own for its per-point buffers (the
// point words and surface list, 12 bytes a point of its active spans) to stay
// within `working_bytes`, where its extended planes hold `active_per_plane`
// of their `counted` points in active spans (what the slabs so far
// measured; 0 before any). Taken as at least a sixty-fourth of `counted`
// (a point a segment), so a slab is at most 64 times as thick as one that
// assumes every point active: one whose surface is denser than its plan
// allows is planned again by its own count (Engine::run), which costs its
// SELECT, and each slab costs lavapipe a few round trips and a dozen
// dispatches. Within [1, most].
std::uint64_t planes_within(std::uint64_t working_bytes, std::uint64_t counted, double active_per_plane, std::uint64_t most);

}  // namespace vkiso::gpu
