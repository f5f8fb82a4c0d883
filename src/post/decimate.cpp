// Decimation through meshoptimizer's meshopt_simplify (A. Kapoulkine,
// zeux/meshoptimizer: edge collapses ordered by Garland and Heckbert's
// quadric error), with the mesh's open edges locked, and the unused
// vertices compacted away in their own order.
#include "graph.hpp"

#include <vkiso/post.hpp>

#include <meshoptimizer.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <limits>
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

}  // namespace

Mesh decimate(const Mesh& mesh, const DecimateOptions& o, DecimateInfo* info) {
    if (!(o.ratio > 0 && o.ratio <= 1)) throw Error("decimate: ratio " + std::to_string(o.ratio) + " is not in (0, 1]");
    if (!(o.max_error >= 0 && std::isfinite(o.max_error)))
        throw Error("decimate: max_error " + std::to_string(o.max_error) + " is not a finite number >= 0");
    if (!(o.unit_scale > 0 && std::isfinite(o.unit_scale)))
        throw Error("decimate: unit_scale " + std::to_string(o.unit_scale) + " is not a finite number > 0");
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
    std::vector<std::uint32_t> out(mesh.indices.size());
    float reached = 0.0f;
    const std::size_t n = meshopt_simplify(out.data(), mesh.indices.data(), mesh.indices.size(), positions,
                                           mesh.vertex_count(), sizeof(glm::vec3), target, target_error,
                                           meshopt_SimplifyLockBorder, &reached);
    out.resize(n);
    drop_folds(out);
    Mesh simplified = post::compact(mesh, out);
    result.triangles_after = simplified.triangle_count();
    result.relative_error = reached;
    result.error = double(reached) * extent * o.unit_scale;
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
