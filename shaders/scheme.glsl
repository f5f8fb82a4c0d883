// What the per-point passes share: the method's tables, the slots a point
// owns (mirrors Walk::emit_vertices) and the cases of what it triangulates
// (mirrors Walk::triangulate and the cube methods' <method>_triangles).
#ifndef VKISO_SCHEME_GLSL
#define VKISO_SCHEME_GLSL

#include "lattice.glsl"
#include "vkiso/tables.glsl"

bool has_cell(ivec3 p) { return p.x < int(pc.nx) - 1 && p.y < int(pc.ny) - 1 && p.z < int(pc.nz) - 1; }

// The method's own file, shaders/<method>.glsl (the list is generated).
#include "vkiso/method_scheme.glsl"
#ifdef VKISO_LABELS
#include "labels.glsl"
#endif

// Which of the lattice points near grid point p (the generator numbers them
// per method) exist and are inside: worked out once per point, then every
// slot and tetrahedron reads its answer from the bits. (Asking per slot and
// per tetrahedron recomputes cell centres dozens of times, and llvmpipe pays
// for a branch whether or not a lane takes it.)
struct Near {
    uint exists;
    uint inside;
};
Near near_points(ivec3 p) {
    Near near;
    near.exists = NEAR_EXISTS(p);
    near.inside = NEAR_INSIDE(p, near.exists);
    return near;
}
// The same for grid point p, given `before`, its x-neighbour p - (1, 0, 0)'s:
// the near points they share are not read again. near_points_before(p) is
// what of `before` that takes, for a p whose neighbour was not classified.
Near near_points_after(ivec3 p, Near before) {
    Near near;
    near.exists = NEAR_EXISTS(p);
    near.inside = NEAR_INSIDE_AFTER(p, near.exists, before.inside);
    return near;
}
Near near_points_before(ivec3 p) {
    Near before;
    before.exists = 0u;  // (not read)
    before.inside = NEAR_INSIDE_BEFORE(p, NEAR_EXISTS(p));
    return before;
}

// Mirrors Walk::emit_vertices: the slots of grid point p that exist and
// the surface cuts, a bit each.
uint cut_mask(ivec3 p, Near near) {
    const bool odd = ((p.x + p.y + p.z + int(pc.first_plane)) & 1) != 0;  // the grid's parity
    return CUT_MASK(near.exists, near.inside, odd);
}

// A point's cut word (the first of its point words): its cut slots, and
// for a cube method above them (from bit 8: MC has 3 slots) the cell's cube
// case, which CLASSIFY finds for the count and GENERATE would otherwise read
// eight corners again for. (vertex_id counts only the bits below a slot.)
#if VKISO_KIND == VKISO_KIND_CUBE
const uint kCutCaseShift = 8u, kCutSlotBits = (1u << kCutCaseShift) - 1u;
#elif VKISO_NEAR_IN_CUT_WORD != 0
// For MT5 and MT6 the near points' inside bits, from bit 16, which
// GENERATE's tetrahedra would otherwise read again (VKISO_NEAR_IN_CUT_WORD:
// slots and near points fit 16 bits each).
const uint kCutNearShift = 16u, kCutSlotBits = (1u << kCutNearShift) - 1u;
#else
const uint kCutSlotBits = 0xffffffffu;  // CCL's 32 slots fill the word
#endif

// A packed edge reference (pack_ref, src/tables/generator.hpp): owner offset + 1 in two
// bits per axis, then the slot.
ivec3 ref_owner(int ref) { return ivec3(ref & 3, (ref >> 2) & 3, (ref >> 4) & 3) - 1; }
int ref_slot(int ref) { return ref >> 6; }

#if VKISO_KIND == VKISO_KIND_TETRAHEDRA
// Mirrors Walk::triangulate: the 16-case index of tetrahedron t, from
// the inside bits of its corners (a byte each of TET_POINTS).
int tet_case(Near near, int t) {
    const uint points = uint(TET_POINTS(t));
    uint index = 0u;
    for (uint v = 0u; v < 4u; ++v) index |= ((near.inside >> ((points >> (8u * v)) & 31u)) & 1u) << v;
    return int(index);
}
#endif

// The triangles grid point p owns, and what CLASSIFY keeps of them above
// the slots in its `cut` word.
struct Owned {
    uint triangles;
    uint cut_extras;
};
Owned owned_triangles(ivec3 p, Near near) {
#if defined(VKISO_LABELS)
    // The label cut's entry in place of the case (entry 0, case 0's, has no
    // triangles), or where it needs the cell's values the case, for
    // CLASSIFY to decide after its turns (cut_deferred, deferred_owned).
    const uint c = has_cell(p) ? uint(CUBE_CASE(near.inside)) : 0u;
    if (label_cut_needs_values(c)) return Owned(0u, c << kCutCaseShift);
    const int e = label_cut_of_case(c);
    return Owned(uint(label_triangle_count(e)), uint(e) << kCutCaseShift);
#elif VKISO_KIND == VKISO_KIND_CUBE  // (mc33: mc's case here; CLASSIFY then decides the cells mc33_may_differ names, deferred_owned)
    const int c = has_cell(p) ? CUBE_CASE(near.inside) : 0;  // case 0 has no triangles
    return Owned(uint(CUBE_TRIANGLE_COUNT(c)), uint(c) << kCutCaseShift);
#else
    int first[3];
    const int runs = tet_runs(p, first);
    const uvec2 run_triangles = RUN_TRIANGLES(near.inside);  // of every run, four bits each
    uint count = 0u;
    for (int r = 0; r < runs; ++r) {
        const uint k = uint(first[r] / TETS_PER_RUN);
        count += ((k < 8u ? run_triangles.x : run_triangles.y) >> (4u * (k & 7u))) & 15u;
    }
#if VKISO_NEAR_IN_CUT_WORD != 0
    return Owned(count, near.inside << kCutNearShift);
#else
    return Owned(count, 0u);
#endif
#endif
}

// Cuts decided from the cell's values, not its case alone: mc33's where a
// face or the interior may be ambiguous, a label map's where the cell holds
// more than the label. owned_triangles leaves such a cell's case in its cut
// word (cut_deferred says which, by the case), and CLASSIFY decides them after its turns
// (deferred_owned): one call site, not one in each unrolled turn.
#if defined(VKISO_MC33) || defined(VKISO_LABELS)
#define VKISO_DEFERRED_CUTS 1
bool cut_deferred(uint c) {
#if defined(VKISO_MC33)
    return mc33_may_differ(int(c));
#else
    return label_cut_needs_values(c);
#endif
}
// What grid point p, whose cell of case c cut_deferred names, owns: for
// mc33 mc's case, or from 256 on mc33's table cell and its interior vertex
// as slot 3; for a label map the label cut's entry.
Owned deferred_owned(ivec3 p, uint c) {
#if defined(VKISO_MC33)
    const int cell = mc33_cell(p, int(c));
    if (cell < 0) return Owned(uint(CUBE_TRIANGLE_COUNT(int(c))), c << kCutCaseShift);
    return Owned(uint(mc33_triangle_count(cell)),
                 uint(256 + cell) << kCutCaseShift | (mc33_has_centre(cell) ? 1u << kMc33CentreSlot : 0u));
#else
    const int e = label_cut(p, c);
    return Owned(uint(label_triangle_count(e)), uint(e) << kCutCaseShift);
#endif
}
#endif

#endif
