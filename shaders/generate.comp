#version 460
// GENERATE: each point CLASSIFY listed in an active span of the part's
// own planes writes its vertices (PASS 1 of the reference) and its
// triangles (PASS 2) at its batch's offsets from the scan plus what the
// batch's points before it own, so every vertex and triangle lands where
// the reference puts it, in whatever order the points run.
#extension GL_GOOGLE_include_directive : require
#include "scheme.glsl"

// Workgroups as wide as CLASSIFY's (classify.comp), of kBatches batches
// each (one on a GPU, eight on llvmpipe's usual subgroups of 8): their
// invocations take the batches' listed points in turns, one batch's after
// the other's. (On a sparse surface a batch lists a dozen points, and
// llvmpipe runs a turn of its SIMD vector whatever few lanes have a point.)
// The part's spans (Work's generate_first and generate_count) need not
// start or end a batch: a point of another part's span is left to it.
layout(local_size_x = VKISO_SEGMENT, local_size_x_id = VKISO_SPEC_POINT_LANES) in;
const uint kBatches = VKISO_GENERATE_BATCHES(gl_WorkGroupSize.x);

// Two floats a store: llvmpipe stores a storage buffer lane by lane, once per store.
layout(std430, binding = VKISO_BINDING_VERTICES) writeonly buffer Vertices { vec2 vertices[]; };
layout(std430, binding = VKISO_BINDING_INDICES) writeonly buffer Indices { uint indices[]; };

// Mirrors Walk::vertex: the id of the vertex on slot `ref` of a neighbour.
// The neighbour owns a cut slot, so its span is active (select.comp).
uint vertex_id(ivec3 p, int ref) {
    uint batch;
    const uint q = point_slot(p + ref_owner(ref), batch);
    const uvec2 words = point_words_at(q);
    const uint below = words.x & ((1u << ref_slot(ref)) - 1u);
    return pc.ext_base.x + batch_prefix_at(batch).x + unpack_counts(words.y).x + uint(bitCount(below));
}

void generate(uint batch, uint listed);

// The batches that hold the part's spans, from the first.
uint first_batch() { return work.generate_first / VKISO_BATCH_SPANS; }
uint part_batches() { return VKISO_BATCHES_HOLDING(work.generate_first, work.generate_count); }
// The listed points of the part's batch `nth`.
uint writers_of(uint nth) { return surface_at((first_batch() + nth) * VKISO_SEGMENT) >> kWritersShift & kWritersBits; }

void main() {
    const uint first = group_index() * kBatches, batches = part_batches();
    if (first >= batches) return;  // past the end of a folded dispatch
    const uint here = min(kBatches, batches - first);
    uint writers = 0u;
    for (uint g = 0u; g < here; ++g) writers += writers_of(first + g);
    // Loops, so that a last turn and a group of batches with no writing
    // point cost nothing past their listed points.
    for (uint k = gl_LocalInvocationID.x; k < writers; k += gl_WorkGroupSize.x) {
        uint nth = first, before = 0u;  // the batch of the group's k-th listed point, and its listed points before it
        for (uint n = writers_of(nth); k >= before + n; n = writers_of(nth)) {
            before += n;
            ++nth;
        }
        const uint batch = first_batch() + nth;
        generate(batch, surface_at(batch * VKISO_SEGMENT + k - before));
    }
}

// The point of batch `batch` whose word of `surface` is `listed`.
void generate(uint batch, uint listed) {
    const uint place = listed & kWriterPlaceBits;
    const uint span = span_of_place(batch, place);
    if (span < work.generate_first || span - work.generate_first >= work.generate_count) return;  // another part's
    ivec3 p;
    span_point(span_first_point(list_at(span)), place % VKISO_SPAN, p);  // (a listed point is inside the row)
    const uint e = batch * VKISO_SEGMENT + place;
    const uvec2 words = point_words_at(e);
    const uint word = words.x;
    const uint mask = word & kCutSlotBits;

    const uvec2 before = batch_prefix_at(batch) + unpack_counts(words.y);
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
#if defined(VKISO_MC33)
        // (Loops, not an if: llvmpipe runs an if's body for every lane.)
        const bool centre = s == int(kMc33CentreSlot);
        position = normal = vec3(0.0);
        for (bool go = centre; go; go = false) mc33_centre(p, position, normal);
        for (bool go = !centre; go; go = false) interpolate_from(fp, at_p, gp, 2 * p, 2 * p + SLOT_B(s), position, normal);
#elif VKISO_SLOTS_FROM_POINT != 0
        interpolate_from(fp, at_p, gp, 2 * p, 2 * p + SLOT_B(s), position, normal);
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
#if VKISO_KIND == VKISO_KIND_CUBE
        // The cube's case as CLASSIFY found it (scheme.glsl, owned_triangles),
        // and the owned triangles are its CUBE_TRIANGLE_COUNT.
        const int c = int(word >> kCutCaseShift);
        int refs = 0;
        for (int k = 0; k < 3 * int(owned); ++k) {
            // A word of four references every fourth index (a loop, not an
            // if: the same turn for every lane, and skipped by all three others).
#ifdef VKISO_LABELS
            for (bool next = (k & 3) == 0; next; next = false) refs = label_triangle_refs(c, k >> 2);  // (c: the label cut's entry)
#elif defined(VKISO_MC33)
            for (bool next = (k & 3) == 0; next; next = false)
                refs = c >= 256 ? mc33_triangle_refs(c - 256, k >> 2) : CUBE_TRIANGLE_REFS(4 * c + (k >> 2));
#else
            for (bool next = (k & 3) == 0; next; next = false) refs = CUBE_TRIANGLE_REFS(4 * c + (k >> 2));
#endif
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
