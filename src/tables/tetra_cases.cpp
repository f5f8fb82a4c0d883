// Tetrahedra: orientation, their edges as slots, and the 16 cases of the one
// table every tetrahedral method shares (Marching Tetrahedra's).
#include "generator.hpp"

#include <algorithm>

namespace vkiso::generator {

Tet oriented(std::array<P, 4> v) {
    const long d = det3(sub(v[1], v[0]), sub(v[2], v[0]), sub(v[3], v[0]));
    check(d != 0, "degenerate tetrahedron");
    if (d < 0) std::swap(v[2], v[3]);
    return {v, {}};
}

void link_edges(std::vector<Tet>& tets, const std::vector<Slot>& slots, int parity) {
    for (Tet& t : tets)
        for (int e = 0; e < 6; ++e) t.edge[e] = find_edge(slots, t.v[kTetEdge[e][0]], t.v[kTetEdge[e][1]], parity);
}

std::array<TetCase, 16> tet_cases() {
    const V ref[4] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};  // positively oriented
    auto mid = [&](int e) {
        const V& p = ref[kTetEdge[e][0]];
        const V& q = ref[kTetEdge[e][1]];
        return V{(p[0] + q[0]) / 2, (p[1] + q[1]) / 2, (p[2] + q[2]) / 2};
    };
    auto edge_of = [](int i, int j) {
        for (int e = 0; e < 6; ++e)
            if ((kTetEdge[e][0] == i && kTetEdge[e][1] == j) || (kTetEdge[e][0] == j && kTetEdge[e][1] == i))
                return e;
        fail("no such tetrahedron edge");
    };
    std::array<TetCase, 16> cases{};
    for (int c = 0; c < 16; ++c) {
        std::vector<int> in, out;
        for (int i = 0; i < 4; ++i) (c >> i & 1 ? in : out).push_back(i);
        V toward_in{0, 0, 0};  // from the outside vertices' mean to the inside ones'
        for (int i : in)
            for (int k = 0; k < 3; ++k) toward_in[k] += ref[i][k] / double(in.size());
        for (int i : out)
            for (int k = 0; k < 3; ++k) toward_in[k] -= ref[i][k] / double(out.size());
        std::vector<std::array<int, 3>> tris;
        if (in.size() == 1 || out.size() == 1) {
            const auto& lone = in.size() == 1 ? in : out;
            const auto& rest = in.size() == 1 ? out : in;
            tris.push_back({edge_of(lone[0], rest[0]), edge_of(lone[0], rest[1]), edge_of(lone[0], rest[2])});
        } else if (in.size() == 2) {
            const int q[4] = {edge_of(in[0], out[0]), edge_of(in[0], out[1]), edge_of(in[1], out[1]),
                              edge_of(in[1], out[0])};
            tris.push_back({q[0], q[1], q[2]});
            tris.push_back({q[0], q[2], q[3]});
        }
        for (auto& t : tris) {
            const V n = cross(vsub(mid(t[1]), mid(t[0])), vsub(mid(t[2]), mid(t[0])));
            check(dot(n, toward_in) != 0, "flat tetrahedron triangle");
            if (dot(n, toward_in) < 0) std::swap(t[1], t[2]);
        }
        cases[c].count = int(tris.size());
        for (size_t t = 0; t < tris.size(); ++t)
            for (int k = 0; k < 3; ++k) cases[c].edge[t * 3 + k] = tris[t][k];
    }
    return cases;
}

}  // namespace vkiso::generator
