#version 460
// SELECT: which spans of the extended planes may hold surface, counted
// per brick. A grid point's slots and tetrahedra read lattice points whose
// samples lie from kNearSampleLow to kNearSampleHigh away on every axis (-1
// and 2: a CCL tetrahedron reaches the centre of the next cell up, the mean
// of its corners), so a segment is empty when every sample of its
// neighbourhood, that far around it on every axis, lies on one side of the
// iso-value. RANGES and NEIGHBOURHOOD have found each segment's range over
// that neighbourhood already, and BRICKS each brick's over its segments':
// a brick whose range lies on one side holds no active segment, and only
// the others read their segments' ranges; a segment that may hold surface
// reads its spans' steps over its neighbourhood rows (span_mask) and keeps
// their mask for COMPACT.
//
// The test keeps a margin (iso_low, iso_high: the host's select_margin)
// because a centre is a rounded mean, which may pass its largest corner by
// a few ulps. It only ever marks more segments active, never fewer.
#extension GL_GOOGLE_include_directive : require
#include "select.glsl"

layout(local_size_x = VKISO_POINT_GROUP) in;

void main() {
    const uint brick = group_index() * VKISO_POINT_GROUP + gl_LocalInvocationID.x;
    if (brick >= extended_bricks()) return;
    uint count = 0u;
    if (may_hold_surface(brick_range(brick))) {
        // The first segment's place in its row, and the row's place in its
        // plane (a brick's segments are of one plane): then counted on, not
        // divided for, segment by segment.
        const uint first = brick_first_segment(brick), row = first / pc.segments;
        uint x = first - row * pc.segments, j = row % pc.ny;
        const int k = int(row / pc.ny + pc.ext_begin - pc.sample_begin);
        for (uint s = first; s < brick_end_segment(brick); ++s) {
            if (may_hold_surface(segment_range(s))) {
                const uint spans = span_mask(x, int(j), k);
                segment_rank[s] = uvec2(0u, spans);  // (COMPACT writes the rank)
                count += uint(bitCount(spans));
            }
            if (++x == pc.segments) x = 0u, ++j;
        }
    }
    brick_rank[brick] = uvec2(count, 0u);
}
