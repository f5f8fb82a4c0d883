// mc33 on the fast path: a cell's cut from its corner values through the
// generated table (src/tables/mc33_cuts.hpp), as shaders/mc33.glsl reads it,
// and its interior vertex as reference/mc33.cpp computes it.
#pragma once

#include "lattice.hpp"

#include <tables/mc33_lookup.hpp>
#include <vkiso/tables.hpp>

#include <bit>
#include <cstdint>

namespace vkiso::cpu::mc33_cut {

// The table's cell for the cell at (i, j, k) of case `c` (bit n: corner n
// inside), or -1 where mc33 cuts it as mc does.
inline int cell_of(const Lattice& lattice, float iso, int i, int j, int k, int c) {
    if (tables::kMc33Cuts[std::size_t(c)] < 0) return -1;  // (before reading the corners)
    float values[8];
    for (int n = 0; n < 8; ++n) values[n] = lattice.sample(i + (n & 1), j + (n >> 1 & 1), k + (n >> 2 & 1));
    return mc33::table_cell(values, iso, c);
}

// The interior vertex of the cell at (i, j, k): its cut edges' vertices,
// each as its owner computes it, summed in cube-edge order.
inline void centre(const Lattice& lattice, std::span<const tables::Slot> slots, int i, int j, int k, float iso,
                   glm::vec3& position, glm::vec3& normal) {
    glm::vec3 p_sum(0.0f), n_sum(0.0f);
    int n = 0;
    for (int e = 0; e < 12; ++e) {
        const tables::EdgeRef& ref = tables::kMcCubeEdges[std::size_t(e)];
        const tables::Slot& s = slots[std::size_t(ref.slot)];
        const int ax = 2 * (i + ref.owner.x) + s.a.x, ay = 2 * (j + ref.owner.y) + s.a.y, az = 2 * (k + ref.owner.z) + s.a.z;
        const int bx = 2 * (i + ref.owner.x) + s.b.x, by = 2 * (j + ref.owner.y) + s.b.y, bz = 2 * (k + ref.owner.z) + s.b.z;
        if (lattice::is_inside(lattice.value(ax, ay, az), iso) == lattice::is_inside(lattice.value(bx, by, bz), iso)) continue;
        glm::vec3 pe, ne;
        lattice.interpolate(ax, ay, az, bx, by, bz, pe, ne);
        p_sum = lattice::add_vectors(p_sum, pe);
        n_sum = lattice::add_vectors(n_sum, ne);
        ++n;
    }
    position = lattice::centre_position(p_sum, n);
    normal = lattice::centre_normal(n_sum);
}

}  // namespace vkiso::cpu::mc33_cut
