#version 460
// BRICKS, the coarse level of the min/max structure, once per volume after
// NEIGHBOURHOOD: for each brick of the sample planes (VKISO_BRICK
// consecutive segments of one plane), the range of its segments'
// neighbourhoods, written after them in the same buffer. SELECT tests a
// brick first and reads its segments only where the brick may hold surface.
//
// One invocation per brick, in a plain loop, as RANGES: no barrier.
#extension GL_GOOGLE_include_directive : require
#define VKISO_WRITES_BRICKS
#include "select.glsl"

layout(local_size_x = VKISO_POINT_GROUP) in;

void main() {
    const uint brick = group_index() * VKISO_POINT_GROUP + gl_LocalInvocationID.x;
    const uint planes = pc.sample_end - pc.sample_begin;
    if (brick >= planes * bricks_per_plane()) return;
    const uint first = brick_first_segment(brick), end = brick_end_segment(brick);
    const float inf = uintBitsToFloat(0x7f800000u);
    vec2 r = vec2(inf, -inf);
    for (uint i = first; i < end; ++i) {
        const vec2 q = neighbourhood_at(i);
        r = vec2(min(r.x, q.x), max(r.y, q.y));
    }
    neighbourhood[first_brick_range() + brick] = r;
}
