// Reporter (module.hpp): the progress= callable of the Python API, fed the
// stages and fractions the CLI's progress line gets.
#include "module.hpp"

#include <cmath>
#include <stdexcept>

namespace vkiso::python {

namespace {

// Thrown through the C++ reader or writer when the callable raised; what
// reaches Python is the callable's own exception (Reporter::run).
struct Stopped : std::runtime_error {
    Stopped() : std::runtime_error("stopped by the progress callback") {}
};

}  // namespace

void Reporter::call(const py::object& fraction) { fn_(stage_, fraction); }

void Reporter::stage(const std::string& name) {
    check_signals();
    if (fn_.is_none()) return;
    done();
    stage_ = name;
    last_ = -1.0;
    open_ = true;
    call(py::none());
}

void Reporter::done() {
    if (fn_.is_none() || !open_) return;
    open_ = false;
    if (last_ < 1.0) call(py::float_(1.0));
    last_ = 1.0;
}

io::ProgressFn Reporter::callback() {
    if (fn_.is_none()) return {};
    return [this](double fraction) {
        std::lock_guard lock(mutex_);
        if (error_) throw Stopped();
        // At most 101 calls a stage: each takes the GIL from the C++ work.
        if (!(fraction >= 1.0) && std::floor(fraction * 100.0) <= std::floor(last_ * 100.0)) return;
        last_ = fraction;
        py::gil_scoped_acquire gil;
        try {
            call(py::float_(fraction));
        } catch (py::error_already_set&) {
            error_ = std::current_exception();
            throw Stopped();
        }
    };
}

}  // namespace vkiso::python
