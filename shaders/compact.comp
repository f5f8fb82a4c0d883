#version 460
// COMPACT: after the scan of SELECT's flags, each active segment writes its
// id at its rank, so the list keeps grid order (and with it the reference's
// order of vertices and triangles). The first invocation sizes the passes
// that follow: their dispatches and the scan's counts go into Work, read by
// vkCmdDispatchIndirect, so no count returns to the host (GENERATE's
// dispatch is TOTALS's).
#extension GL_GOOGLE_include_directive : require
#include "bindings.glsl"

layout(local_size_x = VKISO_POINT_GROUP) in;

void main() {
    const uint segment = group_index() * VKISO_POINT_GROUP + gl_LocalInvocationID.x;
    const uint n = extended_segments();
    if (segment < n && segment_rank[segment + 1u].x != segment_rank[segment].x) {
        const uint row = segment / pc.segments;
        ActiveSegment a;
        a.x0 = (segment - row * pc.segments) * VKISO_SEGMENT;
        a.y = row % pc.ny;
        a.z = pc.ext_begin + row / pc.ny;
        a.id = segment;
        list[segment_rank[segment].x] = a;
    }
    if (segment != 0u) return;

    const uint total = segment_rank[n].x;
    work.active_segments = total;
    work.classify = folded(total + 1u);  // and one workgroup more: classify.comp says why
    const uint per_plane = pc.ny * pc.segments;
    const uint first = segment_rank[(pc.own_begin - pc.ext_begin) * per_plane].x;
    work.generate_first = first;
    work.generate_count = segment_rank[(pc.own_end - pc.ext_begin) * per_plane].x - first;
    work.surface_points = 0u;  // CLASSIFY lists them; TOTALS sizes GENERATE by them
    // The points' scan: every point of the active segments, then the totals.
    uint count = total * VKISO_SEGMENT + 1u;
    for (int level = 0; level < VKISO_SCAN_LEVELS; ++level) {
        work.scan_count[level] = count;
        count = (count + VKISO_SCAN_BLOCK - 1u) / VKISO_SCAN_BLOCK;
        work.scan[level] = folded(count);
    }
}
