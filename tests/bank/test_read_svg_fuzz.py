"""read_svg on random drawings: a Drawing or an SvgError, never another exception."""

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from lianpu.bank.svgread import parse_svg
from lianpu.errors import SvgError

NUMBER = st.one_of(st.integers(-50, 150).map(str), st.sampled_from(
    ["0", "-0", "1e3", "1e308", "1e-320", ".5", "nan", "inf", "", "x", "5%", "3mm", "2em",
     "1e400"]))
VALUES = {
    "fill": st.sampled_from(["red", "#abc", "#a1b2c3", "none", "currentColor", "inherit",
                             "rgb(1,2,3)", "rgba(1,2,3,0.5)", "url(#g)", "url(#u) blue",
                             "url(#nothing)", "bogus", "rgb(300%, -5, 1e9)", ""]),
    "stroke": st.sampled_from(["black", "none", "url(#g)", "#12345678", "transparent"]),
    "stroke-width": NUMBER,
    "stroke-linejoin": st.sampled_from(["miter", "round", "bevel", "arcs", "x"]),
    "stroke-linecap": st.sampled_from(["butt", "round", "square", "x"]),
    "stroke-miterlimit": st.sampled_from(["1", "4", "0.5", "nan", "x"]),
    "stroke-dasharray": st.sampled_from(["none", "5 2", "0", "1e-9", "3,-1", "5%", "x"]),
    "opacity": st.sampled_from(["0", "0.5", "1", "2", "-1", "50%", "x"]),
    "fill-rule": st.sampled_from(["evenodd", "nonzero", "x"]),
    "transform": st.sampled_from(["", "scale(0)", "scale(2 -1)", "rotate(45 10 10)",
                                  "matrix(1 0 0 1 0 0)", "matrix(0 0 0 0 0 0)", "skewX(90)",
                                  "translate(1e308) scale(1e308)", "rotate(", "x(1)"]),
    "style": st.sampled_from(["fill:blue", "display:none", "stroke:red;stroke-width:3",
                              "fill:", ";;", "transform:scale(2)", "opacity:0.2 !important",
                              "vector-effect:non-scaling-stroke;stroke:red"]),
    "display": st.sampled_from(["none", "inline"]),
    "visibility": st.sampled_from(["hidden", "visible", "collapse"]),
    "class": st.sampled_from(["a", "b", "a b"]),
    "paint-order": st.sampled_from(["stroke", "markers fill", "x"]),
}
GEOMETRY = ["x", "y", "width", "height", "rx", "ry", "cx", "cy", "r", "x1", "y1", "x2", "y2"]
PATHS = st.sampled_from(["M0 0L10 10", "M0 0H50V50Z", "M10 10A5 5 0 1 1 20 20", "M0 0C",
                         "M0 0Q50 100 100 0T200 0", "m1e308 0l1e308 0", "", "M", "Z",
                         "M0 0A1e-9 1e9 0 1 1 1 1", "M5 5L5 5Z"])
POINTS = st.sampled_from(["0,0 10,0 10,10", "0 0 1", "", "1e308,1e308 -1e308,-1e308", "x"])
TAGS = ["path", "rect", "circle", "ellipse", "line", "polyline", "polygon", "g", "use",
        "svg", "symbol", "defs", "text", "switch", "a", "linearGradient", "stop", "style",
        "unknown"]


@st.composite
def element(draw, depth=0):
    tag = draw(st.sampled_from(TAGS if depth < 3 else TAGS[:7]))
    attrs = {}
    for name, values in VALUES.items():
        if draw(st.integers(0, 5)) == 0:
            attrs[name] = draw(values)
    for name in GEOMETRY:
        if draw(st.integers(0, 2)) == 0:
            attrs[name] = draw(NUMBER)
    if draw(st.booleans()):
        attrs["id"] = draw(st.sampled_from(["g", "u", "s", "a1", "a2"]))
    if tag == "path":
        attrs["d"] = draw(PATHS)
    if tag in ("polyline", "polygon"):
        attrs["points"] = draw(POINTS)
    if tag == "use":
        attrs["href"] = draw(st.sampled_from(["#g", "#u", "#s", "#a1", "#", "x.svg#a"]))
    if tag in ("svg", "symbol"):
        attrs["viewBox"] = draw(st.sampled_from(["0 0 10 10", "0 0 0 10", "1 2 3", "x"]))
        attrs["preserveAspectRatio"] = draw(st.sampled_from(["none", "xMaxYMin slice",
                                                             "bogus"]))
    if tag == "stop":
        attrs["stop-color"] = draw(st.sampled_from(["red", "x", "#0f0"]))
    text = "".join(f' {k}="{v}"' for k, v in attrs.items())
    if tag == "style":
        css = draw(st.sampled_from([".a{fill:red}", "#g{stroke:blue;stroke-width:2}",
                                    "@media print{.a{fill:red}}", "rect{", "::x{}",
                                    "g > .b {display:none}"]))
        return f"<style{text}>{css}</style>"
    children = "".join(draw(st.lists(element(depth + 1), max_size=3))) if tag in (
        "g", "svg", "symbol", "defs", "switch", "a", "linearGradient", "text") else ""
    return f"<{tag}{text}>{children}</{tag}>"


@pytest.mark.slow
@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(element(), max_size=5),
       st.sampled_from(['viewBox="0 0 100 100"', 'width="10mm" height="5mm"',
                        'viewBox="0 0 0 0"', 'width="50%"', ""]))
def test_random_drawings_give_a_drawing_or_an_svg_error(children, root):
    text = (f'<svg xmlns="http://www.w3.org/2000/svg" {root}>{"".join(children)}</svg>')
    try:
        d = parse_svg(text, max_segments=20_000)
    except SvgError as e:
        assert str(e).startswith("<string>: ")
        return
    assert np.isfinite(d.points).all()
    for s in d.shapes:
        assert 0.0 <= s.opacity <= 1.0 and s.fill.startswith("#") and len(s.fill) == 7
        for sub in s.subpaths:
            assert (sub[-1, 3] == sub[0, 0]).all()  # every ring closed


def test_overflowing_geometry_is_an_svg_error():
    for body in ('<polygon points="1e308,1e308 -1e308,-1e308 0,1"/>',
                 '<g transform="scale(1e308)"><rect width="1e10" height="5"/></g>',
                 '<circle r="1e308" cx="1e308"/>'):
        try:
            parse_svg(f'<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 9 9">{body}</svg>')
        except SvgError as e:
            assert "finite" in str(e) or "overflow" in str(e), str(e)
        else:
            raise AssertionError(f"{body}: no error")
