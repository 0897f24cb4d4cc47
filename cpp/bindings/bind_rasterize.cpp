#include "arrays.hpp"
#include "lianpu/rasterize.hpp"

#include <cstring>

namespace lianpu::bindings {

namespace {

struct RulesHint {
    static constexpr auto name = py::detail::const_name("collections.abc.Sequence[str]");
};
using Rules = Argument<RulesHint>;

// A 1-D array of count + 1 whole numbers (the core checks their order and ends).
Offsets offsets(py::handle obj, const char* name, std::size_t count, const char* what) {
    const Offsets a = whole_numbers(obj, name);
    if (a.ndim() != 1 || a.shape(0) != static_cast<py::ssize_t>(count + 1))
        fail(name, "expected shape (" + std::to_string(count + 1) + ",): one more than the " +
                       what + ", got " + shape_string(a));
    return a;
}

std::vector<FillRule> fill_rules(py::handle obj) {
    if (py::isinstance<py::str>(obj) || !py::isinstance<py::sequence>(obj))
        fail("fill_rules", "expected a sequence of 'nonzero' or 'evenodd', got " + type_name(obj));
    std::vector<FillRule> rules;
    std::size_t k = 0;
    for (py::handle item : py::reinterpret_borrow<py::sequence>(obj)) {
        const std::string s = py::isinstance<py::str>(item) ? item.cast<std::string>() : "";
        if (s == "nonzero")
            rules.push_back(FillRule::nonzero);
        else if (s == "evenodd")
            rules.push_back(FillRule::evenodd);
        else
            fail("fill_rules", "item " + std::to_string(k) +
                                   ": expected 'nonzero' or 'evenodd', got " +
                                   std::string(py::repr(item)));
        ++k;
    }
    return rules;
}

int side(py::handle obj, const char* name) {
    const long long v = whole_number(obj, name);
    if (v < 1 || v > kMaxRasterSide)
        fail(name,
             "expected 1.." + std::to_string(kMaxRasterSide) + " px, got " + std::to_string(v));
    return static_cast<int>(v);
}

}  // namespace

void bind_rasterize(py::module_& m) {
    m.def(
        "rasterize",
        [](ArrayLike points_obj, ArrayLike ring_obj, ArrayLike fill_obj, Rules rules_obj,
           ArrayLike layer_obj, ArrayLike colours_obj, Real scale_obj, ArrayLike offset_obj,
           Whole width_obj, Whole height_obj, OptionalArrayLike background_obj, bool premultiplied,
           bool coverage) {
            const Doubles points = shaped(points_obj, "points", {-1, 2}, "(N, 2)");
            const auto rules = fill_rules(rules_obj);
            const Doubles colours = shaped(colours_obj, "colours", {-1, 4}, "(L, 4)");
            const std::size_t layers = static_cast<std::size_t>(colours.shape(0));
            const Offsets layer_offsets =
                offsets(layer_obj, "layer_offsets", layers, "layers (rows of colours)");
            const Offsets fill_offsets =
                offsets(fill_obj, "fill_offsets", rules.size(), "fills (items of fill_rules)");
            const auto ring_len = py::len(ring_obj);
            if (ring_len == 0) fail("ring_offsets", "expected at least one entry (0), got none");
            const Offsets ring_offsets = offsets(ring_obj, "ring_offsets", ring_len - 1, "rings");
            const double scale = real_number(scale_obj, "scale");
            const auto offset = numbers<2>(offset_obj, "offset", "(x, y) in pixels");
            const int width = side(width_obj, "width");
            const int height = side(height_obj, "height");
            std::array<double, 4> background{};
            const bool has_background = !background_obj.is_none();
            if (has_background)
                background = numbers<4>(background_obj, "background", "straight (r, g, b, a)");

            auto image = empty<std::uint8_t>({height, width, 4});
            py::object cov = py::none();
            float* cov_data = nullptr;
            if (coverage) {
                auto c = empty<float>({static_cast<py::ssize_t>(layers), height, width});
                cov_data = c.mutable_data();
                cov = c;
            }
            RasterDrawing d;
            d.points = vec2s(points);
            d.point_count = static_cast<std::size_t>(points.shape(0));
            d.ring_offsets = ring_offsets.data();
            d.ring_count = static_cast<std::size_t>(ring_len - 1);
            d.fill_offsets = fill_offsets.data();
            d.fill_rules = rules.data();
            d.fill_count = rules.size();
            d.layer_offsets = layer_offsets.data();
            d.colours = colours.data();
            d.layer_count = layers;
            RasterTarget t;
            t.scale = scale;
            t.offset = Vec2(offset[0], offset[1]);
            t.width = width;
            t.height = height;
            t.background = has_background ? background.data() : nullptr;
            t.premultiplied = premultiplied;
            t.image = image.mutable_data();
            t.coverage = cov_data;
            {
                py::gil_scoped_release release;
                if (cov_data)
                    std::memset(cov_data, 0, sizeof(float) * layers * std::size_t(width) * height);
                rasterize(d, t);
            }
            return py::make_tuple(image, cov);
        },
        py::arg("points"), py::arg("ring_offsets"), py::arg("fill_offsets"), py::arg("fill_rules"),
        py::arg("layer_offsets"), py::arg("colours"), py::arg("scale"), py::arg("offset"),
        py::arg("width"), py::arg("height"), py::arg("background") = py::none(),
        py::arg("premultiplied") = false, py::arg("coverage") = false,
        R"doc(Rasterise a whole drawing of filled polylines into one RGBA image.

Points are grouped into rings (closed polylines; the closing edge is implicit), rings into
fills (one fill rule each, as an SVG ``<path>``), fills into layers (one colour each; a
layer covers the union of its fills). Layers are composited in order with "over" in sRGB
on straight colours, as :func:`lianpu.render.raster.composite`. Coverage is the exact area of
each pixel inside, computed analytically (no sampling); where the winding number may take
more than two values in a pixel (overlapping sub-paths, self-intersections, evenodd
crossings) that pixel is computed exactly from its edges. Work grows with the edges'
length in pixels, plus one 4-byte store per pixel of the image.

Parameters
----------
points : array_like, shape (N, 2)
    Every vertex, canvas units.
ring_offsets : array_like of int, shape (R + 1,)
    Ring ``r`` is ``points[ring_offsets[r]:ring_offsets[r + 1]]``; from 0 to N.
fill_offsets : array_like of int, shape (F + 1,)
    Fill ``f`` holds rings ``fill_offsets[f]`` to ``fill_offsets[f + 1] - 1``; 0 to R.
fill_rules : sequence of str, length F
    ``"nonzero"`` or ``"evenodd"`` per fill.
layer_offsets : array_like of int, shape (L + 1,)
    Layer ``l`` holds fills ``layer_offsets[l]`` to ``layer_offsets[l + 1] - 1``; 0 to F.
colours : array_like, shape (L, 4)
    Straight RGBA per layer, 0..1, opacity folded into alpha.
scale : float
    Pixels per canvas unit: a canvas point ``p`` lands at ``scale * p + offset`` px.
offset : array_like, shape (2,)
    Pixels.
width, height : int
    Image columns and rows, 1..65536.
background : array_like, shape (4,), optional
    Straight RGBA 0..1 under everything; transparent by default.
premultiplied : bool, default False
    Return premultiplied rather than straight RGBA.
coverage : bool, default False
    Also return each layer's coverage.

Returns
-------
image : ndarray of uint8, shape (height, width, 4)
    RGBA, rounded to nearest from a float32 accumulation.
coverage : ndarray of float32, shape (L, height, width), or None
    Fraction of each pixel's area covered by each layer, 0..1, before its colour's alpha.

Notes
-----
Pixel ``(r, c)`` is the square ``[c, c+1) x [r, r+1)`` in pixels, the convention of
:func:`lianpu.render.raster.shape_coverage`. Parts of the drawing outside the image are clipped
exactly; points must map within 1e15 px. Its NumPy twins: the sampled coverage of
:func:`lianpu._reference.raster.sampled_coverage`, and the clipped areas of the tests'
``tests/exact_area.py``.

Examples
--------
>>> from lianpu._core import rasterize
>>> square = [[0, 0], [2, 0], [2, 2], [0, 2]]
>>> image, cov = rasterize(square, [0, 4], [0, 1], ["nonzero"], [0, 1],
...                        [[1, 0, 0, 1]], 1.0, [0.5, 0.5], 3, 3, coverage=True)
>>> cov[0].tolist()
[[0.25, 0.5, 0.25], [0.5, 1.0, 0.5], [0.25, 0.5, 0.25]]
>>> image[1, 1].tolist()
[255, 0, 0, 255]
)doc");
}

}  // namespace lianpu::bindings
