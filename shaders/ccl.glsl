// The Centered Cubic Lattice: 4 tetrahedra per face, around the two cell
// centres (or a centre and the face centre on the grid's outer faces). Grid
// point p owns the three faces whose lowest corner it is. Mirrors
// reference/ccl.cpp.
#define MAX_RUNS 3

int tet_runs(ivec3 p, out int first[3]) {
    const ivec3 last = ivec3(pc.nx, pc.ny, pc.nz) - 1;
    // variant: 0 interior, 1 low outer face, 2 high outer face
    const ivec3 variant = ivec3(equal(p, ivec3(0))) + 2 * ivec3(equal(p, last)) * ivec3(notEqual(p, ivec3(0)));
    int runs = 0;
    if (p.y < last.y && p.z < last.z) first[runs++] = (0 * 3 + variant.x) * TETS_PER_RUN;
    if (p.z < last.z && p.x < last.x) first[runs++] = (1 * 3 + variant.y) * TETS_PER_RUN;
    if (p.x < last.x && p.y < last.y) first[runs++] = (2 * 3 + variant.z) * TETS_PER_RUN;
    return runs;
}
