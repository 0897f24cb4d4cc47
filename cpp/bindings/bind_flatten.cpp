#include "arrays.hpp"
#include "lianpu/flatten.hpp"

#include <cstdlib>

namespace lianpu::bindings {

void bind_flatten(py::module_& m) {
    m.def(
        "flatten_cubics",
        [](ArrayLike ctrl_obj, Real tol_obj) {
            const double tol = real_number(tol_obj, "tol");
            const Doubles ctrl = nonempty(ctrl_obj, "ctrl", {-1, 4, 2}, "(S, 4, 2)");
            const auto segments = static_cast<std::size_t>(ctrl.shape(0));
            Flattening f;
            {
                py::gil_scoped_release release;
                f = flatten_cubics(vec2s(ctrl), segments, tol);
            }
            // The three arrays are views of the kernel's block, which the capsule frees
            // with the last of them: no copy.
            const auto n = static_cast<py::ssize_t>(f.points.size());
            py::capsule block(f.block.get(), [](void* b) { std::free(b); });
            f.block.release();  // the capsule owns it now (and did not if it threw)
            return py::make_tuple(
                py::array_t<double>({n, py::ssize_t{2}}, &f.points.data()->x, block),
                py::array_t<std::int64_t>({n}, f.segment.data(), block),
                py::array_t<double>({n}, f.t.data(), block));
        },
        py::arg("ctrl"), py::arg("tol") = 0.25,
        R"doc(Flatten cubic Bézier segments into a polyline within a tolerance.

Parameters
----------
ctrl : array_like, shape (S, 4, 2)
    Control points of S cubic segments, canvas units.
tol : float, default 0.25
    Maximum distance, in canvas units, from any point of the curves to the polyline.

Returns
-------
points : ndarray, shape (P, 2)
    Polyline vertices; each is a point of its curve.
segment : ndarray of int64, shape (P,)
    Index of the segment each vertex lies on.
t : ndarray, shape (P,)
    Parameter of each vertex on its segment, in [0, 1].

Notes
-----
Segment ``s + 1`` continues segment ``s`` when ``ctrl[s + 1, 0] == ctrl[s, 3]``; the shared
point is emitted once, as ``(s + 1, 0.0)``. A sub-path whose end equals its start is
closed and does not repeat its first point; an open one ends with its ``t = 1`` point.
Points are placed by curvature (near the optimal count ``∫√κ ds / √(8 tol)``) and every
piece is certified against a rigorous bound on its distance from its chord.

Examples
--------
>>> import lianpu
>>> points, segment, t = lianpu.flatten_cubics([[[0, 0], [0, 1], [1, 1], [1, 0]]], 0.01)
>>> bool(points.shape[0] > 2 and t[-1] == 1.0)
True
)doc");
}

}  // namespace lianpu::bindings
