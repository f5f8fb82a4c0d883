// Marching Tetrahedra, six per cell around the body diagonal from corner 0 to
// corner 7, the same in every cell. Mirrors reference/mt6.cpp.
#define SLOT_A(s) kMt6SlotA(s)
#define SLOT_B(s) kMt6SlotB(s)
#define CUT_MASK(exists, inside, odd) kMt6CutMask(exists, inside, odd)
#define NEAR_EXISTS(p) kMt6NearExists(p)
#define NEAR_INSIDE(p, exists) kMt6NearInside(p, exists)
#define NEAR_INSIDE_AFTER(p, exists, before) kMt6NearInsideAfter(p, exists, before)
#define NEAR_INSIDE_BEFORE(p, exists) kMt6NearInsideBefore(p, exists)
#define TET_TRIANGLE_REF(t, c, k) kMt6TetTriangleRefs((t) * 96 + (c) * 6 + (k))
#define TET_POINTS(t) kMt6TetPoints(t)
#define RUN_TRIANGLES(inside) kMt6RunTriangles(inside)
#define TETS_PER_RUN kMt6TetsPerRun
#define MAX_RUNS 1

int tet_runs(ivec3 p, out int first[3]) {
    if (!has_cell(p)) return 0;
    first[0] = 0;
    return 1;
}
