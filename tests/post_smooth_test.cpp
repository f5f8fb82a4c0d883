// Smoothing (issue 30): Taubin keeps the sphere's volume and brings it
// nearer the exact sphere; the cube's edges move within the bound; grid
// faces are kept; normals come from the surface; the bytes do not depend on
// the thread count.
#include "mesh_checks.hpp"

#include <measure/measure.hpp>
#include <objects/objects.hpp>
#include <reference/reference.hpp>
#include <vkiso/post.hpp>

#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <set>

namespace vkiso {
namespace {

struct Sampled {
    objects::Object object;
    Volume volume;
    Mesh mesh;
};

Sampled sampled(const char* spec, Method method = Method::mc, std::size_t n = 64) {
    Sampled s{objects::parse_object(spec), {}, {}};
    s.volume = objects::sample_object(s.object, {n, n, n});
    s.mesh = reference::extract(s.volume, 0.0f, method);
    return s;
}

double p_err(const Sampled& s, const Mesh& m) {
    const glm::dvec3 centre = objects::grid_centre({s.volume.nx, s.volume.ny, s.volume.nz});
    return measure::position_error(m, [&](const glm::dvec3& p) { return objects::surface_distance(s.object, p - centre); });
}

TEST(PostSmooth, TaubinKeepsTheSpheresVolumeAndLowersItsPositionError) {
    for (Method method : {Method::mc, Method::mt6, Method::ccl}) {
        const Sampled s = sampled("sphere", method);
        const GridFaces faces = grid_faces(s.volume);
        for (unsigned n : {5u, 10u, 20u}) {
            Mesh m = s.mesh;
            smooth_taubin(m, TaubinOptions{n}, &faces);
            const double v0 = measure::enclosed_volume(s.mesh), v1 = measure::enclosed_volume(m);
            const double e0 = p_err(s, s.mesh), e1 = p_err(s, m);
            std::printf("%s Taubin %u: volume %+.4f %%, P_ERR %.5f -> %.5f\n", std::string(method_name(method)).c_str(), n,
                        100 * (v1 - v0) / v0, e0, e1);
            EXPECT_LE(std::abs(v1 - v0), 0.005 * v0);
            EXPECT_LT(e1, e0);
            EXPECT_EQ(test::watertight_problem(m), "");
        }
    }
}

TEST(PostSmooth, WindowedSincKeepsTheSpheresVolumeAndLowersItsPositionError) {
    for (Method method : {Method::mc, Method::ccl}) {
        const Sampled s = sampled("sphere", method);
        for (unsigned n : {10u, 20u}) {
            Mesh m = s.mesh;
            smooth_windowed_sinc(m, SincOptions{n});
            const double v0 = measure::enclosed_volume(s.mesh), v1 = measure::enclosed_volume(m);
            const double e0 = p_err(s, s.mesh), e1 = p_err(s, m);
            std::printf("%s sinc %u: volume %+.4f %%, P_ERR %.5f -> %.5f\n", std::string(method_name(method)).c_str(), n,
                        100 * (v1 - v0) / v0, e0, e1);
            EXPECT_LE(std::abs(v1 - v0), 0.005 * v0);
            EXPECT_LT(e1, e0);
        }
    }
}

// The smoothing's bound: a step moves a vertex by |factor| times its
// umbrella vector, which is no longer than the longest edge l. In one
// iteration the lambda step moves each vertex by at most lambda * l, so edges
// grow to at most (1 + 2 lambda) l, and the mu step moves it by at most
// |mu| (1 + 2 lambda) l. Summed over the iterations, with l measured after
// each, that bounds every vertex's displacement. The test checks it, and the
// figure docs/postprocess.md states for the cube's edges and corners (10
// iterations, mc, 64^3: at most 0.6 cells; measured 0.37).
TEST(PostSmooth, TaubinMovesTheCubesEdgesNoMoreThanItsBound) {
    const Sampled s = sampled("cube");
    const double mu = taubin_mu(0.5, 0.1);
    auto longest_edge = [](const Mesh& m) {
        double most = 0;
        for (std::size_t t = 0; t < m.triangle_count(); ++t)
            for (int c = 0; c < 3; ++c)
                most = std::max(most, double(glm::length(m.positions[m.indices[3 * t + c]] - m.positions[m.indices[3 * t + (c + 1) % 3]])));
        return most;
    };
    const unsigned n = 10;
    double bound = 0, edge = longest_edge(s.mesh);
    Mesh step = s.mesh;
    for (unsigned i = 0; i < n; ++i) {
        bound += (0.5 + std::abs(mu) * (1 + 2 * 0.5)) * edge;
        smooth_taubin(step, TaubinOptions{1});
        edge = longest_edge(step);
    }
    Mesh m = s.mesh;
    smooth_taubin(m, TaubinOptions{n});
    double most = 0, most_on_edges = 0;
    const double half = 21.0, c = 31.5;  // the cube: a = 42, centred
    for (std::size_t v = 0; v < m.vertex_count(); ++v) {
        const double moved = glm::length(glm::dvec3(m.positions[v]) - glm::dvec3(s.mesh.positions[v]));
        most = std::max(most, moved);
        // Near two faces at once: on or by an edge of the cube.
        int near = 0;
        for (int a = 0; a < 3; ++a) near += std::abs(std::abs(double(s.mesh.positions[v][a]) - c) - half) < 1.0;
        if (near >= 2) most_on_edges = std::max(most_on_edges, moved);
    }
    std::printf("cube, Taubin %u: the most a vertex moved %.4f, on the edges %.4f; bound %.4f\n", n, most, most_on_edges, bound);
    EXPECT_LE(most, bound);
    EXPECT_LE(most_on_edges, 0.6);
    // Flat faces stay flat: a vertex 3 cells or more from the cube's edges
    // moves off its face by less than 0.01 cells (the low-pass is not exact).
    for (std::size_t v = 0; v < m.vertex_count(); ++v) {
        int on = -1, near = 0;
        for (int a = 0; a < 3; ++a) {
            const double off = std::abs(std::abs(double(s.mesh.positions[v][a]) - c) - half);
            if (off < 1e-6) on = a;
            near += off < 3.0;
        }
        if (on >= 0 && near == 1) {
            EXPECT_NEAR(m.positions[v][on], s.mesh.positions[v][on], 0.01) << v;
        }
    }
}

TEST(PostSmooth, VerticesOnTheGridsFacesStayOnThem) {
    // The sombrero leaves the grid through four of its faces.
    for (Method method : {Method::mc, Method::mt5, Method::ccl}) {
        const Sampled s = sampled("sombrero", method, 40);
        const GridFaces faces = grid_faces(s.volume);
        const measure::Box box = measure::grid_box(s.volume);
        auto on_faces = [&](const Mesh& m) {
            std::vector<int> bits(m.vertex_count(), 0);
            for (std::size_t v = 0; v < bits.size(); ++v)
                for (int a = 0; a < 3; ++a)
                    bits[v] |= (m.positions[v][a] == float(box.lo[a]) ? 1 : 0) << (2 * a) |
                               (m.positions[v][a] == float(box.hi[a]) ? 1 : 0) << (2 * a + 1);
            return bits;
        };
        const std::vector<int> before = on_faces(s.mesh);
        ASSERT_GT(std::count_if(before.begin(), before.end(), [](int b) { return b != 0; }), 50);
        for (int sinc = 0; sinc < 2; ++sinc) {
            Mesh m = s.mesh;
            if (sinc) smooth_windowed_sinc(m, SincOptions{20}, &faces);
            else smooth_taubin(m, TaubinOptions{20}, &faces);
            EXPECT_EQ(on_faces(m), before);
            EXPECT_NE(m.positions, s.mesh.positions);
            // Still open only on the box: closed against it as before.
            const double v0 = measure::enclosed_volume(s.mesh, box, true), v1 = measure::enclosed_volume(m, box, true);
            EXPECT_NEAR(v1, v0, 0.01 * v0);
            EXPECT_EQ(measure::edge_counts(m).boundary, measure::edge_counts(s.mesh).boundary);
        }
    }
}

TEST(PostSmooth, NormalsAreTheSmoothedSurfacesAreaWeightedNormals) {
    const Sampled s = sampled("torus", Method::mt6);
    Mesh m = s.mesh;
    smooth_windowed_sinc(m, SincOptions{15});
    // The test's own sum of cross products, in double, per vertex.
    std::vector<glm::dvec3> sum(m.vertex_count(), glm::dvec3(0.0));
    for (std::size_t t = 0; t < m.triangle_count(); ++t) {
        const glm::dvec3 a(m.positions[m.indices[3 * t]]), b(m.positions[m.indices[3 * t + 1]]), c(m.positions[m.indices[3 * t + 2]]);
        const glm::dvec3 n = glm::cross(b - a, c - a);
        for (int k = 0; k < 3; ++k) sum[m.indices[3 * t + k]] += n;
    }
    ASSERT_EQ(m.normals.size(), m.vertex_count());
    for (std::size_t v = 0; v < m.vertex_count(); ++v) {
        const glm::dvec3 expected = glm::normalize(sum[v]);
        EXPECT_NEAR(glm::length(glm::dvec3(m.normals[v]) - expected), 0.0, 1e-5) << v;
        // Wound as the mesh is: outward for the paper's objects, as the gradient's.
        EXPECT_GT(glm::dot(glm::dvec3(m.normals[v]), glm::dvec3(s.mesh.normals[v])), 0.5) << v;
    }
}

TEST(PostSmooth, TheBytesDoNotDependOnTheThreadCount) {
    const Sampled s = sampled("noisedsph", Method::ccl);
    const GridFaces faces = grid_faces(s.volume);
    for (int sinc = 0; sinc < 2; ++sinc) {
        Mesh one = s.mesh, many = s.mesh;
        if (sinc) {
            smooth_windowed_sinc(one, SincOptions{12, 0.1, 1}, &faces);
            smooth_windowed_sinc(many, SincOptions{12, 0.1, 7}, &faces);
        } else {
            smooth_taubin(one, TaubinOptions{12, 0.5, 0.1, 1}, &faces);
            smooth_taubin(many, TaubinOptions{12, 0.5, 0.1, 7}, &faces);
        }
        ASSERT_EQ(one.positions.size(), many.positions.size());
        EXPECT_EQ(std::memcmp(one.positions.data(), many.positions.data(), one.positions.size() * sizeof(glm::vec3)), 0);
        EXPECT_EQ(std::memcmp(one.normals.data(), many.normals.data(), one.normals.size() * sizeof(glm::vec3)), 0);
        EXPECT_EQ(one.indices, s.mesh.indices);  // smoothing moves vertices only
    }
}

TEST(PostSmooth, OptionsOutOfRangeAreErrors) {
    Mesh m = sampled("sphere:r=5", Method::mc, 16).mesh;
    EXPECT_THROW(smooth_taubin(m, TaubinOptions{3, 1.5}), Error);
    EXPECT_THROW(smooth_taubin(m, TaubinOptions{3, 0.5, 2.5}), Error);
    EXPECT_THROW(smooth_windowed_sinc(m, SincOptions{3, 2.0}), Error);
    EXPECT_THROW(smooth_windowed_sinc(m, SincOptions{3, 0.0}), Error);
    const Mesh before = m;
    smooth_taubin(m, TaubinOptions{0});
    EXPECT_EQ(m, before);  // no iterations: nothing
}

}  // namespace
}  // namespace vkiso
