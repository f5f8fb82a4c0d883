#version 460
// COMPACT: after the scan of SELECT's counts, each brick lists its active
// spans from its rank on, in order, so the list keeps grid order (and
// with it the reference's order of vertices and triangles), and notes each
// active segment's first span's place in the list beside SELECT's mask of
// its spans (segment_rank, which GENERATE looks a vertex's owner up in).
// The first invocation sizes the passes that follow: their dispatches and
// the scan's counts go into Work, read by vkCmdDispatchIndirect, so no
// count returns to the host.
#extension GL_GOOGLE_include_directive : require
#include "select.glsl"

layout(local_size_x = VKISO_POINT_GROUP) in;
// GENERATE's workgroup width (generate.comp), which its dispatch is sized by.
layout(constant_id = VKISO_SPEC_POINT_LANES) const uint POINT_LANES = VKISO_SEGMENT;

void main() {
    const uint brick = group_index() * VKISO_POINT_GROUP + gl_LocalInvocationID.x;
    const uint n = extended_bricks();
    if (brick < n && brick_rank[brick + 1u].x != brick_rank[brick].x) {
        uint rank = brick_rank[brick].x;
        for (uint s = brick_first_segment(brick); s < brick_end_segment(brick); ++s) {
            if (!may_hold_surface(segment_range(s))) continue;  // as SELECT counted
            const uint spans = segment_rank[s].y;
            segment_rank[s].x = rank;
            const uint row = s / pc.segments, x0 = (s - row * pc.segments) * VKISO_SEGMENT;
            const uint y = row % pc.ny, z = pc.ext_begin + row / pc.ny;
            for (uint left = spans; left != 0u; left &= left - 1u)
                list[rank++] = uvec4(x0 + uint(findLSB(left)) * VKISO_SPAN, y, z, 0u);  // (an ActiveSpan)
        }
    }
    if (brick != 0u) return;

    const uint total = brick_rank[n].x, batches = VKISO_BATCHES_OF(total);
    work.active_spans = total;
    work.classify = folded(batches + 1u);  // and one workgroup more: classify.comp says why
    const uint per_plane = bricks_per_plane();
    const uint first = brick_rank[(pc.own_begin - pc.ext_begin) * per_plane].x;
    work.generate_first = first;
    work.generate_count = brick_rank[(pc.own_end - pc.ext_begin) * per_plane].x - first;
    const uint per_group = VKISO_GENERATE_BATCHES(POINT_LANES);
    // Where the host does not size it (Engine::record): the batches that
    // hold the own planes' spans.
    const uint own_batches = VKISO_BATCHES_HOLDING(first, work.generate_count);
    work.generate = folded((own_batches + per_group - 1u) / per_group);
    // The batches' scan: every batch, then the totals.
    uint count = batches + 1u;
    for (int level = 0; level < VKISO_SCAN_LEVELS; ++level) {
        work.scan_count[level] = count;
        count = (count + VKISO_SCAN_BLOCK - 1u) / VKISO_SCAN_BLOCK;
        work.scan[level] = folded(count);
    }
}
