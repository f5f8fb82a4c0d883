// The lattice points near a grid point: those its slots and its cells
// (tetrahedra, or the cube's corners) name. The shaders find which of them
// exist and are inside once per point, in straight-line code, and answer
// every slot and cell from those bits; the fast CPU path keeps the same list
// (src/cpu/scheme.hpp, from tables::kMethodNearPoints).
#include "generator.hpp"

#include <algorithm>

namespace vkiso::generator {

std::vector<P> near_points(const Scheme& s) {
    std::vector<P> pts;
    for (const Slot& sl : s.slots) pts.insert(pts.end(), {sl.a, sl.b});
    switch (s.kind) {
        case Kind::cube:
            for (int c = 0; c < 8; ++c) pts.push_back(corner(c));
            break;
        case Kind::tetrahedra:
            for (const Tet& t : s.tets) pts.insert(pts.end(), t.v.begin(), t.v.end());
            break;
    }
    std::sort(pts.begin(), pts.end(), lattice_less);
    pts.erase(std::unique(pts.begin(), pts.end()), pts.end());
    check(pts.size() <= 32, s.name + " names more than 32 lattice points around a grid point");
    return pts;
}

int near_index(const std::vector<P>& pts, P p) { return int(std::find(pts.begin(), pts.end(), p) - pts.begin()); }

bool half_points(const Scheme& s) {
    for (const P& p : near_points(s))
        if ((p[0] | p[1] | p[2]) & 1) return true;
    return false;
}

// A lattice point at doubled coordinate c reads samples floor(c/2) ..
// ceil(c/2). Over every method and axis, it is how far RANGES and
// NEIGHBOURHOOD widen a span's and a segment's range (select.comp); each
// method's own in y and z are the rows SELECT reads for its spans (MC's and
// MT6's stay within their cell, MT5's diagonals reach back a row in y, CCL's
// the next cells' centres).
NearReach near_reach(const std::vector<Method>& methods) {
    NearReach reach;
    for (const Method& m : methods) {
        std::array<int, 6> r{};  // low, high on x, y, z
        for (const P& c : near_points(m.scheme))
            for (int a = 0; a < 3; ++a) {
                r[2 * a] = std::min(r[2 * a], floor_half(c[a]));
                r[2 * a + 1] = std::max(r[2 * a + 1], (c[a] + 1) / 2);
            }
        reach.rows.push_back({r[2], r[3], r[4], r[5]});
        reach.low = std::min({reach.low, r[0], r[2], r[4]});
        reach.high = std::max({reach.high, r[1], r[3], r[5]});
    }
    check(-reach.low <= 8 && reach.high <= 8, "near points reach further than one segment of SELECT's neighbourhood");
    return reach;
}

}  // namespace vkiso::generator
