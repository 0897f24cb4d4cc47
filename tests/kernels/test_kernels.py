"""One test suite for the compiled kernels and their NumPy twin (docs/reference/kernels.md).

Every test taking the ``impl`` fixture runs against both ``lianpu._core`` and
``lianpu._reference``; ``test_core_matches_twin`` compares the two directly. Random
lattices have degrees 1..8 along each axis, weights in [0.5, 2] and random boxes, all from
fixed seeds.
"""

import math

import numpy as np
import pytest

import lianpu._reference as reference
from curves import bezier, distance_to_polyline, subpaths
from lianpu._core import InverseStatus

# Status codes of Lattice.invert, as the compiled core numbers them.
INSIDE, OUTSIDE, OVERLAP, FOLD, NONE = (int(s) for s in (
    InverseStatus.INSIDE, InverseStatus.OUTSIDE, InverseStatus.OVERLAP, InverseStatus.FOLD,
    InverseStatus.NONE))

# Every degree 1..8 appears once along x and once along y.
DEGREES = [(1, 3), (2, 8), (3, 1), (4, 6), (5, 2), (6, 7), (7, 5), (8, 4)]
CASES = range(len(DEGREES))
REL = 1e-12


@pytest.fixture(params=["core", "reference"])
def impl(request):
    """The module under test: the compiled core or the NumPy reference."""
    if request.param == "core":
        import lianpu._core as core  # a missing build must fail, not skip

        return core
    return reference


# ----------------------------------------------------------------------- helpers


class Case:
    """A random lattice of ``impl`` with its seeded generator and box geometry."""

    def __init__(self, impl, index, unit_weights=False, box=None):
        self.rng = np.random.default_rng(1000 + index)
        self.degree = DEGREES[index]
        l, m = self.degree
        if box is None:
            x0, y0 = self.rng.uniform(-200.0, 200.0, 2)
            w = self.rng.uniform(10.0, 300.0)
            h = w * self.rng.uniform(0.5, 2.0)
            box = (x0, y0, x0 + w, y0 + h)
        self.box = tuple(float(v) for v in box)
        self.size = np.array([self.box[2] - self.box[0], self.box[3] - self.box[1]])
        self.scale = float(np.max(np.abs(self.box)))  # magnitude of coordinates
        weights = self.rng.uniform(0.5, 2.0, (l + 1, m + 1))
        self.weights = None if unit_weights else weights
        self.lattice = impl.Lattice(self.box, self.degree, self.weights)
        self.shape = (l + 1, m + 1)

    def inside(self, n):
        """``n`` uniform points strictly inside the box."""
        x0, y0, _, _ = self.box
        return np.array([x0, y0]) + self.rng.uniform(0.0, 1.0, (n, 2)) * self.size

    def boundary(self, n_per_edge=5):
        """Points exactly on the four edges, and the four corners."""
        x0, y0, x1, y1 = self.box
        xs = self.rng.uniform(x0, x1, n_per_edge)
        ys = self.rng.uniform(y0, y1, n_per_edge)
        edges = [
            np.column_stack([np.full(n_per_edge, x0), ys]),
            np.column_stack([np.full(n_per_edge, x1), ys]),
            np.column_stack([xs, np.full(n_per_edge, y0)]),
            np.column_stack([xs, np.full(n_per_edge, y1)]),
            np.array([[x0, y0], [x0, y1], [x1, y0], [x1, y1]]),
        ]
        return np.concatenate(edges)

    def outside(self, n):
        """Points outside the box: some far, some one ulp beyond each edge."""
        x0, y0, x1, y1 = self.box
        lo = np.array([x0, y0]) - self.size
        p = lo + self.rng.uniform(0.0, 3.0, (4 * n, 2)) * self.size
        inside = (x0 <= p[:, 0]) & (p[:, 0] <= x1) & (y0 <= p[:, 1]) & (p[:, 1] <= y1)
        xm, ym = (x0 + x1) / 2, (y0 + y1) / 2
        ulp = np.array([
            [np.nextafter(x0, -np.inf), ym], [np.nextafter(x1, np.inf), ym],
            [xm, np.nextafter(y0, -np.inf)], [xm, np.nextafter(y1, np.inf)],
            [np.nextafter(x0, -np.inf), y0], [x1, np.nextafter(y1, np.inf)],
        ])
        return np.concatenate([p[~inside][:n], ulp])

    def all_points(self):
        return np.concatenate([self.inside(40), self.boundary(), self.outside(20)])

    def dP(self, frames=None, amplitude=0.05):
        """Random displacements ``(l+1, m+1, 2)`` (or ``(F, ...)``), user units."""
        shape = self.shape + (2,) if frames is None else (frames,) + self.shape + (2,)
        return self.rng.normal(0.0, amplitude, shape) * self.size

    def fold_free_dP(self):
        """Displacements mapping the box onto itself without folding.

        Interior control points move freely; boundary control points slide along their
        edge only and corners stay, so the box's image is the box. The amplitude is halved
        until the reference Jacobian determinant is at least 0.3 on a dense grid.
        """
        l, m = self.degree
        dP = self.rng.uniform(-1.0, 1.0, self.shape + (2,)) * 0.3 * self.size / (l, m)
        dP[[0, -1], :, 0] = 0.0  # left and right edges: no x motion
        dP[:, [0, -1], 1] = 0.0  # top and bottom edges: no y motion
        twin = reference.Lattice(self.box, self.degree, self.weights)
        x0, y0, x1, y1 = self.box
        gx, gy = np.meshgrid(np.linspace(x0, x1, 61), np.linspace(y0, y1, 61))
        grid = np.column_stack([gx.ravel(), gy.ravel()])
        while twin.jacobian_det(grid, dP).min() < 0.3:
            dP *= 0.5
        return dP


def assert_close(actual, expected, scale, rel=REL):
    """``|actual - expected| <= rel * scale`` everywhere, same shape."""
    actual, expected = np.asarray(actual), np.asarray(expected)
    assert actual.shape == expected.shape
    np.testing.assert_allclose(actual, expected, rtol=0.0, atol=rel * scale)


def flat(dP):
    """``(..., l+1, m+1, 2) -> (..., K, 2)`` with ``k = i*(m+1) + j``."""
    dP = np.asarray(dP)
    return dP.reshape(dP.shape[:-3] + (-1, 2))


# ------------------------------------------------------- core against reference


@pytest.mark.parametrize("index", CASES)
def test_core_matches_twin(index):
    import lianpu._core as core

    c = Case(core, index)
    twin = reference.Lattice(c.box, c.degree, c.weights)
    points = c.all_points()
    dP, frames = c.dP(), c.dP(frames=3)
    pos = c.scale + float(c.size.max())

    assert_close(c.lattice.deform(points, dP), twin.deform(points, dP), pos)
    assert_close(c.lattice.deform(points, frames), twin.deform(points, frames), pos)
    assert_close(c.lattice.weights_matrix(points), twin.weights_matrix(points), 1.0)
    det = twin.jacobian_det(points, dP)
    assert_close(c.lattice.jacobian_det(points, dP), det, max(1.0, np.abs(det).max()))
    bound, twin_bound = c.lattice.bind(points), twin.bind(points)
    assert_close(bound.apply(dP), twin_bound.apply(dP), pos)
    assert_close(bound.apply(frames), twin_bound.apply(frames), pos)

    D = c.rng.normal(0.0, 0.1, (5,) + c.shape + (2,))
    for alpha in (c.rng.uniform(0, 1, 5), c.rng.uniform(0, 1, (4, 5))):
        expected = reference.accumulate(D, alpha, c.size, 0.8)
        assert_close(core.accumulate(D, alpha, c.size, 0.8), expected,
                     np.abs(expected).max())


# ------------------------------------------------------------------- attributes


@pytest.mark.parametrize("index", CASES)
def test_lattice_attributes(impl, index):
    c = Case(impl, index)
    l, m = c.degree
    lat = c.lattice
    assert tuple(lat.box) == c.box
    assert tuple(lat.degree) == (l, m)
    assert tuple(lat.shape) == (l + 1, m + 1)
    assert np.array_equal(lat.weights, c.weights)
    x0, y0 = c.box[:2]
    i, j = np.meshgrid(np.arange(l + 1), np.arange(m + 1), indexing="ij")
    rest = np.stack([x0 + c.size[0] * i / l, y0 + c.size[1] * j / m], axis=-1)
    assert_close(lat.rest_points, rest, c.scale)
    assert np.array_equal(impl.Lattice(c.box, c.degree).weights, np.ones((l + 1, m + 1)))


@pytest.mark.parametrize(
    "box, degree, weights",
    [
        ((0, 0, 0, 1), (2, 2), None),  # W == 0
        ((0, 1, 1, 0), (2, 2), None),  # H < 0
        ((0, 0, 1, 1), (0, 2), None),
        ((0, 0, 1, 1), (2, 13), None),
        ((0, 0, 1, 1), (1, 1), np.ones((3, 2))),  # wrong shape
        ((0, 0, 1, 1), (1, 1), [[1, 1], [0, 1]]),  # weight not > 0
    ],
)
def test_lattice_rejects_bad_arguments(impl, box, degree, weights):
    with pytest.raises(ValueError):
        impl.Lattice(box, degree, weights)


def test_bad_displacement_shape_is_rejected(impl):
    lat = impl.Lattice((0, 0, 1, 1), (2, 3))
    with pytest.raises(ValueError):
        lat.deform([[0.5, 0.5]], np.zeros((3, 3, 2)))
    with pytest.raises(ValueError):
        lat.jacobian_det([[0.5, 0.5]], np.zeros((2, 3, 4, 2)))


def test_empty_inputs_are_refused(impl):
    # Issue 2: empty arrays are bad input, refused with a ValueError naming the argument.
    lat = impl.Lattice((0, 0, 1, 1), (2, 3))
    none = np.zeros((0, 2))
    dP = np.zeros((3, 4, 2))
    for call, name in [
        (lambda: lat.deform(none, dP), "points"),
        (lambda: lat.deform(none, np.zeros((2, 3, 4, 2))), "points"),
        (lambda: lat.weights_matrix(none), "points"),
        (lambda: lat.jacobian_det(none, dP), "points"),
        (lambda: lat.invert(none, dP), "targets"),
        (lambda: lat.bind(none), "points"),
        (lambda: impl.flatten_cubics(np.zeros((0, 4, 2)), 0.1), "ctrl"),
    ]:
        with pytest.raises(ValueError, match=name):
            call()


def test_reference_status_constants():
    codes = (reference.INSIDE, reference.OUTSIDE, reference.OVERLAP, reference.FOLD,
             reference.NONE)
    assert codes == (INSIDE, OUTSIDE, OVERLAP, FOLD, NONE)


# ---------------------------------------------------------------------- deform


@pytest.mark.parametrize("index", CASES)
def test_identity_at_zero_displacement_is_exact(impl, index):
    c = Case(impl, index)  # non-unit weights
    points = c.all_points()
    zero = np.zeros(c.shape + (2,))
    assert np.array_equal(c.lattice.deform(points, zero), points)
    assert np.array_equal(c.lattice.deform(points, np.zeros((3,) + zero.shape)),
                          np.broadcast_to(points, (3,) + points.shape))
    assert np.array_equal(c.lattice.bind(points).apply(zero), points)


@pytest.mark.parametrize("index", CASES)
def test_affine_displacement_gives_the_affine_map(impl, index):
    c = Case(impl, index, unit_weights=True)
    A = np.eye(2) + c.rng.normal(0.0, 0.2, (2, 2))
    b = c.rng.normal(0.0, 10.0, 2)
    rest = c.lattice.rest_points
    dP = rest @ A.T + b - rest
    points = np.concatenate([c.inside(100), c.boundary()])
    expected = points @ A.T + b
    assert_close(c.lattice.deform(points, dP), expected, c.scale + float(c.size.max()))


@pytest.mark.parametrize("index", CASES)
def test_deformation_is_linear_in_displacements(impl, index):
    c = Case(impl, index)
    points = c.all_points()
    dP1, dP2 = c.dP(), c.dP()
    a, b = 0.7, -1.3

    def moved(dP):
        return c.lattice.deform(points, dP) - points

    assert_close(moved(a * dP1 + b * dP2), a * moved(dP1) + b * moved(dP2), c.scale)


@pytest.mark.parametrize("index", CASES)
def test_weights_matrix_is_a_partition_of_unity_inside(impl, index):
    c = Case(impl, index)
    inside = np.concatenate([c.inside(50), c.boundary()])
    outside = c.outside(30)
    R = c.lattice.weights_matrix(np.concatenate([inside, outside]))
    K = c.shape[0] * c.shape[1]
    assert R.shape == (len(inside) + len(outside), K) and R.dtype == np.float64
    assert_close(R[: len(inside)].sum(axis=1), np.ones(len(inside)), 1.0)
    assert np.all(R[: len(inside)] >= 0.0)
    assert np.all(R[len(inside):] == 0.0)


@pytest.mark.parametrize("index", CASES)
def test_boundary_points_are_deformed(impl, index):
    c = Case(impl, index)
    edge = c.boundary()
    dP = c.dP() + 0.01 * c.size  # every control point moves
    moved = c.lattice.deform(edge, dP)
    assert np.all(np.any(moved != edge, axis=1))
    assert np.all(c.lattice.weights_matrix(edge).sum(axis=1) > 0.5)


@pytest.mark.parametrize("index", CASES)
def test_outside_points_are_untouched_bitwise(impl, index):
    c = Case(impl, index)
    outside = c.outside(50)
    dP = c.dP()
    assert c.lattice.deform(outside, dP).tobytes() == outside.tobytes()
    batch = c.lattice.deform(outside, c.dP(frames=2))
    assert batch.tobytes() == np.stack([outside, outside]).tobytes()
    assert c.lattice.bind(outside).apply(dP).tobytes() == outside.tobytes()


@pytest.mark.parametrize("index", CASES)
def test_deform_is_points_plus_weights_matrix_product(impl, index):
    c = Case(impl, index)
    points = c.all_points()
    dP, frames = c.dP(), c.dP(frames=3)
    R = c.lattice.weights_matrix(points)
    pos = c.scale + float(c.size.max())
    out = c.lattice.deform(points, dP)
    assert out.shape == points.shape and out.dtype == np.float64
    assert_close(out, points + R @ flat(dP), pos)
    batch = c.lattice.deform(points, frames)
    assert batch.shape == (3,) + points.shape
    assert_close(batch, points + R @ flat(frames), pos)


# ---------------------------------------------------------------- jacobian_det


@pytest.mark.parametrize("index", CASES)
def test_jacobian_det_matches_finite_differences(impl, index):
    c = Case(impl, index)
    x0, y0 = c.box[:2]
    points = np.array([x0, y0]) + c.rng.uniform(0.05, 0.95, (60, 2)) * c.size
    dP = c.dP()
    hx, hy = 1e-5 * c.size

    def deform(p):
        return c.lattice.deform(p, dP)

    ddx = (deform(points + [hx, 0]) - deform(points - [hx, 0])) / (2 * hx)
    ddy = (deform(points + [0, hy]) - deform(points - [0, hy])) / (2 * hy)
    expected = ddx[:, 0] * ddy[:, 1] - ddy[:, 0] * ddx[:, 1]
    det = c.lattice.jacobian_det(points, dP)
    assert det.shape == (60,) and det.dtype == np.float64
    np.testing.assert_allclose(det, expected, rtol=1e-6, atol=1e-6)


@pytest.mark.parametrize("index", CASES)
def test_jacobian_det_is_one_outside(impl, index):
    c = Case(impl, index)
    assert np.all(c.lattice.jacobian_det(c.outside(50), c.dP()) == 1.0)


# ---------------------------------------------------------------------- invert


@pytest.mark.parametrize("index", CASES)
def test_invert_undoes_deform(impl, index):
    c = Case(impl, index)
    dP = c.fold_free_dP()
    points = np.concatenate([c.inside(200), c.boundary()])
    targets = c.lattice.deform(points, dP)
    sources, status = c.lattice.invert(targets, dP)
    assert sources.shape == points.shape and sources.dtype == np.float64
    assert status.shape == (len(points),) and status.dtype == np.int8
    assert np.all(status == INSIDE)
    assert_close(sources, points, float(c.size.max()), rel=1e-9)


def _edge_lattice(impl, left, right):
    """Degree (1, 2) over (10, 20, 14, 23); the left/right edges move in x only."""
    lat = impl.Lattice((10.0, 20.0, 14.0, 23.0), (1, 2))
    dP = np.zeros((2, 3, 2))
    dP[0, :, 0], dP[1, :, 0] = left, right
    return lat, dP


def test_invert_outside(impl):
    lat = impl.Lattice((10.0, 20.0, 14.0, 23.0), (2, 2))
    dP = np.zeros((3, 3, 2))
    dP[1, 1] = (0.3, -0.2)
    targets = np.array([[100.0, -50.0], [9.5, 21.0], [12.0, 23.5]])
    sources, status = lat.invert(targets, dP)
    assert np.all(status == OUTSIDE)
    assert np.array_equal(sources, targets)


def test_invert_overlap(impl):
    lat, dP = _edge_lattice(impl, 0.0, 2.0)  # x' = 10 + 6 s: stretched past x1 = 14
    targets = np.array([[15.0, 21.5], [12.0, 22.0], [16.5, 21.0]])
    sources, status = lat.invert(targets, dP)
    assert status.tolist() == [OVERLAP, INSIDE, OUTSIDE]
    expected = [[10.0 + 4.0 * 5.0 / 6.0, 21.5], [10.0 + 4.0 / 3.0, 22.0], [16.5, 21.0]]
    assert_close(sources, expected, 10.0)


def test_invert_none(impl):
    lat, dP = _edge_lattice(impl, 0.0, -2.0)  # x' = 10 + 2 s: image is [10, 12]
    targets = np.array([[13.0, 21.5], [11.0, 21.0]])
    sources, status = lat.invert(targets, dP)
    assert status.tolist() == [NONE, INSIDE]
    assert np.all(np.isnan(sources[0]))
    assert_close(sources[1], [12.0, 21.0], 10.0)


def test_invert_reseeds_when_newton_lands_outside(impl):
    # x' = x0 + W f(s), f(s) = s - 1.2 (1-s)^2 - 0.2 s (1-s) - 0.45 s^2, increasing on
    # [0, 1] (f' = 3.2 - 2.9 s). For targets just right of x0 the seed y - d(y) lies far
    # right of the box, where Newton finds the extended quadratic's other root; only the
    # box-grid seed finds the (unique) inside pre-image.
    lat = impl.Lattice((10.0, 20.0, 14.0, 23.0), (2, 1))
    dP = np.zeros((3, 2, 2))
    dP[:, :, 0] = 4.0 * np.array([-1.2, -0.1, -0.45])[:, None]
    s = np.linspace(0.0, 1.0, 81)
    points = np.column_stack([10.0 + 4.0 * s, np.full(81, 21.5)])
    targets = lat.deform(points, dP)
    sources, status = lat.invert(targets, dP)
    target_inside = targets[:, 0] >= 10.0
    assert np.all(status[target_inside] == INSIDE)
    assert np.all(status[~target_inside] == OVERLAP)
    assert_close(sources, points, 4.0, rel=1e-9)


def test_invert_fold(impl):
    lat, dP = _edge_lattice(impl, 4.0, -4.0)  # x' = 14 - 4 s: a mirror, det = -1
    targets = np.array([[11.0, 21.5], [13.5, 20.5]])
    sources, status = lat.invert(targets, dP)
    assert status.tolist() == [FOLD, FOLD]
    assert_close(sources, [[13.0, 21.5], [10.5, 20.5]], 10.0)
    assert np.all(lat.jacobian_det(sources, dP) <= 0.0)


# ----------------------------------------------------------------- inverse_map

MAP_SHAPE = (40, 48)  # (H, W) pixels
MAP_BOX = (6.3, 4.7, 41.2, 35.1)


def _exact_map(lat, dP, rect):
    """The spec's per-pixel inverse, from ``invert`` at every pixel centre."""
    rows, cols = MAP_SHAPE
    rx0, ry0, rx1, ry1 = (0.0, 0.0, cols, rows) if rect is None else rect
    sx, sy = (rx1 - rx0) / cols, (ry1 - ry0) / rows
    gx, gy = np.meshgrid(rx0 + (np.arange(cols) + 0.5) * sx, ry0 + (np.arange(rows) + 0.5) * sy)
    sources, status = lat.invert(np.column_stack([gx.ravel(), gy.ravel()]), dP)
    map_x = np.where(status == NONE, -16.0, (sources[:, 0] - rx0) / sx - 0.5)
    map_y = np.where(status == NONE, -16.0, (sources[:, 1] - ry0) / sy - 0.5)
    return map_x.reshape(MAP_SHAPE), map_y.reshape(MAP_SHAPE), status.reshape(MAP_SHAPE)


@pytest.mark.parametrize("rect", [None, (2.0, 1.0, 38.0, 31.0)])
@pytest.mark.parametrize("index", CASES)
def test_inverse_map_matches_exact_inverse(impl, index, rect):
    c = Case(impl, index, box=MAP_BOX)
    dP = c.fold_free_dP()
    map_x, map_y = c.lattice.inverse_map(MAP_SHAPE, dP, rect)
    assert map_x.shape == map_y.shape == MAP_SHAPE
    assert map_x.dtype == map_y.dtype == np.float32
    ex, ey, status = _exact_map(c.lattice, dP, rect)
    assert np.all((status == INSIDE) | (status == OUTSIDE))
    assert np.max(np.abs(map_x - ex)) <= 0.02
    assert np.max(np.abs(map_y - ey)) <= 0.02


def test_inverse_map_identity_is_exact(impl):
    lat = impl.Lattice(MAP_BOX, (3, 2), np.full((4, 3), 1.5))
    map_x, map_y = lat.inverse_map(MAP_SHAPE, np.zeros((4, 3, 2)))
    cols, rows = np.meshgrid(np.arange(MAP_SHAPE[1]), np.arange(MAP_SHAPE[0]))
    assert np.array_equal(map_x, cols.astype(np.float32))
    assert np.array_equal(map_y, rows.astype(np.float32))


def test_inverse_map_without_preimage_is_minus_16(impl):
    lat = impl.Lattice((8.0, 8.0, 40.0, 32.0), (1, 1))
    dP = np.zeros((2, 2, 2))
    dP[1, :, 0] = -16.0  # x' = 8 + 16 s: the box's right half has no pre-image
    map_x, map_y = lat.inverse_map(MAP_SHAPE, dP)
    x = np.arange(MAP_SHAPE[1]) + 0.5  # pixel centres
    y = np.arange(MAP_SHAPE[0]) + 0.5
    gx, gy = np.meshgrid(x, y)
    in_box_y = (8 <= gy) & (gy <= 32)
    none = in_box_y & (gx > 24) & (gx <= 40)
    moved = in_box_y & (gx >= 8) & (gx <= 24)
    assert np.all(map_x[none] == -16.0) and np.all(map_y[none] == -16.0)
    expected_x = np.where(moved, 8.0 + 2.0 * (gx - 8.0), gx) - 0.5
    assert np.max(np.abs(map_x[~none] - expected_x[~none])) <= 0.02
    assert np.max(np.abs(map_y[~none] - (gy - 0.5)[~none])) <= 0.02


# ----------------------------------------------------------------- BoundPoints


@pytest.mark.parametrize("index", CASES)
def test_bound_points_apply_equals_deform(impl, index):
    c = Case(impl, index)
    points = c.all_points()
    bound = c.lattice.bind(points)
    assert np.array_equal(bound.points, points)
    assert tuple(bound.lattice.box) == c.box
    dP, frames = c.dP(), c.dP(frames=4)
    pos = c.scale + float(c.size.max())
    single = bound.apply(dP)
    assert single.shape == points.shape
    assert_close(single, c.lattice.deform(points, dP), pos)
    batch = bound.apply(frames)
    assert batch.shape == (4,) + points.shape
    assert_close(batch, c.lattice.deform(points, frames), pos)


# ------------------------------------------------------------------ accumulate


@pytest.mark.parametrize("gain", [None, 0.6])
def test_accumulate(impl, gain):
    rng = np.random.default_rng(7)
    D = rng.normal(0.0, 0.1, (6, 4, 3, 2))
    size = (120.0, 45.0)
    g = 1.0 if gain is None else gain
    args = () if gain is None else (gain,)
    alpha = rng.uniform(0.0, 1.0, 6)
    expected = g * sum(alpha[a] * D[a] for a in range(6)) * np.array(size)
    out = impl.accumulate(D, alpha, size, *args)
    assert out.shape == (4, 3, 2)
    assert_close(out, expected, np.abs(expected).max())
    frames = rng.uniform(0.0, 1.0, (5, 6))
    expected = np.stack([g * sum(f[a] * D[a] for a in range(6)) * np.array(size)
                         for f in frames])
    out = impl.accumulate(D, frames, size, *args)
    assert out.shape == (5, 4, 3, 2)
    assert_close(out, expected, np.abs(expected).max())


@pytest.mark.parametrize("frames", [1, 3, 6])
def test_accumulate_idle_actions_and_every_width(impl, frames):
    # Widths 2 .. 72 doubles: whole tiles of the core's kernel, the vectors after them and
    # a last x, y pair; idle actions differ from frame to frame, and from 4 frames on the
    # core copies a tile's rows together first.
    rng = np.random.default_rng(frames)
    for shape in [(1, 1), (2, 2), (2, 3), (3, 5), (4, 4), (5, 7), (4, 9)]:
        D = rng.normal(0.0, 0.1, (7,) + shape + (2,))
        alpha = rng.uniform(0.0, 1.0, (frames, 7))
        alpha[rng.uniform(size=alpha.shape) < 0.5] = 0.0
        alpha[:, 3] = 0.0  # idle in every frame
        expected = 0.6 * np.einsum("fa,a...->f...", alpha, D) * np.array([80.0, 30.0])
        assert_close(impl.accumulate(D, alpha, (80.0, 30.0), 0.6), expected,
                     max(1.0, np.abs(expected).max()))


@pytest.mark.parametrize("idle", [False, True])
def test_accumulate_refuses_non_finite_displacements_active_or_idle(idle):
    # The core skips idle actions (zero intensity) but still checks their displacements.
    import lianpu._core as core

    D = np.zeros((3, 4, 4, 2))
    D[1, 2, 3, 0] = np.inf
    alpha = [0.5, 0.0 if idle else 0.2, 1.0]
    with pytest.raises(ValueError, match="^D: .*action 1"):
        core.accumulate(D, alpha, (10.0, 10.0))


def test_accumulate_refuses_a_sum_that_overflows():
    # Finite displacements whose sum overflows: refused, as Rig.evaluate refuses them.
    import lianpu._core as core

    D = np.full((2, 2, 2, 2), 1e308)
    with pytest.raises(ValueError, match="^D: expected .* finite"):
        core.accumulate(D, [1.0, 1.0], (1.0, 1.0))


def test_rig_offsets_are_what_add_returned():
    import lianpu._core as core

    rig = core.Rig(2)
    got = [rig.add(core.Lattice((0, 0, 1, 1), (1, 2)).bind(np.full((n, 2), 0.5)),
                   np.zeros((2, 2, 3, 2))) for n in (3, 1, 4)]
    assert got == [0, 3, 4] and rig.offsets == got


def test_rig_many_frames_equal_accumulate_then_deform():
    # 150 frames: more than the core's Rig.evaluate applies at once to small lattices (it
    # goes a few frames at a time), with idle actions differing from frame to frame.
    import lianpu._core as core

    rng = np.random.default_rng(8)
    rig, twins = core.Rig(4), []
    for box, degree in (((0, 0, 10, 8), (1, 1)), ((5, 5, 30, 20), (3, 3)), ((0, 0, 9, 9), (7, 6))):
        points = rng.uniform(box[:2], box[2:], (37, 2))
        D = rng.normal(0.0, 0.05, (4, degree[0] + 1, degree[1] + 1, 2))
        rig.add(core.Lattice(box, degree).bind(points), D)
        size = (box[2] - box[0], box[3] - box[1])
        twins.append((reference.Lattice(box, degree), points, D, size))
    alpha = rng.uniform(0.0, 1.0, (150, 4))
    alpha[rng.uniform(size=alpha.shape) < 0.4] = 0.0
    expect = np.concatenate([lattice.deform(points, reference.accumulate(D, alpha, size))
                             for lattice, points, D, size in twins], axis=1)
    assert_close(rig.evaluate(alpha), expect, 30.0)


# ------------------------------------------------------------------ flattening


def check_flattening(impl, ctrl, tol, samples=2049):
    """Run ``flatten_cubics`` and assert everything the spec promises; return its output."""
    ctrl = np.asarray(ctrl, dtype=np.float64)
    points, segment, t = impl.flatten_cubics(ctrl, tol)
    n = len(points)
    assert points.shape == (n, 2) and points.dtype == np.float64
    assert segment.shape == (n,) and segment.dtype == np.int64
    assert t.shape == (n,) and t.dtype == np.float64
    assert np.all((0.0 <= t) & (t <= 1.0))
    # Ordered by (segment, t), each vertex on its segment's curve.
    key = segment + t / 2.0
    assert np.all(np.diff(segment) >= 0) and np.all(np.diff(key) > 0)
    scale = max(1.0, float(np.abs(ctrl).max()))
    for s in range(len(ctrl)):
        on = segment == s
        assert_close(points[on], bezier(ctrl[s], t[on]), scale)
    start = 0
    for first, last, closed in subpaths(ctrl):
        mine = (segment >= first) & (segment <= last)
        count = int(mine.sum())
        assert np.all(mine[start:start + count])  # sub-paths are contiguous, in order
        seg, par, pts = segment[mine], t[mine], points[mine]
        start += count
        # Each segment starts with its own t = 0 point (shared endpoints emitted once).
        for s in range(first, last + 1):
            zero = (seg == s) & (par == 0.0)
            assert zero.sum() == 1 and np.array_equal(pts[zero][0], ctrl[s, 0])
        ones = np.flatnonzero(par == 1.0)
        if closed:
            assert len(ones) == 0  # the closing point is not emitted again
            if count > 1:
                assert not np.array_equal(pts[-1], pts[0])
        else:
            assert ones.tolist() == [count - 1] and seg[-1] == last
            assert np.array_equal(pts[-1], ctrl[last, 3])
        # Every curve point within tol of the sub-path's polyline.
        u = np.linspace(0.0, 1.0, samples)
        curve = np.concatenate([bezier(ctrl[s], u) for s in range(first, last + 1)])
        error = distance_to_polyline(curve, pts, closed).max()
        assert error <= tol * (1 + 1e-9) + 1e-12 * scale, (first, last, error, tol)
    assert start == n
    return points, segment, t


def random_path(rng):
    """Sub-paths: open (3 segments), closed (4), single open, ulp-apart, closed loop."""
    def chain(count, closed):
        ctrl = rng.uniform(0.0, 100.0, (count, 4, 2))
        ctrl[1:, 0] = ctrl[:-1, 3]
        if closed:
            ctrl[-1, 3] = ctrl[0, 0]
        return ctrl

    near = chain(2, False)
    near[1, 0, 0] = np.nextafter(near[0, 3, 0], np.inf)  # not a continuation
    return np.concatenate([chain(3, False), chain(4, True), chain(1, False), near,
                           chain(1, True)])


@pytest.mark.parametrize("tol", [1.0, 0.05, 2e-3])
def test_flatten_random_paths(impl, tol):
    ctrl = random_path(np.random.default_rng(int(1 / tol)))
    _, segment, t = check_flattening(impl, ctrl, tol)
    assert len(subpaths(ctrl)) == 6
    assert np.count_nonzero(t == 1.0) == 4  # one per open sub-path
    assert set(segment.tolist()) == set(range(len(ctrl)))


def test_flatten_tighter_tolerance_gives_more_points(impl):
    ctrl = random_path(np.random.default_rng(3))
    counts = [len(impl.flatten_cubics(ctrl, tol)[0]) for tol in (1.0, 0.1, 0.01)]
    assert counts[0] < counts[1] < counts[2]


def test_flatten_shared_endpoints_and_closing(impl):
    lines = np.array([
        [[0, 0], [1, 2], [2, 4], [3, 6]],
        [[3, 6], [4, 4], [5, 2], [6, 0]],
        [[6, 0], [4, 0], [2, 0], [0, 0]],
    ], dtype=np.float64)
    points, segment, t = check_flattening(impl, lines[:2], 0.01)  # open
    assert points.tolist() == [[0, 0], [3, 6], [6, 0]]
    assert segment.tolist() == [0, 1, 1] and t.tolist() == [0, 0, 1]
    points, segment, t = check_flattening(impl, lines, 0.01)  # closed triangle
    assert points.tolist() == [[0, 0], [3, 6], [6, 0]]
    assert segment.tolist() == [0, 1, 2] and t.tolist() == [0, 0, 0]
    apart = lines[:2].copy()
    apart[1, 0, 1] = np.nextafter(6.0, 7.0)  # one ulp: a new sub-path
    _, segment, t = check_flattening(impl, apart, 0.01)
    assert segment.tolist() == [0, 0, 1, 1] and t.tolist() == [0, 1, 0, 1]


def test_flatten_straight_line_gives_two_points(impl):
    for ctrl in ([[1, 2], [2, 4], [3, 6], [4, 8]], [[1, 2], [1.5, 3], [3.7, 7.4], [4, 8]]):
        points, segment, t = check_flattening(impl, [ctrl], 1e-6)
        assert points.tolist() == [[1, 2], [4, 8]] and t.tolist() == [0, 1]


def test_flatten_coincident_control_points(impl):
    # P3 == P0, so by the spec it is a closed sub-path: one vertex.
    points, segment, t = check_flattening(impl, [[[3.5, -2.0]] * 4], 0.01)
    assert points.tolist() == [[3.5, -2.0]] and segment.tolist() == [0] and t.tolist() == [0]


@pytest.mark.parametrize("tol", [0.1, 1e-3])
def test_flatten_cusp(impl, tol):
    check_flattening(impl, [[[0, 0], [1, 1], [0, 1], [1, 0]]], tol, samples=20001)


@pytest.mark.parametrize("tol", [0.1, 1e-3])
@pytest.mark.parametrize("along", [[0, 10, -5, 5], [0, 10, 10, 5], [0, -5, 10, 5]])
def test_flatten_collinear_doubling_back(impl, along, tol):
    origin, direction = np.array([1.0, 2.0]), np.array([0.6, 0.8])
    ctrl = origin + np.array(along, dtype=np.float64)[:, None] * direction
    points, _, _ = check_flattening(impl, [ctrl], tol, samples=20001)
    # The polyline reaches the curve's extremes along the line.
    u = np.linspace(0.0, 1.0, 20001)
    reach = (bezier(ctrl, u) - origin) @ direction
    mine = (points - origin) @ direction
    assert mine.max() >= reach.max() - tol and mine.min() <= reach.min() + tol


def test_flatten_closed_loop_segment(impl):
    loop = np.array([[[0, 0], [10, 10], [-10, 10], [0, 0]]], dtype=np.float64)
    points, segment, t = check_flattening(impl, loop, 0.01)
    assert t[0] == 0.0 and t[-1] < 1.0 and len(points) > 3


@pytest.mark.parametrize("exponent", [600, 1000])
def test_flatten_is_exact_under_power_of_two_scaling(impl, exponent):
    # Curves and tol scaled by 4^k: the same parameters, the vertices scaled exactly (by an
    # even power of two, square roots of squares scale exactly too). Near 1e300 squares of
    # coordinates overflow unless the kernel works on rescaled curves: a cusp with
    # coordinates near 1e200 once came back as 2 points, its fast test passing on inf <= inf.
    ctrl = random_path(np.random.default_rng(5))
    points, segment, t = impl.flatten_cubics(ctrl, 0.05)
    big_points, big_segment, big_t = impl.flatten_cubics(np.ldexp(ctrl, exponent),
                                                         math.ldexp(0.05, exponent))
    assert np.array_equal(big_t, t) and np.array_equal(big_segment, segment)
    assert np.array_equal(big_points, np.ldexp(points, exponent))


@pytest.mark.parametrize("tol", [0.0, -1.0, np.nan, 1e-300])
def test_flatten_rejects_bad_or_unreachable_tolerance(impl, tol):
    with pytest.raises(ValueError):
        impl.flatten_cubics([[[0, 0], [1, 1], [2, -1], [3, 0]]], tol)


def test_flatten_rejects_bad_shape(impl):
    with pytest.raises(ValueError):
        impl.flatten_cubics(np.zeros((2, 3, 2)), 0.1)


# Found by hypothesis: near-cusps with tiny (or denormal) coordinates made the sampled
# sqrt(curvature) explode, and the core refused with "would need over 10 000 000 points".
# Wang's bound now caps the placement.
@pytest.mark.parametrize(
    "ctrl",
    [
        [[[0, 0], [1, 0], [0, 4.7597139e-168], [0, 0]]],
        [[[7.58e-165, 7.58e-165], [7.58e-165, 7.58e-165], [7.58e-165, 1.0], [0, 0]]],
        [[[1e-300, 0], [0, 1e-300], [1e-300, 1e-300], [0, 0]]],
        [[[0, 0], [1e-12, 0], [2e-12, 1e-12], [1e3, 1e3]]],
    ],
)
def test_flattening_tiny_coordinates_near_cusps(impl, ctrl):
    points, _, _ = check_flattening(impl, ctrl, 1.0)
    assert len(points) <= 8
