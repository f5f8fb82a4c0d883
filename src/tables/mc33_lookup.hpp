// mc33's cut of a cell through the generated table (vkiso/mc33_cuts.hpp,
// src/tables/mc33_cuts.hpp's layout), as shaders/mc33.glsl reads it: the
// values' part of the rules (mc33_cells.hpp's decide and axis_code), then
// words. For the fast CPU path and the Python module's triangle cells.
#pragma once

#include "mc33_cuts.hpp"

#include <vkiso/mc33_cuts.hpp>

#include <cstdint>

namespace vkiso::mc33 {

namespace lookup {

// One axis's slice at t* (mc33::axis_code's first half).
struct Slice {
    float a[4], e[4], alpha, beta, two_alpha;
    bool up;
    int s;
};

// Whether the slice at t* along `Axis` lies inside the cell and is
// ambiguous: axis_code's tests up to `s`, every one evaluated (no early
// return), so that a random field's cells cost few mispredicted branches.
template <int Axis>
inline bool slice(const float* w, Slice& x) {
    constexpr auto q = label_cells::kFaceCorners[std::size_t(2 * Axis)];
    constexpr int bit = 1 << Axis;
    for (int i = 0; i < 4; ++i) x.a[i] = w[q[std::size_t(i)]], x.e[i] = sub(w[q[std::size_t(i)] | bit], x.a[i]);
    x.alpha = sub(mul(x.e[0], x.e[2]), mul(x.e[1], x.e[3]));
    x.beta = sub(add(mul(x.a[0], x.e[2]), mul(x.a[2], x.e[0])), add(mul(x.a[1], x.e[3]), mul(x.a[3], x.e[1])));
    x.up = x.alpha > 0.0f;
    x.two_alpha = add(x.alpha, x.alpha);
    const float nb = -x.beta;
    const bool in_cell = x.up ? (nb > 0.0f) & (nb < x.two_alpha) : (nb < 0.0f) & (nb > x.two_alpha);
    x.s = 0;
    for (int i = 0; i < 4; ++i) {
        const float num = sub(mul(x.two_alpha, x.a[i]), mul(x.beta, x.e[i]));
        x.s |= int(x.up ? num >= 0.0f : num <= 0.0f) << i;
    }
    return (x.alpha != 0.0f) & in_cell & ((x.s == 5) | (x.s == 10));
}

// The rest of axis_code for a slice that passed: the same operations, the
// nearest cut carried as its values rather than an index.
template <int Axis>
inline int code(int inside, int joined, const Slice& x) {
    constexpr auto q = label_cells::kFaceCorners[std::size_t(2 * Axis)];
    constexpr int bit = 1 << Axis;
    const bool pair02 = x.s == 5;
    const float gamma = sub(mul(x.a[0], x.a[2]), mul(x.a[1], x.a[3]));
    const float disc = sub(mul(add(x.two_alpha, x.two_alpha), gamma), mul(x.beta, x.beta));
    const bool q_nonneg = x.up ? disc >= 0.0f : disc <= 0.0f, q_nonpos = x.up ? disc <= 0.0f : disc >= 0.0f;
    const bool joined_at = pair02 ? q_nonneg : q_nonpos;
    auto end_state = [&](bool upper) {
        bool found = false, near_inside = false;
        float a_near = 0.0f, e_near = 0.0f;
        for (int i = 0; i < 4; ++i) {
            const bool slice_inside = x.s >> i & 1;
            if (bool(inside >> (q[std::size_t(i)] | (upper ? bit : 0)) & 1) == slice_inside) continue;
            bool take = !found;
            if (found) {
                const float d = sub(mul(a_near, x.e[i]), mul(x.a[i], e_near));
                const bool i_greater = ((x.e[i] > 0.0f) == (e_near > 0.0f)) ? d > 0.0f : d < 0.0f;
                take = i_greater != upper;
            }
            if (take) found = true, near_inside = slice_inside, a_near = x.a[i], e_near = x.e[i];
        }
        return found ? !near_inside : bool(joined >> (2 * Axis + (upper ? 1 : 0)) & 1);
    };
    if (end_state(false) == joined_at || end_state(true) == joined_at) return 0;
    return 1 + (pair02 ? 0 : 2) + (joined_at ? 1 : 0);
}

}  // namespace lookup

// The table's cell for a cell of case `c` (bit n: corner n inside) whose
// corners hold values[0..7], or -1 where mc33 cuts it as mc does: decide()
// and axis_code() operation for operation (mc33_test checks it on random,
// tied and denormal values), written for speed: every face's products
// computed and masked, and an axis's tunnel test finished only where its
// slice can hold one.
inline int table_cell(const float* values, float iso, int c) {
    const std::int32_t head = tables::kMc33Cuts[std::size_t(c)];
    if (head < 0) return -1;
    float w[8];
    for (int n = 0; n < 8; ++n) w[n] = sub(values[n], iso);
    const int ambiguous = head >> 24;
    int joined = 0, joins = 0;
    for (int f = 0, n = 0; f < 6; ++f) {
        const auto& q = label_cells::kFaceCorners[std::size_t(f)];
        const bool first = c >> q[0] & 1;  // the inside diagonal: q0 q2, else q1 q3
        const float in = mul(first ? w[q[0]] : w[q[1]], first ? w[q[2]] : w[q[3]]);
        const float out = mul(first ? w[q[1]] : w[q[0]], first ? w[q[3]] : w[q[2]]);
        const int is_ambiguous = ambiguous >> f & 1, join = int(in >= out) & is_ambiguous;
        joined |= join << f, joins |= join << n, n += is_ambiguous;
    }
    const std::size_t key = std::size_t(kCutsKeys) + std::size_t(kCutsKeyWords) * std::size_t((head & 0xffffff) + joins);
    const std::int32_t first = tables::kMc33Cuts[key];
    if (!(first & kCutsCodesMatter)) return first;  // one cell whatever the interior (no two loops a tube could join)
    lookup::Slice x, y, z;
    const int candidates = int(lookup::slice<0>(w, x)) | int(lookup::slice<1>(w, y)) << 1 | int(lookup::slice<2>(w, z)) << 2;
    int code = 0;
    if (candidates) [[unlikely]] {
        if (candidates & 1) code += lookup::code<0>(c, joined, x);
        if (candidates & 2) code += 5 * lookup::code<1>(c, joined, y);
        if (candidates & 4) code += 25 * lookup::code<2>(c, joined, z);
    }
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
