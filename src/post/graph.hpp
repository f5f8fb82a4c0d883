// What the post-processing steps share: a mesh's vertex graph as compressed
// rows (neighbours, triangles around a vertex), and a parallel loop whose
// result cannot depend on the thread count (each index is computed alone).
#pragma once

#include <core/threads.hpp>
#include <vkiso/vkiso.hpp>

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace vkiso::post {

// Rows of a relation over vertices: row v is items[start[v], start[v + 1]).
struct Rows {
    std::vector<std::size_t> start;
    std::vector<std::uint32_t> items;
    std::size_t size(std::size_t v) const { return start[v + 1] - start[v]; }
    const std::uint32_t* begin(std::size_t v) const { return items.data() + start[v]; }
    const std::uint32_t* end(std::size_t v) const { return items.data() + start[v + 1]; }
};

// Throws Error naming `who` when an index is out of range.
inline void check_indices(const Mesh& mesh, const std::string& who) {
    if (mesh.indices.size() % 3 != 0) throw Error(who + ": the index count is not a multiple of 3");
    for (std::uint32_t i : mesh.indices)
        if (i >= mesh.positions.size())
            throw Error(who + ": an index (" + std::to_string(i) + ") is past the " +
                        std::to_string(mesh.positions.size()) + " vertices");
    if (!mesh.normals.empty() && mesh.normals.size() != mesh.positions.size())
        throw Error(who + ": " + std::to_string(mesh.normals.size()) + " normals for " +
                    std::to_string(mesh.positions.size()) + " vertices");
}

// The triangles around each vertex, in triangle order.
inline Rows vertex_triangles(const Mesh& mesh) {
    Rows r;
    r.start.assign(mesh.vertex_count() + 1, 0);
    for (std::uint32_t i : mesh.indices) ++r.start[i + 1];
    for (std::size_t v = 0; v < mesh.vertex_count(); ++v) r.start[v + 1] += r.start[v];
    r.items.resize(mesh.indices.size());
    std::vector<std::size_t> fill(r.start.begin(), r.start.end() - 1);
    for (std::size_t c = 0; c < mesh.indices.size(); ++c) r.items[fill[mesh.indices[c]]++] = std::uint32_t(c / 3);
    return r;
}

// The distinct neighbours of each vertex (joined by a triangle's edge), in
// increasing order; a triangle's repeated index is no edge.
inline Rows vertex_neighbours(const Mesh& mesh) {
    Rows r;
    const std::size_t n = mesh.vertex_count();
    r.start.assign(n + 1, 0);
    const std::uint32_t* idx = mesh.indices.data();
    const std::size_t tris = mesh.triangle_count();
    for (std::size_t t = 0; t < tris; ++t)
        for (int c = 0; c < 3; ++c) {
            const std::uint32_t a = idx[3 * t + c], b = idx[3 * t + (c + 1) % 3];
            if (a != b) ++r.start[a + 1], ++r.start[b + 1];
        }
    for (std::size_t v = 0; v < n; ++v) r.start[v + 1] += r.start[v];
    r.items.resize(r.start[n]);
    std::vector<std::size_t> fill(r.start.begin(), r.start.end() - 1);
    for (std::size_t t = 0; t < tris; ++t)
        for (int c = 0; c < 3; ++c) {
            const std::uint32_t a = idx[3 * t + c], b = idx[3 * t + (c + 1) % 3];
            if (a != b) r.items[fill[a]++] = b, r.items[fill[b]++] = a;
        }
    // Sort and deduplicate each row in place, then close the gaps.
    std::size_t out = 0;
    for (std::size_t v = 0; v < n; ++v) {
        std::uint32_t* b = r.items.data() + r.start[v];
        std::uint32_t* e = r.items.data() + r.start[v + 1];
        std::sort(b, e);
        e = std::unique(b, e);
        const std::size_t first = out;
        for (std::uint32_t* p = b; p != e; ++p) r.items[out++] = *p;
        r.start[v] = first;
    }
    r.start[n] = out;
    r.items.resize(out);
    return r;
}

// fn(begin, end) over [0, n) in chunks, on `threads` threads (0: one per
// hardware thread). fn must compute each index from data no other index
// writes, so the result is the same for any thread count; it must not throw.
template <class Fn>
void parallel_for(std::size_t n, unsigned threads, const Fn& fn) {
    constexpr std::size_t kChunk = 4096;
    const std::size_t chunks = (n + kChunk - 1) / kChunk;
    const unsigned workers = unsigned(std::min<std::size_t>(thread_count(threads), std::max<std::size_t>(chunks, 1)));
    if (workers <= 1) {
        if (n) fn(std::size_t(0), n);
        return;
    }
    std::atomic<std::size_t> next{0};
    run_on_threads(workers, "post", [&] {
        for (std::size_t c; (c = next.fetch_add(1)) < chunks;) fn(c * kChunk, std::min(n, (c + 1) * kChunk));
    });
}

// The mesh on `indices`, with only the vertices they use, in their order;
// `kept`, if given, receives each output vertex's index in `mesh`.
inline Mesh compact(const Mesh& mesh, const std::vector<std::uint32_t>& indices, std::vector<std::uint32_t>* kept = nullptr) {
    constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();
    std::vector<std::uint32_t> remap(mesh.vertex_count(), kNone);
    for (std::uint32_t i : indices) remap[i] = 0;
    Mesh out;
    const bool normals = !mesh.normals.empty();
    for (std::size_t v = 0; v < mesh.vertex_count(); ++v)
        if (remap[v] != kNone) {
            remap[v] = std::uint32_t(out.positions.size());
            if (kept) kept->push_back(std::uint32_t(v));
            out.positions.push_back(mesh.positions[v]);
            if (normals) out.normals.push_back(mesh.normals[v]);
        }
    out.indices.resize(indices.size());
    for (std::size_t c = 0; c < indices.size(); ++c) out.indices[c] = remap[indices[c]];
    return out;
}

}  // namespace vkiso::post
