// Marching Cubes: the 256-case table on each cell. Mirrors reference/mc.cpp.
#define SLOT_COUNT kMcSlotCount
#define SLOT_A(s) kMcSlotA(s)
#define SLOT_B(s) kMcSlotB(s)
#define SLOT_EVEN_ONLY(s) kMcSlotEvenOnly(s)
#define SLOT_A_POINT(s) kMcSlotAPoint(s)
#define SLOT_B_POINT(s) kMcSlotBPoint(s)
#define NEAR_EXISTS(p) kMcNearExists(p)
#define NEAR_INSIDE(p, exists) kMcNearInside(p, exists)

int mc_case(uint inside) {
    int index = 0;
    for (int c = 0; c < 8; ++c)
        if (((inside >> kMcCornerPoint(c)) & 1u) != 0u) index |= 1 << c;
    return index;
}
