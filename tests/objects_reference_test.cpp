// The objects' reference area, volume and objDist: closed forms checked
// against independent numbers, the sombrero's numerics against brute force.
#include <objects/objects.hpp>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

namespace vkiso {
namespace {

constexpr double pi = std::numbers::pi;
using objects::parse_object;
using objects::reference_values;

TEST(ObjectsReferenceValues, ClosedFormsOfSphereCubeAndTorus) {
    const auto s = reference_values(parse_object("sphere"), {64, 64, 64});
    EXPECT_DOUBLE_EQ(s.area, 4 * pi * 625);
    EXPECT_DOUBLE_EQ(s.volume, 4.0 / 3.0 * pi * 15625);
    EXPECT_EQ(s.tolerance, 0.0);
    const auto c = reference_values(parse_object("cube:a=10,b=20,c=30"), {64, 64, 64});
    EXPECT_DOUBLE_EQ(c.area, 2 * (200 + 600 + 300));
    EXPECT_DOUBLE_EQ(c.volume, 6000);
    const auto t = reference_values(parse_object("torus"), {64, 64, 64});
    EXPECT_NEAR(t.area, 4 * pi * pi * 20 * 8, 1e-9);
    EXPECT_NEAR(t.volume, 2 * pi * pi * 20 * 64, 1e-9);
    // noisedsph is measured against its noiseless sphere.
    EXPECT_EQ(reference_values(parse_object("noisedsph"), {64, 64, 64}).volume, s.volume);
}

// csph = box minus ball, the ball reaching 4 past each face: a Monte Carlo
// estimate of the volume and a quadrature of the area (faces outside the
// ball + sphere inside the box) that share no formula with the closed form.
TEST(ObjectsReferenceValues, CsphClosedFormMatchesIndependentEstimates) {
    const auto ref = reference_values(parse_object("csph"), {64, 64, 64});
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(-21.0, 21.0);
    const int n = 2'000'000;
    int inside = 0;
    for (int i = 0; i < n; ++i) inside += glm::length(glm::dvec3(u(rng), u(rng), u(rng))) > 25.0;
    const double volume = 42.0 * 42.0 * 42.0 * inside / n;
    // MC's standard error here is about 0.15 % (this seed is off by 0.098 %): 3 sigma.
    EXPECT_NEAR(ref.volume / volume, 1.0, 5e-3);
    // Area: a face's part outside the ball by a midpoint rule; the sphere's
    // part inside the box by its latitude bands (exact in z, midpoint in angle).
    const int m = 1000;
    double face = 0.0;
    for (int i = 0; i < m; ++i)
        for (int j = 0; j < m; ++j) {
            const double x = -21.0 + 42.0 * (i + 0.5) / m, y = -21.0 + 42.0 * (j + 0.5) / m;
            face += (x * x + y * y + 441.0 > 625.0) ? (42.0 / m) * (42.0 / m) : 0.0;
        }
    double sphere = 0.0;
    for (int i = 0; i < m; ++i)
        for (int j = 0; j < m; ++j) {
            const double z = -25.0 + 50.0 * (i + 0.5) / m, phi = 2 * pi * (j + 0.5) / m;
            const double rho = std::sqrt(625.0 - z * z);
            const glm::dvec3 p(rho * std::cos(phi), rho * std::sin(phi), z);
            const bool in_box = std::abs(p.x) <= 21 && std::abs(p.y) <= 21 && std::abs(p.z) <= 21;
            sphere += in_box ? 2 * pi * 25.0 * (50.0 / m) / m : 0.0;  // dA = r dz dphi
        }
    EXPECT_NEAR(ref.area / (6 * face + sphere), 1.0, 1e-4);  // the quadrature is 9e-6 off
}

TEST(ObjectsReferenceValues, SombreroQuadratureIsWithinItsStatedTolerance) {
    const auto ref = reference_values(parse_object("sombrero"), {64, 64, 64});
    EXPECT_GT(ref.tolerance, 0.0);
    EXPECT_LT(ref.tolerance, 1e-9);
    // Far from the centre the sombrero is nearly the plane y = 0: the volume
    // under it is close to half the box, the area close to the box's floor.
    EXPECT_NEAR(ref.volume / (63.0 * 63.0 * 31.5), 1.0, 0.01);
    EXPECT_GT(ref.area, 63.0 * 63.0);
    EXPECT_LT(ref.area, 1.1 * 63.0 * 63.0);
}

TEST(ObjectsReferenceValues, AnObjectThatDoesNotFitTheGridIsAnError) {
    EXPECT_THROW(reference_values(parse_object("sphere:r=40"), {64, 64, 64}), Error);
    EXPECT_THROW(reference_values(parse_object("torus:c=20,a=42"), {64, 64, 64}), Error);
    EXPECT_THROW(reference_values(parse_object("csph:r=35"), {64, 64, 64}), Error);  // reaches the edges
}

TEST(ObjectsObjDist, IsTheFieldWhereTheFieldIsTheDistance) {
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(-31.0, 31.0);
    for (const char* spec : {"sphere", "cube", "torus"}) {
        const objects::Object o = parse_object(spec);
        for (int i = 0; i < 1000; ++i) {
            const glm::dvec3 p(u(rng), u(rng), u(rng));
            EXPECT_NEAR(objects::surface_distance(o, p), std::abs(o.field(p)), 1e-12) << spec;
        }
    }
}

// Brute force: the nearest of dense points on csph's surface (faces outside
// the ball, sphere inside the box). The exact distance must never exceed it
// and must be within the points' spacing of it.
TEST(ObjectsObjDist, CsphIsTheExactDistanceNotTheField) {
    const objects::Object o = parse_object("csph");
    std::vector<glm::dvec3> surface;
    const int m = 300;
    for (int a = 0; a < 3; ++a)
        for (double side : {-21.0, 21.0})
            for (int i = 0; i <= m; ++i)
                for (int j = 0; j <= m; ++j) {
                    glm::dvec3 p;
                    p[a] = side;
                    p[(a + 1) % 3] = -21.0 + 42.0 * i / m;
                    p[(a + 2) % 3] = -21.0 + 42.0 * j / m;
                    if (glm::length(p) >= 25.0) surface.push_back(p);
                }
    for (int i = 0; i <= m; ++i)
        for (int j = 0; j < 2 * m; ++j) {
            const double theta = pi * i / m, phi = pi * j / m;
            const glm::dvec3 p = 25.0 * glm::dvec3(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta));
            if (std::abs(p.x) <= 21 && std::abs(p.y) <= 21 && std::abs(p.z) <= 21) surface.push_back(p);
        }
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(-26.0, 26.0);
    int field_differs = 0;
    for (int q = 0; q < 300; ++q) {
        glm::dvec3 p(u(rng), u(rng), u(rng));
        if (q % 3 == 0) p = glm::normalize(glm::dvec3(0.3, 0.2, 1.0)) * 24.0 + glm::dvec3(u(rng), u(rng), u(rng)) * 0.1;
        double brute = INFINITY;
        for (const glm::dvec3& s : surface) brute = std::min(brute, glm::length(p - s));
        const double exact = objects::surface_distance(o, p);
        EXPECT_LE(exact, brute + 1e-9);
        EXPECT_GT(exact, brute - 0.25);  // the points lie 0.14 apart on the faces, 0.26 on the sphere
        field_differs += std::abs(std::abs(o.field(p)) - exact) > 0.5;
    }
    EXPECT_GT(field_differs, 0);  // near the rims |field| is not the distance
}

// Brute force for the sombrero: a dense grid over the disc the closest point
// must lie in, then Newton-free polishing by shrinking pattern search.
TEST(ObjectsObjDist, SombreroClosestPointMatchesABruteForceSearch) {
    const objects::Object o = parse_object("sombrero");
    const double a = 12, b = 0.25, c = 3;
    auto h = [&](double x, double z) { return a * std::cos(b * (x * x + z * z)) / (c + x * x + z * z); };
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(-30.0, 30.0), off(-2.0, 2.0);
    for (int q = 0; q < 150; ++q) {
        double px = u(rng), pz = u(rng);
        if (q % 2) px *= 0.1, pz *= 0.1;  // near the crown, where it bends hardest
        const glm::dvec3 p(px, h(px, pz) + off(rng), pz);
        const double radius = std::abs(p.y - h(px, pz));
        auto d2 = [&](double x, double z) {
            const double dy = h(x, z) - p.y;
            return (x - px) * (x - px) + dy * dy + (z - pz) * (z - pz);
        };
        double bx = px, bz = pz, best = d2(px, pz);
        const int n = 160;
        for (int i = -n; i <= n; ++i)
            for (int j = -n; j <= n; ++j) {
                const double x = px + radius * i / n, z = pz + radius * j / n;
                if (d2(x, z) < best) best = d2(x, z), bx = x, bz = z;
            }
        for (double step = radius / n; step > 1e-13; step *= 0.5)
            for (bool moved = true; moved;) {
                moved = false;
                for (const auto& [dx, dz] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}, {1, 1}, {-1, -1}, {1, -1}, {-1, 1}})
                    if (d2(bx + dx * step, bz + dz * step) < best)
                        best = d2(bx + dx * step, bz + dz * step), bx += dx * step, bz += dz * step, moved = true;
            }
        EXPECT_NEAR(objects::surface_distance(o, p), std::sqrt(best), objects::kSombreroDistanceAccuracy)
            << "point " << p.x << ", " << p.y << ", " << p.z;
    }
}

TEST(ObjectsObjDist, SelfIntersectingTorusIsAnError) {
    EXPECT_THROW(objects::surface_distance(parse_object("torus:c=20,a=42"), glm::dvec3(1.0)), Error);
}

}  // namespace
}  // namespace vkiso
