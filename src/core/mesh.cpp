// Mesh operations that do not depend on how the mesh was made.
#include <vkiso/vkiso.hpp>

#include <cstring>
#include <map>

namespace vkiso {

namespace {
// Coincidence is exact equality of the position bits: vertices put on the same
// lattice point by samples equal to the iso come out bit-identical.
struct PositionKey {
    std::uint32_t x, y, z;
    auto operator<=>(const PositionKey&) const = default;
};
PositionKey key_of(const glm::vec3& p) {
    PositionKey k;
    glm::vec3 q = p + glm::vec3(0.0f);  // turn -0 into +0 so both spellings merge
    std::memcpy(&k.x, &q.x, 4);
    std::memcpy(&k.y, &q.y, 4);
    std::memcpy(&k.z, &q.z, 4);
    return k;
}
}  // namespace

Mesh drop_degenerate(const Mesh& mesh) {
    Mesh out;
    std::map<PositionKey, std::uint32_t> first;
    std::vector<std::uint32_t> remap(mesh.vertex_count());
    for (std::size_t v = 0; v < mesh.vertex_count(); ++v) {
        auto [it, fresh] = first.try_emplace(key_of(mesh.positions[v]), std::uint32_t(out.positions.size()));
        if (fresh) {
            out.positions.push_back(mesh.positions[v]);
            out.normals.push_back(mesh.normals[v]);
        }
        remap[v] = it->second;
    }
    for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
        const std::uint32_t a = remap[mesh.indices[3 * t]], b = remap[mesh.indices[3 * t + 1]],
                            c = remap[mesh.indices[3 * t + 2]];
        if (a == b || b == c || a == c) continue;  // collapsed to an edge or a point
        out.indices.insert(out.indices.end(), {a, b, c});
    }
    return out;
}

}  // namespace vkiso
