// The `vkiso._vkiso` extension: the public API of include/vkiso (extract,
// meshes, the GPU extractor and resident volumes, devices) over numpy arrays.
// The Python layer (vkiso/__init__.py) converts other dtypes and adds
// marching_cubes; io.cpp and measure.cpp bind the toolbox.
#include "module.hpp"

#include <vkiso/gpu.hpp>
#include <vkiso/vkiso.hpp>

#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace vkiso::python {

namespace {

using Clock = std::chrono::steady_clock;

static_assert(sizeof(glm::vec3) == 3 * sizeof(float), "positions are read as n x 3 float32");

double since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

SampleType sample_type_of(const py::dtype& dt) {
    // Native byte order only: the extractors read the machine's order.
    if (dt.attr("isnative").cast<bool>()) {
        if (dt.kind() == 'u' && dt.itemsize() == 1) return SampleType::u8;
        if (dt.kind() == 'i' && dt.itemsize() == 1) return SampleType::i8;
        if (dt.kind() == 'u' && dt.itemsize() == 2) return SampleType::u16;
        if (dt.kind() == 'i' && dt.itemsize() == 2) return SampleType::i16;
        if (dt.kind() == 'f' && dt.itemsize() == 4) return SampleType::f32;
    }
    throw Error("volume: dtype " + py::str(static_cast<const py::object&>(dt)).cast<std::string>() +
                " is not read in place (uint8, int8, uint16, int16, float32 in native byte order); "
                "vkiso.extract converts other dtypes");
}

glm::vec3 vec(const std::array<float, 3>& a) { return {a[0], a[1], a[2]}; }
py::tuple tuple_of(const glm::vec3& v) { return py::make_tuple(v.x, v.y, v.z); }

// n x 3 views of the mesh's vectors, the mesh object their base.
py::array rows(py::handle owner, const void* data, std::size_t n, const py::dtype& dt) {
    const auto item = static_cast<py::ssize_t>(dt.itemsize());
    return py::array(dt, {static_cast<py::ssize_t>(n), py::ssize_t(3)}, {3 * item, item}, data, owner);
}

// Copies an n x 3 array into vectors of T (3 values each); for Mesh(...).
template <class T>
py::array_t<T, py::array::c_style | py::array::forcecast> n_by_3(const py::object& a, const char* what) {
    auto arr = py::array_t<T, py::array::c_style | py::array::forcecast>::ensure(a);
    if (!arr || arr.ndim() != 2 || arr.shape(1) != 3)
        throw py::value_error(std::string("Mesh: ") + what + " must be an n x 3 array");
    return arr;
}

std::shared_ptr<PyMesh> make_mesh(const py::object& positions, const py::object& triangles, const py::object& normals) {
    auto p = n_by_3<float>(positions, "positions");
    auto t = n_by_3<std::int64_t>(triangles, "triangles");
    auto out = std::make_shared<PyMesh>();
    const auto n = static_cast<std::size_t>(p.shape(0));
    out->mesh.positions.resize(n);
    std::memcpy(out->mesh.positions.data(), p.data(), n * sizeof(glm::vec3));
    if (normals.is_none()) {
        out->mesh.normals.assign(n, glm::vec3(0.0f));  // zero: "the gradient vanishes" (no normals given)
    } else {
        auto nn = n_by_3<float>(normals, "normals");
        if (static_cast<std::size_t>(nn.shape(0)) != n) throw py::value_error("Mesh: normals and positions differ in length");
        out->mesh.normals.resize(n);
        std::memcpy(out->mesh.normals.data(), nn.data(), n * sizeof(glm::vec3));
    }
    const auto m = static_cast<std::size_t>(t.shape(0));
    out->mesh.indices.resize(3 * m);
    const std::int64_t* ti = t.data();
    for (std::size_t i = 0; i < 3 * m; ++i) {
        if (ti[i] < 0 || static_cast<std::uint64_t>(ti[i]) >= n)
            throw py::value_error("Mesh: triangle " + std::to_string(i / 3) + " names vertex " + std::to_string(ti[i]) +
                                  " of " + std::to_string(n));
        out->mesh.indices[i] = static_cast<std::uint32_t>(ti[i]);
    }
    return out;
}

std::shared_ptr<PyMesh> wrap(Mesh&& mesh, const ExtractInfo& info) {
    auto out = std::make_shared<PyMesh>();
    out->mesh = std::move(mesh);
    out->device = info.device;
    out->fallback = info.fallback;
    out->seconds = info.seconds;
    out->setup_seconds = info.setup_seconds;
    return out;
}

std::shared_ptr<PyMesh> extract_array(const py::array& volume, float iso, const std::string& method,
                                const std::array<float, 3>& spacing, const std::array<float, 3>& origin,
                                const std::string& device, bool drop, const std::string& order) {
    check_signals();
    const VolumeView view = view_of(volume, order, spacing, origin);
    const ExtractOptions options{parse_method(method), iso, device, drop};
    ExtractInfo info;
    Mesh mesh;
    {
        // The samples stay alive through `volume`, which this call holds.
        py::gil_scoped_release release;
        mesh = vkiso::extract(view, options, &info);
    }
    check_signals();
    return wrap(std::move(mesh), info);
}

// --- the extractor ------------------------------------------------------------

// One device for many extractions. The CPU devices have no Vulkan state; a
// Vulkan one keeps its context and pipelines. gpu::Extractor runs one
// extraction at a time, and Python threads may share the object while the GIL
// is released, hence the mutex.
struct ExtractorState {
    std::mutex mutex;
    std::string device;    // what runs: "cpu", "reference" or the Vulkan device's label
    std::string fallback;  // "auto" without Vulkan: why
    double setup_seconds = 0;
    std::unique_ptr<gpu::Context> context;      // declared before the extractor: destroyed after it
    std::unique_ptr<gpu::Extractor> extractor;  // null on the CPU devices
};

struct PyExtractor {
    std::shared_ptr<ExtractorState> state;
};

// A volume kept for new iso-values: on a Vulkan device, its samples and
// min/max structure in device memory; on the CPU, a copy of its samples (so
// that, as on a GPU, later writes to the array do not reach it).
struct PyResident {
    std::shared_ptr<ExtractorState> state;  // declared first: the context outlives `gpu`
    gpu::ResidentVolume gpu;
    Volume host;
    std::size_t nx = 0, ny = 0, nz = 0;
    glm::vec3 spacing{1.0f}, origin{0.0f};
    SampleType type = SampleType::f32;
};

PyExtractor make_extractor(const std::string& device, bool validation) {
    PyExtractor out{std::make_shared<ExtractorState>()};
    ExtractorState& s = *out.state;
    const auto start = Clock::now();
    if (device == "cpu" || device == "reference") {
        s.device = device;
        return out;
    }
    {
        py::gil_scoped_release release;
        gpu::ContextOptions options;
        options.device = device;
        options.validation = validation;
        try {
            s.context = std::make_unique<gpu::Context>(options);
        } catch (const Error& e) {
            // As vkiso::extract does: "auto" without a Vulkan device runs on the CPU.
            if (device != "auto") throw;
            s.fallback = e.what();
        }
        if (s.context) s.extractor = std::make_unique<gpu::Extractor>(*s.context);
    }
    s.device = s.context ? gpu::device_label(s.context->info()) : "cpu";
    s.setup_seconds = since(start);
    return out;
}

// The mesh with what the extractor's device and the clock say of it.
std::shared_ptr<PyMesh> finish(Mesh&& mesh, const ExtractorState& s, Clock::time_point start) {
    ExtractInfo info;
    info.device = s.device;
    info.fallback = s.fallback;
    info.seconds = since(start);
    return wrap(std::move(mesh), info);
}

std::shared_ptr<PyMesh> extract_view(ExtractorState& s, const VolumeView& view, float iso, Method method, bool drop) {
    Mesh mesh;
    Clock::time_point start;
    {
        py::gil_scoped_release release;
        std::lock_guard lock(s.mutex);
        start = Clock::now();
        if (s.extractor) {
            mesh = s.extractor->extract(view, iso, method);
        } else {
            const ExtractOptions options{method, iso, s.device == "reference" ? "reference" : "cpu", false};
            mesh = vkiso::extract(view, options);
        }
        if (drop) mesh = drop_degenerate(mesh);
    }
    check_signals();
    return finish(std::move(mesh), s, start);
}

std::shared_ptr<PyMesh> extract_resident(PyResident& r, float iso, const std::string& method, bool drop) {
    check_signals();
    const Method m = parse_method(method);
    ExtractorState& s = *r.state;
    if (!s.extractor) return extract_view(s, r.host.unchecked_view(), iso, m, drop);
    validate_iso(iso);
    Mesh mesh;
    Clock::time_point start;
    {
        py::gil_scoped_release release;
        std::lock_guard lock(s.mutex);
        start = Clock::now();
        mesh = s.extractor->extract(r.gpu, iso, m);
        if (drop) mesh = drop_degenerate(mesh);
    }
    check_signals();
    return finish(std::move(mesh), s, start);
}

std::shared_ptr<PyResident> upload(PyExtractor& e, const py::array& volume, const std::array<float, 3>& spacing,
                                   const std::array<float, 3>& origin, const std::string& order) {
    check_signals();
    const VolumeView view = view_of(volume, order, spacing, origin);
    auto r = std::make_shared<PyResident>();
    r->state = e.state;
    r->nx = view.nx, r->ny = view.ny, r->nz = view.nz;
    r->spacing = view.spacing, r->origin = view.origin, r->type = view.type;
    ExtractorState& s = *e.state;
    {
        py::gil_scoped_release release;
        if (s.extractor) {
            std::lock_guard lock(s.mutex);
            r->gpu = s.extractor->upload(view);
        } else {
            view.validate();  // now, as a GPU upload does, not at the first extraction
            r->host = Volume::of_type(view.type, view.nx, view.ny, view.nz);
            r->host.spacing = view.spacing;
            r->host.origin = view.origin;
            std::memcpy(r->host.data(), view.data, view.bytes());
        }
    }
    check_signals();
    return r;
}

py::dict device_dict(const gpu::DeviceInfo& d) {
    py::dict out;
    out["index"] = d.index;
    out["name"] = d.name;
    out["type"] = d.type;
    out["driver"] = d.driver;
    out["driver_info"] = d.driver_info;
    out["api_version"] = d.api_version;
    out["lavapipe"] = d.lavapipe;
    out["usable"] = d.usable;
    out["why_unusable"] = d.why_unusable;
    out["select_as"] = gpu::select_as(d);
    out["subgroup_size"] = d.subgroup_size;
    out["max_storage_buffer_range"] = d.max_storage_buffer_range;
    out["device_local_heap_bytes"] = d.device_local_heap_bytes;
    out["denorm_preserve"] = d.denorm_preserve;
    return out;
}

// The cell each triangle lies in, as (i, j, k): the floor of its centroid in
// index space, clamped to the grid's cells. A triangle in the plane of a cell
// face (possible only with samples equal to the iso) gets the cell above.
std::vector<std::array<std::int32_t, 3>> triangle_cells(const Mesh& mesh, const VolumeView& v) {
    const std::size_t dims[3] = {v.nx, v.ny, v.nz};
    std::vector<std::array<std::int32_t, 3>> out(mesh.triangle_count());
    for (std::size_t t = 0; t < out.size(); ++t) {
        const glm::vec3& a = mesh.positions[mesh.indices[3 * t]];
        const glm::vec3& b = mesh.positions[mesh.indices[3 * t + 1]];
        const glm::vec3& c = mesh.positions[mesh.indices[3 * t + 2]];
        for (int axis = 0; axis < 3; ++axis) {
            const double centre = (double(a[axis]) + b[axis] + c[axis]) / 3.0;
            const double index = std::floor((centre - v.origin[axis]) / v.spacing[axis]);
            const double top = double(dims[axis]) - 2.0;
            out[t][axis] = static_cast<std::int32_t>(std::clamp(index, 0.0, top));
        }
    }
    return out;
}

py::array_t<std::int32_t> cells_array(const PyMesh& m, const py::array& volume, const std::string& order,
                                      const std::array<float, 3>& spacing, const std::array<float, 3>& origin) {
    const VolumeView v = view_of(volume, order, spacing, origin);
    std::vector<std::array<std::int32_t, 3>> cells;
    {
        py::gil_scoped_release release;
        cells = triangle_cells(m.mesh, v);
    }
    py::array_t<std::int32_t> out({static_cast<py::ssize_t>(cells.size()), py::ssize_t(3)});
    if (!cells.empty()) std::memcpy(out.mutable_data(), cells.data(), cells.size() * sizeof(cells[0]));
    return out;
}

// scikit-image's `values`: for each vertex, the largest range (max - min) of
// the 8 samples of a cell whose triangles use it (its Cell.add_face keeps
// the largest such range, computed on samples minus the level, over cells
// that straddle it: exactly max - min). Vertices no triangle uses get 0.
py::array_t<float> vertex_values(const PyMesh& m, const py::array& volume, const std::string& order,
                                 const std::array<float, 3>& spacing, const std::array<float, 3>& origin) {
    const VolumeView v = view_of(volume, order, spacing, origin);
    py::array_t<float> out(static_cast<py::ssize_t>(m.mesh.vertex_count()));
    float* values = out.mutable_data();
    {
        py::gil_scoped_release release;
        std::fill(values, values + m.mesh.vertex_count(), 0.0f);
        const auto cells = triangle_cells(m.mesh, v);
        for (std::size_t t = 0; t < cells.size(); ++t) {
            const auto [i, j, k] = cells[t];
            float lo = v.at(i, j, k), hi = lo;
            for (int c = 1; c < 8; ++c) {
                const float s = v.at(i + (c & 1), j + ((c >> 1) & 1), k + (c >> 2));
                lo = std::min(lo, s);
                hi = std::max(hi, s);
            }
            for (int corner = 0; corner < 3; ++corner) {
                float& value = values[m.mesh.indices[3 * t + corner]];
                value = std::max(value, hi - lo);
            }
        }
    }
    return out;
}

}  // namespace

py::dtype dtype_of(SampleType type) {
    switch (type) {
        case SampleType::u8: return py::dtype::of<std::uint8_t>();
        case SampleType::i8: return py::dtype::of<std::int8_t>();
        case SampleType::u16: return py::dtype::of<std::uint16_t>();
        case SampleType::i16: return py::dtype::of<std::int16_t>();
        case SampleType::f32: break;
    }
    return py::dtype::of<float>();
}

VolumeView view_of(const py::array& array, const std::string& order, const std::array<float, 3>& spacing,
                   const std::array<float, 3>& origin) {
    if (order != "zyx" && order != "xyz") throw Error("order must be \"zyx\" or \"xyz\", not \"" + order + "\"");
    if (array.ndim() != 3)
        throw Error("volume: expected a 3-D array, got " + std::to_string(array.ndim()) + "-D");
    const bool zyx = order == "zyx";
    const int flag = zyx ? py::array::c_style : py::array::f_style;
    if ((array.flags() & flag) == 0)
        throw Error(std::string("volume: the array is not ") + (zyx ? "C" : "Fortran") +
                    "-contiguous, and vkiso reads it in place; copy it with " +
                    (zyx ? "numpy.ascontiguousarray(volume)" : "numpy.asfortranarray(volume)") + " first");
    VolumeView v;
    v.type = sample_type_of(array.dtype());
    const auto n = [&](int axis) { return static_cast<std::size_t>(array.shape(axis)); };
    v.nx = zyx ? n(2) : n(0);
    v.ny = n(1);
    v.nz = zyx ? n(0) : n(2);
    v.spacing = vec(spacing);
    v.origin = vec(origin);
    v.data = array.data();
    v.validate_shape();
    return v;
}

std::shared_ptr<PyMesh> bound_drop_degenerate(const PyMesh& m) {
    auto out = std::make_shared<PyMesh>(PyMesh{{}, m.device, m.fallback, m.seconds, m.setup_seconds});
    {
        py::gil_scoped_release release;
        out->mesh = drop_degenerate(m.mesh);
    }
    return out;
}

}  // namespace vkiso::python

PYBIND11_MODULE(_vkiso, m) {
    using namespace vkiso;
    using namespace vkiso::python;
    m.doc() = "vkiso's C++ core; use the `vkiso` package, which documents it.";

    // vkiso::Error is a ValueError (most are bad input: a volume, a file, a
    // method name, as scikit-image raises) and a RuntimeError (a device that
    // failed), so either except clause catches it.
    static py::handle error_type = PyErr_NewException(
        "vkiso.Error", py::make_tuple(py::handle(PyExc_ValueError), py::handle(PyExc_RuntimeError)).release().ptr(),
        nullptr);
    m.attr("Error") = error_type;
    py::register_exception_translator([](std::exception_ptr p) {
        try {
            if (p) std::rethrow_exception(p);
        } catch (const Error& e) {
            PyErr_SetString(error_type.ptr(), e.what());
        }
    });

    py::class_<PyMesh, std::shared_ptr<PyMesh>>(
        m, "Mesh",
        "A welded, indexed triangle mesh. positions (n x 3 float32, world units, x y z), normals (n x 3\n"
        "float32, unit, toward increasing values; zero where the gradient vanishes) and triangles (m x 3\n"
        "uint32, counter-clockwise seen from higher values) are views of the mesh's own memory.\n"
        "Mesh(positions, triangles, normals=None) copies anyone's arrays into one (for measure, compare, save).")
        .def(py::init(&make_mesh), py::arg("positions"), py::arg("triangles"), py::arg("normals") = py::none())
        .def_property_readonly("positions",
                               [](py::object self) {
                                   const Mesh& mesh = self.cast<const PyMesh&>().mesh;
                                   return rows(self, mesh.positions.data(), mesh.vertex_count(), py::dtype::of<float>());
                               })
        .def_property_readonly("normals",
                               [](py::object self) {
                                   const Mesh& mesh = self.cast<const PyMesh&>().mesh;
                                   return rows(self, mesh.normals.data(), mesh.normals.size(), py::dtype::of<float>());
                               })
        .def_property_readonly("triangles",
                               [](py::object self) {
                                   const Mesh& mesh = self.cast<const PyMesh&>().mesh;
                                   return rows(self, mesh.indices.data(), mesh.triangle_count(),
                                               py::dtype::of<std::uint32_t>());
                               })
        .def_property_readonly("vertex_count", [](const PyMesh& p) { return p.mesh.vertex_count(); })
        .def_property_readonly("triangle_count", [](const PyMesh& p) { return p.mesh.triangle_count(); })
        .def_readonly("device", &PyMesh::device)
        .def_readonly("fallback", &PyMesh::fallback)
        .def_readonly("seconds", &PyMesh::seconds)
        .def_readonly("setup_seconds", &PyMesh::setup_seconds)
        .def("drop_degenerate", &bound_drop_degenerate,
             "A new mesh with the edges whose ends coincide collapsed and their zero-area triangles dropped\n"
             "where that keeps a closed 2-manifold one (vkiso extract --drop-degenerate).")
        .def("save", &save_mesh, py::arg("path"),
             "Writes the mesh as binary PLY, OBJ, binary STL or glTF binary (.glb), by the extension;\n"
             "atomically: the file is complete or absent.")
        .def("__eq__", [](const PyMesh& a, const PyMesh& b) { return a.mesh == b.mesh; })
        .def("__repr__", [](const PyMesh& p) {
            return "<vkiso.Mesh: " + std::to_string(p.mesh.vertex_count()) + " vertices, " +
                   std::to_string(p.mesh.triangle_count()) + " triangles" +
                   (p.device.empty() ? std::string() : ", from " + p.device) + ">";
        });

    m.def("extract", &extract_array, py::arg("volume"), py::arg("iso"), py::arg("method"), py::arg("spacing"),
          py::arg("origin"), py::arg("device"), py::arg("drop_degenerate"), py::arg("order"));

    py::class_<PyResident, std::shared_ptr<PyResident>>(
        m, "ResidentVolume",
        "A volume kept by an Extractor (vkiso.Extractor.upload): on a Vulkan device its samples and their\n"
        "min/max structure in device memory, on the CPU a copy of its samples. extract(iso, method) uploads\n"
        "nothing again. It keeps its Extractor's device alive.")
        .def_property_readonly("dims", [](const PyResident& r) { return py::make_tuple(r.nx, r.ny, r.nz); })
        .def_property_readonly("spacing", [](const PyResident& r) { return tuple_of(r.spacing); })
        .def_property_readonly("origin", [](const PyResident& r) { return tuple_of(r.origin); })
        .def_property_readonly("dtype", [](const PyResident& r) { return dtype_of(r.type); })
        .def_property_readonly("device_bytes",
                               [](const PyResident& r) { return r.state->extractor ? r.gpu.device_bytes() : 0; })
        .def("extract", &extract_resident, py::arg("iso"), py::arg("method") = "mc", py::arg("drop_degenerate") = false);

    py::class_<PyExtractor>(m, "Extractor")
        .def(py::init(&make_extractor), py::arg("device") = "auto", py::arg("validation") = false)
        .def_property_readonly("device", [](const PyExtractor& e) { return e.state->device; })
        .def_property_readonly("fallback", [](const PyExtractor& e) { return e.state->fallback; })
        .def_property_readonly("setup_seconds", [](const PyExtractor& e) { return e.state->setup_seconds; })
        .def("upload", &upload, py::arg("volume"), py::arg("spacing"), py::arg("origin"), py::arg("order"))
        .def("extract_array",
             [](PyExtractor& e, const py::array& volume, float iso, const std::string& method,
                const std::array<float, 3>& spacing, const std::array<float, 3>& origin, bool drop,
                const std::string& order) {
                 check_signals();
                 const VolumeView view = view_of(volume, order, spacing, origin);
                 return extract_view(*e.state, view, iso, parse_method(method), drop);
             },
             py::arg("volume"), py::arg("iso"), py::arg("method"), py::arg("spacing"), py::arg("origin"),
             py::arg("drop_degenerate"), py::arg("order"))
        .def("prepare",
             [](PyExtractor& e, const std::string& method, const py::dtype& dt) {
                 if (!e.state->extractor) return;
                 const Method m = parse_method(method);
                 const SampleType type = sample_type_of(dt);
                 py::gil_scoped_release release;
                 std::lock_guard lock(e.state->mutex);
                 e.state->extractor->prepare(m, type);
             },
             py::arg("method"), py::arg("dtype"));

    m.def("devices", [] {
        std::vector<gpu::DeviceInfo> found;
        {
            py::gil_scoped_release release;
            found = gpu::list_devices();
        }
        py::list out;
        for (const auto& d : found) out.append(device_dict(d));
        return out;
    });
    m.def("triangle_cells", &cells_array, py::arg("mesh"), py::arg("volume"), py::arg("order"), py::arg("spacing"),
          py::arg("origin"));
    m.def("vertex_values", &vertex_values, py::arg("mesh"), py::arg("volume"), py::arg("order"), py::arg("spacing"),
          py::arg("origin"));
    m.def("dtype_of_sample_type", [](const std::string& name) {
        for (SampleType t : kAllSampleTypes)
            if (sample_type_name(t) == name) return dtype_of(t);
        throw Error("unknown sample type '" + name + "'");
    });
    py::list methods;
    for (Method me : kAllMethods) methods.append(std::string(method_name(me)));
    m.attr("methods") = methods;

    bind_io(m);
    bind_measure(m);
}
