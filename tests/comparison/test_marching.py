"""The cell-by-cell level line against scikit-image's find_contours (joined contours)."""

import numpy as np
import pytest
from scipy.ndimage import gaussian_filter
from scipy.spatial import cKDTree
from skimage.measure import find_contours

from lianpu.comparison.marching import cell_segments, level_segments


def points_and_length(m, step):
    """Points every <= step px along the 0.5 line of m, and its length."""
    line = level_segments(m)
    return line.points(step), line.length


def joined(m, step=0.25):
    """find_contours' contours resampled every <= step px (the metrics' former points)."""
    pts, total = [], 0.0
    for c in find_contours(m, 0.5):
        seg = np.diff(c, axis=0)
        length = np.hypot(seg[:, 0], seg[:, 1])
        total += float(length.sum())
        for p, d, n in zip(c[:-1], seg, np.maximum(1, np.ceil(length / step)), strict=True):
            pts.extend(p + d * (k / n) for k in range(int(n)))
        pts.append(c[-1])
    return np.reshape(pts, (-1, 2)), total


def smooth_field(seed, shape=(50, 61), sigma=2.0):
    m = gaussian_filter(np.random.default_rng(seed).random(shape), sigma)
    return (m - m.min()) / (m.max() - m.min())


def images():
    yield from (smooth_field(s) for s in range(6))
    q = np.round(smooth_field(7) * 4) / 4  # many pixels exactly at the level
    yield q
    yield np.array([[1.0, 0.0], [0.0, 1.0]])  # saddles
    yield np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 1.0], [0.0, 1.0, 0.0]])
    disc = np.zeros((30, 30))
    disc[5:20, 8:25] = 1.0
    yield disc


@pytest.mark.parametrize("m", list(images()))
def test_same_segments_as_find_contours(m):
    ours, length = points_and_length(m, 0.25)
    theirs, total = joined(m)
    assert length == pytest.approx(total, rel=1e-12, abs=1e-12)
    # The same point set: the joined contours only repeat the first vertex of a closed one.
    assert len(theirs) - len(ours) == sum(
        bool(np.array_equal(c[0], c[-1])) for c in find_contours(m, 0.5))
    assert cKDTree(theirs).query(ours)[0].max() < 1e-12
    assert cKDTree(ours).query(theirs)[0].max() < 1e-12


def test_spacing_and_no_line():
    pts, length = points_and_length(smooth_field(3), 0.25)
    # Each point's nearest other point is at most one step away along its segment.
    d, _ = cKDTree(pts).query(pts, k=2)
    assert d[:, 1].max() <= 0.25 + 1e-12
    assert length > 0
    none, zero = points_and_length(np.zeros((5, 5)), 0.25)
    assert none.shape == (0, 2) and zero == 0.0
    full, zero = points_and_length(np.ones((5, 5)), 0.25)
    assert full.shape == (0, 2) and zero == 0.0


def test_straight_edge_length_is_exact():
    ramp = np.tile(np.clip((np.arange(40) - 15.5) / 10, 0, 1), (200, 1))
    pts, length = points_and_length(ramp, 0.25)
    assert length == pytest.approx(199.0, abs=1e-9)
    assert np.allclose(pts[:, 1], 20.5)


@pytest.mark.parametrize("seed", range(3))
def test_cells_where_pixels_differ_give_the_same_segments(seed):
    # A posterised image: the line can only cross cells whose pixels differ, so those cells
    # alone (and any superset, in row-major order) give the whole image's segments exactly.
    m = np.round(smooth_field(seed) * 6) / 6
    whole = level_segments(m)
    a, b, c, d = m[:-1, :-1], m[:-1, 1:], m[1:, :-1], m[1:, 1:]
    for cells in ((a != b) | (a != c) | (a != d), np.ones(a.shape, bool)):
        r, col = np.nonzero(cells)
        corner = np.stack([a[r, col], b[r, col], c[r, col], d[r, col]], axis=1)
        some = cell_segments(r, col, corner, m.shape)
        assert len(whole.starts) > 10
        for x, y in zip(whole, some, strict=True):
            np.testing.assert_array_equal(x, y)
