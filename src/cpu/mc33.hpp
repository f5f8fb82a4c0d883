// mc33 on the fast path: a cell's cut from its corner values through the
// generated table (src/tables/mc33_cuts.hpp), as shaders/mc33.glsl reads it,
// and its interior vertex as reference/mc33.cpp computes it.
#pragma once

#include "lattice.hpp"

#include <tables/mc33_cuts.hpp>
#include <vkiso/mc33_cuts.hpp>
#include <vkiso/tables.hpp>

#include <bit>
#include <cstdint>

namespace vkiso::cpu::mc33_cut {

// The table's cell for the cell at (i, j, k) of case `c` (bit n: corner n
// inside), or -1 where mc33 cuts it as mc does.
inline int cell_of(const Lattice& lattice, float iso, int i, int j, int k, int c) {
    const std::int32_t head = tables::kMc33Cuts[std::size_t(c)];
    if (head < 0) return -1;
    float values[8], w[8];
    for (int n = 0; n < 8; ++n) values[n] = lattice.sample(i + (n & 1), j + (n >> 1 & 1), k + (n >> 2 & 1));
    const mc33::Decision d = mc33::decide(mc33::corner_w(values, iso, w), w);
    int joins = 0;
    for (int f = 0, n = 0; f < 6; ++f)
        if (d.ambiguous >> f & 1) joins |= (d.joined >> f & 1) << n++;
    const int code = mc33::axis_code(d, w, 0) + 5 * mc33::axis_code(d, w, 1) + 25 * mc33::axis_code(d, w, 2);
    const std::size_t key = std::size_t(mc33::kCutsKeys) + std::size_t(mc33::kCutsKeyWords) * std::size_t((head & 0xffffff) + joins);
    const std::uint32_t local = std::uint32_t(tables::kMc33Cuts[key + 1 + std::size_t(code / 4)]) >> (8 * (code % 4)) & 255u;
    return tables::kMc33Cuts[key] + int(local);
}

inline std::int32_t cell_word(int cell, int w) {
    return tables::kMc33Cuts[std::size_t(tables::kMc33CellsFirst) + std::size_t(mc33::kCutsCellWords) * std::size_t(cell) + std::size_t(w)];
}
inline int triangle_count(int cell) { return cell_word(cell, 0) & 255; }
inline bool has_centre(int cell) { return (cell_word(cell, 0) >> 8 & 1) != 0; }
// Vertex x of the cell's triangles, as pack_ref's reference.
inline int vertex_ref(int cell, int x) { return std::uint32_t(cell_word(cell, 1 + x / 4)) >> (8 * (x % 4)) & 255u; }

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
