// Marching Tetrahedra, five per cell, the split alternating with the parity
// of i+j+k. Mirrors reference/mt5.cpp.
#define SLOT_A(s) kMt5SlotA(s)
#define SLOT_B(s) kMt5SlotB(s)
#define CUT_MASK(exists, inside, odd) kMt5CutMask(exists, inside, odd)
#define NEAR_EXISTS(p) kMt5NearExists(p)
#define NEAR_INSIDE(p, exists) kMt5NearInside(p, exists)
#define NEAR_INSIDE_AFTER(p, exists, before) kMt5NearInsideAfter(p, exists, before)
#define NEAR_INSIDE_BEFORE(p, exists) kMt5NearInsideBefore(p, exists)
#define TET_TRIANGLE_REF(t, c, k) kMt5TetTriangleRefs((t) * 96 + (c) * 6 + (k))
#define TET_POINTS(t) kMt5TetPoints(t)
#define RUN_TRIANGLES(inside) kMt5RunTriangles(inside)
#define TETS_PER_RUN kMt5TetsPerRun
#define MAX_RUNS 1

// The runs of consecutive tetrahedra grid point p owns; returns how many.
int tet_runs(ivec3 p, out int first[3]) {
    if (!has_cell(p)) return 0;
    first[0] = ((p.x + p.y + p.z + int(pc.first_plane)) & 1) * TETS_PER_RUN;  // the grid's parity
    return 1;
}
