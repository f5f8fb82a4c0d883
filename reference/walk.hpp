// What the four methods share: the two passes over the grid points.
//
//   PASS 1 (vertices):  every grid point p, in id order, emits one vertex for
//                       each of its slots (the lattice edges it owns) that the
//                       surface cuts. Vertex ids therefore run by (p, slot).
//   PASS 2 (triangles): every grid point p, in id order, emits the triangles
//                       of what it owns: its cell (mc, mt5, mt6) or the faces
//                       whose lowest corner it is (ccl). A method of the cube
//                       kind cuts its cell with its cube case table, one of
//                       the tetrahedra kind the tetrahedra it owns, each with
//                       the 16-case table (tables::kMethodKind).
//
// The GPU path runs the same passes with a prefix sum in between and lands
// every vertex and triangle at the same index (src/gpu/extractor.cpp).
#pragma once

#include "lattice.hpp"

#include <vkiso/tables.hpp>
#include <vkiso/vkiso.hpp>

#include <span>
#include <vector>

namespace vkiso::reference {

class Walk {
public:
    // Without slots, a walk only answers questions about the grid.
    explicit Walk(const Lattice& lattice, std::span<const tables::Slot> slots = {});

    const Lattice& lattice() const { return lattice_; }
    int nx() const { return n_[0]; }
    int ny() const { return n_[1]; }
    int nz() const { return n_[2]; }
    bool has_cell(int i, int j, int k) const { return i < n_[0] - 1 && j < n_[1] - 1 && k < n_[2] - 1; }

    // PASS 1: appends the vertices of grid point (i, j, k) to mesh.
    void emit_vertices(int i, int j, int k, Mesh& mesh);

    // PASS 1, after emit_vertices(i, j, k): appends a vertex of grid point
    // (i, j, k)'s own (mc33's interior vertex of its cell), numbered after its
    // slots' as slot number slots().size() (EdgeRef{{0, 0, 0}, that}).
    void emit_extra(int i, int j, int k, const glm::vec3& position, const glm::vec3& normal, Mesh& mesh);
    std::span<const tables::Slot> slots() const { return slots_; }

    // The id of the vertex on slot ref.slot of grid point (i, j, k) + ref.owner.
    std::uint32_t vertex(int i, int j, int k, const tables::EdgeRef& ref) const;

    // Appends the triangles of tetrahedron `tet` placed at grid point (i, j, k):
    // the 16-case table, at most two triangles.
    void triangulate(int i, int j, int k, const tables::Tet& tet, std::vector<std::uint32_t>& out) const;

private:
    std::size_t point_id(int i, int j, int k) const { return std::size_t(i) + std::size_t(n_[0]) * (j + std::size_t(n_[1]) * k); }

    const Lattice& lattice_;
    std::span<const tables::Slot> slots_;
    int n_[3];
    std::vector<std::uint32_t> first_;  // per point: id of its first vertex
    std::vector<std::uint32_t> cut_;    // per point: bit s set when slot s is cut
    std::uint64_t emitted_ = 0;
};

// The tetrahedra grid point (i, j, k) owns, placed relative to it: its
// cell's split (mt5, mt6) or the tetrahedra of the faces whose lowest corner
// it is (ccl). Each <method>_tets lives in reference/<method>.cpp, declared
// here for every method of VKISO_TET_METHODS (tables.hpp, from methods.txt).
using Tets = std::vector<const tables::Tet*>;
using TetsOf = void (*)(const Walk& walk, int i, int j, int k, Tets& out);
#define VKISO_DECLARE_TETS(m) void m##_tets(const Walk& walk, int i, int j, int k, Tets& out);
VKISO_TET_METHODS(VKISO_DECLARE_TETS)
#undef VKISO_DECLARE_TETS

// The method's <method>_tets; null for a method that cuts cells.
TetsOf tets_of(Method method);

// PASS 2 of grid point (i, j, k) for a method that cuts cells with a cube
// case table (tables::CellKind::cube): appends its cell's triangles. Each
// <method>_triangles lives in reference/<method>.cpp, declared here for every
// method of VKISO_CUBE_METHODS.
using CellTriangles = void (*)(const Walk& walk, int i, int j, int k, std::vector<std::uint32_t>& out);
#define VKISO_DECLARE_CELL(m) void m##_triangles(const Walk& walk, int i, int j, int k, std::vector<std::uint32_t>& out);
VKISO_CUBE_METHODS(VKISO_DECLARE_CELL)
#undef VKISO_DECLARE_CELL

// The method's <method>_triangles; null for a method that cuts tetrahedra.
CellTriangles cell_triangles_of(Method method);

// PASS 1 of grid point (i, j, k) after its edge vertices, for a method whose
// cells may own a vertex of their own (mc33's interior vertex,
// reference/mc33.cpp): appends it (Walk::emit_extra). Null for the others.
using CellVertex = void (*)(Walk& walk, int i, int j, int k, Mesh& mesh);
void mc33_cell_vertex(Walk& walk, int i, int j, int k, Mesh& mesh);
CellVertex cell_vertex_of(Method method);

}  // namespace vkiso::reference
