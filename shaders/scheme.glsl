// What the per-point passes share: the method's tables, the slots a point
// owns (mirrors Walk::emit_vertices) and the cases of what it triangulates
// (mirrors Walk::triangulate and mc_triangles).
#ifndef VKISO_SCHEME_GLSL
#define VKISO_SCHEME_GLSL

#include "lattice.glsl"
#include "vkiso/tables.glsl"

// Whether lattice point 2p + offset is inside. (A per-invocation cache of
// these answers was measured slower on lavapipe: private arrays indexed at
// run time live in memory there.)
bool inside_near(ivec3 p, ivec3 offset) { return lattice_inside(2 * p + offset); }

bool has_cell(ivec3 p) { return p.x < int(pc.nx) - 1 && p.y < int(pc.ny) - 1 && p.z < int(pc.nz) - 1; }

#if VKISO_METHOD == VKISO_METHOD_MC
#include "mc.glsl"
#elif VKISO_METHOD == VKISO_METHOD_MT5
#include "mt5.glsl"
#elif VKISO_METHOD == VKISO_METHOD_MT6
#include "mt6.glsl"
#elif VKISO_METHOD == VKISO_METHOD_CCL
#include "ccl.glsl"
#else
#error "VKISO_METHOD must be one of VKISO_METHOD_*"
#endif

// Whether slot s of grid point p exists and the surface cuts it.
bool slot_cut(ivec3 p, int s) {
    if (SLOT_EVEN_ONLY(s) && ((p.x + p.y + p.z) & 1) != 0) return false;
    if (!lattice_exists(2 * p + SLOT_A(s)) || !lattice_exists(2 * p + SLOT_B(s))) return false;
    return inside_near(p, SLOT_A(s)) != inside_near(p, SLOT_B(s));
}

uint cut_mask(ivec3 p) {
    uint mask = 0u;
    for (int s = 0; s < SLOT_COUNT; ++s)
        if (slot_cut(p, s)) mask |= 1u << s;
    return mask;
}

// A packed edge reference (see generate_tables.cpp): owner offset + 1 in two
// bits per axis, then the slot.
ivec3 ref_owner(int ref) { return ivec3(ref & 3, (ref >> 2) & 3, (ref >> 4) & 3) - 1; }
int ref_slot(int ref) { return ref >> 6; }

#if VKISO_METHOD != VKISO_METHOD_MC
int tet_case(ivec3 p, int t) {
    int index = 0;
    for (int v = 0; v < 4; ++v)
        if (inside_near(p, TET_VERTEX(t, v))) index |= 1 << v;
    return index;
}
#endif

uint triangle_count(ivec3 p) {
#if VKISO_METHOD == VKISO_METHOD_MC
    return has_cell(p) ? uint(kMcTriangleCount(mc_case(p))) : 0u;
#else
    int first[3];
    const int runs = tet_runs(p, first);
    uint count = 0u;
    for (int r = 0; r < runs; ++r)
        for (int t = first[r]; t < first[r] + TETS_PER_RUN; ++t) count += uint(kTetTriangleCount(tet_case(p, t)));
    return count;
#endif
}

#endif
