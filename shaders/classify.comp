#version 460
// CLASSIFY: for each point of the extended planes, which of its slots the
// surface cuts and how many triangles it owns. Counts land in `prefix`, which
// the scan then turns into write offsets in place.
#extension GL_GOOGLE_include_directive : require
#include "scheme.glsl"

layout(local_size_x = VKISO_POINT_GROUP) in;

void main() {
    const uint id = dispatch_index();
    if (id > pc.point_count) return;
    if (id == pc.point_count) {  // the scan's extra element: after it, the totals
        prefix[id] = uvec2(0u);
        return;
    }
    const uint plane = pc.nx * pc.ny;
    const ivec3 p = ivec3(id % pc.nx, (id / pc.nx) % pc.ny, pc.ext_begin + id / plane);
    const Near near = near_points(p);
    const uint mask = cut_mask(p, near);
    cut[id] = mask;
    prefix[id] = uvec2(uint(bitCount(mask)), triangle_count(p, near));
}
