// The bounded simplification loop (simplify_within.hpp) around meshoptimizer's
// meshopt_simplify (A. Kapoulkine, zeux/meshoptimizer: edge collapses ordered
// by Garland and Heckbert's quadric error).
#include "simplify_within.hpp"

#include "graph.hpp"

#include <geometry/triangle_bvh.hpp>

#include <meshoptimizer.h>

#include <algorithm>
#include <array>
#include <limits>
#include <memory>
#include <optional>

namespace vkiso::post {

namespace {

// Drops each pair of triangles on the same three vertices wound opposite
// ways (a fold that meshopt_simplify 0.18 leaves where a thin part
// collapsed: two faces back to back, their edges in four triangles). Each
// edge loses two uses, so a closed mesh stays closed. Earlier triangles
// are paired first; the order of the rest is kept.
void drop_folds(std::vector<std::uint32_t>& idx) {
    const std::size_t n = idx.size() / 3;
    struct Key {
        std::uint32_t v[3];
        bool even;  // the winding: an even permutation of the sorted corners
        std::uint32_t t;
    };
    std::vector<Key> keys(n);
    for (std::size_t t = 0; t < n; ++t) {
        std::uint32_t a = idx[3 * t], b = idx[3 * t + 1], c = idx[3 * t + 2];
        bool even = true;
        if (a > b) std::swap(a, b), even = !even;
        if (b > c) std::swap(b, c), even = !even;
        if (a > b) std::swap(a, b), even = !even;
        keys[t] = {{a, b, c}, even, std::uint32_t(t)};
    }
    std::sort(keys.begin(), keys.end(), [](const Key& x, const Key& y) {
        if (x.v[0] != y.v[0]) return x.v[0] < y.v[0];
        if (x.v[1] != y.v[1]) return x.v[1] < y.v[1];
        if (x.v[2] != y.v[2]) return x.v[2] < y.v[2];
        return x.t < y.t;
    });
    std::vector<std::uint8_t> drop(n, 0);
    for (std::size_t i = 0; i < n;) {
        std::size_t j = i;
        while (j < n && std::equal(keys[j].v, keys[j].v + 3, keys[i].v)) ++j;
        // Pair the k-th even with the k-th odd, in triangle order.
        std::vector<std::uint32_t> even, odd;
        for (std::size_t k = i; k < j && j - i > 1; ++k) (keys[k].even ? even : odd).push_back(keys[k].t);
        for (std::size_t k = 0; k < std::min(even.size(), odd.size()); ++k) drop[even[k]] = drop[odd[k]] = 1;
        i = j;
    }
    std::size_t out = 0;
    for (std::size_t t = 0; t < n; ++t)
        if (!drop[t])
            for (int c = 0; c < 3; ++c) idx[out++] = idx[3 * t + c];
    idx.resize(out);
}

// A triangle's corners, sorted: the same triangle whatever its winding.
using Corners = std::array<std::uint32_t, 3>;
Corners corners(const std::vector<std::uint32_t>& indices, std::size_t t) {
    Corners c{indices[3 * t], indices[3 * t + 1], indices[3 * t + 2]};
    std::sort(c.begin(), c.end());
    return c;
}

}  // namespace

void grow(const Rows& neighbours, std::size_t from, unsigned reach, std::vector<std::uint32_t>& out) {
    for (unsigned ring = 0; ring < reach; ++ring) {
        const std::size_t end = out.size();
        for (std::size_t i = from; i < end; ++i)
            out.insert(out.end(), neighbours.begin(out[i]), neighbours.end(out[i]));
        from = end;
    }
}

BoundPoints own_vertices(const Mesh& mesh) {
    struct Graph {
        Rows neighbours;
        std::vector<std::uint32_t> ids;
    };
    auto g = std::make_shared<Graph>();
    g->neighbours = vertex_neighbours(mesh);
    std::vector<std::uint8_t> used(mesh.vertex_count(), 0);
    for (std::uint32_t i : mesh.indices) used[i] = 1;
    BoundPoints b;
    for (std::uint32_t v = 0; v < mesh.vertex_count(); ++v)
        if (used[v]) g->ids.push_back(v), b.points.push_back(mesh.positions[v]);
    b.vertex = g->ids;
    b.keep = [g](std::uint32_t point, unsigned reach, std::vector<std::uint32_t>& out) {
        const std::size_t from = out.size();
        out.push_back(g->ids[point]);
        grow(g->neighbours, from, reach, out);
    };
    return b;
}

// meshopt_simplify prices a collapse by the mean of the squared distances to
// the planes merged into the vertex (weighted by the root of their area), not
// by the largest: a small feature merged into a large sheet moves far at a
// small error. On ch2 the floor of the fissure between the hemispheres
// recedes 6.4 mm at an error of 0.22 mm. So, for a bound, the points that end
// farther than it from the result are kept by locking vertices, and the mesh
// is simplified again from the start.
//
// meshopt 0.18 takes no list of vertices to keep, but keeps (classifies
// Locked) every vertex whose position another vertex shares where that is no
// attribute seam. An unused copy of the vertex, appended after the others,
// is such a share; the copies are in no index, so none is in the result.
Simplified simplify_within(const Mesh& mesh, std::size_t target, float target_error, double bound,
                           const BoundPoints& bp, std::size_t budget, unsigned threads) {
    std::vector<glm::vec3> positions = mesh.positions;
    std::vector<std::uint8_t> locked(mesh.vertex_count(), 0);
    constexpr unsigned kMaxPasses = 16;
    bool spent = false;  // the budget is used up: the next pass is the last
    Simplified r;
    std::vector<Corners> witness(bp.points.size(), Corners{kNoVertex, kNoVertex, kNoVertex});
    std::vector<std::uint8_t> reach(bp.points.size(), 0);  // 0: not locked for yet
    constexpr std::uint8_t kMostReach = 4;
    for (;;) {
        r.indices.assign(mesh.indices.size(), 0);
        const std::size_t n = meshopt_simplify(r.indices.data(), mesh.indices.data(), mesh.indices.size(), &positions[0].x,
                                               positions.size(), sizeof(glm::vec3), target, target_error,
                                               meshopt_SimplifyLockBorder, &r.error);
        r.indices.resize(n);
        drop_folds(r.indices);
        ++r.passes;
        if (bound <= 0) return r;
        // Which points ended farther than the bound from the result (one
        // whose vertex the result uses is on it); each is answered alone.
        std::vector<std::uint8_t> used(mesh.vertex_count(), 0);
        for (std::uint32_t i : r.indices) used[i] = 1;
        std::vector<std::uint8_t> far(bp.points.size(), 0);
        for (std::size_t p = 0; p < far.size(); ++p) far[p] = bp.vertex[p] == kNoVertex || !used[bp.vertex[p]];
        // A point near a triangle of the last result that this one has too
        // is near this one: only the others are searched for.
        std::vector<Corners> triangles;  // none found yet on the first pass
        if (r.passes > 1) {
            triangles.resize(r.indices.size() / 3);
            for (std::size_t t = 0; t < triangles.size(); ++t) triangles[t] = corners(r.indices, t);
            std::sort(triangles.begin(), triangles.end());
        }
        Mesh result;
        std::optional<geometry::TriangleBvh> bvh;
        if (!r.indices.empty()) {  // else every point is far
            result.positions = mesh.positions;
            result.indices = r.indices;
            bvh.emplace(result);
            parallel_for(far.size(), threads, [&](std::size_t begin, std::size_t end) {
                std::uint32_t hint = 0;
                for (std::size_t p = begin; p < end; ++p) {
                    if (!far[p]) continue;
                    if (witness[p][0] != kNoVertex && std::binary_search(triangles.begin(), triangles.end(), witness[p])) {
                        far[p] = 0;
                    } else if (bvh->any_within(glm::dvec3(bp.points[p]), bound, hint)) {
                        far[p] = 0;
                        witness[p] = corners(r.indices, hint);
                    }
                }
            });
        }
        std::vector<std::uint32_t> order;
        for (std::size_t p = 0; p < far.size(); ++p)
            if (far[p]) order.push_back(std::uint32_t(p));
        r.met = order.empty();
        if (r.met || spent || r.passes == kMaxPasses) return r;
        // The vertices to lock for each far point, those not locked yet.
        std::vector<std::uint32_t> keep;
        auto unlocked_for = [&](std::uint32_t p) {
            keep.clear();
            bp.keep(p, reach[p], keep);
            std::sort(keep.begin(), keep.end());
            keep.erase(std::unique(keep.begin(), keep.end()), keep.end());
            keep.erase(std::remove_if(keep.begin(), keep.end(), [&](std::uint32_t v) { return locked[v] != 0; }), keep.end());
        };
        auto lock = [&] {
            for (std::uint32_t u : keep) {
                locked[u] = 1;
                positions.push_back(mesh.positions[u]);
            }
        };
        // A point locked for before and still far: lock farther round it,
        // and farther still while that locks nothing new.
        std::vector<std::uint8_t> marked(mesh.vertex_count(), 0);
        std::size_t wanted = 0;
        for (bool wider = true; wanted == 0 && wider;) {
            wider = false;
            for (std::uint32_t p : order)
                if (reach[p] < kMostReach) ++reach[p], wider = true;
            for (std::uint32_t p : order) {
                unlocked_for(p);
                for (std::uint32_t u : keep) wanted += !marked[u], marked[u] = 1;
            }
        }
        if (wanted == 0) return r;  // nothing more to lock: another pass would give the same
        if (r.locked + wanted <= budget) {
            for (std::uint32_t p : order) unlocked_for(p), lock();
        } else {
            // Farthest first (ties by index), as far as the budget goes.
            std::vector<double> d2(order.size(), std::numeric_limits<double>::infinity());
            if (bvh)
                parallel_for(order.size(), threads, [&](std::size_t begin, std::size_t end) {
                    std::uint32_t hint = 0;
                    for (std::size_t i = begin; i < end; ++i) {
                        const geometry::TriangleBvh::Hit h = bvh->nearest(glm::dvec3(bp.points[order[i]]), hint);
                        d2[i] = h.squared_distance;
                        hint = h.triangle;
                    }
                });
            std::vector<std::uint32_t> by(order.size());
            for (std::uint32_t i = 0; i < by.size(); ++i) by[i] = i;
            std::sort(by.begin(), by.end(), [&](std::uint32_t a, std::uint32_t b) {
                return d2[a] != d2[b] ? d2[a] > d2[b] : order[a] < order[b];
            });
            const std::size_t before = positions.size();
            for (std::uint32_t i : by) {
                unlocked_for(order[i]);
                if (keep.size() > budget - (positions.size() - mesh.vertex_count())) break;
                lock();
            }
            spent = true;
            if (positions.size() == before) return r;
        }
        r.locked = positions.size() - mesh.vertex_count();
    }
}

}  // namespace vkiso::post
