// Marching Tetrahedra, six per cell, all alike: they share the body diagonal
// from the cell's corner 0 to corner 7, the same in every cell.
#include "walk.hpp"

namespace vkiso::reference {

void mt6_tets(const Walk& walk, int i, int j, int k, Tets& out) {
    if (!walk.has_cell(i, j, k)) return;
    for (const tables::Tet& tet : tables::kMt6Tets) out.push_back(&tet);
}

}  // namespace vkiso::reference
