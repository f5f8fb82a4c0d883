// Marching Cubes 33 (Chernyaev 1995; Lewiner et al. 2003): the triangles of
// one cell whose topology is that of the trilinear interpolant of its corner
// values, decided from the values alone. Written as rules, not as a table of
// Chernyaev's 33 configurations: the face cuts give the surface's loops on
// the cube, the interior test says which of them a tube joins, and every
// configuration's triangles follow (tests/mc33_test.cpp checks each of them
// against the interpolant itself).
//
//   FACES     an ambiguous face (its inside corners on one diagonal) joins
//             its inside corners where the bilinear saddle is inside: with
//             w = value - iso, where w(P) w(R) >= w(S) w(U), P and R inside
//             (the asymptotic decider, Nielson and Hamann 1991, without its
//             division). Both cells of a face compute the same two products.
//   INTERIOR  along each axis, the slices of the cell are bilinear squares;
//             their saddle's discriminant Q(t) = W0 W2 - W1 W3 is quadratic
//             in t. Where its extremum t* lies inside the cell and the slice
//             there is ambiguous and decided against both ends of the range
//             of slices that stay ambiguous around it (a face or the place
//             where a corner's edge is cut), the inside (or outside) corners
//             of that slice are joined through the interior only: a tunnel,
//             and the surface is a tube between the loops round the two
//             patches of the cube's surface it joins.
//   TRIANGLES a cell with no joined face and no tunnel takes Marching Cubes'
//             own case (the table keeps inside corners apart), so mc33
//             refines mc and changes nothing else; otherwise each loop is a
//             disk (triangulate_loop; fanned from the cell's interior
//             vertex where it would run an edge along a face against
//             chord_ok) and each tube a strip between its loops.
//
// Arithmetic: float, each product and sum rounded once, in the order
// written, every result below the smallest normal float flushed to zero
// (flushed()), no division and no square root: IEEE add, subtract and
// multiply are correctly rounded on every Vulkan device, so every device
// takes the same decisions. A product equal to its comparand decides for
// the inside (>=), as a sample equal to the iso-value is inside.
#pragma once

#include "label_cells.hpp"

#include <array>
#include <bit>
#include <cstdint>

namespace vkiso::mc33 {

inline constexpr int kCentre = 12;  // a cell's vertex 12: its interior vertex; 0-11: the cube edges

// The most triangles a cell has: 14 (tests/mc33_reference_test.cpp counts
// every case, face cut and tunnel).
inline constexpr int kMostTriangles = 14;

struct Cell {
    int count = 0;                                      // triangles
    std::array<std::uint8_t, 3 * kMostTriangles> v{};  // three vertices each, wound toward increasing values
    bool centre = false;                                // a triangle uses vertex 12
    // Inner edges along a face of the kind this side may not run (chord_ok):
    // a tube's that no strip and fan avoid. The neighbour across the face
    // may run the same one (an edge in four triangles).
    int forced_chords = 0;
};

// What decided a cell (for tests and counts).
struct Decision {
    int inside = 0;     // bit c: corner c's value >= iso
    int ambiguous = 0;  // bit f: face f (label_cells::kFaceCorners) is ambiguous
    int joined = 0;     // bit f: ambiguous face f joins its inside corners
    int tunnels = 0;    // tubes through the interior
};

// A float below the smallest normal one as a zero of its sign (on the bits,
// so a device that flushes itself agrees).
inline float flushed(float x) {
    const std::uint32_t b = std::bit_cast<std::uint32_t>(x);
    return (b & 0x7f800000u) == 0u ? std::bit_cast<float>(b & 0x80000000u) : x;
}
inline float mul(float a, float b) { return flushed(a * b); }
inline float add(float a, float b) { return flushed(a + b); }
inline float sub(float a, float b) { return flushed(a - b); }

namespace detail {

// Union-find over the 8 corners.
struct Patches {
    std::array<int, 8> parent{0, 1, 2, 3, 4, 5, 6, 7};
    int find(int c) {
        while (parent[std::size_t(c)] != c) c = parent[std::size_t(c)] = parent[std::size_t(parent[std::size_t(c)])];
        return c;
    }
    void join(int a, int b) { parent[std::size_t(find(a))] = find(b); }
};

// Whether a cell may run an inner edge between cube edges a and b: always
// where they share no face; along an upper face (x, y or z = 1) only
// between opposite (parallel) edges, along a lower one only between
// neighbouring (perpendicular) ones. The neighbour across the face sees it
// as the other kind, so the two cells never run the same inner edge along
// it (which would be in four triangles).
inline bool chord_ok(int a, int b) {
    const int faces = label_cells::shared_faces_of(a, b);
    if (!faces) return true;
    const bool parallel = a / 4 == b / 4;  // (cube edges 0-3 along x, 4-7 along y, 8-11 along z)
    return faces & label_cells::kLowerFaces ? !parallel : parallel;
}

// Doubled midpoint of cube edge e, for the strip's tie-break by length.
inline std::array<int, 3> midpoint(int e) {
    const auto& c = tables::kCubeEdgeCorners[std::size_t(e)];
    return {(c[0] & 1) + (c[1] & 1), (c[0] >> 1 & 1) + (c[1] >> 1 & 1), (c[0] >> 2 & 1) + (c[1] >> 2 & 1)};
}
inline int chord_length2(int a, int b) {
    const auto p = midpoint(a), q = midpoint(b);
    return (p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]) + (p[2] - q[2]) * (p[2] - q[2]);
}

inline void emit(Cell& out, int a, int b, int c) {
    std::uint8_t* t = &out.v[std::size_t(3 * out.count++)];
    t[0] = std::uint8_t(a), t[1] = std::uint8_t(b), t[2] = std::uint8_t(c);
    out.centre |= a == kCentre || b == kCentre || c == kCentre;
}

// A tube that no strip and fan can cut within chord_ok: any triangulation of
// the annulus between loops a and b whose inner edges keep the rule, found
// by search. Cut along a bridge chord (a0, b_s), the annulus is the polygon
// a0 a1 .. a_{n-1} a0 b_s .. b_s (b walked backward, as in the strip, so
// that a triangle of polygon corners i < k < j is wound as the strip's
// are); a triangulation of that polygon is one of the annulus where no
// inner edge comes twice once the two copies of a0 and b_s are glued. The
// search takes the polygon's edge (i, j) and each apex k in turn, with an
// inner edge refused if it is against the rule or already taken (a loop
// edge, the bridge, or another inner edge). In every (case, joins, tunnel
// codes) entry where the strip fails (220 of 66,000) it finds one within
// a few dozen steps (mc33_reference_test).
class Annulus {
public:
    Annulus(const int* a, int n, const int* b, int m) : a_(a), n_(n), b_(b), m_(m) {}

    bool cut(Cell& out) {
        for (int s = 0; s < m_; ++s) {
            if (!chord_ok(a_[0], b_[s])) continue;  // the bridge is an inner edge too
            corners_ = 0, taken_ = 0, triangles_ = 0;
            for (int i = 0; i < n_; ++i) corner_[corners_++] = a_[i];
            corner_[corners_++] = a_[0];
            for (int j = m_; j >= 0; --j) corner_[corners_++] = b_[((s - j) % m_ + m_) % m_];
            for (int i = 0; i < n_; ++i) take(a_[i], a_[(i + 1) % n_]);
            for (int j = 0; j < m_; ++j) take(b_[j], b_[(j + 1) % m_]);
            take(a_[0], b_[s]);
            todo_[0] = {0, corners_ - 1};
            if (search(1)) {
                for (int t = 0; t < triangles_; ++t) emit(out, triangle_[t][0], triangle_[t][1], triangle_[t][2]);
                return true;
            }
        }
        return false;
    }

private:
    static int key(int u, int v) { return u < v ? 16 * u + v : 16 * v + u; }
    bool taken(int u, int v) const {
        for (int x = 0; x < taken_; ++x)
            if (edge_[x] == key(u, v)) return true;
        return false;
    }
    void take(int u, int v) { edge_[taken_++] = key(u, v); }
    bool side(int i, int j) const { return j == i + 1 || (i == 0 && j == corners_ - 1); }
    // Triangulates the polygon edges todo_[0 .. pending - 1] (each with the
    // corners between its ends).
    bool search(int pending) {
        if (pending == 0) return true;
        const auto [i, j] = todo_[pending - 1];
        for (int k = i + 1; k < j; ++k) {
            const int u = corner_[i], v = corner_[k], w = corner_[j];
            if (u == v || v == w || u == w) continue;
            const bool new_ik = !side(i, k), new_kj = !side(k, j);
            if (new_ik && (taken(u, v) || !chord_ok(u, v))) continue;
            if (new_kj && (taken(v, w) || !chord_ok(v, w))) continue;
            const int taken_before = taken_;
            if (new_ik) take(u, v);
            if (new_kj) take(v, w);
            triangle_[triangles_++] = {u, v, w};
            int next = pending - 1;
            const std::array<int, 2> edge_ij = todo_[next];
            if (k > i + 1) todo_[next++] = {i, k};
            if (j > k + 1) todo_[next++] = {k, j};
            if (search(next)) return true;
            todo_[pending - 1] = edge_ij;
            --triangles_;
            taken_ = taken_before;
        }
        return false;
    }

    const int *a_, n_, *b_, m_;
    int corners_ = 0, taken_ = 0, triangles_ = 0;
    std::array<int, 14> corner_{};
    std::array<int, 64> edge_{};
    std::array<std::array<int, 3>, 14> triangle_{};
    std::array<std::array<int, 2>, 14> todo_{};
};

// A tube between loops a (n edges) and b (m edges), both oriented as the
// boundary of the surface: a strip that walks a forward and b backward, one
// triangle a step, from a chord (a0, b_s) back to it (triangle k runs from
// chord k to chord k + 1). A chord would come twice (an edge in four
// triangles) where all of one loop's steps come together, so those orders
// are not taken. A chord along a face against chord_ok is one the neighbour
// across it may run too: every such "bad" chord is taken by one fan round
// the interior vertex (where no disk of the cell has it), whose region is
// the strip but its longest run of good chords (fan_of). Of every start and
// order that allows, the one with the fewest bad chords, then the fewest
// along faces, then the shortest; the first where they tie. Where none
// allows it, the cheapest, its bad chords kept and counted. (At most 12
// edges in all: C(12, 6) = 924 orders.)
inline void strip(const int* a, int n, const int* b, int m, Cell& out) {
    const int steps_n = n + m;
    const unsigned all = (1u << steps_n) - 1u;
    // The strip of start s and steps: its triangles, its bad chords (bit k:
    // chord k), and its cost.
    auto triangles_of = [&](int s, unsigned steps, int (*tri)[3], unsigned& bad) {
        auto bv = [&](int j) { return b[((s - j) % m + m) % m]; };
        bad = 0;
        long cost = 0;
        for (int k = 0, i = 0, j = 0; k < steps_n; ++k) {
            if (!chord_ok(a[i % n], bv(j))) bad |= 1u << k;
            cost += (label_cells::on_one_face(a[i % n], bv(j)) ? 1000L : 0L) + chord_length2(a[i % n], bv(j));
            if (steps >> k & 1) tri[k][0] = bv(j + 1), tri[k][1] = bv(j), tri[k][2] = a[i % n], ++j;
            else tri[k][0] = a[i % n], tri[k][1] = a[(i + 1) % n], tri[k][2] = bv(j), ++i;
        }
        return cost + 100000L * std::popcount(bad);
    };
    // The fan that replaces bad chords k0 .. k1 (cyclic, with any good ones between): its
    // region, triangles k0 - 1 .. k1, on the region's boundary (each
    // triangle's loop edge, chord k0 - 1 and chord k1 + 1, as the triangles
    // run them: in triangle k an a step (a_i, a_i+1, b_j) runs chord k + 1
    // from its second vertex and chord k from its third, a b step
    // (b_j+1, b_j, a_i) chord k from its second and chord k + 1 from its
    // third). False where the region is no disk (its boundary meets itself).
    auto fan_of = [&](const int (*tri)[3], unsigned steps, unsigned bad, int (*fan)[2], int& edges, int& first, int& count) {
        if (bad == all) return false;
        // The chords to remove: all but the longest run of good ones (cyclic),
        // so one fan takes every run of bad ones.
        int gap_first = 0, gap_length = 0;
        for (int g = 0; g < steps_n; ++g) {
            if (bad >> g & 1 || !(bad >> ((g + steps_n - 1) % steps_n) & 1)) continue;  // a good run starts at g
            int length = 0;
            while (length < steps_n && !(bad >> ((g + length) % steps_n) & 1)) ++length;
            if (length > gap_length) gap_first = g, gap_length = length;
        }
        const int k0 = (gap_first + gap_length) % steps_n, k1 = (gap_first + steps_n - 1) % steps_n;
        first = (k0 + steps_n - 1) % steps_n;
        count = (k1 - first + steps_n) % steps_n + 1;
        if (count >= steps_n) return false;
        edges = 0;
        for (int x = 0; x < count; ++x) {
            const int k = (first + x) % steps_n;
            const bool b_step = steps >> k & 1;
            if (x == 0) fan[edges][0] = b_step ? tri[k][1] : tri[k][2], fan[edges][1] = b_step ? tri[k][2] : tri[k][0], ++edges;
            fan[edges][0] = tri[k][0], fan[edges][1] = tri[k][1], ++edges;
            if (x == count - 1) fan[edges][0] = b_step ? tri[k][2] : tri[k][1], fan[edges][1] = b_step ? tri[k][0] : tri[k][2], ++edges;
        }
        for (int x = 0; x < edges; ++x)
            for (int y = 0; y < x; ++y)
                if (fan[x][0] == fan[y][0]) return false;
        return true;
    };
    long best = -1, best_any = -1;
    int best_s = 0, any_s = 0;
    unsigned best_steps = 0, any_steps = 0;
    for (int s = 0; s < m; ++s)
        // bit k of `steps`: step k advances b; every m-subset in increasing order (Gosper).
        for (unsigned steps = (1u << m) - 1u; steps <= all;) {
            const unsigned a_steps = all & ~steps;
            const bool b_together = (steps >> std::countr_zero(steps)) == (1u << m) - 1u;
            const bool a_together = (a_steps >> std::countr_zero(a_steps)) == (1u << n) - 1u;
            if (!b_together && !a_together) {
                int tri[13][3], fan[16][2], edges = 0, first = 0, count = 0;
                unsigned bad = 0;
                const long cost = triangles_of(s, steps, tri, bad);
                const bool fits = bad == 0 || (!out.centre && fan_of(tri, steps, bad, fan, edges, first, count));
                if (fits && (best < 0 || cost < best)) best = cost, best_s = s, best_steps = steps;
                if (best_any < 0 || cost < best_any) best_any = cost, any_s = s, any_steps = steps;
            }
            const unsigned c = steps & (0u - steps), r = steps + c;
            steps = (((r ^ steps) >> 2) / c) | r;
        }
    int tri[13][3], fan[16][2], edges = 0, first = 0, count = 0;
    unsigned bad = 0;
    if (best < 0) {
        // No order keeps the rule (its bad chords in runs no fan takes, or
        // vertex 12 taken by a disk): a triangulation of the annulus that
        // does, or else the cheapest strip, its bad chords kept
        // (out.forced_chords counts them).
        if (Annulus(a, n, b, m).cut(out)) return;
        triangles_of(any_s, any_steps, tri, bad);
        out.forced_chords += std::popcount(bad);
        for (int k = 0; k < steps_n; ++k) emit(out, tri[k][0], tri[k][1], tri[k][2]);
        return;
    }
    triangles_of(best_s, best_steps, tri, bad);
    if (bad == 0) {
        for (int k = 0; k < steps_n; ++k) emit(out, tri[k][0], tri[k][1], tri[k][2]);
        return;
    }
    fan_of(tri, best_steps, bad, fan, edges, first, count);
    for (int k = 0; k < steps_n; ++k)
        if ((k - first + steps_n) % steps_n >= count) emit(out, tri[k][0], tri[k][1], tri[k][2]);
    for (int x = 0; x < edges; ++x) emit(out, fan[x][0], fan[x][1], kCentre);
}

// A disk on loop v[0..n-1]: triangulate_loop's triangles, unless they run
// an inner edge along a face against chord_ok; then a fan round vertex 12.
// (A fan round the mean of a long loop's vertices tents out: on ch2 at 49.5
// fanning every loop of 7 edges or more added 0.15 % of area against
// scikit-image's lewiner, 0.20 % off it in all, where this keeps 0.06 %.)
inline bool runs_a_face_against_the_rule(const label_cells::Triangles& t, const int* v, int n) {
    auto consecutive = [&](int a, int b) {
        for (int i = 0; i < n; ++i)
            if ((v[i] == a && v[(i + 1) % n] == b) || (v[i] == b && v[(i + 1) % n] == a)) return true;
        return false;
    };
    for (int k = 0; k < t.count; ++k)
        for (int x = 0; x < 3; ++x) {
            const int a = t.edges[std::size_t(3 * k + x)], b = t.edges[std::size_t(3 * k + (x + 1) % 3)];
            if (!consecutive(a, b) && !chord_ok(a, b)) return true;
        }
    return false;
}
inline void disk(const int* v, int n, Cell& out) {
    label_cells::Triangles t;
    label_cells::triangulate_loop(v, n, t);
    if (!runs_a_face_against_the_rule(t, v, n)) {
        for (int k = 0; k < t.count; ++k)
            emit(out, t.edges[std::size_t(3 * k)], t.edges[std::size_t(3 * k + 1)], t.edges[std::size_t(3 * k + 2)]);
        return;
    }
    for (int i = 0; i < n; ++i) emit(out, v[i], v[(i + 1) % n], kCentre);
}

}  // namespace detail

// The corners' w = value - iso (flushed) and inside bits of a cell whose
// corner c holds values[c] (corner c at (c & 1, c >> 1 & 1, c >> 2 & 1)).
inline int corner_w(const float* values, float iso, float* w) {
    int inside = 0;
    for (int c = 0; c < 8; ++c) {
        w[c] = sub(values[c], iso);
        if (values[c] >= iso) inside |= 1 << c;  // (lattice::is_inside)
    }
    return inside;
}

// FACES and INTERIOR for the cell whose corners have inside bits `inside`
// and differences w[0..7].
inline Decision decide(int inside, const float* w) {
    Decision d;
    d.inside = inside;
    if (inside == 0 || inside == 255) return d;
    d.ambiguous = label_cells::ambiguous_faces(inside);
    for (int f = 0; f < 6; ++f) {
        if (!(d.ambiguous >> f & 1)) continue;
        const auto& q = label_cells::kFaceCorners[std::size_t(f)];
        const bool first = inside >> q[0] & 1;  // the inside diagonal: q0 q2, else q1 q3
        const float in = mul(w[q[first ? 0 : 1]], w[q[first ? 2 : 3]]), out = mul(w[q[first ? 1 : 0]], w[q[first ? 3 : 2]]);
        if (in >= out) d.joined |= 1 << f;
    }
    return d;
}

// INTERIOR along `axis` (0: x, 1: y, 2: z) for a decided cell: 0 where
// its slices hold no tunnel, else 1 + 2 (the slice's inside diagonal is
// its corners 1 and 3, not 0 and 2) + 1 (the inside corners are joined
// through the interior, not the outside ones). What is computed from the
// values ends here; cell_of() takes it from there, so the shaders mirror
// this and read the rest from a table (src/gpu/mc33_cuts.cpp).
inline int axis_code(const Decision& d, const float* w, int axis) {
    const int bit = 1 << axis;
    const auto& q = label_cells::kFaceCorners[std::size_t(2 * axis)];  // the lower face, cyclic
    float a[4], e[4];
    for (int i = 0; i < 4; ++i) a[i] = w[q[std::size_t(i)]], e[i] = sub(w[q[std::size_t(i)] | bit], a[i]);
    // Q(t) = alpha t^2 + beta t + gamma.
    const float alpha = sub(mul(e[0], e[2]), mul(e[1], e[3]));
    const float beta = sub(add(mul(a[0], e[2]), mul(a[2], e[0])), add(mul(a[1], e[3]), mul(a[3], e[1])));
    const float gamma = sub(mul(a[0], a[2]), mul(a[1], a[3]));
    if (alpha == 0.0f) return 0;  // no extremum
    const bool up = alpha > 0.0f;
    const float two_alpha = add(alpha, alpha), nb = -beta;
    if (!(up ? (nb > 0.0f && nb < two_alpha) : (nb < 0.0f && nb > two_alpha))) return 0;  // t* = -beta / 2 alpha in (0, 1)
    // The slice at t*: W_i = (2 alpha a_i - beta e_i) / (2 alpha).
    int s = 0;
    for (int i = 0; i < 4; ++i) {
        const float num = sub(mul(two_alpha, a[i]), mul(beta, e[i]));
        if (up ? num >= 0.0f : num <= 0.0f) s |= 1 << i;
    }
    if (!(s == 5 || s == 10)) return 0;  // not ambiguous
    const bool pair02 = s == 5;          // the inside diagonal of the slice
    // Q(t*) = (4 alpha gamma - beta^2) / (4 alpha).
    const float disc = sub(mul(add(two_alpha, two_alpha), gamma), mul(beta, beta));
    const bool q_nonneg = up ? disc >= 0.0f : disc <= 0.0f;
    const bool q_nonpos = up ? disc <= 0.0f : disc >= 0.0f;
    const bool joined_at = pair02 ? q_nonneg : q_nonpos;
    // The state at either end of the ambiguous range round t*: a face, or
    // the nearest crossing of a corner's edge (an inside corner's:
    // separated; an outside one's: joined).
    auto end_state = [&](bool upper) {
        int nearest = -1;
        for (int i = 0; i < 4; ++i) {
            const int corner = q[std::size_t(i)] | (upper ? bit : 0);
            if (((d.inside >> corner) & 1) == ((s >> i) & 1)) continue;  // not cut between t* and this end
            if (nearest < 0) {
                nearest = i;
                continue;
            }
            // t_i = -a_i / e_i; nearer t* = greater below it, smaller above it.
            const float x = sub(mul(a[nearest], e[i]), mul(a[i], e[nearest]));  // (t_i - t_n) e_i e_n
            const bool i_greater = ((e[i] > 0.0f) == (e[nearest] > 0.0f)) ? x > 0.0f : x < 0.0f;
            if (i_greater != upper) nearest = i;
        }
        if (nearest < 0) return bool(d.joined >> (2 * axis + (upper ? 1 : 0)) & 1);
        return ((s >> nearest) & 1) == 0;
    };
    if (end_state(false) == joined_at || end_state(true) == joined_at) return 0;
    return 1 + (pair02 ? 0 : 2) + (joined_at ? 1 : 0);
}

// Whether mc33 can cut a cell of case `inside` otherwise than mc: where a
// face is ambiguous or the case has two loops (which a tube may join).
inline bool may_differ(int inside) {
    return inside != 0 && inside != 255 && (label_cells::ambiguous_faces(inside) != 0 || label_cells::face_loops(inside, 0).count >= 2);
}

// The tubes that the axes' codes make of the loops of case `inside` with
// faces `joined`: pairs of loops (into `loops`), at most 3 (count returned).
inline int tube_pairs(int inside, int joined, const std::array<int, 3>& codes, const label_cells::Loops& loops,
                      std::array<std::array<int, 2>, 3>& pairs) {
    if (loops.count < 2) return 0;
    const int ambiguous = label_cells::ambiguous_faces(inside);
    // The patches of the cube's surface: corners joined along uncut edges
    // and across faces (an ambiguous face joins one of its diagonals).
    detail::Patches patches;
    for (const auto& e : tables::kCubeEdgeCorners)
        if ((inside >> e[0] & 1) == (inside >> e[1] & 1)) patches.join(e[0], e[1]);
    for (int f = 0; f < 6; ++f) {
        if (!(ambiguous >> f & 1)) continue;
        const auto& q = label_cells::kFaceCorners[std::size_t(f)];
        const bool first = inside >> q[0] & 1, join_inside = joined >> f & 1;
        const int a = (first == join_inside) ? 0 : 1;  // the diagonal joined: the inside one or the outside one
        patches.join(q[std::size_t(a)], q[std::size_t(a + 2)]);
    }
    // Each loop separates an inside patch from an outside one.
    std::array<int, 6> loop_in{}, loop_out{};
    for (int l = 0; l < loops.count; ++l) {
        const auto& c = tables::kCubeEdgeCorners[std::size_t(loops.edges[std::size_t(l)][0])];
        const int cin = inside >> c[0] & 1 ? c[0] : c[1], cout = cin == c[0] ? c[1] : c[0];
        loop_in[std::size_t(l)] = patches.find(cin), loop_out[std::size_t(l)] = patches.find(cout);
    }
    int found = 0;
    std::array<bool, 6> used{};
    for (int axis = 0; axis < 3; ++axis) {
        const int code = codes[std::size_t(axis)];
        if (code == 0) continue;
        const int bit = 1 << axis;
        const auto& q = label_cells::kFaceCorners[std::size_t(2 * axis)];
        const int s = code - 1 < 2 ? 5 : 10;
        const bool pair02 = s == 5, inside_tunnel = (code - 1) & 1;
        // The tunnel's two patches, from the edges through the joined
        // corners of the slice at t* (the lower corner's patch where it has
        // the slice corner's side, else the upper's).
        auto patch_at = [&](int i) {
            const int lo = q[std::size_t(i)];
            return patches.find(((inside >> lo) & 1) == ((s >> i) & 1) ? lo : (lo | bit));
        };
        const int i0 = (pair02 == inside_tunnel) ? 0 : 1;
        const int p0 = patch_at(i0), p1 = patch_at(i0 + 2);
        if (p0 == p1) continue;
        int l0 = -1, l1 = -1;
        for (int x = 0; x < loops.count && l0 < 0; ++x)
            for (int y = 0; y < loops.count && l0 < 0; ++y) {
                if (x == y || used[std::size_t(x)] || used[std::size_t(y)]) continue;
                const bool ends = inside_tunnel ? (loop_in[std::size_t(x)] == p0 && loop_in[std::size_t(y)] == p1 &&
                                                   loop_out[std::size_t(x)] == loop_out[std::size_t(y)])
                                                : (loop_out[std::size_t(x)] == p0 && loop_out[std::size_t(y)] == p1 &&
                                                   loop_in[std::size_t(x)] == loop_in[std::size_t(y)]);
                if (ends) l0 = x, l1 = y;
            }
        if (l0 < 0) continue;
        used[std::size_t(l0)] = used[std::size_t(l1)] = true;
        pairs[std::size_t(found++)] = {l0, l1};
    }
    return found;
}

// TRIANGLES for case `inside`, faces `joined` and the axes' codes.
inline Cell cell_of(int inside, int joined, const std::array<int, 3>& codes, int* tunnels = nullptr) {
    Cell out;
    if (tunnels) *tunnels = 0;
    if (inside == 0 || inside == 255) return out;
    const label_cells::Loops loops = label_cells::face_loops(inside, joined);
    std::array<std::array<int, 2>, 3> pairs{};
    const int tubes = tube_pairs(inside, joined, codes, loops, pairs);
    if (tunnels) *tunnels = tubes;
    if (joined == 0 && tubes == 0) {  // Marching Cubes' own case
        out.count = tables::kMcTriangleCount[std::size_t(inside)];
        for (int k = 0; k < 3 * out.count; ++k) out.v[std::size_t(k)] = std::uint8_t(tables::kMcTriangleEdges[std::size_t(inside)][std::size_t(k)]);
        return out;
    }
    // Disks first, so that a strip splits a chord at vertex 12 only where
    // no disk is fanned round it.
    std::array<bool, 6> in_tube{};
    for (int t = 0; t < tubes; ++t) in_tube[std::size_t(pairs[std::size_t(t)][0])] = in_tube[std::size_t(pairs[std::size_t(t)][1])] = true;
    for (int l = 0; l < loops.count; ++l)
        if (!in_tube[std::size_t(l)]) detail::disk(loops.edges[std::size_t(l)].data(), loops.size[std::size_t(l)], out);
    for (int t = 0; t < tubes; ++t) {
        const int a = pairs[std::size_t(t)][0], b = pairs[std::size_t(t)][1];
        detail::strip(loops.edges[std::size_t(a)].data(), loops.size[std::size_t(a)], loops.edges[std::size_t(b)].data(),
                      loops.size[std::size_t(b)], out);
    }
    return out;
}

// The cell's triangles (TRIANGLES above), its tunnels counted in d.
inline Cell triangles(Decision& d, const float* w) {
    if (!may_differ(d.inside)) return cell_of(d.inside, 0, {0, 0, 0});
    const std::array<int, 3> codes = {axis_code(d, w, 0), axis_code(d, w, 1), axis_code(d, w, 2)};
    return cell_of(d.inside, d.joined, codes, &d.tunnels);
}

// The triangles of the cell whose corner c holds values[c], at iso.
inline Cell cell_triangles(const float* values, float iso) {
    float w[8];
    const int inside = corner_w(values, iso, w);
    Decision d = decide(inside, w);
    return triangles(d, w);
}

}  // namespace vkiso::mc33
