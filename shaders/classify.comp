#version 460
// CLASSIFY: for each point of a batch (VKISO_BATCH_SPANS active spans of
// the list), which of its slots the surface cuts and how many triangles it
// owns. The batch's points that own any are listed in `surface`, for
// GENERATE to run over, each with its words (its cut word, and what the
// batch's points before it own); the batch's own total goes to
// `batch_prefix`, which the scan then turns into where each batch writes.
// (A scan over every point cost lavapipe more than CLASSIFY on a sparse
// surface.)
#extension GL_GOOGLE_include_directive : require
#extension GL_KHR_shader_subgroup_basic : require
#extension GL_KHR_shader_subgroup_arithmetic : require
#include "scheme.glsl"

// A workgroup per batch, of VKISO_SPEC_POINT_LANES invocations
// (point_lanes in src/gpu/extractor.cpp says how many: the batch's points
// at once on a GPU, one subgroup on a CPU device). Each takes kTurns
// consecutive points of the batch in turn, so that its points that write
// come in grid order: on a CPU device a span's (or more).
layout(local_size_x = VKISO_SEGMENT, local_size_x_id = VKISO_SPEC_POINT_LANES) in;
const uint kTurns = VKISO_SEGMENT / gl_WorkGroupSize.x;
const uint kMostTurns = VKISO_SEGMENT / 2u;  // (at least two lanes: point_lanes)

// Each subgroup's writing points and their packed counts, where a workgroup
// has several.
shared uvec2 subgroup_sums[VKISO_SEGMENT];

// Whether turn j starts a span: the first turn, and where a lane takes
// more than a span. (Known when the loop is unrolled.)
bool starts_span(uint j) { return j == 0u || (kTurns > VKISO_SPAN && j % VKISO_SPAN == 0u); }

// What turn j found of this invocation's point, in the span whose first
// point is `first` (where `live`: not past the last active span): its cut word, and its
// vertices and triangles (pack_counts), zero where it writes nothing; bit j
// of `pending` where its cut awaits the cell's values (decide_deferred_turns).
// `near` holds the near points' bits of the turn before's point and then
// its own: a turn that starts a span finds those of its x-neighbour first
// (near_points_before), as the span before it in the list need not be
// its neighbour.
uvec2 classify_turn(ivec3 first, bool live, uint j, inout Near near, inout uint pending) {
    ivec3 p;
    // Past the last span or the end of the row (and so is every later turn of the span): owns nothing.
    if (!live || !span_point(first, (gl_LocalInvocationID.x * kTurns + j) % VKISO_SPAN, p)) return uvec2(0u);
    if (starts_span(j)) near = near_points_before(p);
    near = near_points_after(p, near);
    const uint mask = cut_mask(p, near);
    const Owned owned = owned_triangles(p, near);
#if defined(VKISO_DEFERRED_CUTS)
    pending |= (cut_deferred(has_cell(p) ? uint(CUBE_CASE(near.inside)) : 0u) ? 1u : 0u) << j;
#endif
    // (mc33's interior vertex is a slot of the extras: counted with the cut ones.)
    return uvec2(mask | owned.cut_extras, pack_counts(uint(bitCount((mask | owned.cut_extras) & kCutSlotBits)), owned.triangles));
}

#if defined(VKISO_DEFERRED_CUTS)
// The cuts of the turns that need the cell's values (`pending`, whose
// `found` holds the case: owned_triangles), after every turn has run: a
// vector then runs the decision as often as its busiest lane needs it, not
// once for every turn where any lane does, from one call site.
void decide_deferred_turns(uint batch, uint pending, inout uvec2 found[kMostTurns]) {
    for (uint left = pending; left != 0u; left &= left - 1u) {
        const uint j = uint(findLSB(left));
        const uint start = kTurns > VKISO_SPAN ? j - j % VKISO_SPAN : 0u;
        const ivec3 first = span_first_point(list_at(span_of_place(batch, gl_LocalInvocationID.x * kTurns + start)));
        ivec3 p;
        span_point(first, (gl_LocalInvocationID.x * kTurns + j) % VKISO_SPAN, p);
        const uint mask = found[j].x & kCutSlotBits;
        const Owned owned = deferred_owned(p, found[j].x >> kCutCaseShift);
        found[j] = uvec2(mask | owned.cut_extras, pack_counts(uint(bitCount((mask | owned.cut_extras) & kCutSlotBits)), owned.triangles));
    }
}
#endif

void main() {
    const uint batch = group_index();
    const uint listed_spans = work.active_spans, batches = VKISO_BATCHES_OF(listed_spans);
    if (batch >= batches) {  // past the last batch
        // The workgroup after it (COMPACT dispatches one more) zeroes the
        // element after the last batch, which the scan turns into the
        // totals. (Here, not in COMPACT, so that the host can size
        // `batch_prefix` by the batches in between.)
        if (batch == batches && gl_LocalInvocationID.x == 0u) batch_prefix[batch] = uvec2(0u);
        return;
    }
    // Each turn's point is the x+1 neighbour of the turn before's within a
    // span, whose near points it partly shares (near_points_after). What
    // the turns found waits in registers until the invocation knows where
    // its points go.
    Near near = Near(0u, 0u);
    ivec3 span_first = ivec3(0);
    bool live = false;
    uvec2 found[kMostTurns];
    uint writing_turns = 0u, counts = 0u;  // bit j: the point of turn j writes; what they own, packed
    uint pending = 0u;                      // bit j: turn j's cut awaits its cell's values (deferred_owned)
    for (uint j = 0u; j < kTurns; ++j) {
        if (starts_span(j)) {
            const uint rank = span_of_place(batch, gl_LocalInvocationID.x * kTurns + j);
            live = rank < listed_spans;
            span_first = span_first_point(list_at(rank));  // (inside the buffer, which has room for every span of the extended planes: whole batches)
        }
        found[j] = classify_turn(span_first, live, j, near, pending);
    }
#if defined(VKISO_DEFERRED_CUTS)
    decide_deferred_turns(batch, pending, found);
#endif
    for (uint j = 0u; j < kTurns; ++j) {
        writing_turns |= (found[j].y != 0u ? 1u : 0u) << j;
        counts += found[j].y;
    }

    // The batch's writing points and counts before this invocation's,
    // and in all. (Packed counts add as pairs: neither half can carry.)
    uvec2 before = subgroupExclusiveAdd(uvec2(uint(bitCount(writing_turns)), counts));
    uvec2 whole = subgroupAdd(uvec2(uint(bitCount(writing_turns)), counts));
    if (gl_NumSubgroups > 1u) {  // (the same for the whole workgroup)
        if (subgroupElect()) subgroup_sums[gl_SubgroupID] = whole;
        barrier();
        whole = uvec2(0u);
        for (uint s = 0u; s < gl_NumSubgroups; ++s) {
            const uvec2 n = subgroup_sums[s];
            if (s < gl_SubgroupID) before += n;
            whole += n;
        }
    }
    const uint first = batch * VKISO_SEGMENT;
    if (gl_LocalInvocationID.x == 0u) {
        batch_prefix[batch] = unpack_counts(whole.y);
        if (whole.x == 0u) surface[first] = 0u;
    }
    // The writing points, by their place in the batch and in grid order,
    // from the batch's first element of `surface` on, the first also
    // with their number (kWritersShift). GENERATE runs over them: about
    // one point in five of a batch on ch2, and on llvmpipe a SIMD vector
    // runs a loop's body for all its lanes where one takes it. Only they
    // have point words (bindings.glsl). (A single list of every batch's
    // writing points, in no order, took an atomic from every subgroup,
    // each moving a cache line between the cores, and GENERATE's parts
    // each ran over all of it.)
    uint listed = before.x, run = before.y;
    for (uint left = writing_turns; left != 0u; left &= left - 1u, ++listed) {
        const uint j = kTurns == 1u ? 0u : uint(findLSB(left));
        const uint place = gl_LocalInvocationID.x * kTurns + j;
        point_words[first + place] = uvec2(found[j].x, run);
        run += found[j].y;
        surface[first + listed] = place | unpack_counts(found[j].y).y << kOwnedShift | (listed == 0u ? whole.x << kWritersShift : 0u);
    }
}
