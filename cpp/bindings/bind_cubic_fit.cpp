#include <cstring>

#include "arrays.hpp"
#include "lianpu/cubic_fit.hpp"

namespace lianpu::bindings {

namespace {

// A 1-D array of whole numbers with at least two entries (the core checks order and ends).
Offsets ring_offsets_array(py::handle obj) {
    const Offsets a = whole_numbers(obj, "ring_offsets");
    if (a.ndim() != 1 || a.shape(0) < 2)
        fail("ring_offsets", "expected shape (R + 1,) with R >= 1 rings, got " + shape_string(a));
    return a;
}

}  // namespace

void bind_cubic_fit(py::module_& m) {
    m.def(
        "fit_cubics",
        [](ArrayLike points_obj, ArrayLike offsets_obj, Real tol_obj, Real corner_obj) {
            const double tol = real_number(tol_obj, "tol");
            const double corner_angle = real_number(corner_obj, "corner_angle");
            const Doubles points = points_array(points_obj, "points");
            const Offsets offsets = ring_offsets_array(offsets_obj);
            CubicFit f;
            {
                py::gil_scoped_release release;
                f = fit_cubics(vec2s(points), static_cast<std::size_t>(points.shape(0)),
                               offsets.data(), static_cast<std::size_t>(offsets.shape(0) - 1), tol,
                               corner_angle);
            }
            const auto segments = static_cast<py::ssize_t>(f.ctrl.size() / 4);
            auto ctrl = empty<double>({segments, 4, 2});
            std::memcpy(ctrl.mutable_data(), f.ctrl.data(), f.ctrl.size() * sizeof(Vec2));
            auto starts = empty<std::int64_t>({static_cast<py::ssize_t>(f.ring_starts.size())});
            std::memcpy(starts.mutable_data(), f.ring_starts.data(),
                        f.ring_starts.size() * sizeof(std::int64_t));
            return py::make_tuple(ctrl, starts);
        },
        py::arg("points"), py::arg("ring_offsets"), py::arg("tol"), py::arg("corner_angle") = 35.0,
        R"doc(Fit closed polylines with closed chains of cubic Bézier segments within a tolerance.

Parameters
----------
points : array_like, shape (N, 2)
    The vertices of every ring, one ring after another, canvas units; each ring is
    closed implicitly (a repeated first point at its end is dropped).
ring_offsets : array_like of int, shape (R + 1,)
    Ring ``r`` is ``points[ring_offsets[r]:ring_offsets[r + 1]]``: from 0 to N, each ring
    at least one point.
tol : float
    Largest distance between the cubics and the polyline, canvas units (> 0).
corner_angle : float, default 35.0
    A vertex where the polyline turns by more than this many degrees is a corner (the
    segments meet there with their own tangents); every other join is G1.

Returns
-------
ctrl : ndarray, shape (S, 4, 2)
    The segments of every ring in turn, canvas units; each ring's chain closes exactly
    (its last point is its first) and each segment starts where the one before ends.
ring_starts : ndarray of int64, shape (R + 1,)
    Ring ``r`` has the segments ``ring_starts[r]:ring_starts[r + 1]``.

Notes
-----
The distance is measured at every vertex (to the cubic at the vertex's fitted parameter)
and at the middle of every edge (the cubic there, to the edge or a neighbouring one): for
polylines as dense as deformed makeups it is their Hausdorff distance. Collinear runs
become straight segments with handles at a third of the chord, which
:func:`lianpu.bank.svgpath.path_data` writes as ``L``. Method: one cubic per piece as in
Schneider (Graphics Gems, 1990), its handles by least squares with Newton
reparametrisation and refits along the normals (Wang, Pottmann & Liu 2006), free at
corners; the pieces cut greedily, each the longest that fits.

Examples
--------
>>> import lianpu._core as core
>>> square = [[0, 0], [10, 0], [10, 10], [0, 10]]
>>> ctrl, starts = core.fit_cubics(square, [0, 4], 0.1)
>>> ctrl.shape, starts.tolist()
((4, 4, 2), [0, 4])
)doc");
}

}  // namespace lianpu::bindings
