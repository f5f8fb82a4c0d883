// One bounded simplification: meshopt_simplify, then the points that must
// stay near the surface checked against the result, the far ones kept by
// locking vertices of the mesh simplified, and the mesh simplified again
// from the start until none is far. decimate.cpp runs it on a whole mesh, or
// on pieces of one and then on their joined results.
#pragma once

#include "graph.hpp"

#include <vkiso/vkiso.hpp>

#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

namespace vkiso::post {

constexpr std::uint32_t kNoVertex = 0xffffffffu;

// What must stay within the bound of the result: `points`, and for each the
// mesh's vertex at it (kNoVertex: none; a point whose vertex the result uses
// is on it); `keep(point, reach, out)` appends the mesh's vertices whose
// locking keeps that point within the bound, and their neighbours `reach`
// edges away (1 at first, more for a point still far after that: collapses
// round a locked patch can still fold it away).
struct BoundPoints {
    std::vector<glm::vec3> points;
    std::vector<std::uint32_t> vertex;
    std::function<void(std::uint32_t point, unsigned reach, std::vector<std::uint32_t>& out)> keep;
};

// Appends the vertices within `reach` edges of those in out[from, end).
void grow(const Rows& neighbours, std::size_t from, unsigned reach, std::vector<std::uint32_t>& out);

struct Simplified {
    std::vector<std::uint32_t> indices;  // into the mesh simplified
    float error = 0.0f;                  // meshopt's, relative to that mesh's extent
    bool met = true;
    unsigned passes = 0;
    std::size_t locked = 0;
};

// meshopt_simplify of `mesh` to `target` indices or `target_error`
// (meshopt_SimplifyLockBorder), folds dropped; with bound > 0, held so that
// every point lies within `bound` of the result, locking at most `budget`
// vertices (farthest points first once the budget would be passed), at most
// 16 simplifications. `threads`: for the distance checks.
Simplified simplify_within(const Mesh& mesh, std::size_t target, float target_error, double bound,
                           const BoundPoints& points, std::size_t budget, unsigned threads);

// The points of simplify_within for a mesh's own used vertices, each kept
// by locking it and its neighbours (so that it cannot vanish with its
// triangles).
BoundPoints own_vertices(const Mesh& mesh);

}  // namespace vkiso::post
