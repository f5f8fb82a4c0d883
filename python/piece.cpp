// Pieces of a grid for vkiso.dask (issue 32): extract_piece on a worker's
// box of samples, and the one-machine mesh's last steps on the joined mesh.
#include "module.hpp"

#include <core/host_pages.hpp>
#include <vkiso/vkiso.hpp>

#include <pybind11/stl.h>

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace vkiso::python {

namespace {

// A numpy array over `v`'s memory, which it takes (no copy): `columns` per
// row (0: one dimension).
template <class T>
py::array owned(std::vector<T>&& v, std::size_t rows, std::size_t columns) {
    auto* held = new std::vector<T>(std::move(v));
    py::capsule owner(held, [](void* p) { delete static_cast<std::vector<T>*>(p); });
    using Item = std::conditional_t<std::is_same_v<T, glm::vec3>, float, T>;
    const auto item = py::ssize_t(sizeof(Item));
    if (columns == 0) return py::array(py::dtype::of<Item>(), {py::ssize_t(rows)}, {item}, held->data(), owner);
    return py::array(py::dtype::of<Item>(), {py::ssize_t(rows), py::ssize_t(columns)}, {py::ssize_t(columns) * item, item},
                     held->data(), owner);
}

using Triple = std::array<std::size_t, 3>;

// (positions, normals, corners, foreign_keys, vertex_rows, triangle_rows,
// face_keys, face_vertices, lo, hi), as MeshPiece holds them, the arrays
// taking its vectors. `on_grid`: in grid coordinates, facing out of the
// region below the iso, whatever the frame and `inside` (for a joined mesh
// that finish_joined completes).
py::tuple piece(py::array box, float iso, const std::string& method, const std::array<float, 3>& spacing,
                const std::array<float, 3>& origin, const Affine& affine, const std::string& inside, const Triple& grid,
                const Triple& first, const Triple& own_begin, const Triple& own_end, unsigned threads, bool on_grid) {
    check_signals();
    VolumeView view = view_of(box, "zyx", spacing, origin, affine);
    ExtractOptions options{parse_method(method), iso, "cpu", false};
    options.inside = on_grid ? Inside::below : parse_inside(inside);
    if (on_grid) view.frame = glm::dmat4(1.0);
    MeshPiece p;
    {
        py::gil_scoped_release release;
        p = extract_piece(view, PieceRequest{grid, first, own_begin, own_end, threads}, options);
    }
    check_signals();
    const std::size_t n = p.mesh.vertex_count(), m = p.mesh.triangle_count();
    const std::size_t rows = p.vertex_rows.size(), faces = p.face_keys.size(), foreign = p.foreign_keys.size();
    return py::make_tuple(owned(std::move(p.mesh.positions), n, 3), owned(std::move(p.mesh.normals), n, 3),
                          owned(std::move(p.mesh.indices), m, 3), owned(std::move(p.foreign_keys), foreign, 0),
                          owned(std::move(p.vertex_rows), rows, 0), owned(std::move(p.triangle_rows), rows, 0),
                          owned(std::move(p.face_keys), faces, 0), owned(std::move(p.face_vertices), faces, 0), p.lo,
                          p.hi);
}

// The steps extract() takes after extracting on the grid, on a joined grid
// mesh: drop_degenerate, the frame (of a volume placed by spacing, origin
// or affine, as view_of places one), the facing.
std::shared_ptr<PyMesh> finish(const PyMesh& grid_mesh, bool drop, const std::array<float, 3>& spacing,
                               const std::array<float, 3>& origin, const Affine& affine, const std::string& inside) {
    const Inside side = parse_inside(inside);
    VolumeView place;
    place.spacing = {spacing[0], spacing[1], spacing[2]};
    place.origin = {origin[0], origin[1], origin[2]};
    if (affine) {
        glm::dmat4 m;
        for (int r = 0; r < 4; ++r)
            for (int c = 0; c < 4; ++c) m[c][r] = (*affine)[std::size_t(4 * r + c)];
        place.set_index_to_world(m);
    }
    auto out = std::make_shared<PyMesh>();
    {
        py::gil_scoped_release release;
        out->mesh = drop ? drop_degenerate(grid_mesh.mesh) : grid_mesh.mesh;
        transform_mesh(out->mesh, place.frame);
        if (side == Inside::above) reverse_facing(out->mesh);
    }
    return out;
}

// A mesh of n vertices and m triangles, every value zero, with writable
// n x 3 and m x 3 views of its positions, normals and indices, for
// vkiso.dask's join to scatter the pieces into: no copy of the joined mesh.
// The views must be dropped before the mesh is handed out (its own views are
// read-only: measure and save trust that no write reaches them).
py::tuple mesh_for_join(std::size_t n, std::size_t m) {
    auto out = std::make_shared<PyMesh>();
    {
        py::gil_scoped_release release;
        // On huge pages, as the fast path's mesh: a fresh 4 KiB page is a
        // hypervisor's fault on the CI's machines, most of the join's time.
        resize_huge(out->mesh.positions, n);
        resize_huge(out->mesh.normals, n);
        resize_huge(out->mesh.indices, 3 * m);
    }
    py::object owner = py::cast(out);
    const auto view = [&](void* data, std::size_t rows, const py::dtype& dt) {
        const auto item = py::ssize_t(dt.itemsize());
        return py::array(dt, {py::ssize_t(rows), py::ssize_t(3)}, {3 * item, item}, data, owner);
    };
    return py::make_tuple(owner, view(out->mesh.positions.data(), n, py::dtype::of<float>()),
                          view(out->mesh.normals.data(), n, py::dtype::of<float>()),
                          view(out->mesh.indices.data(), m, py::dtype::of<std::uint32_t>()));
}

}  // namespace

void bind_piece(py::module_& m) {
    m.def("extract_piece", &piece, py::arg("box"), py::arg("iso"), py::arg("method"), py::arg("spacing"), py::arg("origin"),
          py::arg("affine"), py::arg("inside"), py::arg("grid"), py::arg("first"), py::arg("own_begin"), py::arg("own_end"),
          py::arg("threads"), py::arg("on_grid"));
    m.def("finish_joined", &finish, py::arg("mesh"), py::arg("drop_degenerate"), py::arg("spacing"), py::arg("origin"),
          py::arg("affine"), py::arg("inside"));
    m.def("mesh_for_join", &mesh_for_join, py::arg("vertices"), py::arg("triangles"));
    m.attr("piece_margin") = kPieceMargin;
}

}  // namespace vkiso::python
