// Marching Cubes 33 (Chernyaev; Lewiner et al.): Marching Cubes' walk, each
// cell cut by the rules of src/tables/mc33_cells.hpp, which decide its faces
// and its interior from the corner values so that its surface has the
// topology of the trilinear interpolant. A cell that holds a fan or a tube
// round its interior vertex owns that vertex: the mean of the vertices on its
// cut edges, after its grid point's edge vertices in PASS 1.
#include "walk.hpp"

#include <tables/mc33_cells.hpp>

namespace vkiso::reference {

namespace {

// The cell at grid point (i, j, k): its corner values, decided and cut.
mc33::Cell cell_at(const Lattice& lattice, int i, int j, int k) {
    float values[8];
    for (int c = 0; c < 8; ++c) values[c] = lattice.value({2 * (i + (c & 1)), 2 * (j + (c >> 1 & 1)), 2 * (k + (c >> 2 & 1))});
    return mc33::cell_triangles(values, lattice.iso());
}

// The interior vertex of the cell at (i, j, k): the mean of its edge
// vertices, each as its owner computes it (Walk::emit_vertices), summed in
// cube-edge order (lattice_math.h's centre_position and centre_normal).
void centre_vertex(const Walk& walk, int i, int j, int k, glm::vec3& position, glm::vec3& normal) {
    glm::vec3 p_sum(0.0f), n_sum(0.0f);
    int n = 0;
    for (int e = 0; e < 12; ++e) {
        const tables::EdgeRef& ref = tables::kMcCubeEdges[std::size_t(e)];
        const tables::Slot& slot = walk.slots()[std::size_t(ref.slot)];
        const int oi = i + ref.owner.x, oj = j + ref.owner.y, ok = k + ref.owner.z;
        const Point a{2 * oi + slot.a.x, 2 * oj + slot.a.y, 2 * ok + slot.a.z};
        const Point b{2 * oi + slot.b.x, 2 * oj + slot.b.y, 2 * ok + slot.b.z};
        if (walk.lattice().inside(a) == walk.lattice().inside(b)) continue;
        glm::vec3 pe, ne;
        walk.lattice().interpolate(a, b, pe, ne);
        p_sum = lattice::add_vectors(p_sum, pe);
        n_sum = lattice::add_vectors(n_sum, ne);
        ++n;
    }
    position = lattice::centre_position(p_sum, n);
    normal = lattice::centre_normal(n_sum);
}

}  // namespace

void mc33_cell_vertex(Walk& walk, int i, int j, int k, Mesh& mesh) {
    if (!walk.has_cell(i, j, k) || !cell_at(walk.lattice(), i, j, k).centre) return;
    glm::vec3 position, normal;
    centre_vertex(walk, i, j, k, position, normal);
    walk.emit_extra(i, j, k, position, normal, mesh);
}

void mc33_triangles(const Walk& walk, int i, int j, int k, std::vector<std::uint32_t>& out) {
    if (!walk.has_cell(i, j, k)) return;
    const tables::EdgeRef centre{{0, 0, 0}, int(walk.slots().size())};
    const mc33::Cell cell = cell_at(walk.lattice(), i, j, k);
    for (int x = 0; x < 3 * cell.count; ++x) {
        const int v = cell.v[std::size_t(x)];
        out.push_back(walk.vertex(i, j, k, v == mc33::kCentre ? centre : tables::kMcCubeEdges[std::size_t(v)]));
    }
}

}  // namespace vkiso::reference
