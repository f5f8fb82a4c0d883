// Area and the two volumes: closed forms, convergence, and the paper's
// tetrahedral volume agreeing with the volume the mesh bounds.
#include "mesh_checks.hpp"

#include <measure/measure.hpp>
#include <objects/objects.hpp>
#include <reference/reference.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace vkiso {
namespace {

// The unit cube [0,1]^3 as 12 triangles facing outward.
Mesh unit_cube() {
    Mesh m;
    for (int i = 0; i < 8; ++i) m.positions.push_back(glm::vec3(float(i & 1), float(i >> 1 & 1), float(i >> 2 & 1)));
    m.normals.assign(8, glm::vec3(0.0f));
    const std::uint32_t quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
    for (const auto& q : quads) m.indices.insert(m.indices.end(), {q[0], q[1], q[2], q[0], q[2], q[3]});
    return m;
}

TEST(MeasureVolume, UnitCubeMeshHasAreaSixAndVolumeOne) {
    const Mesh cube = unit_cube();
    EXPECT_EQ(test::watertight_problem(cube), "");
    EXPECT_TRUE(measure::edge_counts(cube).closed());
    EXPECT_DOUBLE_EQ(measure::surface_area(cube), 6.0);
    EXPECT_DOUBLE_EQ(measure::enclosed_volume(cube), 1.0);
    // Closed, so the grid box adds nothing whatever it is.
    EXPECT_NEAR(measure::enclosed_volume(cube, {glm::dvec3(-1.0), glm::dvec3(3.0)}, false), 1.0, 1e-12);
    // Inside out it bounds the box minus the cube.
    Mesh inverted = cube;
    for (std::size_t t = 0; t < inverted.triangle_count(); ++t) std::swap(inverted.indices[3 * t + 1], inverted.indices[3 * t + 2]);
    EXPECT_NEAR(measure::enclosed_volume(inverted, {glm::dvec3(-1.0), glm::dvec3(3.0)}, true), 64.0 - 1.0, 1e-12);
}

TEST(MeasureVolume, SphereAreaAndVolumeConvergeAsTheGridRefines) {
    double last_area = 1.0, last_volume = 1.0;
    for (std::size_t n : {16, 32, 64}) {
        const double r = 0.4 * double(n - 1);
        const objects::Object sphere = objects::parse_object("sphere:r=" + std::to_string(r));
        const Volume v = objects::sample_object(sphere, {n, n, n});
        const Mesh mesh = reference::extract(v, 0.0f, Method::mt6);
        const double area = std::abs(measure::surface_area(mesh) / (4 * std::numbers::pi * r * r) - 1.0);
        const double volume = std::abs(measure::enclosed_volume(mesh) / (4.0 / 3.0 * std::numbers::pi * r * r * r) - 1.0);
        EXPECT_LT(area, 0.7 * last_area) << n;
        EXPECT_LT(volume, 0.7 * last_volume) << n;
        last_area = area;
        last_volume = volume;
    }
    EXPECT_LT(last_area, 1e-3);
    EXPECT_LT(last_volume, 1e-3);
}

class MeasureBothVolumes : public ::testing::TestWithParam<Method> {};

// The paper's volume (whole and cut tetrahedra) and the divergence theorem on
// the same method's mesh are one number computed two ways.
TEST_P(MeasureBothVolumes, TheTwoVolumesAgreeOnEveryClosedMesh) {
    for (const char* spec : {"sphere", "noisedsph", "cube", "csph", "torus"}) {
        const Volume v = objects::sample_object(objects::parse_object(spec), {64, 64, 64});
        const Mesh mesh = reference::extract(v, 0.0f, GetParam());
        ASSERT_TRUE(measure::edge_counts(mesh).closed()) << spec;
        const double tet = reference::tetrahedral_volume(v, 0.0f, GetParam());
        EXPECT_NEAR(measure::enclosed_volume(mesh) / tet, 1.0, 1e-9) << spec;
        EXPECT_NEAR(measure::enclosed_volume(mesh, v, 0.0f) / tet, 1.0, 1e-9) << spec;
    }
    for (std::uint32_t seed = 1; seed <= 10; ++seed) {
        Volume v = test::random_field(9, 8, 10, seed);
        if (seed % 2) for (float& s : v.samples) s = std::round(2.0f * s) / 2.0f;  // samples equal to the iso
        const Mesh mesh = reference::extract(v, 0.0f, GetParam());
        const double tet = reference::tetrahedral_volume(v, 0.0f, GetParam());
        EXPECT_GT(tet, 0.0);
        EXPECT_NEAR(measure::enclosed_volume(mesh) / tet, 1.0, 1e-9) << "seed " << seed;
    }
}

// The sombrero leaves the grid through four faces: its mesh is open there and
// closed against the box, which the tetrahedra fill.
TEST_P(MeasureBothVolumes, TheTwoVolumesAgreeOnASurfaceThatLeavesTheGrid) {
    const objects::Object sombrero = objects::parse_object("sombrero");
    const Volume v = objects::sample_object(sombrero, {40, 40, 40});
    const Mesh mesh = reference::extract(v, 0.0f, GetParam());
    EXPECT_GT(measure::edge_counts(mesh).boundary, 0u);
    const double tet = reference::tetrahedral_volume(v, 0.0f, GetParam());
    EXPECT_NEAR(measure::enclosed_volume(mesh, v, 0.0f) / tet, 1.0, 1e-9);
    EXPECT_NEAR(tet / objects::reference_values(sombrero, {40, 40, 40}).volume, 1.0, 1e-3);
}

INSTANTIATE_TEST_SUITE_P(Methods, MeasureBothVolumes, ::testing::Values(Method::mt5, Method::mt6, Method::ccl),
                         [](const auto& info) { return std::string(method_name(info.param)); });

// A tilted plane z < 0.3 x + 0.2 y + 1.55 through a 9 x 8 x 7 box: the region's
// volume is exact, and the hi corner's side matters.
TEST(MeasureVolume, BoxClosedVolumeOfATiltedPlaneIsExact) {
    for (Method m : kAllMethods)
        for (double sign : {1.0, -1.0}) {
            const Volume v = test::field(10, 9, 8, [&](double i, double j, double k) { return float(sign * (k - 0.3 * i - 0.2 * j - 1.55)); });
            const Mesh mesh = reference::extract(v, 0.0f, m);
            // z below the plane: integral of (0.3x + 0.2y + 1.55) over [0,9]x[0,8] (the plane stays in 0..7).
            const double below = 9.0 * 8.0 * (0.3 * 4.5 + 0.2 * 4.0 + 1.55);
            const double expected = sign > 0 ? below : 9.0 * 8.0 * 7.0 - below;
            EXPECT_NEAR(measure::enclosed_volume(mesh, v, 0.0f), expected, 1e-5 * expected) << method_name(m);
            if (cuts_tetrahedra(m)) {
                EXPECT_NEAR(reference::tetrahedral_volume(v, 0.0f, m), expected, 1e-5 * expected);
            }
        }
}

TEST(MeasureVolume, AnOpenEdgeInsideTheBoxIsAHole) {
    Mesh cube = unit_cube();
    cube.indices.resize(cube.indices.size() - 3);
    try {
        measure::enclosed_volume(cube, {glm::dvec3(-1.0), glm::dvec3(3.0)}, false);
        FAIL() << "no error";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("hole"), std::string::npos) << e.what();
    }
}

// The edges off the box are matched by a hash sum, not a table: a mesh open
// anywhere off the box, or with a triangle turned the wrong way (its edges run
// twice in one direction), must still be refused, on big meshes too.
TEST(MeasureVolume, AnyUnmatchedEdgeOffTheBoxIsAHole) {
    const Volume v = objects::sample_object(objects::parse_object("sphere:r=12"), {32, 32, 32});
    const Mesh sphere = reference::extract(v, 0.0f, Method::mt6);
    EXPECT_NO_THROW(measure::enclosed_volume(sphere, v, 0.0f));
    for (std::size_t t : {std::size_t(0), sphere.triangle_count() / 2, sphere.triangle_count() - 1}) {
        Mesh flipped = sphere, holed = sphere;
        std::swap(flipped.indices[3 * t + 1], flipped.indices[3 * t + 2]);
        holed.indices.erase(holed.indices.begin() + std::ptrdiff_t(3 * t), holed.indices.begin() + std::ptrdiff_t(3 * t + 3));
        for (const Mesh* m : {&flipped, &holed}) {
            try {
                measure::enclosed_volume(*m, v, 0.0f);
                ADD_FAILURE() << "no error, triangle " << t;
            } catch (const Error& e) {
                EXPECT_NE(std::string(e.what()).find("hole"), std::string::npos) << e.what();
            }
        }
    }
}

TEST(MeasureEdgeCounts, CountBoundaryNonManifoldAndMisorientedEdgesApart) {
    const Mesh cube = unit_cube();
    measure::EdgeCounts c = measure::edge_counts(cube);
    EXPECT_EQ(c.edges, 18u);  // 12 cube edges and 6 face diagonals
    EXPECT_TRUE(c.closed());
    EXPECT_EQ(c.misoriented, 0u);
    Mesh open = cube;
    open.indices.resize(open.indices.size() - 3);
    c = measure::edge_counts(open);
    EXPECT_EQ(c.boundary, 3u);
    EXPECT_FALSE(c.closed());
    Mesh flipped = cube;
    std::swap(flipped.indices[1], flipped.indices[2]);
    c = measure::edge_counts(flipped);
    EXPECT_TRUE(c.closed());
    EXPECT_EQ(c.misoriented, 3u);
    Mesh fin = cube;  // a third triangle on the diagonal 0-3 of the first face
    fin.positions.push_back(glm::vec3(0.5f, 0.5f, -1.0f));
    fin.normals.push_back(glm::vec3(0.0f));
    fin.indices.insert(fin.indices.end(), {0, 3, 8});
    c = measure::edge_counts(fin);
    EXPECT_EQ(c.nonmanifold, 1u);
    EXPECT_EQ(c.boundary, 2u);
    fin.indices.push_back(99);
    fin.indices.insert(fin.indices.end(), {0, 1});
    EXPECT_THROW(measure::edge_counts(fin), Error);
}

TEST(MeasureVolume, McHasNoTetrahedralVolume) {
    const Volume v = objects::sample_object(objects::parse_object("sphere:r=3"), {10, 10, 10});
    EXPECT_THROW(reference::tetrahedral_volume(v, 0.0f, Method::mc), Error);
}

}  // namespace
}  // namespace vkiso
