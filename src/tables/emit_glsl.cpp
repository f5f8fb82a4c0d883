// The GLSL copies: tables.glsl (the tables in one texel buffer, and the
// straight-line code CLASSIFY and GENERATE run for each method's near points
// and cells), methods.glsl (the method ids and per-method switches) and
// method_scheme.glsl (the compiled method's shaders/<name>.glsl).
#include "generator.hpp"

#include <lattice_math.h>

#include <algorithm>

namespace vkiso::generator {

namespace {

// Near point i of grid point p, as a lattice coordinate in GLSL.
std::string near_point_at(const std::vector<P>& pts, int i) {
    return "2 * p + ivec3(" + num(pts[i][0]) + ", " + num(pts[i][1]) + ", " + num(pts[i][2]) + ")";
}

// The body of k<M>NearInside: bit i for each near point i of `fresh`, read
// from the samples. With lattice points between samples (CCL's centres,
// each the mean of 8), every sample the points need is read once into a
// variable and each mean summed from those, in Lattice::value's order
// (lattice_value in lattice.glsl; lattice_math.h's support_sample says the order): the centres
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
    // A near point's samples (offsets from p), in support order
    // (lattice::support_sample, as every device reads them).
    auto supports = [&](int i) {
        const lattice::ivec3 o(pts[i][0], pts[i][1], pts[i][2]);
        std::vector<P> q;
        for (int s = 0; s < (1 << lattice::support_odd(o)); ++s) {
            const lattice::ivec3 v = lattice::support_sample(o, s);
            q.push_back({v.x, v.y, v.z});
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

// The near points' functions every method has: which exist, which are
// inside (three ways), which slots are cut.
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
}

// Kind::cube: the cube's case from its corners among the near points, its
// triangle counts, and each case's triangles as packed edge references.
void add_cube(GpuTables& g, const Scheme& s, const std::vector<P>& pts) {
    const std::string n = s.name;
    const CubeTable& cube = s.cube;
    check(s.slots.size() <= 8, n + "'s slots must fit below the cube case CLASSIFY keeps beside them (scheme.glsl)");
    // The cube's 256-case index from its corners among the near points.
    g.glsl += "int k" + n + "CubeCase(uint inside) {\n    uint index = 0u;\n";
    for (int c = 0; c < 8; ++c)
        g.glsl += "    index |= ((inside >> " + num(near_index(pts, corner(c))) + "u) & 1u) << " + num(c) + "u;\n";
    g.glsl += "    return int(index);\n}\n";
    g.add("k" + n + "TriangleCount", "int", 256, 1, [&](int c) { return cube.cases[c].count; });
    // k<M>CubeEdges[k<M>TriangleEdges[c][k]], the packed edge reference of
    // each corner of each case's triangles, four to a word (byte k % 4 of
    // word 4c + k / 4): one fetch for four indices, where GENERATE would
    // make two in a row for every index it writes.
    g.add("k" + n + "TriangleRefs", "int", 1024, 1, [&](int i) {
        int word = 0;
        for (int b = 0; b < 4; ++b) {
            const int k = (i % 4) * 4 + b;
            if (k >= 15) continue;
            const int ref = pack_ref(cube.edges[std::size_t(cube.cases[i / 4].edge[std::size_t(k)])]);
            check(ref >= 0 && ref < 256, "a cube edge reference does not fit a byte");
            word |= ref << (8 * b);
        }
        return word;
    });
}

// Kind::tetrahedra: each tetrahedron's corners among the near points, the
// triangles of every run of them from the inside bits, and each case's
// triangles as packed edge references.
void add_tetrahedra(GpuTables& g, const Scheme& s, const std::vector<P>& pts, const std::array<TetCase, 16>& tet) {
    const std::string n = s.name;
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
    const int nt = int(s.tets.size());
    // kTetEdge[t][kTetTriangleEdges[c][k]]: the packed edge reference of
    // corner k of the triangles of tetrahedron t in case c (item 96t + 6c +
    // k), one fetch an index where GENERATE would make two in a row.
    g.add("k" + n + "TetTriangleRefs", "int", nt * 96, 1, [&](int i) {
        const int t = i / 96, c = i % 96 / 6, k = i % 6;
        return k < 3 * tet[c].count ? pack_ref(s.tets[t].edge[tet[c].edge[k]]) : 0;
    });
}

// Up to this many slots, a slot's ends are selects among constants in the
// shaders rather than table reads (add_scheme).
constexpr int kSlotsAsSelects = 9;

void add_scheme(GpuTables& g, const Scheme& s, const std::array<TetCase, 16>& tet) {
    const std::string n = s.name;
    const int ns = int(s.slots.size());
    const auto pts = near_points(s);
    add_near_points(g, s, pts);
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
    switch (s.kind) {
        case Kind::cube: add_cube(g, s, pts); break;
        case Kind::tetrahedra: add_tetrahedra(g, s, pts, tet); break;
    }
}

}  // namespace

GpuTables gpu_tables(const std::vector<Method>& methods, const std::array<TetCase, 16>& tet, const NearReach& reach) {
    GpuTables gpu;
    gpu.glsl += "// The samples behind a grid point's near points, over every method (tables.hpp).\n";
    gpu.glsl += "const int kNearSampleLow = " + num(reach.low) + ", kNearSampleHigh = " + num(reach.high) + ";\n";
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
    for (const Method& m : methods) add_scheme(gpu, m.scheme, tet);
    return gpu;
}

std::string tables_glsl(const GpuTables& gpu) {
    return std::string("// ") + kBanner + "\n#ifndef VKISO_TABLES_GLSL\n#define VKISO_TABLES_GLSL\n\n" + "// " +
           num(int(gpu.words.size())) + " words, a uniform texel buffer of R32_SINT (config.h says why).\n" +
           "layout(binding = VKISO_BINDING_TABLES) uniform isamplerBuffer tables;\n" +
           "int table_word(int i) { return texelFetch(tables, i).x; }\n" +
           "// Their words; the mc33 and label cuts follow them (vkiso/mc33_cuts.glsl).\n" +
           "const int kTableWords = " + num(int(gpu.words.size())) + ";\n\n" + gpu.glsl + "\n#endif\n";
}

std::string methods_glsl(const std::vector<Method>& methods) {
    std::string g = std::string("// ") + kMethodsBanner + "\n" +
                    "#ifndef VKISO_METHODS_GLSL\n#define VKISO_METHODS_GLSL\n\n" +
                    "// Method ids, the values of vkiso::Method. The per-method shaders are compiled with\n" +
                    "// -DVKISO_METHOD=VKISO_METHOD_<NAME> (cmake/embed_shaders.cmake); the shared ones without.\n";
    for (int i = 0; i < int(methods.size()); ++i) g += "#define VKISO_METHOD_" + upper(methods[i].name) + " " + num(i) + "\n";
    g += "\n// VKISO_KIND: how the method triangulates what a grid point owns: VKISO_KIND_CUBE, a cube\n"
         "// case table on its cell (shaders/<name>.glsl defines CUBE_CASE, CUBE_TRIANGLE_COUNT and\n"
         "// CUBE_TRIANGLE_REFS), or VKISO_KIND_TETRAHEDRA, the 16-case table on each tetrahedron it owns\n"
         "// (TET_POINTS, RUN_TRIANGLES, TET_TRIANGLE_REF, tet_runs); VKISO_KIND_NONE in the shared shaders.\n"
         "#define VKISO_KIND_NONE 0\n#define VKISO_KIND_CUBE 1\n#define VKISO_KIND_TETRAHEDRA 2\n";
    g += "\n// VKISO_HALF_POINTS: 1 where the method has lattice points between samples (cell or face\n"
         "// centres), so that only its shaders compile that path. VKISO_NEAR_IN_CUT_WORD: 1 where it\n"
         "// cuts tetrahedra and its slots and near points fit 16 bits each (scheme.glsl).\n"
         "// VKISO_SLOTS_FROM_POINT: 1 where every slot of grid point p runs from p (generate.comp).\n"
         "#ifndef VKISO_METHOD\n#define VKISO_KIND VKISO_KIND_NONE\n#define VKISO_HALF_POINTS 0\n#define VKISO_NEAR_IN_CUT_WORD 0\n#define VKISO_SLOTS_FROM_POINT 0\n";
    for (const Method& m : methods) {
        const bool tetrahedra = m.scheme.kind == Kind::tetrahedra;
        const bool near_in_word = tetrahedra && m.scheme.slots.size() <= 16 && near_points(m.scheme).size() <= 16;
        const bool from_point = std::all_of(m.scheme.slots.begin(), m.scheme.slots.end(), [](const Slot& s) { return s.a == P{0, 0, 0}; });
        g += "#elif VKISO_METHOD == VKISO_METHOD_" + upper(m.name) + "\n#define VKISO_KIND " +
             (tetrahedra ? "VKISO_KIND_TETRAHEDRA" : "VKISO_KIND_CUBE") + "\n#define VKISO_HALF_POINTS " +
             num(half_points(m.scheme) ? 1 : 0) + "\n#define VKISO_NEAR_IN_CUT_WORD " + num(near_in_word ? 1 : 0) +
             "\n#define VKISO_SLOTS_FROM_POINT " + num(from_point ? 1 : 0) + "\n";
    }
    return g + "#else\n#error \"VKISO_METHOD must be one of VKISO_METHOD_*\"\n#endif\n\n#endif\n";
}

// The names scheme.glsl, classify.comp and generate.comp read a method's
// tables by (SLOT_A, CUT_MASK, ...), bound to the method's own tables
// (tables.glsl), so that shaders/<name>.glsl holds only what is the
// method's: which tetrahedra a point owns, or how a cube's case is read.
std::string table_names_glsl(const Method& m) {
    const std::string k = "k" + m.scheme.name;
    std::string g = "#define SLOT_A(s) " + k + "SlotA(s)\n#define SLOT_B(s) " + k + "SlotB(s)\n" +
                    "#define CUT_MASK(exists, inside, odd) " + k + "CutMask(exists, inside, odd)\n" +
                    "#define NEAR_EXISTS(p) " + k + "NearExists(p)\n#define NEAR_INSIDE(p, exists) " + k +
                    "NearInside(p, exists)\n#define NEAR_INSIDE_AFTER(p, exists, before) " + k +
                    "NearInsideAfter(p, exists, before)\n#define NEAR_INSIDE_BEFORE(p, exists) " + k +
                    "NearInsideBefore(p, exists)\n";
    switch (m.scheme.kind) {
        case Kind::cube:
            return g + "#define CUBE_CASE(inside) " + k + "CubeCase(inside)\n#define CUBE_TRIANGLE_COUNT(c) " + k +
                   "TriangleCount(c)\n#define CUBE_TRIANGLE_REFS(i) " + k + "TriangleRefs(i)\n";
        case Kind::tetrahedra:
            return g + "#define TET_TRIANGLE_REF(t, c, k) " + k + "TetTriangleRefs((t) * 96 + (c) * 6 + (k))\n" +
                   "#define TET_POINTS(t) " + k + "TetPoints(t)\n#define RUN_TRIANGLES(inside) " + k +
                   "RunTriangles(inside)\n#define TETS_PER_RUN " + k + "TetsPerRun\n";
    }
    return g;
}

std::string method_scheme_glsl(const std::vector<Method>& methods) {
    std::string g = std::string("// ") + kMethodsBanner + "\n" +
                    "// The scheme of the method being compiled: its tables by the names the shaders\n" +
                    "// read them by, and shaders/<name>.glsl.\n";
    for (int i = 0; i < int(methods.size()); ++i)
        g += std::string(i == 0 ? "#if" : "#elif") + " VKISO_METHOD == VKISO_METHOD_" + upper(methods[i].name) + "\n" +
             table_names_glsl(methods[i]) + "#include \"" + methods[i].name + ".glsl\"\n";
    return g + "#else\n#error \"VKISO_METHOD must be one of VKISO_METHOD_*\"\n#endif\n";
}

}  // namespace vkiso::generator
