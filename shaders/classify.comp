#version 460
// CLASSIFY: for each point of an active segment, which of its slots the
// surface cuts and how many triangles it owns. The segment's points that
// own any are listed in `surface`, for GENERATE to run over, each with its
// words (its cut word, and what the segment's points before it own); the
// segment's own total goes to `segment_prefix`, which the scan then turns
// into where each segment writes. (A scan over every point cost lavapipe
// more than CLASSIFY on a sparse surface.)
#extension GL_GOOGLE_include_directive : require
#extension GL_KHR_shader_subgroup_basic : require
#extension GL_KHR_shader_subgroup_arithmetic : require
#include "scheme.glsl"

// A workgroup per active segment, of VKISO_SPEC_POINT_LANES invocations
// (point_lanes in src/gpu/extractor.cpp says how many: the segment's
// points at once on a GPU, one subgroup on a CPU device). Each takes
// kTurns consecutive points in turn, so that its points that write come
// in grid order.
layout(local_size_x = VKISO_SEGMENT, local_size_x_id = VKISO_SPEC_POINT_LANES) in;
const uint kTurns = VKISO_SEGMENT / gl_WorkGroupSize.x;
const uint kMostTurns = VKISO_SEGMENT / 2u;  // (at least two lanes: point_lanes)

// Each subgroup's writing points and their packed counts, where a workgroup
// has several.
shared uvec2 subgroup_sums[VKISO_SEGMENT];

// What turn j found of this invocation's point: its cut word, and its
// vertices and triangles (pack_counts), zero where it writes nothing. `near`
// holds the near points' bits of the turn before's point (for turn 0,
// near_points_before) and then its own.
uvec2 classify_turn(ActiveSegment segment, uint j, inout Near near) {
    ivec3 p;
    // Past the end of the row (and so is every later turn): owns nothing.
    if (!segment_point(segment, gl_LocalInvocationID.x * kTurns + j, p)) return uvec2(0u);
    near = near_points_after(p, near);
    const uint mask = cut_mask(p, near);
    const Owned owned = owned_triangles(p, near);
    return uvec2(mask | owned.cut_extras, pack_counts(uint(bitCount(mask)), owned.triangles));
}

void main() {
    const uint rank = group_index();
    if (rank >= work.active_segments) {  // past the last active segment
        // The workgroup after it (COMPACT dispatches one more) zeroes the
        // element after the last segment, which the scan turns into the
        // totals. (Here, not in COMPACT, so that the host can size
        // `segment_prefix` by the active segments in between.)
        if (rank == work.active_segments && gl_LocalInvocationID.x == 0u) segment_prefix[rank] = uvec2(0u);
        return;
    }
    const ActiveSegment segment = list_at(rank);
    // Each turn's point is the x+1 neighbour of the turn before's, whose
    // near points it partly shares (near_points_after). What the turns found
    // waits in registers until the invocation knows where its points go.
    ivec3 p0;
    Near near = segment_point(segment, gl_LocalInvocationID.x * kTurns, p0) ? near_points_before(p0) : Near(0u, 0u);
    uvec2 found[kMostTurns];
    uint writing_turns = 0u, counts = 0u;  // bit j: the point of turn j writes; what they own, packed
    for (uint j = 0u; j < kTurns; ++j) {
        found[j] = classify_turn(segment, j, near);
        writing_turns |= (found[j].y != 0u ? 1u : 0u) << j;
        counts += found[j].y;
    }

    // The segment's writing points and counts before this invocation's,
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
    const uint first = rank * VKISO_SEGMENT;
    if (gl_LocalInvocationID.x == 0u) {
        segment_prefix[rank] = unpack_counts(whole.y);
        if (whole.x == 0u) surface[first] = 0u;
    }
    // The writing points, by their place in the segment and in grid order,
    // from the segment's first element of `surface` on, the first also
    // with their number (kWritersShift). GENERATE runs over them: about
    // one point in ten of an active segment on ch2, and on llvmpipe a
    // SIMD vector runs a loop's body for all its lanes where one takes it.
    // Only they have point words (bindings.glsl). (A single list of every
    // segment's writing points, in no order, took an atomic from every
    // subgroup, each moving a cache line between the cores, and
    // GENERATE's parts each ran over all of it.)
    uint listed = before.x, run = before.y;
    for (uint left = writing_turns; left != 0u; left &= left - 1u, ++listed) {
        const uint j = kTurns == 1u ? 0u : uint(findLSB(left));
        const uint place = gl_LocalInvocationID.x * kTurns + j;
        point_words[first + place] = uvec2(found[j].x, run);
        run += found[j].y;
        surface[first + listed] = place | unpack_counts(found[j].y).y << kOwnedShift | (listed == 0u ? whole.x << kWritersShift : 0u);
    }
}
