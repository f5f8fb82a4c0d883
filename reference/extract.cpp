#include "reference.hpp"

#include "walk.hpp"

#include <chrono>
#include <cmath>

namespace vkiso::reference {

namespace {

// What sets one method apart: the lattice edges it can cut, and what each
// grid point triangulates in PASS 2, by the method's kind: its cell, or the
// tetrahedra it owns.
struct Rules {
    std::span<const tables::Slot> slots;
    CellTriangles cell;  // tables::CellKind::cube, else null
    TetsOf tets;         // tables::CellKind::tetrahedra, else null
    CellVertex extra;    // a cell's own vertex after its point's (mc33), else null
};

Rules rules_of(Method method) {
    if (std::size_t(method) >= kMethodCount) throw Error("invalid method");
    return {tables::kMethodSlots[std::size_t(method)], cell_triangles_of(method), tets_of(method), cell_vertex_of(method)};
}

}  // namespace

TetsOf tets_of(Method method) {
    switch (method) {
#define VKISO_TETS_CASE(m) \
    case Method::m: return m##_tets;
        VKISO_TET_METHODS(VKISO_TETS_CASE)
#undef VKISO_TETS_CASE
        default: return nullptr;  // a method that cuts cells
    }
}

CellVertex cell_vertex_of(Method method) { return method == Method::mc33 ? mc33_cell_vertex : nullptr; }

CellTriangles cell_triangles_of(Method method) {
    switch (method) {
#define VKISO_CELL_CASE(m) \
    case Method::m: return m##_triangles;
        VKISO_CUBE_METHODS(VKISO_CELL_CASE)
#undef VKISO_CELL_CASE
        default: return nullptr;  // a method that cuts tetrahedra
    }
}

Mesh extract(const VolumeView& volume, float iso, Method method) { return extract(volume, iso, method, nullptr); }

Mesh extract(const VolumeView& volume, float iso, Method method, PassSeconds* seconds, std::vector<PlaneOffset>* planes) {
    using Clock = std::chrono::steady_clock;
    volume.validate();
    validate_iso(iso);
    const Rules rules = rules_of(method);
    const Lattice lattice(volume, iso);
    Walk walk(lattice, rules.slots);
    Mesh mesh;
    Tets tets;
    const auto start = Clock::now();
    if (planes) planes->assign(std::size_t(walk.nz()) + 1, {});
    for (int k = 0; k < walk.nz(); ++k) {  // PASS 1: vertices
        if (planes) (*planes)[std::size_t(k)].vertices = mesh.positions.size();
        for (int j = 0; j < walk.ny(); ++j)
            for (int i = 0; i < walk.nx(); ++i) {
                walk.emit_vertices(i, j, k, mesh);
                if (rules.extra) rules.extra(walk, i, j, k, mesh);
            }
    }
    const auto middle = Clock::now();
    for (int k = 0; k < walk.nz(); ++k) {  // PASS 2: triangles
        if (planes) (*planes)[std::size_t(k)].triangles = mesh.indices.size() / 3;
        for (int j = 0; j < walk.ny(); ++j)
            for (int i = 0; i < walk.nx(); ++i) {
                if (rules.cell) {
                    rules.cell(walk, i, j, k, mesh.indices);
                    continue;
                }
                tets.clear();
                rules.tets(walk, i, j, k, tets);
                for (const tables::Tet* tet : tets) walk.triangulate(i, j, k, *tet, mesh.indices);
            }
    }
    if (planes) planes->back() = {mesh.positions.size(), mesh.indices.size() / 3};
    if (seconds) {
        seconds->vertices = std::chrono::duration<double>(middle - start).count();
        seconds->triangles = std::chrono::duration<double>(Clock::now() - middle).count();
    }
    return mesh;
}

}  // namespace vkiso::reference
