// Discrete Marching Cubes on a label map (issue 28): which cube edges a
// label's triangles join in one cell. Shared by the reference
// (reference/labels.cpp), the fast CPU path (src/cpu/labels.cpp) and, laid
// out as the label table (src/gpu/label_cuts.cpp), the label shaders
// (shaders/labels.glsl mirrors decide()), as the case tables are, so all
// decide every cell alike; it reads the generated Marching Cubes tables and
// nothing else.
//
// Label L's surface is Marching Cubes on its indicator (corner inside when it
// holds L), vertices at edge midpoints. The MC table keeps a case's inside
// corners apart on an ambiguous face, so using it for every label, as
// vtkDiscreteFlyingEdges3D does, gives two labels that share a face pattern
// (A A on one diagonal, B B on the other) two different cuts of it: both
// would keep their corners apart, and the face's centre would belong to
// neither (a gap between the two surfaces). Here every ambiguous face is
// decided by the face's four values alone, the same from both cells that
// share it and for every label:
//   - A A | B B (two values on the diagonals): the larger label's corners are
//     kept apart, the smaller's joined (its surface is the larger's, turned).
//     The background, 0, is the smallest label of an atlas, so a label's
//     surface against it is the table's, as in Marching Cubes and VTK;
//   - L L | M N (one label on a diagonal, two others on the other): L's
//     corners are joined, so M's and N's corner cuts are L's cut too.
// A label's cut of a cell follows from its faces' cuts:
//   - the cell holds two values A < B: B takes the table's case (its faces'
//     rule), A the same triangles wound the other way (its cuts are B's), so
//     the two surfaces coincide exactly, triangle for triangle;
//   - otherwise, a label whose ambiguous faces are all kept apart (or that has
//     none) takes the table's case; one whose ambiguous faces are all joined
//     takes the complement's case wound the other way; one with both (three
//     or more values in the cell, found in no two-valued cell) gets the
//     loops of its face cuts, each triangulated with no new edge along a lower
//     face (loop_fans, triangulate_loop).
// Every label's mesh is closed and 2-manifold wherever it stays inside the
// grid, since both cells of a face cut it alike. With `shared_faces` off,
// every label takes its own case everywhere (vtkDiscreteFlyingEdges3D's
// rule; also closed, and the same triangle counts as VTK).
#pragma once

#include <vkiso/tables.hpp>

#include <array>
#include <cstdint>

namespace vkiso::label_cells {

// A cell's triangles for one label: cube edges (tables::kCubeEdgeCorners,
// tables::kMcCubeEdges), three a triangle, wound so the geometric normal
// points into the label. At most 10 triangles: a loop of n cut edges gives
// n - 2, and a cell has 12 edges.
struct Triangles {
    int count = 0;
    std::array<std::uint8_t, 30> edges{};
    // An inner edge runs along a lower face of the cell (triangulate_loop: no
    // triangulation of a loop avoided one); the neighbour across that face
    // may run it too, and it is then in four triangles (a non-manifold edge).
    bool lower_face_edge = false;
};

// The cube's faces, corners in cyclic order counter-clockwise as seen from
// outside the cube (corner c at (c & 1, c >> 1 & 1, c >> 2 & 1)).
inline constexpr std::array<std::array<int, 4>, 6> kFaceCorners = {{
    {0, 4, 6, 2},  // x = 0
    {1, 3, 7, 5},  // x = 1
    {0, 1, 5, 4},  // y = 0
    {2, 6, 7, 3},  // y = 1
    {0, 2, 3, 1},  // z = 0
    {4, 5, 7, 6},  // z = 1
}};

// The cube edge between corners a and b (adjacent).
constexpr int cube_edge(int a, int b) {
    for (int e = 0; e < 12; ++e) {
        const auto& c = tables::kCubeEdgeCorners[std::size_t(e)];
        if ((c[0] == a && c[1] == b) || (c[0] == b && c[1] == a)) return e;
    }
    return -1;
}

// The faces of the cube that hold both cube edges a and b, as bits (bit f:
// kFaceCorners[f]).
constexpr int shared_faces_of(int a, int b) {
    int faces = 0;
    for (int f = 0; f < 6; ++f) {
        const auto& q = kFaceCorners[std::size_t(f)];
        bool has_a = false, has_b = false;
        for (int s = 0; s < 4; ++s) {
            const int e = cube_edge(q[std::size_t(s)], q[std::size_t((s + 1) % 4)]);
            has_a |= e == a, has_b |= e == b;
        }
        if (has_a && has_b) faces |= 1 << f;
    }
    return faces;
}
constexpr int kLowerFaces = 1 << 0 | 1 << 2 | 1 << 4;  // x = 0, y = 0, z = 0

// Whether cube edges a and b lie on one face of the cube.
constexpr bool on_one_face(int a, int b) { return shared_faces_of(a, b) != 0; }

// Triangulates the loop v[0..n-1] (oriented, n <= 12) as a disk. A new edge
// (a diagonal) that runs along a face of the cube could be run by the
// neighbour's cut of that face too, and would then be in four triangles. The
// table's cases have none (labels_test), but some loops cannot do without:
// a diagonal along the cell's upper faces (x, y or z = 1) costs 1, along its
// lower ones (its neighbours' upper faces) 100, so the two cells of a face
// both run one only where a loop has no triangulation without a lower-face
// diagonal (54 of the 254 x 64 ways a case's faces can be cut; 0 of AAL's
// cells): Triangles::lower_face_edge says so, and the CPU path counts such
// label cells. By dynamic programming over the loop's intervals, the lowest
// apex k of each chord (i, j) among the cheapest triangulations.
inline void triangulate_loop(const int* v, int n, Triangles& out) {
    constexpr int kLowerCost = 100, kNever = 100000;  // kNever: no chord (i, j) yet
    int cost[12][12] = {}, best[12][12] = {}, apex[12][12] = {};
    for (int i = 0; i < n; ++i)
        for (int j = i + 1; j < n; ++j) {
            const int faces = j == i + 1 || (i == 0 && j == n - 1) ? 0 : shared_faces_of(v[i], v[j]);
            cost[i][j] = faces & kLowerFaces ? kLowerCost : faces ? 1 : 0;
        }
    for (int len = 2; len < n; ++len)
        for (int i = 0; i + len < n; ++i) {
            const int j = i + len;
            best[i][j] = kNever;
            for (int k = i + 1; k < j; ++k) {
                const int c = cost[i][k] + cost[k][j] + best[i][k] + best[k][j];
                if (c < best[i][j]) best[i][j] = c, apex[i][j] = k;
            }
        }
    auto emit = [&](int a, int b, int c) {
        std::uint8_t* tri = &out.edges[std::size_t(3 * out.count++)];
        tri[0] = std::uint8_t(a), tri[1] = std::uint8_t(b), tri[2] = std::uint8_t(c);
    };
    if (best[0][n - 1] >= kLowerCost) out.lower_face_edge = true;
    int stack[24][2], top = 0;
    stack[top][0] = 0, stack[top][1] = n - 1, ++top;
    while (top > 0) {
        --top;
        const int i = stack[top][0], j = stack[top][1];
        if (j - i < 2) continue;
        const int k = apex[i][j];
        emit(v[i], v[k], v[j]);
        stack[top][0] = k, stack[top][1] = j, ++top;
        stack[top][0] = i, stack[top][1] = k, ++top;
    }
}

// How an ambiguous face is cut for a label: its corners joined or kept apart.
// Bit f of `joined` says face f joins the label's corners (where face f is
// ambiguous for it; elsewhere the bit is not read).
//
// The loops of the face cuts for case `inside` (bit c: corner c inside, or
// holding the label) whose ambiguous faces `joined` joins the inside
// corners: cube edges in order, each loop oriented so that triangulate_loop
// winds its triangles toward the inside. mc33_cells.hpp reads them too.
struct Loops {
    int count = 0;
    std::array<int, 6> size{};
    std::array<std::array<int, 12>, 6> edges{};
};
inline Loops face_loops(int inside, int joined) {
    std::array<int, 12> next;
    next.fill(-1);
    for (int f = 0; f < 6; ++f) {
        const auto& q = kFaceCorners[std::size_t(f)];
        int cut[4], enter[4], n = 0;
        for (int s = 0; s < 4; ++s) {
            const bool a = inside >> q[std::size_t(s)] & 1, b = inside >> q[std::size_t((s + 1) % 4)] & 1;
            if (a == b) continue;
            cut[n] = cube_edge(q[std::size_t(s)], q[std::size_t((s + 1) % 4)]);
            enter[n] = b;  // walking round the face, this edge enters the inside
            ++n;
        }
        // Each segment runs from the edge where the walk leaves the inside to
        // the one where it enters it: kept apart, an inside corner's entering
        // edge is followed by its leaving one, so the leaving one's partner
        // is the entering edge before it; joined, the one after it.
        for (int p = 0; p < n; ++p) {
            if (enter[p]) continue;
            const bool join = n == 4 && (joined >> f & 1);
            const int partner = n == 2 ? cut[1 - p] : cut[join ? (p + 1) % 4 : (p + 3) % 4];
            next[std::size_t(cut[p])] = partner;
        }
    }
    Loops loops;
    std::array<bool, 12> seen{};
    for (int start = 0; start < 12; ++start) {
        if (next[std::size_t(start)] < 0 || seen[std::size_t(start)]) continue;
        auto& loop = loops.edges[std::size_t(loops.count)];
        int n = 0;
        for (int e = start; !seen[std::size_t(e)]; e = next[std::size_t(e)]) {
            seen[std::size_t(e)] = true;
            loop[std::size_t(n++)] = e;
        }
        loops.size[std::size_t(loops.count++)] = n;
    }
    return loops;
}

// The loops of the label's face cuts, each triangulated by triangulate_loop.
// Where no face is joined, these are the table's loops (tests/labels_test.cpp
// checks that the table's triangles of every case have the same boundary,
// and as many triangles: the table triangulates each loop as a disk).
inline Triangles loop_fans(int inside, int joined) {
    const Loops loops = face_loops(inside, joined);
    Triangles out;
    for (int l = 0; l < loops.count; ++l) triangulate_loop(loops.edges[std::size_t(l)].data(), loops.size[std::size_t(l)], out);
    return out;
}

// The table's triangles of case `index`, wound as the table winds them or
// the other way.
inline Triangles table_case(int index, bool turned) {
    Triangles out;
    out.count = tables::kMcTriangleCount[std::size_t(index)];
    const auto& e = tables::kMcTriangleEdges[std::size_t(index)];
    for (int t = 0; t < out.count; ++t) {
        out.edges[std::size_t(3 * t)] = std::uint8_t(e[std::size_t(3 * t)]);
        out.edges[std::size_t(3 * t + 1)] = std::uint8_t(e[std::size_t(3 * t + (turned ? 2 : 1))]);
        out.edges[std::size_t(3 * t + 2)] = std::uint8_t(e[std::size_t(3 * t + (turned ? 1 : 2))]);
    }
    return out;
}

// What cut a label's cell takes (see the top of this file).
enum class Cut : std::uint8_t {
    none,       // the label is on no corner, or on all
    own,        // the table's case of the label's corners
    turned,     // the complement's case, wound the other way
    loops,      // loop_fans of its face cuts
};

struct Decision {
    Cut cut = Cut::none;
    int inside = 0;  // bit c: corner c holds the label
    int joined = 0;  // for Cut::loops: the faces whose label corners are joined
};

// A label's cut as the GPU's label table keys it (src/gpu/label_cuts.cpp):
// from the label's corners `inside` and `joins`, the joins of its ambiguous
// faces in face order, a bit each from bit 0 (for a cell with no ambiguous
// face, bit 0 says the cell holds two values and the label is the smaller).
// decide() makes its Decision this way, so the table and the CPU agree.
inline int ambiguous_faces(int inside) {
    int faces = 0;
    for (int f = 0; f < 6; ++f) {
        const auto& q = kFaceCorners[std::size_t(f)];
        const bool b0 = inside >> q[0] & 1, b1 = inside >> q[1] & 1, b2 = inside >> q[2] & 1, b3 = inside >> q[3] & 1;
        if (b0 == b2 && b1 == b3 && b0 != b1) faces |= 1 << f;
    }
    return faces;
}
inline Decision cut_of(int inside, int joins) {
    Decision d;
    d.inside = inside;
    if (inside == 0 || inside == 255) return d;
    const int ambiguous = ambiguous_faces(inside);
    if (ambiguous == 0) {
        d.cut = joins & 1 ? Cut::turned : Cut::own;
        return d;
    }
    for (int f = 0, n = 0; f < 6; ++f)
        if (ambiguous >> f & 1) d.joined |= (joins >> n++ & 1) << f;
    d.cut = d.joined == 0 ? Cut::own : d.joined == ambiguous ? Cut::turned : Cut::loops;
    return d;
}

// The cut of the cell whose corners hold v[0..7] (corner c at (c & 1,
// c >> 1 & 1, c >> 2 & 1)) for `label`. V: any type whose == and < are the
// labels' (floats as read, or ranks that keep their order).
// shaders/labels.glsl mirrors it.
template <class V>
Decision decide(const V* v, V label, bool shared_faces) {
    int inside = 0;
    for (int c = 0; c < 8; ++c)
        if (v[c] == label) inside |= 1 << c;
    if (inside == 0 || inside == 255) return cut_of(inside, 0);
    if (!shared_faces) return cut_of(inside, 0);  // the table's case everywhere
    // Each ambiguous face joins the label's corners unless the other
    // diagonal holds one value, larger than the label. A cell of two values
    // (A < B): every ambiguous face of A's is joined, of B's apart, so B
    // takes its case and A turns it; where none is ambiguous, so it is too.
    bool two = true;
    V other{};
    bool have_other = false;
    for (int c = 0; c < 8 && two; ++c) {
        if (v[c] == label) continue;
        if (!have_other) other = v[c], have_other = true;
        else if (!(v[c] == other)) two = false;
    }
    const int ambiguous = ambiguous_faces(inside);
    if (ambiguous == 0) return cut_of(inside, two && label < other ? 1 : 0);
    int joins = 0;
    for (int f = 0, n = 0; f < 6; ++f) {
        if (!(ambiguous >> f & 1)) continue;
        const auto& q = kFaceCorners[std::size_t(f)];
        const bool b0 = inside >> q[0] & 1;
        const V y1 = b0 ? v[q[1]] : v[q[0]], y2 = b0 ? v[q[3]] : v[q[2]];
        if (!(y1 == y2) || label < y1) joins |= 1 << n;
        ++n;
    }
    return cut_of(inside, joins);
}

inline Triangles triangles(const Decision& d) {
    switch (d.cut) {
        case Cut::none: break;
        case Cut::own: return table_case(d.inside, false);
        case Cut::turned: return table_case(255 - d.inside, true);
        case Cut::loops: return loop_fans(d.inside, d.joined);
    }
    return {};
}

}  // namespace vkiso::label_cells
