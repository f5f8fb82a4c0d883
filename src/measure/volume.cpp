// The volume a mesh bounds (SPEC §5), by the divergence theorem: with
// F(p) = (p - o) / 3, div F = 1, so V = sum over the region's boundary of
// (p - o) . n dA / 3.
//
// A mesh cut by the grid box is closed by the parts of the box faces that lie
// in the region. Taking o = box.lo, those parts add nothing on the three low
// faces ((p - o) . n = 0 there) and L_a * A_a / 3 on the high face of axis a,
// where L_a is the box's length and A_a the area of the region on that face.
// A_a comes from Green's theorem in the face, A = closed integral of u dv with
// (u, v) measured from the face's low corner: the open edges of the mesh on
// the face give their part, the face's edge at u = U gives U times the length
// of the region on it, and nothing else does (u = 0 or dv = 0 elsewhere).
// That length runs from the points where the region's boundary arrives on the
// edge to those where it leaves, plus the stretch up to the box's high corner
// when that corner is in the region: the caller's one bit of knowledge.
#include "measure.hpp"

#include <glm/geometric.hpp>

#include <string>
#include <unordered_set>

namespace vkiso::measure {

namespace {

double divergence_sum(const Mesh& mesh, const glm::dvec3& o) {
    double six_v = 0.0;
    for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
        const glm::dvec3 a = glm::dvec3(mesh.positions[mesh.indices[3 * t]]) - o,
                         b = glm::dvec3(mesh.positions[mesh.indices[3 * t + 1]]) - o,
                         c = glm::dvec3(mesh.positions[mesh.indices[3 * t + 2]]) - o;
        six_v += glm::dot(a, glm::cross(b, c));
    }
    return six_v / 6.0;
}

std::uint64_t edge_key(std::uint32_t a, std::uint32_t b) { return std::uint64_t(a) << 32 | b; }

// The directed edges a -> b whose twin b -> a is missing: where the mesh is open.
template <class Visit>
void for_each_open_edge(const Mesh& mesh, Visit visit) {
    std::unordered_set<std::uint64_t> edges;
    edges.reserve(3 * mesh.triangle_count());
    for (std::size_t i = 0; i < mesh.indices.size(); ++i)
        edges.insert(edge_key(mesh.indices[i], mesh.indices[i % 3 == 2 ? i - 2 : i + 1]));
    for (std::size_t i = 0; i < mesh.indices.size(); ++i) {
        const std::uint32_t a = mesh.indices[i], b = mesh.indices[i % 3 == 2 ? i - 2 : i + 1];
        if (!edges.count(edge_key(b, a))) visit(a, b);
    }
}

}  // namespace

double enclosed_volume(const Mesh& mesh) { return divergence_sum(mesh, glm::dvec3(0.0)); }

Box grid_box(const Volume& volume) {
    // In float, as the lattice places its points (reference/lattice.cpp), so a
    // vertex on a box face has exactly the face's coordinate.
    const glm::vec3 half_steps(float(2 * (volume.nx - 1)), float(2 * (volume.ny - 1)), float(2 * (volume.nz - 1)));
    return {glm::dvec3(volume.origin), glm::dvec3(volume.origin + volume.spacing * (0.5f * half_steps))};
}

std::size_t open_edge_count(const Mesh& mesh) {
    std::size_t n = 0;
    for_each_open_edge(mesh, [&](std::uint32_t, std::uint32_t) { ++n; });
    return n;
}

double enclosed_volume(const Mesh& mesh, const Box& box, bool hi_corner_inside) {
    const glm::dvec3 size = box.hi - box.lo;
    double area[3] = {0.0, 0.0, 0.0};     // Green's integral of u dv over the open edges on face hi_a
    double stretch[3] = {0.0, 0.0, 0.0};  // the region's length on that face's edge u = U
    for_each_open_edge(mesh, [&](std::uint32_t ia, std::uint32_t ib) {
        const glm::dvec3 pa(mesh.positions[ia]), pb(mesh.positions[ib]);
        bool on_box = false;
        for (int a = 0; a < 3; ++a) {
            if (pa[a] == box.lo[a] && pb[a] == box.lo[a]) on_box = true;  // low face: adds nothing
            if (pa[a] != box.hi[a] || pb[a] != box.hi[a]) continue;
            on_box = true;
            // The region's boundary in the face runs opposite to the mesh's
            // open edge: from pb to pa. (u, v) = the next two axes, so u x v
            // is the face's outward normal.
            const int u = (a + 1) % 3, v = (a + 2) % 3;
            const double us = pb[u] - box.lo[u], vs = pb[v] - box.lo[v];
            const double ue = pa[u] - box.lo[u], ve = pa[v] - box.lo[v];
            area[a] += 0.5 * (us + ue) * (ve - vs);
            const bool start_on_edge = pb[u] == box.hi[u], end_on_edge = pa[u] == box.hi[u];
            if (end_on_edge && !start_on_edge) stretch[a] -= ve;  // arrives on the edge, runs along it
            if (start_on_edge && !end_on_edge) stretch[a] += vs;  // leaves the edge
        }
        if (!on_box)
            throw Error("mesh is open at edge " + std::to_string(ia) + "-" + std::to_string(ib) +
                        ", which does not lie on a face of the grid box: the mesh has a hole");
    });
    double volume = divergence_sum(mesh, box.lo);
    for (int a = 0; a < 3; ++a) {
        const int u = (a + 1) % 3, v = (a + 2) % 3;
        const double face_area = area[a] + size[u] * (stretch[a] + (hi_corner_inside ? size[v] : 0.0));
        volume += size[a] * face_area / 3.0;
    }
    return volume;
}

double enclosed_volume(const Mesh& mesh, const Volume& volume, float iso) {
    volume.validate();
    const float corner = volume.at(volume.nx - 1, volume.ny - 1, volume.nz - 1);
    return enclosed_volume(mesh, grid_box(volume), corner < iso);
}

}  // namespace vkiso::measure
