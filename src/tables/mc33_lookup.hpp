// mc33's cut of a cell through the generated table (vkiso/mc33_cuts.hpp,
// src/tables/mc33_cuts.hpp's layout), as shaders/mc33.glsl reads it: the
// values' part of the rules (mc33_cells.hpp's decide and axis_code), then
// words. For the fast CPU path and the Python module's triangle cells.
#pragma once

#include "mc33_cuts.hpp"

#include <vkiso/mc33_cuts.hpp>

#include <cstdint>

namespace vkiso::mc33 {

// The table's cell for a cell of case `c` (bit n: corner n inside) whose
// corners hold values[0..7], or -1 where mc33 cuts it as mc does.
inline int table_cell(const float* values, float iso, int c) {
    const std::int32_t head = tables::kMc33Cuts[std::size_t(c)];
    if (head < 0) return -1;
    float w[8];
    const Decision d = decide(corner_w(values, iso, w), w);
    int joins = 0;
    for (int f = 0, n = 0; f < 6; ++f)
        if (d.ambiguous >> f & 1) joins |= (d.joined >> f & 1) << n++;
    const std::size_t key = std::size_t(kCutsKeys) + std::size_t(kCutsKeyWords) * std::size_t((head & 0xffffff) + joins);
    const std::int32_t first = tables::kMc33Cuts[key];
    if (!(first & kCutsCodesMatter)) return first;  // one cell whatever the interior (no two loops a tube could join)
    const int code = axis_code(d, w, 0) + 5 * axis_code(d, w, 1) + 25 * axis_code(d, w, 2);
    const std::uint32_t local = std::uint32_t(tables::kMc33Cuts[key + 1 + std::size_t(code / 4)]) >> (8 * (code % 4)) & 255u;
    return (first & kCutsCellMask) + int(local);
}

inline std::int32_t table_cell_word(int cell, int w) {
    return tables::kMc33Cuts[std::size_t(tables::kMc33CellsFirst) + std::size_t(kCutsCellWords) * std::size_t(cell) + std::size_t(w)];
}
inline int table_triangle_count(int cell) { return table_cell_word(cell, 0) & 255; }
inline bool table_has_centre(int cell) { return (table_cell_word(cell, 0) >> 8 & 1) != 0; }
// Vertex x of the cell's triangles, as pack_ref's reference.
inline int table_vertex_ref(int cell, int x) { return std::uint32_t(table_cell_word(cell, 1 + x / 4)) >> (8 * (x % 4)) & 255u; }

}  // namespace vkiso::mc33
