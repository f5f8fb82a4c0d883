// Shared by the binding's source files: the mesh as Python holds it, how a
// numpy array becomes a VolumeView, and the GIL and signal helpers.
#pragma once

#include <vkiso/vkiso.hpp>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <io/progress_fn.hpp>

#include <array>
#include <exception>
#include <filesystem>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace vkiso::python {

namespace py = pybind11;

// A mesh and what its extraction reported. Python's arrays over it are views
// with this object as their base, so the vectors are never copied out.
struct PyMesh {
    Mesh mesh;
    std::string device;    // empty for a mesh that was not extracted here
    std::string fallback;  // "auto" on the CPU: why no Vulkan device was used
    double seconds = 0, setup_seconds = 0;
    std::vector<std::string> notes;  // ExtractInfo::notes: e.g. a pipeline cache file that was skipped
};

// An array of one of the five sample types, read in place: `order` "zyx"
// (a[k, j, i], C-contiguous) or "xyz" (a[i, j, k], Fortran-contiguous); both
// put x fastest in memory, as vkiso reads it. Throws vkiso::Error for any other
// array (the Python layer converts other dtypes first, see vkiso/__init__.py).
// An array whose data is not aligned for its dtype is replaced by an aligned
// copy. The view is valid while `array` lives.
// With `affine` (16 numbers, the 4x4 index-to-world matrix row by row, the
// index (x, y, z) whatever `order`), the view is placed by it instead
// (VolumeView::set_index_to_world), and spacing and origin are not read.
using Affine = std::optional<std::array<double, 16>>;
VolumeView view_of(py::array& array, const std::string& order, const std::array<float, 3>& spacing,
                   const std::array<float, 3>& origin, const Affine& affine = std::nullopt);

// The numpy dtype of a sample type.
py::dtype dtype_of(SampleType type);

// mesh.save(path): the writer from the extension (io.cpp).
void save_mesh(const PyMesh& mesh, const std::filesystem::path& path, bool quantize = false,
               const py::object& progress = py::none());

// A Python exception (KeyboardInterrupt) pending from a signal that arrived
// while C++ ran: raise it now, between stages, instead of after the call.
inline void check_signals() {
    if (PyErr_CheckSignals() != 0) throw py::error_already_set();
}

// progress= of the Python API (issue 32): what the CLI's progress line hears
// (src/cli/progress.hpp), a stage's name when it starts and then its fraction
// from the readers' and writers' io::ProgressFn, handed to a Python callable
// progress(stage, fraction) (vkiso/__init__.py adapts tqdm-style objects);
// fraction is None while a stage's is unknown and 1.0 when it ends. With None
// for a callable it reports nothing, and costs nothing.
class Reporter {
public:
    explicit Reporter(py::object fn) : fn_(std::move(fn)) {}
    // Ends the last stage, starts `name`: with the GIL held, between stages,
    // so a pending Ctrl-C is raised here first.
    void stage(const std::string& name);
    // Ends the current stage (fraction 1.0); GIL held.
    void done();
    // The current stage's fraction for the readers and writers, which call it
    // with the GIL released, from any thread: it takes the GIL for the
    // callable, at most once per 1 % (and at 1.0). An exception the callable
    // raises (a KeyboardInterrupt that arrived meanwhile included) is kept and
    // stops the C++ work by a throw; run() raises it instead of what the C++
    // code made of that throw. Empty without a callable.
    io::ProgressFn callback();
    // f() (which releases the GIL itself), with the callable's exception
    // rethrown in place of whatever f() threw after it, and also where f()
    // swallowed the throw that stopped it.
    template <class F>
    void run(F&& f) {
        try {
            f();
        } catch (...) {
            if (error_) std::rethrow_exception(error_);
            throw;
        }
        if (error_) std::rethrow_exception(error_);
    }

private:
    void call(const py::object& fraction);

    py::object fn_;
    std::string stage_;
    bool open_ = false;  // a stage started and not ended
    std::mutex mutex_;   // callback() may be called from several threads
    double last_ = -1.0;
    std::exception_ptr error_;
};

// The files that bind their part; each adds to the module.
void bind_io(py::module_& m);
void bind_measure(py::module_& m);
void bind_post(py::module_& m);  // after the Mesh class is bound (post.cpp)
void bind_piece(py::module_& m);  // vkiso.dask's pieces (piece.cpp), after the Mesh class
// The connected components as `vkiso measure --json` lists them (post.cpp).
py::list components_list(const Mesh& mesh);

}  // namespace vkiso::python
