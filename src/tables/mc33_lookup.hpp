// mc33's cut of a cell through the generated table (vkiso/mc33_cuts.hpp,
// src/tables/mc33_cuts.hpp's layout), as shaders/mc33.glsl reads it: the
// values' part of the rules (mc33_cells.hpp's decide and axis_code), then
// words. For the fast CPU path and the Python module's triangle cells.
#pragma once

#include "mc33_cuts.hpp"

#include <vkiso/mc33_cuts.hpp>

#include <cstdint>
#include <cstring>

namespace vkiso::mc33 {

namespace lookup {

// Four floats in one vector register (GCC's and Clang's vector extension;
// scalar code where a target has no vectors): the lanes are the four
// corners of a slice or of four faces, and each lane's arithmetic is the
// scalar IEEE operation, rounded once and flushed, as decide() and
// axis_code() write it.
using Float4 = float __attribute__((vector_size(16)));
using Int4 = std::int32_t __attribute__((vector_size(16)));

inline Float4 flushed4(Float4 x) {  // mc33::flushed, lane by lane
    const Int4 b = (Int4)x;
    const Int4 denormal = (b & 0x7f800000) == 0;
    return (Float4)(b & ~(denormal & 0x7fffffff));
}
// Lanes from a cell's w (low: corners 0-3, high: 4-7).
template <int C0, int C1, int C2, int C3>
inline Float4 corners(Float4 low, Float4 high) { return __builtin_shuffle(low, high, Int4{C0, C1, C2, C3}); }
inline int lane_bits(Int4 m) { return (m[0] & 1) | (m[1] & 2) | (m[2] & 4) | (m[3] & 8); }

// One axis's slice at t* (axis_code's first half), a[i] and e[i] its
// corners' values and differences in lanes.
struct Slice {
    Float4 a, e;
    float alpha, beta, two_alpha;
    bool up;
    int s;
};

// Whether the slice at t* along `Axis` lies inside the cell and is
// ambiguous: axis_code's tests up to `s`, every one evaluated (no early
// return), so that a random field's cells cost few mispredicted branches.
template <int Axis>
inline bool slice(Float4 low, Float4 high, Slice& x) {
    constexpr auto q = label_cells::kFaceCorners[std::size_t(2 * Axis)];
    constexpr int bit = 1 << Axis;
    x.a = corners<q[0], q[1], q[2], q[3]>(low, high);
    x.e = flushed4(corners<q[0] | bit, q[1] | bit, q[2] | bit, q[3] | bit>(low, high) - x.a);
    const Float4 e_across = __builtin_shuffle(x.e, Int4{2, 3, 0, 1});
    const Float4 ee = flushed4(x.e * e_across);  // e0 e2, e1 e3 (and again)
    const Float4 ae = flushed4(x.a * e_across);  // a0 e2, a1 e3, a2 e0, a3 e1
    x.alpha = sub(ee[0], ee[1]);
    x.beta = sub(add(ae[0], ae[2]), add(ae[1], ae[3]));
    x.up = x.alpha > 0.0f;
    x.two_alpha = add(x.alpha, x.alpha);
    const float nb = -x.beta;
    const bool in_cell = x.up ? (nb > 0.0f) & (nb < x.two_alpha) : (nb < 0.0f) & (nb > x.two_alpha);
    const Float4 num = flushed4(flushed4(x.two_alpha * x.a) - flushed4(x.beta * x.e));
    x.s = lane_bits(x.up ? Int4(num >= 0.0f) : Int4(num <= 0.0f));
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
// and axis_code() operation for operation (mc33_reference_test checks it on
// random, tied and denormal values), written for speed: four faces' or a
// slice's four corners in the lanes of a vector, and an axis's tunnel test
// finished only where its slice can hold one.
inline int table_cell(const float* values, float iso, int c) {
    using namespace lookup;
    const std::int32_t head = tables::kMc33Cuts[std::size_t(c)];
    if (head < 0) return -1;
    Float4 low, high;
    std::memcpy(&low, values, sizeof low);
    std::memcpy(&high, values + 4, sizeof high);
    const Float4 iso4 = {iso, iso, iso, iso};
    low = flushed4(low - iso4), high = flushed4(high - iso4);
    // FACES: each face's two diagonal products, faces 0-3 and then 4-5 in lanes.
    constexpr auto F = label_cells::kFaceCorners;
    const Float4 d02 = flushed4(corners<F[0][0], F[1][0], F[2][0], F[3][0]>(low, high) * corners<F[0][2], F[1][2], F[2][2], F[3][2]>(low, high));
    const Float4 d13 = flushed4(corners<F[0][1], F[1][1], F[2][1], F[3][1]>(low, high) * corners<F[0][3], F[1][3], F[2][3], F[3][3]>(low, high));
    const Float4 e02 = flushed4(corners<F[4][0], F[5][0], F[4][0], F[5][0]>(low, high) * corners<F[4][2], F[5][2], F[4][2], F[5][2]>(low, high));
    const Float4 e13 = flushed4(corners<F[4][1], F[5][1], F[4][1], F[5][1]>(low, high) * corners<F[4][3], F[5][3], F[4][3], F[5][3]>(low, high));
    const int diagonal02 = lane_bits(d02 >= d13) | (lane_bits(e02 >= e13) & 3) << 4;  // bit f: w(q0) w(q2) >= w(q1) w(q3)
    const int diagonal13 = lane_bits(d13 >= d02) | (lane_bits(e13 >= e02) & 3) << 4;
    int first = 0;  // bit f: face f's q0 inside, its inside diagonal q0 q2
    for (int f = 0; f < 6; ++f) first |= (c >> F[std::size_t(f)][0] & 1) << f;
    const int ambiguous = head >> 24, joined = ((diagonal02 & first) | (diagonal13 & ~first)) & ambiguous;
    int joins = 0;
    for (int f = 0, n = 0; f < 6; ++f) joins |= (joined >> f & 1) << n, n += ambiguous >> f & 1;
    const std::size_t key = std::size_t(kCutsKeys) + std::size_t(kCutsKeyWords) * std::size_t((head & 0xffffff) + joins);
    const std::int32_t key_first = tables::kMc33Cuts[key];
    if (!(key_first & kCutsCodesMatter)) return key_first;  // one cell whatever the interior (no two loops a tube could join)
    // INTERIOR.
    Slice x, y, z;
    const int candidates = int(slice<0>(low, high, x)) | int(slice<1>(low, high, y)) << 1 | int(slice<2>(low, high, z)) << 2;
    int code = 0;
    if (candidates) [[unlikely]] {
        if (candidates & 1) code += lookup::code<0>(c, joined, x);
        if (candidates & 2) code += 5 * lookup::code<1>(c, joined, y);
        if (candidates & 4) code += 25 * lookup::code<2>(c, joined, z);
    }
    const std::uint32_t local = std::uint32_t(tables::kMc33Cuts[key + 1 + std::size_t(code / 4)]) >> (8 * (code % 4)) & 255u;
    return (key_first & kCutsCellMask) + int(local);
}

inline std::int32_t table_cell_word(int cell, int w) {
    return tables::kMc33Cuts[std::size_t(tables::kMc33CellsFirst) + std::size_t(kCutsCellWords) * std::size_t(cell) + std::size_t(w)];
}
inline int table_triangle_count(int cell) { return table_cell_word(cell, 0) & 255; }
inline bool table_has_centre(int cell) { return (table_cell_word(cell, 0) >> 8 & 1) != 0; }
// Vertex x of the cell's triangles, as pack_ref's reference.
inline int table_vertex_ref(int cell, int x) { return std::uint32_t(table_cell_word(cell, 1 + x / 4)) >> (8 * (x % 4)) & 255u; }

}  // namespace vkiso::mc33
