// Marching Cubes: the 256-case table on each cell. Mirrors reference/mc.cpp.
#define SLOT_A(s) kMcSlotA(s)
#define SLOT_B(s) kMcSlotB(s)
#define CUT_MASK(exists, inside, odd) kMcCutMask(exists, inside, odd)
#define NEAR_EXISTS(p) kMcNearExists(p)
#define NEAR_INSIDE(p, exists) kMcNearInside(p, exists)
#define NEAR_INSIDE_AFTER(p, exists, before) kMcNearInsideAfter(p, exists, before)
#define NEAR_INSIDE_BEFORE(p, exists) kMcNearInsideBefore(p, exists)

// The cube's case, bit c for corner c inside (the index of mc_triangles in reference/mc.cpp),
// its triangles' count, and their packed edge references four to a word (tables.glsl).
#define CUBE_CASE(inside) kMcCubeCase(inside)
#define CUBE_TRIANGLE_COUNT(c) kMcTriangleCount(c)
#define CUBE_TRIANGLE_REFS(i) kMcTriangleRefs(i)
