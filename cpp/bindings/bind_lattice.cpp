#include <cmath>

#include <pybind11/stl.h>

#include "arrays.hpp"
#include "lianpu/bound.hpp"
#include "lianpu/lattice.hpp"

namespace lianpu::bindings {

namespace {

Box box_from(py::handle obj, const char* name) {
    const auto b = numbers<4>(obj, name, "(x0, y0, x1, y1)");
    return {b[0], b[1], b[2], b[3]};
}

py::tuple box_tuple(const Box& b) { return py::make_tuple(b.x0, b.y0, b.x1, b.y1); }

Lattice make_lattice(py::handle box, py::handle degree, py::handle weights) {
    const auto d = numbers<2>(degree, "degree", "(l, m)");
    // Checked before the cast to int, which is undefined outside int's range (2**70).
    for (double v : d)
        if (!(v >= 1 && v <= kMaxDegree) || v != std::trunc(v))
            fail("degree", "expected whole numbers (l, m) in 1.." + std::to_string(kMaxDegree) +
                               ", got (" + repr(d[0]) + ", " + repr(d[1]) + ")");
    const int l = static_cast<int>(d[0]), m = static_cast<int>(d[1]);
    std::vector<double> w;
    if (!weights.is_none()) {
        const Doubles a =
            shaped(weights, "weights", {l + 1, m + 1},
                   "(l+1, m+1) = (" + std::to_string(l + 1) + ", " + std::to_string(m + 1) + ")");
        w.assign(a.data(), a.data() + a.size());
    }
    return Lattice(box_from(box, "box"), l, m, std::move(w));
}

std::string dp_shape(const Lattice& lat) {
    return "(" + std::to_string(lat.l() + 1) + ", " + std::to_string(lat.m() + 1) + ", 2)";
}

// dP of one frame (l+1, m+1, 2) or of F frames (F, l+1, m+1, 2); returns F (0 for one).
std::pair<Doubles, std::size_t> displacements(const Lattice& lat, py::handle obj, bool allow_frames,
                                              const char* name = "dP") {
    const Doubles a = as_doubles(obj, name);
    const py::ssize_t l1 = lat.l() + 1, m1 = lat.m() + 1;
    if (a.ndim() == 3 && a.shape(0) == l1 && a.shape(1) == m1 && a.shape(2) == 2) return {a, 0};
    if (allow_frames && a.ndim() == 4 && a.shape(1) == l1 && a.shape(2) == m1 && a.shape(3) == 2) {
        // F = 0 would read as "no frame axis" (frames == 0) and the kernel read one frame.
        if (a.shape(0) == 0)
            fail(name, "expected at least one frame (F >= 1), got shape " + shape_string(a));
        return {a, static_cast<std::size_t>(a.shape(0))};
    }
    fail(name,
         "expected shape " + dp_shape(lat) +
             (allow_frames ? " or (F, " + std::to_string(l1) + ", " + std::to_string(m1) + ", 2)"
                           : std::string()) +
             " for this lattice, got " + shape_string(a));
}

// The result array of deform/apply: new, or the caller's `out` checked for shape.
py::array_t<double> deformed(std::size_t frames, std::size_t n, py::handle out) {
    std::vector<py::ssize_t> shape{static_cast<py::ssize_t>(n), 2};
    if (frames) shape.insert(shape.begin(), static_cast<py::ssize_t>(frames));
    return out.is_none() ? empty<double>(shape) : output(out, shape);
}

}  // namespace

void bind_lattice(py::module_& m) {
    py::enum_<InverseStatus>(m, "InverseStatus", "Outcome of Lattice.invert for one point.")
        .value("INSIDE", InverseStatus::inside, "pre-image in the box, det > 0")
        .value("OUTSIDE", InverseStatus::outside,
               "target outside the box, no pre-image inside: source = target")
        .value("OVERLAP", InverseStatus::overlap,
               "target outside the box with a pre-image inside too: source = the latter")
        .value("FOLD", InverseStatus::fold, "pre-image where the lattice folds (det <= 0)")
        .value("NONE", InverseStatus::no_preimage, "no pre-image: source is NaN");

    // Registered before Lattice.bind, so that its signature names the Python class.
    py::class_<BoundPoints> bound_points(m, "BoundPoints",
                                         R"doc(Points bound to a Lattice (see Lattice.bind).

BoundPoints never change after binding, so any number of threads may apply them at once.
)doc");

    py::class_<Lattice>(m, "Lattice", R"doc(A free-form deformation lattice over a box.

Rational tensor-product Bernstein map (Sederberg & Parry 1986): a point inside the box
moves by ``sum_ij R_ij(s, t) dP_ij`` with ``R_ij = w_ij B_i(s) B_j(t) / sum w B B``;
points outside do not move. Control points are indexed ``[i, j]``, ``i = 0..l`` along x,
``j = 0..m`` along y, stored ``(l+1, m+1, 2)``.

A Lattice never changes after construction, so any number of threads may use one at once.

Parameters
----------
box : (x0, y0, x1, y1)
    The lattice box in canvas units; the boundary counts as inside.
degree : (l, m)
    Bernstein degrees along x and y, each 1..12: (l+1)(m+1) control points.
weights : array_like, shape (l+1, m+1), optional
    Positive weights; unit weights when omitted.

Examples
--------
>>> import numpy as np, lianpu
>>> lat = lianpu.Lattice((0, 0, 100, 50), (3, 2))
>>> dP = np.zeros(lat.shape + (2,))
>>> dP[1, 1] = (0, -10)
>>> lat.deform([[50, 25]], dP).round(3).tolist()
[[50.0, 23.125]]
)doc")
        .def(py::init([](ArrayLike box, ArrayLike degree, OptionalArrayLike weights) {
                 return make_lattice(box, degree, weights);
             }),
             py::arg("box"), py::arg("degree"), py::arg("weights") = py::none())
        .def_property_readonly(
            "box", [](const Lattice& l) { return box_tuple(l.box()); },
            "(x0, y0, x1, y1) in canvas units.")
        .def_property_readonly(
            "degree", [](const Lattice& l) { return py::make_tuple(l.l(), l.m()); }, "(l, m).")
        .def_property_readonly(
            "shape", [](const Lattice& l) { return py::make_tuple(l.l() + 1, l.m() + 1); },
            "(l+1, m+1), the control grid's shape.")
        .def_property_readonly(
            "weights",
            [](const Lattice& l) {
                auto w = empty<double>({l.l() + 1, l.m() + 1});
                std::copy(l.weights().begin(), l.weights().end(), w.mutable_data());
                return w;
            },
            "Weights, shape (l+1, m+1) (ones for a non-rational lattice).")
        .def_property_readonly(
            "rest_points",
            [](const Lattice& l) {
                auto p = empty<double>({l.l() + 1, l.m() + 1, 2});
                Vec2* out = vec2s(p);
                for (int i = 0; i <= l.l(); ++i)
                    for (int j = 0; j <= l.m(); ++j) out[i * (l.m() + 1) + j] = l.rest_point(i, j);
                return p;
            },
            "Undeformed control points, shape (l+1, m+1, 2), canvas units.")
        .def(
            "weights_matrix",
            [](const Lattice& lat, ArrayLike pts) {
                const Doubles p = points_array(pts, "points");
                const auto n = static_cast<std::size_t>(p.shape(0));
                auto R = empty<double>({static_cast<py::ssize_t>(n), lat.count()});
                double* out = R.mutable_data();
                py::gil_scoped_release release;
                lat.weights_matrix(vec2s(p), n, out);
                return R;
            },
            py::arg("points"),
            R"doc(The matrix R with deform(points, dP) = points + R @ dP.reshape(K, 2).

Parameters
----------
points : array_like, shape (N, 2)
    Canvas units.

Returns
-------
ndarray, shape (N, K)
    K = (l+1)(m+1), columns row-major in [i, j]; rows of points outside the box are zero.
)doc")
        .def(
            "deform",
            [](const Lattice& lat, ArrayLike pts, ArrayLike dP_obj, OptionalOut out_obj) {
                const Doubles p = points_array(pts, "points");
                const auto [dP, frames] = displacements(lat, dP_obj, true);
                const auto n = static_cast<std::size_t>(p.shape(0));
                auto out = deformed(frames, n, out_obj);
                Vec2* o = vec2s(out);
                // In place is fine for one frame (each chunk is read before it is written).
                const std::size_t bytes = sizeof(Vec2) * n;
                if (!out_obj.is_none() && !(frames == 0 && o == vec2s(p)) &&
                    overlap(o, bytes * std::max<std::size_t>(frames, 1), vec2s(p), bytes))
                    fail("out", "must not overlap points (except points itself, for one frame)");
                py::gil_scoped_release release;
                lat.deform(vec2s(p), n, vec2s(dP), std::max<std::size_t>(frames, 1), o);
                return out;
            },
            py::arg("points"), py::arg("dP"), py::arg("out") = py::none(),
            R"doc(Deform points by absolute control-point displacements.

Parameters
----------
points : array_like, shape (N, 2)
    Canvas units.
dP : array_like, shape (l+1, m+1, 2) or (F, l+1, m+1, 2)
    Control-point displacements in canvas units, one set or one per frame.
out : ndarray, optional
    Where to write the result (float64, C-contiguous, the result's shape); may be
    ``points`` itself for one frame.

Returns
-------
ndarray, shape (N, 2) or (F, N, 2)
    Deformed points; exactly ``points`` where ``dP`` is zero or outside the box.
)doc")
        .def(
            "jacobian_det",
            [](const Lattice& lat, ArrayLike pts, ArrayLike dP_obj) {
                const Doubles p = points_array(pts, "points");
                const auto dP = displacements(lat, dP_obj, false).first;
                const auto n = static_cast<std::size_t>(p.shape(0));
                auto out = empty<double>({static_cast<py::ssize_t>(n)});
                double* o = out.mutable_data();
                py::gil_scoped_release release;
                lat.jacobian_det(vec2s(p), n, vec2s(dP), o);
                return out;
            },
            py::arg("points"), py::arg("dP"),
            R"doc(Determinant of the deformation's Jacobian at each point.

A value <= 0 means the lattice folds there (the pattern would turn inside out). Exactly 1
outside the box.

Returns
-------
ndarray, shape (N,)
)doc")
        .def(
            "invert",
            [](const Lattice& lat, ArrayLike pts, ArrayLike dP_obj) {
                const Doubles p = points_array(pts, "targets");
                const auto dP = displacements(lat, dP_obj, false).first;
                const auto n = static_cast<std::size_t>(p.shape(0));
                auto src = empty<double>({static_cast<py::ssize_t>(n), 2});
                auto status = empty<std::int8_t>({static_cast<py::ssize_t>(n)});
                Vec2* s = vec2s(src);
                auto* st = reinterpret_cast<InverseStatus*>(status.mutable_data());
                {
                    py::gil_scoped_release release;
                    lat.invert(vec2s(p), n, vec2s(dP), s, st);
                }
                return py::make_tuple(src, status);
            },
            py::arg("targets"), py::arg("dP"),
            R"doc(Pre-images of target points under the deformation.

Damped Newton with the analytic Jacobian, seeded by a fixed-point step and, when that
fails, by the closest of a grid of samples over the box.

Parameters
----------
targets : array_like, shape (N, 2)
    Canvas units.
dP : array_like, shape (l+1, m+1, 2)

Returns
-------
sources : ndarray, shape (N, 2)
    ``deform(sources, dP) == targets`` to about 1e-10 of the box size; NaN for NONE.
status : ndarray of int8, shape (N,)
    An :class:`InverseStatus` per point: INSIDE, OUTSIDE, OVERLAP, FOLD or NONE.
)doc")
        .def(
            "inverse_map",
            [](const Lattice& lat, ArrayLike shape, ArrayLike dP_obj, OptionalArrayLike rect_obj,
               Real tol_obj, bool return_status) {
                const double tol = real_number(tol_obj, "tol");
                const auto sh = numbers<2>(shape, "shape", "(rows, cols)");
                // In range before the cast to int (undefined outside int's range).
                for (double v : sh)
                    if (!(v >= 1 && v <= 1 << 15) || v != std::trunc(v))
                        fail("shape", "expected whole numbers (rows, cols) in 1..32768, got (" +
                                          repr(sh[0]) + ", " + repr(sh[1]) + ")");
                const int rows = static_cast<int>(sh[0]), cols = static_cast<int>(sh[1]);
                const Box rect = rect_obj.is_none() ? Box{0.0, 0.0, double(cols), double(rows)}
                                                    : box_from(rect_obj, "rect");
                const auto dP = displacements(lat, dP_obj, false).first;
                auto mx = empty<float>({rows, cols});
                auto my = empty<float>({rows, cols});
                auto status =
                    return_status ? empty<std::int8_t>({rows, cols}) : py::array_t<std::int8_t>();
                float* x = mx.mutable_data();
                float* y = my.mutable_data();
                auto* st = return_status ? reinterpret_cast<InverseStatus*>(status.mutable_data())
                                         : nullptr;
                {
                    py::gil_scoped_release release;
                    lat.inverse_map(rows, cols, vec2s(dP), rect, tol, x, y, st);
                }
                if (return_status) return py::tuple(py::make_tuple(mx, my, status));
                return py::tuple(py::make_tuple(mx, my));
            },
            py::arg("shape"), py::arg("dP"), py::arg("rect") = py::none(), py::arg("tol") = 0.01,
            py::arg("return_status") = false,
            R"doc(Backward map of the deformation over a pixel grid, for ``cv2.remap``.

Parameters
----------
shape : (rows, cols)
    Size of the output image in pixels.
dP : array_like, shape (l+1, m+1, 2)
rect : (x0, y0, x1, y1), optional
    Canvas region the image covers; default ``(0, 0, cols, rows)`` (one unit per pixel).
    Pixel ``(r, c)`` has its centre at ``(x0 + (c + 0.5) sx, y0 + (r + 0.5) sy)``.
tol : float, default 0.01
    Interpolation tolerance in pixels. Exact inverses are solved on a coarse node grid and
    interpolated by bicubic Hermite patches; the patch error is checked against an exact
    solve at every cell centre and the grid refined until it is below ``tol`` there.
return_status : bool, default False
    Also return the :class:`InverseStatus` of every pixel.

Returns
-------
map_x, map_y : ndarray of float32, shape (rows, cols)
    Source position of every pixel in pixel coordinates (centre of pixel ``c`` at ``c``);
    -16 where nothing maps (status NONE).
status : ndarray of int8, shape (rows, cols)
    Only with ``return_status=True``.

Examples
--------
>>> import numpy as np, cv2, lianpu
>>> lat = lianpu.Lattice((8, 8, 56, 56), (3, 3))
>>> dP = np.zeros((4, 4, 2)); dP[1:3, 1:3] = (4, 0)
>>> map_x, map_y = lat.inverse_map((64, 64), dP)
>>> warped = cv2.remap(np.zeros((64, 64), np.uint8), map_x, map_y, cv2.INTER_LINEAR)
)doc")
        .def(
            "bind",
            [](const Lattice& lat, ArrayLike pts) {
                const Doubles p = points_array(pts, "points");
                const auto n = static_cast<std::size_t>(p.shape(0));
                const Vec2* v = vec2s(p);
                py::gil_scoped_release release;
                return BoundPoints(lat, v, n);
            },
            py::arg("points"),
            R"doc(Bind points to this lattice for repeated deformation.

The points are checked and copied once; each later :meth:`BoundPoints.apply` deforms
them, and many frames at once are one call (each point's basis is evaluated once for all
frames). Re-evaluating the Bernstein basis from a point was measured faster than storing
and streaming it, so the binding keeps only the points.

Returns
-------
BoundPoints
)doc")
        .def("__repr__", [](const Lattice& l) {
            const Box& b = l.box();
            return "Lattice(box=(" + repr(b.x0) + ", " + repr(b.y0) + ", " + repr(b.x1) + ", " +
                   repr(b.y1) + "), degree=(" + std::to_string(l.l()) + ", " +
                   std::to_string(l.m()) + ")" + (l.rational() ? ", weights=..." : "") + ")";
        });

    bound_points.def_property_readonly("lattice", &BoundPoints::lattice, "The Lattice (a copy).")
        .def_property_readonly(
            "points",
            [](const BoundPoints& b) {
                auto p = empty<double>({static_cast<py::ssize_t>(b.size()), 2});
                std::copy(b.points().begin(), b.points().end(), vec2s(p));
                return p;
            },
            "The bound points, shape (N, 2), canvas units (a copy).")
        .def("__len__", &BoundPoints::size)
        .def(
            "apply",
            [](const BoundPoints& b, ArrayLike dP_obj, OptionalOut out_obj) {
                const auto [dP, frames] = displacements(b.lattice(), dP_obj, true);
                auto out = deformed(frames, b.size(), out_obj);
                Vec2* o = vec2s(out);
                py::gil_scoped_release release;
                b.apply(vec2s(dP), std::max<std::size_t>(frames, 1), o);
                return out;
            },
            py::arg("dP"), py::arg("out") = py::none(),
            R"doc(The bound points deformed by dP; identical to Lattice.deform on them.

Parameters
----------
dP : array_like, shape (l+1, m+1, 2) or (F, l+1, m+1, 2)
    Control-point displacements in canvas units.
out : ndarray, optional
    Where to write the result (float64, C-contiguous, the result's shape).

Returns
-------
ndarray, shape (N, 2) or (F, N, 2)
)doc");
}

}  // namespace lianpu::bindings
