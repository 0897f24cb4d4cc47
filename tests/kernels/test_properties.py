"""Hypothesis property tests of the kernels, run against the core and the reference.

Identity at zero displacement, linearity in the displacements, affine precision,
flattening error <= tolerance and invert o deform = identity, on random lattices
(degrees 1..8, weights in [0.5, 2], random boxes) and random cubic paths.
"""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import lianpu._reference as reference
from curves import bezier, distance_to_polyline, subpaths
from lianpu._core import InverseStatus

INSIDE, OVERLAP = int(InverseStatus.INSIDE), int(InverseStatus.OVERLAP)  # of Lattice.invert

PROPERTY = settings(max_examples=50, deadline=None, database=None)


@pytest.fixture(scope="module", params=["core", "reference"])
def impl(request):
    """The module under test: the compiled core or the NumPy reference."""
    if request.param == "core":
        import lianpu._core as core  # a missing build must fail, not skip

        return core
    return reference


def unit_floats(lo, hi):
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False)


@st.composite
def lattice_args(draw, unit_weights=False):
    """``(box, degree, weights)`` of a random lattice."""
    l, m = draw(st.integers(1, 8)), draw(st.integers(1, 8))
    x0, y0 = draw(unit_floats(-500, 500)), draw(unit_floats(-500, 500))
    w, h = draw(unit_floats(1, 500)), draw(unit_floats(1, 500))
    weights = None
    if not unit_weights:
        weights = draw(hnp.arrays(np.float64, (l + 1, m + 1), elements=unit_floats(0.5, 2)))
    return (x0, y0, x0 + w, y0 + h), (l, m), weights


def geometry(box):
    """``(origin, size, scale)`` of a box; ``scale`` bounds coordinate magnitudes."""
    origin = np.array(box[:2])
    size = np.array([box[2] - box[0], box[3] - box[1]])
    return origin, size, float(np.abs(box).max() + size.max())


def unit_points(lo=-0.5, hi=1.5):
    """Points in box-relative units, including exact 0 and 1 (boundary)."""
    coordinate = st.one_of(unit_floats(lo, hi), st.sampled_from([0.0, 1.0]))
    return hnp.arrays(np.float64, st.tuples(st.integers(1, 40), st.just(2)),
                      elements=coordinate)


def displacements(shape):
    return hnp.arrays(np.float64, shape + (2,), elements=unit_floats(-1, 1))


@PROPERTY
@given(args=lattice_args(), data=st.data())
def test_zero_displacement_is_the_identity(impl, args, data):
    box, degree, weights = args
    origin, size, _ = geometry(box)
    points = origin + data.draw(unit_points()) * size
    zero = np.zeros((degree[0] + 1, degree[1] + 1, 2))
    assert np.array_equal(impl.Lattice(box, degree, weights).deform(points, zero), points)


@PROPERTY
@given(args=lattice_args(), data=st.data(), a=unit_floats(-2, 2), b=unit_floats(-2, 2))
def test_deformation_is_linear_in_displacements(impl, args, data, a, b):
    box, degree, weights = args
    origin, size, scale = geometry(box)
    lat = impl.Lattice(box, degree, weights)
    points = origin + data.draw(unit_points()) * size
    shape = (degree[0] + 1, degree[1] + 1)
    dP1 = data.draw(displacements(shape)) * size
    dP2 = data.draw(displacements(shape)) * size

    def moved(dP):
        return lat.deform(points, dP) - points

    combined, expected = moved(a * dP1 + b * dP2), a * moved(dP1) + b * moved(dP2)
    np.testing.assert_allclose(combined, expected, rtol=0, atol=1e-12 * scale)


@PROPERTY
@given(args=lattice_args(unit_weights=True), data=st.data(),
       A=hnp.arrays(np.float64, (2, 2), elements=unit_floats(-0.5, 0.5)),
       b=hnp.arrays(np.float64, (2,), elements=unit_floats(-100, 100)))
def test_affine_displacement_gives_the_affine_map(impl, args, data, A, b):
    box, degree, _ = args
    origin, size, scale = geometry(box)
    lat = impl.Lattice(box, degree)
    points = origin + data.draw(unit_points(0.0, 1.0)) * size
    points = np.clip(points, box[:2], box[2:])  # inside, boundary included
    A = np.eye(2) + A
    rest = lat.rest_points
    out = lat.deform(points, rest @ A.T + b - rest)
    np.testing.assert_allclose(out, points @ A.T + b, rtol=0, atol=1e-12 * scale)


@PROPERTY
@given(args=lattice_args(), data=st.data())
def test_invert_undoes_a_small_deformation(impl, args, data):
    box, degree, weights = args
    origin, size, _ = geometry(box)
    lat = impl.Lattice(box, degree, weights)
    points = np.clip(origin + data.draw(unit_points(0.0, 1.0)) * size, box[:2], box[2:])
    shape = (degree[0] + 1, degree[1] + 1)
    dP = data.draw(displacements(shape)) * 0.02 * size.min() / max(degree)
    targets = lat.deform(points, dP)
    sources, status = lat.invert(targets, dP)
    x, y = targets[:, 0], targets[:, 1]
    inside = (box[0] <= x) & (x <= box[2]) & (box[1] <= y) & (y <= box[3])
    assert np.all(status == np.where(inside, INSIDE, OVERLAP))
    np.testing.assert_allclose(sources, points, rtol=0, atol=1e-9 * size.max())


@PROPERTY
@given(ctrl=hnp.arrays(np.float64, st.tuples(st.integers(1, 3), st.just(4), st.just(2)),
                       elements=unit_floats(-10, 10)),
       chained=st.booleans(), closed=st.booleans(), tol=unit_floats(1e-3, 1.0))
def test_flattening_error_is_within_tolerance(impl, ctrl, chained, closed, tol):
    if chained:
        ctrl[1:, 0] = ctrl[:-1, 3]
        if closed:
            ctrl[-1, 3] = ctrl[0, 0]
    points, segment, t = impl.flatten_cubics(ctrl, tol)
    for s in range(len(ctrl)):
        on = segment == s
        np.testing.assert_allclose(points[on], bezier(ctrl[s], t[on]), rtol=0, atol=1e-11)
    u = np.linspace(0.0, 1.0, 2001)
    for first, last, shut in subpaths(ctrl):
        vertices = points[(segment >= first) & (segment <= last)]
        curve = np.concatenate([bezier(ctrl[s], u) for s in range(first, last + 1)])
        error = distance_to_polyline(curve, vertices, shut).max()
        assert error <= tol * (1 + 1e-9) + 1e-11
