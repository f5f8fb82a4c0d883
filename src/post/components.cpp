// Connected components of a mesh: a union-find over vertices, joined through
// each triangle's corners (Tarjan's path halving and union by index, so
// every root is its set's smallest vertex and the result does not depend on
// the order of the unions). Components are numbered in the order of their
// first triangles.
#include "graph.hpp"

#include <vkiso/post.hpp>

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace vkiso {

namespace {

constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();

std::uint32_t find(std::vector<std::uint32_t>& parent, std::uint32_t v) {
    while (parent[v] != v) {
        parent[v] = parent[parent[v]];
        v = parent[v];
    }
    return v;
}

void unite(std::vector<std::uint32_t>& parent, std::uint32_t a, std::uint32_t b) {
    a = find(parent, a);
    b = find(parent, b);
    if (a == b) return;
    if (a < b) parent[b] = a;
    else parent[a] = b;
}

glm::dvec3 d(const glm::vec3& p) { return glm::dvec3(p); }

// orient2d of (a, b, q) in the (y, z) plane, exactly antisymmetric in a and b
// (computed from the endpoint with the smaller index), with a zero broken by
// moving q by (eps, eps^2) in (y, z).
int edge_sign(const glm::dvec3& a, std::uint32_t ia, const glm::dvec3& b, std::uint32_t ib, const glm::dvec3& q) {
    const bool swap = ib < ia;
    const glm::dvec3& p0 = swap ? b : a;
    const glm::dvec3& p1 = swap ? a : b;
    const double e = (p1.y - p0.y) * (q.z - p0.z) - (p1.z - p0.z) * (q.y - p0.y);
    int s = e > 0 ? 1 : e < 0 ? -1 : 0;
    if (s == 0) {
        const double dz = p1.z - p0.z, dy = p1.y - p0.y;
        s = dz != 0 ? (dz < 0 ? 1 : -1) : (dy > 0 ? 1 : dy < 0 ? -1 : 0);
    }
    return swap ? -s : s;
}

}  // namespace

std::vector<std::uint32_t> component_labels(const Mesh& mesh) {
    post::check_indices(mesh, "components");
    const std::size_t n = mesh.vertex_count(), tris = mesh.triangle_count();
    std::vector<std::uint32_t> parent(n);
    for (std::size_t v = 0; v < n; ++v) parent[v] = std::uint32_t(v);
    for (std::size_t t = 0; t < tris; ++t) {
        unite(parent, mesh.indices[3 * t], mesh.indices[3 * t + 1]);
        unite(parent, mesh.indices[3 * t], mesh.indices[3 * t + 2]);
    }
    std::vector<std::uint32_t> label_of_root(n, kNone), labels(tris);
    std::uint32_t next = 0;
    for (std::size_t t = 0; t < tris; ++t) {
        const std::uint32_t root = find(parent, mesh.indices[3 * t]);
        if (label_of_root[root] == kNone) label_of_root[root] = next++;
        labels[t] = label_of_root[root];
    }
    return labels;
}

std::vector<Component> components(const Mesh& mesh) {
    const std::vector<std::uint32_t> labels = component_labels(mesh);
    const std::size_t tris = mesh.triangle_count();
    std::uint32_t count = 0;
    for (std::uint32_t l : labels) count = std::max(count, l + 1);
    std::vector<Component> out(count);
    const double inf = std::numeric_limits<double>::infinity();
    for (Component& c : out) c.lo = glm::dvec3(inf), c.hi = glm::dvec3(-inf), c.first_triangle = tris;
    std::vector<std::uint32_t> label_of_vertex(mesh.vertex_count(), kNone);
    for (std::size_t t = 0; t < tris; ++t) {
        Component& c = out[labels[t]];
        if (c.first_triangle == tris) c.first_triangle = t;
        ++c.triangles;
        for (int k = 0; k < 3; ++k) {
            const std::uint32_t v = mesh.indices[3 * t + k];
            if (label_of_vertex[v] == kNone) {
                label_of_vertex[v] = labels[t];
                ++c.vertices;
                c.lo = glm::min(c.lo, d(mesh.positions[v]));
                c.hi = glm::max(c.hi, d(mesh.positions[v]));
            }
        }
    }
    // Area and volume, about each component's corner so the sums keep their digits.
    for (std::size_t t = 0; t < tris; ++t) {
        Component& c = out[labels[t]];
        const glm::dvec3 a = d(mesh.positions[mesh.indices[3 * t]]) - c.lo;
        const glm::dvec3 b = d(mesh.positions[mesh.indices[3 * t + 1]]) - c.lo;
        const glm::dvec3 e = d(mesh.positions[mesh.indices[3 * t + 2]]) - c.lo;
        c.area += 0.5 * glm::length(glm::cross(b - a, e - a));
        c.volume += glm::dot(a, glm::cross(b, e)) / 6.0;
    }
    // Closed: each undirected edge in exactly two triangles. Edges are keyed
    // by their smaller vertex, which belongs to the edge's component.
    const post::Rows around = post::vertex_triangles(mesh);
    std::vector<std::uint8_t> open(count, 0);
    std::vector<std::pair<std::uint32_t, std::uint32_t>> row;  // (other end, uses)
    for (std::size_t v = 0; v < mesh.vertex_count(); ++v) {
        row.clear();
        for (const std::uint32_t* t = around.begin(v); t != around.end(v); ++t) {
            if (t != around.begin(v) && *t == t[-1]) continue;  // listed once per corner: a repeated index
            for (int k = 0; k < 3; ++k) {
                const std::uint32_t a = mesh.indices[3 * *t + k], b = mesh.indices[3 * *t + (k + 1) % 3];
                if (a == b) continue;
                if (std::min(a, b) == v) row.emplace_back(std::max(a, b), 1);
            }
        }
        std::sort(row.begin(), row.end());
        for (std::size_t i = 0; i < row.size();) {
            std::size_t j = i;
            while (j < row.size() && row[j].first == row[i].first) ++j;
            if (j - i != 2) open[labels[around.items[around.start[v]]]] = 1;
            i = j;
        }
    }
    for (std::uint32_t c = 0; c < count; ++c) out[c].closed = !open[c];
    return out;
}

Mesh keep_triangles(const Mesh& mesh, const std::vector<std::uint8_t>& keep) {
    post::check_indices(mesh, "keep_triangles");
    if (keep.size() != mesh.triangle_count())
        throw Error("keep_triangles: " + std::to_string(keep.size()) + " flags for " +
                    std::to_string(mesh.triangle_count()) + " triangles");
    std::vector<std::uint32_t> kept;
    for (std::size_t t = 0; t < keep.size(); ++t)
        if (keep[t]) kept.insert(kept.end(), mesh.indices.begin() + std::ptrdiff_t(3 * t), mesh.indices.begin() + std::ptrdiff_t(3 * t + 3));
    return post::compact(mesh, kept);
}

namespace {

Mesh keep_components(const Mesh& mesh, const std::vector<std::uint32_t>& labels, const std::vector<std::uint8_t>& keep_label) {
    std::vector<std::uint8_t> keep(labels.size());
    for (std::size_t t = 0; t < labels.size(); ++t) keep[t] = keep_label[labels[t]];
    return keep_triangles(mesh, keep);
}

}  // namespace

Mesh keep_largest_component(const Mesh& mesh) {
    // Only the areas: no boxes, volumes or edges (components() would measure them all).
    const std::vector<std::uint32_t> labels = component_labels(mesh);
    std::vector<double> area;
    for (std::size_t t = 0; t < labels.size(); ++t) {
        if (labels[t] >= area.size()) area.resize(labels[t] + 1, 0.0);
        const glm::dvec3 a = d(mesh.positions[mesh.indices[3 * t]]);
        const glm::dvec3 b = d(mesh.positions[mesh.indices[3 * t + 1]]) - a;
        const glm::dvec3 c = d(mesh.positions[mesh.indices[3 * t + 2]]) - a;
        area[labels[t]] += 0.5 * glm::length(glm::cross(b, c));
    }
    if (area.empty()) return mesh;
    std::size_t best = 0;
    for (std::size_t c = 1; c < area.size(); ++c)
        if (area[c] > area[best]) best = c;
    std::vector<std::uint8_t> keep(area.size(), 0);
    keep[best] = 1;
    return keep_components(mesh, labels, keep);
}

Mesh drop_small_components(const Mesh& mesh, std::size_t min_triangles) {
    const std::vector<std::uint32_t> labels = component_labels(mesh);
    std::vector<std::size_t> size;
    for (std::uint32_t l : labels) {
        if (l >= size.size()) size.resize(l + 1, 0);
        ++size[l];
    }
    std::vector<std::uint8_t> keep(size.size());
    for (std::size_t c = 0; c < size.size(); ++c) keep[c] = size[c] >= min_triangles;
    return keep_components(mesh, labels, keep);
}

Mesh fill_cavities(const Mesh& mesh) {
    const std::vector<Component> list = components(mesh);
    const std::vector<std::uint32_t> labels = component_labels(mesh);
    const std::size_t count = list.size();
    // The tests: for each closed component A, the components B whose box lies
    // inside A's, each with its point.
    struct Test {
        std::uint32_t component;
        glm::dvec3 q;
        int crossings = 0;
    };
    std::vector<std::vector<Test>> tests(count);
    const double inf = std::numeric_limits<double>::infinity();
    auto inside_box = [](const Component& in, const Component& out) {
        return in.lo.x >= out.lo.x && in.lo.y >= out.lo.y && in.lo.z >= out.lo.z && in.hi.x <= out.hi.x &&
               in.hi.y <= out.hi.y && in.hi.z <= out.hi.z;
    };
    // Candidate containers: the closed components whose box holds B's,
    // found through a bounding-volume hierarchy over the closed components'
    // boxes (sorted along the longest axis and halved), so a mesh of many
    // small components costs n log n box tests, not n^2.
    std::vector<std::uint32_t> closed;
    for (std::uint32_t c = 0; c < count; ++c)
        if (list[c].closed) closed.push_back(c);
    struct Node {
        glm::dvec3 lo, hi;
        std::uint32_t begin, end;  // a leaf's range of `closed`; children at 2i+1, 2i+2 by index
        std::int32_t left = -1, right = -1;
    };
    std::vector<Node> nodes;
    auto build = [&](auto&& self, std::uint32_t b, std::uint32_t e) -> std::int32_t {
        Node n{glm::dvec3(inf), glm::dvec3(-inf), b, e};
        for (std::uint32_t i = b; i < e; ++i) n.lo = glm::min(n.lo, list[closed[i]].lo), n.hi = glm::max(n.hi, list[closed[i]].hi);
        const std::int32_t at = std::int32_t(nodes.size());
        nodes.push_back(n);
        if (e - b > 8) {
            const glm::dvec3 size = n.hi - n.lo;
            const int axis = size.x >= size.y && size.x >= size.z ? 0 : size.y >= size.z ? 1 : 2;
            const std::uint32_t mid = b + (e - b) / 2;
            std::nth_element(closed.begin() + b, closed.begin() + mid, closed.begin() + e, [&](std::uint32_t x, std::uint32_t y) {
                const double cx = list[x].lo[axis] + list[x].hi[axis], cy = list[y].lo[axis] + list[y].hi[axis];
                return cx != cy ? cx < cy : x < y;
            });
            const std::int32_t l = self(self, b, mid), r = self(self, mid, e);
            nodes[std::size_t(at)].left = l, nodes[std::size_t(at)].right = r;
        }
        return at;
    };
    if (!closed.empty()) build(build, 0, std::uint32_t(closed.size()));
    std::vector<std::int32_t> stack;
    for (std::uint32_t b = 0; b < count && !closed.empty(); ++b) {
        const glm::dvec3 q = d(mesh.positions[mesh.indices[3 * list[b].first_triangle]]);
        stack.assign(1, 0);
        while (!stack.empty()) {
            const Node& n = nodes[std::size_t(stack.back())];
            stack.pop_back();
            Component box;
            box.lo = n.lo, box.hi = n.hi;
            if (!inside_box(list[b], box)) continue;
            if (n.left >= 0) {
                stack.push_back(n.left);
                stack.push_back(n.right);
                continue;
            }
            for (std::uint32_t i = n.begin; i < n.end; ++i) {
                const std::uint32_t a = closed[i];
                if (a != b && inside_box(list[b], list[a])) tests[a].push_back({b, q});
            }
        }
    }
    // Triangles by component (a counting sort keeps their order).
    std::vector<std::size_t> start(count + 1, 0);
    for (std::uint32_t l : labels) ++start[l + 1];
    for (std::size_t c = 0; c < count; ++c) start[c + 1] += start[c];
    std::vector<std::uint32_t> by_component(labels.size());
    {
        std::vector<std::size_t> fill(start.begin(), start.end() - 1);
        for (std::size_t t = 0; t < labels.size(); ++t) by_component[fill[labels[t]]++] = std::uint32_t(t);
    }
    std::vector<std::uint8_t> enclosed(count, 0);
    for (std::uint32_t a = 0; a < count; ++a) {
        std::vector<Test>& ts = tests[a];
        if (ts.empty()) continue;
        // Bin the test points on a (y, z) grid over A's box, so each triangle
        // meets only the points its (y, z) box covers.
        const Component& A = list[a];
        const std::size_t g = std::clamp<std::size_t>(std::size_t(std::ceil(std::sqrt(double(ts.size())))), 1, 1024);
        const double y0 = A.lo.y, z0 = A.lo.z;
        const double sy = (A.hi.y - A.lo.y) > 0 ? double(g) / (A.hi.y - A.lo.y) : 0.0;
        const double sz = (A.hi.z - A.lo.z) > 0 ? double(g) / (A.hi.z - A.lo.z) : 0.0;
        auto cell = [&](double v, double v0, double s) {
            return std::min<std::size_t>(g - 1, std::size_t(std::max(0.0, (v - v0) * s)));
        };
        std::vector<std::vector<std::uint32_t>> bins(g * g);
        for (std::uint32_t i = 0; i < ts.size(); ++i) bins[cell(ts[i].q.y, y0, sy) * g + cell(ts[i].q.z, z0, sz)].push_back(i);
        for (std::size_t k = start[a]; k < start[a + 1]; ++k) {
            const std::uint32_t t = by_component[k];
            const std::uint32_t i0 = mesh.indices[3 * t], i1 = mesh.indices[3 * t + 1], i2 = mesh.indices[3 * t + 2];
            const glm::dvec3 p0 = d(mesh.positions[i0]), p1 = d(mesh.positions[i1]), p2 = d(mesh.positions[i2]);
            const std::size_t ya = cell(std::min({p0.y, p1.y, p2.y}), y0, sy), yb = cell(std::max({p0.y, p1.y, p2.y}), y0, sy);
            const std::size_t za = cell(std::min({p0.z, p1.z, p2.z}), z0, sz), zb = cell(std::max({p0.z, p1.z, p2.z}), z0, sz);
            for (std::size_t y = ya; y <= yb; ++y)
                for (std::size_t z = za; z <= zb; ++z)
                    for (std::uint32_t i : bins[y * g + z]) {
                        Test& test = ts[i];
                        const glm::dvec3& q = test.q;
                        const int s0 = edge_sign(p1, i1, p2, i2, q), s1 = edge_sign(p2, i2, p0, i0, q),
                                  s2 = edge_sign(p0, i0, p1, i1, q);
                        if (s0 == 0 || s0 != s1 || s1 != s2) continue;
                        // Where the ray meets the triangle's plane, by the
                        // (y, z) barycentric weights.
                        auto area2 = [&](const glm::dvec3& u, const glm::dvec3& v) {
                            return (v.y - u.y) * (q.z - u.z) - (v.z - u.z) * (q.y - u.y);
                        };
                        const double w0 = area2(p1, p2), w1 = area2(p2, p0), w2 = area2(p0, p1);
                        const double sum = w0 + w1 + w2;
                        if (sum == 0) continue;
                        const double x = (w0 * p0.x + w1 * p1.x + w2 * p2.x) / sum;
                        if (x > q.x) ++test.crossings;
                    }
        }
        for (const Test& test : ts)
            if (test.crossings % 2 == 1) enclosed[test.component] = 1;
    }
    std::vector<std::uint8_t> keep(count);
    for (std::size_t c = 0; c < count; ++c) keep[c] = !enclosed[c];
    return keep_components(mesh, labels, keep);
}

}  // namespace vkiso
