// Files: volumes in (read_volume), meshes out (Mesh.save) and back
// (read_mesh). The one file of the module that includes the toolbox's I/O
// headers.
#include "module.hpp"

#include <io/mesh/mesh_readers.hpp>
#include <io/mesh/mesh_writers.hpp>
#include <io/volume/volume_readers.hpp>

#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <array>
#include <memory>
#include <optional>
#include <string>

namespace vkiso::python {

void save_mesh(const PyMesh& mesh, const std::filesystem::path& path, bool quantize, const py::object& progress) {
    Reporter report(progress);
    report.stage("writing " + path.filename().string());
    report.run([&] {
        py::gil_scoped_release release;
        io::MeshFileNotes notes;
        notes.quantize = quantize;
        io::write_mesh(mesh.mesh, path, report.callback(), notes);
    });
    report.done();
    check_signals();
}

namespace {

// The file's samples as an array that owns the Volume (moved into a capsule,
// not copied), shaped by `order`, with spacing and origin as (x, y, z) and
// the index-to-world matrix (RAS) as 4 rows.
py::tuple read_volume(const std::string& path, const std::string& order,
                      const std::optional<std::array<std::size_t, 3>>& raw_dims, const std::string& raw_type,
                      const std::array<float, 3>& raw_spacing, bool big_endian, std::optional<std::size_t> frame,
                      const py::object& progress) {
    if (order != "zyx" && order != "xyz") throw Error("order must be \"zyx\" or \"xyz\", not \"" + order + "\"");
    if (raw_dims.has_value() != !raw_type.empty())
        throw Error(path + ": a raw file needs both raw_dims and raw_type");
    Reporter report(progress);
    report.stage("reading " + std::filesystem::path(path).filename().string());
    auto volume = std::make_unique<Volume>();
    report.run([&] {
        py::gil_scoped_release release;
        io::RawOptions raw;
        if (raw_dims) raw = {*raw_dims, raw_type, {raw_spacing[0], raw_spacing[1], raw_spacing[2]}, big_endian};
        // A time series needs volume=T: said in Python's words, not the command line's.
        if (!frame && !raw_dims && !io::is_dicom_path(path))
            if (const std::size_t frames = io::read_volume_planes(path, nullptr, {}).frames; frames > 1)
                throw Error(path + ": a time series of " + std::to_string(frames) +
                            " volumes (4-D); choose one with volume=T (0 to " + std::to_string(frames - 1) + ")");
        *volume = io::read_volume_file(path, raw_dims ? &raw : nullptr, report.callback(), {}, frame).volume;
    });
    report.done();
    check_signals();
    const py::dtype dt = dtype_of(volume->type);
    const auto item = static_cast<py::ssize_t>(dt.itemsize());
    const auto nx = static_cast<py::ssize_t>(volume->nx), ny = static_cast<py::ssize_t>(volume->ny),
               nz = static_cast<py::ssize_t>(volume->nz);
    const glm::vec3 spacing = volume->spacing, origin = volume->origin;
    const glm::dmat4 m = index_to_world(volume->unchecked_view());
    py::list affine;
    for (int r = 0; r < 4; ++r) affine.append(py::make_tuple(m[0][r], m[1][r], m[2][r], m[3][r]));
    void* data = volume->data();
    py::capsule owner(volume.get(), [](void* p) { delete static_cast<Volume*>(p); });
    volume.release();  // the capsule owns it now
    const bool zyx = order == "zyx";
    py::array array = zyx ? py::array(dt, {nz, ny, nx}, {nx * ny * item, nx * item, item}, data, owner)
                          : py::array(dt, {nx, ny, nz}, {item, nx * item, nx * ny * item}, data, owner);
    return py::make_tuple(array, py::make_tuple(spacing.x, spacing.y, spacing.z),
                          py::make_tuple(origin.x, origin.y, origin.z), affine);
}

std::shared_ptr<PyMesh> read_mesh(const std::filesystem::path& path, const py::object& progress) {
    auto out = std::make_shared<PyMesh>();
    Reporter report(progress);
    report.stage("reading " + path.filename().string());
    {
        py::gil_scoped_release release;
        out->mesh = io::read_mesh(path);
    }
    report.done();
    check_signals();
    return out;
}

}  // namespace

void bind_io(py::module_& m) {
    m.def("read_volume", &read_volume, py::arg("path"), py::arg("order") = "zyx", py::arg("raw_dims") = py::none(),
          py::arg("raw_type") = "", py::arg("raw_spacing") = std::array<float, 3>{1, 1, 1},
          py::arg("big_endian") = false, py::arg("volume") = py::none(), py::arg("progress") = py::none());
    m.def("read_mesh", &read_mesh, py::arg("path"), py::arg("progress") = py::none());
}

}  // namespace vkiso::python
