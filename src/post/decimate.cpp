// Decimation through meshoptimizer's meshopt_simplify (A. Kapoulkine,
// zeux/meshoptimizer: edge collapses ordered by Garland and Heckbert's
// quadric error), with the mesh's open edges locked, held within a distance
// of its input, and the unused vertices compacted away in their own order.
#include "graph.hpp"

#include <geometry/triangle_bvh.hpp>

#include <vkiso/post.hpp>

#include <meshoptimizer.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>

namespace vkiso {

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

double mean_edge_length(const Mesh& mesh) {
    double sum = 0.0;
    for (std::size_t t = 0; t < mesh.triangle_count(); ++t)
        for (int e = 0; e < 3; ++e)
            sum += double(glm::length(mesh.positions[mesh.indices[3 * t + e]] - mesh.positions[mesh.indices[3 * t + (e + 1) % 3]]));
    return sum / double(3 * mesh.triangle_count());
}

// meshopt_simplify prices a collapse by the mean of the squared distances to
// the planes merged into the vertex (weighted by the root of their area), not
// by the largest: a small feature merged into a large sheet moves far at a
// small error. On ch2 the floor of the fissure between the hemispheres
// recedes 6.4 mm at an error of 0.22 mm. So, for a bound, the input's
// vertices that end farther than it from the result are kept in place, with
// their neighbours, and the input is simplified again from the start.
//
// meshopt 0.18 takes no list of vertices to keep, but keeps (classifies
// Locked) every vertex whose position another vertex shares where that is no
// attribute seam. An unused copy of the vertex, appended after the others,
// is such a share; the copies are in no index, so none is in the result.
struct Simplified {
    std::vector<std::uint32_t> indices;
    float error = 0.0f;
    bool met = true;
    unsigned passes = 0;
    std::size_t locked = 0;
};

// `budget`: the most vertices to lock (the default bound gives way to the
// ratio asked for: a noisy surface decimated to a tenth cannot keep every
// bump, so there the farthest vertices are locked first, within the budget).
Simplified simplify_within(const Mesh& mesh, std::size_t target, float target_error, double bound, std::size_t budget,
                           unsigned threads) {
    std::vector<glm::vec3> positions = mesh.positions;
    std::vector<std::uint8_t> locked(mesh.vertex_count(), 0);
    const post::Rows neighbours = bound > 0 ? post::vertex_neighbours(mesh) : post::Rows{};
    constexpr unsigned kMaxPasses = 16;
    bool spent = false;  // the budget is used up: the next pass is the last
    Simplified r;
    for (;;) {
        r.indices.assign(mesh.indices.size(), 0);
        const std::size_t n = meshopt_simplify(r.indices.data(), mesh.indices.data(), mesh.indices.size(), &positions[0].x,
                                               positions.size(), sizeof(glm::vec3), target, target_error,
                                               meshopt_SimplifyLockBorder, &r.error);
        r.indices.resize(n);
        drop_folds(r.indices);
        ++r.passes;
        if (bound <= 0) return r;
        // Which of the input's vertices the result no longer uses ended
        // farther than the bound from it (a used one is on it); each is
        // answered alone.
        std::vector<std::uint8_t> far(mesh.vertex_count(), 0);
        for (std::uint32_t i : mesh.indices) far[i] = 1;
        for (std::uint32_t i : r.indices) far[i] = 0;
        Mesh result;
        std::optional<geometry::TriangleBvh> bvh;
        if (!r.indices.empty()) {  // else every vertex is far
            result.positions = mesh.positions;
            result.indices = r.indices;
            bvh.emplace(result);
            post::parallel_for(mesh.vertex_count(), threads, [&](std::size_t begin, std::size_t end) {
                std::uint32_t hint = 0;
                for (std::size_t v = begin; v < end; ++v)
                    if (far[v]) far[v] = !bvh->any_within(glm::dvec3(mesh.positions[v]), bound, hint);
            });
        }
        std::vector<std::uint32_t> order;
        for (std::size_t v = 0; v < mesh.vertex_count(); ++v)
            if (far[v]) order.push_back(std::uint32_t(v));
        r.met = order.empty();
        if (r.met || spent || r.passes == kMaxPasses) return r;
        // Locking the neighbours too keeps a far vertex from vanishing with
        // its triangles when the vertices round it collapse together.
        std::vector<std::uint32_t> ring;
        auto lock_ring = [&](std::uint32_t v, std::size_t room) {
            ring.clear();
            if (!locked[v]) ring.push_back(v);
            for (const std::uint32_t* u = neighbours.begin(v); u != neighbours.end(v); ++u)
                if (!locked[*u]) ring.push_back(*u);
            if (ring.size() > room) return false;
            for (std::uint32_t u : ring) {
                locked[u] = 1;
                positions.push_back(mesh.positions[u]);
            }
            return true;
        };
        std::vector<std::uint8_t> marked(mesh.vertex_count(), 0);
        std::size_t wanted = 0;
        for (std::uint32_t v : order) {
            wanted += !locked[v] && !marked[v];
            marked[v] = 1;
            for (const std::uint32_t* u = neighbours.begin(v); u != neighbours.end(v); ++u) {
                wanted += !locked[*u] && !marked[*u];
                marked[*u] = 1;
            }
        }
        if (r.locked + wanted <= budget) {
            for (std::uint32_t v : order) lock_ring(v, SIZE_MAX);
        } else {
            // Farthest first (ties by index), as far as the budget goes.
            std::vector<double> d2(order.size(), std::numeric_limits<double>::infinity());
            if (bvh)
                post::parallel_for(order.size(), threads, [&](std::size_t begin, std::size_t end) {
                    std::uint32_t hint = 0;
                    for (std::size_t i = begin; i < end; ++i) {
                        const geometry::TriangleBvh::Hit h = bvh->nearest(glm::dvec3(mesh.positions[order[i]]), hint);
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
            for (std::uint32_t i : by)
                if (!lock_ring(order[i], budget - (positions.size() - mesh.vertex_count()))) break;
            spent = true;
            if (positions.size() == before) return r;
        }
        r.locked = positions.size() - mesh.vertex_count();
    }
}

}  // namespace

Mesh decimate(const Mesh& mesh, const DecimateOptions& o, DecimateInfo* info) {
    if (!(o.ratio > 0 && o.ratio <= 1)) throw Error("decimate: ratio " + std::to_string(o.ratio) + " is not in (0, 1]");
    if (!(o.max_error >= 0 && std::isfinite(o.max_error)))
        throw Error("decimate: max_error " + std::to_string(o.max_error) + " is not a finite number >= 0");
    if (!(o.unit_scale > 0 && std::isfinite(o.unit_scale)))
        throw Error("decimate: unit_scale " + std::to_string(o.unit_scale) + " is not a finite number > 0");
    if (!(o.max_deviation == DecimateOptions::kMeanEdge || (o.max_deviation >= 0 && std::isfinite(o.max_deviation))))
        throw Error("decimate: max_deviation " + std::to_string(o.max_deviation) +
                    " is not a finite number >= 0 (nor kMeanEdge, the input's mean edge length)");
    post::check_indices(mesh, "decimate");
    static_assert(sizeof(glm::vec3) == 3 * sizeof(float));
    DecimateInfo result;
    result.triangles_before = mesh.triangle_count();
    if (mesh.triangle_count() == 0) {
        if (info) *info = result;
        return mesh;
    }
    const float* positions = &mesh.positions[0].x;
    // meshopt's error is relative to the mesh's extent.
    const double extent = double(meshopt_simplifyScale(positions, mesh.vertex_count(), sizeof(glm::vec3)));
    // A ratio of 1 with an error limit: as far as the error allows.
    const double ratio = o.ratio == 1.0 && o.max_error > 0 ? 0.0 : o.ratio;
    const std::size_t target = 3 * std::size_t(std::floor(ratio * double(mesh.triangle_count())));
    const float target_error =
        o.max_error > 0 ? float(o.max_error / o.unit_scale / (extent > 0 ? extent : 1.0)) : FLT_MAX;
    // The bound in the mesh's units.
    const double bound = o.max_deviation == DecimateOptions::kMeanEdge ? mean_edge_length(mesh) : o.max_deviation / o.unit_scale;
    // The default bound may lock a twentieth of the triangles asked for (a
    // tenth of their vertices); one given is held whatever it costs.
    const std::size_t asked = target > 0 ? target / 3 : mesh.triangle_count() / 10;
    const std::size_t budget = o.max_deviation == DecimateOptions::kMeanEdge ? asked / 20 : SIZE_MAX;
    const Simplified s = simplify_within(mesh, target, target_error, bound, budget, o.threads);
    Mesh simplified = post::compact(mesh, s.indices);
    result.triangles_after = simplified.triangle_count();
    result.relative_error = s.error;
    result.error = double(s.error) * extent * o.unit_scale;
    result.max_deviation = bound * o.unit_scale;
    result.deviation_met = s.met;
    result.passes = s.passes;
    result.locked_vertices = s.locked;
    if (info) *info = result;
    return simplified;
}

VertexCacheFigures vertex_cache_figures(const Mesh& mesh) {
    post::check_indices(mesh, "vertex_cache_figures");
    if (mesh.indices.empty()) return {};
    const meshopt_VertexCacheStatistics s =
        meshopt_analyzeVertexCache(mesh.indices.data(), mesh.indices.size(), mesh.vertex_count(), 16, 0, 0);
    return {s.acmr, s.atvr};
}

Mesh optimize_for_rendering(const Mesh& mesh, OptimizeInfo* info) {
    post::check_indices(mesh, "optimize");
    OptimizeInfo figures;
    figures.before = vertex_cache_figures(mesh);
    Mesh out;
    out.indices.resize(mesh.indices.size());
    meshopt_optimizeVertexCache(out.indices.data(), mesh.indices.data(), mesh.indices.size(), mesh.vertex_count());
    // Vertex fetch order: meshopt_optimizeVertexFetchRemap gives each vertex's
    // new place (first use), applied to positions and normals alike.
    std::vector<std::uint32_t> remap(mesh.vertex_count());
    const std::size_t used =
        meshopt_optimizeVertexFetchRemap(remap.data(), out.indices.data(), out.indices.size(), mesh.vertex_count());
    out.positions.resize(used);
    if (!mesh.normals.empty()) out.normals.resize(used);
    for (std::size_t v = 0; v < mesh.vertex_count(); ++v) {
        if (remap[v] == ~0u) continue;
        out.positions[remap[v]] = mesh.positions[v];
        if (!mesh.normals.empty()) out.normals[remap[v]] = mesh.normals[v];
    }
    for (std::uint32_t& i : out.indices) i = remap[i];
    figures.after = vertex_cache_figures(out);
    if (info) *info = figures;
    return out;
}

}  // namespace vkiso
