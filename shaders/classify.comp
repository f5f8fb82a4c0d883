#version 460
// CLASSIFY: for each point of an active segment, which of its slots the
// surface cuts and how many triangles it owns. Counts land in `prefix`, which
// the scan then turns into write offsets in place; the points that own any
// are listed in `surface`.
#extension GL_GOOGLE_include_directive : require
#extension GL_KHR_shader_subgroup_basic : require
#extension GL_KHR_shader_subgroup_arithmetic : require
#include "scheme.glsl"

layout(local_size_x = VKISO_SEGMENT) in;

void main() {
    const uint rank = group_index();
    if (rank >= work.active_segments) {  // past the last active segment
        // The workgroup after it (COMPACT dispatches one more) zeroes the
        // element after the last point, which the scan turns into the
        // totals. (Here, not in COMPACT, so that the host can size `prefix`
        // by the active segments in between.)
        if (rank == work.active_segments && gl_LocalInvocationID.x == 0u) prefix[rank * VKISO_SEGMENT] = uvec2(0u);
        return;
    }
    const uint id = rank * VKISO_SEGMENT + gl_LocalInvocationID.x;
    ivec3 p;
    if (!segment_point(list_at(rank), gl_LocalInvocationID.x, p)) {  // past the end of the row: owns nothing
        cut[id] = 0u;
        prefix[id] = uvec2(0u);
        return;
    }
    const Near near = near_points(p);
    const uint mask = cut_mask(p, near);
    const Owned owned = owned_triangles(p, near);
    const uint triangles = owned.triangles;
    cut[id] = mask | owned.cut_extras;
    prefix[id] = uvec2(uint(bitCount(mask)), triangles);
    // GENERATE runs over the points that write something, a few in a
    // hundred of an active segment's: whole lanes of them rather than
    // segments of mostly idle lanes (llvmpipe runs a loop's body for all
    // lanes of a SIMD vector where one takes it). In no order: each point
    // writes at offsets the scan gives it. One atomic a subgroup: llvmpipe
    // does a lane's atomic one lane after another. (Subgroup operations
    // count the invocations still active, whatever the subgroup's size.)
    if (pc.generate_listed == 0u) return;
    const uint owns = mask != 0u || triangles != 0u ? 1u : 0u;
    const uint before = subgroupExclusiveAdd(owns), owners = subgroupAdd(owns);
    uint first = 0u;
    if (subgroupElect() && owners != 0u) first = atomicAdd(work.surface_points, owners);
    first = subgroupMax(first);  // the elected invocation's; every other holds 0
    if (owns != 0u) surface[first + before] = id;
}
