// The `vkiso._vkiso` extension: the public API of include/vkiso (extract,
// meshes, the GPU extractor and resident volumes, devices) over numpy arrays.
// The Python layer (vkiso/__init__.py) converts other dtypes and adds
// marching_cubes; io.cpp and measure.cpp bind the toolbox.
#include "module.hpp"

#include <core/denormal.hpp>
#include <core/samples.hpp>
#include <tables/mc33_lookup.hpp>
#include <vkiso/gpu.hpp>
#include <vkiso/tables.hpp>
#include <vkiso/vkiso.hpp>

#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>
#include <map>
#include <mutex>
#include <array>
#include <span>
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

// n x 3 views of the mesh's vectors, the mesh object their base. Read-only:
// measure, compare, save and drop_degenerate trust the indices and positions
// that Mesh(...) and the extractors checked, and read them with the GIL
// released, so no write may reach them (an index past the end was a segfault).
// numpy refuses to make them writeable again, their base having no buffer.
py::array rows(py::handle owner, const void* data, std::size_t n, const py::dtype& dt) {
    const auto item = static_cast<py::ssize_t>(dt.itemsize());
    py::array view(dt, {static_cast<py::ssize_t>(n), py::ssize_t(3)}, {3 * item, item}, data, owner);
    view.attr("setflags")(py::arg("write") = false);
    return view;
}

// The first row of `v` with a NaN or infinite value, for Mesh(...).
template <class Vec>
void require_finite(const std::vector<Vec>& v, const char* what) {
    for (std::size_t i = 0; i < v.size(); ++i)
        for (int c = 0; c < 3; ++c)
            if (!std::isfinite(v[i][c]))
                throw py::value_error(std::string("Mesh: ") + what + " " + std::to_string(i) + " is " +
                                      py::str(py::make_tuple(v[i].x, v[i].y, v[i].z)).cast<std::string>() +
                                      ": not finite");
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
    // An empty vector's data() may be null, which memcpy must not get even for 0 bytes (UBSan).
    if (n != 0) std::memcpy(out->mesh.positions.data(), p.data(), n * sizeof(glm::vec3));
    if (normals.is_none()) {
        out->mesh.normals.assign(n, glm::vec3(0.0f));  // zero: "the gradient vanishes" (no normals given)
    } else {
        auto nn = n_by_3<float>(normals, "normals");
        if (static_cast<std::size_t>(nn.shape(0)) != n) throw py::value_error("Mesh: normals and positions differ in length");
        out->mesh.normals.resize(n);
        if (n != 0) std::memcpy(out->mesh.normals.data(), nn.data(), n * sizeof(glm::vec3));
    }
    // A NaN position gives a Hausdorff distance of 0 and a file vkiso's own
    // readers refuse; refused here like an index out of range.
    require_finite(out->mesh.positions, "position");
    require_finite(out->mesh.normals, "normal");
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
    out->notes = info.notes;
    return out;
}

std::shared_ptr<PyMesh> extract_array(py::array volume, float iso, const std::string& method,
                                const std::array<float, 3>& spacing, const std::array<float, 3>& origin,
                                const std::string& device, bool drop, const std::string& order, const Affine& affine,
                                const std::string& inside, const py::object& progress) {
    check_signals();
    const VolumeView view = view_of(volume, order, spacing, origin, affine);
    ExtractOptions options{parse_method(method), iso, device, drop};
    options.inside = parse_inside(inside);
    ExtractInfo info;
    Mesh mesh;
    Reporter report(progress);
    report.stage("extracting (" + method + ")");
    {
        // The samples stay alive through `volume`, which this call holds.
        py::gil_scoped_release release;
        mesh = vkiso::extract(view, options, &info);
    }
    report.done();
    check_signals();
    return wrap(std::move(mesh), info);
}

// --- label maps (issue 28) --------------------------------------------------------

// extract_labels on the caller's array: {label: Mesh}.
py::dict extract_labels_array(py::array volume, const std::vector<std::int64_t>& labels,
                              const std::array<float, 3>& spacing, const std::array<float, 3>& origin,
                              const std::string& device, bool shared_faces, const std::string& order,
                              const py::object& progress) {
    check_signals();
    const VolumeView view = view_of(volume, order, spacing, origin);
    LabelOptions options;
    options.labels = labels;
    options.device = device;
    options.shared_faces = shared_faces;
    ExtractInfo info;
    std::map<std::int64_t, Mesh> meshes;
    Reporter report(progress);
    report.stage("extracting labels");
    {
        py::gil_scoped_release release;
        meshes = vkiso::extract_labels(view, options, &info);
    }
    report.done();
    check_signals();
    py::dict out;
    for (auto& [label, mesh] : meshes) out[py::int_(label)] = wrap(std::move(mesh), info);
    return out;
}

std::vector<std::int64_t> labels_present_array(py::array volume, const std::string& order) {
    const VolumeView view = view_of(volume, order, {1, 1, 1}, {0, 0, 0});
    py::gil_scoped_release release;
    return vkiso::labels_present(view);
}

// --- the extractor ------------------------------------------------------------

// One device for many extractions: a vkiso::Device, which runs one
// extraction at a time; Python threads may share the object while the GIL
// is released, hence the mutex.
struct ExtractorState {
    std::mutex mutex;
    double setup_seconds = 0;  // making the device (its prepare() calls not counted)
    Device device;

    explicit ExtractorState(const DeviceOptions& options) : device(timed(options, setup_seconds)) {}

private:
    static Device timed(const DeviceOptions& options, double& seconds) {
        const auto start = Clock::now();
        Device device(options);
        seconds = since(start);
        return device;
    }
};

struct PyExtractor {
    std::shared_ptr<ExtractorState> state;
};

// A volume kept on the extractor's device (Device::upload).
struct PyResident {
    std::shared_ptr<ExtractorState> state;  // declared first: the device outlives `volume`
    ResidentVolume volume;
};

PyExtractor make_extractor(const std::string& device, bool validation) {
    py::gil_scoped_release release;
    return PyExtractor{std::make_shared<ExtractorState>(DeviceOptions{device, validation})};
}

// The mesh with what the extractor's device and the clock say of it: the
// seconds from the call's start, its set-up included.
std::shared_ptr<PyMesh> finish(Mesh&& mesh, ExtractInfo& info, Clock::time_point start) {
    info.seconds = since(start);
    info.setup_seconds = 0;
    return wrap(std::move(mesh), info);
}

// One extraction of a VolumeView or a ResidentVolume on the extractor's
// device: the GIL released, the device locked.
template <class Volume>
std::shared_ptr<PyMesh> locked_extract(ExtractorState& s, const Volume& volume, float iso, Method method, bool drop,
                                       Inside inside, const py::object& progress) {
    Mesh mesh;
    ExtractInfo info;
    Clock::time_point start;
    ExtractOptions options{method, iso, {}, drop};
    options.inside = inside;
    Reporter report(progress);
    report.stage("extracting (" + std::string(method_name(method)) + ")");
    {
        py::gil_scoped_release release;
        std::lock_guard lock(s.mutex);
        start = Clock::now();
        mesh = s.device.extract(volume, options, &info);
    }
    report.done();
    check_signals();
    return finish(std::move(mesh), info, start);
}

std::shared_ptr<PyMesh> extract_view(ExtractorState& s, const VolumeView& view, float iso, Method method, bool drop,
                                     Inside inside, const py::object& progress) {
    return locked_extract(s, view, iso, method, drop, inside, progress);
}

std::shared_ptr<PyMesh> extract_resident(PyResident& r, float iso, const std::string& method, bool drop,
                                         const std::string& inside, const py::object& progress) {
    check_signals();
    return locked_extract(*r.state, r.volume, iso, parse_method(method), drop, parse_inside(inside), progress);
}

std::shared_ptr<PyResident> upload(PyExtractor& e, py::array volume, const std::array<float, 3>& spacing,
                                   const std::array<float, 3>& origin, const std::string& order, const Affine& affine,
                                   const py::object& progress) {
    check_signals();
    const VolumeView view = view_of(volume, order, spacing, origin, affine);
    auto r = std::make_shared<PyResident>();
    r->state = e.state;
    Reporter report(progress);
    report.stage("uploading");
    {
        py::gil_scoped_release release;
        std::lock_guard lock(e.state->mutex);
        r->volume = e.state->device.upload(view);
    }
    report.done();
    check_signals();
    return r;
}

py::dict device_dict(const gpu::DeviceInfo& d) {
    py::dict out;
    out["index"] = d.index;
    out["name"] = d.name;
    out["type"] = std::string(gpu::device_type_name(d.type));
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

// The cell each triangle lies in, as (i, j, k). For mc, mc33, mt5 and mt6 the
// cell that emitted it: the reference emits each cell's triangles together,
// cell by cell in point order (x fastest), as many as its case gives, so
// counting them from the same inside bits names every triangle's cell
// exactly, wherever rounding puts its vertices (a vertex 1e-8 from a sample
// lies on the sample in float32, and a centroid would name a neighbour).
// CCL's triangles join the centres of two cells and belong to neither: the
// floor of the centroid in index space, clamped to the grid's cells.
std::vector<std::array<std::int32_t, 3>> triangle_cells(const Mesh& mesh, const VolumeView& v, float iso,
                                                        Method method) {
    std::vector<std::array<std::int32_t, 3>> out(mesh.triangle_count());
    if (method == Method::ccl) {
        const std::size_t dims[3] = {v.nx, v.ny, v.nz};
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
    // Each cell's triangle count from its corners' inside bits (corner c at
    // (c & 1, c >> 1 & 1, c >> 2 & 1), as reference/mc.cpp numbers them): for
    // MC the case table's count, for MT5 and MT6 the sum over the cell's
    // tetrahedra, whose corners are cell corners, tabulated once per case.
    std::array<std::array<std::uint8_t, 256>, 2> per_case{};
    for (int parity = 0; parity < 2; ++parity)
        for (int index = 0; index < 256; ++index) {
            if (method == Method::mc || method == Method::mc33) {  // (mc33: where it cuts as mc does)
                per_case[parity][index] = std::uint8_t(tables::kMcTriangleCount[index]);
                continue;
            }
            std::span<const tables::Tet> tets = tables::kMt6Tets;
            if (method == Method::mt5)
                tets = std::span(tables::kMt5Tets).subspan(std::size_t(parity) * tables::kMt5TetsPerCell, tables::kMt5TetsPerCell);
            int count = 0;
            for (const tables::Tet& tet : tets) {
                int tet_index = 0;
                for (int c = 0; c < 4; ++c) {
                    const int corner = tet.v[c].x / 2 + 2 * (tet.v[c].y / 2) + 4 * (tet.v[c].z / 2);
                    if (index >> corner & 1) tet_index |= 1 << c;
                }
                count += tables::kTetTriangleCount[tet_index];
            }
            per_case[parity][index] = std::uint8_t(count);
        }
    // The samples' inside bits, read as the reference's lattice reads a sample
    // (reference::Lattice::inside: flushed value >= flushed iso).
    const std::size_t nx = v.nx, ny = v.ny, nz = v.nz;
    const float flushed_iso = flush_denormal(iso);
    std::vector<std::uint8_t> bits(v.size());
    visit_sample_type(v.type, [&](auto tag) {
        const auto* samples = static_cast<const decltype(tag)*>(v.data);
        for (std::size_t n = 0; n < bits.size(); ++n) bits[n] = read_sample(samples[n]) >= flushed_iso;
    });
    std::size_t t = 0;
    for (std::size_t k = 0; k + 1 < nz; ++k)
        for (std::size_t j = 0; j + 1 < ny; ++j) {
            const std::uint8_t* row[4] = {&bits[nx * (j + ny * k)], &bits[nx * (j + 1 + ny * k)],
                                          &bits[nx * (j + ny * (k + 1))], &bits[nx * (j + 1 + ny * (k + 1))]};
            for (std::size_t i = 0; i + 1 < nx; ++i) {
                const int index = row[0][i] | row[0][i + 1] << 1 | row[1][i] << 2 | row[1][i + 1] << 3 | row[2][i] << 4 |
                                  row[2][i + 1] << 5 | row[3][i] << 6 | row[3][i + 1] << 7;
                int count = per_case[(i + j + k) & 1][index];
                if (method == Method::mc33 && mc33::may_differ(index)) {  // its cut from its values (reference/mc33.cpp)
                    float values[8];
                    visit_sample_type(v.type, [&](auto tag) {
                        const auto* samples = static_cast<const decltype(tag)*>(v.data);
                        for (int c = 0; c < 8; ++c)
                            values[c] = read_sample(samples[(i + (c & 1)) + nx * ((j + (c >> 1 & 1)) + ny * (k + (c >> 2 & 1)))]);
                    });
                    const int cell = mc33::table_cell(values, flushed_iso, index);
                    if (cell >= 0) count = mc33::table_triangle_count(cell);
                }
                for (int n = 0; n < count; ++n, ++t)
                    if (t < out.size()) out[t] = {std::int32_t(i), std::int32_t(j), std::int32_t(k)};
            }
        }
    if (t != out.size())
        throw Error("triangle cells: the volume's cells give " + std::to_string(t) + " triangles, the mesh has " +
                    std::to_string(out.size()) + " (not this volume's extraction at this iso with this method)");
    return out;
}

py::array_t<std::int32_t> cells_array(const PyMesh& m, py::array volume, const std::string& order,
                                      const std::array<float, 3>& spacing, const std::array<float, 3>& origin,
                                      float iso, const std::string& method) {
    const VolumeView v = view_of(volume, order, spacing, origin);
    const Method me = parse_method(method);
    std::vector<std::array<std::int32_t, 3>> cells;
    {
        py::gil_scoped_release release;
        cells = triangle_cells(m.mesh, v, iso, me);
    }
    py::array_t<std::int32_t> out({static_cast<py::ssize_t>(cells.size()), py::ssize_t(3)});
    if (!cells.empty()) std::memcpy(out.mutable_data(), cells.data(), cells.size() * sizeof(cells[0]));
    return out;
}

// scikit-image's `values`: for each vertex, the largest over the cells whose
// triangles use it of the cell's range, computed as its Cell does: on the
// samples minus the level, in double, with 0 joined to the range
// (prepare_for_adding_triangles). `cells` from triangle_cells. Vertices no
// triangle uses get 0.
py::array_t<float> vertex_values(const PyMesh& m, const py::array_t<std::int32_t>& cells, py::array volume,
                                 const std::string& order, double level) {
    const VolumeView v = view_of(volume, order, {1, 1, 1}, {0, 0, 0});
    if (cells.ndim() != 2 || cells.shape(1) != 3 || std::size_t(cells.shape(0)) != m.mesh.triangle_count())
        throw Error("vertex values: cells must be the mesh's triangle count x 3");
    const auto c = cells.unchecked<2>();
    for (py::ssize_t t = 0; t < c.shape(0); ++t)
        if (std::size_t(c(t, 0)) + 1 >= v.nx || std::size_t(c(t, 1)) + 1 >= v.ny || std::size_t(c(t, 2)) + 1 >= v.nz)
            throw Error("vertex values: cell " + std::to_string(t) + " is outside the volume's cells");
    py::array_t<float> out(static_cast<py::ssize_t>(m.mesh.vertex_count()));
    float* values = out.mutable_data();
    {
        py::gil_scoped_release release;
        std::fill(values, values + m.mesh.vertex_count(), 0.0f);
        for (py::ssize_t t = 0; t < c.shape(0); ++t) {
            const std::size_t i = std::size_t(c(t, 0)), j = std::size_t(c(t, 1)), k = std::size_t(c(t, 2));
            double lo = 0.0, hi = 0.0;
            for (int corner = 0; corner < 8; ++corner) {
                const double s = double(v.at(i + (corner & 1), j + ((corner >> 1) & 1), k + (corner >> 2))) - level;
                lo = std::min(lo, s);
                hi = std::max(hi, s);
            }
            const auto range = static_cast<float>(hi - lo);
            for (int corner = 0; corner < 3; ++corner) {
                float& value = values[m.mesh.indices[3 * std::size_t(t) + corner]];
                value = std::max(value, range);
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

VolumeView view_of(py::array& array, const std::string& order, const std::array<float, 3>& spacing,
                   const std::array<float, 3>& origin, const Affine& affine) {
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
    // Samples not aligned for their type (a memmap at an odd offset) cannot
    // be read in place by any device: they are copied once, aligned.
    if (reinterpret_cast<std::uintptr_t>(array.data()) % sample_size(v.type) != 0)
        array = py::module_::import("numpy").attr("require")(array, py::none(), zyx ? "CA" : "FA");
    const auto n = [&](int axis) { return static_cast<std::size_t>(array.shape(axis)); };
    v.nx = zyx ? n(2) : n(0);
    v.ny = n(1);
    v.nz = zyx ? n(0) : n(2);
    v.spacing = vec(spacing);
    v.origin = vec(origin);
    if (affine) {
        glm::dmat4 m;
        for (int r = 0; r < 4; ++r)
            for (int c = 0; c < 4; ++c) m[c][r] = (*affine)[std::size_t(4 * r + c)];
        v.set_index_to_world(m);
    }
    v.data = array.data();
    v.validate_shape();
    return v;
}

std::shared_ptr<PyMesh> bound_drop_degenerate(const PyMesh& m) {
    auto out = std::make_shared<PyMesh>(PyMesh{{}, m.device, m.fallback, m.seconds, m.setup_seconds, m.notes});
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
        "uint32, counter-clockwise seen from higher values) are read-only views of the mesh's own memory.\n"
        "Mesh(positions, triangles, normals=None) copies anyone's arrays into one (for measure, compare, save),\n"
        "refusing indices out of range and NaN or infinite values; to edit a mesh, make a new one from copies.")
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
        .def_readonly("notes", &PyMesh::notes)
        .def_readonly("seconds", &PyMesh::seconds)
        .def_readonly("setup_seconds", &PyMesh::setup_seconds)
        .def("_drop_degenerate", &bound_drop_degenerate)
        .def("_save", &save_mesh, py::arg("path"), py::arg("quantize") = false, py::arg("progress") = py::none())
        .def("__eq__", [](const PyMesh& a, const PyMesh& b) { return a.mesh == b.mesh; })
        .def("__repr__", [](const PyMesh& p) {
            return "<vkiso.Mesh: " + std::to_string(p.mesh.vertex_count()) + " vertices, " +
                   std::to_string(p.mesh.triangle_count()) + " triangles" +
                   (p.device.empty() ? std::string() : ", from " + p.device) + ">";
        });

    m.def("extract_labels", &extract_labels_array, py::arg("volume"), py::arg("labels"), py::arg("spacing"),
          py::arg("origin"), py::arg("device"), py::arg("shared_faces"), py::arg("order"),
          py::arg("progress") = py::none());
    m.def("labels_present", &labels_present_array, py::arg("volume"), py::arg("order"));
    m.def("extract", &extract_array, py::arg("volume"), py::arg("iso"), py::arg("method"), py::arg("spacing"),
          py::arg("origin"), py::arg("device"), py::arg("drop_degenerate"), py::arg("order"), py::arg("affine"),
          py::arg("inside"), py::arg("progress") = py::none());

    py::class_<PyResident, std::shared_ptr<PyResident>>(
        m, "ResidentVolume",
        "A volume kept by an Extractor (vkiso.Extractor.upload): on a Vulkan device its samples and their\n"
        "min/max structure in device memory, on the CPU a copy of its samples (on \"cpu\" with their min/max\n"
        "structure). extract(iso, method) uploads nothing again. It keeps its Extractor's device alive.")
        .def_property_readonly("dims", [](const PyResident& r) { return py::make_tuple(r.volume.nx(), r.volume.ny(), r.volume.nz()); })
        .def_property_readonly("spacing", [](const PyResident& r) { return tuple_of(r.volume.spacing()); })
        .def_property_readonly("frame", [](const PyResident& r) {
            const glm::dmat4 f = r.volume.frame();
            py::list rows;
            for (int row = 0; row < 4; ++row) rows.append(py::make_tuple(f[0][row], f[1][row], f[2][row], f[3][row]));
            return rows;
        })
        .def_property_readonly("origin", [](const PyResident& r) { return tuple_of(r.volume.origin()); })
        .def_property_readonly("dtype", [](const PyResident& r) { return dtype_of(r.volume.type()); })
        .def_property_readonly("device_bytes", [](const PyResident& r) { return r.volume.device_bytes(); })
        .def("_extract", &extract_resident, py::arg("iso"), py::arg("method") = "mc",
             py::arg("drop_degenerate") = false, py::arg("inside") = "below", py::arg("progress") = py::none());

    py::class_<PyExtractor>(m, "Extractor")
        .def(py::init(&make_extractor), py::arg("device") = "auto", py::arg("validation") = false)
        .def_property_readonly("device", [](const PyExtractor& e) { return e.state->device.label(); })
        .def_property_readonly("fallback", [](const PyExtractor& e) { return e.state->device.fallback(); })
        .def_property_readonly("setup_seconds", [](const PyExtractor& e) { return e.state->setup_seconds; })
        .def("upload", &upload, py::arg("volume"), py::arg("spacing"), py::arg("origin"), py::arg("order"),
             py::arg("affine"), py::arg("progress") = py::none())
        .def("extract_array",
             [](PyExtractor& e, py::array volume, float iso, const std::string& method,
                const std::array<float, 3>& spacing, const std::array<float, 3>& origin, bool drop,
                const std::string& order, const Affine& affine, const std::string& inside, const py::object& progress) {
                 check_signals();
                 const VolumeView view = view_of(volume, order, spacing, origin, affine);
                 return extract_view(*e.state, view, iso, parse_method(method), drop, parse_inside(inside), progress);
             },
             py::arg("volume"), py::arg("iso"), py::arg("method"), py::arg("spacing"), py::arg("origin"),
             py::arg("drop_degenerate"), py::arg("order"), py::arg("affine"), py::arg("inside"),
             py::arg("progress") = py::none())
        .def("prepare",
             [](PyExtractor& e, const std::string& method, const py::dtype& dt) {
                 const Method m = parse_method(method);
                 const SampleType type = sample_type_of(dt);
                 py::gil_scoped_release release;
                 std::lock_guard lock(e.state->mutex);
                 e.state->device.prepare(m, type);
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
          py::arg("origin"), py::arg("iso"), py::arg("method"));
    m.def("vertex_values", &vertex_values, py::arg("mesh"), py::arg("cells"), py::arg("volume"), py::arg("order"),
          py::arg("level"));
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
    bind_post(m);
    bind_piece(m);
}
