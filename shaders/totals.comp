#version 460
// TOTALS: after the batches' scan, the vertices, triangles and active spans
// before each extended plane, which the host reads to place the slab's mesh
// and to run GENERATE over it in parts, and, at the
// end of the own planes, the draw of every triangle written so far and the
// status word (gpu::DrawStatus): whether the mesh outgrew its buffers.
#extension GL_GOOGLE_include_directive : require
#include "bindings.glsl"

layout(local_size_x = VKISO_POINT_GROUP) in;

layout(std430, binding = VKISO_BINDING_TOTALS) writeonly buffer Totals { PlaneTotals totals[]; };
layout(std430, binding = VKISO_BINDING_INDIRECT) writeonly buffer Indirect { uint indirect[5]; };
layout(std430, binding = VKISO_BINDING_STATUS) writeonly buffer Status { uint status[4]; };

// What the spans of span `span`'s batch before it own: a batch may hold
// the last spans of a plane and the first of the next. The first of the
// batch's writing points at or past `span` has it in its point words; with
// none, the batch's whole count.
uvec2 batch_before(uint span) {
    const uint batch = span / VKISO_BATCH_SPANS, first = batch * VKISO_SEGMENT;
    const uint place = (span % VKISO_BATCH_SPANS) * VKISO_SPAN;
    if (place == 0u) return uvec2(0u);
    const uint writers = surface[first] >> kWritersShift & kWritersBits;
    for (uint i = 0u; i < writers; ++i) {
        const uint at = surface[first + i] & kWriterPlaceBits;
        if (at >= place) return unpack_counts(point_words[first + at].y);
    }
    return batch_prefix[batch + 1u] - batch_prefix[batch];
}

void main() {
    const uint plane = gl_GlobalInvocationID.x;  // a boundary: 0 .. ext_end - ext_begin
    if (plane > pc.ext_end - pc.ext_begin) return;
    // Every point before the plane's first span belongs to an earlier
    // active span or to none (bricks do not straddle planes).
    const uint spans = brick_rank[plane * bricks_per_plane()].x;
    const uvec2 before = batch_prefix[spans / VKISO_BATCH_SPANS] + batch_before(spans);
    totals[plane] = PlaneTotals(before.x, before.y, spans, 0u);
    if (plane == pc.own_end - pc.ext_begin) {
        const uint vertices = pc.ext_base.x + before.x - pc.out_base.x;
        const uint triangles = pc.ext_base.y + before.y - pc.out_base.y;
        const bool overflow = vertices > pc.vertex_capacity || triangles > pc.index_capacity / 3u;
        status[0] = overflow ? 1u : 0u;
        status[1] = vertices;
        status[2] = triangles;
        status[3] = 0u;
        // Nothing to draw rather than triangles whose indices were not written.
        indirect[0] = overflow ? 0u : 3u * (pc.ext_base.y + before.y);
        indirect[1] = 1u;
        indirect[2] = 0u;
        indirect[3] = 0u;
        indirect[4] = 0u;
    }
}
