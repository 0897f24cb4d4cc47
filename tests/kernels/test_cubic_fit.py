"""fit_cubics, against the compiled core and its NumPy twin: tolerance, shapes, corners, errors.

The tolerance is checked as a Hausdorff distance, both ways, between densely sampled
fitted cubics and dense samples of the curve the points came from: a circle, bank cubics,
and the exactly deformed curves F(B(t)) of whole makeups (every art segment sampled and
deformed by its lattice, independently of the rig's flattening).
"""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial import cKDTree

import lianpu
import lianpu._reference as reference
from lianpu.au.aubank import AUBank
from lianpu.au.expression import presets
from lianpu.bank.face import FACE_GROUPS
from lianpu.bank.svgpath import path_data
from lianpu.errors import InputError
from lianpu.render.curves import RIG_SHARE, express_curves
from lianpu.rig.express import MakeupRig


@pytest.fixture(params=["core", "reference"])
def impl(request):
    """The module under test: the compiled core or the NumPy reference."""
    if request.param == "core":
        import lianpu._core as core  # a missing build must fail, not skip

        return core
    return reference


# ----------------------------------------------------------------------- helpers


def sample_cubics(ctrl, spacing=0.05):
    """Points along cubic segments ``(S, 4, 2)``, at most about ``spacing`` apart."""
    out = []
    for c in np.asarray(ctrl):
        hull = np.hypot(*np.diff(c, axis=0).T).sum()
        t = np.linspace(0.0, 1.0, max(8, math.ceil(hull / spacing)) + 1)[:, None]
        s = 1.0 - t
        out.append(s**3 * c[0] + 3 * s * s * t * c[1] + 3 * s * t * t * c[2] + t**3 * c[3])
    return np.concatenate(out)


def densify(vertices, spacing=0.05):
    """The closed polyline with its long edges (jumps at a lattice's box) subdivided."""
    edges = np.roll(vertices, -1, axis=0) - vertices
    pieces = np.maximum(1, np.ceil(np.hypot(*edges.T) / spacing)).astype(int)
    start = np.repeat(vertices, pieces, axis=0)
    frac = np.concatenate([np.arange(k) / k for k in pieces])[:, None]
    return start + frac * np.repeat(edges, pieces, axis=0)


def distance_to_closed_polyline(points, vertices, k=8):
    """Distance of each point from the closed polyline through ``vertices`` (KD-tree).

    The polyline is first subdivided to short edges, so that the nearest edge has an end
    among the ``k`` nearest vertices.
    """
    vertices = densify(vertices)
    n = len(vertices)
    if n == 1:
        return np.hypot(*(points - vertices[0]).T)
    _, near = cKDTree(vertices).query(points, k=min(k, n))
    near = near.reshape(len(points), -1)
    best = np.full(len(points), np.inf)
    for first in (near, (near - 1) % n):  # the edges on both sides of each near vertex
        a, b = vertices[first], vertices[(first + 1) % n]
        ab = b - a
        len2 = np.maximum((ab**2).sum(axis=2), np.finfo(float).tiny)
        u = np.clip(((points[:, None] - a) * ab).sum(axis=2) / len2, 0.0, 1.0)
        d = np.hypot(*(points[:, None] - a - u[..., None] * ab).transpose(2, 0, 1))
        best = np.minimum(best, d.min(axis=1))
    return best


def hausdorff(a, b):
    """Hausdorff distance between two closed curves given as dense vertex rings."""
    return max(distance_to_closed_polyline(a, b).max(), distance_to_closed_polyline(b, a).max())


def circle(r, n):
    a = 2 * np.pi * np.arange(n) / n
    return np.column_stack([r * np.cos(a), r * np.sin(a)])


def joins(ctrl):
    """Cosine of the angle between the handles at every join of a closed chain."""
    out = ctrl[:, 3] - ctrl[:, 2]
    into = np.roll(ctrl[:, 1] - ctrl[:, 0], -1, axis=0)
    return (out * into).sum(axis=1) / np.hypot(*out.T) / np.hypot(*into.T)


def refit(impl, ctrl, tol):
    """A closed cubic sub-path flattened within tol / 4, then re-fitted within 3 tol / 4."""
    points = lianpu.flatten_cubics(ctrl, RIG_SHARE * tol)[0]
    return impl.fit_cubics(points, [0, len(points)], (1 - RIG_SHARE) * tol)


# ----------------------------------------------------------------------- shapes


@pytest.mark.parametrize("tol", [0.1, 0.01, 0.001])
def test_circle_within_tolerance_with_few_g1_segments(impl, tol):
    r = 50.0
    n = math.ceil(math.pi / math.acos(1 - tol / 10 / r))  # polyline within tol / 10
    ctrl, starts = impl.fit_cubics(circle(r, n), [0, n], tol)
    assert starts.tolist() == [0, len(ctrl)]
    np.testing.assert_array_equal(ctrl[1:, 0], ctrl[:-1, 3])  # a chain
    np.testing.assert_array_equal(ctrl[-1, 3], ctrl[0, 0])  # closed exactly
    dense = sample_cubics(ctrl, 0.02)
    assert np.abs(np.hypot(*dense.T) - r).max() <= tol
    # The fewest cubics are 3, 5 and 7 (an arc of angle a misses by about
    # r a^6 / 2^11 / 27 * 4); the greedy cut, bisected to an eighth of a piece, and the
    # last piece's remainder may add one or two.
    assert len(ctrl) <= {0.1: 4, 0.01: 6, 0.001: 9}[tol]
    assert joins(ctrl).min() > 1 - 1e-12  # G1 everywhere


def test_polygon_stays_straight_lines_written_as_L(impl):
    square = np.array([[0, 0], [4, 0], [8, 0], [10, 0], [10, 10], [0, 10], [0, 5]], float)
    ctrl, _ = impl.fit_cubics(square, [0, len(square)], 0.05)
    assert len(ctrl) == 4  # four edges, however many vertices along them
    d = ctrl[:, 3] - ctrl[:, 0]
    np.testing.assert_array_equal(ctrl[:, 1], ctrl[:, 0] + d / 3)
    np.testing.assert_array_equal(ctrl[:, 2], ctrl[:, 3] - d / 3)
    assert path_data([ctrl]) == "M0 0L10 0L10 10L0 10L0 0Z"


def test_corners_are_kept(impl):
    # A lens: two circular arcs meeting at two corners of 90 degrees.
    r, k = 40.0, np.arange(100) / 100
    top = r * np.column_stack([np.cos(np.pi / 4 + np.pi / 2 * k),
                               np.sin(np.pi / 4 + np.pi / 2 * k) - math.sqrt(0.5)])
    ring = np.concatenate([top, -top])
    ctrl, _ = impl.fit_cubics(ring, [0, len(ring)], 0.05)
    cos = joins(ctrl)
    corners = np.flatnonzero(cos < 0.9)
    assert len(corners) == 2
    np.testing.assert_allclose(cos[corners], 0.0, atol=0.02)  # the corners' own angle
    assert (cos[cos >= 0.9] > 1 - 1e-12).all()  # every other join G1
    np.testing.assert_array_equal(ctrl[corners, 3], ring[[0, 100]][np.argsort(
        [np.argmin(np.hypot(*(ring - ctrl[c, 3]).T)) for c in corners])])


@pytest.mark.parametrize("tol", [0.1, 0.02])
def test_undeformed_cubics_come_back_within_tol_and_no_more_segments(impl, tol):
    # Bank-like art with corners at every join: a leaf of two cubics comes back as two.
    leaf = np.array([[[0, 0], [30, -40], [90, -30], [120, 0]],
                     [[120, 0], [80, 35], [20, 30], [0, 0]]], float)
    ctrl, _ = refit(impl, leaf, tol)
    assert len(ctrl) == len(leaf)
    assert hausdorff(sample_cubics(leaf), sample_cubics(ctrl)) <= tol
    assert joins(ctrl).max() < 0.5  # both corners kept
    # A shield of three may take one more: at a corner the handle is free, and its refits
    # (normal distances only) can swing before they settle, so the search for the longest
    # piece may give up on a piece that a few more refits would have fitted.
    shield = np.array([[[0, 0], [40, -20], [80, -20], [120, 0]],
                       [[120, 0], [120, 60], [80, 90], [60, 120]],
                       [[60, 120], [40, 90], [0, 60], [0, 0]]], float)
    ctrl, _ = refit(impl, shield, tol)
    assert len(ctrl) <= len(shield) + 1
    assert hausdorff(sample_cubics(shield), sample_cubics(ctrl)) <= tol


def test_smooth_ring_of_cubics_may_take_one_more_segment(impl):
    # A circle as four quarter cubics, smooth at the joins: the fit starts at a vertex of
    # the polyline, not at the art's joins (the polyline does not say where they were), so
    # it may need one segment more than the art; never more, and within tol.
    k = 4 / 3 * math.tan(math.pi / 8)
    quarter = np.array([[1, 0], [1, k], [k, 1], [0, 1]]) * 100.0
    art = []
    for q in range(4):
        a = q * math.pi / 2
        rot = np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])
        art.append(quarter @ rot.T)
    art = np.array(art)
    art[1:, 0] = art[:-1, 3]
    art[-1, 3] = art[0, 0]
    for tol in (0.1, 0.05):
        ctrl, _ = refit(impl, art, tol)
        assert len(ctrl) <= len(art) + 1
        assert hausdorff(sample_cubics(art), sample_cubics(ctrl)) <= tol


def wobbly_ring(radius, bumps, depth, turn, count):
    """A smooth closed curve r(a) = radius (1 + depth cos(bumps a)), rotated by ``turn``."""
    a = 2 * np.pi * np.arange(count) / count
    r = radius * (1 + depth * np.cos(bumps * a))
    return np.column_stack([r * np.cos(a + turn), r * np.sin(a + turn)]) + 500.0


@pytest.mark.slow
@settings(max_examples=12, deadline=None)
@given(radius=st.floats(5, 100), bumps=st.integers(0, 6), depth=st.floats(0, 0.3),
       turn=st.floats(0, 2 * np.pi), tol=st.sampled_from([0.2, 0.05]))
def test_smooth_rings_within_tolerance(radius, bumps, depth, turn, tol):
    # Property: the cubics of a dense sampling of a smooth closed curve stay within tol of
    # the curve itself (sampled ten times denser), for both implementations.
    truth = wobbly_ring(radius, bumps, depth, turn, 10000)
    ring = truth[::10]  # 1000 vertices: chords within tol / 4 of the curve
    assert distance_to_closed_polyline(truth, ring).max() <= tol / 4
    for impl in (lianpu._kernels, reference):
        ctrl, _ = impl.fit_cubics(ring, [0, len(ring)], 0.75 * tol)
        assert hausdorff(truth, sample_cubics(ctrl, min(0.05, radius / 100))) <= tol
        assert joins(ctrl).min() > 1 - 1e-9  # no corner on a smooth curve


def test_rings_tiny_repeated_and_many(impl):
    pts = np.array([[3, 4],  # a ring of one point
                    [0, 0], [6, 0], [6, 0], [0, 0],  # of two, with repeats
                    [10, 10], [20, 10], [20, 20]], float)  # a triangle
    ctrl, starts = impl.fit_cubics(pts, [0, 1, 5, 8], 0.1)
    assert starts.tolist() == [0, 1, 3, 6]
    np.testing.assert_array_equal(ctrl[0], [[3, 4]] * 4)
    np.testing.assert_array_equal(ctrl[1:3, [0, 3]], [[[0, 0], [6, 0]], [[6, 0], [0, 0]]])
    assert ctrl.dtype == np.float64 and starts.dtype == np.int64


@pytest.mark.parametrize("args, argument", [
    (([[0, 0], [1, 0], [1, 1]], [0, 3], 0.0), "tol"),
    (([[0, 0], [1, 0], [1, 1]], [0, 3], -1.0), "tol"),
    (([[0, 0], [1, 0], [1, 1]], [0, 3], math.nan), "tol"),
    (([[0, 0], [1, 0], [1, 1]], [0, 3], math.inf), "tol"),
    (([[0, 0], [1, 0], [1, 1]], [0, 3], 0.1, 0.0), "corner_angle"),
    (([[0, 0], [1, 0], [1, 1]], [0, 3, 3], 0.1), "ring_offsets"),  # an empty ring
    (([[0, 0], [1, 0], [1, 1]], [0, 2], 0.1), "ring_offsets"),
    (([[0, 0], [1, 0], [1, 1]], [0], 0.1), "ring_offsets"),
    (([[0, 0], [1, 0], [1, 1]], [0.0, 3.0], 0.1), "ring_offsets"),
    (([[0, 0], [math.nan, 0], [1, 1]], [0, 3], 0.1), "points"),
    (([[0, 0], [1, math.inf], [1, 1]], [0, 3], 0.1), "points"),
    ((np.zeros((0, 2)), [0, 0], 0.1), "points"),
    (([[0, 0, 0]], [0, 1], 0.1), "points"),
])
def test_bad_input_names_the_argument(impl, args, argument):
    with pytest.raises(InputError, match=rf"^{argument}: "):
        impl.fit_cubics(*args)


def test_bad_tolerance_type_names_tol(impl):
    with pytest.raises(InputError, match=r"^tol: expected a real number"):
        impl.fit_cubics([[0, 0], [1, 0], [1, 1]], [0, 3], True)


# ----------------------------------------------------------------------- makeups


@pytest.fixture(scope="module")
def patterns():
    return lianpu.PatternBank()


@pytest.fixture(scope="module")
def au_bank():
    return AUBank.bundled()


def _bezier_at(ctrl, seg, t):
    c = ctrl[seg]
    u, t = (1.0 - t)[:, None], t[:, None]
    return u**3 * c[:, 0] + 3 * u * u * t * c[:, 1] + 3 * u * t * t * c[:, 2] + t**3 * c[:, 3]


def exact_rings(makeup, expression, bank, tol, per_edge=12, margin=2.0):
    """Dense samples of every ring's exactly deformed curve, in drawing order.

    The rig's own motion (:class:`MakeupRig` at the rig's share of ``tol``, as
    :func:`express_curves` binds it): every edge of a ring between two points of one Rig set
    (a class lattice, a coupled piece, a rigid emblem) is sampled on its curve and moved by
    that set's lattice; an edge between two sets has no one motion and is marked.

    Returns
    -------
    list of (ndarray, ndarray of bool)
        Per ring its samples and which of them lie within ``margin`` units (after the
        deformation) of an edge between two sets, or of a place where the ring crosses its
        lattice's box. A lattice moves the points inside its box only, so where its box
        edge moves the deformed curve jumps there: the rig's polyline and the exact samples
        bridge the jump with different straight edges, and no re-fit can be judged near it.
    """
    rig = MakeupRig(makeup, bank, tol=tol * RIG_SHARE)
    alpha = rig.alpha(expression)
    offsets = np.append(rig.rig.offsets, rig.rig.size)
    set_of = np.repeat(np.arange(len(offsets) - 1), np.diff(offsets))
    moves = []
    for lattice, D in rig.set_lattices:
        box = lattice.box
        moves.append((lattice, np.tensordot(alpha, D, 1) * np.array([box[2] - box[0],
                                                                     box[3] - box[1]])))
    starts = rig.layout.ring_starts
    rig_points = rig.points(expression)
    u = np.arange(per_edge) / per_edge
    out = []
    for r, (ctrl, seg, t) in enumerate(rig.curves):
        sets = set_of[starts[r]:starts[r + 1]]
        nxt = np.roll(np.arange(len(seg)), -1)
        t_end = np.where(seg[nxt] == seg, t[nxt], 1.0)
        ts = (t[:, None] + u[None] * (t_end - t)[:, None]).ravel()
        points = _bezier_at(ctrl, np.repeat(seg, per_edge), ts)
        edge_set = np.repeat(sets, per_edge)
        moved = points.copy()
        for s_ in np.unique(sets):
            sel = edge_set == s_
            lattice, dP = moves[s_]
            moved[sel] = lattice.deform(points[sel], dP)
        # An edge between two sets has no one motion: the rig bridges it with its chord
        # (as it bridges a jump at a box edge), and so does the truth here.
        between = sets != sets[nxt]
        odd = np.repeat(between, per_edge)
        if between.any():
            ends = rig_points[starts[r]:starts[r + 1]]
            i = np.flatnonzero(between)
            moved[odd] = (ends[i, None] * (1 - u[None, :, None])
                          + ends[nxt[i], None] * u[None, :, None]).reshape(-1, 2)
        for s_ in np.unique(sets):
            x0, y0, x1, y1 = moves[s_][0].box
            sel = edge_set == s_
            inside = ((points[:, 0] >= x0) & (points[:, 0] <= x1) & (points[:, 1] >= y0)
                      & (points[:, 1] <= y1))
            odd |= sel & (inside != np.roll(inside, -1)) | sel & (inside != np.roll(inside, 1))
        near = np.zeros(len(moved), bool)
        if odd.any():
            near = cKDTree(moved[odd]).query(moved)[0] <= margin
        out.append((moved, near))
    return out


def check_makeup(makeup, expression, bank, tol, face=True):
    """Largest Hausdorff distance of the cubic output's rings from the exact curves.

    Both ways, away from the jumps at lattice box edges (see :func:`exact_rings`): exact
    samples there are not looked at, nor fitted samples nearest to them. Without ``face``,
    the makeup's layers only (the face's skin, hair and contour are its longest rings).
    """
    drawing = express_curves(makeup, expression, au_bank=bank, tol=tol)
    lay = drawing.layout
    exact = exact_rings(makeup, expression, bank, tol)
    assert len(exact) == len(lay.ring_starts) - 1
    face_rings = set()
    for k, g in enumerate(lay.shape_groups):
        if lay.groups[g].id in FACE_GROUPS:
            face_rings.update(range(lay.shape_rings[k], lay.shape_rings[k + 1]))
    worst = 0.0
    for r, (truth, near) in enumerate(exact):
        if not face and r in face_rings:
            continue
        ctrl = drawing.points[lay.ring_starts[r]:lay.ring_starts[r + 1]].reshape(-1, 4, 2)
        every = sample_cubics(ctrl, 0.1)
        fitted = every
        if near.any():  # fitted samples whose nearest exact sample is near a jump
            fitted = every[~near[cKDTree(truth).query(every)[1]]]
        # The exact samples away from the jumps against every fitted sample: against the
        # kept ones only, an exact sample just beside a jump measured its distance to the
        # chord over the fitted samples left out (0.074 at tol 0.05, the curves 0.041 away).
        worst = max(worst, distance_to_closed_polyline(truth[~near], every).max(),
                    distance_to_closed_polyline(fitted, truth).max())
    return worst, drawing


def test_guan_yu_angry_within_tol_of_the_exact_curves(patterns, au_bank):
    # The fast subset: the layers of one makeup (the slow sweep has the face too).
    makeup = patterns.makeup("guan_yu")
    worst, drawing = check_makeup(makeup, presets(au_bank)["angry"], au_bank, 0.1, face=False)
    assert worst <= 0.1
    # Far fewer segments than the polylines have vertices at the same tolerance.
    polylines = MakeupRig(makeup, au_bank, tol=0.1).drawing(presets(au_bank)["angry"])
    assert len(drawing.points) // 4 * 9 < len(polylines.points)


@pytest.mark.slow
@pytest.mark.parametrize("tol", [0.1, 0.25])
def test_every_makeup_within_tol_of_the_exact_curves(patterns, au_bank, tol):
    worst = {}
    for makeup in patterns.makeups():
        for name in ("angry", "happy", "surprise"):
            expression = presets(au_bank)[name]
            worst[makeup.id, name] = check_makeup(makeup, expression, au_bank, tol)[0]
    bad = {k: v for k, v in worst.items() if v > tol}
    assert set(bad) <= set(KNOWN_MISSES.get(tol, {})), bad
    assert all(v <= KNOWN_MISSES[tol][k] for k, v in bad.items()), bad


# Known misses by tolerance, (makeup, preset) -> bound: none since the field lattice's side
# edges are pinned (杨戬's contour under surprise was 0.123 units at tol 0.1, now 0.076).
# The test fails when a case joins them or grows past its bound.
KNOWN_MISSES: dict[float, dict[tuple[str, str], float]] = {}


def test_core_matches_twin_on_a_makeup(patterns, au_bank):
    drawing = MakeupRig(patterns.makeup("guan_yu"), au_bank, tol=0.025).drawing(
        presets(au_bank)["angry"])
    # The eyes, brows and nose: the twin is slow, a few rings are enough.
    lay = drawing.layout
    rings = range(2, 12)
    points = np.concatenate([drawing.points[lay.ring_starts[r]:lay.ring_starts[r + 1]]
                             for r in rings])
    offsets = np.cumsum([0] + [lay.ring_starts[r + 1] - lay.ring_starts[r] for r in rings])
    core_ctrl, core_starts = lianpu._kernels.fit_cubics(points, offsets, 0.075)
    twin_ctrl, twin_starts = reference.fit_cubics(points, offsets, 0.075)
    np.testing.assert_array_equal(core_starts, twin_starts)
    np.testing.assert_allclose(core_ctrl, twin_ctrl, rtol=0, atol=1e-6)
