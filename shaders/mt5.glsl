// Marching Tetrahedra, five per cell, the split alternating with the parity
// of i+j+k. Mirrors reference/mt5.cpp.
#define MAX_RUNS 1

// The runs of consecutive tetrahedra grid point p owns; returns how many.
int tet_runs(ivec3 p, out int first[3]) {
    if (!has_cell(p)) return 0;
    first[0] = ((p.x + p.y + p.z + int(pc.first_plane)) & 1) * TETS_PER_RUN;  // the grid's parity
    return 1;
}
