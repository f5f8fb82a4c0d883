// Marching Cubes 33: Marching Cubes' edges and cube table (mc.cpp), which
// it keeps wherever no face or interior of a cell is ambiguous; its own
// cuts elsewhere come from src/tables/mc33_cells.hpp (the reference) and
// its table (src/tables/mc33_cuts.hpp, the fast path and the shaders).
#include "generator.hpp"

namespace vkiso::generator {

namespace {

Scheme mc33_scheme() {
    Scheme s{"Mc33", Kind::cube, grid_edge_slots(), {}, 0, 0, {}, {}};
    s.cube = cube_table(mc_cases(), s.slots);
    // A cell's most triangles (mc33::kMostTriangles; mc33_reference_test
    // counts them over every cut), for the bounds of a slab's counts.
    s.cube.max_triangles = 14;
    return s;
}

[[maybe_unused]] const bool registered = register_scheme("mc33", mc33_scheme);

}  // namespace

}  // namespace vkiso::generator
