#version 460
// CLASSIFY: for each point of an active segment, which of its slots the
// surface cuts and how many triangles it owns. Counts land in `prefix`, which
// the scan then turns into write offsets in place; the segment's points that
// own any are listed in `surface`, for GENERATE to run over.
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

// Each subgroup's count of writing points, where a workgroup has several.
shared uint subgroup_writers[VKISO_SEGMENT];

// Turn j of the segment's points: this invocation's point of it, classified;
// 1 where it writes a vertex or a triangle. `near` holds the near points'
// bits of the turn before's point (for turn 0, near_points_before) and then
// its own.
uint classify_turn(uint rank, ActiveSegment segment, uint j, inout Near near) {
    const uint lane = gl_LocalInvocationID.x * kTurns + j, id = rank * VKISO_SEGMENT + lane;
    ivec3 p;
    if (!segment_point(segment, lane, p)) {  // past the end of the row (and so is every later turn): owns nothing
        cut[id] = 0u;
        prefix[id] = uvec2(0u);
        return 0u;
    }
    near = near_points_after(p, near);
    const uint mask = cut_mask(p, near);
    const Owned owned = owned_triangles(p, near);
    cut[id] = mask | owned.cut_extras;
    prefix[id] = uvec2(uint(bitCount(mask)), owned.triangles);
    return mask != 0u || owned.triangles != 0u ? 1u : 0u;
}

void main() {
    const uint rank = group_index();
    if (rank >= work.active_segments) {  // past the last active segment
        // The workgroup after it (COMPACT dispatches one more) zeroes the
        // element after the last point, which the scan turns into the
        // totals. (Here, not in COMPACT, so that the host can size `prefix`
        // by the active segments in between.)
        if (rank == work.active_segments && gl_LocalInvocationID.x == 0u) prefix[rank * VKISO_SEGMENT] = uvec2(0u);
        return;
    }
    const ActiveSegment segment = list_at(rank);
    // Bit j: the point of turn j writes a vertex or a triangle. Each turn's
    // point is the x+1 neighbour of the turn before's, whose near points it
    // partly shares (near_points_after).
    ivec3 p0;
    Near near = segment_point(segment, gl_LocalInvocationID.x * kTurns, p0) ? near_points_before(p0) : Near(0u, 0u);
    uint writing_turns = 0u;
    for (uint j = 0u; j < kTurns; ++j) writing_turns |= classify_turn(rank, segment, j, near) << j;

    // The segment's writing points, by their place in it and in grid order,
    // from the segment's first element of `surface` on; that element also
    // holds their number (kWritersShift). GENERATE runs over them: about
    // one point in ten of an active segment on ch2, and on llvmpipe a
    // SIMD vector runs a loop's body for all its lanes where one takes it.
    // (A single list of every segment's writing points, in no order, took
    // an atomic from every subgroup, each moving a cache line between the
    // cores, and GENERATE's parts each ran over all of it.)
    const uint writes = uint(bitCount(writing_turns));
    uint before = subgroupExclusiveAdd(writes), writers = subgroupAdd(writes);
    if (gl_NumSubgroups > 1u) {  // (the same for the whole workgroup)
        if (subgroupElect()) subgroup_writers[gl_SubgroupID] = writers;
        barrier();
        writers = 0u;
        for (uint s = 0u; s < gl_NumSubgroups; ++s) {
            const uint n = subgroup_writers[s];
            if (s < gl_SubgroupID) before += n;
            writers += n;
        }
    }
    const uint first = rank * VKISO_SEGMENT;
    if (writers == 0u && gl_LocalInvocationID.x == 0u) surface[first] = 0u;
    for (uint left = writing_turns; left != 0u; left &= left - 1u, ++before)
        surface[first + before] = gl_LocalInvocationID.x * kTurns + uint(findLSB(left)) | (before == 0u ? writers << kWritersShift : 0u);
}
