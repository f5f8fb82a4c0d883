// How a mesh's edges are shared (closed, boundary, non-manifold, misoriented),
// in time and memory linear in the mesh: the half-edges go into one bucket
// per lower vertex (a counting sort), and only each small bucket is sorted.
#include "measure.hpp"

#include <algorithm>
#include <string>

namespace vkiso::measure {

EdgeCounts edge_counts(const Mesh& mesh) {
    const std::size_t nv = mesh.vertex_count(), n = mesh.indices.size() / 3 * 3;
    auto next = [](std::size_t i) { return i % 3 == 2 ? i - 2 : i + 1; };
    // end[v + 1] counts the half-edges whose lower vertex is v; after the
    // prefix sum and the fill below, bucket v is [end[v], end[v + 1]).
    std::vector<std::size_t> end(nv + 1, 0);
    for (std::size_t i = 0; i < n; ++i) {
        const std::uint32_t a = mesh.indices[i], b = mesh.indices[next(i)];
        if (a >= nv || b >= nv) throw Error("mesh: triangle " + std::to_string(i / 3) + " names a vertex out of range");
        if (a != b) ++end[std::min(a, b) + 1];
    }
    for (std::size_t v = 0; v < nv; ++v) end[v + 1] += end[v];
    // The upper vertex, shifted, with bit 0 set when the edge runs downward.
    std::vector<std::uint64_t> upper(end[nv]);
    std::vector<std::size_t> fill(end.begin(), end.end() - 1);
    for (std::size_t i = 0; i < n; ++i) {
        const std::uint32_t a = mesh.indices[i], b = mesh.indices[next(i)];
        if (a != b) upper[fill[std::min(a, b)]++] = std::uint64_t(std::max(a, b)) << 1 | (a > b);
    }
    fill = {};
    EdgeCounts c;
    for (std::size_t v = 0; v < nv; ++v) {
        const auto first = upper.begin() + std::ptrdiff_t(end[v]), last = upper.begin() + std::ptrdiff_t(end[v + 1]);
        std::sort(first, last);
        for (auto run = first; run != last;) {
            auto stop = run;
            std::size_t up = 0;
            for (; stop != last && *stop >> 1 == *run >> 1; ++stop) up += (*stop & 1) == 0;
            const std::size_t uses = std::size_t(stop - run);
            ++c.edges;
            c.boundary += uses == 1;
            c.nonmanifold += uses > 2;
            c.misoriented += uses == 2 && up != 1;
            run = stop;
        }
    }
    return c;
}

}  // namespace vkiso::measure
