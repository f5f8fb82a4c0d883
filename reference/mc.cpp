// Marching Cubes (Lorensen and Cline): each cell's 8 corner bits form the
// paper's index ABCDEFGH; the 256-case table gives up to 5 triangles whose
// vertices lie on the cell's 12 edges. The table (src/tables) keeps the
// inside corners apart on ambiguous faces, so neighbours never leave holes.
#include "walk.hpp"

namespace vkiso::reference {

void mc_triangles(const Walk& walk, int i, int j, int k, std::vector<std::uint32_t>& out) {
    if (!walk.has_cell(i, j, k)) return;
    int index = 0;
    for (int c = 0; c < 8; ++c) {
        const Point corner{2 * (i + (c & 1)), 2 * (j + (c >> 1 & 1)), 2 * (k + (c >> 2 & 1))};
        if (walk.lattice().inside(corner)) index |= 1 << c;
    }
    for (int e = 0; e < 3 * tables::kMcTriangleCount[index]; ++e)
        out.push_back(walk.vertex(i, j, k, tables::kMcCubeEdges[tables::kMcTriangleEdges[index][e]]));
}

}  // namespace vkiso::reference
