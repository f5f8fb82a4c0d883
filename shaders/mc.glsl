// Marching Cubes: the 256-case table on each cell. Mirrors reference/mc.cpp.
#define SLOT_COUNT kMcSlotCount
#define SLOT_A(s) kMcSlotA(s)
#define SLOT_B(s) kMcSlotB(s)
#define SLOT_EVEN_ONLY(s) kMcSlotEvenOnly(s)

int mc_case(ivec3 p) {
    int index = 0;
    for (int c = 0; c < 8; ++c)
        if (inside_near(p, 2 * ivec3(c & 1, (c >> 1) & 1, (c >> 2) & 1))) index |= 1 << c;
    return index;
}
