"""SegmentGrid, the exact nearest-segment distance, against its NumPy twin and by hand."""

import numpy as np
import pytest

import lianpu._core as core
import lianpu._reference as reference
from lianpu.errors import InputError


@pytest.fixture(params=["core", "reference"])
def impl(request):
    return core if request.param == "core" else reference


def _level_line_like(rng, n=3000):
    """Short chords of a wobbly closed curve, as marching squares gives a level line."""
    t = np.linspace(0, 2 * np.pi, n + 1)
    r = 120 + 15 * np.sin(5 * t) + rng.normal(0, 0.3, n + 1)
    pts = np.column_stack([300 + r * np.cos(t), 250 + 0.8 * r * np.sin(t)])
    return pts[:-1], pts[1:]


def test_hand_cases(impl):
    grid = impl.SegmentGrid([[0, 0], [4, 4]], [[10, 0], [4, 4]])
    assert len(grid) == grid.segments == 2
    d = grid.distances([[5, 3], [13, 4], [-1, 0], [4, 5], [4, 4]])
    np.testing.assert_array_equal(d, [np.sqrt(2.0), 5.0, 1.0, 1.0, 0.0])
    assert grid.distances(np.zeros((0, 2))).shape == (0,)


@pytest.mark.parametrize("seed", range(4))
def test_core_matches_twin(seed):
    rng = np.random.default_rng(seed)
    a, b = _level_line_like(rng)
    # A few long segments and points too: the core cuts them into pieces.
    a = np.vstack([a, [[0, 0], [50, 50]], rng.uniform(-100, 700, (3, 2))])
    b = np.vstack([b, [[600, 500], [50, 50]], rng.uniform(-100, 700, (3, 2))])
    q = np.vstack([rng.uniform(-300, 900, (3000, 2)), a[::7] + rng.normal(0, 0.5, (len(a[::7]), 2)),
                   [[1e12, -1e12], [300, 250]]])
    got = core.SegmentGrid(a, b).distances(q)
    want = reference.SegmentGrid(a, b).distances(q)
    np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12)


def test_points_on_the_segments_are_at_zero(impl):
    rng = np.random.default_rng(5)
    a, b = _level_line_like(rng, 500)
    t = rng.uniform(0, 1, len(a))[:, None]
    d = impl.SegmentGrid(a, b).distances(a + t * (b - a))
    assert d.max() < 1e-12


@pytest.mark.parametrize("args, name", [
    (([[0.0, 0.0]], [[np.nan, 0.0]]), "ends"),
    (([[np.inf, 0.0]], [[0.0, 0.0]]), "starts"),
    ((np.zeros((0, 2)), np.zeros((0, 2))), "starts"),
    (([[0.0, 0.0]], [[1.0, 0.0], [2.0, 0.0]]), "ends"),
    (([[0.0, 0.0, 0.0]], [[1.0, 0.0, 0.0]]), "starts"),
])
def test_bad_segments_are_refused(impl, args, name):
    with pytest.raises(InputError, match=name):
        impl.SegmentGrid(*args)


def test_bad_points_are_refused(impl):
    grid = impl.SegmentGrid([[0.0, 0.0]], [[1.0, 0.0]])
    with pytest.raises(InputError, match="points"):
        grid.distances([[np.nan, 0.0]])
    with pytest.raises(InputError, match="points"):
        grid.distances([1.0, 2.0])
