// Marching Cubes (Lorensen and Cline): the grid's edges, cut by the 256-case
// cube table (cube_cases.cpp) on each cell.
#include "generator.hpp"

namespace vkiso::generator {

namespace {

Scheme mc_scheme() {
    Scheme s{"Mc", Kind::cube, grid_edge_slots(), {}, 0, 0, {}, {}};
    s.cube = cube_table(mc_cases(), s.slots);
    return s;
}

[[maybe_unused]] const bool registered = register_scheme("mc", mc_scheme);

}  // namespace

}  // namespace vkiso::generator
