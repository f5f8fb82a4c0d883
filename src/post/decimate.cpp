// Decimation through meshoptimizer's meshopt_simplify (A. Kapoulkine,
// zeux/meshoptimizer: edge collapses ordered by Garland and Heckbert's
// quadric error), with the mesh's open edges locked, held within a distance
// of its input, and the unused vertices compacted away in their own order.
#include "graph.hpp"
#include "simplify_within.hpp"

#include <geometry/triangle_bvh.hpp>

#include <vkiso/post.hpp>

#include <meshoptimizer.h>

#include <algorithm>
#include <atomic>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>

namespace vkiso {

namespace {

double mean_edge_length(const Mesh& mesh) {
    double sum = 0.0;
    for (std::size_t t = 0; t < mesh.triangle_count(); ++t)
        for (int e = 0; e < 3; ++e)
            sum += double(glm::length(mesh.positions[mesh.indices[3 * t + e]] - mesh.positions[mesh.indices[3 * t + (e + 1) % 3]]));
    return sum / double(3 * mesh.triangle_count());
}

// A large mesh is simplified in pieces, on all cores, then as a whole: one
// meshopt_simplify costs about the same whatever ratio it goes to (ch2's
// head, 1.3 M triangles: 0.8 s to a half or to a tenth), and a second one on
// its result costs a tenth of that. A piece holds at least this many triangles.
constexpr std::size_t kPieceTriangles = 65536;
constexpr unsigned kMostPieceLevels = 6;  // 64 pieces

// The triangles in 2^levels pieces of nearly equal count, each a box of
// space: each split halves a piece at the median of its triangles' centroids
// along their widest spread. Each piece's triangles are in their order; the
// pieces depend on the mesh alone.
std::vector<std::vector<std::uint32_t>> split_in_pieces(const Mesh& mesh, unsigned levels) {
    const std::size_t n = mesh.triangle_count();
    std::vector<glm::vec3> centroid(n);
    for (std::size_t t = 0; t < n; ++t)
        centroid[t] = mesh.positions[mesh.indices[3 * t]] + mesh.positions[mesh.indices[3 * t + 1]] +
                      mesh.positions[mesh.indices[3 * t + 2]];
    std::vector<std::uint32_t> order(n), piece_of(n);
    for (std::uint32_t t = 0; t < n; ++t) order[t] = t;
    std::uint32_t pieces = 0;
    auto split = [&](auto&& self, std::size_t begin, std::size_t end, unsigned level) -> void {
        if (level == levels) {
            for (std::size_t i = begin; i < end; ++i) piece_of[order[i]] = pieces;
            ++pieces;
            return;
        }
        glm::vec3 lo(std::numeric_limits<float>::infinity()), hi(-std::numeric_limits<float>::infinity());
        for (std::size_t i = begin; i < end; ++i) lo = glm::min(lo, centroid[order[i]]), hi = glm::max(hi, centroid[order[i]]);
        const glm::vec3 spread = hi - lo;
        const int axis = spread.x >= spread.y && spread.x >= spread.z ? 0 : spread.y >= spread.z ? 1 : 2;
        const std::size_t mid = begin + (end - begin) / 2;
        std::nth_element(order.begin() + std::ptrdiff_t(begin), order.begin() + std::ptrdiff_t(mid),
                         order.begin() + std::ptrdiff_t(end), [&](std::uint32_t a, std::uint32_t b) {
                             const float ca = centroid[a][axis], cb = centroid[b][axis];
                             return ca != cb ? ca < cb : a < b;
                         });
        self(self, begin, mid, level + 1);
        self(self, mid, end, level + 1);
    };
    split(split, 0, n, 0);
    std::vector<std::vector<std::uint32_t>> out(pieces);
    for (auto& p : out) p.reserve(n / pieces + 1);
    for (std::uint32_t t = 0; t < n; ++t) out[piece_of[t]].push_back(t);
    return out;
}

// meshopt's error relative to the extent of the mesh it ran on, made
// relative to `extent`.
float rescaled(float error, const Mesh& mesh, double extent) {
    const double own = double(meshopt_simplifyScale(&mesh.positions[0].x, mesh.vertex_count(), sizeof(glm::vec3)));
    return float(double(error) * own / extent);
}

// Simplified in pieces, then as a whole; the result's indices are `mesh`'s
// and its error relative to `extent`.
//  1. Each piece, its cut a locked border, goes to twice the ratio asked
//     for (at most halfway to all) within the bound, pieces on all cores.
//  2. Their results joined (the cuts now inside) go to the target within
//     the bound of every input vertex. A far vertex is kept by locking the
//     corners of the joined mesh's triangle nearest it (within the bound
//     after step 1) and their neighbours: a triangle whose corners cannot
//     move, and round which nothing can fold it away, stays whole.
// The error reached is the pieces' largest plus the whole's: a point moves
// at most that far through both.
post::Simplified simplify_in_pieces(const Mesh& mesh, unsigned levels, std::size_t target, double bound,
                                    std::size_t budget, double extent, unsigned threads) {
    const std::vector<std::vector<std::uint32_t>> pieces = split_in_pieces(mesh, levels);
    const double ratio = double(target / 3) / double(mesh.triangle_count());
    const double piece_ratio = std::min(2 * ratio, (1 + ratio) / 2);
    struct Piece {
        post::Simplified s;  // its indices into `mesh`
        float error = 0.0f;
    };
    std::vector<Piece> done(pieces.size());
    std::atomic<std::size_t> next{0};
    const unsigned workers = unsigned(std::min<std::size_t>(thread_count(threads), pieces.size()));
    run_on_threads(workers, "decimate", [&] {
        std::vector<std::uint32_t> local(mesh.vertex_count(), post::kNoVertex);  // input vertex -> piece's
        for (std::size_t k; (k = next.fetch_add(1)) < pieces.size();) {
            // The piece as a mesh of its own, its vertices in order of first use.
            std::vector<std::uint32_t> vertices;
            Mesh piece;
            piece.indices.reserve(3 * pieces[k].size());
            for (std::uint32_t t : pieces[k])
                for (int c = 0; c < 3; ++c) {
                    const std::uint32_t v = mesh.indices[3 * t + c];
                    if (local[v] == post::kNoVertex) {
                        local[v] = std::uint32_t(vertices.size());
                        vertices.push_back(v);
                        piece.positions.push_back(mesh.positions[v]);
                    }
                    piece.indices.push_back(local[v]);
                }
            for (std::uint32_t v : vertices) local[v] = post::kNoVertex;
            const std::size_t piece_target = 3 * std::size_t(std::floor(piece_ratio * double(pieces[k].size())));
            // Up to twice its share of the budget: far vertices cluster.
            const std::size_t piece_budget =
                budget == SIZE_MAX ? SIZE_MAX : 2 * budget * pieces[k].size() / mesh.triangle_count();
            Piece& d = done[k];
            d.s = post::simplify_within(piece, piece_target, FLT_MAX, bound,
                                        bound > 0 ? post::own_vertices(piece) : post::BoundPoints{}, piece_budget, 1);
            d.error = rescaled(d.s.error, piece, extent);
            for (std::uint32_t& i : d.s.indices) i = vertices[i];
        }
    });
    // The pieces' results joined, on the input's vertices they use.
    std::vector<std::uint32_t> joined_indices;
    float piece_error = 0.0f;
    unsigned piece_passes = 0;
    std::size_t piece_locked = 0;
    for (const Piece& d : done) {
        joined_indices.insert(joined_indices.end(), d.s.indices.begin(), d.s.indices.end());
        piece_error = std::max(piece_error, d.error);
        piece_passes = std::max(piece_passes, d.s.passes);
        piece_locked += d.s.locked;
    }
    done.clear();
    std::vector<std::uint32_t> to_input;  // joined vertex -> input vertex
    const Mesh joined = post::compact(mesh, joined_indices, &to_input);
    std::vector<std::uint32_t> to_joined(mesh.vertex_count(), post::kNoVertex);
    for (std::uint32_t j = 0; j < to_input.size(); ++j) to_joined[to_input[j]] = j;

    post::BoundPoints every;
    if (bound > 0) {
        std::vector<std::uint8_t> used(mesh.vertex_count(), 0);
        for (std::uint32_t i : mesh.indices) used[i] = 1;
        for (std::uint32_t v = 0; v < mesh.vertex_count(); ++v)
            if (used[v]) every.points.push_back(mesh.positions[v]), every.vertex.push_back(to_joined[v]);
        every.keep = [near = std::optional<geometry::TriangleBvh>(), rows = post::Rows(), &joined, &every](
                         std::uint32_t p, unsigned reach, std::vector<std::uint32_t>& out) mutable {
            if (!near) near.emplace(joined), rows = post::vertex_neighbours(joined);
            std::uint32_t hint = 0;
            const geometry::TriangleBvh::Hit h = near->nearest(glm::dvec3(every.points[p]), hint);
            const std::size_t from = out.size();
            for (int c = 0; c < 3; ++c) out.push_back(joined.indices[3 * std::size_t(h.triangle) + c]);
            post::grow(rows, from, reach, out);
        };
    }
    const std::size_t rest = budget == SIZE_MAX ? SIZE_MAX : budget - std::min(budget, piece_locked);
    post::Simplified whole = post::simplify_within(joined, target, FLT_MAX, bound, every, rest, threads);
    whole.error = piece_error + rescaled(whole.error, joined, extent);
    whole.passes += piece_passes;
    whole.locked += piece_locked;
    for (std::uint32_t& i : whole.indices) i = to_input[i];
    return whole;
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
    // The default bound may lock a tenth of the triangles asked for (a fifth
    // of their vertices); one given is held whatever it costs.
    const std::size_t asked = target > 0 ? target / 3 : mesh.triangle_count() / 10;
    const std::size_t budget = o.max_deviation == DecimateOptions::kMeanEdge ? asked / 10 : SIZE_MAX;
    // In pieces when a ratio decides (an error limit is meshopt's over the
    // whole input, so it is held in one simplification).
    unsigned levels = 0;
    while (levels < kMostPieceLevels && (mesh.triangle_count() >> (levels + 1)) >= kPieceTriangles) ++levels;
    const bool in_pieces = levels > 0 && o.max_error == 0 && target < mesh.indices.size();
    post::Simplified s;
    if (in_pieces) {
        s = simplify_in_pieces(mesh, levels, target, bound, budget, extent > 0 ? extent : 1.0, o.threads);
    } else {
        s = post::simplify_within(mesh, target, target_error, bound,
                                  bound > 0 ? post::own_vertices(mesh) : post::BoundPoints{}, budget, o.threads);
    }
    Mesh simplified = post::compact(mesh, s.indices);
    result.triangles_after = simplified.triangle_count();
    result.relative_error = s.error;
    result.error = double(s.error) * extent * o.unit_scale;
    result.max_deviation = bound * o.unit_scale;
    result.deviation_met = s.met;
    result.passes = s.passes;
    result.locked_vertices = s.locked;
    result.pieces = in_pieces ? 1u << levels : 1u;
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
