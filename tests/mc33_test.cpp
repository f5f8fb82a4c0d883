// Marching Cubes 33 (Chernyaev 1995) against the trilinear topology oracle
// (trilinear_oracle.hpp), which knows no MC33 table: each cell's triangles
// have the interpolant's components and face curves, close on the cube's
// faces and face increasing values; hand-made values hit every subcase; whole
// meshes are closed manifolds with the refined field's Betti numbers.
#include <gtest/gtest.h>

#include "mesh_checks.hpp"
#include "trilinear_oracle.hpp"

#include <reference/reference.hpp>
#include <tables/mc33_cells.hpp>

#include <cstdio>
#include <optional>
#include <string_view>

namespace vkiso {
namespace {

using namespace oracle;
static_assert(mc33::kCentre == kCellCentre, "the oracle numbers the interior vertex as mc33 does");

Triangles mc33_triangles(const float values[8], float iso = 0.0f) {
    return triangles_of(mc33::cell_triangles(values, iso));
}

std::string values_text(const float v[8]) {
    std::string s = "values {";
    for (int c = 0; c < 8; ++c) s += (c ? ", " : "") + std::to_string(v[c]);
    return s + "}";
}

// Random cells for every sign configuration (deterministic seeds): `check`
// returns "" or what is wrong; the failures are counted by configuration and
// the first few printed with their values.
template <class Check>
void expect_on_random_cells(int per_config, Check check) {
    int failures = 0, failed_configs = 0;
    for (int config = 0; config < 256; ++config) {
        std::mt19937 rng(std::uint32_t(1000 + config));
        int failed = 0;
        for (int trial = 0; trial < per_config; ++trial) {
            const std::array<float, 8> v = random_cell(config, rng);
            const std::string problem = check(v.data(), config);
            if (problem.empty()) continue;
            if (failed++ == 0 && failed_configs < 12)
                ADD_FAILURE() << "config " << config << ": " << problem << "; " << values_text(v.data());
        }
        failures += failed;
        failed_configs += failed > 0;
    }
    EXPECT_EQ(failures, 0) << "in " << failed_configs << " configurations";
}

// 100 cells a configuration, not 200 as below: the oracle samples the
// interior of the cells whose surface regions it may join (9 s at 200).
TEST(Mc33Cells, EveryConfigurationHasTheInterpolantsTopologyOnRandomValues) {
    expect_on_random_cells(100, [](const float* v, int) { return topology_mismatch(v, 0.0f, mc33_triangles(v)); });
}

TEST(Mc33Cells, EveryConfigurationDrawsTheAsymptoticDecidersFaceCurves) {
    expect_on_random_cells(200, [](const float* v, int) -> std::string {
        const Triangles t = mc33_triangles(v);
        for (int f = 0; f < 6; ++f)
            if (cell_face_pairs(t, f) != face_pairs(v, 0.0f, f)) return "face " + std::to_string(f) + "'s curves differ";
        return "";
    });
}

// (A cell whose tube no strip can cut by the rule for inner edges along
// faces keeps its cheapest and says so, Cell::forced_chords: those are
// counted, not failed.)
TEST(Mc33Cells, TrianglesFormASurfaceWhoseBoundaryLiesOnTheCubesFaces) {
    int forced = 0;
    expect_on_random_cells(200, [&](const float* v, int config) {
        const std::string problem = cell_surface_problem(mc33_triangles(v), config);
        if (problem.rfind("inner edge", 0) == 0 && mc33::cell_triangles(v, 0.0f).forced_chords > 0) {
            ++forced;
            return std::string();
        }
        return problem;
    });
    std::printf("%d of 51200 random cells keep an inner edge along a face against the rule\n", forced);
}

TEST(Mc33Cells, TrianglesFaceIncreasingValues) {
    expect_on_random_cells(200, [](const float* v, int) -> std::string {
        const int wrong = wrongly_wound_components(v, 0.0f, mc33_triangles(v));
        return wrong ? std::to_string(wrong) + " components face decreasing values" : "";
    });
}

// SPEC §2: mc33 refines mc; where no face is ambiguous and each sign has one
// region on the cube's surface (no interior to decide), it draws mc's triangles.
TEST(Mc33Cells, UnambiguousCellsGiveMcsTriangles) {
    auto canonical = [](Triangles t) {
        for (Triangle& tri : t) std::rotate(tri.begin(), std::min_element(tri.begin(), tri.end()), tri.end());
        std::sort(t.begin(), t.end());
        return t;
    };
    int configs = 0;
    for (int config = 0; config < 256; ++config) {
        std::mt19937 rng{std::uint32_t(config)};
        const std::array<float, 8> v = random_cell(config, rng);
        const std::array<int, 8> regions = face_regions(v.data(), 0.0f);
        std::set<int> in, out;
        for (int c = 0; c < 8; ++c) (config >> c & 1 ? in : out).insert(regions[std::size_t(c)]);
        if (signature(v.data(), 0.0f).ambiguous_faces || in.size() > 1 || out.size() > 1) continue;
        ++configs;
        EXPECT_EQ(canonical(mc33_triangles(v.data())), canonical(mc_triangles(config))) << "config " << config;
    }
    EXPECT_EQ(configs, 128);
}

// ---- Every subcase ----------------------------------------------------------

// Values that hit each of Chernyaev's subcases at iso 0, found by a search over
// random values (magnitudes u^p, p random in [0.3, 3.3], rounded to 0.01)
// classified by the oracle's signature, kept where the conditioning is at
// least 0.03 and the signature the same sampled at 32 and at 96 subdivisions.
// 13.5.2 is the exception: its tunnel lives in a narrow window of values
// (none at 0.03 in 3 million tries; a hill climb from the best kept 0.012).
// The configurations (bit c: corner c inside): case 3 {0, 3}, 4 {0, 7},
// 6 {0, 1, 7}, 7 {1, 2, 4}, 10 {0, 1, 6, 7}, 12 {1, 2, 3, 4}, 13 {0, 3, 5, 6}.
// A subcase is which ambiguous faces join their inside corners (faces: bit
// 2 * axis + side) and whether the interior joins two regions of the cube's
// surface (a tunnel, the *.2 of 4.1, 6.1, 7.4, 10.1, 12.1, 13.5):
// - 3.1 / 3.2: face z = 0 separates / joins.
// - 4.1.1 / 4.1.2: no tunnel / a tunnel between the opposite corners.
// - 6.1.1 / 6.1.2 / 6.2: face x = 1 separates, no tunnel / a tunnel / joins.
// - 7.1, 7.2, 7.3, 7.4: 0, 1, 2, 3 of the faces x = 0, y = 0, z = 0 join;
//   7.4.1 / 7.4.2: no tunnel / a tunnel between corner 0 and corner 7's side.
// - 10.1.1 / 10.1.2 / 10.2: faces x = 0 and x = 1 both separate, no tunnel /
//   a tunnel; one joins (both joining is 10.1 of the other sign).
// - 12.1.1 / 12.1.2: faces x = 0 and y = 0 both separate corner 4, no tunnel /
//   a tunnel; 12.2 / 12.3: x = 0 joins / y = 0 joins. 12.2 and 12.3 are mirror
//   images, distinct up to rotation (Chernyaev counts his 33 up to rotation and
//   complement); both joining is 12.1 of the other sign.
// - 13: the inside corners are a tetrahedron, each face a pair of them. 13.1,
//   13.2: no face, one face joins; 13.3: two faces that share an inside
//   corner (two opposite faces never join together: no values give it); 13.4:
//   three faces at one inside corner (one surface, a 12-gon); 13.5: three
//   faces around a triangle of inside corners, 13.5.1 / 13.5.2 without / with
//   a tunnel from the fourth corner. (Three faces along a path never occur.)
struct Subcase {
    std::string_view name;
    float values[8];
    Signature signature;
};
// clang-format off
const Subcase kSubcases[] = {
    {"3.1", {0.46f, -0.88f, -0.55f, 0.65f, -0.99f, -0.84f, -0.66f, -0.99f}, {16, 0, 0, 2}},  // conditioning 0.073
    {"3.2", {0.76f, -0.50f, -0.29f, 0.51f, -0.75f, -0.75f, -0.04f, -0.35f}, {16, 16, 0, 1}},  // conditioning 0.110
    {"4.1.1", {0.02f, -0.39f, -0.06f, -0.69f, -0.76f, -0.41f, -0.33f, 0.09f}, {0, 0, 0, 2}},  // conditioning 0.222
    {"4.1.2", {0.91f, -0.66f, -0.27f, -0.01f, -0.01f, -0.37f, -0.10f, 0.59f}, {0, 0, 1, 1}},  // conditioning 0.033
    {"6.1.1", {0.08f, 0.01f, -0.11f, -0.40f, -0.01f, -0.20f, -0.19f, 0.02f}, {2, 0, 0, 2}},  // conditioning 0.095
    {"6.1.2", {0.93f, 0.02f, -0.18f, -0.29f, -0.47f, -0.50f, -0.05f, 0.74f}, {2, 0, 1, 1}},  // conditioning 0.032
    {"6.2", {0.13f, 0.73f, -0.23f, -0.54f, -0.38f, -0.04f, -0.90f, 0.92f}, {2, 2, 0, 1}},  // conditioning 0.291
    {"7.1", {-0.35f, 0.03f, 0.14f, -0.19f, 0.01f, -0.24f, -0.70f, -0.38f}, {21, 0, 0, 3}},  // conditioning 0.088
    {"7.2", {-0.35f, 0.01f, 0.24f, -0.69f, 0.79f, -0.63f, -0.10f, -0.01f}, {21, 1, 0, 2}},  // conditioning 0.047
    {"7.3", {-0.19f, 0.18f, 0.26f, -0.67f, 0.79f, -0.07f, -0.36f, -0.45f}, {21, 5, 0, 1}},  // conditioning 0.062
    {"7.4.1", {-0.03f, 0.29f, 0.46f, -0.99f, 0.77f, -0.99f, -0.33f, -0.02f}, {21, 21, 0, 2}},  // conditioning 0.059
    {"7.4.2", {-0.65f, 1.00f, 0.09f, -0.02f, 0.57f, -0.62f, -0.01f, -0.96f}, {21, 21, 1, 1}},  // conditioning 0.034
    {"10.1.1", {0.27f, 0.41f, -0.31f, -0.68f, -0.36f, -0.07f, 0.03f, 0.01f}, {3, 0, 0, 2}},  // conditioning 0.037
    {"10.1.2", {0.05f, 0.83f, -0.15f, -0.26f, -0.55f, -0.26f, 0.72f, 0.01f}, {3, 0, 1, 1}},  // conditioning 0.032
    {"10.2", {0.87f, 0.88f, -0.55f, -0.75f, -0.69f, -0.85f, 0.61f, 0.55f}, {3, 1, 0, 1}},  // conditioning 0.051
    {"12.1.1", {-0.35f, 0.25f, 0.05f, 0.86f, 0.03f, -0.25f, -0.31f, -0.89f}, {5, 0, 0, 2}},  // conditioning 0.091
    {"12.1.2", {-0.16f, 0.03f, 0.01f, 0.71f, 0.79f, -0.50f, -0.46f, -0.02f}, {5, 0, 1, 1}},  // conditioning 0.038
    {"12.2", {-0.85f, 0.47f, 0.25f, 0.34f, 0.71f, -0.56f, -0.12f, -0.02f}, {5, 1, 0, 1}},  // conditioning 0.039
    {"12.3", {-0.64f, 0.68f, 0.36f, 0.60f, 0.17f, -0.10f, -0.84f, -0.38f}, {5, 4, 0, 1}},  // conditioning 0.032
    {"13.1", {0.13f, -0.39f, -0.70f, 0.01f, -0.38f, 0.11f, 0.21f, -0.65f}, {63, 0, 0, 4}},  // conditioning 0.133
    {"13.2", {0.65f, -0.74f, -0.19f, 0.04f, -0.09f, 0.01f, 0.69f, -0.69f}, {63, 1, 0, 3}},  // conditioning 0.037
    {"13.3", {0.06f, -0.64f, -0.57f, 0.88f, -0.92f, 0.74f, 0.50f, -0.56f}, {63, 10, 0, 2}},  // conditioning 0.048
    {"13.4", {0.95f, -0.56f, -0.11f, 0.25f, -0.15f, 0.21f, 0.16f, -0.80f}, {63, 21, 0, 1}},  // conditioning 0.036
    {"13.5.1", {0.46f, -0.11f, -0.30f, 0.25f, -0.75f, 0.77f, 0.23f, -0.62f}, {63, 22, 0, 3}},  // conditioning 0.061
    {"13.5.2", {0.79f, -0.57f, -0.84f, 0.65f, -0.70f, 0.86f, 0.18f, -0.92f}, {63, 22, 1, 2}},  // conditioning 0.012
};
// clang-format on

TEST(Mc33Subcases, ListCoversEveryChernyaevSubcase) {
    std::vector<std::string_view> names;
    for (const Subcase& s : kSubcases) names.push_back(s.name);
    EXPECT_EQ(names, (std::vector<std::string_view>{"3.1", "3.2", "4.1.1", "4.1.2", "6.1.1", "6.1.2", "6.2", "7.1", "7.2",
                                                    "7.3", "7.4.1", "7.4.2", "10.1.1", "10.1.2", "10.2", "12.1.1", "12.1.2",
                                                    "12.2", "12.3", "13.1", "13.2", "13.3", "13.4", "13.5.1", "13.5.2"}));
}

TEST(Mc33Subcases, ValuesHaveTheirSubcasesSignature) {
    for (const Subcase& s : kSubcases) {
        EXPECT_GE(conditioning(s.values, 0.0f), 0.01) << s.name;
        EXPECT_EQ(signature(s.values, 0.0f), s.signature) << s.name << ": " << to_string(signature(s.values, 0.0f));
        EXPECT_EQ(signature(s.values, 0.0f, 96), s.signature) << s.name << " sampled finer";
    }
}

// Each subcase under the cube's 48 symmetries (axis permutations and flips)
// and with the signs swapped: every configuration of its case.
TEST(Mc33Subcases, EverySubcaseHasTheInterpolantsTopologyUnderEverySymmetryAndComplement) {
    for (const Subcase& s : kSubcases)
        for (int symmetry = 0; symmetry < 96; ++symmetry) {
            static constexpr int kPermutations[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
            const int* perm = kPermutations[symmetry % 6];
            const int flips = symmetry / 6 % 8;
            const bool complement = symmetry >= 48;
            float v[8];
            for (int c = 0; c < 8; ++c) {
                int image = 0;
                for (int axis = 0; axis < 3; ++axis) image |= ((c >> axis & 1) ^ (flips >> axis & 1)) << perm[axis];
                v[image] = complement ? -s.values[c] : s.values[c];
            }
            const Triangles t = mc33_triangles(v);
            const std::string where = std::string(s.name) + " symmetry " + std::to_string(symmetry) + ": " + values_text(v);
            EXPECT_EQ(topology_mismatch(v, 0.0f, t), "") << where;
            const std::string problem = cell_surface_problem(t, sign_config(v, 0.0f));
            if (!(problem.rfind("inner edge", 0) == 0 && mc33::cell_triangles(v, 0.0f).forced_chords > 0)) {
                EXPECT_EQ(problem, "") << where;
            }
            EXPECT_EQ(wrongly_wound_components(v, 0.0f, t), 0) << where;
        }
}

// ---- Whole meshes -------------------------------------------------------------

TEST(Mc33Meshes, RandomFieldsGiveClosedManifolds) {
    for (std::uint32_t seed = 1; seed <= 12; ++seed) {
        const std::size_t n = 6 + (seed - 1) % 11;  // 6^3 to 16^3
        std::mt19937 rng(seed);
        const Volume v = test::field(n, n, n, [&](double i, double j, double k) {
            const bool border = i == 0 || j == 0 || k == 0 || i == double(n - 1) || j == double(n - 1) || k == double(n - 1);
            return border ? -1.0f : seed % 2 ? uniform_sample(0, 0, 0, rng) : checkerboard_sample(std::size_t(i), std::size_t(j), std::size_t(k), rng);
        });
        const Mesh mesh = reference::extract(v, 0.0f, Method::mc33);
        ASSERT_GT(mesh.triangle_count(), 0u);
        EXPECT_EQ(test::watertight_problem(mesh), "") << "seed " << seed;
        EXPECT_EQ(nonmanifold_vertices(mesh), 0u) << "seed " << seed;
    }
}

TEST(Mc33Meshes, ComponentsAndGenusEqualTheRefinedFields) {
    struct Case {
        std::size_t n;
        std::uint32_t seed;
        bool checkerboard;
    };
    for (const Case& c : {Case{6, 1, false}, Case{7, 2, false}, Case{8, 3, false}, Case{6, 4, true}, Case{7, 5, true}}) {
        const Volume v = conditioned_field(c.n, c.seed, 0.03, c.checkerboard ? checkerboard_sample : uniform_sample);
        const Mesh mesh = reference::extract(v, 0.0f, Method::mc33);
        ASSERT_EQ(test::watertight_problem(mesh), "") << "seed " << c.seed;
        // Sub-cells 1/12 wide: plain MC's choices there matter only within
        // about 2 * (1/12)^2 of a critical value, inside the 0.03 margin.
        const Mesh fine = reference::extract(refined(v, 12), 0.0f, Method::mc);
        EXPECT_EQ(to_string(mesh_topology(mesh)), to_string(mesh_topology(fine))) << "seed " << c.seed;
    }
}

}  // namespace
}  // namespace vkiso
