// Triangle and vertex counts (the paper's Fig. 12), both as extracted and
// without the degenerate part (SPEC §1): the triangles of zero area, which
// samples equal to the iso make, and the vertices only they use or that
// repeat another's position.
#include "measure.hpp"

#include <glm/geometric.hpp>

#include <array>
#include <cstring>
#include <unordered_set>
#include <vector>

namespace vkiso::measure {

namespace {

// A position's bits, -0 as +0, so coincident vertices count once.
struct PositionKey {
    std::array<std::uint32_t, 3> bits;
    bool operator==(const PositionKey&) const = default;
};
PositionKey key_of(const glm::vec3& p) {
    PositionKey k;
    const glm::vec3 q = p + glm::vec3(0.0f);
    std::memcpy(k.bits.data(), &q.x, 12);
    return k;
}
struct PositionHash {
    std::size_t operator()(const PositionKey& k) const {
        std::uint64_t h = 0x9e3779b97f4a7c15ull;
        for (std::uint32_t b : k.bits) h = (h ^ b) * 0xbf58476d1ce4e5b9ull;
        return std::size_t(h ^ (h >> 31));
    }
};

}  // namespace

bool zero_area(const Mesh& mesh, std::size_t t) {
    const glm::dvec3 a(mesh.positions[mesh.indices[3 * t]]), b(mesh.positions[mesh.indices[3 * t + 1]]),
        c(mesh.positions[mesh.indices[3 * t + 2]]);
    return glm::cross(b - a, c - a) == glm::dvec3(0.0);
}

Counts counts(const Mesh& mesh) {
    Counts c{mesh.triangle_count(), mesh.vertex_count(), 0, 0};
    std::vector<char> used(mesh.vertex_count(), 0);
    for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
        if (zero_area(mesh, t)) continue;
        ++c.triangles_nondegenerate;
        for (int k = 0; k < 3; ++k) used[mesh.indices[3 * t + k]] = 1;
    }
    std::unordered_set<PositionKey, PositionHash> positions;
    positions.reserve(mesh.vertex_count());
    for (std::size_t v = 0; v < mesh.vertex_count(); ++v)
        if (used[v]) positions.insert(key_of(mesh.positions[v]));
    c.vertices_nondegenerate = positions.size();
    return c;
}

}  // namespace vkiso::measure
