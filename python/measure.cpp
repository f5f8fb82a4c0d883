// Measurements (vkiso measure, vkiso compare) and the paper's objects, with
// the figures under the names the CLI's --json gives them.
#include "module.hpp"

#include <measure/measure.hpp>
#include <objects/objects.hpp>

#include <pybind11/stl.h>

#include <array>
#include <cstring>
#include <memory>
#include <optional>
#include <string>

namespace vkiso::python {

namespace {

// What `vkiso measure MESH [--object O --grid G] --json` prints, computed the
// same way (src/cli/measure.cpp).
py::dict measure_mesh(const PyMesh& m, const std::string& object, const std::array<std::size_t, 3>& grid) {
    py::dict j;
    const Mesh& mesh = m.mesh;
    measure::Counts counts;
    measure::EdgeCounts edges;
    double area = 0;
    std::optional<double> volume_below, volume_above, p_err;
    std::optional<std::string> enclosed_side;
    std::optional<objects::ReferenceValues> ref;
    check_signals();
    {
        py::gil_scoped_release release;
        counts = measure::counts(mesh);
        edges = measure::edge_counts(mesh);
        area = measure::surface_area(mesh);
        // Without the grid, a closed, consistently oriented mesh gives the
        // side it encloses (src/cli/measure.cpp); an open one neither.
        if (edges.closed() && edges.misoriented == 0) {
            const measure::EnclosedSide enclosed = measure::enclosed_side(mesh);
            (enclosed.above_iso ? volume_above : volume_below) = enclosed.volume;
            enclosed_side = enclosed.above_iso ? "above_iso" : "below_iso";
        }
        if (!object.empty()) {
            const objects::Object o = objects::parse_object(object);
            const Volume v = objects::sample_object(o, grid);
            const glm::dvec3 centre = objects::grid_centre(grid);
            volume_below = measure::enclosed_volume(mesh, v, 0.0f);
            volume_above = measure::box_volume(measure::grid_box(v)) - *volume_below;
            enclosed_side = "grid_box";
            p_err = measure::position_error(drop_degenerate(mesh), [&](const glm::dvec3& p) {
                return objects::surface_distance(o, p - centre);
            });
            ref = objects::reference_values(o, grid);
        }
    }
    j["triangles"] = counts.triangles;
    j["vertices"] = counts.vertices;
    j["triangles_nondegenerate"] = counts.triangles_nondegenerate;
    j["vertices_nondegenerate"] = counts.vertices_nondegenerate;
    j["area"] = area;
    j["closed"] = edges.closed();
    j["edges"] = edges.edges;
    j["boundary_edges"] = edges.boundary;
    j["nonmanifold_edges"] = edges.nonmanifold;
    j["misoriented_edges"] = edges.misoriented;
    const py::list parts = components_list(mesh);
    j["component_count"] = py::len(parts);
    // As `vkiso measure --json`: lists, not tuples, for the boxes.
    for (py::handle part : parts) {
        py::dict d = py::reinterpret_borrow<py::dict>(part);
        d["lo"] = py::list(d["lo"]);
        d["hi"] = py::list(d["hi"]);
    }
    j["components"] = parts;
    j["volume_below_iso"] = volume_below ? py::object(py::float_(*volume_below)) : py::object(py::none());
    j["volume_above_iso"] = volume_above ? py::object(py::float_(*volume_above)) : py::object(py::none());
    j["enclosed_side"] = enclosed_side ? py::object(py::str(*enclosed_side)) : py::object(py::none());
    if (ref) {
        j["object"] = object;
        j["grid"] = grid;
        j["p_err"] = *p_err;
        j["area_reference"] = ref->area;
        j["volume_reference"] = ref->volume;
        j["area_error"] = (area - ref->area) / ref->area;
        j["volume_error"] = (*volume_below - ref->volume) / ref->volume;
    }
    check_signals();
    return j;
}

py::dict side(const measure::OneSided& s) {
    py::dict d;
    d["max"] = s.max;
    d["mean"] = s.mean;
    d["rms"] = s.rms;
    d["samples"] = s.samples;
    d["vertex_samples"] = s.vertex_samples;
    d["edge_samples"] = s.edge_samples;
    d["face_samples"] = s.face_samples;
    d["samples_per_area"] = s.samples_per_area;
    return d;
}

// `vkiso compare A B --json`: Metro's distances both ways.
py::dict compare(const PyMesh& a, const PyMesh& b, double samples_per_area, unsigned threads,
                 const py::object& progress) {
    if (samples_per_area < 0.0) throw Error("compare: samples_per_area must not be negative");
    Reporter report(progress);
    report.stage("comparing");
    measure::Comparison c;
    // A comparison of large meshes takes many seconds: Ctrl-C stops it. The
    // calling thread takes the GIL every 20 ms to ask (PyErr_CheckSignals
    // answers on the main thread only), and the KeyboardInterrupt it sets
    // is raised once compare() has stopped its workers.
    measure::Sampling sampling{samples_per_area, threads, {}};
    bool interrupted = false;
    sampling.cancelled = [&interrupted] {
        py::gil_scoped_acquire gil;
        interrupted = interrupted || PyErr_CheckSignals() != 0;
        return interrupted;
    };
    try {
        py::gil_scoped_release release;
        c = measure::compare(a.mesh, b.mesh, sampling);
    } catch (const measure::Cancelled&) {
        if (interrupted) throw py::error_already_set();
        throw;
    }
    report.done();
    check_signals();
    py::dict d;
    d["hausdorff"] = c.hausdorff;
    d["forward"] = side(c.forward);
    d["backward"] = side(c.backward);
    return d;
}

// A paper object sampled as `vkiso extract --object` samples it, as a
// float32 array [z, y, x].
py::array sample_object(const std::string& spec, const std::array<std::size_t, 3>& grid) {
    auto volume = std::make_unique<Volume>();
    {
        py::gil_scoped_release release;
        *volume = objects::sample_object(objects::parse_object(spec), grid);
    }
    const auto nx = static_cast<py::ssize_t>(volume->nx), ny = static_cast<py::ssize_t>(volume->ny),
               nz = static_cast<py::ssize_t>(volume->nz);
    void* data = volume->data();
    py::capsule owner(volume.get(), [](void* p) { delete static_cast<Volume*>(p); });
    volume.release();  // the capsule owns it now
    const py::ssize_t item = sizeof(float);
    return py::array(py::dtype::of<float>(), {nz, ny, nx}, {nx * ny * item, nx * item, item}, data, owner);
}

}  // namespace

void bind_measure(py::module_& m) {
    m.def("measure", &measure_mesh, py::arg("mesh"), py::arg("object") = "",
          py::arg("grid") = std::array<std::size_t, 3>{64, 64, 64});
    m.def("compare", &compare, py::arg("a"), py::arg("b"), py::arg("samples_per_area") = 0.0,
          py::arg("threads") = 0u, py::arg("progress") = py::none());
    m.def("sample_object", &sample_object, py::arg("spec"), py::arg("grid") = std::array<std::size_t, 3>{64, 64, 64});
}

}  // namespace vkiso::python
