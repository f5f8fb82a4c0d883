// Hausdorff and RMS the way Metro computes them, on an exact distance found
// through a bounding-volume hierarchy.
#include <measure/bvh.hpp>
#include <measure/measure.hpp>
#include <measure/triangle_distance.hpp>
#include <objects/objects.hpp>
#include <reference/reference.hpp>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace vkiso {
namespace {

Mesh sphere_mesh(double r, Method m = Method::mc, std::size_t n = 64) {
    const Volume v = objects::sample_object(objects::parse_object("sphere:r=" + std::to_string(r)), {n, n, n});
    return reference::extract(v, 0.0f, m);
}

// Random triangles of all sizes and shapes, some of them degenerate.
Mesh random_soup(std::uint32_t seed, std::size_t triangles) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-10.0f, 10.0f), s(-2.0f, 2.0f);
    Mesh m;
    for (std::size_t t = 0; t < triangles; ++t) {
        const glm::vec3 c(u(rng), u(rng), u(rng));
        glm::vec3 p[3] = {c + glm::vec3(s(rng), s(rng), s(rng)), c + glm::vec3(s(rng), s(rng), s(rng)),
                          c + glm::vec3(s(rng), s(rng), s(rng))};
        if (t % 17 == 0) p[2] = p[1];                       // a segment
        if (t % 29 == 0) p[2] = 0.5f * (p[0] + p[1]);       // collinear
        for (const glm::vec3& q : p) {
            m.indices.push_back(std::uint32_t(m.positions.size()));
            m.positions.push_back(q);
            m.normals.push_back(glm::vec3(0.0f));
        }
    }
    return m;
}

TEST(MeasureTriangleDistance, MatchesTheClosedFormsInEveryRegion) {
    const glm::dvec3 a(0, 0, 0), b(4, 0, 0), c(0, 3, 0);
    EXPECT_DOUBLE_EQ(measure::squared_distance_to_triangle({1, 1, 2}, a, b, c), 4.0);           // above the face
    EXPECT_DOUBLE_EQ(measure::squared_distance_to_triangle({-1, -1, 0}, a, b, c), 2.0);         // vertex a
    EXPECT_DOUBLE_EQ(measure::squared_distance_to_triangle({2, -3, 4}, a, b, c), 25.0);         // edge ab
    EXPECT_DOUBLE_EQ(measure::squared_distance_to_triangle({5, 0, 0}, a, b, c), 1.0);           // vertex b
    // edge bc: the line 3x + 4y = 12; (4, 3, 0) is 12/5 from it.
    EXPECT_NEAR(measure::squared_distance_to_triangle({4, 3, 0}, a, b, c), 144.0 / 25.0, 1e-12);
    // A triangle of zero area is a segment.
    EXPECT_DOUBLE_EQ(measure::squared_distance_to_triangle({2, 1, 0}, a, b, b), 1.0);
    EXPECT_DOUBLE_EQ(measure::squared_distance_to_triangle({6, 0, 0}, a, b, 0.5 * (a + b)), 4.0);
}

TEST(MeasureBvh, NearestAgreesWithBruteForceOnRandomMeshesAndPoints) {
    for (std::uint32_t seed = 1; seed <= 4; ++seed) {
        const Mesh mesh = random_soup(seed, 300 * seed);
        const measure::TriangleBvh bvh(mesh);
        std::mt19937 rng(seed + 100);
        std::uniform_real_distribution<double> u(-14.0, 14.0);
        std::uint32_t hint = 0;
        for (int q = 0; q < 500; ++q) {
            const glm::dvec3 p(u(rng), u(rng), u(rng));
            double brute = INFINITY;
            for (std::size_t t = 0; t < mesh.triangle_count(); ++t)
                brute = std::min(brute, measure::squared_distance_to_triangle(p, glm::dvec3(mesh.positions[3 * t]),
                                                                               glm::dvec3(mesh.positions[3 * t + 1]),
                                                                               glm::dvec3(mesh.positions[3 * t + 2])));
            const measure::TriangleBvh::Hit hit = bvh.nearest(p, hint);
            ASSERT_EQ(hit.squared_distance, brute) << "seed " << seed << " query " << q;
            hint = q % 3 ? hit.triangle : std::uint32_t(q * 7919 % mesh.triangle_count());  // good and bad hints
        }
    }
}

TEST(MeasureHausdorff, AMeshAgainstItselfIsAtDistanceZero) {
    const Mesh mesh = sphere_mesh(10.0, Method::mt5, 32);
    const measure::Comparison c = measure::compare(mesh, mesh);
    // Face samples a + i u + j v are on the triangle up to rounding.
    EXPECT_LT(c.hausdorff, 1e-12);
    EXPECT_LT(c.forward.rms, 1e-12);
    EXPECT_LT(c.backward.mean, 1e-12);
    EXPECT_GT(c.forward.samples, 9 * mesh.triangle_count());
}

TEST(MeasureHausdorff, ConcentricSpheresAreTheRadiusDifferenceApart) {
    const Mesh inner = sphere_mesh(20.0), outer = sphere_mesh(22.5);
    const measure::Comparison c = measure::compare(inner, outer);
    for (const measure::OneSided* s : {&c.forward, &c.backward}) {
        EXPECT_NEAR(s->mean, 2.5, 0.03);
        EXPECT_NEAR(s->rms, 2.5, 0.03);
        EXPECT_NEAR(s->max, 2.5, 0.1);
        EXPECT_GE(s->rms, s->mean);  // RMS = sqrt(sum x^2 / n) >= mean
    }
    EXPECT_EQ(c.hausdorff, std::max(c.forward.max, c.backward.max));
}

// Metro's default: a target of 10 samples per face of the larger mesh, made of
// every vertex, then edge and face samples.
TEST(MeasureHausdorff, SamplesLikeMetro) {
    const Mesh small = sphere_mesh(10.0, Method::mc, 32), large = sphere_mesh(10.0, Method::ccl, 32);
    const measure::Comparison c = measure::compare(small, large);
    const double target = 10.0 * double(large.triangle_count());
    for (const measure::OneSided* s : {&c.forward, &c.backward}) {
        EXPECT_NEAR(double(s->samples) / target, 1.0, 0.05);
        EXPECT_GT(s->edge_samples, 0u);
        EXPECT_GT(s->face_samples, 0u);
        EXPECT_EQ(s->samples, s->vertex_samples + s->edge_samples + s->face_samples);
    }
    EXPECT_EQ(c.forward.vertex_samples, small.vertex_count());
    EXPECT_EQ(c.backward.vertex_samples, large.vertex_count());
    // A density per unit area sets each side's count by its own area (all
    // vertices are sampled whatever the target, so take one well above them).
    const measure::Comparison d = measure::compare(small, large, {50.0, 0});
    EXPECT_NEAR(double(d.forward.samples) / (50.0 * measure::surface_area(small)), 1.0, 0.05);
    // On a fine mesh the edges alone overshoot the target, in Metro as here.
    EXPECT_GE(double(d.backward.samples), 50.0 * measure::surface_area(large));
}

TEST(MeasureHausdorff, ThreadCountDoesNotChangeTheFigures) {
    const Mesh a = sphere_mesh(12.0, Method::mt6, 32), b = sphere_mesh(12.0, Method::ccl, 32);
    const measure::Comparison one = measure::compare(a, b, {0.0, 1}), two = measure::compare(a, b, {0.0, 3});
    EXPECT_EQ(one.hausdorff, two.hausdorff);
    EXPECT_EQ(one.forward.rms, two.forward.rms);
    EXPECT_EQ(one.backward.mean, two.backward.mean);
    EXPECT_GT(one.hausdorff, 0.0);
}

TEST(MeasureHausdorff, AMeshWithNoTrianglesIsAnError) {
    EXPECT_THROW(measure::compare(Mesh{}, sphere_mesh(5.0, Method::mc, 16)), Error);
}

TEST(MeasurePositionError, IsTheMeanDistanceOfTheCentresOfGravity) {
    Mesh m;
    m.positions = {{0, 0, 1}, {3, 0, 1}, {0, 3, 1}, {0, 0, -2}, {3, 0, -2}, {0, 3, -2}};
    m.normals.assign(6, glm::vec3(0.0f));
    m.indices = {0, 1, 2, 3, 4, 5};
    // Distance to the plane z = 0: centres at z = 1 and z = -2.
    EXPECT_DOUBLE_EQ(measure::position_error(m, [](const glm::dvec3& p) { return p.z; }), 1.5);
    EXPECT_EQ(measure::position_error(Mesh{}, [](const glm::dvec3&) { return 1.0; }), 0.0);
}

TEST(MeasureDistanceToObject, IsSmallForAFineSphereMesh) {
    const double r = 25.0;
    const Mesh mesh = sphere_mesh(r, Method::mt6);
    const glm::dvec3 centre(31.5);
    const measure::OneSided s =
        measure::distance_to(mesh, [&](const glm::dvec3& p) { return glm::length(p - centre) - r; });
    EXPECT_GT(s.max, 0.0);
    EXPECT_LT(s.max, 0.05);
    EXPECT_LT(s.rms, 0.01);
    EXPECT_LE(s.mean, s.rms);
}

}  // namespace
}  // namespace vkiso
