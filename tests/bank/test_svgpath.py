"""SVG path data -> cubic sub-paths: every command, round trips, arcs, malformed data."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lianpu.bank.svgpath import (
    arc_error_bound,
    arc_to_cubics,
    line_cubics,
    number,
    number_texts,
    parse_path,
    path_data,
    polyline_data,
)
from lianpu.errors import SvgError


def line(p, q):
    p, q = np.asarray(p, float), np.asarray(q, float)
    return [p, p + (q - p) / 3, q - (q - p) / 3, q]


def quad(p, c, q):
    p, c, q = (np.asarray(v, float) for v in (p, c, q))
    return [p, p + 2 / 3 * (c - p), q + 2 / 3 * (c - q), q]


def bez(seg, t):
    p0, p1, p2, p3 = np.asarray(seg, float)
    u = 1 - t
    return u**3 * p0 + 3 * u * u * t * p1 + 3 * u * t * t * p2 + t**3 * p3


def one(d, **kw):
    subs = parse_path(d, **kw)
    assert len(subs) == 1
    return subs[0]


# -- each command against hand-computed cubics -------------------------------------------------

@pytest.mark.parametrize(
    "d, expected",
    [
        ("M0 0 L30 0 L30 30 Z", [line((0, 0), (30, 0)), line((30, 0), (30, 30)),
                                 line((30, 30), (0, 0))]),
        ("m10 10 l30 0 l0 30 z", [line((10, 10), (40, 10)), line((40, 10), (40, 40)),
                                  line((40, 40), (10, 10))]),
        ("M0 0 H30 V30 H0 Z", [line((0, 0), (30, 0)), line((30, 0), (30, 30)),
                               line((30, 30), (0, 30)), line((0, 30), (0, 0))]),
        ("M5 5 h30 v30 h-30 z", [line((5, 5), (35, 5)), line((35, 5), (35, 35)),
                                 line((35, 35), (5, 35)), line((5, 35), (5, 5))]),
        ("M0 0 C10 -10 20 -10 30 0 Z", [[(0, 0), (10, -10), (20, -10), (30, 0)],
                                        line((30, 0), (0, 0))]),
        ("M10 0 c10 -10 20 -10 30 0 z", [[(10, 0), (20, -10), (30, -10), (40, 0)],
                                         line((40, 0), (10, 0))]),
        # S reflects the previous C's second control point about the current point.
        ("M0 0 C0 10 10 10 10 0 S20 -10 20 0 Z",
         [[(0, 0), (0, 10), (10, 10), (10, 0)], [(10, 0), (10, -10), (20, -10), (20, 0)],
          line((20, 0), (0, 0))]),
        ("M0 0 C0 10 10 10 10 0 s10 -10 10 0 Z",
         [[(0, 0), (0, 10), (10, 10), (10, 0)], [(10, 0), (10, -10), (20, -10), (20, 0)],
          line((20, 0), (0, 0))]),
        # S without a preceding C uses the current point as first control point.
        ("M0 0 L5 0 S10 10 15 0 Z", [line((0, 0), (5, 0)), [(5, 0), (5, 0), (10, 10),
                                                            (15, 0)], line((15, 0), (0, 0))]),
        ("M0 0 Q15 30 30 0 Z", [quad((0, 0), (15, 30), (30, 0)), line((30, 0), (0, 0))]),
        ("M0 0 q15 30 30 0 z", [quad((0, 0), (15, 30), (30, 0)), line((30, 0), (0, 0))]),
        # T reflects the previous quadratic control point.
        ("M0 0 Q10 10 20 0 T40 0 Z",
         [quad((0, 0), (10, 10), (20, 0)), quad((20, 0), (30, -10), (40, 0)),
          line((40, 0), (0, 0))]),
        ("M0 0 Q10 10 20 0 t20 0 Z",
         [quad((0, 0), (10, 10), (20, 0)), quad((20, 0), (30, -10), (40, 0)),
          line((40, 0), (0, 0))]),
        # T after a non-quadratic: control point = current point, i.e. a straight line.
        ("M0 0 L10 0 T20 0 L20 10 Z",
         [line((0, 0), (10, 0)), quad((10, 0), (10, 0), (20, 0)), line((20, 0), (20, 10)),
          line((20, 10), (0, 0))]),
    ],
)
def test_command(d, expected):
    np.testing.assert_allclose(one(d), np.array(expected, float), rtol=0, atol=1e-12)


def test_implicit_repetition_and_compact_syntax():
    a = one("M0,0 L10,0 L10,10 L0,10 Z")
    b = one("M0 0 10 0 10 10 0 10z")  # pairs after M are L
    c = one("M0-0L10-0 10 10 0 10Z")  # signs separate numbers
    np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(a, c)
    # relative moveto's extra pairs are relative linetos
    np.testing.assert_array_equal(one("m0 0 10 0 0 10 -10 0z"), a)
    # numbers like .5.5 and exponents
    d = one("M.5.5L1e1 .5 10 1E1z")
    np.testing.assert_allclose(d[0, 0], (0.5, 0.5))
    np.testing.assert_allclose(d[1, 3], (10, 10))


def test_closing_and_subpaths():
    subs = parse_path("M0 0 H10 V10 Z M20 0 h10 v10 z")
    assert len(subs) == 2
    for s in subs:
        assert (s[-1, 3] == s[0, 0]).all()  # closed exactly, as flatten_cubics wants
        assert (s[1:, 0] == s[:-1, 3]).all()
    # after Z, a drawing command starts a new sub-path at the closed one's start
    subs = parse_path("M0 0 H10 V10 Z L-10 0 V-10 Z")
    assert len(subs) == 2
    np.testing.assert_array_equal(subs[1][0, 0], (0, 0))
    # Z when already at the start adds nothing
    s = one("M0 0 L10 0 L10 10 L0 0 Z")
    assert len(s) == 3
    # lone movetos and zero-length segments draw nothing and are dropped
    assert parse_path("M5 5 Z M1 1") == []
    assert len(one("M0 0 L0 0 L10 0 L10 10 Z")) == 3


def test_relative_rounding_snaps_closure():
    s = one("m0.1 0.1 l0.2 0 l0.1 0.3 l-0.3 -0.3 z")  # ends within rounding of the start
    assert (s[-1, 3] == s[0, 0]).all()
    assert len(s) == 3


def test_open_subpaths_on_request():
    subs = parse_path("M0 0 L10 0 L10 10", require_closed=False)
    assert len(subs) == 1 and len(subs[0]) == 2
    assert not (subs[0][-1, 3] == subs[0][0, 0]).all()


def test_empty_data():
    assert parse_path("") == []
    assert parse_path("  \n") == []


# -- arcs ------------------------------------------------------------------------------------

def ellipse_distance(points, cx, cy, rx, ry, phi):
    """Distance of points from an ellipse, by dense sampling of the exact ellipse."""
    t = np.linspace(0, 2 * np.pi, 200_001)
    c, s = math.cos(phi), math.sin(phi)
    ex = cx + rx * np.cos(t) * c - ry * np.sin(t) * s
    ey = cy + rx * np.cos(t) * s + ry * np.sin(t) * c
    e = np.stack([ex, ey], axis=1)
    out = []
    for p in points:
        out.append(np.sqrt(((e - p) ** 2).sum(axis=1)).min())
    return np.array(out)


def test_arc_error_bound_matches_the_quarter_circle():
    seg = arc_to_cubics((1, 0), 1, 1, 0, False, True, (0, 1), tol=1.0)
    assert seg.shape == (1, 4, 2)
    r = np.hypot(*np.array([bez(seg[0], t) for t in np.linspace(0, 1, 2001)]).T)
    assert abs(np.abs(r - 1).max() - arc_error_bound(math.pi / 2)) < 1e-6


@pytest.mark.parametrize(
    "rx, ry, rot, large, sweep, p0, p1",
    [
        (300, 150, 0, False, True, (100, 400), (500, 420)),
        (300, 150, 30, True, False, (100, 400), (500, 420)),
        (300, 150, -75, True, True, (100, 400), (500, 420)),
        (200, 200, 0, False, False, (100, 100), (300, 300)),
        (50, 400, 123, True, True, (400, 300), (410, 900)),
    ],
)
def test_arc_within_tolerance_of_the_exact_ellipse(rx, ry, rot, large, sweep, p0, p1):
    tol = 1e-3
    segs = arc_to_cubics(p0, rx, ry, rot, large, sweep, p1, tol)
    np.testing.assert_array_equal(segs[0, 0], p0)
    np.testing.assert_array_equal(segs[-1, 3], p1)
    # Recover the centre from the spec's formulas' result: every point of the cubics is
    # within tol of the ellipse through p0 and p1 with these radii (scaled if needed).
    phi = math.radians(rot)
    pts = np.array([bez(s, t) for s in segs for t in np.linspace(0, 1, 17)])
    # centre: solve with the implementation notes independently (F.6.5)
    c, s = math.cos(phi), math.sin(phi)
    dx, dy = (p0[0] - p1[0]) / 2, (p0[1] - p1[1]) / 2
    x1, y1 = c * dx + s * dy, -s * dx + c * dy
    lam = x1**2 / rx**2 + y1**2 / ry**2
    if lam > 1:
        rx, ry = rx * math.sqrt(lam), ry * math.sqrt(lam)
    sign = -1 if large == sweep else 1
    num = max(0.0, rx**2 * ry**2 - rx**2 * y1**2 - ry**2 * x1**2)
    coef = sign * math.sqrt(num / (rx**2 * y1**2 + ry**2 * x1**2))
    cx1, cy1 = coef * rx * y1 / ry, -coef * ry * x1 / rx
    cx = c * cx1 - s * cy1 + (p0[0] + p1[0]) / 2
    cy = s * cx1 + c * cy1 + (p0[1] + p1[1]) / 2
    dist = ellipse_distance(pts, cx, cy, rx, ry, phi)
    sampling = max(rx, ry) * 2 * np.pi / 200_000  # resolution of the dense sampling
    assert dist.max() <= tol + sampling
    # the sweep direction: the arc's midpoint lies on the side the flags ask for
    mid = bez(segs[len(segs) // 2], 0.0 if len(segs) % 2 == 0 else 0.5)
    cross = (p1[0] - p0[0]) * (mid[1] - p0[1]) - (p1[1] - p0[1]) * (mid[0] - p0[0])
    assert (cross < 0) == bool(sweep) or abs(cross) < 1e-6


def test_arc_radii_scaled_up_to_reach():
    # radii far too small: the arc becomes a half ellipse through both points
    segs = arc_to_cubics((0, 0), 1, 1, 0, False, True, (100, 0))
    pts = np.array([bez(s, t) for s in segs for t in np.linspace(0, 1, 33)])
    assert np.abs(np.hypot(pts[:, 0] - 50, pts[:, 1]) - 50).max() <= 1e-3
    # sweep = 1 runs clockwise on screen (y down): over the top, through (50, -50)
    assert abs(pts[:, 1].min() + 50) <= 1e-3 and pts[:, 1].max() <= 1e-9


def test_arc_degenerate_cases():
    assert arc_to_cubics((5, 5), 10, 10, 0, False, True, (5, 5)).shape == (0, 4, 2)
    np.testing.assert_allclose(arc_to_cubics((0, 0), 0, 10, 0, False, True, (30, 0))[0],
                               line((0, 0), (30, 0)))


def test_arc_segment_count_follows_the_tolerance():
    coarse = arc_to_cubics((0, 0), 500, 500, 0, True, True, (0, 1), tol=1.0)
    fine = arc_to_cubics((0, 0), 500, 500, 0, True, True, (0, 1), tol=1e-4)
    assert len(fine) > len(coarse) >= 4


def test_arc_command_and_compact_flags():
    a = one("M10 80 A45 45 0 0 0 125 125 L125 80 Z")
    b = one("M10,80a45,45,0,0,0,115,45l0-45z")
    c = one("M10 80A45 45 0 00125 125L125 80Z")  # flags need no separator
    np.testing.assert_allclose(a, b, atol=1e-12)
    np.testing.assert_allclose(a, c, atol=1e-12)
    full = one("M336 622a20 20 0 1 0 40 0a20 20 0 1 0-40 0z")
    pts = np.array([bez(s, t) for s in full for t in np.linspace(0, 1, 9)])
    r = np.hypot(pts[:, 0] - 356, pts[:, 1] - 622)
    assert np.abs(r - 20).max() <= 1e-3


# -- round trips -----------------------------------------------------------------------------

coord = st.floats(-1e4, 1e4, allow_nan=False, allow_infinity=False)


@settings(max_examples=200, deadline=None)
@given(st.lists(st.lists(st.tuples(coord, coord), min_size=3, max_size=12), min_size=1,
                max_size=3))
def test_path_data_round_trip_is_bit_exact(polys):
    subs = []
    for pts in polys:
        pts = np.array(pts, float)
        n = (len(pts) - 1) // 3 * 3 + 1
        if n < 4:
            continue
        segs = np.stack([pts[i:i + 4] for i in range(0, n - 1, 3)])
        segs[-1, 3] = segs[0, 0]  # closed
        subs.append(segs + 0.0)  # no -0.0
    d = path_data(subs)
    back = parse_path(d)
    kept = [s for s in subs if not all((seg == seg[0]).all() for seg in s)]
    assert len(back) == len(kept)
    for a, b in zip(back, kept, strict=True):
        nondeg = b[~np.array([(seg == seg[0]).all() for seg in b])]
        np.testing.assert_array_equal(a, nondeg)


def test_round_trip_of_converted_commands():
    d = "M0 0 H10 Q20 5 10 10 T0 10 A5 5 0 0 1 0 0 Z"
    subs = parse_path(d)
    again = parse_path(path_data(subs))
    for a, b in zip(subs, again, strict=True):
        np.testing.assert_array_equal(a, b)


def test_path_data_precision():
    s = parse_path("M0 0 C1.123456 2 3 2 4 0 Z")
    # The closing line that Z made is a straight segment: written back as L.
    assert path_data(s, precision=2) == "M0 0C1.12 2 3 2 4 0L0 0Z"


def test_polylines_are_written_as_lines_and_read_back_bit_for_bit():
    rng = np.random.default_rng(7)
    for n in (2, 3, 17, 400):
        points = rng.normal(0, 300, (n, 2))
        cubics = line_cubics(points)
        text = path_data([cubics])
        assert "C" not in text and text.count("L") == n
        (back,) = parse_path(text)
        assert np.array_equal(back, cubics)
        assert np.array_equal(back[:, 0], points)
    # A curved segment stays a C, a straight one in the same sub-path becomes an L.
    mixed = np.concatenate([line_cubics([[0, 0], [9, 0]])[:1], [[[9, 0], [9, 5], [0, 5], [0, 0]]]])
    assert path_data([mixed]) == "M0 0L9 0C9 5 0 5 0 0Z"


# -- malformed data ----------------------------------------------------------------------------

@pytest.mark.parametrize(
    "d, position, expected",
    [
        ("L10 10", 0, "a moveto"),
        ("10 10", 0, "a moveto"),
        ("M10", 3, "a number (y of M)"),
        ("M10 10 L", 8, "a number (x of L)"),
        ("M10 10 L20 20 X", 14, "a command letter"),
        ("M0 0 C1 2 3 4 5 Z", 16, "a number (y of C)"),
        ("M0 0 L10 0 L10 10", 17, "Z or z to close the sub-path started at character 0"),
        ("M0 0 H10 V10 M20 20 H30 V30 Z", 13, "Z or z to close"),
        ("M0 0 A10 10 0 2 1 10 10 Z", 14, "large-arc-flag of A (0 or 1)"),
        ("M0 0 L10 0, Z", 12, "a number after ','"),
        ("M0 0 Z 5", 7, "a command letter"),
        ("M0 0 L1e 5 Z", 7, "a number (y of L)"),
        ("M0 0 L1e999 5 Z", 6, "a finite number"),
    ],
)
def test_malformed(d, position, expected):
    with pytest.raises(SvgError) as e:
        parse_path(d, where="f.svg: <path> #1: d")
    msg = str(e.value)
    assert msg.startswith("f.svg: <path> #1: d: ")
    assert f"character {position}:" in msg
    assert expected in msg


def test_not_a_string():
    with pytest.raises(SvgError, match="expected a string"):
        parse_path(None)


EDGE_VALUES = [0.0, -0.0, 1.0, -1.0, 2.5, -0.001, 0.004999, 0.005, -0.005, 10.0, 100.0, 1e-05,
               1.5e-07, 1e16, 1e20, -1e20, 123456.789, 0.1, 1 / 3, -2 / 3, 999.9999]


@pytest.mark.parametrize("precision", [None, 0, 1, 2, 3, 6])
def test_number_texts_is_number_of_each_value(precision):
    rng = np.random.default_rng(3)
    values = EDGE_VALUES + list(rng.normal(0, 500, 300)) + list(np.round(rng.normal(0, 50, 100)))
    assert number_texts(values, precision) == [number(v, precision) for v in values]


@settings(max_examples=200, deadline=None)
@given(st.lists(st.floats(allow_nan=False, allow_infinity=False, width=64), max_size=20),
       st.sampled_from([None, 0, 1, 2, 4]))
def test_number_texts_matches_number_for_any_floats(values, precision):
    assert number_texts(values, precision) == [number(v, precision) for v in values]


def test_polyline_data_reads_back_as_its_rings():
    rings = [np.array([[0.5, -0.0], [3.25, 1e-05], [0.0, 3.0]]), np.array([[10.0, 20.0]])]
    d = polyline_data(rings)
    assert d == "M0.5 0L3.25 1e-05L0 3L0.5 0ZM10 20L10 20Z"
    # A one-point ring draws nothing: the path reads back as the first ring's edges.
    (edges,) = parse_path(d)
    np.testing.assert_array_equal(edges[:, 0], rings[0])
    np.testing.assert_array_equal(edges[:, 3], np.roll(rings[0], -1, axis=0))
