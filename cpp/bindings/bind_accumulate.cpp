#include "arrays.hpp"
#include "lianpu/accumulate.hpp"

namespace lianpu::bindings {

namespace {

// alpha of one frame (A,) or of F frames (F, A); returns F (0 for one).
std::pair<Doubles, std::size_t> intensities(py::handle obj, std::size_t aus) {
    const Doubles a = as_doubles(obj, "alpha");
    const auto A = static_cast<py::ssize_t>(aus);
    if (a.ndim() == 1 && a.shape(0) == A) return {a, 0};
    if (a.ndim() == 2 && a.shape(1) == A) {
        // F = 0 would read as "no frame axis" (frames == 0) and the kernel read one frame.
        if (a.shape(0) == 0)
            fail("alpha", "expected at least one frame (F >= 1), got shape " + shape_string(a));
        return {a, static_cast<std::size_t>(a.shape(0))};
    }
    fail("alpha", "expected shape (" + std::to_string(aus) + ",) or (F, " + std::to_string(aus) +
                      "), one intensity per action, got " + shape_string(a));
}

}  // namespace

void bind_accumulate(py::module_& m) {
    m.def(
        "accumulate",
        [](ArrayLike D_obj, ArrayLike alpha_obj, ArrayLike box_size, Real gain_obj) {
            const double gain = real_number(gain_obj, "gain");
            const Doubles D = as_doubles(D_obj, "D");
            if (D.ndim() != 4 || D.shape(3) != 2)
                fail("D", "expected shape (A, l+1, m+1, 2), got " + shape_string(D));
            const auto aus = static_cast<std::size_t>(D.shape(0));
            const auto count = static_cast<std::size_t>(D.shape(1) * D.shape(2));
            const auto [alpha, frames] = intensities(alpha_obj, aus);
            const auto size = numbers<2>(box_size, "box_size", "(W, H)");
            if (!(size[0] > 0 && size[1] > 0) || !std::isfinite(size[0]) || !std::isfinite(size[1]))
                fail("box_size", "expected a positive finite (W, H)");
            if (!std::isfinite(gain)) fail("gain", "expected a finite number");
            std::vector<py::ssize_t> shape{D.shape(1), D.shape(2), 2};
            if (frames) shape.insert(shape.begin(), static_cast<py::ssize_t>(frames));
            auto out = empty<double>(shape);
            Vec2* o = vec2s(out);
            py::gil_scoped_release release;
            accumulate(vec2s(D), aus, count, alpha.data(), std::max<std::size_t>(frames, 1),
                       Vec2(size[0], size[1]), gain, o);
            return out;
        },
        py::arg("D"), py::arg("alpha"), py::arg("box_size"), py::arg("gain") = 1.0,
        R"doc(Absolute control-point displacements of an expression (DESIGN.md step 5).

``dP = gain * sum_a alpha_a * D_a * (W, H)``.

Parameters
----------
D : array_like, shape (A, l+1, m+1, 2)
    Relative displacements of A actions on one class, in box widths and heights.
alpha : array_like, shape (A,) or (F, A)
    Intensities (0..1 by convention; not clamped here), one set or one per frame.
box_size : (W, H)
    The class's box size, canvas units.
gain : float, default 1.0
    Global intensity (the 0-100 % slider as 0..1).

Returns
-------
ndarray, shape (l+1, m+1, 2) or (F, l+1, m+1, 2)
)doc");

    py::class_<Rig>(m, "Rig", R"doc(All bound classes of a makeup with their actions.

Intensities in, every deformed point of every class out, in one call with the GIL
released: the fused path for live editing and animation.

A Rig is built, then used: :meth:`add` every class first. The first :meth:`evaluate`
freezes the Rig, and :meth:`add` on a frozen Rig raises :class:`~lianpu.errors.InputError`
(build a new Rig instead). A frozen Rig never changes, so any number of threads may
evaluate it at once.

Parameters
----------
aus : int
    Number of actions in the shared intensity vector.
)doc")
        .def(py::init([](Whole aus_obj) {
                 const long long aus = whole_number(aus_obj, "aus");
                 if (aus < 1) fail("aus", "expected a positive number of actions");
                 return Rig(static_cast<std::size_t>(aus));
             }),
             py::arg("aus"))
        .def_property_readonly("aus", &Rig::aus)
        .def_property_readonly("size", &Rig::size, "Total number of points.")
        .def_property_readonly("classes", &Rig::classes)
        .def_property_readonly("frozen", &Rig::frozen,
                               "Whether the Rig has been evaluated, so that :meth:`add` is "
                               "refused.")
        .def_property_readonly(
            "offsets",
            [](const Rig& rig) {
                py::list out;
                for (std::size_t k = 0; k < rig.classes(); ++k) out.append(rig.offset(k));
                return out;
            },
            "Index of each class's first point in :meth:`evaluate`'s output, in the order "
            "added (a list of int).")
        .def(
            "add",
            [](Rig& rig, const BoundPoints& bound, ArrayLike D_obj) {
                const Lattice& lat = bound.lattice();
                const auto aus = static_cast<py::ssize_t>(rig.aus());
                const Doubles D =
                    shaped(D_obj, "D", {aus, lat.l() + 1, lat.m() + 1, 2},
                           "(" + std::to_string(aus) + ", " + std::to_string(lat.l() + 1) + ", " +
                               std::to_string(lat.m() + 1) + ", 2)");
                // Rig::add checks that D is finite.
                return rig.add(bound, std::vector<Vec2>(vec2s(D), vec2s(D) + D.size() / 2));
            },
            py::arg("bound"), py::arg("D"),
            R"doc(Add a class: its bound points and relative displacements D (A, l+1, m+1, 2).

Only before the first :meth:`evaluate` (see :class:`Rig`).

Returns
-------
int
    Index of the class's first point in :meth:`evaluate`'s output.
)doc")
        .def(
            "evaluate",
            [](Rig& rig, ArrayLike alpha_obj, Real gain_obj) {
                const double gain = real_number(gain_obj, "gain");
                const auto [alpha, frames] = intensities(alpha_obj, rig.aus());
                if (!std::isfinite(gain)) fail("gain", "expected a finite number");
                // Frozen while the GIL is held, which add() holds too: once the GIL is
                // released below, no add() can change the parts read or the size the
                // output was made for.
                rig.freeze();
                const auto n = static_cast<py::ssize_t>(rig.size());
                auto out = frames ? empty<double>({static_cast<py::ssize_t>(frames), n, 2})
                                  : empty<double>({n, 2});
                Vec2* o = vec2s(out);
                py::gil_scoped_release release;
                rig.evaluate(alpha.data(), std::max<std::size_t>(frames, 1), gain, o);
                return out;
            },
            py::arg("alpha"), py::arg("gain") = 1.0,
            R"doc(Every point of every class under intensities alpha (A,) or (F, A).

Freezes the Rig (see :class:`Rig`).

Returns
-------
ndarray, shape (N, 2) or (F, N, 2)
)doc");
}

}  // namespace lianpu::bindings
