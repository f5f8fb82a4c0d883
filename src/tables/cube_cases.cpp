// Marching Cubes' cube cases, derived. On each cube face the cut edges are joined in
// pairs by segments; on an ambiguous face (diagonal corners alike, 4 cut
// edges) the inside (bit 1) corners are kept apart. The rule depends only on
// the face's four corners, so the two cells sharing a face draw the same
// segments and the surface has no holes. The segments of a case close into
// loops; each loop is fanned into triangles.
#include "generator.hpp"

#include <algorithm>
#include <map>

namespace vkiso::generator {

namespace {

int cube_edge(int c0, int c1) {
    for (int e = 0; e < 12; ++e)
        if ((kCubeEdge[e][0] == c0 && kCubeEdge[e][1] == c1) || (kCubeEdge[e][0] == c1 && kCubeEdge[e][1] == c0))
            return e;
    fail("no such cube edge");
}

// The six faces as corner cycles, counter-clockwise seen from outside.
std::vector<std::array<int, 4>> cube_faces() {
    std::vector<std::array<int, 4>> faces;
    for (int a = 0; a < 3; ++a)
        for (int side = 0; side < 2; ++side) {
            const int u = (a + 1) % 3, v = (a + 2) % 3;
            const int base = side << a;
            std::array<int, 4> f{base, base | 1 << u, base | 1 << u | 1 << v, base | 1 << v};
            const P e1 = sub(corner(f[1]), corner(f[0])), e2 = sub(corner(f[3]), corner(f[0]));
            const P outward = axis(a, side ? 1 : -1);
            if (det3(e1, e2, outward) < 0) std::swap(f[1], f[3]);
            faces.push_back(f);
        }
    return faces;
}

// Two cut edges lie on a common cube face.
bool cofacial(int e0, int e1) {
    const int bits = 1 << kCubeEdge[e0][0] | 1 << kCubeEdge[e0][1] | 1 << kCubeEdge[e1][0] | 1 << kCubeEdge[e1][1];
    for (int a = 0; a < 3; ++a)
        for (int side = 0; side < 2; ++side) {
            bool all = true;
            for (int c = 0; c < 8; ++c)
                if (bits >> c & 1) all &= (c >> a & 1) == side;
            if (all) return true;
        }
    return false;
}

// Triangulates a loop as a fan from the first apex whose diagonals all run
// through the cell's interior. A diagonal between two vertices on one cube
// face would lie in that face, where the neighbouring cell may draw it too,
// and the mesh would stop being a closed manifold.
std::vector<int> triangulate_loop(const std::vector<int>& loop) {
    const size_t n = loop.size();
    for (size_t apex = 0; apex < n; ++apex) {
        bool interior = true;
        for (size_t k = 2; k + 1 < n; ++k) interior &= !cofacial(loop[apex], loop[(apex + k) % n]);
        if (!interior) continue;
        std::vector<int> tri;
        for (size_t k = 1; k + 1 < n; ++k)
            for (size_t q : {apex, apex + k, apex + k + 1}) tri.push_back(loop[q % n]);
        return tri;
    }
    fail("no fan of a loop keeps its diagonals off the cube faces");
}

}  // namespace

std::array<CubeCase, 256> mc_cases() {
    const auto faces = cube_faces();
    std::array<CubeCase, 256> cases{};
    for (int c = 0; c < 256; ++c) {
        auto in = [&](int k) { return (c >> k & 1) != 0; };
        // next[e] = the cut edge that follows cut edge e along its loop.
        std::map<int, int> next;
        for (const auto& f : faces) {
            // Walking the face counter-clockwise, a run of inside corners
            // starts at an entering edge (outside -> inside) and ends at a
            // leaving one; each run gets one segment from its entering edge to
            // its leaving edge, so inside corners stay apart on ambiguous faces.
            for (int k = 0; k < 4; ++k) {
                const int q0 = f[k], q1 = f[(k + 1) % 4];
                if (in(q0) || !in(q1)) continue;
                int m = (k + 1) % 4;
                while (in(f[(m + 1) % 4])) m = (m + 1) % 4;
                const int from = cube_edge(q0, q1), to = cube_edge(f[m], f[(m + 1) % 4]);
                check(!next.count(from), "cut edge leaves twice");
                next[from] = to;
            }
        }
        // Chain the segments into loops and fan each loop.
        std::map<int, bool> used;
        std::vector<int> tri;
        for (const auto& [start, unused] : next) {
            (void)unused;
            if (used[start]) continue;
            std::vector<int> loop;
            for (int e = start; !used[e]; e = next.at(e)) {
                used[e] = true;
                loop.push_back(e);
            }
            check(loop.size() >= 3, "loop of fewer than 3 edges");
            // Orientation: the loop's area vector must point from the outside
            // corners of its edges toward the inside ones.
            V newell{0, 0, 0}, toward_in{0, 0, 0};
            auto mid = [&](int e) {
                const P a = corner(kCubeEdge[e][0]), b = corner(kCubeEdge[e][1]);
                return V{(a[0] + b[0]) / 2.0, (a[1] + b[1]) / 2.0, (a[2] + b[2]) / 2.0};
            };
            for (size_t k = 0; k < loop.size(); ++k) {
                const V n = cross(mid(loop[k]), mid(loop[(k + 1) % loop.size()]));
                for (int d = 0; d < 3; ++d) newell[d] += n[d];
                const int c0 = kCubeEdge[loop[k]][0], c1 = kCubeEdge[loop[k]][1];
                const P step = in(c1) ? sub(corner(c1), corner(c0)) : sub(corner(c0), corner(c1));
                for (int d = 0; d < 3; ++d) toward_in[d] += step[d];
            }
            // Segments run clockwise around inside corners as seen from outside
            // the cell, so every loop comes out wound away from the inside: one
            // reversal for all of them, and a check that none is the other way.
            check(dot(newell, toward_in) < 0, "loop winding is not uniform (case " + std::to_string(c) + ")");
            std::reverse(loop.begin(), loop.end());
            const auto fan = triangulate_loop(loop);
            tri.insert(tri.end(), fan.begin(), fan.end());
        }
        check(tri.size() <= 15, "more than 5 triangles in case " + std::to_string(c));
        cases[c].count = int(tri.size() / 3);
        std::copy(tri.begin(), tri.end(), cases[c].edge.begin());
    }
    return cases;
}

CubeTable cube_table(const std::array<CubeCase, 256>& cases, const std::vector<Slot>& slots) {
    CubeTable t{cases, {}, 0};
    for (int e = 0; e < 12; ++e) t.edges[e] = find_edge(slots, corner(kCubeEdge[e][0]), corner(kCubeEdge[e][1]), 0);
    for (const CubeCase& c : cases) t.max_triangles = std::max(t.max_triangles, c.count);
    return t;
}

}  // namespace vkiso::generator
