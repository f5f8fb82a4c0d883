// Marching Cubes 33 in the reference (issue 29): where no cell is ambiguous
// the mesh is Marching Cubes' byte for byte; everywhere it is a closed,
// consistently wound 2-manifold wherever the surface stays inside the grid,
// its interior vertices inside their cells; and on ch2 its figures beside
// mc's. (Cell by cell against the trilinear interpolant: mc33_test.cpp.)
#include "mesh_checks.hpp"

#include <cpu/cpu.hpp>
#include <io/volume/volume_readers.hpp>
#include <measure/measure.hpp>
#include <reference/reference.hpp>
#include <tables/mc33_cuts.hpp>
#include <tables/mc33_lookup.hpp>
#include <vkiso/mc33_cuts.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <bit>
#include <filesystem>
#include <map>
#include <vector>
#include <random>

namespace vkiso {
namespace {

// A random field on n^3 samples, padded with a border below the iso (0).
Volume random_field(std::uint32_t seed, std::size_t n) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    Volume v = Volume::of_type(SampleType::f32, n + 2, n + 2, n + 2);
    for (std::size_t k = 0; k < v.nz; ++k)
        for (std::size_t j = 0; j < v.ny; ++j)
            for (std::size_t i = 0; i < v.nx; ++i) {
                const bool border = i == 0 || j == 0 || k == 0 || i + 1 == v.nx || j + 1 == v.ny || k + 1 == v.nz;
                v.samples[v.index(i, j, k)] = border ? -1.0f : u(rng);
            }
    return v;
}

TEST(Mc33Reference, RandomFieldsAreClosedManifoldsWoundAlike) {
    std::size_t centres = 0;
    for (std::uint32_t seed = 1; seed <= 12; ++seed) {
        const Volume v = random_field(seed, 6 + seed % 11);
        const Mesh mesh = reference::extract(v, 0.0f, Method::mc33);
        const measure::EdgeCounts edges = measure::edge_counts(mesh);
        EXPECT_EQ(edges.boundary, 0u) << "seed " << seed;
        EXPECT_EQ(edges.nonmanifold, 0u) << "seed " << seed;
        EXPECT_EQ(edges.misoriented, 0u) << "seed " << seed;
        EXPECT_EQ(test::watertight_problem(mesh), "") << "seed " << seed;
        const Mesh mc = reference::extract(v, 0.0f, Method::mc);
        centres += mesh.positions.size() - mc.positions.size();
        for (const glm::vec3& n : mesh.normals) ASSERT_NEAR(glm::length(n), 1.0f, 1e-5f);
    }
    EXPECT_GT(centres, 0u);  // the random fields reach cells that need an interior vertex
}

// No cell runs an inner edge along a face against chord_ok, so no two cells
// run the same one: white noise, where every other cell is ambiguous and a
// tube's strip often cannot keep the rule (the annulus search then cuts it),
// gives no edge in four triangles. (Before that search, 400 such fields of
// 20^3 had 27.)
TEST(Mc33Reference, WhiteNoiseGivesNoEdgeInFourTriangles) {
    // (TheTableHoldsEveryCutOfTheRules: no table cell keeps such an edge.)
    std::size_t cells = 0;
    for (std::uint32_t seed = 100; seed < 260; ++seed) {
        const Volume v = random_field(seed, 20);
        const Mesh mesh = cpu::extract(v, 0.0f, Method::mc33);  // (the reference's bytes: cpu_test)
        const measure::EdgeCounts edges = measure::edge_counts(mesh);
        ASSERT_EQ(edges.nonmanifold, 0u) << "seed " << seed;
        ASSERT_EQ(edges.boundary, 0u) << "seed " << seed;
        ASSERT_EQ(edges.misoriented, 0u) << "seed " << seed;
        cells += 21 * 21 * 21;
    }
    std::printf("%zu cells of white noise: no edge in four triangles\n", cells);
}

TEST(Mc33Reference, FieldsWithNoAmbiguousCellGiveMarchingCubesBytes) {
    // A sphere's distance field: no face or interior is ambiguous.
    Volume v = Volume::of_type(SampleType::f32, 24, 24, 24);
    for (std::size_t k = 0; k < 24; ++k)
        for (std::size_t j = 0; j < 24; ++j)
            for (std::size_t i = 0; i < 24; ++i)
                v.samples[v.index(i, j, k)] = 8.0f - std::sqrt(float((i - 11.5) * (i - 11.5) + (j - 12.2) * (j - 12.2) + (k - 11.8) * (k - 11.8)));
    EXPECT_TRUE(test::same_bytes(reference::extract(v, 0.0f, Method::mc33), reference::extract(v, 0.0f, Method::mc)));
}

// The generated table (vkiso/mc33_cuts.hpp, which the fast path and the
// shaders read) holds cell_of's cut for every case, face join and code,
// within kMostTriangles.
TEST(Mc33Reference, TheTableHoldsEveryCutOfTheRules) {
    std::size_t entries = 0;
    for (int inside = 0; inside < 256; ++inside) {
        const std::int32_t head = tables::kMc33Cuts[std::size_t(inside)];
        ASSERT_EQ(head < 0, !mc33::may_differ(inside)) << "case " << inside;
        if (head < 0) continue;
        const int ambiguous = label_cells::ambiguous_faces(inside);
        for (int joins = 0; joins < 1 << std::popcount(unsigned(ambiguous)); ++joins) {
            int joined = 0;
            for (int f = 0, n = 0; f < 6; ++f)
                if (ambiguous >> f & 1) joined |= (joins >> n++ & 1) << f;
            // cell_of's cut follows from the tubes the codes make (tube_pairs):
            // computed once for each set of them.
            const label_cells::Loops loops = label_cells::face_loops(inside, joined);
            std::map<std::vector<int>, mc33::Cell> by_tubes;
            for (int code = 0; code < mc33::kCodes; ++code) {
                const std::array<int, 3> codes = {code % 5, code / 5 % 5, code / 25};
                std::array<std::array<int, 2>, 3> pairs{};
                const int tubes = mc33::tube_pairs(inside, joined, codes, loops, pairs);
                std::vector<int> tube_set;
                for (int t = 0; t < tubes; ++t) tube_set.insert(tube_set.end(), pairs[std::size_t(t)].begin(), pairs[std::size_t(t)].end());
                auto it = by_tubes.find(tube_set);
                if (it == by_tubes.end()) it = by_tubes.emplace(tube_set, mc33::cell_of(inside, joined, codes)).first;
                const mc33::Cell& want = it->second;
                ASSERT_LE(want.count, mc33::kMostTriangles);
                ASSERT_EQ(want.forced_chords, 0) << "case " << inside << " joins " << joins << " code " << code;
                const std::size_t key = std::size_t(mc33::kCutsKeys) + std::size_t(mc33::kCutsKeyWords) * std::size_t((head & 0xffffff) + joins);
                const int cell = (tables::kMc33Cuts[key] & mc33::kCutsCellMask) +
                                 int(std::uint32_t(tables::kMc33Cuts[key + 1 + std::size_t(code / 4)]) >> (8 * (code % 4)) & 255u);
                const std::size_t at = std::size_t(tables::kMc33CellsFirst) + std::size_t(mc33::kCutsCellWords) * std::size_t(cell);
                ASSERT_EQ(tables::kMc33Cuts[at] & 255, want.count);
                ASSERT_EQ((tables::kMc33Cuts[at] >> 8 & 1) != 0, want.centre);
                for (int x = 0; x < 3 * want.count; ++x)
                    ASSERT_EQ(int(std::uint32_t(tables::kMc33Cuts[at + 1 + std::size_t(x / 4)]) >> (8 * (x % 4)) & 255u),
                              mc33::vertex_ref(want.v[std::size_t(x)]));
                ++entries;
            }
            // Keys whose codes name one cell say so (the readers skip the codes).
            const std::size_t key = std::size_t(mc33::kCutsKeys) + std::size_t(mc33::kCutsKeyWords) * std::size_t((head & 0xffffff) + joins);
            EXPECT_EQ((tables::kMc33Cuts[key] & mc33::kCutsCodesMatter) != 0, by_tubes.size() > 1) << "case " << inside;
        }
    }
    EXPECT_GT(entries, 0u);
}

// The lookup (mc33_lookup.hpp: the fast path's and the Python module's)
// decides every cell as decide() and axis_code() do: the same key and code
// on random values, and on values full of ties, zeros and denormals.
TEST(Mc33Reference, TheLookupDecidesAsTheRules) {
    std::mt19937 rng(29);
    std::uniform_real_distribution<float> uniform(-1.0f, 1.0f);
    const float special[] = {0.0f, -0.0f, 1e-39f, -1e-39f, 0.5f, -0.5f, 1.0f, 1e-30f, 3e38f, -3e38f};
    int decided = 0;
    for (int n = 0; n < 400000; ++n) {
        float values[8], w[8];
        const bool ties = n % 2 == 1;
        for (float& v : values) v = ties && rng() % 3 == 0 ? special[rng() % std::size(special)] : uniform(rng);
        const int inside = mc33::corner_w(values, 0.0f, w);
        const std::int32_t head = tables::kMc33Cuts[std::size_t(inside)];
        int want = -1;
        if (head >= 0) {
            mc33::Decision d = mc33::decide(inside, w);
            int joins = 0;
            for (int f = 0, k = 0; f < 6; ++f)
                if (d.ambiguous >> f & 1) joins |= (d.joined >> f & 1) << k++;
            const std::size_t key = std::size_t(mc33::kCutsKeys) + std::size_t(mc33::kCutsKeyWords) * std::size_t((head & 0xffffff) + joins);
            const int code = mc33::axis_code(d, w, 0) + 5 * mc33::axis_code(d, w, 1) + 25 * mc33::axis_code(d, w, 2);
            decided += code != 0;
            want = (tables::kMc33Cuts[key] & mc33::kCutsCellMask) +
                   int(std::uint32_t(tables::kMc33Cuts[key + 1 + std::size_t(code / 4)]) >> (8 * (code % 4)) & 255u);
        }
        ASSERT_EQ(mc33::table_cell(values, 0.0f, inside), want) << "cell " << n;
    }
    EXPECT_GT(decided, 1000);  // tunnels were among them
}

constexpr const char* kCh2 = "/usr/share/mricron/templates/ch2.nii.gz";

TEST(Mc33Reference, Ch2IsClosedWoundAlikeAndBesideMarchingCubes) {
    if (!std::filesystem::exists(kCh2)) GTEST_SKIP() << kCh2 << " is absent (Debian package mricron-data)";
    const Volume v = io::read_volume(kCh2);
    const Mesh mc33 = reference::extract(v, 49.5f, Method::mc33), mc = reference::extract(v, 49.5f, Method::mc);
    const measure::EdgeCounts edges = measure::edge_counts(mc33);
    EXPECT_EQ(edges.misoriented, 0u);
    EXPECT_EQ(edges.boundary, measure::edge_counts(mc).boundary);  // open only where the head meets the grid's border, as mc
    EXPECT_EQ(edges.nonmanifold, 0u);
    std::printf("ch2 at 49.5: mc33 %zu vertices, %zu triangles, area %.2f, %zu non-manifold edges; mc %zu, %zu, %.2f\n",
                mc33.positions.size(), mc33.triangle_count(), measure::surface_area(mc33), edges.nonmanifold,
                mc.positions.size(), mc.triangle_count(), measure::surface_area(mc));
}

}  // namespace
}  // namespace vkiso
