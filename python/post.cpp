// vkiso.Mesh's steps after extracting (issue 30, docs/postprocess.md): the C++
// library's functions (include/vkiso/post.hpp), each a new mesh, with the GIL
// released while they run.
#include "module.hpp"

#include <vkiso/post.hpp>

#include <pybind11/stl.h>

#include <cmath>
#include <memory>
#include <optional>
#include <string>

namespace vkiso::python {

namespace {

using Box = std::optional<std::pair<std::array<double, 3>, std::array<double, 3>>>;

std::optional<GridFaces> faces_of(const Box& box) {
    if (!box) return std::nullopt;
    return GridFaces{glm::dvec3(box->first[0], box->first[1], box->first[2]),
                     glm::dvec3(box->second[0], box->second[1], box->second[2])};
}

// A new PyMesh made by fn from m's mesh, keeping what the extraction reported.
template <class Fn>
std::shared_ptr<PyMesh> derived(const PyMesh& m, Fn&& fn) {
    auto out = std::make_shared<PyMesh>(PyMesh{{}, m.device, m.fallback, m.seconds, m.setup_seconds, m.notes});
    py::gil_scoped_release release;
    out->mesh = fn(m.mesh);
    return out;
}

py::dict info_dict(const PostOptions& o, const PostInfo& info) {
    py::dict d;
    d["components_before"] = info.components_before;
    d["components_after"] = info.components_after;
    d["smooth"] = o.smooth > 0 ? "taubin" : o.smooth_sinc > 0 ? "windowed_sinc" : "";
    d["decimated"] = info.decimated;
    d["triangles_before_decimation"] = info.decimation.triangles_before;
    d["triangles_after_decimation"] = info.decimation.triangles_after;
    d["decimation_error"] = info.decimation.error;
    d["decimation_relative_error"] = info.decimation.relative_error;
    d["decimation_max_deviation"] = info.decimation.max_deviation > 0 ? py::object(py::float_(info.decimation.max_deviation))
                                                                     : py::object(py::none());
    d["decimation_deviation_met"] = info.decimation.deviation_met;
    d["decimation_passes"] = info.decimation.passes;
    d["decimation_locked_vertices"] = info.decimation.locked_vertices;
    d["decimation_pieces"] = info.decimation.pieces;
    d["optimized"] = info.optimized;
    d["acmr_before"] = info.optimization.before.acmr;
    d["acmr_after"] = info.optimization.after.acmr;
    d["atvr_before"] = info.optimization.before.atvr;
    d["atvr_after"] = info.optimization.after.atvr;
    d["seconds"] = info.seconds;
    return d;
}

// max_deviation as Python gives it: "auto" (the mesh's mean edge), "off" or
// None (no bound), or a distance > 0.
double deviation_of(const py::object& v) {
    if (v.is_none()) return 0.0;
    if (py::isinstance<py::str>(v)) {
        const std::string s = v.cast<std::string>();
        if (s == "auto") return DecimateOptions::kMeanEdge;
        if (s == "off") return 0.0;
        throw Error("postprocess: max_deviation '" + s + "' is not 'auto', 'off', None or a distance > 0");
    }
    const double d = v.cast<double>();
    if (!(d > 0 && std::isfinite(d)))
        throw Error("postprocess: max_deviation " + std::to_string(d) + " is not a finite distance > 0 (or 'auto', 'off', None)");
    return d;
}

}  // namespace

py::list components_list(const Mesh& mesh) {
    std::vector<Component> list;
    {
        py::gil_scoped_release release;
        list = components(mesh);
    }
    py::list out;
    for (const Component& c : list) {
        py::dict d;
        d["first_triangle"] = c.first_triangle;
        d["triangles"] = c.triangles;
        d["vertices"] = c.vertices;
        d["area"] = c.area;
        d["closed"] = c.closed;
        d["volume"] = c.closed ? py::object(py::float_(c.volume)) : py::object(py::none());
        d["lo"] = py::make_tuple(c.lo.x, c.lo.y, c.lo.z);
        d["hi"] = py::make_tuple(c.hi.x, c.hi.y, c.hi.z);
        out.append(d);
    }
    return out;
}

void bind_post(py::module_& m) {
    auto cls = py::reinterpret_borrow<py::class_<PyMesh, std::shared_ptr<PyMesh>>>(m.attr("Mesh"));
    // Each method's documentation is its Python wrapper's (vkiso/__init__.py).
    cls.def("_components", [](const PyMesh& p) { return components_list(p.mesh); })
        .def("_keep_largest_component",
             [](const PyMesh& p) { return derived(p, [](const Mesh& x) { return keep_largest_component(x); }); })
        .def("_drop_small_components",
             [](const PyMesh& p, std::size_t n) { return derived(p, [n](const Mesh& x) { return drop_small_components(x, n); }); },
             py::arg("min_triangles"))
        .def("_fill_cavities", [](const PyMesh& p) { return derived(p, [](const Mesh& x) { return fill_cavities(x); }); })
        .def(
            "_postprocess",
            [](const PyMesh& p, bool largest, std::size_t min_component, bool fill, unsigned smooth, unsigned smooth_sinc,
               double pass_band, double decimate, double max_error, const py::object& max_deviation, bool optimize,
               const Box& grid_box, double unit_scale, unsigned threads, const py::object& progress) {
                PostOptions o;
                o.largest = largest;
                o.min_component = min_component;
                o.fill_cavities = fill;
                o.smooth = smooth;
                o.smooth_sinc = smooth_sinc;
                o.sinc_pass_band = pass_band;
                o.decimate = decimate;
                o.max_error = max_error;
                o.max_deviation = deviation_of(max_deviation);
                o.optimize = optimize;
                o.unit_scale = unit_scale;
                o.threads = threads;
                validate(o);
                const std::optional<GridFaces> faces = faces_of(grid_box);
                PostInfo info;
                Reporter report(progress);
                report.stage("post-processing");
                auto out = derived(p, [&](const Mesh& x) { return post_process(x, o, faces ? &*faces : nullptr, &info); });
                report.done();
                check_signals();
                return py::make_tuple(out, info_dict(o, info));
            },
            py::arg("largest") = false, py::arg("min_component") = 0, py::arg("fill_cavities") = false,
            py::arg("smooth") = 0, py::arg("smooth_sinc") = 0, py::arg("pass_band") = 0.1, py::arg("decimate") = 1.0,
            py::arg("max_error") = 0.0, py::arg("max_deviation") = "auto", py::arg("optimize") = false,
            py::arg("grid_box") = py::none(), py::arg("unit_scale") = 1.0, py::arg("threads") = 0,
            py::arg("progress") = py::none())
        .def(
            "_clean_smooth_decimate",
            [](const PyMesh& p, double ratio, const Box& grid_box) {
                const std::optional<GridFaces> faces = faces_of(grid_box);
                return derived(p, [&](const Mesh& x) { return clean_smooth_decimate(x, faces ? &*faces : nullptr, ratio); });
            },
            py::arg("ratio") = 0.25, py::arg("grid_box") = py::none());
    m.def(
        "vertex_cache_figures",
        [](const PyMesh& p) {
            const VertexCacheFigures f = vertex_cache_figures(p.mesh);
            return py::make_tuple(f.acmr, f.atvr);
        },
        py::arg("mesh"));
}

}  // namespace vkiso::python
