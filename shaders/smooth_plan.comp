#version 460
#extension GL_GOOGLE_include_directive : require
// SMOOTH, PLAN: the mesh's counts from its status word (none where it
// overflowed), and from them the dispatches of the passes after it and the
// levels of the counts' scan, as Scan::host_work computes them on the host.
#include "smooth.glsl"

Dispatch folded_groups(uint groups) {
    Dispatch d;
    d.x = min(groups, uint(VKISO_MAX_GROUPS_X));
    d.y = groups == 0u ? 1u : (groups + d.x - 1u) / d.x;
    d.z = groups == 0u ? 0u : 1u;
    d.pad = 0u;
    return d;
}

void main() {
    if (gl_GlobalInvocationID.x != 0u) return;
    const bool fits = status[0] == 0u;
    const uint nv = fits ? status[1] : 0u, nt = fits ? status[2] : 0u;
    work.vertex_count = nv;
    work.triangle_count = nt;
    work.vertices = folded_groups((nv + VKISO_SMOOTH_GROUP - 1u) / VKISO_SMOOTH_GROUP);
    work.triangles = folded_groups((nt + VKISO_SMOOTH_GROUP - 1u) / VKISO_SMOOTH_GROUP);
    uint count = nv;
    for (uint level = 0u; level < VKISO_SCAN_LEVELS; ++level) {
        work.scan.scan_count[level] = count;
        count = (count + VKISO_SCAN_BLOCK - 1u) / VKISO_SCAN_BLOCK;
        work.scan.scan[level] = folded_groups(count);
    }
}
