// Constants and the push-constant block shared by src/gpu and shaders/:
// written once, included by both the C++ and the GLSL.
#ifndef VKISO_GPU_CONFIG_H
#define VKISO_GPU_CONFIG_H

// Invocations per workgroup for the per-point passes (classify, generate):
// 64 fills two NVIDIA warps or eight lavapipe subgroups of 8.
#define VKISO_POINT_GROUP 64
// Invocations per workgroup of the scan, and elements each one scans: 128 is
// all Vulkan guarantees (maxComputeWorkGroupInvocations); a block of 1024
// keeps three levels enough for 2^30 points and every loop short (lavapipe
// stops shader loops after ~65,535 iterations).
#define VKISO_SCAN_GROUP 128
#define VKISO_SCAN_PER_INVOCATION 8
#define VKISO_SCAN_BLOCK (VKISO_SCAN_GROUP * VKISO_SCAN_PER_INVOCATION)
// The scan's shared memory: a uint and a uvec2 per possible subgroup.
#define VKISO_SCAN_SHARED_BYTES (VKISO_SCAN_GROUP * 12)
// Dispatches wider than this are folded into a second dimension
// (maxComputeWorkGroupCount[0] is at least 65,535 everywhere).
#define VKISO_MAX_GROUPS_X 32768

// Descriptor bindings, one set.
#define VKISO_BINDING_SAMPLES 0   // float per sample of the slab's sample planes
#define VKISO_BINDING_CUT 1       // uint per point of the extended planes: bit s = slot s cut
#define VKISO_BINDING_PREFIX 2    // uvec2 per point (+1): (vertices, triangles), scanned in place
#define VKISO_BINDING_VERTICES 3  // 6 floats per vertex: position, normal (the PLY layout)
#define VKISO_BINDING_INDICES 4   // 3 uints per triangle
#define VKISO_BINDING_INDIRECT 5  // one VkDrawIndexedIndirectCommand (5 uints)
#define VKISO_BINDING_TABLES 6    // the case tables (tables::kGpuTables)
#define VKISO_POINT_BINDINGS 7
// The scan's own set: the level being scanned and its block totals.
#define VKISO_SCAN_BINDING_DATA 0
#define VKISO_SCAN_BINDING_SUMS 1

// Method ids, as the shaders are compiled per method (-DVKISO_METHOD=...).
#define VKISO_METHOD_MC 0
#define VKISO_METHOD_MT5 1
#define VKISO_METHOD_MT6 2
#define VKISO_METHOD_CCL 3

#ifdef __cplusplus
#include <cstdint>
namespace vkiso::gpu {
using uint = std::uint32_t;
struct vec4 { float x, y, z, w; };
struct uvec2 { std::uint32_t x, y; };
#define VKISO_STRUCT struct
#else
#define VKISO_STRUCT struct
#endif

// Where a slab sits in the grid. Planes are z = k. The slab's own points are
// those of planes [own_begin, own_end); classification and the scan cover
// the extended planes [ext_begin, ext_end) (one more on each side where the
// grid has them), because triangles refer to vertices owned by neighbouring
// points; samples cover [sample_begin, ...).
VKISO_STRUCT PointPass {
    vec4 origin;       // xyz
    vec4 spacing;      // xyz
    uint nx, ny, nz;   // the whole grid
    uint sample_begin;
    uint ext_begin, ext_end;
    uint own_begin, own_end;
    uvec2 ext_base;    // global (vertex, triangle) ids before the first extended point
    uvec2 out_base;    // global ids of the first vertex and triangle this slab writes
    float iso;
};

VKISO_STRUCT ScanPass {
    uint count;  // elements of this level
};

#ifdef __cplusplus
}  // namespace vkiso::gpu
#endif
#undef VKISO_STRUCT
#endif
