#version 460
// CLASSIFY: for each point of the extended planes, which of its slots the
// surface cuts and how many triangles it owns. Counts land in `prefix`, which
// the scan then turns into write offsets in place (the host zeroes the extra
// element after the last point, which becomes the totals).
#extension GL_GOOGLE_include_directive : require
#include "scheme.glsl"

layout(local_size_x = VKISO_POINT_GROUP) in;

void main() {
    ivec3 p;
    if (!dispatch_point(pc.ext_begin, p)) return;
    const uint id = uint(p.x) + pc.nx * (uint(p.y) + pc.ny * gl_GlobalInvocationID.z);
    const Near near = near_points(p);
    const uint mask = cut_mask(p, near);
    cut[id] = mask;
    prefix[id] = uvec2(uint(bitCount(mask)), triangle_count(p, near));
}
