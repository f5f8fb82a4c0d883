// The topology oracle (trilinear_oracle.hpp) proved against brute force, its
// own symmetries and known surfaces, and shown able to fail: plain MC's table
// agrees with it where nothing is ambiguous and disagrees on ambiguous cells.
#include "mesh_checks.hpp"
#include "trilinear_oracle.hpp"

#include <reference/reference.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

namespace vkiso {
namespace {

using namespace oracle;

std::string values_text(const std::array<float, 8>& v) {
    std::string s;
    for (float x : v) s += std::to_string(x) + " ";
    return s;
}

TEST(TrilinearInterpolant, TakesTheCornerValuesAndIsLinearAlongEdges) {
    std::mt19937 rng(1);
    const std::array<float, 8> v = random_cell(0b10110010, rng);
    for (int c = 0; c < 8; ++c) EXPECT_EQ(trilinear(v.data(), corner_position(c)), double(v[std::size_t(c)]));
    for (const auto& [a, b] : tables::kCubeEdgeCorners) {
        const glm::dvec3 mid = (corner_position(a) + corner_position(b)) / 2.0;
        EXPECT_NEAR(trilinear(v.data(), mid), (double(v[std::size_t(a)]) + v[std::size_t(b)]) / 2, 1e-12);
    }
}

TEST(TrilinearInterpolant, GradientIsTheDerivative) {
    std::mt19937 rng(2);
    const std::array<float, 8> v = random_cell(0b01101001, rng);
    const glm::dvec3 p{0.3, 0.6, 0.8};
    const double h = 1e-6;
    const glm::dvec3 g = trilinear_gradient(v.data(), p);
    for (int axis = 0; axis < 3; ++axis) {
        glm::dvec3 d{0.0};
        d[axis] = h;
        EXPECT_NEAR(g[axis], (trilinear(v.data(), p + d) - trilinear(v.data(), p - d)) / (2 * h), 1e-6);
    }
}

// The decider against a walk over a 257 x 257 sampling of the face's bilinear
// interpolant: are the two inside corners connected through inside samples?
TEST(AsymptoticDecider, AgreesWithASampledWalkOverTheFace) {
    std::mt19937 rng(3);
    int joined = 0, separated = 0;
    for (int trial = 0; trial < 400; ++trial) {
        // Face 4 (z = 0: corners 0, 1, 3, 2 in cyclic order) with corners 0 and 3 inside.
        std::array<float, 8> v = random_cell(0b00001001, rng);
        if (std::abs(face_saddle_offset(v.data(), 0.0f, 4)) < 0.01) continue;
        const int n = 256;
        std::vector<int> seen(std::size_t((n + 1) * (n + 1)));
        std::vector<int> stack{0};
        seen[0] = 1;
        while (!stack.empty()) {
            const int p = stack.back();
            stack.pop_back();
            const int i = p % (n + 1), j = p / (n + 1);
            for (const auto& [di, dj] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
                const int a = i + di, b = j + dj;
                if (a < 0 || b < 0 || a > n || b > n || seen[std::size_t(a + (n + 1) * b)]) continue;
                if (trilinear(v.data(), double(a) / n, double(b) / n, 0.0) < 0) continue;
                seen[std::size_t(a + (n + 1) * b)] = 1;
                stack.push_back(a + (n + 1) * b);
            }
        }
        const bool walked = seen.back() != 0;  // corner 3 at (1, 1)
        ASSERT_EQ(face_joined(v.data(), 0.0f, 4), walked) << values_text(v);
        (walked ? joined : separated) += 1;
    }
    EXPECT_GT(joined, 50);
    EXPECT_GT(separated, 50);
}

TEST(FacePairs, CutOffTheCornersOfTheSignThatIsNotJoined) {
    // Case 3 on face z = 0 (edges 0: 0-1, 5: 1-3, 1: 2-3, 4: 0-2): corners 0 and 3 inside.
    const float separated[8] = {0.46f, -0.88f, -0.55f, 0.65f, -0.99f, -0.84f, -0.66f, -0.99f};
    const float joined[8] = {0.36f, -0.44f, -0.36f, 0.57f, -0.58f, -0.60f, -0.46f, -0.20f};
    EXPECT_EQ(face_pairs(separated, 0.0f, 4), (EdgePairs{{0, 4}, {1, 5}}));  // around corners 0 and 3
    EXPECT_EQ(face_pairs(joined, 0.0f, 4), (EdgePairs{{0, 5}, {1, 4}}));     // around corners 1 and 2
    EXPECT_EQ(face_pairs(joined, 0.0f, 0), (EdgePairs{{4, 8}}));             // x = 0: only corner 0 inside
    EXPECT_EQ(face_pairs(joined, 0.0f, 5), EdgePairs{});                     // z = 1: all outside
}

// The components of plain MC on a 40^3 sampling of the interpolant (welded:
// a union-find over its vertices) through each cut cube edge.
std::array<int, 12> fine_mc_edge_components(const float v[8]) {
    const int n = 40;
    const Volume fine = test::field(n + 1, n + 1, n + 1, [&](double i, double j, double k) {
        return float(trilinear(v, i / n, j / n, k / n));
    });
    const Mesh mesh = reference::extract(fine, 0.0f, Method::mc);
    detail::UnionFind uf(mesh.vertex_count());
    for (std::size_t t = 0; t < mesh.indices.size(); t += 3) {
        uf.join(int(mesh.indices[t]), int(mesh.indices[t + 1]));
        uf.join(int(mesh.indices[t]), int(mesh.indices[t + 2]));
    }
    // The vertex on each cut cube edge: two of its coordinates at 0 or n.
    std::array<int, 12> raw{};
    raw.fill(-1);
    for (std::size_t i = 0; i < mesh.vertex_count(); ++i)
        for (int e = 0; e < 12; ++e) {
            const auto [a, b] = tables::kCubeEdgeCorners[std::size_t(e)];
            const int axis = std::countr_zero(unsigned(a ^ b));
            bool on = true;
            for (int other = 0; other < 3; ++other)
                if (other != axis) on = on && mesh.positions[i][other] == float((a >> other & 1) * n);
            if (on) raw[std::size_t(e)] = uf.find(int(i));
        }
    return detail::canonical(raw);
}

// The sampled regions against fine plain MC, on random cells where sampling
// decides (a sign with two regions on the cube's surface) and on hand-made
// tunnels (4.1.2, 6.1.2, 7.4.2, 10.1.2, 12.1.2, 13.5.2; random cells rarely
// tunnel).
TEST(SampledRegions, AgreeWithTheComponentsOfAFineMarchingCubesMesh) {
    std::mt19937 rng(4);
    int checked = 0;
    for (int config : {0b10000001, 0b10000011, 0b00010110, 0b11000011, 0b00011110, 0b01101001, 0b10010110})
        for (int trial = 0; trial < 10; ++trial, ++checked) {
            const std::array<float, 8> v = random_cell(config, rng, 0.03);
            ASSERT_EQ(fine_mc_edge_components(v.data()), edge_components(v.data(), 0.0f)) << "config " << config << ": " << values_text(v);
        }
    const std::array<float, 8> tunnels[] = {
        {0.91f, -0.66f, -0.27f, -0.01f, -0.01f, -0.37f, -0.10f, 0.59f}, {0.93f, 0.02f, -0.18f, -0.29f, -0.47f, -0.50f, -0.05f, 0.74f},
        {-0.65f, 1.00f, 0.09f, -0.02f, 0.57f, -0.62f, -0.01f, -0.96f}, {0.05f, 0.83f, -0.15f, -0.26f, -0.55f, -0.26f, 0.72f, 0.01f},
        {-0.16f, 0.03f, 0.01f, 0.71f, 0.79f, -0.50f, -0.46f, -0.02f}, {0.79f, -0.57f, -0.84f, 0.65f, -0.70f, 0.86f, 0.18f, -0.92f}};
    for (const auto& v : tunnels) {
        EXPECT_EQ(signature(v.data(), 0.0f).interior_links, 1) << values_text(v);
        EXPECT_EQ(fine_mc_edge_components(v.data()), edge_components(v.data(), 0.0f)) << values_text(v);
        ++checked;
    }
    EXPECT_EQ(checked, 76);
}

// Mirroring a cell in x (corner c to c ^ 1) swaps faces 0 and 1; negating it
// (and the iso) swaps inside and outside, so every ambiguous face's decision
// flips; neither changes the interior links or the components.
TEST(Signature, IsInvariantUnderMirroringAndComplement) {
    std::mt19937 rng(5);
    for (int config : {0b10000001, 0b10000011, 0b00010110, 0b11000011, 0b00011110, 0b01101001}) {
        for (int trial = 0; trial < 20; ++trial) {
            const std::array<float, 8> v = random_cell(config, rng);
            std::array<float, 8> mirrored{}, negated{};
            for (int c = 0; c < 8; ++c) mirrored[std::size_t(c ^ 1)] = v[std::size_t(c)], negated[std::size_t(c)] = -v[std::size_t(c)];
            const Signature s = signature(v.data(), 0.0f), m = signature(mirrored.data(), 0.0f);
            const Signature c = signature(negated.data(), 0.0f);
            auto swap01 = [](int mask) { return (mask & ~3) | (mask & 1) << 1 | (mask >> 1 & 1); };
            EXPECT_EQ(m, (Signature{swap01(s.ambiguous_faces), swap01(s.joined_faces), s.interior_links, s.components}));
            EXPECT_EQ(c, (Signature{s.ambiguous_faces, s.ambiguous_faces & ~s.joined_faces, s.interior_links, s.components}));
        }
    }
}

// Sweeping the iso through a fixed cell, the sampled topology changes only
// across an iso where `conditioning` says a critical value is near: it sees
// every face saddle and interior critical point that matters.
TEST(Conditioning, VanishesWhereverTheTopologyChangesWithTheIso) {
    std::mt19937 rng(6);
    int changes = 0;
    for (int trial = 0; trial < 12; ++trial) {
        const std::array<float, 8> v = random_cell(0b01101001, rng);
        const int steps = 100;
        const float step = 0.5f / steps;
        auto iso = [&](int s) { return -0.25f + float(s) * step; };
        std::vector<Signature> sig;
        for (int s = 0; s <= steps; ++s) sig.push_back(signature(v.data(), iso(s)));
        for (int s = 0; s < steps; ++s) {
            const float a = iso(s), b = iso(s + 1);
            if (sign_config(v.data(), a) != sign_config(v.data(), b) || sig[std::size_t(s)] == sig[std::size_t(s + 1)]) continue;
            ++changes;
            // A critical value lies between a and b: within a step of each.
            EXPECT_LT(std::min(conditioning(v.data(), a), conditioning(v.data(), b)), step * 1.01) << values_text(v) << " at " << a;
        }
    }
    EXPECT_GT(changes, 10);
}

// Where no face is ambiguous and each sign has one region on the cube's
// surface, nothing is left to decide, and plain MC's table is right.
TEST(PlainMc, AgreesWithTheOracleWhereNoFaceOrInteriorIsAmbiguous) {
    std::mt19937 rng(7);
    int configs = 0;
    for (int config = 0; config < 256; ++config) {
        std::array<float, 8> v = random_cell(config, rng);
        const std::array<int, 8> regions = face_regions(v.data(), 0.0f);
        std::set<int> in, out;
        for (int c = 0; c < 8; ++c) (config >> c & 1 ? in : out).insert(regions[std::size_t(c)]);
        if (signature(v.data(), 0.0f).ambiguous_faces || in.size() > 1 || out.size() > 1) continue;
        ++configs;
        for (int trial = 0; trial < 20; ++trial, v = random_cell(config, rng))
            ASSERT_EQ(topology_mismatch(v.data(), 0.0f, mc_triangles(config)), "") << "config " << config << ": " << values_text(v);
    }
    // 256 less the 120 with an ambiguous face and the 8 of case 4 (two
    // opposite corners, and the complements), whose interior may tunnel.
    EXPECT_EQ(configs, 128);
}

// The oracle can fail a table: plain MC, which fixes each ambiguous face one
// way and never tunnels, is wrong on some values of each of the 120
// configurations with an ambiguous face (and, where a random cell tunnels, of
// case 4).
TEST(PlainMc, IsWrongOnSomeValuesOfEveryConfigurationWithAnAmbiguousFace) {
    std::mt19937 rng(8);
    int wrong_configs = 0, wrong_sets = 0, sets = 0;
    for (int config = 0; config < 256; ++config) {
        bool ambiguous = false;
        for (int f = 0; f < 6; ++f) ambiguous = ambiguous || face_cut_edges(config, f) == 4;
        int wrong = 0;
        for (int trial = 0; trial < 40; ++trial, ++sets) {
            const std::array<float, 8> v = random_cell(config, rng);
            wrong += topology_mismatch(v.data(), 0.0f, mc_triangles(config)) != "";
        }
        if (ambiguous) {
            EXPECT_GT(wrong, 0) << "config " << config;
        }
        wrong_configs += wrong > 0;
        wrong_sets += wrong;
    }
    std::printf("plain MC is wrong on %d of %d random cells, in %d of 256 configurations\n", wrong_sets, sets, wrong_configs);
    EXPECT_GE(wrong_configs, 120);
}

TEST(PlainMc, SeparatesTheJoinedFaceOfCase3) {
    const float v[8] = {0.36f, -0.44f, -0.36f, 0.57f, -0.58f, -0.60f, -0.46f, -0.20f};  // 3.2
    EXPECT_EQ(signature(v, 0.0f), (Signature{16, 16, 0, 1}));
    EXPECT_EQ(topology_mismatch(v, 0.0f, mc_triangles(sign_config(v, 0.0f))), "face 4's curves differ");
}

TEST(PlainMc, MissesTheTunnelOfCase4) {
    const float v[8] = {0.91f, -0.66f, -0.27f, -0.01f, -0.01f, -0.37f, -0.10f, 0.59f};  // 4.1.2
    EXPECT_EQ(signature(v, 0.0f), (Signature{0, 0, 1, 1}));
    EXPECT_EQ(topology_mismatch(v, 0.0f, mc_triangles(sign_config(v, 0.0f))), "components differ: 2 for 1");
}

TEST(MeshTopology, TorusHasGenusOne) {
    const double R = 7, r = 3, c = 12;
    const Volume v = test::field(25, 25, 25, [&](double x, double y, double z) {
        const double q = std::hypot(x - c, y - c) - R;
        return float(std::sqrt(q * q + (z - c) * (z - c)) - r);
    });
    const Mesh mesh = reference::extract(v, 0.0f, Method::mc);
    ASSERT_EQ(test::watertight_problem(mesh), "");
    EXPECT_EQ(nonmanifold_vertices(mesh), 0u);
    EXPECT_EQ(mesh_topology(mesh), (MeshTopology{1, {1}}));
}

TEST(MeshTopology, TwoBallsAreTwoSpheres) {
    const Volume v = test::field(24, 14, 14, [](double x, double y, double z) {
        return float(std::min(std::hypot(x - 6.3, y - 6.8, z - 7.1), std::hypot(x - 16.6, y - 7.2, z - 6.4)) - 4.5);
    });
    const Mesh mesh = reference::extract(v, 0.0f, Method::mc);
    ASSERT_EQ(test::watertight_problem(mesh), "");
    EXPECT_EQ(mesh_topology(mesh), (MeshTopology{2, {0, 0}}));
}

TEST(Refined, KeepsTheSamplesAndTheInterpolant) {
    const Volume v = test::random_field(4, 5, 3, 9);
    const Volume r = refined(v, 4);
    ASSERT_EQ(r.nx, 13u);
    ASSERT_EQ(r.ny, 17u);
    ASSERT_EQ(r.nz, 9u);
    for (std::size_t k = 0; k < v.nz; ++k)
        for (std::size_t j = 0; j < v.ny; ++j)
            for (std::size_t i = 0; i < v.nx; ++i) EXPECT_EQ(r.at(4 * i, 4 * j, 4 * k), v.at(i, j, k));
    float corner[8];
    for (int c = 0; c < 8; ++c) corner[c] = v.at(1 + std::size_t(c & 1), 2 + std::size_t(c >> 1 & 1), std::size_t(c >> 2 & 1));
    EXPECT_FLOAT_EQ(r.at(5, 11, 3), float(trilinear(corner, 0.25, 0.75, 0.75)));
}

// Case 4.1.2 in the middle of a grid whose other samples are outside: the
// interpolant's inside is one blob (the tunnel joins the two corners), which
// the refined field's mesh sees and coarse plain MC splits in two.
TEST(Refined, SeesTheTunnelThatCoarseMcMisses) {
    const float cell[8] = {0.91f, -0.66f, -0.27f, -0.01f, -0.01f, -0.37f, -0.10f, 0.59f};
    Volume v = test::field(4, 4, 4, [](double, double, double) { return -1.0f; });
    for (int c = 0; c < 8; ++c) v.samples[v.index(1 + std::size_t(c & 1), 1 + std::size_t(c >> 1 & 1), 1 + std::size_t(c >> 2 & 1))] = cell[c];
    EXPECT_EQ(mesh_topology(reference::extract(v, 0.0f, Method::mc)), (MeshTopology{2, {0, 0}}));
    const Mesh fine = reference::extract(refined(v, 12), 0.0f, Method::mc);
    ASSERT_EQ(test::watertight_problem(fine), "");
    EXPECT_EQ(mesh_topology(fine), (MeshTopology{1, {0}}));
}

// The refined field's mesh is the oracle for whole meshes: on conditioned
// random and checkerboard fields its Betti numbers are the same at twice the
// refinement, and they are not plain MC's of the coarse field.
TEST(Refined, MeshTopologyIsStableUnderFurtherRefinement) {
    int mc_differs = 0;
    for (std::uint32_t seed = 1; seed <= 4; ++seed) {
        const Volume v = conditioned_field(6, seed, 0.03, seed % 2 ? uniform_sample : checkerboard_sample);
        const MeshTopology at12 = mesh_topology(reference::extract(refined(v, 12), 0.0f, Method::mc));
        EXPECT_EQ(to_string(at12), to_string(mesh_topology(reference::extract(refined(v, 24), 0.0f, Method::mc)))) << "seed " << seed;
        mc_differs += !(at12 == mesh_topology(reference::extract(v, 0.0f, Method::mc)));
    }
    EXPECT_GE(mc_differs, 3);
}

}  // namespace
}  // namespace vkiso
