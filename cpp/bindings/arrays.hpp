// Conversion between NumPy arrays and the core's contiguous buffers, with errors that name
// the argument. Everything here runs with the GIL held, before a kernel releases it.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include "lianpu/errors.hpp"
#include "lianpu/lattice.hpp"

namespace lianpu::bindings {

namespace py = pybind11;

using Doubles = py::array_t<double, py::array::c_style | py::array::forcecast>;

// An argument that the bindings convert and check themselves (any object comes in), named
// in the signature pybind11 writes into the docstring (what help() shows) by the type it
// expects, `Hint::name`, rather than `object`.
inline bool any_object(PyObject*) { return true; }
template <typename Hint>
struct Argument : py::object {
    PYBIND11_OBJECT_DEFAULT(Argument, py::object, any_object)
};
struct ArrayLikeHint {
    static constexpr auto name = py::detail::const_name("numpy.typing.ArrayLike");
};
struct OptionalArrayLikeHint {
    static constexpr auto name = py::detail::const_name("numpy.typing.ArrayLike | None");
};
struct OptionalOutHint {
    static constexpr auto name =
        py::detail::const_name("numpy.typing.NDArray[numpy.float64] | None");
};
struct RealHint {
    static constexpr auto name = py::detail::const_name("float");
};
struct WholeHint {
    static constexpr auto name = py::detail::const_name("int");
};
using ArrayLike = Argument<ArrayLikeHint>;
using OptionalArrayLike = Argument<OptionalArrayLikeHint>;
using OptionalOut = Argument<OptionalOutHint>;  // an `out` array, or None
using Real = Argument<RealHint>;
using Whole = Argument<WholeHint>;

// A shape as Python writes it: "(3, 2)", "(3,)".
inline std::string shape_string(const std::vector<py::ssize_t>& shape) {
    std::string s = "(";
    for (std::size_t d = 0; d < shape.size(); ++d) s += (d ? ", " : "") + std::to_string(shape[d]);
    return s + (shape.size() == 1 ? ",)" : ")");
}

inline std::string shape_string(const py::array& a) {
    return shape_string(std::vector<py::ssize_t>(a.shape(), a.shape() + a.ndim()));
}

inline std::string type_name(py::handle obj) { return py::str(py::type::of(obj).attr("__name__")); }

using Offsets = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>;

// Any array-like of whole numbers as a C-contiguous int64 array (offsets into points, rings
// or fills); real, complex and other data are refused rather than truncated. An empty real
// array passes: numpy.asarray([]) is float64. The callers check the shape they need.
inline Offsets whole_numbers(py::handle obj, const char* name) {
    py::array arr = py::module_::import("numpy").attr("asarray")(obj);
    const char kind = arr.dtype().kind();
    if (kind != 'i' && kind != 'u' && !(kind == 'f' && arr.size() == 0))
        fail(name,
             "expected whole numbers, got an array of dtype " + std::string(py::str(arr.dtype())));
    return Offsets(arr);
}

// Any array-like of real numbers as a C-contiguous float64 array (no copy when it already
// is one). Complex, boolean, string and object data are refused rather than cast.
inline Doubles as_doubles(py::handle obj, const char* name) {
    py::array arr;
    if (py::isinstance<py::array>(obj)) {
        arr = py::reinterpret_borrow<py::array>(obj);
    } else {
        try {
            arr = py::module_::import("numpy").attr("asarray")(obj);
        } catch (py::error_already_set&) {
            fail(name, "expected an array-like of real numbers, got " + type_name(obj));
        }
    }
    const char kind = arr.dtype().kind();
    if (kind != 'f' && kind != 'i' && kind != 'u')
        fail(name,
             "expected real numbers, got an array of dtype " + std::string(py::str(arr.dtype())));
    // Not Doubles::ensure: it returns a null array and clears the Python error when the
    // copy fails (a strided view too large to copy raises MemoryError), and a null array
    // crashes the first call on it.
    try {
        return Doubles(arr);
    } catch (py::error_already_set& e) {
        if (!e.matches(PyExc_Exception)) throw;  // KeyboardInterrupt and the like pass
        fail(name, "expected an array that can be copied as float64, got shape " +
                       shape_string(arr) + " of dtype " + std::string(py::str(arr.dtype())) + " (" +
                       e.what() + ")");
    }
}

// A real number argument (Python or NumPy int or float), refused with the argument's name
// otherwise: pybind11's own conversion would raise a TypeError that names no argument.
// Booleans and strings are refused rather than read as 0/1 or parsed.
inline double real_number(py::handle obj, const char* name) {
    if (!PyBool_Check(obj.ptr()) &&
        (PyFloat_Check(obj.ptr()) || PyIndex_Check(obj.ptr()) ||
         py::isinstance(obj, py::module_::import("numpy").attr("floating")))) {
        const double v = PyFloat_AsDouble(obj.ptr());
        if (!(v == -1.0 && PyErr_Occurred())) return v;
        PyErr_Clear();  // an int too large for a double
    }
    fail(name, "expected a real number, got " + type_name(obj) + " " + std::string(py::repr(obj)));
}

// A whole-number argument (Python or NumPy int), as for real_number().
inline long long whole_number(py::handle obj, const char* name) {
    if (!PyBool_Check(obj.ptr()) && PyIndex_Check(obj.ptr())) {
        const auto index = py::reinterpret_steal<py::object>(PyNumber_Index(obj.ptr()));
        int overflow = 0;
        const long long v = index ? PyLong_AsLongLongAndOverflow(index.ptr(), &overflow) : -1;
        if (index && !overflow && !(v == -1 && PyErr_Occurred())) return v;
        PyErr_Clear();
    }
    fail(name, "expected a whole number, got " + type_name(obj) + " " + std::string(py::repr(obj)));
}

// Checks the shape against `expected`, where -1 accepts any length; returns the array.
inline Doubles shaped(py::handle obj, const char* name, std::vector<py::ssize_t> expected,
                      const std::string& description) {
    Doubles a = as_doubles(obj, name);
    bool ok = a.ndim() == static_cast<py::ssize_t>(expected.size());
    for (std::size_t d = 0; ok && d < expected.size(); ++d)
        ok = expected[d] < 0 || a.shape(d) == expected[d];
    if (!ok) fail(name, "expected shape " + description + ", got " + shape_string(a));
    return a;
}

// Checks the shape as shaped() does, and that the leading axis is not empty.
inline Doubles nonempty(py::handle obj, const char* name, std::vector<py::ssize_t> expected,
                        const std::string& description) {
    Doubles a = shaped(obj, name, std::move(expected), description);
    if (a.shape(0) == 0) fail(name, "expected at least one row of " + description + ", got none");
    return a;
}

inline Doubles points_array(py::handle obj, const char* name) {
    return nonempty(obj, name, {-1, 2}, "(N, 2)");
}

inline const Vec2* vec2s(const Doubles& a) { return reinterpret_cast<const Vec2*>(a.data()); }

template <typename T>
py::array_t<T> empty(std::vector<py::ssize_t> shape) {
    return py::array_t<T>(shape);
}

template <typename T>
Vec2* vec2s(py::array_t<T>& a) {
    return reinterpret_cast<Vec2*>(a.mutable_data());
}

// A caller-supplied output array: float64, C-contiguous, writeable, of exactly `shape`.
inline py::array_t<double> output(py::handle obj, std::vector<py::ssize_t> shape) {
    if (!py::isinstance<py::array>(obj))
        fail("out", "expected a NumPy array, got " + type_name(obj));
    auto a = py::reinterpret_borrow<py::array>(obj);
    if (!a.dtype().is(py::dtype::of<double>()))
        fail("out", "expected dtype float64, got " + std::string(py::str(a.dtype())));
    if (!(a.flags() & py::array::c_style)) fail("out", "expected a C-contiguous array");
    if (!a.writeable()) fail("out", "expected a writeable array");
    bool same = a.ndim() == static_cast<py::ssize_t>(shape.size());
    for (std::size_t d = 0; same && d < shape.size(); ++d) same = a.shape(d) == shape[d];
    if (!same) fail("out", "expected shape " + shape_string(shape) + ", got " + shape_string(a));
    return py::reinterpret_borrow<py::array_t<double>>(a);
}

// Whether two buffers share any byte.
inline bool overlap(const void* a, std::size_t a_bytes, const void* b, std::size_t b_bytes) {
    const auto* x = static_cast<const char*>(a);
    const auto* y = static_cast<const char*>(b);
    return x < y + b_bytes && y < x + a_bytes;
}

// A sequence of exactly N real numbers, such as a box or a degree.
template <std::size_t N>
std::array<double, N> numbers(py::handle obj, const char* name, const char* description) {
    Doubles a = as_doubles(obj, name);
    if (a.ndim() != 1 || a.shape(0) != static_cast<py::ssize_t>(N))
        fail(name, std::string("expected ") + description + ", got shape " + shape_string(a));
    std::array<double, N> out{};
    for (std::size_t k = 0; k < N; ++k) out[k] = a.data()[k];
    return out;
}

}  // namespace lianpu::bindings

namespace pybind11::detail {
template <typename Hint>
struct handle_type_name<lianpu::bindings::Argument<Hint>> {
    static constexpr auto name = Hint::name;
};
}  // namespace pybind11::detail
