// Marching Tetrahedra, five per cell: four corner tetrahedra and a central
// one. The split alternates with the parity of i+j+k, so the face diagonals
// of neighbouring cells match (the paper's "two different splitting schemes").
#include "walk.hpp"

namespace vkiso::reference {

void mt5_tets(const Walk& walk, int i, int j, int k, Tets& out) {
    if (!walk.has_cell(i, j, k)) return;
    // The whole grid's parity where the volume is a slab of it.
    const int parity = (i + j + k + int(walk.lattice().volume().first_plane)) & 1;
    for (int t = 0; t < tables::kMt5TetsPerCell; ++t) out.push_back(&tables::kMt5Tets[parity * tables::kMt5TetsPerCell + t]);
}

}  // namespace vkiso::reference
