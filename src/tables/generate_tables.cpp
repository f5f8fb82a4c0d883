// generate_tables — the one hand-checked source of vkiso's case tables.
//
// Everything the CPU reference and the shaders need to know about the
// methods is written here once, as data, and emitted at build time into
//   <out>/vkiso/tables.hpp          (C++ constexpr arrays, read by reference/ and src/)
//   <out>/vkiso/tables.glsl         (GLSL const arrays, included by shaders/)
//   <out>/vkiso/methods.glsl        (the shaders' method ids and per-method switches)
//   <out>/vkiso/method_scheme.glsl  (includes the compiled method's shaders/<name>.glsl)
//   <public>/vkiso/methods.hpp      (the installed Method enum, its list and names)
// The methods and their order come from src/tables/methods.txt; each name
// there needs its scheme below (kSchemes). No output is committed; each says
// "generated, do not edit".
//
// Conventions (SPEC §1, §2):
// - Lattice points are written in doubled coordinates relative to twice the
//   owning grid point p: a grid sample is (2i,2j,2k), a cell centre is odd in
//   all three, a face centre (CCL on the grid's outer faces) is odd in two.
// - A lattice edge has a canonical orientation a -> b where a has the smaller
//   lattice id, i.e. the smaller (z, y, x) in lexicographic order, so both
//   cells that share an edge interpolate it identically.
// - Every lattice edge a method can cut is a "slot" owned by exactly one grid
//   point; vertices are numbered by (owner point id, slot).
// - Cube corner c has bits x = c&1, y = c>>1&1, z = c>>2&1. The case index has
//   bit c set when corner c is inside (value >= iso), the paper's index bits.
//
// The Marching Cubes table is not typed: it is derived below from one rule for
// ambiguous faces, so that neighbouring cells always agree (no holes).

#include <algorithm>
#include <array>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

namespace {

using P = std::array<int, 3>;  // doubled lattice coordinates

[[noreturn]] void fail(const std::string& what) {
    std::fprintf(stderr, "generate_tables: %s\n", what.c_str());
    std::exit(1);
}
void check(bool ok, const std::string& what) {
    if (!ok) fail(what);
}

P add(P a, P b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
P sub(P a, P b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
P scale(P a, int s) { return {a[0] * s, a[1] * s, a[2] * s}; }
P axis(int a, int len = 1) {
    P e{0, 0, 0};
    e[a] = len;
    return e;
}
bool lattice_less(P a, P b) { return std::tie(a[2], a[1], a[0]) < std::tie(b[2], b[1], b[0]); }
long det3(P u, P v, P w) {
    return long(u[0]) * (v[1] * w[2] - v[2] * w[1]) - long(u[1]) * (v[0] * w[2] - v[2] * w[0]) +
           long(u[2]) * (v[0] * w[1] - v[1] * w[0]);
}

P corner(int c) { return {2 * (c & 1), 2 * (c >> 1 & 1), 2 * (c >> 2 & 1)}; }

// ---------------------------------------------------------------------------
// Slots: the lattice edges each method can cut, per owning grid point.

struct Slot {
    P a, b;          // a has the smaller lattice id
    bool even_only;  // exists only at grid points with i+j+k even (MT5's diagonals)
};

Slot slot(P a, P b, bool even_only = false) {
    if (lattice_less(b, a)) std::swap(a, b);
    return {a, b, even_only};
}

std::vector<Slot> grid_edge_slots() {
    return {slot({0, 0, 0}, {2, 0, 0}), slot({0, 0, 0}, {0, 2, 0}), slot({0, 0, 0}, {0, 0, 2})};
}

std::vector<Slot> mc_slots() { return grid_edge_slots(); }

// MT5: the face diagonals that join grid points of even parity (the central
// tetrahedron's edges in every cell, whichever its parity), owned by their
// smaller endpoint, which is then even too.
std::vector<Slot> mt5_slots() {
    auto s = grid_edge_slots();
    for (P d : {P{2, 2, 0}, P{-2, 2, 0}, P{2, 0, 2}, P{-2, 0, 2}, P{0, 2, 2}, P{0, -2, 2}})
        s.push_back(slot({0, 0, 0}, d, true));
    return s;
}

// MT6: the face diagonals parallel to (1,1,0), (1,0,1), (0,1,1) and the body
// diagonal (1,1,1), the same in every cell.
std::vector<Slot> mt6_slots() {
    auto s = grid_edge_slots();
    for (P d : {P{2, 2, 0}, P{2, 0, 2}, P{0, 2, 2}, P{2, 2, 2}}) s.push_back(slot({0, 0, 0}, d));
    return s;
}

// CCL: grid edges; the cell centre to its 8 corners; the centre to the next
// centre in +x, +y, +z; and on the grid's outer faces, the face centre to the
// face's 4 corners and to the one cell centre beside it (either side; only
// one exists at a time). 3 + 8 + 3 + 3*6 = 32 slots, one 32-bit mask.
std::vector<Slot> ccl_slots() {
    auto s = grid_edge_slots();
    const P centre{1, 1, 1};
    for (int c = 0; c < 8; ++c) s.push_back(slot(centre, corner(c)));
    for (int a = 0; a < 3; ++a) s.push_back(slot(centre, add(centre, axis(a, 2))));
    for (int a = 0; a < 3; ++a) {
        const int u = (a + 1) % 3, v = (a + 2) % 3;
        const P face = add(axis(u), axis(v));
        for (P c : {P{0, 0, 0}, axis(u, 2), add(axis(u, 2), axis(v, 2)), axis(v, 2)})
            s.push_back(slot(face, c));
        s.push_back(slot(face, add(face, axis(a))));
        s.push_back(slot(face, sub(face, axis(a))));
    }
    return s;
}

// ---------------------------------------------------------------------------
// Tetrahedra. Each is stored positively oriented (det(v1-v0, v2-v0, v3-v0) > 0)
// so that one 16-case table orients every triangle toward increasing values.

constexpr int kTetEdge[6][2] = {{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}};

struct EdgeRef {
    P owner;  // grid offset of the owning point, each in -1..1
    int slot;
};

struct Tet {
    std::array<P, 4> v;
    std::array<EdgeRef, 6> edge;
};

Tet oriented(std::array<P, 4> v) {
    const long d = det3(sub(v[1], v[0]), sub(v[2], v[0]), sub(v[3], v[0]));
    check(d != 0, "degenerate tetrahedron");
    if (d < 0) std::swap(v[2], v[3]);
    return {v, {}};
}

// Finds the one (owner, slot) of `slots` that holds lattice edge (a, b), where
// the owner's parity is `parity` plus the offset's (for MT5's even_only slots).
EdgeRef find_edge(const std::vector<Slot>& slots, P a, P b, int parity) {
    if (lattice_less(b, a)) std::swap(a, b);
    std::vector<EdgeRef> found;
    for (int oz = -1; oz <= 1; ++oz)
        for (int oy = -1; oy <= 1; ++oy)
            for (int ox = -1; ox <= 1; ++ox) {
                const P o{ox, oy, oz};
                const bool even = ((parity + ox + oy + oz) & 1) == 0;
                for (int s = 0; s < int(slots.size()); ++s) {
                    if (slots[s].even_only && !even) continue;
                    if (add(scale(o, 2), slots[s].a) == a && add(scale(o, 2), slots[s].b) == b)
                        found.push_back({o, s});
                }
            }
    check(found.size() == 1, "a tetrahedron edge is not owned by exactly one slot");
    return found[0];
}

void link_edges(std::vector<Tet>& tets, const std::vector<Slot>& slots, int parity) {
    for (Tet& t : tets)
        for (int e = 0; e < 6; ++e) t.edge[e] = find_edge(slots, t.v[kTetEdge[e][0]], t.v[kTetEdge[e][1]], parity);
}

// MT5: a central tetrahedron on the four corners of the cell's parity and one
// tetrahedron cut off at each of the other four corners. Group 0 is for cells
// with i+j+k even, group 1 for odd ones, so that in both the central
// tetrahedron sits on globally even grid points and face diagonals match.
std::vector<Tet> mt5_tets(const std::vector<Slot>& slots) {
    std::vector<Tet> all;
    for (int parity = 0; parity < 2; ++parity) {
        std::vector<Tet> group;
        std::vector<P> central;
        for (int c = 0; c < 8; ++c)
            if ((__builtin_popcount(c) & 1) == parity) central.push_back(corner(c));
        group.push_back(oriented({central[0], central[1], central[2], central[3]}));
        for (int c = 0; c < 8; ++c)
            if ((__builtin_popcount(c) & 1) != parity)
                group.push_back(oriented({corner(c), corner(c ^ 1), corner(c ^ 2), corner(c ^ 4)}));
        link_edges(group, slots, parity);
        all.insert(all.end(), group.begin(), group.end());
    }
    return all;
}

// MT6: six tetrahedra around the body diagonal from corner 0 to corner 7, one
// per order in which the path 0 -> 7 takes the three axes.
std::vector<Tet> mt6_tets(const std::vector<Slot>& slots) {
    std::vector<Tet> tets;
    std::array<int, 3> order{0, 1, 2};
    do {
        const int e1 = 1 << order[0], e2 = 1 << order[1];
        tets.push_back(oriented({corner(0), corner(e1), corner(e1 | e2), corner(7)}));
    } while (std::next_permutation(order.begin(), order.end()));
    link_edges(tets, slots, 0);
    return tets;
}

// CCL: the face of grid point p normal to axis a (spanning +u and +v) lies
// between the centre below it (cell p - e_a) and the centre above it (cell p).
// Each of the face's 4 edges with the two centres makes a tetrahedron. On the
// grid's outer faces the missing centre is replaced by the face centre, so the
// tetrahedra still fill the whole grid box. Variants: 0 interior, 1 low
// boundary (no centre below), 2 high boundary (no centre above).
std::vector<Tet> ccl_tets(const std::vector<Slot>& slots) {
    std::vector<Tet> tets;
    for (int a = 0; a < 3; ++a) {
        const int u = (a + 1) % 3, v = (a + 2) % 3;
        const P face = add(axis(u), axis(v));
        const P below = sub(face, axis(a)), above = add(face, axis(a));
        const P ring[4] = {{0, 0, 0}, axis(u, 2), add(axis(u, 2), axis(v, 2)), axis(v, 2)};
        for (int variant = 0; variant < 3; ++variant) {
            const P lo = variant == 1 ? face : below;
            const P hi = variant == 2 ? face : above;
            for (int e = 0; e < 4; ++e) tets.push_back(oriented({lo, hi, ring[e], ring[(e + 1) % 4]}));
        }
    }
    link_edges(tets, slots, 0);
    return tets;
}

// The 16 tetrahedron cases: up to two triangles, as lists of tetrahedron
// edges, wound so the normal points toward the inside (bit 1) vertices.
struct TetCase {
    int count = 0;
    std::array<int, 6> edge{};
};

using V = std::array<double, 3>;
V vsub(V a, V b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
V cross(V a, V b) { return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]}; }
double dot(V a, V b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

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

// ---------------------------------------------------------------------------
// Marching Cubes, derived. On each cube face the cut edges are joined in
// pairs by segments; on an ambiguous face (diagonal corners alike, 4 cut
// edges) the inside (bit 1) corners are kept apart. The rule depends only on
// the face's four corners, so the two cells sharing a face draw the same
// segments and the surface has no holes. The segments of a case close into
// loops; each loop is fanned into triangles.

constexpr int kCubeEdge[12][2] = {{0, 1}, {2, 3}, {4, 5}, {6, 7},   // along x
                                  {0, 2}, {1, 3}, {4, 6}, {5, 7},   // along y
                                  {0, 4}, {1, 5}, {2, 6}, {3, 7}};  // along z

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

struct McCase {
    int count = 0;
    std::array<int, 15> edge{};
};

std::array<McCase, 256> mc_cases() {
    const auto faces = cube_faces();
    std::array<McCase, 256> cases{};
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

std::array<EdgeRef, 12> mc_cube_edges(const std::vector<Slot>& slots) {
    std::array<EdgeRef, 12> refs{};
    for (int e = 0; e < 12; ++e) refs[e] = find_edge(slots, corner(kCubeEdge[e][0]), corner(kCubeEdge[e][1]), 0);
    return refs;
}

// ---------------------------------------------------------------------------
// Emission.

const char* kBanner = "generated by src/tables/generate_tables.cpp at build time: do not edit";
const char* kMethodsBanner =
    "generated by src/tables/generate_tables.cpp from src/tables/methods.txt at build time: do not edit";

template <class F>
std::string join(int n, F item, const char* sep = ", ") {
    std::string s;
    for (int i = 0; i < n; ++i) {
        if (i) s += sep;
        s += item(i);
    }
    return s;
}
std::string off(P p) { return "{" + std::to_string(p[0]) + ", " + std::to_string(p[1]) + ", " + std::to_string(p[2]) + "}"; }
std::string num(int v) { return std::to_string(v); }

struct Scheme {
    std::string name;  // C++ / GLSL identifier stem: "Mt5" for method mt5
    std::vector<Slot> slots;
    std::vector<Tet> tets;
    int tets_per_point = 0;  // the most tetrahedra one grid point owns (reference/<method>.cpp)
    int tets_per_run = 0;    // tetrahedra a point owns in a row of `tets` (shaders/<method>.glsl's tet_runs)
};

std::vector<P> near_points(const Scheme& s, bool cube_corners);

std::string cpp_slots(const Scheme& s) {
    return "inline constexpr std::array<Slot, " + num(int(s.slots.size())) + "> k" + s.name + "Slots = {{\n" +
           join(int(s.slots.size()),
                [&](int i) {
                    return "    {" + off(s.slots[i].a) + ", " + off(s.slots[i].b) + ", " +
                           (s.slots[i].even_only ? "true" : "false") + "}";
                },
                ",\n") +
           "\n}};\n";
}

std::string cpp_ref(const EdgeRef& r) { return "{" + off(r.owner) + ", " + num(r.slot) + "}"; }

std::string cpp_tets(const Scheme& s) {
    if (s.tets.empty()) return "";
    return "inline constexpr std::array<Tet, " + num(int(s.tets.size())) + "> k" + s.name + "Tets = {{\n" +
           join(int(s.tets.size()),
                [&](int i) {
                    const Tet& t = s.tets[i];
                    return "    {{{" + join(4, [&](int k) { return off(t.v[k]); }) + "}}, {{" +
                           join(6, [&](int k) { return cpp_ref(t.edge[k]); }) + "}}}";
                },
                ",\n") +
           "\n}};\n";
}

// The lattice points near a grid point (near_points), for src/cpu/scheme.hpp.
std::string cpp_near_points(const Scheme& s) {
    const auto pts = near_points(s, s.tets.empty());
    return "// The lattice points a grid point's slots and cells name, in lattice-id order (at most 32).\n"
           "inline constexpr std::array<Offset, " + num(int(pts.size())) + "> k" + s.name + "NearPoints = {{" +
           join(int(pts.size()), [&](int i) { return off(pts[std::size_t(i)]); }) + "}};\n";
}

// The shaders read the tables from one texel buffer of ints (constant
// arrays indexed at run time would be copied into every invocation). The
// generator lays the words out once: tables.hpp gets them as kGpuTables for
// upload, tables.glsl gets their offsets and one accessor per table.
int pack_ref(const EdgeRef& r) {
    return (r.owner[0] + 1) | (r.owner[1] + 1) << 2 | (r.owner[2] + 1) << 4 | r.slot << 6;
}

struct GpuTables {
    std::vector<int> words;
    std::string glsl;
    // Appends a table of n items of `width` ints (1 or 3) read back as `type`.
    template <class F>
    void add(const std::string& name, const char* type, int n, int width, F word) {
        const int offset = int(words.size());
        for (int i = 0; i < n * width; ++i) words.push_back(word(i));
        const std::string at = "table_word(" + num(offset) + " + " + (width == 3 ? "3 * i" : "i");
        if (width == 3)
            glsl += "ivec3 " + name + "(int i) { return ivec3(" + at + "), " + at + " + 1), " + at + " + 2)); }\n";
        else if (std::string(type) == "bool")
            glsl += "bool " + name + "(int i) { return " + at + ") != 0; }\n";
        else
            glsl += "int " + name + "(int i) { return " + at + "); }\n";
    }
};

// The lattice points a grid point's slots and tetrahedra (or cube corners)
// name, in lattice-id order: at most 32, so one uint holds a bit for each.
// The shaders find which of them exist and are inside once per point, in
// straight-line code, and answer every slot and tetrahedron from those bits.
std::vector<P> near_points(const Scheme& s, bool cube_corners) {
    std::vector<P> pts;
    for (const Slot& sl : s.slots) pts.insert(pts.end(), {sl.a, sl.b});
    for (const Tet& t : s.tets) pts.insert(pts.end(), t.v.begin(), t.v.end());
    if (cube_corners)
        for (int c = 0; c < 8; ++c) pts.push_back(corner(c));
    std::sort(pts.begin(), pts.end(), lattice_less);
    pts.erase(std::unique(pts.begin(), pts.end()), pts.end());
    check(pts.size() <= 32, s.name + " names more than 32 lattice points around a grid point");
    return pts;
}

int near_index(const std::vector<P>& pts, P p) {
    return int(std::find(pts.begin(), pts.end(), p) - pts.begin());
}

// Near point i of grid point p, as a lattice coordinate in GLSL.
std::string near_point_at(const std::vector<P>& pts, int i) {
    return "2 * p + ivec3(" + num(pts[i][0]) + ", " + num(pts[i][1]) + ", " + num(pts[i][2]) + ")";
}

// The body of k<M>NearInside: bit i for each near point i of `fresh`, read
// from the samples. With lattice points between samples (CCL's centres,
// each the mean of 8), every sample the points need is read once into a
// variable and each mean summed from those, in Lattice::value's order
// (lattice_value in lattice.glsl; support() says the order): the centres
// around a point share most of their samples. Reads are clamped into the
// slab (near_sample), and a point that does not exist ignores its value.
// Point fresh[j] sets bit bit_of[j] (its own where bit_of is empty).
std::string near_inside_reads(const std::vector<P>& pts, const std::vector<int>& fresh, const std::vector<int>& bit_of = {}) {
    auto bit = [&](std::size_t j) { return num(1 << (bit_of.empty() ? fresh[j] : bit_of[j])) + "u"; };
    auto at = [&](int i) { return near_point_at(pts, i); };
    const bool half = std::any_of(fresh.begin(), fresh.end(), [&](int i) { return ((pts[i][0] | pts[i][1] | pts[i][2]) & 1) != 0; });
    std::string out;
    if (!half) {
        for (std::size_t j = 0; j < fresh.size(); ++j)
            out += "    if ((exists & " + num(1 << fresh[j]) + "u) != 0u && lattice_inside(" + at(fresh[j]) + ")) bits |= " + bit(j) + ";\n";
        return out;
    }
    // A near point's samples (offsets from p), in support order: the bits
    // of the support's index go to the odd axes, x first.
    auto supports = [&](int i) {
        std::vector<P> q{{0, 0, 0}};
        for (int a = 0; a < 3; ++a) {
            const int o = pts[i][a];
            const int lo = o >= 0 ? o / 2 : -((1 - o) / 2);  // floor(o / 2)
            if ((o & 1) == 0) {
                for (P& x : q) x[a] = lo;
                continue;
            }
            std::vector<P> both;
            for (const P& x : q) both.push_back(x), both.back()[a] = lo;
            for (const P& x : q) both.push_back(x), both.back()[a] = lo + 1;
            // Keep support order: bit b of the index is this axis, so the
            // second half of the list comes after the first.
            q = both;
        }
        return q;
    };
    std::vector<P> reads;
    for (const int i : fresh)
        for (const P& q : supports(i))
            if (std::find(reads.begin(), reads.end(), q) == reads.end()) reads.push_back(q);
    auto var = [&](P q) { return "s" + num(int(std::find(reads.begin(), reads.end(), q) - reads.begin())); };
    for (const P& q : reads)
        out += "    const float " + var(q) + " = near_sample(p, ivec3(" + num(q[0]) + ", " + num(q[1]) + ", " + num(q[2]) + "));\n";
    for (std::size_t j = 0; j < fresh.size(); ++j) {
        const int i = fresh[j];
        const std::vector<P> q = supports(i);
        std::string value = var(q[0]);
        // The arithmetic is lattice_math.h's (the centre's mean) and
        // lattice.glsl's (value_inside); only the reads are written here.
        if (q.size() > 1) {
            out += "    {\n        float sum = " + var(q[0]) + ";\n";
            for (std::size_t k = 1; k < q.size(); ++k) out += "        sum = add_to_mean(sum, " + var(q[k]) + ");\n";
            out += "        if ((exists & " + num(1 << i) + "u) != 0u && value_inside(mean_of(sum, support_weight(" +
                   num(q.size() == 4 ? 2 : 3) + ")))) bits |= " + bit(j) + ";\n    }\n";
        } else {
            out += "    if ((exists & " + num(1 << i) + "u) != 0u && value_inside(" + value + ")) bits |= " + bit(j) + ";\n";
        }
    }
    return out;
}

void add_near_points(GpuTables& g, const Scheme& s, const std::vector<P>& pts) {
    const std::string n = s.name;
    auto at = [&](int i) { return near_point_at(pts, i); };
    g.glsl += "// Bit i: near point i of grid point p exists (k" + n + "NearExists), is inside (k" + n + "NearInside).\n";
    g.glsl += "uint k" + n + "NearExists(ivec3 p) {\n    uint bits = 0u;\n";
    for (int i = 0; i < int(pts.size()); ++i) g.glsl += "    if (lattice_exists(" + at(i) + ")) bits |= " + num(1 << i) + "u;\n";
    g.glsl += "    return bits;\n}\n";
    g.glsl += "uint k" + n + "NearInside(ivec3 p, uint exists) {\n    uint bits = 0u;\n";
    std::vector<int> all(pts.size());
    for (int i = 0; i < int(pts.size()); ++i) all[std::size_t(i)] = i;
    g.glsl += near_inside_reads(pts, all);
    g.glsl += "    return bits;\n}\n";
    // The same, given `before`, the bits of grid point p - (1, 0, 0): a near
    // point of p that is one of its x-neighbour's (its offset less 2 in x)
    // takes that one's bit instead of reading samples again. (CLASSIFY
    // takes a row's points in turn; for MC half the corners come so.)
    g.glsl += "uint k" + n + "NearInsideAfter(ivec3 p, uint exists, uint before) {\n    uint bits = 0u;\n";
    std::vector<int> fresh, carried, carried_from;
    for (int i = 0; i < int(pts.size()); ++i) {
        const int k = near_index(pts, {pts[i][0] + 2, pts[i][1], pts[i][2]});
        if (k < int(pts.size())) {
            g.glsl += "    bits |= ((before >> " + num(k) + "u) & 1u) << " + num(i) + "u;\n";
            carried.push_back(i);
            carried_from.push_back(k);
        } else {
            fresh.push_back(i);
        }
    }
    g.glsl += near_inside_reads(pts, fresh);
    g.glsl += "    return bits;\n}\n";
    // For a row's first turn: the bits k<M>NearInsideAfter takes from
    // `before`, read for grid point p (whose `exists` it is) as p - (1, 0, 0)
    // would have them, so that every turn runs the same code. (Turn 0 as a
    // copy of its own made CLASSIFY's pipeline half as large again to build.)
    g.glsl += "uint k" + n + "NearInsideBefore(ivec3 p, uint exists) {\n    uint bits = 0u;\n";
    g.glsl += near_inside_reads(pts, carried, carried_from);
    g.glsl += "    return bits;\n}\n";
    // Mirrors Walk::emit_vertices: which slots exist and the surface cuts,
    // from the near points' bits, in straight-line code with the points
    // written in (as fetches from the tables they would cost CLASSIFY a
    // gather each, three a slot).
    const int ns = int(s.slots.size());
    g.glsl += "// Bit s: slot s of the grid point exists and the surface cuts it (`odd`: the grid point's parity,\n"
              "// where the even-only slots do not exist).\n";
    g.glsl += "uint k" + n + "CutMask(uint exists, uint inside, bool odd) {\n    const uint even = odd ? 0u : 1u;\n"
              "    uint mask = 0u;\n";
    for (int i = 0; i < ns; ++i) {
        const std::string a = num(near_index(pts, s.slots[i].a)) + "u", b = num(near_index(pts, s.slots[i].b)) + "u";
        g.glsl += "    mask |= ((exists >> " + a + ") & (exists >> " + b + ") & ((inside >> " + a + ") ^ (inside >> " + b +
                  "))" + (s.slots[i].even_only ? " & even" : "") + " & 1u) << " + num(i) + "u;\n";
    }
    g.glsl += "    return mask;\n}\n";
    if (s.tets.empty()) return;
    // Each tetrahedron's four corners among the near points, a byte each of
    // a word (GENERATE's tet_case shifts the bits by them).
    g.add("k" + n + "TetPoints", "int", int(s.tets.size()), 1, [&](int t) {
        int word = 0;
        for (int v = 0; v < 4; ++v) word |= near_index(pts, s.tets[t].v[v]) << (8 * v);
        return word;
    });
    // What every run of tets_per_run tetrahedra would own, by the near
    // points' inside bits, four bits a run (run k in bits 4(k % 8) of word
    // k / 8): straight-line code with the corners written in, once per
    // point. (Four fetches from the tables a tetrahedron, and one for its
    // count, were a third of CLASSIFY's time for MT5 and CCL; a constant
    // array indexed at run time is worse still on llvmpipe.)
    const int runs = int(s.tets.size()) / s.tets_per_run;
    check(runs * s.tets_per_run == int(s.tets.size()) && runs <= 16 && 2 * s.tets_per_run < 16,
          s.name + "'s runs of tetrahedra must fill four bits each of two words");
    g.glsl += "const int k" + n + "TetsPerRun = " + num(s.tets_per_run) + ";\n";
    g.glsl += "uvec2 k" + n + "RunTriangles(uint inside) {\n    uvec2 n = uvec2(0u);\n";
    for (int t = 0; t < int(s.tets.size()); ++t) {
        const int k = t / s.tets_per_run;
        std::string c;
        for (int v = 0; v < 4; ++v)
            c += (v ? " | " : "") + std::string("((inside >> ") + num(near_index(pts, s.tets[t].v[v])) + "u) & 1u)" +
                 (v ? " << " + num(v) + "u" : "");
        g.glsl += "    n." + std::string(k < 8 ? "x" : "y") + " += kTetTriangleCount(" + c + ") << " + num(4 * (k % 8)) + "u;\n";
    }
    g.glsl += "    return n;\n}\n";
}

// Up to this many slots, a slot's ends are selects among constants in the
// shaders rather than table reads (add_scheme).
constexpr int kSlotsAsSelects = 9;

void add_scheme(GpuTables& g, const Scheme& s, const std::array<TetCase, 16>& tet) {
    const std::string n = s.name;
    const int ns = int(s.slots.size());
    const auto pts = near_points(s, s.tets.empty());
    add_near_points(g, s, pts);
    if (s.tets.empty()) {  // Marching Cubes: the cube's 256-case index from its corners among the near points
        g.glsl += "int kMcCubeCase(uint inside) {\n    uint index = 0u;\n";
        for (int c = 0; c < 8; ++c)
            g.glsl += "    index |= ((inside >> " + num(near_index(pts, corner(c))) + "u) & 1u) << " + num(c) + "u;\n";
        g.glsl += "    return int(index);\n}\n";
    }
    check(!s.tets.empty() || ns <= 8, "MC's slots must fit below the cube case CLASSIFY keeps beside them (scheme.glsl)");
    // The slots' lattice ends, which GENERATE asks for at a slot it knows
    // only at run time: with few slots, a chain of selects among constants
    // (no memory read at all); with many (CCL's 32), from the tables.
    const auto ends = [&](const std::string& name, auto end) {
        if (ns > kSlotsAsSelects) {
            g.add(name, "ivec3", ns, 3, [&](int i) { return end(s.slots[i / 3])[i % 3]; });
            return;
        }
        auto vec = [&](int i) { const P e = end(s.slots[i]); return "ivec3(" + num(e[0]) + ", " + num(e[1]) + ", " + num(e[2]) + ")"; };
        std::string chain = vec(ns - 1);
        for (int i = ns - 2; i >= 0; --i) chain = "i == " + num(i) + " ? " + vec(i) + " : " + chain;
        g.glsl += "ivec3 " + name + "(int i) { return " + chain + "; }\n";
    };
    ends("k" + n + "SlotA", [](const Slot& sl) { return sl.a; });
    ends("k" + n + "SlotB", [](const Slot& sl) { return sl.b; });
    if (s.tets.empty()) return;
    const int nt = int(s.tets.size());
    // kTetEdge[t][kTetTriangleEdges[c][k]]: the packed edge reference of
    // corner k of the triangles of tetrahedron t in case c (item 96t + 6c +
    // k), one fetch an index where GENERATE would make two in a row.
    g.add("k" + n + "TetTriangleRefs", "int", nt * 96, 1, [&](int i) {
        const int t = i / 96, c = i % 96 / 6, k = i % 6;
        return k < 3 * tet[c].count ? pack_ref(s.tets[t].edge[tet[c].edge[k]]) : 0;
    });
}

// ---------------------------------------------------------------------------
// Methods: methods.txt gives their names and order; kSchemes their tables.

constexpr int kMt5TetsPerCell = 5;  // kMt5Tets: [cell parity][5]
constexpr int kCclTetsPerFace = 4;  // kCclTets: [axis][variant: interior, low, high][4]

Scheme mc_scheme() { return {"Mc", mc_slots(), {}, 0, 0}; }
Scheme mt5_scheme() {
    Scheme s{"Mt5", mt5_slots(), {}, kMt5TetsPerCell, kMt5TetsPerCell};  // one split a cell
    s.tets = mt5_tets(s.slots);
    check(s.tets.size() == 2 * kMt5TetsPerCell, "MT5 has two splits of 5 tetrahedra");
    return s;
}
Scheme mt6_scheme() {
    Scheme s{"Mt6", mt6_slots(), {}, 0, 0};
    s.tets = mt6_tets(s.slots);
    s.tets_per_point = s.tets_per_run = int(s.tets.size());
    return s;
}
Scheme ccl_scheme() {
    Scheme s{"Ccl", ccl_slots(), {}, 3 * kCclTetsPerFace, kCclTetsPerFace};  // a point owns 3 faces, a run each
    s.tets = ccl_tets(s.slots);
    check(s.slots.size() <= 32, "CCL needs more than 32 slots");
    check(s.tets.size() == 3 * 3 * kCclTetsPerFace, "CCL has 3 axes x 3 variants x 4 tetrahedra");
    return s;
}

// Every scheme a method may have, by the method's name in methods.txt.
const std::map<std::string, Scheme (*)()> kSchemes = {
    {"mc", mc_scheme}, {"mt5", mt5_scheme}, {"mt6", mt6_scheme}, {"ccl", ccl_scheme}};

struct Method {
    std::string name;   // as methods.txt spells it: mt5
    std::string title;  // what it is, for the enum's comments
    Scheme scheme;
};

// Reads methods.txt: "name title..." a line; '#' to the end of a line is a comment.
std::vector<Method> read_methods(const std::string& path) {
    std::ifstream f(path);
    if (!f) fail("cannot read " + path);
    std::vector<Method> methods;
    for (std::string line; std::getline(f, line);) {
        line = line.substr(0, line.find('#'));
        std::istringstream words(line);
        std::string name, title, word;
        if (!(words >> name)) continue;
        while (words >> word) title += (title.empty() ? "" : " ") + word;
        bool ident = name[0] >= 'a' && name[0] <= 'z';
        for (char c : name) ident &= (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9');
        check(ident, path + ": '" + name + "' is no method name (a lower-case letter, then letters and digits)");
        for (const Method& m : methods) check(m.name != name, path + " names " + name + " twice");
        const auto scheme = kSchemes.find(name);
        check(scheme != kSchemes.end(), path + " names " + name + ", for which generate_tables has no scheme");
        methods.push_back({name, title, scheme->second()});
    }
    for (const auto& scheme : kSchemes) {
        const std::string& name = scheme.first;  // not a structured binding: clang's lambdas cannot capture one
        check(std::any_of(methods.begin(), methods.end(), [&](const Method& m) { return m.name == name; }),
              "generate_tables has a scheme for " + name + ", which " + path + " does not list");
    }
    return methods;
}

std::string upper(std::string s) {
    for (char& c : s) c = char(std::toupper(static_cast<unsigned char>(c)));
    return s;
}

// Whether some of the method's lattice points lie between samples (cell or
// face centres): only then do the shaders compile that path.
bool half_points(const Scheme& s) {
    for (const P& p : near_points(s, s.tets.empty()))
        if ((p[0] | p[1] | p[2]) & 1) return true;
    return false;
}

// The public header: the enum, its list and its names. It includes nothing
// else of vkiso's, so it installs as it is.
std::string methods_hpp(const std::vector<Method>& methods) {
    const int n = int(methods.size());
    std::string choices;
    for (int i = 0; i < n; ++i) choices += (i == 0 ? "" : i + 1 == n ? " or " : ", ") + methods[i].name;
    return std::string("// ") + kMethodsBanner + "\n#pragma once\n\n" +
           "#include <cstddef>\n#include <string_view>\n\nnamespace vkiso {\n\n" +
           "// The extraction methods (SPEC §2), in the order of methods.txt.\nenum class Method {\n" +
           join(n, [&](int i) { return "    " + methods[i].name + ",  // " + methods[i].title; }, "\n") + "\n};\n" +
           "inline constexpr Method kAllMethods[] = {" +
           join(n, [&](int i) { return "Method::" + methods[i].name; }) + "};\n" +
           "inline constexpr std::size_t kMethodCount = " + num(n) + ";\n" +
           "// Each method's name, by its value: what method_name gives and parse_method reads.\n" +
           "inline constexpr std::string_view kMethodNames[] = {" +
           join(n, [&](int i) { return "\"" + methods[i].name + "\""; }) + "};\n" +
           "// The names as a help text or an error lists them.\n" +
           "inline constexpr std::string_view kMethodChoices = \"" + choices + "\";\n\n}  // namespace vkiso\n";
}

// The part of tables.hpp that goes by method: each one's tables by its
// vkiso::Method value, and the lists for the few places that must name a
// method's own function or shader (reference's <name>_tets, spirv::classify_<name>).
std::string cpp_methods(const std::vector<Method>& methods, int mc_max_triangles) {
    const int n = int(methods.size());
    auto each = [&](auto item) { return join(n, [&](int i) { return item(methods[i]); }); };
    auto list = [&](bool tets_only) {
        std::string s;
        for (const Method& m : methods)
            if (!tets_only || !m.scheme.tets.empty()) s += " X(" + m.name + ")";
        return s;
    };
    return "// By method (src/tables/methods.txt), indexed by vkiso::Method.\n"
           "inline constexpr std::array<std::span<const Slot>, " + num(n) + "> kMethodSlots = {" +
           each([](const Method& m) { return "k" + m.scheme.name + "Slots"; }) + "};\n" +
           "inline constexpr std::array<std::span<const Tet>, " + num(n) + "> kMethodTets = {" +
           each([](const Method& m) {
               return m.scheme.tets.empty() ? std::string("std::span<const Tet>{}") : "k" + m.scheme.name + "Tets";
           }) + "};\n" +
           "inline constexpr std::array<std::span<const Offset>, " + num(n) + "> kMethodNearPoints = {" +
           each([](const Method& m) { return "k" + m.scheme.name + "NearPoints"; }) + "};\n" +
           "// The most triangles one grid point owns: a cube's most, or 2 per tetrahedron it owns.\n" +
           "inline constexpr std::array<int, " + num(n) + "> kMethodMaxTriangles = {" +
           each([&](const Method& m) {
               return num(m.scheme.tets.empty() ? mc_max_triangles : 2 * m.scheme.tets_per_point);
           }) + "};\n" +
           "// X(name) for each method in order, name its vkiso::Method value and file stem.\n" +
           "#define VKISO_METHODS(X)" + list(false) + "\n" +
           "// The same for the methods that cut tetrahedra (reference/<name>.cpp defines <name>_tets).\n" +
           "#define VKISO_TET_METHODS(X)" + list(true) + "\n\n";
}

std::string methods_glsl(const std::vector<Method>& methods) {
    std::string g = std::string("// ") + kMethodsBanner + "\n" +
                    "#ifndef VKISO_METHODS_GLSL\n#define VKISO_METHODS_GLSL\n\n" +
                    "// Method ids, the values of vkiso::Method. The per-method shaders are compiled with\n" +
                    "// -DVKISO_METHOD=VKISO_METHOD_<NAME> (cmake/embed_shaders.cmake); the shared ones without.\n";
    for (int i = 0; i < int(methods.size()); ++i) g += "#define VKISO_METHOD_" + upper(methods[i].name) + " " + num(i) + "\n";
    g += "\n// VKISO_HALF_POINTS: 1 where the method has lattice points between samples (cell or face\n"
         "// centres), so that only its shaders compile that path. VKISO_NEAR_IN_CUT_WORD: 1 where it\n"
         "// cuts tetrahedra and its slots and near points fit 16 bits each (scheme.glsl).\n"
         "// VKISO_SLOTS_FROM_POINT: 1 where every slot of grid point p runs from p (generate.comp).\n"
         "#ifndef VKISO_METHOD\n#define VKISO_HALF_POINTS 0\n#define VKISO_NEAR_IN_CUT_WORD 0\n#define VKISO_SLOTS_FROM_POINT 0\n";
    for (const Method& m : methods) {
        const bool near_in_word = !m.scheme.tets.empty() && m.scheme.slots.size() <= 16 && near_points(m.scheme, false).size() <= 16;
        const bool from_point = std::all_of(m.scheme.slots.begin(), m.scheme.slots.end(), [](const Slot& s) { return s.a == P{0, 0, 0}; });
        g += "#elif VKISO_METHOD == VKISO_METHOD_" + upper(m.name) + "\n#define VKISO_HALF_POINTS " +
             num(half_points(m.scheme) ? 1 : 0) + "\n#define VKISO_NEAR_IN_CUT_WORD " + num(near_in_word ? 1 : 0) +
             "\n#define VKISO_SLOTS_FROM_POINT " + num(from_point ? 1 : 0) + "\n";
    }
    return g + "#else\n#error \"VKISO_METHOD must be one of VKISO_METHOD_*\"\n#endif\n\n#endif\n";
}

std::string method_scheme_glsl(const std::vector<Method>& methods) {
    std::string g = std::string("// ") + kMethodsBanner + "\n" +
                    "// The scheme of the method being compiled: shaders/<name>.glsl.\n";
    for (int i = 0; i < int(methods.size()); ++i)
        g += std::string(i == 0 ? "#if" : "#elif") + " VKISO_METHOD == VKISO_METHOD_" + upper(methods[i].name) +
             "\n#include \"" + methods[i].name + ".glsl\"\n";
    return g + "#else\n#error \"VKISO_METHOD must be one of VKISO_METHOD_*\"\n#endif\n";
}

void write_file(const std::string& path, const std::string& text) {
    // Write beside and rename, so an interrupted build leaves no half file.
    const std::string tmp = path + ".tmp";
    {
        std::ofstream f(tmp, std::ios::binary);
        f << text;
        if (!f) fail("cannot write " + tmp);
    }
    if (std::rename(tmp.c_str(), path.c_str()) != 0) fail("cannot rename " + tmp);
}

}  // namespace

int main(int argc, char** argv) {
    if (argc != 4) fail("usage: generate_tables METHODS.txt OUT_DIR PUBLIC_DIR");
    const std::string out = std::string(argv[2]) + "/vkiso/", pub = std::string(argv[3]) + "/vkiso/";

    const std::vector<Method> methods = read_methods(argv[1]);
    std::vector<const Scheme*> schemes;
    for (const Method& m : methods) schemes.push_back(&m.scheme);
    const auto mc = std::find_if(methods.begin(), methods.end(), [](const Method& m) { return m.name == "mc"; });
    check(mc != methods.end(), "the cube tables are Marching Cubes': methods.txt must list mc");
    const auto tet = tet_cases();
    const auto mcc = mc_cases();
    const auto mce = mc_cube_edges(mc->scheme.slots);
    int mc_max_triangles = 0;
    for (const McCase& c : mcc) mc_max_triangles = std::max(mc_max_triangles, c.count);

    std::ostringstream h;
    h << "// " << kBanner << "\n#pragma once\n#include <array>\n#include <cstdint>\n#include <span>\n\n"
      << "namespace vkiso::tables {\n\n"
      << "struct Offset { int x, y, z; };\n"
      << "// A lattice edge a -> b in doubled coordinates relative to 2p; a has the smaller lattice id.\n"
      << "struct Slot { Offset a, b; bool even_only; };\n"
      << "// The vertex of a lattice edge: slot `slot` of grid point p + owner.\n"
      << "struct EdgeRef { Offset owner; int slot; };\n"
      << "// A positively oriented tetrahedron: vertices in doubled coordinates relative to 2p.\n"
      << "struct Tet { std::array<Offset, 4> v; std::array<EdgeRef, 6> edge; };\n\n";
    for (const Scheme* s : schemes) h << cpp_slots(*s) << cpp_tets(*s) << cpp_near_points(*s) << "\n";
    h << "inline constexpr int kMaxSlots = 32;\n"
      << "inline constexpr int kMt5TetsPerCell = " << kMt5TetsPerCell << ";   // kMt5Tets: [cell parity][5]\n"
      << "inline constexpr int kCclTetsPerFace = " << kCclTetsPerFace
      << ";   // kCclTets: [axis][variant: interior, low, high][4]\n\n";
    h << cpp_methods(methods, mc_max_triangles);
    h << "inline constexpr std::array<std::array<int, 2>, 6> kTetEdgeVertices = {{"
      << join(6, [](int e) { return "{" + num(kTetEdge[e][0]) + ", " + num(kTetEdge[e][1]) + "}"; }) << "}};\n";
    h << "inline constexpr std::array<int, 16> kTetTriangleCount = {"
      << join(16, [&](int c) { return num(tet[c].count); }) << "};\n";
    h << "inline constexpr std::array<std::array<int, 6>, 16> kTetTriangleEdges = {{\n"
      << join(16, [&](int c) { return "    {" + join(6, [&](int k) { return num(tet[c].edge[k]); }) + "}"; }, ",\n")
      << "\n}};\n\n";
    h << "inline constexpr std::array<std::array<int, 2>, 12> kCubeEdgeCorners = {{"
      << join(12, [](int e) { return "{" + num(kCubeEdge[e][0]) + ", " + num(kCubeEdge[e][1]) + "}"; }) << "}};\n";
    h << "inline constexpr std::array<EdgeRef, 12> kMcCubeEdges = {{"
      << join(12, [&](int e) { return cpp_ref(mce[e]); }) << "}};\n";
    h << "inline constexpr std::array<int, 256> kMcTriangleCount = {"
      << join(256, [&](int c) { return num(mcc[c].count); }) << "};\n";
    h << "inline constexpr std::array<std::array<int, 15>, 256> kMcTriangleEdges = {{\n"
      << join(256, [&](int c) { return "    {" + join(15, [&](int k) { return num(mcc[c].edge[k]); }) + "}"; }, ",\n")
      << "\n}};\n\n";

    // How far from grid point p the samples behind its near points reach on
    // each axis: a lattice point at doubled coordinate c reads samples
    // floor(c/2) .. ceil(c/2). Over every method and axis, it is how far
    // RANGES and NEIGHBOURHOOD widen a span's and a segment's range
    // (select.comp); each method's own in y and z are the rows SELECT reads
    // for its spans (MC's and MT6's stay within their cell, MT5's diagonals
    // reach back a row in y, CCL's the next cells' centres).
    int reach_low = 0, reach_high = 0;
    std::vector<std::array<int, 4>> method_rows;  // {y low, y high, z low, z high}
    for (const Scheme* s : schemes) {
        std::array<int, 6> r{};  // low, high on x, y, z
        for (const P& c : near_points(*s, s->tets.empty()))
            for (int a = 0; a < 3; ++a) {
                r[2 * a] = std::min(r[2 * a], c[a] >= 0 ? c[a] / 2 : -((1 - c[a]) / 2));
                r[2 * a + 1] = std::max(r[2 * a + 1], (c[a] + 1) / 2);
            }
        method_rows.push_back({r[2], r[3], r[4], r[5]});
        reach_low = std::min({reach_low, r[0], r[2], r[4]});
        reach_high = std::max({reach_high, r[1], r[3], r[5]});
    }
    check(-reach_low <= 8 && reach_high <= 8, "near points reach further than one segment of SELECT's neighbourhood");
    h << "// The samples behind a grid point's near points, over every method: from p + kNearSampleLow to\n"
      << "// p + kNearSampleHigh on each axis.\n"
      << "inline constexpr int kNearSampleLow = " << reach_low << ", kNearSampleHigh = " << reach_high << ";\n"
      << "// The same for each method alone, in y and z: {y low, y high, z low, z high}, by vkiso::Method.\n"
      << "inline constexpr std::array<std::array<int, 4>, " << method_rows.size() << "> kMethodNearRows = {{"
      << join(int(method_rows.size()), [&](int m) {
             const auto& r = method_rows[std::size_t(m)];
             return "{" + num(r[0]) + ", " + num(r[1]) + ", " + num(r[2]) + ", " + num(r[3]) + "}";
         })
      << "}};\n\n";

    GpuTables gpu;
    gpu.glsl += "// The samples behind a grid point's near points, over every method (tables.hpp).\n";
    gpu.glsl += "const int kNearSampleLow = " + num(reach_low) + ", kNearSampleHigh = " + num(reach_high) + ";\n";
    // A tetrahedron's triangles by its case, two bits a case of a constant
    // (CLASSIFY counts them for every tetrahedron of every point).
    unsigned tet_counts = 0;
    for (int c = 0; c < 16; ++c) {
        check(tet[c].count < 4, "a tetrahedron's triangles must fit two bits");
        tet_counts |= unsigned(tet[c].count) << (2 * c);
    }
    gpu.glsl += "// The triangles of a tetrahedron of case c: bits 2c and 2c + 1.\n"
                "const uint kTetTriangleCounts = " + num(int(tet_counts)) + "u;\n"
                "uint kTetTriangleCount(uint c) { return (kTetTriangleCounts >> (2u * c)) & 3u; }\n";
    for (const Scheme* s : schemes) add_scheme(gpu, *s, tet);

    gpu.add("kMcTriangleCount", "int", 256, 1, [&](int c) { return mcc[c].count; });
    // kMcCubeEdges[kMcTriangleEdges[c][k]], the packed edge reference of
    // each corner of each case's triangles, four to a word (byte k % 4 of
    // word 4c + k / 4): one fetch for four indices, where GENERATE would
    // make two in a row for every index it writes.
    gpu.add("kMcTriangleRefs", "int", 1024, 1, [&](int i) {
        int word = 0;
        for (int b = 0; b < 4; ++b) {
            const int k = (i % 4) * 4 + b;
            if (k >= 15) continue;
            const int ref = pack_ref(mce[std::size_t(mcc[i / 4].edge[std::size_t(k)])]);
            check(ref >= 0 && ref < 256, "an MC edge reference does not fit a byte");
            word |= ref << (8 * b);
        }
        return word;
    });

    h << "// The tables as the shaders read them (tables.glsl has the layout).\n"
      << "inline constexpr std::array<std::int32_t, " << gpu.words.size() << "> kGpuTables = {"
      << join(int(gpu.words.size()), [&](int i) { return num(gpu.words[i]); }) << "};\n\n}  // namespace vkiso::tables\n";

    std::ostringstream g;
    g << "// " << kBanner << "\n#ifndef VKISO_TABLES_GLSL\n#define VKISO_TABLES_GLSL\n\n"
      << "// " << gpu.words.size() << " words, a uniform texel buffer of R32_SINT (config.h says why).\n"
      << "layout(binding = VKISO_BINDING_TABLES) uniform isamplerBuffer tables;\n"
      << "int table_word(int i) { return texelFetch(tables, i).x; }\n\n"
      << gpu.glsl << "\n#endif\n";

    write_file(out + "tables.hpp", h.str());
    write_file(out + "tables.glsl", g.str());
    write_file(out + "methods.glsl", methods_glsl(methods));
    write_file(out + "method_scheme.glsl", method_scheme_glsl(methods));
    write_file(pub + "methods.hpp", methods_hpp(methods));
    return 0;
}
