// A topology oracle for one cell's trilinear interpolant, independent of any
// Marching Cubes table (for mc33's tests, and to show where plain MC is wrong).
//
// The level set S = {F = iso} of the trilinear interpolant F inside the unit
// cube is a compact surface properly embedded in a ball, so each of its
// components separates the cube: S has (regions of {F >= iso}) + (regions of
// {F < iso}) - 1 components (Alexander duality), and each component is the
// boundary between exactly one inside and one outside region. F is harmonic,
// so every region holds a cube corner (maximum principle): the regions are
// known once we know which corners of one sign are connected.
//
// - On the cube's faces that is exact: corners along an edge always connect
//   (F is linear there), diagonal corners of a face through the face's
//   bilinear saddle (the asymptotic decider, Nielson and Hamann 1991).
// - Through the interior it is sampled: F on an (n + 1)^3 grid, sign regions
//   flood-filled along grid lines (F is linear along each, so a path of
//   same-sign samples is a path in the region). It under-connects only where
//   a neck is thinner than 1/n: near an interior or face critical value, which
//   `conditioning` measures and the tests keep away from.
//
// Whole meshes: Betti numbers of a closed triangle mesh, and `refined`, whose
// plain-MC mesh converges to the interpolant's topology (Etiene et al. 2012,
// "Topology verification for isosurface extraction").
#pragma once

#include <vkiso/tables.hpp>
#include <vkiso/vkiso.hpp>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <numeric>
#include <random>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace vkiso::oracle {

// A cell's vertex numbers: 0-11 the cube edges (tables::kCubeEdgeCorners
// order), 12 a vertex inside the cell (mc33::kCentre).
inline constexpr int kCellCentre = 12;
using Triangle = std::array<int, 3>;
using Triangles = std::vector<Triangle>;
// Pairs of cube edges (lower first), sorted.
using EdgePairs = std::vector<std::pair<int, int>>;

// The triangles of anything with `count` and `v` (mc33::Cell).
template <class CellT>
Triangles triangles_of(const CellT& cell) {
    Triangles t(std::size_t(cell.count));
    for (int i = 0; i < cell.count; ++i)
        for (int k = 0; k < 3; ++k) t[std::size_t(i)][std::size_t(k)] = int(cell.v[std::size_t(3 * i + k)]);
    return t;
}

// Plain MC's triangles for a case (tables::kMcTriangleEdges).
inline Triangles mc_triangles(int config) {
    Triangles t(std::size_t(tables::kMcTriangleCount[std::size_t(config)]));
    for (std::size_t i = 0; i < t.size(); ++i)
        for (std::size_t k = 0; k < 3; ++k) t[i][k] = tables::kMcTriangleEdges[std::size_t(config)][3 * i + k];
    return t;
}

// ---- The interpolant --------------------------------------------------------

inline glm::dvec3 corner_position(int c) { return {double(c & 1), double(c >> 1 & 1), double(c >> 2 & 1)}; }

// F at (x, y, z) in the unit cube; values[c] at corner (c & 1, c >> 1 & 1, c >> 2 & 1).
inline double trilinear(const float values[8], double x, double y, double z) {
    auto lerp = [](double a, double b, double t) { return a + (b - a) * t; };
    const double x00 = lerp(values[0], values[1], x), x10 = lerp(values[2], values[3], x);
    const double x01 = lerp(values[4], values[5], x), x11 = lerp(values[6], values[7], x);
    return lerp(lerp(x00, x10, y), lerp(x01, x11, y), z);
}
inline double trilinear(const float values[8], glm::dvec3 p) { return trilinear(values, p.x, p.y, p.z); }

inline glm::dvec3 trilinear_gradient(const float values[8], glm::dvec3 p) {
    auto v = [&](int c) { return double(values[c]); };
    auto bilerp = [](double a, double b, double c, double d, double s, double t) {
        return (a * (1 - s) + b * s) * (1 - t) + (c * (1 - s) + d * s) * t;
    };
    return {bilerp(v(1) - v(0), v(3) - v(2), v(5) - v(4), v(7) - v(6), p.y, p.z),
            bilerp(v(2) - v(0), v(3) - v(1), v(6) - v(4), v(7) - v(5), p.x, p.z),
            bilerp(v(4) - v(0), v(5) - v(1), v(6) - v(2), v(7) - v(3), p.x, p.y)};
}

// Bit c: corner c inside (value >= iso), as the MC case index.
inline int sign_config(const float values[8], float iso) {
    int config = 0;
    for (int c = 0; c < 8; ++c) config |= (values[c] >= iso) << c;
    return config;
}

inline int cube_edge(int a, int b) {
    for (int e = 0; e < 12; ++e) {
        const auto [p, q] = tables::kCubeEdgeCorners[std::size_t(e)];
        if ((p == a && q == b) || (p == b && q == a)) return e;
    }
    return -1;
}

inline bool edge_cut(int config, int edge) {
    const auto [a, b] = tables::kCubeEdgeCorners[std::size_t(edge)];
    return (config >> a & 1) != (config >> b & 1);
}

// Where F crosses iso on a cut cube edge (exact: F is linear along it).
inline glm::dvec3 edge_point(const float values[8], float iso, int edge) {
    const auto [a, b] = tables::kCubeEdgeCorners[std::size_t(edge)];
    const double t = (double(iso) - values[a]) / (double(values[b]) - values[a]);
    return corner_position(a) + t * (corner_position(b) - corner_position(a));
}

// ---- Faces: the asymptotic decider ------------------------------------------

// Face 2 * axis + side is the face where corner bit `axis` equals `side`:
// its corners in cyclic order (corners[0] and [2] diagonal), edges[i] joining
// corners[i] and corners[(i + 1) % 4].
struct Face {
    std::array<int, 4> corners;
    std::array<int, 4> edges;
};
inline const std::array<Face, 6>& faces() {
    static const std::array<Face, 6> all = [] {
        std::array<Face, 6> f{};
        for (int axis = 0; axis < 3; ++axis)
            for (int side = 0; side < 2; ++side) {
                const int u = axis == 0 ? 1 : 0, w = axis == 2 ? 1 : 2;  // the face's two axes
                Face& face = f[std::size_t(2 * axis + side)];
                const int uv[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
                for (int i = 0; i < 4; ++i) face.corners[std::size_t(i)] = side << axis | uv[i][0] << u | uv[i][1] << w;
                for (int i = 0; i < 4; ++i)
                    face.edges[std::size_t(i)] = cube_edge(face.corners[std::size_t(i)], face.corners[std::size_t((i + 1) % 4)]);
            }
        return f;
    }();
    return all;
}

// The cut cube edges of `face`.
inline int face_cut_edges(int config, int face) {
    int n = 0;
    for (int e : faces()[std::size_t(face)].edges) n += edge_cut(config, e);
    return n;
}

// The value of the face's bilinear interpolant at its saddle (ac - bd) / (a -
// b + c - d) for corners a, b, c, d in cyclic order, relative to iso; NaN where
// the bilinear has no saddle (a - b + c - d = 0).
inline double face_saddle_offset(const float values[8], float iso, int face) {
    const auto& c = faces()[std::size_t(face)].corners;
    const double a = double(values[c[0]]) - iso, b = double(values[c[1]]) - iso;
    const double cc = double(values[c[2]]) - iso, d = double(values[c[3]]) - iso;
    const double den = a - b + cc - d;
    return den == 0 ? std::numeric_limits<double>::quiet_NaN() : (a * cc - b * d) / den;
}

// True where all four edges of `face` are cut and its two inside corners are
// connected across the face: the saddle, which then lies inside the face, is
// inside (F >= iso there). Exact in double.
inline bool face_joined(const float values[8], float iso, int face) {
    return face_cut_edges(sign_config(values, iso), face) == 4 && face_saddle_offset(values, iso, face) >= 0;
}

// How the level curve on `face` pairs the face's cut edges: a curve cuts off
// each corner that is alone in its sign on the face's boundary walk; with four
// cut edges the decider picks which diagonal pair is cut off (the outside
// corners where the inside ones are joined).
inline EdgePairs face_pairs(const float values[8], float iso, int face) {
    const Face& f = faces()[std::size_t(face)];
    const int config = sign_config(values, iso);
    EdgePairs pairs;
    auto add = [&](int a, int b) { pairs.emplace_back(std::min(a, b), std::max(a, b)); };
    const int cut = face_cut_edges(config, face);
    if (cut == 2) {
        int first = -1;
        for (int e : f.edges)
            if (edge_cut(config, e)) first < 0 ? void(first = e) : add(first, e);
    } else if (cut == 4) {
        // Cut off the corners of the sign that is not joined through the centre.
        const bool joined = face_joined(values, iso, face);
        for (int i = 0; i < 4; ++i) {
            const bool in = config >> f.corners[std::size_t(i)] & 1;
            if (in != joined) add(f.edges[std::size_t((i + 3) % 4)], f.edges[std::size_t(i)]);
        }
    }
    std::sort(pairs.begin(), pairs.end());
    return pairs;
}

// ---- Regions and components --------------------------------------------------

namespace detail {
struct UnionFind {
    std::vector<int> parent;
    explicit UnionFind(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
    int find(int x) {
        while (parent[std::size_t(x)] != x) x = parent[std::size_t(x)] = parent[std::size_t(parent[std::size_t(x)])];
        return x;
    }
    void join(int a, int b) { parent[std::size_t(find(a))] = find(b); }
};
// Labels 0, 1, ... in order of first appearance; -1 stays -1.
template <std::size_t N>
std::array<int, N> canonical(const std::array<int, N>& raw) {
    std::map<int, int> relabel;
    std::array<int, N> out{};
    for (std::size_t i = 0; i < N; ++i)
        out[i] = raw[i] < 0 ? -1 : relabel.emplace(raw[i], int(relabel.size())).first->second;
    return out;
}
template <std::size_t N>
int label_count(const std::array<int, N>& labels) {
    return labels.empty() ? 0 : 1 + *std::max_element(labels.begin(), labels.end());
}
}  // namespace detail

// The regions of {F >= iso} and {F < iso} on the cube's surface, by corner
// (labels 0, 1, ... by first appearance). Exact: edges and face deciders.
inline std::array<int, 8> face_regions(const float values[8], float iso) {
    const int config = sign_config(values, iso);
    detail::UnionFind uf(8);
    for (const auto& [a, b] : tables::kCubeEdgeCorners)
        if ((config >> a & 1) == (config >> b & 1)) uf.join(a, b);
    for (int f = 0; f < 6; ++f) {
        if (face_cut_edges(config, f) != 4) continue;
        const auto& c = faces()[std::size_t(f)].corners;
        // The joined diagonal: the inside pair where the saddle is inside, else the outside pair.
        const bool inside_joined = face_joined(values, iso, f);
        const int first = (config >> c[0] & 1) == inside_joined ? 0 : 1;
        uf.join(c[std::size_t(first)], c[std::size_t(first + 2)]);
    }
    std::array<int, 8> raw{};
    for (int c = 0; c < 8; ++c) raw[std::size_t(c)] = uf.find(c);
    return detail::canonical(raw);
}

// The regions of {F >= iso} and {F < iso} in the cube, by corner, sampled on an
// (n + 1)^3 grid (see the file's comment). Where each sign has at most one
// region on the surface, nothing can join through the interior: no sampling.
inline std::array<int, 8> corner_regions(const float values[8], float iso, int n = 32) {
    const std::array<int, 8> surface = face_regions(values, iso);
    const int config = sign_config(values, iso);
    std::set<int> in_regions, out_regions;
    for (int c = 0; c < 8; ++c) (config >> c & 1 ? in_regions : out_regions).insert(surface[std::size_t(c)]);
    if (in_regions.size() <= 1 && out_regions.size() <= 1) return surface;

    const int m = n + 1;
    std::vector<std::uint8_t> inside(std::size_t(m) * m * m);
    for (int k = 0; k < m; ++k)
        for (int j = 0; j < m; ++j) {
            // F is linear in x along a grid line: two evaluations a line.
            const double f0 = trilinear(values, 0.0, double(j) / n, double(k) / n) - iso;
            const double f1 = trilinear(values, 1.0, double(j) / n, double(k) / n) - iso;
            for (int i = 0; i < m; ++i) {
                // The line's ends are corners or edge points: keep their exact sign.
                const double f = i == 0 ? f0 : i == n ? f1 : f0 + (f1 - f0) * (double(i) / n);
                inside[std::size_t(i + m * (j + m * k))] = f >= 0;
            }
        }
    std::vector<int> label(inside.size(), -1);
    std::vector<int> stack;
    int next = 0;
    for (std::size_t s = 0; s < inside.size(); ++s) {
        if (label[s] >= 0) continue;
        label[s] = next;
        stack.assign(1, int(s));
        while (!stack.empty()) {
            const int p = stack.back();
            stack.pop_back();
            const int i = p % m, j = p / m % m, k = p / (m * m);
            const int nb[6][3] = {{i - 1, j, k}, {i + 1, j, k}, {i, j - 1, k}, {i, j + 1, k}, {i, j, k - 1}, {i, j, k + 1}};
            for (const auto& q : nb) {
                if (q[0] < 0 || q[1] < 0 || q[2] < 0 || q[0] >= m || q[1] >= m || q[2] >= m) continue;
                const std::size_t qi = std::size_t(q[0] + m * (q[1] + m * q[2]));
                if (label[qi] < 0 && inside[qi] == inside[std::size_t(p)]) {
                    label[qi] = next;
                    stack.push_back(int(qi));
                }
            }
        }
        ++next;
    }
    // Regions the surface already joins stay joined: a face path thinner than
    // the samples (a saddle near iso) must not split them.
    detail::UnionFind uf(8);
    for (int a = 0; a < 8; ++a)
        for (int b = 0; b < a; ++b) {
            const std::size_t sa = std::size_t((a & 1) * n + m * ((a >> 1 & 1) * n + m * (a >> 2 & 1) * n));
            const std::size_t sb = std::size_t((b & 1) * n + m * ((b >> 1 & 1) * n + m * (b >> 2 & 1) * n));
            if (surface[std::size_t(a)] == surface[std::size_t(b)] || label[sa] == label[sb]) uf.join(a, b);
        }
    std::array<int, 8> raw{};
    for (int c = 0; c < 8; ++c) raw[std::size_t(c)] = uf.find(c);
    return detail::canonical(raw);
}

// For each cube edge, the component of the level set through its crossing
// (labels 0, 1, ... by first appearance), -1 for an uncut edge. A component is
// the boundary between one inside and one outside region, so the pair of
// regions names it.
inline std::array<int, 12> edge_components(const float values[8], float iso, int n = 32) {
    const int config = sign_config(values, iso);
    const std::array<int, 8> region = corner_regions(values, iso, n);
    std::array<int, 12> raw{};
    for (int e = 0; e < 12; ++e) {
        auto [in, out] = tables::kCubeEdgeCorners[std::size_t(e)];
        if (!(config >> in & 1)) std::swap(in, out);
        raw[std::size_t(e)] = edge_cut(config, e) ? region[std::size_t(in)] * 8 + region[std::size_t(out)] : -1;
    }
    return detail::canonical(raw);
}

// The number of components of {F = iso} inside the cube.
inline int surface_components(const float values[8], float iso, int n = 32) {
    return detail::label_count(edge_components(values, iso, n));
}

// What decides a cell's subcase: which faces are ambiguous (bit f: four cut
// edges) and which of those join their inside corners, how many regions on the
// surface the interior joins (a tunnel), and the components.
struct Signature {
    int ambiguous_faces = 0;
    int joined_faces = 0;
    int interior_links = 0;
    int components = 0;
    bool operator==(const Signature&) const = default;
};
inline Signature signature(const float values[8], float iso, int n = 32) {
    Signature s;
    const int config = sign_config(values, iso);
    for (int f = 0; f < 6; ++f)
        if (face_cut_edges(config, f) == 4) {
            s.ambiguous_faces |= 1 << f;
            s.joined_faces |= face_joined(values, iso, f) << f;
        }
    s.interior_links = detail::label_count(face_regions(values, iso)) - detail::label_count(corner_regions(values, iso, n));
    s.components = surface_components(values, iso, n);
    return s;
}
inline std::string to_string(const Signature& s) {
    return "{ambiguous " + std::to_string(s.ambiguous_faces) + ", joined " + std::to_string(s.joined_faces) +
           ", interior links " + std::to_string(s.interior_links) + ", components " + std::to_string(s.components) + "}";
}

// How far iso is from every value where the topology inside the cube changes:
// face saddles inside their face and interior critical points near the cube
// (at most two: F = h XYZ + pX + qY + rZ + s after a shift). Infinity where
// there are none or no corner is cut; 0 where F is too degenerate to say (a
// quadratic F whose gradient vanishes on a line).
// The sampling above is reliable from about 0.01 (values of order 1, n = 32).
inline double conditioning(const float values[8], float iso) {
    double margin = std::numeric_limits<double>::infinity();
    const int config = sign_config(values, iso);
    if (config == 0 || config == 255) return margin;  // no surface: nothing to decide
    for (int f = 0; f < 6; ++f) {
        const auto& c = faces()[std::size_t(f)].corners;
        const double a = values[c[0]], b = values[c[1]], cc = values[c[2]], d = values[c[3]];
        const double den = a - b + cc - d;
        if (std::abs(den) < 1e-9) continue;  // no saddle: level curves are lines
        // Saddle of a + (b - a) s + (d - a) t + den st at s = (a - d) / den, t = (a - b) / den.
        const double s = (a - d) / den, t = (a - b) / den;
        if (s > -0.02 && s < 1.02 && t > -0.02 && t < 1.02) margin = std::min(margin, std::abs(face_saddle_offset(values, iso, f)));
    }
    auto v = [&](int i) { return double(values[i]); };
    const double b = v(1) - v(0), c = v(2) - v(0), d = v(4) - v(0);
    const double e = v(0) - v(1) - v(2) + v(3), f = v(0) - v(2) - v(4) + v(6), g = v(0) - v(1) - v(4) + v(5);
    const double h = -v(0) + v(1) + v(2) - v(3) + v(4) - v(5) - v(6) + v(7);
    auto near_cube = [](glm::dvec3 p) {
        return p.x > -0.02 && p.x < 1.02 && p.y > -0.02 && p.y < 1.02 && p.z > -0.02 && p.z < 1.02;
    };
    if (std::abs(h) < 1e-9) {
        // F is quadratic: one critical point, where the linear gradient vanishes.
        const double det = 2 * e * f * g;
        if (std::abs(det) < 1e-12) return 0;
        // Solve [0 e g; e 0 f; g f 0] p = -(b, c, d) by Cramer's rule.
        auto det3 = [](glm::dvec3 a, glm::dvec3 b2, glm::dvec3 c2) { return glm::dot(a, glm::cross(b2, c2)); };
        const glm::dvec3 c0{0, e, g}, c1{e, 0, f}, c2{g, f, 0}, rhs{-b, -c, -d};
        const glm::dvec3 point{det3(rhs, c1, c2) / det, det3(c0, rhs, c2) / det, det3(c0, c1, rhs) / det};
        if (near_cube(point)) margin = std::min(margin, std::abs(trilinear(values, point) - iso));
        return margin;
    }
    const double x0 = -f / h, y0 = -g / h, z0 = -e / h;
    const double p = b + e * y0 + g * z0 + h * y0 * z0, q = c + e * x0 + f * z0 + h * x0 * z0;
    const double r = d + f * y0 + g * x0 + h * x0 * y0;
    const int zeros = (std::abs(p) < 1e-9) + (std::abs(q) < 1e-9) + (std::abs(r) < 1e-9);
    // One of p, q, r zero: no critical point; two or three: lines of them, all
    // at F's value at the shift (a cell next to a constant border, F = -1 + h xyz).
    if (zeros >= 2) return std::min(margin, std::abs(trilinear(values, x0, y0, z0) - iso));
    if (zeros == 1) return margin;
    const double square = -p * q * r / (h * h * h);  // (XYZ)^2
    if (square > 0)
        for (double sign : {-1.0, 1.0}) {
            const double xyz = sign * std::sqrt(square);
            const glm::dvec3 point{x0 - xyz * h / p, y0 - xyz * h / q, z0 - xyz * h / r};
            if (near_cube(point)) margin = std::min(margin, std::abs(trilinear(values, point) - iso));
        }
    return margin;
}

// Values in [-1, 1] with the signs of `config` at iso 0 (|value| >= 1e-3, so no
// crossing sits on a corner) and conditioning at least `margin`.
inline std::array<float, 8> random_cell(int config, std::mt19937& rng, double margin = 0.02) {
    std::uniform_real_distribution<float> u(1e-3f, 1.0f);
    std::array<float, 8> values{};
    do {
        for (int c = 0; c < 8; ++c) values[std::size_t(c)] = config >> c & 1 ? u(rng) : -u(rng);
    } while (conditioning(values.data(), 0.0f) < margin);
    return values;
}

// ---- A cell's triangles -------------------------------------------------------

// Which component of the triangles (union over shared vertex numbers) each
// cube edge's vertex is in (labels by first appearance), -1 if unused.
inline std::array<int, 12> cell_edge_components(const Triangles& triangles) {
    detail::UnionFind uf(13);
    std::array<bool, 13> used{};
    for (const Triangle& t : triangles)
        for (int k = 0; k < 3; ++k) {
            used[std::size_t(t[std::size_t(k)])] = true;
            uf.join(t[std::size_t(k)], t[std::size_t((k + 1) % 3)]);
        }
    std::array<int, 12> raw{};
    for (int e = 0; e < 12; ++e) raw[std::size_t(e)] = used[std::size_t(e)] ? uf.find(e) : -1;
    return detail::canonical(raw);
}
inline int cell_components(const Triangles& triangles) { return detail::label_count(cell_edge_components(triangles)); }

// The cube face both cube edges lie on, or -1.
inline int common_face(int a, int b) {
    for (int f = 0; f < 6; ++f) {
        const auto& e = faces()[std::size_t(f)].edges;
        if (std::count(e.begin(), e.end(), a) && std::count(e.begin(), e.end(), b)) return f;
    }
    return -1;
}

// The triangles' boundary segments on `face`: edges between two cube-edge
// vertices of that face that belong to one triangle only.
inline EdgePairs cell_face_pairs(const Triangles& triangles, int face) {
    std::map<std::pair<int, int>, int> uses;
    for (const Triangle& t : triangles)
        for (int k = 0; k < 3; ++k) {
            const int a = t[std::size_t(k)], b = t[std::size_t((k + 1) % 3)];
            ++uses[{std::min(a, b), std::max(a, b)}];
        }
    EdgePairs pairs;
    for (const auto& [edge, count] : uses)
        if (count == 1 && edge.second < kCellCentre && common_face(edge.first, edge.second) == face) pairs.push_back(edge);
    return pairs;
}

// Empty when the triangles form an oriented surface whose boundary lies on the
// cube's faces: vertices are 0-12 and cube-edge ones on cut edges, no triangle
// repeats a vertex, each directed edge is used once, an edge on a face belongs
// to one triangle and every other edge (between interior points) to two, once
// in each direction. Otherwise what is wrong. An inner edge may run along a
// face, as a tube cannot always avoid, between opposite sides of an upper
// face (x, y or z = 1; odd faces()) or neighbouring sides of a lower one:
// the cell across the face sees it as the other kind, so the two never run
// the same one (src/tables/mc33_cells.hpp's chord_ok).
inline std::string cell_surface_problem(const Triangles& triangles, int config) {
    std::map<std::pair<int, int>, int> directed;
    for (const Triangle& t : triangles) {
        for (int v : t)
            if (v < 0 || v > kCellCentre || (v < kCellCentre && !edge_cut(config, v)))
                return "vertex " + std::to_string(v) + " is not on a cut edge";
        if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) return "a triangle repeats a vertex";
        for (int k = 0; k < 3; ++k)
            if (++directed[{t[std::size_t(k)], t[std::size_t((k + 1) % 3)]}] > 1) return "a directed edge is used twice";
    }
    for (const auto& [edge, count] : directed) {
        const auto [a, b] = edge;
        const int face = a < kCellCentre && b < kCellCentre ? common_face(a, b) : -1;
        const bool twin = directed.count({b, a}) > 0;
        // Parallel cube edges of one face are opposite sides of it.
        const bool parallel = a / 4 == b / 4;
        if (face >= 0 && twin && (face % 2 == 1) != parallel)
            return "inner edge " + std::to_string(a) + "-" + std::to_string(b) + " along " + (face % 2 ? "upper" : "lower") +
                   " face " + std::to_string(face) + " between " + (parallel ? "opposite" : "neighbouring") + " sides";
        if (face >= 0 && !twin) continue;  // a boundary segment
        if (!twin) return "interior edge " + std::to_string(a) + "-" + std::to_string(b) + " has no twin";
    }
    return "";
}

// Empty when the triangles have the interpolant's topology: the same level
// curves on every face and the same components (which cut edges each one
// passes through); otherwise the first difference.
inline std::string topology_mismatch(const float values[8], float iso, const Triangles& triangles, int n = 32) {
    for (int f = 0; f < 6; ++f)
        if (cell_face_pairs(triangles, f) != face_pairs(values, iso, f)) return "face " + std::to_string(f) + "'s curves differ";
    const std::array<int, 12> want = edge_components(values, iso, n), got = cell_edge_components(triangles);
    if (got != want)
        return "components differ: " + std::to_string(detail::label_count(got)) + " for " +
               std::to_string(detail::label_count(want));
    return "";
}

// A cell vertex's position: a cube edge's crossing, or for the centre the mean
// of the cell's crossings (where mc33 puts its interior vertex, near enough for
// the winding check).
inline glm::dvec3 cell_vertex(const float values[8], float iso, int vertex) {
    if (vertex < kCellCentre) return edge_point(values, iso, vertex);
    const int config = sign_config(values, iso);
    glm::dvec3 sum{0.0};
    int n = 0;
    for (int e = 0; e < 12; ++e)
        if (edge_cut(config, e)) sum += edge_point(values, iso, e), ++n;
    return sum / double(n);
}

// How many components of the triangles face decreasing values: their
// area-weighted normals, summed against F's gradient direction at each
// triangle's centroid, come out negative (the triangles should face
// increasing values).
inline int wrongly_wound_components(const float values[8], float iso, const Triangles& triangles) {
    const std::array<int, 12> component = cell_edge_components(triangles);
    std::map<int, double> agreement;
    for (const Triangle& t : triangles) {
        const glm::dvec3 a = cell_vertex(values, iso, t[0]), b = cell_vertex(values, iso, t[1]), c = cell_vertex(values, iso, t[2]);
        const glm::dvec3 g = trilinear_gradient(values, (a + b + c) / 3.0);
        const double len = glm::length(g);
        const int edge = t[0] < kCellCentre ? t[0] : t[1];
        agreement[component[std::size_t(edge)]] += len > 0 ? glm::dot(glm::cross(b - a, c - a), g / len) : 0.0;
    }
    int wrong = 0;
    for (const auto& [label, sum] : agreement) wrong += sum <= 0;
    return wrong;
}

// ---- Whole meshes --------------------------------------------------------------

// The Betti numbers of a closed 2-manifold triangle mesh: its components and
// each one's genus (2 - 2g = V - E + F), sorted.
struct MeshTopology {
    int components = 0;
    std::vector<int> genera;
    bool operator==(const MeshTopology&) const = default;
};
inline std::string to_string(const MeshTopology& t) {
    std::string s = std::to_string(t.components) + " components, genera";
    for (int g : t.genera) s += " " + std::to_string(g);
    return s;
}
inline MeshTopology mesh_topology(const Mesh& mesh) {
    detail::UnionFind uf(mesh.vertex_count());
    for (std::size_t i = 0; i < mesh.indices.size(); i += 3) {
        uf.join(int(mesh.indices[i]), int(mesh.indices[i + 1]));
        uf.join(int(mesh.indices[i]), int(mesh.indices[i + 2]));
    }
    std::map<int, long long> chi;  // by component root: V - E + F
    std::set<std::pair<std::uint32_t, std::uint32_t>> edges;
    std::vector<bool> used(mesh.vertex_count());
    for (std::size_t i = 0; i < mesh.indices.size(); i += 3) {
        const int root = uf.find(int(mesh.indices[i]));
        chi[root] += 1;
        for (int k = 0; k < 3; ++k) {
            const std::uint32_t a = mesh.indices[i + std::size_t(k)], b = mesh.indices[i + std::size_t((k + 1) % 3)];
            if (edges.insert({std::min(a, b), std::max(a, b)}).second) chi[root] -= 1;
            if (!used[a]) used[a] = true, chi[root] += 1;
        }
    }
    MeshTopology t;
    t.components = int(chi.size());
    for (const auto& [root, x] : chi) t.genera.push_back(int((2 - x) / 2));
    std::sort(t.genera.begin(), t.genera.end());
    return t;
}

// Vertices whose triangles do not form one fan (a manifold mesh has none):
// for each vertex, the edges opposite it must chain into a single cycle.
inline std::size_t nonmanifold_vertices(const Mesh& mesh) {
    std::vector<std::vector<std::pair<std::uint32_t, std::uint32_t>>> link(mesh.vertex_count());
    for (std::size_t i = 0; i < mesh.indices.size(); i += 3)
        for (int k = 0; k < 3; ++k)
            link[mesh.indices[i + std::size_t(k)]].emplace_back(mesh.indices[i + std::size_t((k + 1) % 3)],
                                                               mesh.indices[i + std::size_t((k + 2) % 3)]);
    std::size_t bad = 0;
    for (const auto& fan : link) {
        if (fan.empty()) continue;
        std::map<std::uint32_t, std::uint32_t> next;
        for (const auto& [a, b] : fan) next[a] = b;
        std::uint32_t at = fan[0].first;
        std::size_t steps = 0;
        do {
            const auto it = next.find(at);
            if (it == next.end()) break;
            at = it->second;
            ++steps;
        } while (at != fan[0].first && steps <= fan.size());
        bad += steps != fan.size() || next.size() != fan.size();
    }
    return bad;
}

// The grid refined `factor` times per axis by trilinear interpolation inside
// each cell: the refined field's trilinear interpolant is the original's, and
// plain MC's choices on its sub-cells only matter near critical values, so
// its mesh has the interpolant's topology where iso keeps away from them
// (Etiene et al. 2012).
inline Volume refined(const VolumeView& volume, int factor) {
    Volume out;
    out.nx = (volume.nx - 1) * std::size_t(factor) + 1;
    out.ny = (volume.ny - 1) * std::size_t(factor) + 1;
    out.nz = (volume.nz - 1) * std::size_t(factor) + 1;
    out.spacing = volume.spacing / float(factor);
    out.origin = volume.origin;
    out.samples.resize(out.size());
    for (std::size_t k = 0; k < out.nz; ++k)
        for (std::size_t j = 0; j < out.ny; ++j)
            for (std::size_t i = 0; i < out.nx; ++i) {
                const std::size_t ci = std::min(i / std::size_t(factor), volume.nx - 2);
                const std::size_t cj = std::min(j / std::size_t(factor), volume.ny - 2);
                const std::size_t ck = std::min(k / std::size_t(factor), volume.nz - 2);
                float corner[8];
                for (int c = 0; c < 8; ++c)
                    corner[c] = volume.at(ci + std::size_t(c & 1), cj + std::size_t(c >> 1 & 1), ck + std::size_t(c >> 2 & 1));
                out.samples[out.index(i, j, k)] = float(trilinear(corner, double(i) / factor - double(ci), double(j) / factor - double(cj),
                                                                  double(k) / factor - double(ck)));
            }
    return out;
}

// The least conditioning (above) of the grid's cells.
inline double grid_conditioning(const VolumeView& volume, float iso) {
    double margin = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k + 1 < volume.nz; ++k)
        for (std::size_t j = 0; j + 1 < volume.ny; ++j)
            for (std::size_t i = 0; i + 1 < volume.nx; ++i) {
                float corner[8];
                for (int c = 0; c < 8; ++c)
                    corner[c] = volume.at(i + std::size_t(c & 1), j + std::size_t(c >> 1 & 1), k + std::size_t(c >> 2 & 1));
                margin = std::min(margin, conditioning(corner, iso));
            }
    return margin;
}

// n^3 samples: a border of -1 (outside, so the surface closes inside the
// grid) around `interior(i, j, k, rng)`; then every cell's conditioning is
// brought to `margin`, so the refined field's mesh shows the interpolant's
// topology: a min-conflicts search redraws one corner of a cell short of it
// at a time, kept where no more of the 8 cells around that sample fall short.
// Throws vkiso::Error if 200 passes do not get there.
template <class Interior>
Volume conditioned_field(std::size_t n, std::uint32_t seed, double margin, Interior interior) {
    std::mt19937 rng(seed);
    Volume v;
    v.nx = v.ny = v.nz = n;
    v.samples.assign(n * n * n, -1.0f);
    auto interior_point = [&](std::size_t i, std::size_t j, std::size_t k) {
        return i > 0 && j > 0 && k > 0 && i + 1 < n && j + 1 < n && k + 1 < n;
    };
    for (std::size_t k = 1; k + 1 < n; ++k)
        for (std::size_t j = 1; j + 1 < n; ++j)
            for (std::size_t i = 1; i + 1 < n; ++i) v.samples[v.index(i, j, k)] = interior(i, j, k, rng);
    auto short_cell = [&](std::size_t i, std::size_t j, std::size_t k) {
        float corner[8];
        for (int c = 0; c < 8; ++c) corner[c] = v.at(i + std::size_t(c & 1), j + std::size_t(c >> 1 & 1), k + std::size_t(c >> 2 & 1));
        return conditioning(corner, 0.0f) < margin;
    };
    // The cells around sample (i, j, k) (all in the grid: it is interior).
    auto short_around = [&](std::size_t i, std::size_t j, std::size_t k) {
        int count = 0;
        for (int c = 0; c < 8; ++c) count += short_cell(i - std::size_t(c & 1), j - std::size_t(c >> 1 & 1), k - std::size_t(c >> 2 & 1));
        return count;
    };
    for (int pass = 0; pass < 200; ++pass) {
        bool all_good = true;
        for (std::size_t k = 0; k + 1 < n; ++k)
            for (std::size_t j = 0; j + 1 < n; ++j)
                for (std::size_t i = 0; i + 1 < n; ++i) {
                    if (!short_cell(i, j, k)) continue;
                    all_good = false;
                    const int c = int(rng() % 8);
                    const std::size_t a = i + std::size_t(c & 1), b = j + std::size_t(c >> 1 & 1), d = k + std::size_t(c >> 2 & 1);
                    if (!interior_point(a, b, d)) continue;
                    float& sample = v.samples[v.index(a, b, d)];
                    const float old = sample;
                    const int before = short_around(a, b, d);
                    sample = interior(a, b, d, rng);
                    if (short_around(a, b, d) > before) sample = old;
                }
        if (all_good) return v;
    }
    throw Error("conditioned_field: no field for seed " + std::to_string(seed));
}

inline float uniform_sample(std::size_t, std::size_t, std::size_t, std::mt19937& rng) {
    return std::uniform_real_distribution<float>(-1.0f, 1.0f)(rng);
}
// Signs alternating like a 3-D checkerboard: every interior cell is case 13.
inline float checkerboard_sample(std::size_t i, std::size_t j, std::size_t k, std::mt19937& rng) {
    const float m = std::uniform_real_distribution<float>(0.05f, 1.0f)(rng);
    return (i + j + k) % 2 ? m : -m;
}

}  // namespace vkiso::oracle
