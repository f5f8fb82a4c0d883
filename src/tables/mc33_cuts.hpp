// The mc33 table the fast CPU path and the shaders read (mc33.glsl): every
// cut src/tables/mc33_cells.hpp gives a cell, by what decides it, as words.
// Made from the same code the reference runs, at build time, by
// src/tables/mc33_cuts/main.cpp (it reads the generated case tables, so it
// runs after generate_tables), into <build>/generated/vkiso/mc33_cuts.hpp.
//
// Layout, in words from the first:
//   [0, 256)      by case (bit c: corner c inside): -1 where mc33 cuts it as
//                 mc does (mc33::may_differ), else its first key, and from
//                 bit 24 its ambiguous faces;
//   [256, 280)    label_cells::kFaceCorners, four corners a face;
//   [280, 292)    the cube edges' references (pack_ref's, as in cells);
//   keys          a case's 2^(ambiguous faces) keys, by the joins of those
//                 faces in face order (bit 0 the first): each its first
//                 cell (and bit 30: the codes name more than one cell, so
//                 they must be computed), then 125 bytes, four to a word,
//                 the cell of each code c0 + 5 c1 + 25 c2 of the axes
//                 (mc33::axis_code), counted from the first;
//   cells         each a word of its triangle count (and bit 8: it uses the
//                 interior vertex), then its vertices (0-11 cube edges as
//                 pack_ref's references, 12 the interior vertex as the
//                 reference of slot 3 of the point itself), four to a word.
#pragma once

#include "edge_refs.hpp"
#include "mc33_cells.hpp"

#include <bit>
#include <cstdint>
#include <map>
#include <vector>

namespace vkiso::mc33 {

inline constexpr int kCutsFaceCorners = 256;
inline constexpr int kCutsEdgeRefs = 280;
inline constexpr int kCutsKeys = 292;
inline constexpr int kCutsKeyWords = 33;  // its first cell, then 125 bytes
inline constexpr int kCutsCellWords = 1 + (3 * kMostTriangles + 3) / 4;
inline constexpr int kCodes = 125;
inline constexpr int kCutsCodesMatter = 1 << 30;  // in a key's first word
inline constexpr int kCutsCellMask = kCutsCodesMatter - 1;

// The reference (pack_ref's) of a cell's vertex v: a cube edge's slot, or
// slot 3 of the point itself for the interior vertex.
inline int vertex_ref(int v) {
    return tables::pack_ref(v == kCentre ? tables::EdgeRef{{0, 0, 0}, 3} : tables::kMcCubeEdges[std::size_t(v)]);
}

inline std::vector<std::int32_t> cut_words() {
    std::vector<std::int32_t> heads(256, -1), keys, cells;
    for (int f = 0; f < 6; ++f)
        for (int s = 0; s < 4; ++s) heads.push_back(label_cells::kFaceCorners[std::size_t(f)][std::size_t(s)]);
    for (int e = 0; e < 12; ++e) heads.push_back(vertex_ref(e));
    int n_keys = 0, n_cells = 0;
    for (int inside = 0; inside < 256; ++inside) {
        if (!may_differ(inside)) continue;
        const int ambiguous = label_cells::ambiguous_faces(inside);
        heads[std::size_t(inside)] = n_keys | ambiguous << 24;
        for (int joins = 0; joins < 1 << std::popcount(unsigned(ambiguous)); ++joins, ++n_keys) {
            int joined = 0;
            for (int f = 0, n = 0; f < 6; ++f)
                if (ambiguous >> f & 1) joined |= (joins >> n++ & 1) << f;
            // The codes' cells, one per distinct set of tubes.
            const label_cells::Loops loops = label_cells::face_loops(inside, joined);
            std::map<std::vector<int>, int> seen;
            std::int32_t key[kCutsKeyWords] = {n_cells};
            for (int code = 0; code < kCodes; ++code) {
                const std::array<int, 3> codes = {code % 5, code / 5 % 5, code / 25};
                std::array<std::array<int, 2>, 3> pairs{};
                const int tubes = tube_pairs(inside, joined, codes, loops, pairs);
                std::vector<int> tube_set;
                for (int t = 0; t < tubes; ++t) tube_set.insert(tube_set.end(), pairs[std::size_t(t)].begin(), pairs[std::size_t(t)].end());
                auto it = seen.find(tube_set);
                if (it == seen.end()) {
                    const Cell cell = cell_of(inside, joined, codes);
                    std::int32_t c[kCutsCellWords] = {cell.count | (cell.centre ? 1 << 8 : 0)};
                    for (int k = 0; k < 3 * cell.count; ++k)
                        c[1 + k / 4] |= std::int32_t(std::uint32_t(vertex_ref(cell.v[std::size_t(k)])) << (8 * (k % 4)));
                    cells.insert(cells.end(), c, c + kCutsCellWords);
                    it = seen.emplace(tube_set, n_cells++ - key[0]).first;
                }
                if (it->second > 255) throw "more than 256 cells of one key";
                key[1 + code / 4] |= std::int32_t(std::uint32_t(it->second) << (8 * (code % 4)));
            }
            if (seen.size() > 1) key[0] |= kCutsCodesMatter;
            keys.insert(keys.end(), key, key + kCutsKeyWords);
        }
    }
    // Cells follow the keys: their indices are counted from the cells' first word.
    std::vector<std::int32_t> words = heads;
    words.insert(words.end(), keys.begin(), keys.end());
    words.insert(words.end(), cells.begin(), cells.end());
    return words;
}

// Where the cells begin: after the keys.
inline int cells_first(const std::vector<std::int32_t>& words) {
    int keys = 0;
    for (int c = 0; c < 256; ++c)
        if (words[std::size_t(c)] != -1) keys += 1 << std::popcount(unsigned(words[std::size_t(c)]) >> 24);
    return kCutsKeys + kCutsKeyWords * keys;
}

}  // namespace vkiso::mc33
