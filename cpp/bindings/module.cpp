// lianpu._core: the compiled kernels. Binding code only: arrays and errors are translated
// here; the geometry lives in cpp/include/lianpu and cpp/src.
#include <pybind11/pybind11.h>

#include "lianpu/errors.hpp"

namespace py = pybind11;

namespace lianpu::bindings {
void bind_flatten(py::module_& m);
void bind_cubic_fit(py::module_& m);
void bind_lattice(py::module_& m);
void bind_accumulate(py::module_& m);
void bind_rasterize(py::module_& m);
void bind_nearest(py::module_& m);
}  // namespace lianpu::bindings

PYBIND11_MODULE(_core, m) {
    m.doc() =
        "Compiled kernels of lianpu: flattening, cubic fitting, FFD lattices, AU accumulation, "
        "rasterisation, nearest distances.";
    // lianpu.errors.InputError is a ValueError; kept alive for the life of the process.
    static py::object* input_error =
        new py::object(py::module_::import("lianpu.errors").attr("InputError"));
    py::register_exception_translator([](std::exception_ptr p) {
        try {
            if (p) std::rethrow_exception(p);
        } catch (const lianpu::InputError& e) {
            PyErr_SetString(input_error->ptr(), e.what());
        }
    });
    lianpu::bindings::bind_flatten(m);
    lianpu::bindings::bind_cubic_fit(m);
    lianpu::bindings::bind_lattice(m);
    lianpu::bindings::bind_accumulate(m);
    lianpu::bindings::bind_rasterize(m);
    lianpu::bindings::bind_nearest(m);
}
