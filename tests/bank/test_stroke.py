"""Stroke outlines: the width, joins and caps of SVG, and nonzero filling that paints the union."""

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from lianpu.bank.stroke import dash, flatten_segment, stroke_outline
from lianpu.errors import InputError

TOL = 0.01


def bezier(seg, t):
    t = np.asarray(t, float)[:, None]
    s = 1 - t
    return s**3 * seg[0] + 3 * s * s * t * seg[1] + 3 * s * t * t * seg[2] + t**3 * seg[3]


def polygon(ring, per_segment=64):
    """A ring of cubics as a polygon: straight segments by their start, curved ones sampled."""
    t = np.linspace(0, 1, per_segment, endpoint=False)
    d = ring[:, 3] - ring[:, 0]
    straight = (np.abs(ring[:, 1] - (ring[:, 0] + d / 3)).max(axis=1) < 1e-12) & (
        np.abs(ring[:, 2] - (ring[:, 3] - d / 3)).max(axis=1) < 1e-12)
    return np.concatenate([seg[:1] if line else bezier(seg, t)
                           for seg, line in zip(ring, straight, strict=True)])


_GAUSS_T, _GAUSS_W = np.polynomial.legendre.leggauss(3)


def area(ring):
    """The signed area a closed cubic ring encloses, exactly: x y' - y x' is a polynomial of
    degree 5 in t, which 3-point Gauss-Legendre quadrature integrates exactly."""
    t = (_GAUSS_T + 1) / 2
    total = 0.0
    for seg in ring:
        p = bezier(seg, t)
        # The derivative is the quadratic Bezier of the control point differences.
        q = np.diff(seg, axis=0)
        s = 1 - t[:, None]
        d = 3 * (s * s * q[0] + 2 * s * t[:, None] * q[1] + t[:, None] ** 2 * q[2])
        total += float(np.sum(_GAUSS_W / 2 * (p[:, 0] * d[:, 1] - p[:, 1] * d[:, 0]))) / 2
    return total


def winding(rings, points):
    """The winding number of each point about the rings (sum over rings)."""
    total = np.zeros(len(points), int)
    for ring in rings:
        p = polygon(ring, 16)
        a, b = p, np.roll(p, -1, axis=0)
        x, y = points[:, 0:1], points[:, 1:2]
        up = (a[:, 1] <= y) & (b[:, 1] > y)
        down = (a[:, 1] > y) & (b[:, 1] <= y)
        side = (b[:, 0] - a[:, 0]) * (y - a[:, 1]) - (x - a[:, 0]) * (b[:, 1] - a[:, 1])
        total += (up & (side > 0)).sum(axis=1) - (down & (side < 0)).sum(axis=1)
    return total


def line(p, q):
    p, q = np.asarray(p, float), np.asarray(q, float)
    return np.array([p, p + (q - p) / 3, q - (q - p) / 3, q])


def polyline(*points):
    return np.array([line(p, q) for p, q in zip(points[:-1], points[1:], strict=True)])


def distance_to_curve(points, subpath, samples=4000):
    curve = np.concatenate([bezier(seg, np.linspace(0, 1, samples)) for seg in subpath])
    out = np.empty(len(points))
    for k in range(0, len(points), 200):
        chunk = points[k:k + 200, None, :] - curve[None]
        out[k:k + 200] = np.sqrt((chunk**2).sum(axis=2).min(axis=1))
    return out


def test_flattening_is_within_the_tolerance():
    seg = np.array([[0, 0], [30, 80], [70, -60], [100, 20]], float)
    chords = flatten_segment(seg, TOL)
    assert (chords[0] == seg[0]).all() and (chords[-1] == seg[3]).all()
    # Each chord's distance from the curve between its ends: sample the curve per chord.
    n = len(chords) - 1
    t = np.linspace(0, 1, 50 * n + 1)
    curve = bezier(seg, t)
    k = np.minimum((t * n).astype(int), n - 1)
    a, b = chords[k], chords[k + 1]
    d = b - a
    u = np.clip(np.sum((curve - a) * d, axis=1) / np.sum(d * d, axis=1), 0, 1)
    gap = np.hypot(*(curve - (a + u[:, None] * d)).T)
    assert gap.max() <= TOL
    assert len(flatten_segment(line((0, 0), (5, 5)), TOL)) == 2  # a line is one chord


def test_outline_lies_half_the_width_from_the_centre_line():
    seg = np.array([[0, 0], [40, 60], [120, 60], [160, 0]], float)  # radius >> width
    width = 12.0
    (ring,) = stroke_outline(seg[None], False, width, cap="butt", tol=TOL)
    assert (ring[-1, 3] == ring[0, 0]).all()
    pts = polygon(ring, 16)
    d = distance_to_curve(pts, seg[None])
    # Butt caps: the two end edges cross the centre line; elsewhere the outline is at h.
    ends = np.minimum(np.hypot(*(pts - seg[0]).T), np.hypot(*(pts - seg[3]).T))
    side = ends > width / 2 + 1e-9
    assert np.abs(d[side] - width / 2).max() <= TOL + 1e-3  # the distance samples' own error


@pytest.mark.parametrize("cap, extra", [("butt", 0.0), ("square", 1.0), ("round", math.pi / 4)])
def test_cap_areas_of_a_straight_stroke(cap, extra):
    width, length = 10.0, 50.0
    (ring,) = stroke_outline(line((0, 0), (length, 0))[None], False, width, cap=cap, tol=1e-4)
    # A rectangle, plus a half square or a half disc at each end.
    want = width * length + extra * width * width
    assert abs(abs(area(ring)) - want) <= 1e-3 * want
    x = polygon(ring)[:, 0]
    reach = 0.0 if cap == "butt" else width / 2
    assert x.min() == pytest.approx(-reach, abs=1e-6) and x.max() == pytest.approx(
        length + reach, abs=1e-6)


def corner_path(angle_deg):
    """Two legs of 50 meeting at (50, 0) with the given turn (0: straight on)."""
    t = math.radians(angle_deg)
    end = np.array([50 + 50 * math.cos(t), 50 * math.sin(t)])
    return polyline((0, 0), (50, 0), end)


def test_miter_join_tip_and_limit():
    width = 10.0
    # A right-angle turn: the miter tip lies h * sqrt(2) from the corner, on the outside.
    (ring,) = stroke_outline(corner_path(90), False, width, join="miter", miter_limit=4)
    pts = ring.reshape(-1, 2)
    tip = np.array([55.0, -5.0])  # the legs' outer offsets meet here
    assert np.hypot(*(pts - tip).T).min() <= 1e-9
    # The miter ratio of a right angle is sqrt(2): a limit below it bevels.
    (bevelled,) = stroke_outline(corner_path(90), False, width, join="miter",
                                 miter_limit=1.4)
    assert np.hypot(*(bevelled.reshape(-1, 2) - tip).T).min() > 1.0
    assert abs(area(ring)) - abs(area(bevelled)) == pytest.approx(width**2 / 8, rel=1e-6)


def test_round_and_bevel_joins():
    width, h = 10.0, 5.0
    (rnd,) = stroke_outline(corner_path(90), False, width, join="round", tol=1e-5)
    (bev,) = stroke_outline(corner_path(90), False, width, join="bevel")
    corner = np.array([50.0, 0.0])
    # The round join is the quarter disc about the corner; the bevel its chord.
    quarter = math.pi * h * h / 4 - h * h / 2
    assert abs(area(rnd)) - abs(area(bev)) == pytest.approx(quarter, rel=1e-5)
    arc = polygon(rnd)
    near = np.hypot(*(arc - corner).T)
    outside = (arc[:, 0] > 50 + 1e-9) & (arc[:, 1] < -1e-9)
    assert outside.any() and np.abs(near[outside] - h).max() <= 1e-5


def test_inner_side_of_a_turn():
    # Long legs: the inner edges meet at their crossing, h from each leg.
    (ring,) = stroke_outline(corner_path(90), False, 10.0, join="bevel")
    pts = ring.reshape(-1, 2)
    assert np.hypot(*(pts - (45, 5)).T).min() <= 1e-12
    assert np.hypot(*(pts - (50, 0)).T).min() > 1.0
    # Legs shorter than the stroke is wide: the inner side goes through the vertex itself.
    short = polyline((46, 0), (50, 0), (50, 4))
    (ring,) = stroke_outline(short, False, 10.0, join="bevel")
    assert np.hypot(*(ring.reshape(-1, 2) - (50, 0)).T).min() == 0.0


@pytest.mark.parametrize("closed", [False, True])
def test_nonzero_fill_is_the_union_for_loops_and_tight_turns(closed):
    # A curve with a loop and turns tighter than the stroke: with round joins and caps the
    # stroke is exactly the points within h of the curve (a Minkowski sum with a disc).
    sub = np.array([[[0, 0], [120, 80], [-40, 80], [60, 0]],
                    [[60, 0], [70, -10], [75, -5], [80, 0]]], float)
    if closed:
        sub = np.concatenate([sub, line(sub[-1, 3], sub[0, 0])[None]])
    width = 16.0
    rings = stroke_outline(sub, closed, width, join="round", cap="round", tol=1e-3)
    assert len(rings) == (2 if closed else 1)
    rng = np.random.default_rng(3)
    pts = rng.uniform((-30, -30), (110, 90), (2000, 2))
    d = distance_to_curve(pts, sub, 1500)
    clear = np.abs(d - width / 2) > 0.05  # off the boundary by more than the tolerances
    w = winding(rings, pts)
    inside = d <= width / 2
    assert (w >= 0).all() or (w <= 0).all()  # every piece has the same orientation
    assert ((w != 0) == inside)[clear].all()


def test_zero_length_sub_paths_with_caps_paint_a_dot():
    seg = line((5, 5), (5, 5))[None]
    assert stroke_outline(seg, False, 4.0, cap="butt") == []
    (disc,) = stroke_outline(seg, False, 4.0, cap="round", tol=1e-5)
    assert abs(area(disc)) == pytest.approx(math.pi * 4, abs=2 * math.pi * 2 * 1e-5)
    (square,) = stroke_outline(seg, False, 4.0, cap="square")
    assert abs(area(square)) == pytest.approx(16.0)


def test_closed_square_has_two_rings_and_its_hole():
    sq = polyline((0, 0), (40, 0), (40, 40), (0, 40), (0, 0))
    rings = stroke_outline(sq, True, 4.0, join="miter")
    assert len(rings) == 2
    # Mitred corners: the band between the squares of sides 44 and 36 around (20, 20).
    g = np.stack(np.meshgrid(np.arange(-3.75, 44, 0.5), np.arange(-3.75, 44, 0.5)),
                 -1).reshape(-1, 2)
    r = np.abs(g - 20).max(axis=1)
    w = winding(rings, g)
    assert ((w >= 0).all() or (w <= 0).all()) and ((w != 0) == ((r > 18) & (r < 22))).all()


@pytest.mark.parametrize("kwargs, message", [
    ({"width": 0.0}, "width: expected a finite number > 0"),
    ({"join": "mitre"}, "join: expected one of"),
    ({"cap": "flat"}, "cap: expected one of"),
    ({"miter_limit": 0.5}, "miter_limit: expected a number >= 1"),
])
def test_bad_arguments(kwargs, message):
    args = {"width": 2.0, **kwargs}
    width = args.pop("width")
    with pytest.raises(InputError, match=message):
        stroke_outline(line((0, 0), (1, 0))[None], False, width, **args)


def test_dashes_follow_the_arc_length_of_curves():
    seg = np.array([[0, 0], [30, 80], [70, -60], [100, 20]], float)
    pieces = dash(seg[None], [7.0, 3.0], tol=1e-4)
    # Each dash is a part of the curve (its ends on it) of arc length 7, 10 apart.
    def length(sub):
        return sum(np.hypot(*np.diff(bezier(s, np.linspace(0, 1, 2001)), axis=0).T).sum()
                   for s in sub)
    total = length(seg[None])
    assert len(pieces) == math.ceil(total / 10)
    assert all(abs(length(p) - 7.0) < 1e-3 for p in pieces[:-1])
    starts = [p[0, 0] for p in pieces]
    t = np.linspace(0, 1, 20001)
    on_curve = bezier(seg, t)
    assert max(np.hypot(*(on_curve - s).T).min() for s in starts) < 1e-2
    with pytest.raises(InputError, match="pattern: expected lengths >= 0, not all 0"):
        dash(seg[None], [0.0, 0.0])
    with pytest.raises(InputError, match="dashes"):
        dash(seg[None], [1e-6, 1e-6])


# -- properties: the outline filled with nonzero is the stroke, for any polyline ----------

polylines = st.lists(st.tuples(st.integers(0, 11), st.integers(0, 11)), min_size=2,
                     max_size=6).map(lambda p: [np.array(q, float) * 5 for q in p])


def _distinct(points):
    keep = [points[0]]
    for p in points[1:]:
        if (p != keep[-1]).any():
            keep.append(p)
    return keep


@settings(max_examples=25, deadline=None)
@given(polylines, st.booleans(), st.floats(1.0, 20.0))
def test_round_stroke_is_the_points_within_half_the_width(points, closed, width):
    keep = _distinct(points)
    assume(len(keep) >= 2)
    closed = closed and len(keep) > 2
    sub = polyline(*keep, *([keep[0]] if closed else []))
    rings = stroke_outline(sub, closed, width, join="round", cap="round", tol=1e-3)
    q = np.random.default_rng(0).uniform(-15, 70, (600, 2))
    d = _distance_to_segments(q, sub[:, 0], sub[:, 3]).min(axis=1)  # exact: the legs are straight
    w = winding(rings, q)
    clear = np.abs(d - width / 2) > 0.05
    assert (w >= 0).all() or (w <= 0).all()
    assert ((w != 0) == (d <= width / 2))[clear].all()


def _distance_to_segments(q, a, b):
    """Distance of each point to each straight segment ``a[e] b[e]``: (points, segments)."""
    ab = b - a
    t = (np.einsum("qk,ek->qe", q, ab) - np.einsum("ek,ek->e", a, ab)) / np.maximum(
        np.einsum("ek,ek->e", ab, ab), 1e-300)
    t = np.clip(t, 0, 1)
    return np.hypot(*(a[None] + t[..., None] * ab[None] - q[:, None]).transpose(2, 0, 1))


def _in_convex(poly, q):
    p, r = poly, np.roll(poly, -1, axis=0)
    area = np.sum(p[:, 0] * r[:, 1] - r[:, 0] * p[:, 1])
    if abs(area) < 1e-12:
        return np.zeros(len(q), bool)
    side = ((r[:, 0] - p[:, 0]) * (q[:, 1:2] - p[:, 1])
            - (r[:, 1] - p[:, 1]) * (q[:, 0:1] - p[:, 0]))
    return (side * np.sign(area) >= 0).all(axis=1)


def _pieces_union(points, closed, h, join, limit, q):
    """The stroke as SVG defines it: chord rectangles and the joins' wedges (butt caps)."""
    p = np.array(points + ([points[0]] if closed else []))
    d = np.diff(p, axis=0)
    d /= np.hypot(*d.T)[:, None]
    n = np.stack([-d[:, 1], d[:, 0]], axis=1)
    out = np.zeros(len(q), bool)
    for i in range(len(d)):
        out |= _in_convex(np.array([p[i] + h * n[i], p[i + 1] + h * n[i], p[i + 1] - h * n[i],
                                    p[i] - h * n[i]]), q)
    for j in range(len(d)) if closed else range(1, len(d)):
        i, v = j - 1, p[j]
        cross = d[i, 0] * d[j, 1] - d[i, 1] * d[j, 0]
        s = 1.0 if cross < 0 else -1.0  # the outer side
        out |= _in_convex(np.array([v, v + s * h * n[i], v + s * h * n[j]]), q)
        c = n[i] @ n[j]
        if join == "miter" and c > -1 and math.sqrt(2 / (1 + c)) <= limit:
            tip = v + s * h * (n[i] + n[j]) / (1 + c)
            out |= _in_convex(np.array([v + s * h * n[i], tip, v + s * h * n[j], v]), q)
    return out


@settings(max_examples=25, deadline=None)
@given(polylines, st.booleans(), st.floats(1.0, 20.0), st.sampled_from(["miter", "bevel"]),
       st.floats(1.0, 6.0))
def test_mitred_and_bevelled_strokes_are_the_union_of_their_pieces(points, closed, width,
                                                                      join, limit):
    keep = _distinct(points)
    assume(len(keep) >= 3 and (keep[-1] != keep[0]).any())
    sub = polyline(*keep, *([keep[0]] if closed else []))
    rings = stroke_outline(sub, closed, width, join=join, cap="butt", miter_limit=limit)
    q = np.random.default_rng(1).uniform(-15, 70, (600, 2))
    w = winding(rings, q)
    want = _pieces_union(keep, closed, width / 2, join, limit, q)
    # Off the outline by more than rounding (points on it may fall either way).
    edges = np.concatenate([r[:, [0, 3]] for r in rings])
    clear = _distance_to_segments(q, edges[:, 0], edges[:, 1]).min(axis=1) > 1e-6
    assert (w >= 0).all() or (w <= 0).all()
    assert ((w != 0) == want)[clear].all()
