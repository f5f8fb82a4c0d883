#include "triangle_bvh.hpp"

#include "triangle_distance.hpp"

#include <glm/common.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace vkiso::geometry {

namespace {

constexpr std::uint32_t kLeafSize = 4;

struct Item {
    glm::vec3 lo, hi;
    glm::vec3 centre;
    std::uint32_t id;
};

// The squared distance from p to the box, 0 inside it.
double box_distance2(const float lo[3], const float hi[3], const glm::dvec3& p) {
    double d2 = 0.0;
    for (int a = 0; a < 3; ++a) {
        const double below = double(lo[a]) - p[a], above = p[a] - double(hi[a]);
        const double d = below > 0.0 ? below : above > 0.0 ? above : 0.0;
        d2 += d * d;
    }
    return d2;
}

}  // namespace

TriangleBvh::TriangleBvh(const Mesh& mesh) {
    const std::size_t n = mesh.triangle_count();
    if (n == 0) throw Error("mesh has no triangles to measure a distance to");
    std::vector<Item> items(n);
    for (std::size_t t = 0; t < n; ++t) {
        const glm::vec3 a = mesh.positions[mesh.indices[3 * t]], b = mesh.positions[mesh.indices[3 * t + 1]],
                        c = mesh.positions[mesh.indices[3 * t + 2]];
        items[t] = {glm::min(a, glm::min(b, c)), glm::max(a, glm::max(b, c)), (a + b + c) / 3.0f, std::uint32_t(t)};
    }
    nodes_.reserve(2 * n / kLeafSize + 2);
    nodes_.push_back({});
    // Top-down: each node's triangles are items[begin, end); split at the
    // median centroid along the longest axis of the centroids' bounds.
    struct Task {
        std::uint32_t node, begin, end;
    };
    std::vector<Task> stack{{0, 0, std::uint32_t(n)}};
    while (!stack.empty()) {
        const Task task = stack.back();
        stack.pop_back();
        glm::vec3 lo(std::numeric_limits<float>::max()), hi(-std::numeric_limits<float>::max());
        glm::vec3 clo = lo, chi = hi;
        for (std::uint32_t i = task.begin; i < task.end; ++i) {
            lo = glm::min(lo, items[i].lo);
            hi = glm::max(hi, items[i].hi);
            clo = glm::min(clo, items[i].centre);
            chi = glm::max(chi, items[i].centre);
        }
        Node& node = nodes_[task.node];
        for (int a = 0; a < 3; ++a) {
            node.lo[a] = lo[a];
            node.hi[a] = hi[a];
        }
        const std::uint32_t count = task.end - task.begin;
        if (count <= kLeafSize) {
            node.first = task.begin;
            node.count = count;
            continue;
        }
        const glm::vec3 extent = chi - clo;
        const int axis = extent.x >= extent.y && extent.x >= extent.z ? 0 : extent.y >= extent.z ? 1 : 2;
        const std::uint32_t mid = task.begin + count / 2;
        std::nth_element(items.begin() + task.begin, items.begin() + mid, items.begin() + task.end,
                         [axis](const Item& x, const Item& y) {
                             return x.centre[axis] < y.centre[axis] || (x.centre[axis] == y.centre[axis] && x.id < y.id);
                         });
        const std::uint32_t left = std::uint32_t(nodes_.size());
        node.first = left;
        node.count = 0;
        nodes_.push_back({});
        nodes_.push_back({});
        stack.push_back({left + 1, mid, task.end});
        stack.push_back({left, task.begin, mid});
    }
    tri_.resize(n);
    slot_of_.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        const std::size_t t = items[i].id;
        tri_[i] = {mesh.positions[mesh.indices[3 * t]], mesh.positions[mesh.indices[3 * t + 1]],
                   mesh.positions[mesh.indices[3 * t + 2]], items[i].id};
        slot_of_[t] = std::uint32_t(i);
    }
}

double TriangleBvh::triangle_distance2(std::uint32_t slot, const glm::dvec3& p) const {
    const Triangle& t = tri_[slot];
    return squared_distance_to_triangle(p, glm::dvec3(t.a), glm::dvec3(t.b), glm::dvec3(t.c));
}

TriangleBvh::Hit TriangleBvh::nearest(const glm::dvec3& p, std::uint32_t hint) const {
    const std::uint32_t hint_slot = slot_of_[hint < slot_of_.size() ? hint : 0];
    Hit best{triangle_distance2(hint_slot, p), tri_[hint_slot].id};
    // Depth-first, nearer child first, pruning every box no nearer than the
    // best triangle so far. A node is pushed with its box distance so a stale
    // entry is dropped when popped.
    struct Entry {
        std::uint32_t node;
        double d2;
    };
    Entry stack[64];
    int top = 0;
    stack[top++] = {0, box_distance2(nodes_[0].lo, nodes_[0].hi, p)};
    while (top > 0) {
        const Entry e = stack[--top];
        if (e.d2 >= best.squared_distance) continue;
        const Node& node = nodes_[e.node];
        if (node.count > 0) {
            for (std::uint32_t s = node.first; s < node.first + node.count; ++s) {
                const double d2 = triangle_distance2(s, p);
                if (d2 < best.squared_distance || (d2 == best.squared_distance && tri_[s].id < best.triangle))
                    best = {d2, tri_[s].id};
            }
            continue;
        }
        const std::uint32_t l = node.first, r = node.first + 1;
        const double dl = box_distance2(nodes_[l].lo, nodes_[l].hi, p), dr = box_distance2(nodes_[r].lo, nodes_[r].hi, p);
        // Push the farther first so the nearer is searched first.
        if (dl <= dr) {
            if (dr < best.squared_distance) stack[top++] = {r, dr};
            if (dl < best.squared_distance) stack[top++] = {l, dl};
        } else {
            if (dl < best.squared_distance) stack[top++] = {l, dl};
            if (dr < best.squared_distance) stack[top++] = {r, dr};
        }
    }
    return best;
}

bool TriangleBvh::any_within(const glm::dvec3& p, double radius, std::uint32_t& hint) const {
    const double r2 = radius * radius;
    if (hint < slot_of_.size() && triangle_distance2(slot_of_[hint], p) <= r2) return true;
    std::uint32_t stack[64];
    int top = 0;
    stack[top++] = 0;
    while (top > 0) {
        const Node& node = nodes_[stack[--top]];
        if (box_distance2(node.lo, node.hi, p) > r2) continue;
        if (node.count > 0) {
            for (std::uint32_t s = node.first; s < node.first + node.count; ++s)
                if (triangle_distance2(s, p) <= r2) {
                    hint = tri_[s].id;
                    return true;
                }
            continue;
        }
        stack[top++] = node.first + 1;
        stack[top++] = node.first;
    }
    return false;
}

}  // namespace vkiso::geometry
