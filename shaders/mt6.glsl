// Marching Tetrahedra, six per cell around the body diagonal from corner 0 to
// corner 7, the same in every cell. Mirrors reference/mt6.cpp.
#define MAX_RUNS 1

int tet_runs(ivec3 p, out int first[3]) {
    if (!has_cell(p)) return 0;
    first[0] = 0;
    return 1;
}
