// The C++ copies: tables.hpp (the tables as constexpr arrays, read by
// reference/ and src/, and the GPU's words for upload) and the public
// methods.hpp (the Method enum, its list and names).
#include "generator.hpp"

#include <sstream>

namespace vkiso::generator {

namespace {

std::string cpp_ref(const EdgeRef& r) { return "{" + off(r.owner) + ", " + num(r.slot) + "}"; }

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

// The lattice points near a grid point (near_points), for src/cpu/scheme.hpp.
std::string cpp_near_points(const Scheme& s) {
    const auto pts = near_points(s);
    return "// The lattice points a grid point's slots and cells name, in lattice-id order (at most 32).\n"
           "inline constexpr std::array<Offset, " + num(int(pts.size())) + "> k" + s.name + "NearPoints = {{" +
           join(int(pts.size()), [&](int i) { return off(pts[std::size_t(i)]); }) + "}};\n";
}

// Kind::cube: the case table, by case its triangles' count and cube edges,
// and each cube edge as the slot that holds it.
std::string cpp_cube(const Scheme& s) {
    const CubeTable& t = s.cube;
    const std::string n = s.name;
    return "inline constexpr std::array<EdgeRef, 12> k" + n + "CubeEdges = {{" +
           join(12, [&](int e) { return cpp_ref(t.edges[std::size_t(e)]); }) + "}};\n" +
           "inline constexpr std::array<int, 256> k" + n + "TriangleCount = {" +
           join(256, [&](int c) { return num(t.cases[std::size_t(c)].count); }) + "};\n" +
           "inline constexpr std::array<std::array<int, 15>, 256> k" + n + "TriangleEdges = {{\n" +
           join(256, [&](int c) { return "    {" + join(15, [&](int k) { return num(t.cases[std::size_t(c)].edge[std::size_t(k)]); }) + "}"; },
                ",\n") +
           "\n}};\n" + "inline constexpr CubeCases k" + n + "CubeCases = {k" + n + "TriangleCount, k" + n + "TriangleEdges, k" + n +
           "CubeEdges};\n";
}

// Kind::tetrahedra: every tetrahedron a point may own, placed relative to it.
std::string cpp_tets(const Scheme& s) {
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

std::string cpp_scheme(const Scheme& s) {
    std::string out = cpp_slots(s);
    switch (s.kind) {
        case Kind::cube: out += cpp_cube(s); break;
        case Kind::tetrahedra: out += cpp_tets(s); break;
    }
    out += cpp_near_points(s);
    for (const Constant& c : s.constants)
        out += "inline constexpr int " + c.name + " = " + num(c.value) + ";  // " + c.comment + "\n";
    return out + "\n";
}

// The part of tables.hpp that goes by method: each one's tables by its
// vkiso::Method value, and the lists for the few places that must name a
// method's own function or shader (reference's <name>_tets, spirv::classify_<name>).
std::string cpp_methods(const std::vector<Method>& methods) {
    const int n = int(methods.size());
    auto each = [&](auto item) { return join(n, [&](int i) { return item(methods[i]); }); };
    auto list = [&](Kind kind) {
        std::string s;
        for (const Method& m : methods)
            if (m.scheme.kind == kind) s += " X(" + m.name + ")";
        return s;
    };
    auto all = [&] {
        std::string s;
        for (const Method& m : methods) s += " X(" + m.name + ")";
        return s;
    };
    auto is = [](Kind kind) { return [kind](const Method& m) { return m.scheme.kind == kind; }; };
    return "// By method (src/tables/methods.txt), indexed by vkiso::Method.\n"
           "inline constexpr std::array<CellKind, " + num(n) + "> kMethodKind = {" +
           each([](const Method& m) { return std::string(m.scheme.kind == Kind::cube ? "CellKind::cube" : "CellKind::tetrahedra"); }) +
           "};\n" +
           "inline constexpr std::array<std::span<const Slot>, " + num(n) + "> kMethodSlots = {" +
           each([](const Method& m) { return "k" + m.scheme.name + "Slots"; }) + "};\n" +
           "// CellKind::tetrahedra: every tetrahedron a point may own (none for a cube method).\n" +
           "inline constexpr std::array<std::span<const Tet>, " + num(n) + "> kMethodTets = {" +
           each([&](const Method& m) {
               return is(Kind::tetrahedra)(m) ? "k" + m.scheme.name + "Tets" : std::string("std::span<const Tet>{}");
           }) + "};\n" +
           "// CellKind::cube: the cube case table (empty spans for a tetrahedral method).\n" +
           "inline constexpr std::array<CubeCases, " + num(n) + "> kMethodCubeCases = {" +
           each([&](const Method& m) {
               return is(Kind::cube)(m) ? "k" + m.scheme.name + "CubeCases" : std::string("CubeCases{}");
           }) + "};\n" +
           "inline constexpr std::array<std::span<const Offset>, " + num(n) + "> kMethodNearPoints = {" +
           each([](const Method& m) { return "k" + m.scheme.name + "NearPoints"; }) + "};\n" +
           "// The most triangles one grid point owns: a cube's most, or 2 per tetrahedron it owns.\n" +
           "inline constexpr std::array<int, " + num(n) + "> kMethodMaxTriangles = {" +
           each([&](const Method& m) { return num(max_triangles(m.scheme)); }) + "};\n" +
           "// X(name) for each method in order, name its vkiso::Method value and file stem.\n" +
           "#define VKISO_METHODS(X)" + all() + "\n" +
           "// The same for the methods of each kind: those that cut cells with a cube case table\n" +
           "// (reference/<name>.cpp defines <name>_triangles) and those that cut tetrahedra\n" +
           "// (reference/<name>.cpp defines <name>_tets, src/cpu/<name>.hpp its OwnedTets).\n" +
           "#define VKISO_CUBE_METHODS(X)" + list(Kind::cube) + "\n" +
           "#define VKISO_TET_METHODS(X)" + list(Kind::tetrahedra) + "\n\n";
}

}  // namespace

std::string tables_hpp(const std::vector<Method>& methods, const std::array<TetCase, 16>& tet, const NearReach& reach,
                       const GpuTables& gpu) {
    std::ostringstream h;
    h << "// " << kBanner << "\n#pragma once\n#include <array>\n#include <cstdint>\n#include <span>\n\n"
      << "namespace vkiso::tables {\n\n"
      << "struct Offset { int x, y, z; };\n"
      << "// A lattice edge a -> b in doubled coordinates relative to 2p; a has the smaller lattice id.\n"
      << "struct Slot { Offset a, b; bool even_only; };\n"
      << "// The vertex of a lattice edge: slot `slot` of grid point p + owner.\n"
      << "struct EdgeRef { Offset owner; int slot; };\n"
      << "// A positively oriented tetrahedron: vertices in doubled coordinates relative to 2p.\n"
      << "struct Tet { std::array<Offset, 4> v; std::array<EdgeRef, 6> edge; };\n"
      << "// A cube case table: by case (bit c: corner c inside), its triangles' count and their cube\n"
      << "// edges (three a triangle); each cube edge as the slot that holds it.\n"
      << "struct CubeCases {\n    std::span<const int> triangle_count;\n"
      << "    std::span<const std::array<int, 15>> triangle_edges;\n    std::span<const EdgeRef> cube_edges;\n};\n"
      << "// How a method triangulates what a grid point owns: its cell, with a cube case table, or\n"
      << "// its tetrahedra, with the 16-case table.\n"
      << "enum class CellKind { cube, tetrahedra };\n\n";
    h << "inline constexpr std::array<std::array<int, 2>, 12> kCubeEdgeCorners = {{"
      << join(12, [](int e) { return "{" + num(kCubeEdge[e][0]) + ", " + num(kCubeEdge[e][1]) + "}"; }) << "}};\n";
    h << "inline constexpr std::array<std::array<int, 2>, 6> kTetEdgeVertices = {{"
      << join(6, [](int e) { return "{" + num(kTetEdge[e][0]) + ", " + num(kTetEdge[e][1]) + "}"; }) << "}};\n";
    h << "inline constexpr std::array<int, 16> kTetTriangleCount = {"
      << join(16, [&](int c) { return num(tet[c].count); }) << "};\n";
    h << "inline constexpr std::array<std::array<int, 6>, 16> kTetTriangleEdges = {{\n"
      << join(16, [&](int c) { return "    {" + join(6, [&](int k) { return num(tet[c].edge[k]); }) + "}"; }, ",\n")
      << "\n}};\n\n";
    for (const Method& m : methods) h << cpp_scheme(m.scheme);
    h << "inline constexpr int kMaxSlots = 32;\n\n";
    h << cpp_methods(methods);
    h << "// The samples behind a grid point's near points, over every method: from p + kNearSampleLow to\n"
      << "// p + kNearSampleHigh on each axis.\n"
      << "inline constexpr int kNearSampleLow = " << reach.low << ", kNearSampleHigh = " << reach.high << ";\n"
      << "// The same for each method alone, in y and z: {y low, y high, z low, z high}, by vkiso::Method.\n"
      << "inline constexpr std::array<std::array<int, 4>, " << reach.rows.size() << "> kMethodNearRows = {{"
      << join(int(reach.rows.size()), [&](int m) {
             const auto& r = reach.rows[std::size_t(m)];
             return "{" + num(r[0]) + ", " + num(r[1]) + ", " + num(r[2]) + ", " + num(r[3]) + "}";
         })
      << "}};\n\n";
    h << "// The tables as the shaders read them (tables.glsl has the layout).\n"
      << "inline constexpr std::array<std::int32_t, " << gpu.words.size() << "> kGpuTables = {"
      << join(int(gpu.words.size()), [&](int i) { return num(gpu.words[i]); }) << "};\n\n}  // namespace vkiso::tables\n";
    return h.str();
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

std::string cpu_methods_hpp(const std::vector<Method>& methods) {
    std::string h = std::string("// ") + kMethodsBanner + "\n#pragma once\n\n" +
                    "// What the fast CPU path knows of each method that cuts tetrahedra: which of them a point\n" +
                    "// owns (OwnedTets, src/cpu/owned_tets.hpp), in src/cpu/<name>.hpp.\n";
    for (const Method& m : methods)
        if (m.scheme.kind == Kind::tetrahedra) h += "#include <cpu/" + m.name + ".hpp>\n";
    return h;
}

}  // namespace vkiso::generator
