// Connected components (issue 30): against an independent union-find over
// triangles, and what --largest, --min-component and --fill-cavities keep.
#include "mesh_checks.hpp"

#include <io/volume/volume_readers.hpp>
#include <measure/measure.hpp>
#include <objects/objects.hpp>
#include <reference/reference.hpp>
#include <vkiso/post.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <numeric>

namespace vkiso {
namespace {

Mesh noised_sphere(Method method = Method::mc) {
    const Volume v = objects::sample_object(objects::parse_object("noisedsph"), {64, 64, 64});
    return reference::extract(v, 0.0f, method);
}

// The test's own count: a union-find over triangles, two triangles joined
// when they share a vertex (through the first triangle seen at each vertex).
std::vector<std::size_t> triangle_union_find(const Mesh& m) {
    std::vector<std::size_t> parent(m.triangle_count());
    std::iota(parent.begin(), parent.end(), std::size_t(0));
    std::function<std::size_t(std::size_t)> root = [&](std::size_t t) {
        return parent[t] == t ? t : parent[t] = root(parent[t]);
    };
    std::map<std::uint32_t, std::size_t> first_at;
    for (std::size_t t = 0; t < m.triangle_count(); ++t)
        for (int c = 0; c < 3; ++c) {
            const auto [it, fresh] = first_at.emplace(m.indices[3 * t + c], t);
            if (!fresh) parent[root(t)] = root(it->second);
        }
    std::vector<std::size_t> roots(m.triangle_count());
    for (std::size_t t = 0; t < roots.size(); ++t) roots[t] = root(t);
    return roots;
}

TEST(PostComponents, NoisedSphereMatchesAUnionFindOverTriangles) {
    for (Method method : {Method::mc, Method::mt6, Method::ccl}) {
        const Mesh m = noised_sphere(method);
        const std::vector<std::uint32_t> labels = component_labels(m);
        const std::vector<std::size_t> roots = triangle_union_find(m);
        ASSERT_EQ(labels.size(), roots.size());
        // The same partition: a bijection between labels and roots.
        std::map<std::uint32_t, std::size_t> root_of;
        std::map<std::size_t, std::uint32_t> label_of;
        for (std::size_t t = 0; t < labels.size(); ++t) {
            EXPECT_EQ(root_of.emplace(labels[t], roots[t]).first->second, roots[t]) << t;
            EXPECT_EQ(label_of.emplace(roots[t], labels[t]).first->second, labels[t]) << t;
        }
        EXPECT_GT(root_of.size(), 100u) << "the noised sphere has specks";
        // Numbered by first triangle: a new label is always the next one.
        std::uint32_t next = 0;
        for (std::uint32_t l : labels) {
            ASSERT_LE(l, next);
            if (l == next) ++next;
        }
        const std::vector<Component> list = components(m);
        ASSERT_EQ(list.size(), root_of.size());
        std::size_t total = 0;
        for (std::size_t c = 0; c < list.size(); ++c) {
            EXPECT_EQ(labels[list[c].first_triangle], c);
            if (c > 0) {
                EXPECT_LT(list[c - 1].first_triangle, list[c].first_triangle);
            }
            total += list[c].triangles;
        }
        EXPECT_EQ(total, m.triangle_count());
    }
}

TEST(PostComponents, Ch2AtALowIsoMatchesAUnionFindOverTriangles) {
    // ch2 at iso 20: the head and a few thousand specks of noise around it.
    const Volume v = io::read_volume("/usr/share/mricron/templates/ch2.nii.gz");
    const Mesh m = extract(v, ExtractOptions{Method::mc, 20.0f, "cpu"});
    const std::vector<std::uint32_t> labels = component_labels(m);
    const std::vector<std::size_t> roots = triangle_union_find(m);
    std::map<std::uint32_t, std::size_t> root_of;
    std::map<std::size_t, std::uint32_t> label_of;
    std::size_t mismatches = 0;
    for (std::size_t t = 0; t < labels.size(); ++t) {
        mismatches += root_of.emplace(labels[t], roots[t]).first->second != roots[t];
        mismatches += label_of.emplace(roots[t], labels[t]).first->second != labels[t];
    }
    EXPECT_EQ(mismatches, 0u);
    EXPECT_EQ(root_of.size(), components(m).size());
    EXPECT_GT(root_of.size(), 100u);
    std::printf("ch2 at iso 20 (mc): %zu triangles, %zu components\n", m.triangle_count(), root_of.size());
}

TEST(PostComponents, FiguresOfEachComponentAreMeasuresOwn) {
    const Mesh m = noised_sphere();
    const std::vector<std::uint32_t> labels = component_labels(m);
    const std::vector<Component> list = components(m);
    for (std::size_t c : {std::size_t(0), list.size() / 2, list.size() - 1}) {
        std::vector<std::uint8_t> keep(labels.size());
        for (std::size_t t = 0; t < labels.size(); ++t) keep[t] = labels[t] == c;
        const Mesh part = keep_triangles(m, keep);
        EXPECT_EQ(part.triangle_count(), list[c].triangles);
        EXPECT_EQ(part.vertex_count(), list[c].vertices);
        EXPECT_NEAR(list[c].area, measure::surface_area(part), 1e-9 * list[c].area);
        EXPECT_EQ(list[c].closed, measure::edge_counts(part).closed());
        if (list[c].closed) {
            EXPECT_NEAR(list[c].volume, measure::enclosed_volume(part), 1e-6 * std::abs(list[c].volume) + 1e-9);
        }
        for (const glm::vec3& p : part.positions)
            for (int a = 0; a < 3; ++a) {
                EXPECT_GE(double(p[a]), list[c].lo[a]);
                EXPECT_LE(double(p[a]), list[c].hi[a]);
            }
    }
}

TEST(PostComponents, LargestKeepsTheComponentOfMostArea) {
    const Mesh m = noised_sphere();
    const std::vector<Component> list = components(m);
    const auto best = std::max_element(list.begin(), list.end(), [](const Component& a, const Component& b) { return a.area < b.area; });
    const Mesh largest = keep_largest_component(m);
    EXPECT_EQ(largest.triangle_count(), best->triangles);
    EXPECT_EQ(components(largest).size(), 1u);
    EXPECT_EQ(test::watertight_problem(largest), "");
    EXPECT_NEAR(measure::surface_area(largest), best->area, 1e-9 * best->area);
}

TEST(PostComponents, MinComponentDropsOnlyTheSmallerOnes) {
    const Mesh m = noised_sphere();
    const std::vector<Component> list = components(m);
    for (std::size_t n : {std::size_t(1), std::size_t(8), std::size_t(50), std::size_t(100000)}) {
        const Mesh kept = drop_small_components(m, n);
        const std::size_t expected = std::size_t(std::count_if(list.begin(), list.end(), [&](const Component& c) { return c.triangles >= n; }));
        const std::vector<Component> after = components(kept);
        EXPECT_EQ(after.size(), expected) << n;
        for (const Component& c : after) EXPECT_GE(c.triangles, n);
    }
    EXPECT_EQ(drop_small_components(m, 1), m);  // nothing dropped: the same mesh, bytes and all
}

// A shell (radius 20 outside, a cavity of radius 10 inside), a speck in the
// cavity, and a speck outside the shell.
Volume shell_with_specks() {
    const glm::dvec3 c(31.5), inner(33.0, 31.0, 30.5), outer(58.0, 31.5, 31.5);
    return test::field(64, 64, 64, [&](double i, double j, double k) {
        const glm::dvec3 p(i, j, k);
        const double shell = std::max(glm::length(p - c) - 20.0, 10.0 - glm::length(p - c));
        return float(std::min({shell, glm::length(p - inner) - 3.0, glm::length(p - outer) - 2.5}));
    });
}

TEST(PostComponents, FillCavitiesDropsWhatAClosedComponentEncloses) {
    const Mesh m = reference::extract(shell_with_specks(), 0.0f, Method::mc);
    const std::vector<Component> list = components(m);
    ASSERT_EQ(list.size(), 4u);  // outer wall, cavity wall, speck inside, speck outside
    std::size_t negative = 0;
    for (const Component& c : list) {
        EXPECT_TRUE(c.closed);
        negative += c.volume < 0;  // the cavity's wall faces into the cavity
    }
    EXPECT_EQ(negative, 1u);
    const Mesh filled = fill_cavities(m);
    const std::vector<Component> kept = components(filled);
    ASSERT_EQ(kept.size(), 2u);
    for (const Component& c : kept) EXPECT_GT(c.volume, 0);
    // The outer wall (radius 20) and the outside speck (radius 2.5).
    EXPECT_NEAR(kept[0].volume + kept[1].volume, 4.0 / 3.0 * M_PI * (20.0 * 20 * 20 + 2.5 * 2.5 * 2.5), 0.02 * 4.0 / 3.0 * M_PI * 8000);
    for (const Component& c : kept) EXPECT_TRUE(c.hi.x - c.lo.x > 35 || c.lo.x > 54) << c.lo.x << " " << c.hi.x;
    // Already filled: nothing more goes.
    EXPECT_EQ(fill_cavities(filled), filled);
}

TEST(PostComponents, AnEmptyMeshStaysEmpty) {
    const Mesh empty;
    EXPECT_TRUE(components(empty).empty());
    EXPECT_EQ(keep_largest_component(empty), empty);
    EXPECT_EQ(drop_small_components(empty, 5), empty);
    EXPECT_EQ(fill_cavities(empty), empty);
}

TEST(PostComponents, AnIndexPastTheVerticesIsAnError) {
    Mesh m;
    m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    m.indices = {0, 1, 7};
    EXPECT_THROW(components(m), Error);
    EXPECT_THROW(keep_largest_component(m), Error);
}

}  // namespace
}  // namespace vkiso
