// The Centered Cubic Lattice: a new sample at each cell's centre of gravity
// (the arithmetic mean of its corners). Each face shared by two cells gives 4
// tetrahedra, the two centres and one edge of the face, so 24 touch every cell
// and 12 per cell on average. On the grid's outer faces only one centre
// exists; the face centre (the mean of its 4 corners) takes the other's place,
// so the tetrahedra fill the whole grid box.
//
// Grid point (i, j, k) owns the three faces whose lowest corner it is.
#include "walk.hpp"

namespace vkiso::reference {

void ccl_tets(const Walk& walk, int i, int j, int k, Tets& out) {
    const int p[3] = {i, j, k}, n[3] = {walk.nx(), walk.ny(), walk.nz()};
    for (int a = 0; a < 3; ++a) {
        const int u = (a + 1) % 3, v = (a + 2) % 3;
        if (p[u] >= n[u] - 1 || p[v] >= n[v] - 1) continue;  // no face here
        const int variant = p[a] == 0 ? 1 : p[a] == n[a] - 1 ? 2 : 0;  // low or high outer face
        for (int t = 0; t < tables::kCclTetsPerFace; ++t)
            out.push_back(&tables::kCclTets[(a * 3 + variant) * tables::kCclTetsPerFace + t]);
    }
}

}  // namespace vkiso::reference
