#include "walk.hpp"

#include <bit>
#include <string>

namespace vkiso::reference {

Walk::Walk(const Lattice& lattice, std::span<const tables::Slot> slots)
    : lattice_(lattice),
      slots_(slots),
      n_{int(lattice.volume().nx), int(lattice.volume().ny), int(lattice.volume().nz)},
      first_(slots.empty() ? 0 : lattice.volume().size()),
      cut_(slots.empty() ? 0 : lattice.volume().size()) {}

void Walk::emit_vertices(int i, int j, int k, Mesh& mesh) {
    const std::size_t p = point_id(i, j, k);
    first_[p] = std::uint32_t(emitted_);
    const bool even = ((i + j + k + int(lattice_.volume().first_plane)) & 1) == 0;  // the grid's parity
    for (std::size_t s = 0; s < slots_.size(); ++s) {
        const tables::Slot& slot = slots_[s];
        if (slot.even_only && !even) continue;
        const Point a{2 * i + slot.a.x, 2 * j + slot.a.y, 2 * k + slot.a.z};
        const Point b{2 * i + slot.b.x, 2 * j + slot.b.y, 2 * k + slot.b.z};
        if (!lattice_.exists(a) || !lattice_.exists(b)) continue;
        if (lattice_.inside(a) == lattice_.inside(b)) continue;
        glm::vec3 position, normal;
        lattice_.interpolate(a, b, position, normal);
        mesh.positions.push_back(position);
        mesh.normals.push_back(normal);
        cut_[p] |= 1u << s;
        if (++emitted_ > UINT32_MAX) throw Error("the mesh has more than 2^32 vertices; 32-bit indices cannot hold it");
    }
}

void Walk::emit_extra(int i, int j, int k, const glm::vec3& position, const glm::vec3& normal, Mesh& mesh) {
    mesh.positions.push_back(position);
    mesh.normals.push_back(normal);
    cut_[point_id(i, j, k)] |= 1u << slots_.size();
    if (++emitted_ > UINT32_MAX) throw Error("the mesh has more than 2^32 vertices; 32-bit indices cannot hold it");
}

std::uint32_t Walk::vertex(int i, int j, int k, const tables::EdgeRef& ref) const {
    const std::size_t q = point_id(i + ref.owner.x, j + ref.owner.y, k + ref.owner.z);
    const std::uint32_t below = cut_[q] & ((1u << ref.slot) - 1u);
    return first_[q] + std::uint32_t(std::popcount(below));
}

void Walk::triangulate(int i, int j, int k, const tables::Tet& tet, std::vector<std::uint32_t>& out) const {
    int index = 0;
    for (int v = 0; v < 4; ++v) {
        const Point p{2 * i + tet.v[v].x, 2 * j + tet.v[v].y, 2 * k + tet.v[v].z};
        if (lattice_.inside(p)) index |= 1 << v;
    }
    for (int e = 0; e < 3 * tables::kTetTriangleCount[index]; ++e)
        out.push_back(vertex(i, j, k, tet.edge[tables::kTetTriangleEdges[index][e]]));
}

}  // namespace vkiso::reference
