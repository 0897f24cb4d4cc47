"""The vector methods of the comparison: the exact reference, the deviation and its bounds."""

import math

import numpy as np
import pytest

from lianpu._kernels import Lattice, flatten_cubics
from lianpu._reference.lattice import Lattice as ReferenceLattice
from lianpu.au.aubank import AUBank
from lianpu.au.expression import Expression, parse_expression, presets
from lianpu.bank.patternbank import PatternBank
from lianpu.bank.svgpath import line_cubics
from lianpu.comparison.deviation import deviation, point_polyline_distance
from lianpu.comparison.vector import (
    QUERY_SPACING_PX,
    REFERENCE_TOL_PX,
    VectorMakeup,
    exact_polyline,
    ffd_derivative_bounds,
    is_vector_method,
    parse_vector_method,
    sample_polyline,
)
from lianpu.errors import InputError
from lianpu.rig.express import MakeupRig

BOX = (0.0, 0.0, 100.0, 80.0)
# A closed sub-path of two bulging cubics, inside BOX.
RING = np.array([[[20, 40], [30, 10], [70, 10], [80, 40]],
                 [[80, 40], [70, 70], [30, 70], [20, 40]]], float)


def curved(degree=(3, 3), seed=0, scale=6.0):
    lattice = Lattice(BOX, degree)
    dP = np.random.default_rng(seed).normal(0, scale, lattice.shape + (2,))
    return lattice, dP


def deform_of(lattice, dP):
    return lambda p: lattice.deform(np.ascontiguousarray(p), dP)


@pytest.fixture(scope="module")
def bank():
    return PatternBank(), AUBank()


@pytest.fixture(scope="module")
def guan_yu(bank):
    pb, ab = bank
    return VectorMakeup(MakeupRig(pb.makeup("guan_yu"), ab))


# -- names ----------------------------------------------------------------------------------
def test_method_names():
    assert parse_vector_method("vector_points") == ("vector_points", 0.1)
    assert parse_vector_method("vector_points@0.25") == ("vector_points", 0.25)
    assert parse_vector_method("vector_controls") == ("vector_controls", None)
    assert not is_vector_method("bilinear")
    for bad, message in (("vector_points@-1", "positive number"),
                         ("vector_points@x", "positive number"),
                         ("vector_points@nan", "positive number"),
                         ("vector_bits", "expected vector_points")):
        with pytest.raises(InputError, match=message):
            parse_vector_method(bad)


# -- the distance ---------------------------------------------------------------------------
def test_point_polyline_distance_equals_brute_force():
    rng = np.random.default_rng(3)
    rings = [rng.uniform(0, 10, (n, 2)) for n in (3, 7, 40)]
    pts = rng.uniform(-2, 12, (300, 2))
    owners = rng.integers(0, 3, 300)
    got = point_polyline_distance(pts, owners, rings)
    for p, r, d in zip(pts, owners, got, strict=True):
        a, b = rings[r], np.roll(rings[r], -1, axis=0)
        t = np.clip(np.einsum("ij,ij->i", p - a, b - a) / np.einsum("ij,ij->i", b - a, b - a),
                    0, 1)
        assert d == pytest.approx(np.hypot(*(p - a - t[:, None] * (b - a)).T).min(), abs=1e-12)


def test_deviation_of_a_shifted_square():
    square = np.array([[0, 0], [4, 0], [4, 4], [0, 4]], float)
    largest, mean, count = deviation([square], [square + [0.0, 0.5]], 0.01)
    assert largest[0] == pytest.approx(0.5)
    # Per unit of length, 4 of the 16 of each square are 0.5 away, the rest as computed
    # by hand: a mean of 4 / 16.
    assert mean[0] == pytest.approx(0.25, abs=1e-3) and count[0] == 2 * 1600


# -- the exact reference --------------------------------------------------------------------
def curve_error(fine, poly):
    """The largest distance of the curve (its fine sampling's vertices) from a polyline."""
    return point_polyline_distance(fine, np.zeros(len(fine), int), [poly]).max()


def test_reference_error_quarters_as_the_sampling_doubles():
    lattice, dP = curved()
    f = deform_of(lattice, dP)
    fine = sample_polyline(RING, f, 4096)
    errors = [curve_error(fine, sample_polyline(RING, f, n)) for n in (16, 32, 64, 128)]
    ratios = np.array(errors[:-1]) / np.array(errors[1:])
    assert np.all((ratios > 3.5) & (ratios < 4.5)), ratios


def test_reference_meets_its_gap():
    lattice, dP = curved()
    f = deform_of(lattice, dP)
    fine = sample_polyline(RING, f, 8192)
    for tol in (1e-2, 1e-3):
        poly, gap = exact_polyline(RING, f, tol)
        assert 0 < gap <= tol
        # The returned polyline is one halving finer than the gap accepted.
        assert curve_error(fine, poly) <= gap / 2


def test_identity_and_straight_lines_deviate_by_zero():
    poly, gap = exact_polyline(RING, None, 1e-3)
    assert deviation([poly], [exact_polyline(RING, None, 1e-3)[0]], 0.05)[0][0] < 1e-12
    # Straight edges: every sampling of them is exact, and so is the polyline of their
    # corners, deformed by an affine lattice.
    square = line_cubics(np.array([[10, 10], [90, 15], [85, 70], [15, 60]], float))
    lattice = Lattice(BOX, (1, 1))
    affine = np.array([[1.05, 0.1], [-0.07, 0.95]])
    dP = lattice.rest_points @ affine.T + [3.0, -2.0] - lattice.rest_points
    f = deform_of(lattice, dP)
    exact, gap = exact_polyline(square, f, 1e-6)
    corners = f(flatten_cubics(square, 0.01)[0])
    assert gap < 1e-12
    assert deviation([exact], [corners], 0.05)[0][0] < 1e-12


def test_controls_are_exact_for_an_affine_lattice_only():
    lattice = Lattice(BOX, (1, 1))
    affine = np.array([[0.9, 0.2], [0.1, 1.1]])
    dP = lattice.rest_points @ affine.T + [5.0, 1.0] - lattice.rest_points
    for lat, d, exact_map in ((lattice, dP, True), (*curved(), False)):
        f = deform_of(lat, d)
        exact, _ = exact_polyline(RING, f, 1e-5)
        controls, _ = exact_polyline(f(RING.reshape(-1, 2)).reshape(RING.shape), None, 1e-5)
        dev = deviation([exact], [controls], 0.05)[0][0]
        if exact_map:
            assert dev < 1e-4  # the two samplings' own gaps only
        else:
            assert dev > 0.1


def test_derivative_bounds_hold():
    for seed, degree in enumerate([(1, 1), (2, 3), (5, 4)]):
        lattice, dP = curved(degree, seed, 4.0)
        L, M = ffd_derivative_bounds(lattice, dP)
        rng = np.random.default_rng(seed)
        x = rng.uniform([2, 2], [98, 78], (400, 2))
        v = rng.normal(size=(400, 2))
        v /= np.hypot(*v.T)[:, None]
        h = 1e-3
        f = deform_of(lattice, dP)
        jac = (f(x + h * v) - f(x - h * v)) / (2 * h)  # the Jacobian times v
        second = (f(x + h * v) - 2 * f(x) + f(x - h * v)) / h**2
        assert np.hypot(*jac.T).max() <= L * (1 + 1e-6)
        assert np.hypot(*second.T).max() <= M * (1 + 1e-4) + 1e-6
    with pytest.raises(InputError, match="unit weights"):
        ffd_derivative_bounds(Lattice(BOX, (1, 1), weights=[[1, 2], [1, 1]]), np.zeros((2, 2, 2)))


# -- the methods on a makeup ----------------------------------------------------------------
def test_identity_expression(guan_yu):
    neutral = Expression()
    controls = guan_yu.ring_deviations("vector_controls", neutral, 256)
    assert controls["max"].max() < 1e-9
    # Flattening then deforming by nothing leaves the flattening's own deviation, exactly.
    tol = 0.3
    d = guan_yu.ring_deviations(f"vector_points@{tol}", neutral, 256)
    px = 256 / 1000
    flat = [flatten_cubics(r.ctrl, tol)[0] for r in guan_yu.rings]
    exact = [exact_polyline(r.ctrl, None, REFERENCE_TOL_PX / px)[0] for r in guan_yu.rings]
    largest = deviation(exact, flat, QUERY_SPACING_PX / px)[0] * px
    np.testing.assert_array_equal(d["max"], largest)
    assert 0 < d["max"].max() <= tol * px


def test_methods_deform_as_the_lattices_do(guan_yu):
    # The control points of vector_controls, against the NumPy twin of the lattice.
    expr = parse_expression("angry", guan_yu.rig.au_bank)
    drawing, seconds = guan_yu.drawing("vector_controls", expr)
    dPs = guan_yu.rig.displacements(expr)
    details = guan_yu.rig.detail_displacements(expr)
    lay = drawing.layout
    assert seconds >= 0 and drawing.cubic
    for k, ring in enumerate(guan_yu.rings):
        got = drawing.points[lay.ring_starts[k]:lay.ring_starts[k + 1]]
        pts = ring.ctrl.reshape(-1, 2)
        if ring.key is None:
            np.testing.assert_array_equal(got, pts)
            continue
        lat = guan_yu.lattices[ring.key]
        want = ReferenceLattice(lat.box, lat.degree).deform(pts, dPs[ring.key])
        detail = guan_yu.rig.motions[ring.key].detail
        if detail is not None:  # plus the detail lattice's motion, zero outside its box
            want += ReferenceLattice(detail.box, detail.degree).deform(
                pts, details[ring.key]) - pts
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-9)


@pytest.mark.slow
@pytest.mark.parametrize("makeup", ["guan_yu", "cao_cao", "ma_wu"])
def test_points_deviation_within_its_bound_and_falls_with_the_tolerance(bank, makeup):
    pb, ab = bank
    vm = VectorMakeup(MakeupRig(pb.makeup(makeup), ab))
    inside = np.array([r.inside for r in vm.rings])
    for expr in presets(ab).values():
        worst, means = [], []
        for tol in (1.0, 0.3, 0.1):
            d = vm.ring_deviations(f"vector_points@{tol}", expr, 256)
            bound = vm.points_bound(tol, expr) * 256 / 1000
            assert np.all(np.isnan(bound) == ~inside)
            assert np.all(d["max"][inside] <= bound[inside] + d["gap"]), (expr.name, tol)
            worst.append(d["max"][inside].max())
            means.append(np.average(d["mean"], weights=d["count"]))
        # The mean falls at every step; the largest, set by the deformation of the longest
        # chords where a flattening leaves them as they were, only over the whole range.
        assert means[0] > means[1] > means[2] and worst[0] > worst[2]


def test_points_deviation_within_its_bound_on_one_case(guan_yu):
    expr = parse_expression("surprise", guan_yu.rig.au_bank)
    inside = np.array([r.inside for r in guan_yu.rings])
    d = guan_yu.ring_deviations("vector_points@0.3", expr, 256)
    bound = guan_yu.points_bound(0.3, expr) * 256 / 1000
    assert np.all(d["max"][inside] <= bound[inside] + d["gap"])
    assert 0 < d["gap"] <= REFERENCE_TOL_PX
    summary = guan_yu.deviation("vector_points@0.3", expr, 256)
    assert summary["deviation_max"] == d["max"].max()
    assert 0 < summary["deviation_mean"] < summary["deviation_max"]
    assert math.isfinite(summary["deviation_mean"])
