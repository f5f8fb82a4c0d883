#version 460
// CLASSIFY: for each point of an active segment, which of its slots the
// surface cuts and how many triangles it owns. Counts land in `prefix`, which
// the scan then turns into write offsets in place (COMPACT zeroed the extra
// element after the last point, which becomes the totals).
#extension GL_GOOGLE_include_directive : require
#include "scheme.glsl"

layout(local_size_x = VKISO_SEGMENT) in;

void main() {
    const uint rank = group_index();
    if (rank >= work.active_segments) return;  // past the end of a folded dispatch
    const uint id = rank * VKISO_SEGMENT + gl_LocalInvocationID.x;
    ivec3 p;
    if (!segment_point(list[rank], gl_LocalInvocationID.x, p)) {  // past the end of the row: owns nothing
        cut[id] = 0u;
        prefix[id] = uvec2(0u);
        return;
    }
    const Near near = near_points(p);
    const uint mask = cut_mask(p, near);
    cut[id] = mask;
    prefix[id] = uvec2(uint(bitCount(mask)), triangle_count(p, near));
}
