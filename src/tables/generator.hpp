// generate_tables' model of the methods, shared by its files:
//
//   lattice geometry, slots, tetrahedra ... here and slots.cpp
//   the 16 tetrahedron cases ............. tetra_cases.cpp
//   the Marching Cubes cube cases ........ cube_cases.cpp
//   each method's scheme ................. <method>.cpp (mc, mt5, mt6, ccl), each registering
//                                          itself by its name in methods.txt
//   the method list ...................... methods.cpp (reads methods.txt)
//   the lattice points near a grid point . near_points.cpp
//   C++ output ........................... emit_cpp.cpp (tables.hpp, methods.hpp)
//   GLSL output .......................... emit_glsl.cpp (tables.glsl, methods.glsl, method_scheme.glsl)
//
// A method is one of two kinds: it cuts each cell with a cube case table
// (Kind::cube: Marching Cubes) or cuts tetrahedra with the one 16-case table
// (Kind::tetrahedra: MT5, MT6, CCL). Everything the emitters write by kind
// goes through `switch (scheme.kind)`, so a new kind (MC33's cases, which also
// read sample values) is a derivation file and one case in each emitter; a
// new method of an existing kind is a <method>.cpp and a line in methods.txt.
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
#pragma once

#include <array>
#include <string>
#include <tuple>
#include <vector>

namespace vkiso::generator {

using P = std::array<int, 3>;  // doubled lattice coordinates

[[noreturn]] void fail(const std::string& what);
inline void check(bool ok, const std::string& what) {
    if (!ok) fail(what);
}

inline P add(P a, P b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
inline P sub(P a, P b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
inline P scale(P a, int s) { return {a[0] * s, a[1] * s, a[2] * s}; }
inline P axis(int a, int len = 1) {
    P e{0, 0, 0};
    e[a] = len;
    return e;
}
inline bool lattice_less(P a, P b) { return std::tie(a[2], a[1], a[0]) < std::tie(b[2], b[1], b[0]); }
inline long det3(P u, P v, P w) {
    return long(u[0]) * (v[1] * w[2] - v[2] * w[1]) - long(u[1]) * (v[0] * w[2] - v[2] * w[0]) +
           long(u[2]) * (v[0] * w[1] - v[1] * w[0]);
}
inline P corner(int c) { return {2 * (c & 1), 2 * (c >> 1 & 1), 2 * (c >> 2 & 1)}; }
// floor(c / 2) for a doubled coordinate c of either sign.
inline int floor_half(int c) { return c >= 0 ? c / 2 : -((1 - c) / 2); }

using V = std::array<double, 3>;
inline V vsub(V a, V b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
inline V cross(V a, V b) { return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]}; }
inline double dot(V a, V b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

// ---------------------------------------------------------------------------
// Slots: the lattice edges each method can cut, per owning grid point (slots.cpp).

struct Slot {
    P a, b;          // a has the smaller lattice id
    bool even_only;  // exists only at grid points with i+j+k even (MT5's diagonals)
};
Slot slot(P a, P b, bool even_only = false);
// The 3 grid edges from the point along +x, +y, +z: every method's first slots.
std::vector<Slot> grid_edge_slots();

// The vertex of a lattice edge: slot `slot` of the grid point at offset `owner`.
struct EdgeRef {
    P owner;  // grid offset of the owning point, each in -1..1
    int slot;
};
// The one (owner, slot) of `slots` that holds lattice edge (a, b), where the
// owner's parity is `parity` plus the offset's (for MT5's even_only slots).
EdgeRef find_edge(const std::vector<Slot>& slots, P a, P b, int parity);

// ---------------------------------------------------------------------------
// Tetrahedra (tetra_cases.cpp). Each is stored positively oriented
// (det(v1-v0, v2-v0, v3-v0) > 0) so that one 16-case table orients every
// triangle toward increasing values.

constexpr int kTetEdge[6][2] = {{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}};

struct Tet {
    std::array<P, 4> v;
    std::array<EdgeRef, 6> edge;
};
Tet oriented(std::array<P, 4> v);
// Names each tetrahedron edge by its slot (find_edge).
void link_edges(std::vector<Tet>& tets, const std::vector<Slot>& slots, int parity);

// The 16 tetrahedron cases: up to two triangles, as lists of tetrahedron
// edges, wound so the normal points toward the inside (bit 1) vertices.
struct TetCase {
    int count = 0;
    std::array<int, 6> edge{};
};
std::array<TetCase, 16> tet_cases();

// ---------------------------------------------------------------------------
// Cube cases (cube_cases.cpp).

constexpr int kCubeEdge[12][2] = {{0, 1}, {2, 3}, {4, 5}, {6, 7},   // along x
                                  {0, 2}, {1, 3}, {4, 6}, {5, 7},   // along y
                                  {0, 4}, {1, 5}, {2, 6}, {3, 7}};  // along z

struct CubeCase {
    int count = 0;
    std::array<int, 15> edge{};  // cube edges, three a triangle
};
struct CubeTable {
    std::array<CubeCase, 256> cases;
    std::array<EdgeRef, 12> edges;  // each cube edge as the slot that holds it
    int max_triangles = 0;          // over the cases
};
// Marching Cubes' 256 cases, derived from one rule for ambiguous faces.
std::array<CubeCase, 256> mc_cases();
// The cube table of `cases` on a method's slots.
CubeTable cube_table(const std::array<CubeCase, 256>& cases, const std::vector<Slot>& slots);

// ---------------------------------------------------------------------------
// Methods.

enum class Kind {
    cube,        // a cube case table on each cell (cube)
    tetrahedra,  // the 16-case table on each tetrahedron a point owns (tets, tets_per_point, tets_per_run)
};

// A named constant of one method's that tables.hpp carries (kMt5TetsPerCell).
struct Constant {
    std::string name, comment;
    int value;
};

struct Scheme {
    std::string name;  // C++ / GLSL identifier stem: "Mt5" for method mt5
    Kind kind;
    std::vector<Slot> slots;
    // Kind::tetrahedra
    std::vector<Tet> tets;
    int tets_per_point = 0;  // the most tetrahedra one grid point owns (reference/<method>.cpp)
    int tets_per_run = 0;    // tetrahedra a point owns in a row of `tets` (shaders/<method>.glsl's tet_runs)
    // Kind::cube
    CubeTable cube{};
    std::vector<Constant> constants;
};
// The most triangles one grid point owns: its cube's most, or 2 per tetrahedron.
int max_triangles(const Scheme& s);

struct Method {
    std::string name;   // as methods.txt spells it: mt5
    std::string title;  // what it is, for the enum's comments
    Scheme scheme;
};

// Each <method>.cpp registers the scheme of its method's name (methods.cpp):
//   const bool registered = register_scheme("mt6", mt6_scheme);
using MakeScheme = Scheme (*)();
bool register_scheme(const std::string& name, MakeScheme make);
// Reads methods.txt: "name title..." a line; '#' to the end of a line is a
// comment. Fails unless every name has a scheme and every scheme a name.
std::vector<Method> read_methods(const std::string& path);

// ---------------------------------------------------------------------------
// Near points (near_points.cpp): the lattice points a grid point's slots
// and cells (tetrahedra or cube corners) name, in lattice-id order: at most
// 32, so one uint holds a bit for each.

std::vector<P> near_points(const Scheme& s);
int near_index(const std::vector<P>& pts, P p);
// Whether some of them lie between samples (cell or face centres).
bool half_points(const Scheme& s);

// How far from grid point p the samples behind its near points reach.
struct NearReach {
    int low = 0, high = 0;                  // over every method and axis
    std::vector<std::array<int, 4>> rows;   // each method's {y low, y high, z low, z high}
};
NearReach near_reach(const std::vector<Method>& methods);

// ---------------------------------------------------------------------------
// Emission (emit_cpp.cpp, emit_glsl.cpp).

inline const char* kBanner = "generated by src/tables/ (generate_tables) at build time: do not edit";
inline const char* kMethodsBanner =
    "generated by src/tables/ (generate_tables) from src/tables/methods.txt at build time: do not edit";

template <class F>
std::string join(int n, F item, const char* sep = ", ") {
    std::string s;
    for (int i = 0; i < n; ++i) {
        if (i) s += sep;
        s += item(i);
    }
    return s;
}
inline std::string num(int v) { return std::to_string(v); }
inline std::string off(P p) { return "{" + num(p[0]) + ", " + num(p[1]) + ", " + num(p[2]) + "}"; }
std::string upper(std::string s);

// The shaders read the tables from one texel buffer of ints (constant
// arrays indexed at run time would be copied into every invocation). The
// generator lays the words out once: tables.hpp gets them as kGpuTables for
// upload, tables.glsl gets their offsets and one accessor per table.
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
// An edge reference packed for the shaders: owner offset + 1 in two bits per
// axis, then the slot (scheme.glsl's ref_owner, ref_slot).
inline int pack_ref(const EdgeRef& r) {
    return (r.owner[0] + 1) | (r.owner[1] + 1) << 2 | (r.owner[2] + 1) << 4 | r.slot << 6;
}

GpuTables gpu_tables(const std::vector<Method>& methods, const std::array<TetCase, 16>& tet, const NearReach& reach);
std::string tables_glsl(const GpuTables& gpu);
std::string methods_glsl(const std::vector<Method>& methods);
std::string method_scheme_glsl(const std::vector<Method>& methods);

std::string tables_hpp(const std::vector<Method>& methods, const std::array<TetCase, 16>& tet, const NearReach& reach,
                       const GpuTables& gpu);
std::string methods_hpp(const std::vector<Method>& methods);
// The fast CPU path's part of each tetrahedral method: includes src/cpu/<name>.hpp.
std::string cpu_methods_hpp(const std::vector<Method>& methods);

}  // namespace vkiso::generator
