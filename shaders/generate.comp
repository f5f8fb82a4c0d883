#version 460
// GENERATE: each point CLASSIFY listed in an active segment of the part's
// own planes writes its vertices (PASS 1 of the reference) and its
// triangles (PASS 2) at its segment's offsets from the scan plus what the
// segment's points before it own, so every vertex and triangle lands where
// the reference puts it, in whatever order the points run.
#extension GL_GOOGLE_include_directive : require
#include "scheme.glsl"

// Workgroups as wide as CLASSIFY's (classify.comp), of kSegments active
// segments each (one on a GPU, eight on llvmpipe's usual subgroups of 8):
// their invocations take the segments' listed points in turns, one
// segment's after the other's. (On a sparse surface a segment lists two
// or three points, and llvmpipe runs a turn of its SIMD vector whatever
// few lanes have a point.)
layout(local_size_x = VKISO_SEGMENT, local_size_x_id = VKISO_SPEC_POINT_LANES) in;
const uint kSegments = VKISO_GENERATE_SEGMENTS(gl_WorkGroupSize.x);

// Two floats a store: llvmpipe stores a storage buffer lane by lane, once per store.
layout(std430, binding = VKISO_BINDING_VERTICES) writeonly buffer Vertices { vec2 vertices[]; };
layout(std430, binding = VKISO_BINDING_INDICES) writeonly buffer Indices { uint indices[]; };

// Mirrors Walk::vertex: the id of the vertex on slot `ref` of a neighbour.
// The neighbour owns a cut slot, so its segment is active (select.comp).
uint vertex_id(ivec3 p, int ref) {
    uint rank;
    const uint q = point_slot(p + ref_owner(ref), rank);
    const uvec2 words = point_words_at(q);
    const uint below = words.x & ((1u << ref_slot(ref)) - 1u);
    return pc.ext_base.x + segment_prefix_at(rank).x + unpack_counts(words.y).x + uint(bitCount(below));
}

void generate(uint rank, ActiveSegment segment, uint listed);

// The listed points of the part's active segment `nth`.
uint writers_of(uint nth) { return surface_at((work.generate_first + nth) * VKISO_SEGMENT) >> kWritersShift & kWritersBits; }

void main() {
    const uint first = group_index() * kSegments;
    if (first >= work.generate_count) return;  // past the end of a folded dispatch
    const uint segments = min(kSegments, work.generate_count - first);
    uint writers = 0u;
    for (uint g = 0u; g < segments; ++g) writers += writers_of(first + g);
    // Loops, so that a last turn and a group of segments with no writing
    // point cost nothing past their listed points.
    for (uint k = gl_LocalInvocationID.x; k < writers; k += gl_WorkGroupSize.x) {
        uint nth = first, before = 0u;  // the segment of the group's k-th listed point, and its listed points before it
        for (uint n = writers_of(nth); k >= before + n; n = writers_of(nth)) {
            before += n;
            ++nth;
        }
        const uint rank = work.generate_first + nth;
        generate(rank, list_at(rank), surface_at(rank * VKISO_SEGMENT + k - before));
    }
}

// The point of active segment `rank` whose word of `surface` is `listed`.
void generate(uint rank, ActiveSegment segment, uint listed) {
    const uint place = listed & kWriterPlaceBits;
    ivec3 p;
    segment_point(segment, place, p);  // (a listed point is inside the row)
    const uint e = rank * VKISO_SEGMENT + place;
    const uvec2 words = point_words_at(e);
    const uint word = words.x;
    const uint mask = word & kCutSlotBits;

    const uvec2 before = segment_prefix_at(rank) + unpack_counts(words.y);
    uint v = pc.ext_base.x + before.x - pc.out_base.x;
    // Set bits only, lowest first (the reference's slot order): a loop that
    // ends when every lane is done, so empty points cost nothing.
    // Past the buffers' capacity nothing is written (TOTALS reports it).
#if VKISO_SLOTS_FROM_POINT != 0
    // Every slot runs from p (MC, MT5, MT6): p's value, position and
    // gradient once, not once a vertex.
    const float fp = lattice_value(2 * p);
    const vec3 at_p = lattice_position(2 * p), gp = lattice_gradient(2 * p);
#endif
    for (uint left = mask; left != 0u && v < pc.vertex_capacity; left &= left - 1u) {
        const int s = findLSB(left);
        vec3 position, normal;
#if VKISO_SLOTS_FROM_POINT != 0
        interpolate_from(fp, at_p, gp, 2 * p + SLOT_B(s), position, normal);
#else
        interpolate(2 * p + SLOT_A(s), 2 * p + SLOT_B(s), position, normal);
#endif
        vertices[3 * v + 0] = position.xy;
        vertices[3 * v + 1] = vec2(position.z, normal.x);
        vertices[3 * v + 2] = normal.yz;
        ++v;
    }

    uint w = 3u * (pc.ext_base.y + before.y - pc.out_base.y);
    // Only a point that owns triangles triangulates: a loop of at most one
    // turn rather than an if, because llvmpipe skips a loop no lane enters
    // but runs an if's body for every lane.
    // Indices go in whole triangles, and index_capacity is a multiple of 3.
    const uint owned_triangles = listed >> kOwnedShift;
    for (uint owned = w + 3u * owned_triangles <= pc.index_capacity ? owned_triangles : 0u; owned != 0u; owned = 0u) {
#if VKISO_METHOD == VKISO_METHOD_MC
        // The cube's case as CLASSIFY found it (scheme.glsl, owned_triangles),
        // and the owned triangles are its kMcTriangleCount.
        const int c = int(word >> kCutCaseShift);
        int refs = 0;
        for (int k = 0; k < 3 * int(owned); ++k) {
            // A word of four references every fourth index (a loop, not an
            // if: the same turn for every lane, and skipped by all three others).
            for (bool next = (k & 3) == 0; next; next = false) refs = kMcTriangleRefs(4 * c + (k >> 2));
            indices[w++] = vertex_id(p, (refs >> (8 * (k & 3))) & 0xff);
        }
#else
        int first[3];
        const int runs = tet_runs(p, first);
#if VKISO_NEAR_IN_CUT_WORD != 0
        const Near near = Near(0u, word >> kCutNearShift);  // as CLASSIFY found them (tet_case reads `inside` only)
#else
        const Near near = near_points(p);
#endif
        for (int r = 0; r < runs; ++r)
            for (int t = first[r]; t < first[r] + TETS_PER_RUN; ++t) {
                const int c = tet_case(near, t), n = 3 * int(kTetTriangleCount(uint(c)));
                for (int k = 0; k < n; ++k) indices[w++] = vertex_id(p, TET_TRIANGLE_REF(t, c, k));
            }
#endif
    }
}
