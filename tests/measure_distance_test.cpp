// Hausdorff and RMS the way Metro computes them, on an exact distance found
// through a bounding-volume hierarchy.
#include "mesh_checks.hpp"

#include <geometry/triangle_bvh.hpp>
#include <geometry/triangle_distance.hpp>
#include <measure/measure.hpp>
#include <objects/objects.hpp>
#include <reference/reference.hpp>

#include <glm/geometric.hpp>
#include <glm/common.hpp>
#include <glm/vec2.hpp>
#include <glm/vec4.hpp>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <thread>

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
    EXPECT_DOUBLE_EQ(geometry::squared_distance_to_triangle({1, 1, 2}, a, b, c), 4.0);           // above the face
    EXPECT_DOUBLE_EQ(geometry::squared_distance_to_triangle({-1, -1, 0}, a, b, c), 2.0);         // vertex a
    EXPECT_DOUBLE_EQ(geometry::squared_distance_to_triangle({2, -3, 4}, a, b, c), 25.0);         // edge ab
    EXPECT_DOUBLE_EQ(geometry::squared_distance_to_triangle({5, 0, 0}, a, b, c), 1.0);           // vertex b
    // edge bc: the line 3x + 4y = 12; (4, 3, 0) is 12/5 from it.
    EXPECT_NEAR(geometry::squared_distance_to_triangle({4, 3, 0}, a, b, c), 144.0 / 25.0, 1e-12);
    // A triangle of zero area is a segment.
    EXPECT_DOUBLE_EQ(geometry::squared_distance_to_triangle({2, 1, 0}, a, b, b), 1.0);
    EXPECT_DOUBLE_EQ(geometry::squared_distance_to_triangle({6, 0, 0}, a, b, 0.5 * (a + b)), 4.0);
}

// Independent of the code under test: the distance to a segment, in long double.
double segment_distance(const glm::dvec3& p, const glm::dvec3& a, const glm::dvec3& b) {
    long double ab[3], ap[3], len2 = 0, dot = 0;
    for (int i = 0; i < 3; ++i) {
        ab[i] = (long double)b[i] - a[i], ap[i] = (long double)p[i] - a[i];
        len2 += ab[i] * ab[i], dot += ab[i] * ap[i];
    }
    const long double t = len2 > 0 ? std::clamp(dot / len2, 0.0L, 1.0L) : 0.0L;
    long double d2 = 0;
    for (int i = 0; i < 3; ++i) d2 += (ap[i] - t * ab[i]) * (ap[i] - t * ab[i]);
    return double(std::sqrt(d2));
}

double edges_distance(const glm::dvec3& p, const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c) {
    return std::min({segment_distance(p, a, b), segment_distance(p, b, c), segment_distance(p, c, a)});
}

// A triangle of zero area is a segment or a point, whichever corners are
// equal or collinear: its distance is that of its nearest edge.
TEST(MeasureTriangleDistance, FlatTrianglesAreTheirSegmentOrPoint) {
    std::mt19937 rng(17);
    std::uniform_real_distribution<double> u(-10.0, 10.0), t(-1.0, 2.0);
    for (int q = 0; q < 20000; ++q) {
        const glm::dvec3 p(u(rng), u(rng), u(rng)), a(u(rng), u(rng), u(rng)), b(u(rng), u(rng), u(rng));
        glm::dvec3 c(u(rng), u(rng), u(rng));
        glm::dvec3 tri[3];
        switch (q % 5) {
            case 0: tri[0] = a, tri[1] = a, tri[2] = c; break;  // a == b
            case 1: tri[0] = a, tri[1] = b, tri[2] = a; break;  // a == c
            case 2: tri[0] = a, tri[1] = b, tri[2] = b; break;  // b == c
            case 3: tri[0] = a, tri[1] = a, tri[2] = a; break;  // a point
            default: {                                          // collinear, in any order
                const glm::dvec3 d = glm::round(b - a);         // integer steps: exactly collinear
                tri[0] = a, tri[1] = a + d, tri[2] = a + std::round(4 * t(rng)) * d;
                std::shuffle(tri, tri + 3, rng);
            }
        }
        const double got = std::sqrt(geometry::squared_distance_to_triangle(p, tri[0], tri[1], tri[2]));
        const double want = edges_distance(p, tri[0], tri[1], tri[2]);
        ASSERT_TRUE(std::isfinite(got)) << "case " << q;
        ASSERT_NEAR(got, want, 1e-12 * (1 + want)) << "case " << q;
    }
}

// Nearly collinear triangles, from a tenth of a unit down to 1e-15 wide,
// against the exact distance computed where it is easy: in the triangle's own
// plane z = 0 with its longest edge on the x axis, then the whole picture
// rotated and moved (which changes distances by rounding only).
TEST(MeasureTriangleDistance, ThinTrianglesMatchTheDistanceInTheirOwnPlane) {
    std::mt19937 rng(23);
    std::uniform_real_distribution<double> u(-1.0, 1.0), len(1.0, 10.0), exponent(-15.0, -1.0);
    for (int q = 0; q < 20000; ++q) {
        const double L = len(rng), h = L * std::pow(10.0, exponent(rng)), x = L * (0.5 + 0.5 * u(rng));
        const glm::dvec2 a2(0, 0), b2(L, 0), c2(x, h);
        const glm::dvec3 pl(x + 1.5 * L * u(rng), h * (0.5 + 2 * u(rng)) + (q % 3 ? 0.0 : u(rng)), 2 * u(rng));
        // In the plane: inside the triangle (0 <= y, left of b->c and c->a) or the nearest edge.
        auto side = [](glm::dvec2 s, glm::dvec2 e, glm::dvec2 r) { return (e.x - s.x) * (r.y - s.y) - (e.y - s.y) * (r.x - s.x); };
        const glm::dvec2 r(pl.x, pl.y);
        const bool inside = r.y >= 0 && side(b2, c2, r) >= 0 && side(c2, a2, r) >= 0;
        const glm::dvec3 a3(a2, 0), b3(b2, 0), c3(c2, 0), r3(r, 0);
        const double in_plane = inside ? 0.0 : edges_distance(r3, a3, b3, c3);
        const double want = std::sqrt(in_plane * in_plane + pl.z * pl.z);
        // A random rotation (unit quaternion) and shift.
        glm::dvec4 qt(u(rng), u(rng), u(rng), u(rng));
        qt /= std::sqrt(glm::dot(qt, qt));
        auto rot = [&](const glm::dvec3& v) {
            const glm::dvec3 w(qt.x, qt.y, qt.z);
            const glm::dvec3 t = 2.0 * glm::cross(w, v);
            return v + qt.w * t + glm::cross(w, t) + glm::dvec3(3, -2, 5);
        };
        const double got = std::sqrt(geometry::squared_distance_to_triangle(rot(pl), rot(a3), rot(b3), rot(c3)));
        // 1e-8 of the size is the stated accuracy for triangles thinner than 1e-4.
        ASSERT_NEAR(got, want, 1e-8 * L) << "case " << q << ": length " << L << ", width " << h;
    }
}

TEST(MeasureBvh, NearestAgreesWithBruteForceOnRandomMeshesAndPoints) {
    for (std::uint32_t seed = 1; seed <= 4; ++seed) {
        const Mesh mesh = random_soup(seed, 300 * seed);
        const geometry::TriangleBvh bvh(mesh);
        std::mt19937 rng(seed + 100);
        std::uniform_real_distribution<double> u(-14.0, 14.0);
        std::uint32_t hint = 0;
        for (int q = 0; q < 500; ++q) {
            const glm::dvec3 p(u(rng), u(rng), u(rng));
            double brute = INFINITY;
            for (std::size_t t = 0; t < mesh.triangle_count(); ++t)
                brute = std::min(brute, geometry::squared_distance_to_triangle(p, glm::dvec3(mesh.positions[3 * t]),
                                                                               glm::dvec3(mesh.positions[3 * t + 1]),
                                                                               glm::dvec3(mesh.positions[3 * t + 2])));
            const geometry::TriangleBvh::Hit hit = bvh.nearest(p, hint);
            ASSERT_EQ(hit.squared_distance, brute) << "seed " << seed << " query " << q;
            hint = q % 3 ? hit.triangle : std::uint32_t(q * 7919 % mesh.triangle_count());  // good and bad hints
        }
    }
}

TEST(MeasureBvh, AnyWithinAnswersAsTheNearestDistanceDoes) {
    for (std::uint32_t seed = 1; seed <= 3; ++seed) {
        const Mesh mesh = random_soup(seed, 300 * seed);
        const geometry::TriangleBvh bvh(mesh);
        std::mt19937 rng(seed + 200);
        std::uniform_real_distribution<double> u(-14.0, 14.0), radius(0.0, 3.0);
        std::uint32_t hint = 0;
        int inside = 0;
        for (int q = 0; q < 1000; ++q) {
            const glm::dvec3 p(u(rng), u(rng), u(rng));
            const double r = radius(rng), d = std::sqrt(bvh.nearest(p).squared_distance);
            if (std::abs(d - r) < 1e-9 * r) continue;  // too close to call in floating point
            const bool within = bvh.any_within(p, r, hint);
            ASSERT_EQ(within, d <= r) << "seed " << seed << " query " << q << ": distance " << d << ", radius " << r;
            inside += within;
            if (within) {  // the hint is a triangle within r
                const std::size_t t = hint;
                ASSERT_LE(geometry::squared_distance_to_triangle(p, glm::dvec3(mesh.positions[mesh.indices[3 * t]]),
                                                                 glm::dvec3(mesh.positions[mesh.indices[3 * t + 1]]),
                                                                 glm::dvec3(mesh.positions[mesh.indices[3 * t + 2]])),
                          r * r * (1 + 1e-12));
            }
        }
        EXPECT_GT(inside, 50);  // both answers are asked
        EXPECT_LT(inside, 950);
    }
}

// Through the hierarchy too: a soup of segments and points (two or three
// equal corners, exactly collinear ones) against the nearest edge by brute force.
TEST(MeasureBvh, NearestOnFlatTrianglesIsTheNearestSegmentOrPoint) {
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> u(-10.0f, 10.0f);
    std::uniform_int_distribution<int> step(-3, 3);
    Mesh m;
    for (int t = 0; t < 600; ++t) {
        const glm::vec3 a(u(rng), u(rng), u(rng)), b(u(rng), u(rng), u(rng));
        const glm::vec3 d(float(step(rng)), float(step(rng)), float(step(rng)));  // exact in float
        const glm::vec3 p[4][3] = {{a, a, b}, {a, b, a}, {a, a, a}, {glm::round(a), glm::round(a) + d, glm::round(a) - 2.0f * d}};
        for (const glm::vec3& q : p[t % 4]) {
            m.indices.push_back(std::uint32_t(m.positions.size()));
            m.positions.push_back(q);
            m.normals.push_back(glm::vec3(0.0f));
        }
    }
    const geometry::TriangleBvh bvh(m);
    std::uniform_real_distribution<double> w(-14.0, 14.0);
    for (int q = 0; q < 500; ++q) {
        const glm::dvec3 p(w(rng), w(rng), w(rng));
        double want = INFINITY;
        for (std::size_t t = 0; t < m.triangle_count(); ++t)
            want = std::min(want, edges_distance(p, glm::dvec3(m.positions[3 * t]), glm::dvec3(m.positions[3 * t + 1]),
                                                 glm::dvec3(m.positions[3 * t + 2])));
        const double got = std::sqrt(bvh.nearest(p, std::uint32_t(q)).squared_distance);
        ASSERT_NEAR(got, want, 1e-12 * (1 + want)) << "query " << q;
    }
}

// Samples equal to the iso make zero-area triangles in vkiso's own meshes;
// the comparison must still measure them (it gave mean NaN).
TEST(MeasureHausdorff, MeshesWithZeroAreaTrianglesCompareFinitely) {
    for (Method method : kAllMethods) {
        Volume v = test::random_field(10, 9, 8, 3);
        for (float& s : v.samples) s = std::round(s);  // -1, 0, 1: many samples on the iso
        const Mesh mesh = reference::extract(v, 0.0f, method);
        const measure::Comparison c = measure::compare(mesh, mesh), d = measure::compare(mesh, drop_degenerate(mesh));
        for (const measure::OneSided* s : {&c.forward, &c.backward, &d.forward, &d.backward})
            EXPECT_TRUE(std::isfinite(s->mean) && std::isfinite(s->rms) && std::isfinite(s->max)) << method_name(method);
        // The same surface, and dropping the zero-area triangles keeps a subset
        // of it (what it removes can be a fin of zero area: d.forward > 0).
        for (const measure::OneSided* s : {&c.forward, &c.backward, &d.backward})
            EXPECT_LT(s->max, 1e-6) << method_name(method);
        EXPECT_GT(c.forward.samples, mesh.triangle_count());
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

// A density that would take days, and more threads than the machine can
// sensibly run, are refused before any work, naming what is wrong (once an
// unbounded run, and "terminate called without an active exception").
TEST(MeasureHausdorff, TooManySamplesOrThreadsAreErrorsBeforeAnyWork) {
    const Mesh a = sphere_mesh(10.0, Method::mc, 32);  // area about 1,250: 1e7 per unit area is 1.2e10 samples
    const auto says = [](const auto& call, const std::string& text) {
        try {
            call();
            ADD_FAILURE() << "no error; expected: " << text;
        } catch (const Error& e) {
            EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
        }
    };
    says([&] { measure::compare(a, a, {1e7, 0}); }, "compare: samples per area 1e+07 asks for 1.2");
    says([&] { measure::compare(a, a, {1e7, 0}); }, "samples of the first mesh");
    says([&] { measure::distance_to(a, [](const glm::dvec3&) { return 0.0; }, 1e7); },
         "distance to the object: samples per area 1e+07");
    says([&] { measure::compare(a, a, {0.0, 30000}); }, "compare: threads 30000: at most");
    says([&] { measure::distance_to(a, [](const glm::dvec3&) { return 0.0; }, 0.0, 30000); }, "threads 30000: at most");
    // At the bound itself: as many threads as it allows run, and give the one-thread figures.
    const unsigned most = 8 * std::max(1u, std::thread::hardware_concurrency());
    EXPECT_EQ(measure::compare(a, a, {0.0, most}).forward.samples, measure::compare(a, a, {0.0, 1}).forward.samples);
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
