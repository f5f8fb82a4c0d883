// The case tables' properties: what makes every method crack-free.
#include <reference/lattice.hpp>
#include <reference/walk.hpp>
#include <vkiso/tables.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <bit>
#include <map>
#include <set>
#include <tuple>
#include <vector>

namespace vkiso {
namespace {

using reference::Point;
using P = std::array<int, 3>;

long det(P u, P v, P w) {
    return long(u[0]) * (v[1] * w[2] - v[2] * w[1]) - long(u[1]) * (v[0] * w[2] - v[2] * w[0]) +
           long(u[2]) * (v[0] * w[1] - v[1] * w[0]);
}
P sub(P a, P b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }

// Whether every cube corner in `corners` (bit c = corner c) lies on the cube
// face at `side` (0 or 1) along `axis`.
bool corners_on_face(int corners, int axis, int side) {
    for (int c = 0; c < 8; ++c)
        if ((corners >> c & 1) && (c >> axis & 1) != side) return false;
    return true;
}

// The corners of the two cube edges e0 and e1, as bits.
int corners_of(int e0, int e1) {
    const auto [a0, a1] = tables::kCubeEdgeCorners[e0];
    const auto [b0, b1] = tables::kCubeEdgeCorners[e1];
    return (1 << a0) | (1 << a1) | (1 << b0) | (1 << b1);
}

// All tetrahedra a method places on a grid, in absolute doubled coordinates.
std::vector<std::array<P, 4>> all_tets(Method m, int nx, int ny, int nz) {
    Volume v;
    v.nx = nx, v.ny = ny, v.nz = nz;
    v.samples.assign(v.size(), 0.0f);
    const reference::Lattice lattice(v, 0.0f);
    const reference::Walk walk(lattice);
    std::vector<std::array<P, 4>> out;
    reference::Tets tets;
    for (int k = 0; k < nz; ++k)
        for (int j = 0; j < ny; ++j)
            for (int i = 0; i < nx; ++i) {
                tets.clear();
                reference::tets_of(m)(walk, i, j, k, tets);
                for (const tables::Tet* t : tets) {
                    std::array<P, 4> abs;
                    for (int q = 0; q < 4; ++q) abs[q] = {2 * i + t->v[q].x, 2 * j + t->v[q].y, 2 * k + t->v[q].z};
                    for (const P& p : abs) EXPECT_TRUE(lattice.exists({p[0], p[1], p[2]}));
                    out.push_back(abs);
                }
            }
    return out;
}

class SplitTest : public ::testing::TestWithParam<Method> {};

TEST_P(SplitTest, TetrahedraFillTheGridBoxExactly) {
    const int nx = 4, ny = 3, nz = 5;
    long volume = 0;  // in doubled units: a cell is 8, so 6 * tet volume sums to 8 per cell
    for (const auto& t : all_tets(GetParam(), nx, ny, nz)) {
        const long d = det(sub(t[1], t[0]), sub(t[2], t[0]), sub(t[3], t[0]));
        EXPECT_GT(d, 0) << "tetrahedron not positively oriented";
        volume += d;
    }
    EXPECT_EQ(volume, 6L * 8 * (nx - 1) * (ny - 1) * (nz - 1));
}

// Each face of a tetrahedron is met by exactly one other tetrahedron's face,
// the other way round, unless it lies on the grid box; with the volumes
// summing to the box, the tetrahedra tile it with no gaps and no overlaps.
TEST_P(SplitTest, NeighbouringTetrahedraShareWholeFaces) {
    const int nx = 4, ny = 5, nz = 3;  // odd and even sizes: MT5 parity on both sides
    std::map<std::array<P, 3>, int> faces;
    auto canonical = [](std::array<P, 3> f) {  // rotate so the smallest point leads, keeping orientation
        while (!(f[0] <= f[1] && f[0] <= f[2])) f = {f[1], f[2], f[0]};
        return f;
    };
    for (const auto& t : all_tets(GetParam(), nx, ny, nz)) {
        // Outward faces of a positively oriented tetrahedron.
        const std::array<std::array<P, 3>, 4> out = {{{t[1], t[2], t[3]}, {t[0], t[3], t[2]},
                                                      {t[0], t[1], t[3]}, {t[0], t[2], t[1]}}};
        for (const auto& f : out) ++faces[canonical(f)];
    }
    const int top[3] = {2 * (nx - 1), 2 * (ny - 1), 2 * (nz - 1)};
    for (const auto& [f, count] : faces) {
        EXPECT_EQ(count, 1);
        const bool twin = faces.count(canonical({f[0], f[2], f[1]})) > 0;
        bool on_box = false;
        for (int a = 0; a < 3; ++a)
            for (int side : {0, top[a]})
                on_box |= f[0][a] == side && f[1][a] == side && f[2][a] == side;
        EXPECT_NE(twin, on_box) << "a face is neither shared nor on the box";
    }
}

// Every method that cuts tetrahedra (all but mc), as methods.txt lists them.
#define VKISO_TET_METHOD(m) Method::m,
constexpr Method kTetMethods[] = {VKISO_TET_METHODS(VKISO_TET_METHOD)};
#undef VKISO_TET_METHOD
INSTANTIATE_TEST_SUITE_P(TetrahedralMethods, SplitTest, ::testing::ValuesIn(kTetMethods),
                         [](const auto& info) { return std::string(method_name(info.param)); });

TEST(TetCases, EveryTriangleEdgeIsCutAndEveryCutEdgeIsUsed) {
    for (int c = 0; c < 16; ++c) {
        std::set<int> cut, used;
        for (int e = 0; e < 6; ++e) {
            const auto [a, b] = tables::kTetEdgeVertices[e];
            if ((c >> a & 1) != (c >> b & 1)) cut.insert(e);
        }
        for (int k = 0; k < 3 * tables::kTetTriangleCount[c]; ++k) used.insert(tables::kTetTriangleEdges[c][k]);
        EXPECT_EQ(cut, used) << "case " << c;
        EXPECT_LE(tables::kTetTriangleCount[c], 2);
    }
}

TEST(McCases, AtMostFiveTrianglesOnCutEdgesOnly) {
    for (int c = 0; c < 256; ++c) {
        std::set<int> cut, used;
        for (int e = 0; e < 12; ++e) {
            const auto [a, b] = tables::kCubeEdgeCorners[e];
            if ((c >> a & 1) != (c >> b & 1)) cut.insert(e);
        }
        for (int k = 0; k < 3 * tables::kMcTriangleCount[c]; ++k) used.insert(tables::kMcTriangleEdges[c][k]);
        EXPECT_EQ(cut, used) << "case " << c;
        EXPECT_LE(tables::kMcTriangleCount[c], 5);
    }
    EXPECT_EQ(tables::kMcTriangleCount[0], 0);
    EXPECT_EQ(tables::kMcTriangleCount[255], 0);
}

// docs/study.md says the table needs 5 triangles in 32 of its cases (a 7-vertex
// polygon), where the paper says at most four.
TEST(McCases, ThirtyTwoCasesNeedFiveTriangles) {
    int five = 0;
    for (int c = 0; c < 256; ++c) five += tables::kMcTriangleCount[c] == 5;
    EXPECT_EQ(five, 32);
}

// The open edges of a case's triangles (those without a twin inside the
// cell) must lie on the cube's faces, and two cells that agree on a shared
// face must draw the same segments there, in opposite directions: no holes.
TEST(McCases, NeighbouringCellsDrawTheSameSegmentsOnTheirSharedFace) {
    using Edge = std::pair<int, int>;  // two cube-edge ids
    auto open_edges = [](int c) {
        std::set<Edge> directed;
        for (int t = 0; t < tables::kMcTriangleCount[c]; ++t)
            for (int e = 0; e < 3; ++e)
                directed.insert({tables::kMcTriangleEdges[c][3 * t + e], tables::kMcTriangleEdges[c][3 * t + (e + 1) % 3]});
        std::set<Edge> open;
        for (const Edge& e : directed)
            if (!directed.count({e.second, e.first})) open.insert(e);
        return open;
    };
    // A cube edge as an absolute lattice edge, for a cell shifted by `shift`.
    auto absolute = [](int e, P shift) {
        const auto [a, b] = tables::kCubeEdgeCorners[e];
        auto at = [&](int c) { return P{(c & 1) + shift[0], (c >> 1 & 1) + shift[1], (c >> 2 & 1) + shift[2]}; };
        return std::make_pair(at(a), at(b));
    };
    std::vector<std::set<Edge>> open(256);
    for (int c = 0; c < 256; ++c) open[c] = open_edges(c);
    for (int axis = 0; axis < 3; ++axis) {
        P shift{0, 0, 0};
        shift[axis] = 1;
        for (int lo = 0; lo < 256; ++lo)
            for (int hi = 0; hi < 256; ++hi) {
                bool agree = true;
                for (int c = 0; c < 8; ++c)
                    if (c >> axis & 1) agree &= (lo >> c & 1) == (hi >> (c ^ (1 << axis)) & 1);
                if (!agree) continue;
                auto on_face = [&](int c, int side, P s) {
                    std::set<std::pair<std::pair<P, P>, std::pair<P, P>>> segs;
                    for (const Edge& e : open[c]) {
                        const bool face = corners_on_face(corners_of(e.first, e.second), axis, side);
                        if (face) segs.insert({absolute(e.first, s), absolute(e.second, s)});
                    }
                    return segs;
                };
                const auto a = on_face(lo, 1, {0, 0, 0});
                auto b = on_face(hi, 0, shift);
                std::set<std::pair<std::pair<P, P>, std::pair<P, P>>> b_reversed;
                for (const auto& s : b) b_reversed.insert({s.second, s.first});
                ASSERT_EQ(a, b_reversed) << "cases " << lo << " and " << hi << " along axis " << axis;
            }
    }
}

TEST(McCases, OpenEdgesAllLieOnCubeFaces) {
    for (int c = 0; c < 256; ++c) {
        std::map<std::pair<int, int>, int> directed;
        for (int t = 0; t < tables::kMcTriangleCount[c]; ++t)
            for (int e = 0; e < 3; ++e)
                ++directed[{tables::kMcTriangleEdges[c][3 * t + e], tables::kMcTriangleEdges[c][3 * t + (e + 1) % 3]}];
        for (const auto& [e, n] : directed) {
            EXPECT_EQ(n, 1);
            if (directed.count({e.second, e.first})) continue;
            bool on_face = false;
            for (int axis = 0; axis < 3; ++axis)
                for (int side = 0; side < 2; ++side) on_face |= corners_on_face(corners_of(e.first, e.second), axis, side);
            EXPECT_TRUE(on_face) << "case " << c;
        }
    }
}

// Each lattice edge a method can cut has one owner: no two slots of one point
// coincide, and each slot's endpoints are in canonical (lattice id) order.
TEST(Slots, AreCanonicalAndDistinct) {
    for (auto slots : {std::span<const tables::Slot>(tables::kMcSlots), std::span<const tables::Slot>(tables::kMt5Slots),
                       std::span<const tables::Slot>(tables::kMt6Slots), std::span<const tables::Slot>(tables::kCclSlots)}) {
        std::set<std::array<int, 6>> seen;
        EXPECT_LE(slots.size(), std::size_t(tables::kMaxSlots));
        for (const auto& s : slots) {
            EXPECT_LT(std::tie(s.a.z, s.a.y, s.a.x), std::tie(s.b.z, s.b.y, s.b.x));
            EXPECT_TRUE(seen.insert({s.a.x, s.a.y, s.a.z, s.b.x, s.b.y, s.b.z}).second);
        }
    }
}

}  // namespace
}  // namespace vkiso
