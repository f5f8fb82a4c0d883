// The CPU reference: closed, oriented, on the lattice, accurate, deterministic.
#include "mesh_checks.hpp"

#include <measure/measure.hpp>
#include <objects/objects.hpp>
#include <reference/reference.hpp>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <numbers>
#include <set>
#include <tuple>

namespace vkiso {
namespace {

std::string name_of(Method m) { return std::string(method_name(m)); }

Volume object_volume(const std::string& spec, std::size_t n = 64) {
    return objects::sample_object(objects::parse_object(spec), {n, n, n});
}

class EveryMethod : public ::testing::TestWithParam<Method> {};

TEST_P(EveryMethod, PaperObjectsGiveClosedConsistentlyOrientedMeshes) {
    for (const char* spec : {"sphere", "torus", "cube", "csph"}) {
        const Mesh mesh = reference::extract(object_volume(spec), 0.0f, GetParam());
        EXPECT_GT(mesh.triangle_count(), 1000u) << spec;
        EXPECT_EQ(test::watertight_problem(mesh), "") << spec;
    }
}

TEST_P(EveryMethod, RandomFieldsGiveClosedConsistentlyOrientedMeshes) {
    for (std::uint32_t seed = 1; seed <= 20; ++seed) {
        const Volume v = test::random_field(9 + seed % 4, 8 + seed % 3, 7 + seed % 5, seed);
        const Mesh mesh = reference::extract(v, 0.0f, GetParam());
        ASSERT_EQ(test::watertight_problem(mesh), "") << "seed " << seed;
        EXPECT_GT(mesh.triangle_count(), 0u);
    }
}

TEST_P(EveryMethod, SamplesEqualToTheIsoStillGiveAClosedMesh) {
    for (std::uint32_t seed = 1; seed <= 10; ++seed) {
        Volume v = test::random_field(8, 9, 7, seed);
        for (float& s : v.samples) s = std::round(s);  // many samples exactly 0 = iso
        EXPECT_EQ(test::watertight_problem(reference::extract(v, 0.0f, GetParam())), "") << "seed " << seed;
    }
}

TEST_P(EveryMethod, SphereAreaAndVolumeMatchTheClosedForms) {
    const double r = 25.0, area = 4 * std::numbers::pi * r * r, volume = 4.0 / 3.0 * std::numbers::pi * r * r * r;
    const Mesh mesh = reference::extract(object_volume("sphere"), 0.0f, GetParam());
    // Measured on 64^3: area -0.041 % (mt6) to -0.050 % (mc), volume -0.080 %
    // (mt5, mt6) to -0.100 % (ccl); twice that is the bound.
    EXPECT_NEAR(measure::surface_area(mesh) / area, 1.0, 1e-3);
    EXPECT_NEAR(measure::enclosed_volume(mesh) / volume, 1.0, 2e-3);
}

// For the paper's fields (negative inside) increasing values are outward.
TEST_P(EveryMethod, SphereTrianglesAndNormalsFaceOutward) {
    const Mesh mesh = reference::extract(object_volume("sphere"), 0.0f, GetParam());
    const glm::vec3 centre(31.5f);
    std::size_t outward = 0, flat = 0;
    for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
        const glm::vec3 a = mesh.positions[mesh.indices[3 * t]], b = mesh.positions[mesh.indices[3 * t + 1]],
                        c = mesh.positions[mesh.indices[3 * t + 2]];
        const glm::vec3 n = glm::cross(b - a, c - a);
        if (glm::length(n) < 1e-6f) {
            ++flat;
            continue;
        }
        outward += glm::dot(n, (a + b + c) / 3.0f - centre) > 0;
    }
    EXPECT_EQ(outward + flat, mesh.triangle_count());
    for (std::size_t v = 0; v < mesh.vertex_count(); ++v) {
        EXPECT_NEAR(glm::length(mesh.normals[v]), 1.0f, 1e-5f);
        EXPECT_GT(glm::dot(mesh.normals[v], glm::normalize(mesh.positions[v] - centre)), 0.99f);
    }
}

// Values that alternate along an axis: central differences vanish at every
// sample, so no vertex's gradient has a direction. Every normal is still
// unit, and points along its lattice edge toward the higher value.
TEST_P(EveryMethod, AVanishedGradientGivesTheUnitNormalAlongTheEdgeTowardHigherValues) {
    for (int axis = 0; axis < 3; ++axis) {
        const Volume v = test::field(6, 5, 7, [&](double i, double j, double k) {
            return float(std::fmod(axis == 0 ? i : axis == 1 ? j : k, 2.0));
        });
        const Mesh mesh = reference::extract(v, 0.5f, GetParam());
        ASSERT_GT(mesh.triangle_count(), 0u);
        std::size_t along_axis = 0;
        for (std::size_t n = 0; n < mesh.vertex_count(); ++n) {
            const glm::vec3 normal = mesh.normals[n];
            EXPECT_NEAR(glm::length(normal), 1.0f, 1e-6f) << name_of(GetParam()) << " vertex " << n;
            // The field rises along the axis where the vertex's coordinate on
            // it has an even floor (values 0 -> 1), else it falls.
            const bool rising = int(std::floor(mesh.positions[n][axis])) % 2 == 0;
            EXPECT_GT(rising ? normal[axis] : -normal[axis], 0.0f) << name_of(GetParam()) << " vertex " << n;
            glm::vec3 unit(0.0f);
            unit[axis] = rising ? 1.0f : -1.0f;
            along_axis += normal == unit;
        }
        EXPECT_GT(along_axis, 0u) << name_of(GetParam());  // the vertices on grid edges along the axis
    }
}

TEST_P(EveryMethod, TwoRunsGiveTheSameBytes) {
    const Volume v = object_volume("noisedsph", 40);
    EXPECT_TRUE(test::same_bytes(reference::extract(v, 0.0f, GetParam()), reference::extract(v, 0.0f, GetParam())));
}

// Zero-area triangles come only from samples equal to the iso (SPEC §1): on
// fields with every sample at least 0.01 from it, every triangle has area.
// (On plateau fields they exist by default: see DropDegenerateKeepsPlateauFieldsClosedTwoManifolds.)
TEST_P(EveryMethod, EveryVertexIsUsedAndEveryTriangleHasAreaWhenNoSampleIsOnTheIso) {
    std::vector<Mesh> meshes = {reference::extract(object_volume("torus"), 0.0f, GetParam())};
    for (std::uint32_t seed = 1; seed <= 10; ++seed) {
        Volume v = test::random_field(9 + seed % 3, 10, 8 + seed % 2, seed);
        for (float& s : v.samples) s = std::copysign(std::max(std::abs(s), 0.01f), s);
        meshes.push_back(reference::extract(v, 0.0f, GetParam()));
    }
    for (const Mesh& mesh : meshes) {
        ASSERT_GT(mesh.triangle_count(), 0u);
        std::vector<bool> used(mesh.vertex_count());
        for (auto i : mesh.indices) used[i] = true;
        EXPECT_EQ(std::count(used.begin(), used.end(), false), 0);
        for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
            const glm::dvec3 a(mesh.positions[mesh.indices[3 * t]]), b(mesh.positions[mesh.indices[3 * t + 1]]),
                c(mesh.positions[mesh.indices[3 * t + 2]]);
            ASSERT_GT(glm::length(glm::cross(b - a, c - a)), 0.0) << "triangle " << t;
        }
    }
}

TEST_P(EveryMethod, AllInsideOrAllOutsideGivesNoTriangles) {
    Volume v;
    v.nx = v.ny = v.nz = 5;
    v.samples.assign(v.size(), 1.0f);
    EXPECT_EQ(reference::extract(v, 0.0f, GetParam()).triangle_count(), 0u);
    EXPECT_EQ(reference::extract(v, 2.0f, GetParam()).triangle_count(), 0u);
}

TEST_P(EveryMethod, SmallestGridWorks) {
    Volume v;
    v.nx = v.ny = v.nz = 2;
    v.samples = {-1, 1, 1, 1, 1, 1, 1, 2};
    const Mesh mesh = reference::extract(v, 0.0f, GetParam());
    EXPECT_GT(mesh.triangle_count(), 0u);
}

INSTANTIATE_TEST_SUITE_P(Methods, EveryMethod, ::testing::ValuesIn(kAllMethods),
                         [](const auto& info) { return name_of(info.param); });

// Every Marching Cubes vertex sits on a grid edge the surface cuts, at the
// interpolated position, one per cut edge, computed from the edge's
// canonical orientation.
TEST(MarchingCubes, OneVertexPerCutGridEdgeAtTheInterpolatedPosition) {
    Volume v = test::random_field(11, 9, 10, 7);
    v.spacing = glm::vec3(0.5f, 1.25f, 2.0f);
    v.origin = glm::vec3(-3.0f, 4.0f, 0.5f);
    const Mesh mesh = reference::extract(v, 0.1f, Method::mc);
    std::set<std::tuple<float, float, float>> expected;
    for (std::size_t k = 0; k < v.nz; ++k)
        for (std::size_t j = 0; j < v.ny; ++j)
            for (std::size_t i = 0; i < v.nx; ++i)
                for (int a = 0; a < 3; ++a) {
                    std::size_t q[3] = {i, j, k};
                    const std::size_t n[3] = {v.nx, v.ny, v.nz};
                    if (++q[a] >= n[a]) continue;
                    const float fa = v.at(i, j, k), fb = v.at(q[0], q[1], q[2]);
                    if ((fa >= 0.1f) == (fb >= 0.1f)) continue;
                    const float t = (0.1f - fa) / (fb - fa);
                    const glm::vec3 pa = v.origin + v.spacing * glm::vec3(float(i), float(j), float(k));
                    const glm::vec3 pb = v.origin + v.spacing * glm::vec3(float(q[0]), float(q[1]), float(q[2]));
                    const glm::vec3 p = pa + t * (pb - pa);
                    expected.insert({p.x, p.y, p.z});
                }
    std::set<std::tuple<float, float, float>> got;
    for (const auto& p : mesh.positions) got.insert({p.x, p.y, p.z});
    EXPECT_EQ(mesh.vertex_count(), expected.size());
    EXPECT_EQ(got, expected);
}

// Tetrahedral methods put vertices on lattice edges too: each vertex lies on
// the segment between two lattice points of different sides.
TEST(Mt6, VerticesLieOnGridEdgesAndDiagonals) {
    const Volume v = test::random_field(7, 8, 9, 3);
    const Mesh mesh = reference::extract(v, 0.0f, Method::mt6);
    for (const auto& p : mesh.positions) {
        // On an edge from a grid point along (1,0,0),(0,1,0),(0,0,1),(1,1,0),(1,0,1),(0,1,1) or (1,1,1):
        // the fractional parts of the coordinates are 0 or one common value.
        // (up to float rounding of the interpolation).
        const glm::vec3 f = p - glm::floor(p);
        std::vector<float> fr;
        for (int a = 0; a < 3; ++a)
            if (f[a] != 0.0f) fr.push_back(f[a]);
        for (float x : fr) EXPECT_NEAR(x, fr[0], 1e-5f) << p.x << " " << p.y << " " << p.z;
    }
}

TEST(Reference, RefusesNaNSamplesNamingTheIndex) {
    Volume v = test::random_field(5, 5, 5, 1);
    v.samples[v.index(2, 3, 1)] = std::nanf("");
    try {
        reference::extract(v, 0.0f, Method::mc);
        FAIL() << "no error";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("(2, 3, 1)"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("NaN"), std::string::npos) << e.what();
    }
    v.samples[v.index(2, 3, 1)] = INFINITY;
    EXPECT_THROW(reference::extract(v, 0.0f, Method::mt5), Error);
}

TEST(Reference, RefusesAxesWithFewerThanTwoSamples) {
    Volume v;
    v.nx = 1, v.ny = 4, v.nz = 4;
    v.samples.assign(v.size(), 0.0f);
    EXPECT_THROW(reference::extract(v, 0.0f, Method::ccl), Error);
}

// Values -1, 0, 0, 1 (a random choice per sample) inside a +1 border: half
// the samples equal the iso, so zero-area triangles are everywhere, and
// sheets of surface touch at lattice points.
Volume plateau_field(std::size_t nx, std::size_t ny, std::size_t nz, std::uint32_t seed) {
    Volume v = test::random_field(nx, ny, nz, seed);
    std::mt19937 rng(seed);
    const float choice[4] = {-1.0f, 0.0f, 0.0f, 1.0f};
    for (std::size_t k = 1; k + 1 < nz; ++k)
        for (std::size_t j = 1; j + 1 < ny; ++j)
            for (std::size_t i = 1; i + 1 < nx; ++i) v.samples[v.index(i, j, k)] = choice[rng() % 4];
    return v;
}

// Empty when the triangles around every vertex form one closed fan (its link
// is a single cycle): a 2-manifold at its vertices, not only at its edges.
std::string vertex_link_problem(const Mesh& mesh) {
    std::vector<std::vector<std::pair<std::uint32_t, std::uint32_t>>> link(mesh.vertex_count());
    for (std::size_t t = 0; t < mesh.triangle_count(); ++t)
        for (int c = 0; c < 3; ++c)
            link[mesh.indices[3 * t + c]].emplace_back(mesh.indices[3 * t + (c + 1) % 3], mesh.indices[3 * t + (c + 2) % 3]);
    for (std::size_t v = 0; v < link.size(); ++v) {
        if (link[v].empty()) continue;
        // Walk the fan from one link edge u -> w to the next w -> ...
        std::map<std::uint32_t, std::uint32_t> next(link[v].begin(), link[v].end());
        if (next.size() != link[v].size()) return "vertex " + std::to_string(v) + " has a link vertex twice";
        std::size_t steps = 0;
        std::uint32_t u = link[v][0].first;
        do {
            const auto it = next.find(u);
            if (it == next.end()) return "vertex " + std::to_string(v) + "'s fan is open";
            u = it->second;
            ++steps;
        } while (u != link[v][0].first && steps <= link[v].size());
        if (steps != link[v].size()) return "vertex " + std::to_string(v) + "'s fan is not one cycle";
    }
    return "";
}

std::size_t zero_area_triangles(const Mesh& m) {
    std::size_t n = 0;
    for (std::size_t t = 0; t < m.triangle_count(); ++t) {
        const glm::vec3 a = m.positions[m.indices[3 * t]], b = m.positions[m.indices[3 * t + 1]],
                        c = m.positions[m.indices[3 * t + 2]];
        n += a == b || b == c || a == c;
    }
    return n;
}

// measure::counts' "nondegenerate" figures count what they name, on meshes
// with zero-area triangles and on the same meshes after drop_degenerate, which
// keeps some (a collapse would break the manifold): triangles of non-zero
// area, and the distinct positions their corners use.
TEST_P(EveryMethod, NondegenerateCountsAreTheTrianglesOfNonZeroAreaAndTheirDistinctPositions) {
    std::size_t kept_by_drop = 0;
    for (std::uint32_t seed = 1; seed <= 6; ++seed) {
        const Mesh mesh = reference::extract(plateau_field(12, 12 + seed % 2, 13, seed), 0.0f, GetParam());
        for (const Mesh& m : {mesh, drop_degenerate(mesh)}) {
            std::size_t with_area = 0;
            std::set<std::tuple<float, float, float>> corners;
            for (std::size_t t = 0; t < m.triangle_count(); ++t) {
                const glm::vec3 a = m.positions[m.indices[3 * t]], b = m.positions[m.indices[3 * t + 1]],
                                c = m.positions[m.indices[3 * t + 2]];
                if (glm::length(glm::cross(glm::dvec3(b - a), glm::dvec3(c - a))) == 0.0) continue;
                ++with_area;
                for (const glm::vec3& p : {a, b, c}) corners.insert({p.x + 0.0f, p.y + 0.0f, p.z + 0.0f});
            }
            const measure::Counts counts = measure::counts(m);
            EXPECT_EQ(counts.triangles, m.triangle_count());
            EXPECT_EQ(counts.triangles_nondegenerate, with_area) << name_of(GetParam()) << " seed " << seed;
            EXPECT_EQ(counts.vertices_nondegenerate, corners.size()) << name_of(GetParam()) << " seed " << seed;
            EXPECT_LT(with_area, m.triangle_count());  // the field leaves zero-area triangles, before and after
        }
        kept_by_drop += zero_area_triangles(drop_degenerate(mesh));
    }
    EXPECT_GT(kept_by_drop, 0u);  // so drop_degenerate's counts would not be these
}

// SPEC §1: "the mesh stays closed". Collapsing edges under the link condition
// keeps a closed 2-manifold one: every edge in exactly two triangles, in
// opposite directions, every vertex one fan, and the area bit for bit.
TEST_P(EveryMethod, DropDegenerateKeepsPlateauFieldsClosedTwoManifolds) {
    std::size_t before = 0, after = 0, left = 0;
    for (std::size_t n : {5, 8, 12, 16})
        for (std::uint32_t seed = 1; seed <= (n < 16 ? 6u : 2u); ++seed) {
            const Volume v = plateau_field(n, n + seed % 2, n + 1, seed);
            const Mesh mesh = reference::extract(v, 0.0f, GetParam());
            ASSERT_EQ(test::watertight_problem(mesh), "");
            ASSERT_EQ(vertex_link_problem(mesh), "");
            const Mesh clean = drop_degenerate(mesh);
            const std::string where = "size " + std::to_string(n) + ", seed " + std::to_string(seed);
            ASSERT_EQ(test::watertight_problem(clean), "") << where;  // also: no repeated index
            ASSERT_EQ(vertex_link_problem(clean), "") << where;
            const measure::EdgeCounts e = measure::edge_counts(clean);
            EXPECT_TRUE(e.closed() && e.misoriented == 0) << where;
            EXPECT_EQ(measure::surface_area(clean), measure::surface_area(mesh)) << where;
            EXPECT_LT(clean.triangle_count(), mesh.triangle_count()) << where;
            before += zero_area_triangles(mesh), after += mesh.triangle_count() - clean.triangle_count();
            left += zero_area_triangles(clean);
        }
    // Most zero-area triangles go; those left are where a collapse would break the manifold.
    EXPECT_GT(after, before / 2);
    std::printf("%s: %zu zero-area triangles, %zu removed, %zu kept\n", name_of(GetParam()).c_str(), before, after, left);
}

// Where the surface leaves the grid the mesh is open; a collapse must not
// pinch that boundary (two boundary vertices joined across the inside) nor
// open anything else: the boundary stays, nothing becomes non-manifold, and
// the volume closed against the grid box is the same.
TEST_P(EveryMethod, DropDegenerateKeepsTheBoundaryWhereTheSurfaceLeavesTheGrid) {
    for (std::uint32_t seed = 1; seed <= 6; ++seed) {
        Volume v = plateau_field(9 + seed % 3, 10, 11, seed);
        std::mt19937 rng(seed + 50);
        const float choice[4] = {-1.0f, 0.0f, 0.0f, 1.0f};
        for (float& s : v.samples) s = choice[rng() % 4];  // the border too
        v.samples.back() = 1.0f;
        const Mesh mesh = reference::extract(v, 0.0f, GetParam());
        const Mesh clean = drop_degenerate(mesh);
        const measure::EdgeCounts before = measure::edge_counts(mesh), after = measure::edge_counts(clean);
        ASSERT_GT(before.boundary, 0u);
        ASSERT_EQ(before.nonmanifold, 0u);
        EXPECT_EQ(after.nonmanifold, 0u) << "seed " << seed;
        EXPECT_EQ(after.misoriented, 0u) << "seed " << seed;
        EXPECT_GT(after.boundary, 0u) << "seed " << seed;
        EXPECT_EQ(measure::surface_area(clean), measure::surface_area(mesh));
        EXPECT_NEAR(measure::enclosed_volume(clean, v, 0.0f), measure::enclosed_volume(mesh, v, 0.0f), 1e-9 * double(v.size()));
        for (std::size_t t = 0; t < clean.triangle_count(); ++t) {
            const std::uint32_t* c = &clean.indices[3 * t];
            ASSERT_TRUE(c[0] != c[1] && c[1] != c[2] && c[0] != c[2]);
        }
    }
}

// Welding every coincident vertex, as a naive pass does, glues sheets that
// touch at a lattice point: the counts see it.
TEST(EdgeCounts, SeeEdgesOfThreeOrMoreTrianglesAndOpenOnes) {
    const Mesh mesh = reference::extract(plateau_field(16, 16, 16, 3), 0.0f, Method::mt6);
    EXPECT_TRUE(measure::edge_counts(mesh).closed());
    Mesh welded = mesh;
    std::map<std::tuple<float, float, float>, std::uint32_t> first;
    for (std::uint32_t& i : welded.indices) {
        const glm::vec3 p = mesh.positions[i];
        i = first.try_emplace({p.x, p.y, p.z}, i).first->second;
    }
    Mesh kept;
    kept.positions = welded.positions, kept.normals = welded.normals;
    for (std::size_t t = 0; t < welded.triangle_count(); ++t) {
        const std::uint32_t* c = &welded.indices[3 * t];
        if (c[0] != c[1] && c[1] != c[2] && c[0] != c[2]) kept.indices.insert(kept.indices.end(), c, c + 3);
    }
    const measure::EdgeCounts e = measure::edge_counts(kept);
    EXPECT_GT(e.nonmanifold, 0u);
    EXPECT_FALSE(e.closed());
    kept.indices.resize(kept.indices.size() - 3);
    EXPECT_EQ(measure::edge_counts(kept).boundary - e.boundary, 3u);
}

TEST(DropDegenerate, KeepsTheCubeClosedAndRemovesCollapsedTriangles) {
    for (Method m : kAllMethods) {
        const Mesh mesh = reference::extract(object_volume("cube"), 0.0f, m);
        const Mesh clean = drop_degenerate(mesh);
        EXPECT_LE(clean.triangle_count(), mesh.triangle_count());
        EXPECT_EQ(test::watertight_problem(clean), "") << method_name(m);
        EXPECT_NEAR(measure::surface_area(clean), measure::surface_area(mesh), 1e-6 * measure::surface_area(mesh));
    }
}

}  // namespace
}  // namespace vkiso
