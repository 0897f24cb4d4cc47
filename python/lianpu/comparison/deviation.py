"""How far one set of closed curves lies from another: a symmetric, Hausdorff-style measure.

Both curve sets are given as closed polylines, ring by ring (ring ``r`` of one is compared
with ring ``r`` of the other only). The measure of a ring pair:

1. each polyline is resampled at equal steps of arc length, ``spacing`` or closer, giving
   query points;
2. the query points of each are measured against the *other polyline itself* (the exact
   distance to its nearest edge, not to its nearest vertex);
3. ``max`` is the largest of these distances, both directions pooled (the Hausdorff
   distance of the two polylines, up to the sampling: the distance to a fixed curve is
   1-Lipschitz along the other, so the true supremum exceeds the sampled one by at most
   ``spacing / 2``, and by far less near a smooth maximum); ``mean`` is their mean, which
   weights every unit of length of both curves alike.

Nearest edges are found with one grid of each ring's edges
(:class:`lianpu._kernels.SegmentGrid`), which gives the exact distance to the nearest.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from lianpu._kernels import SegmentGrid
from lianpu.errors import InputError

__all__ = ["deviation", "point_polyline_distance", "resample"]


def _closed_edges(ring: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    return ring, np.roll(ring, -1, axis=0)


def resample(ring, spacing: float) -> np.ndarray:
    """Points equally spaced along a closed polyline, ``spacing`` apart or closer.

    Parameters
    ----------
    ring : array-like of shape (P, 2)
        Vertices; the closing edge is implicit.
    spacing : float
        Largest distance along the ring between consecutive points, the ring's units.

    Returns
    -------
    ndarray of shape (Q, 2)
        ``Q = ceil(length / spacing)`` points (at least one), in order along the ring from
        vertex 0, equally spaced by arc length.
    """
    a, b = _closed_edges(np.asarray(ring, dtype=np.float64))
    along = np.concatenate([[0.0], np.cumsum(np.hypot(*(b - a).T))])
    n = max(1, math.ceil(along[-1] / spacing))
    s = np.arange(n) * (along[-1] / n)
    k = np.clip(np.searchsorted(along, s, side="right") - 1, 0, len(a) - 1)
    edge = along[k + 1] - along[k]
    t = np.where(edge > 0, (s - along[k]) / np.where(edge > 0, edge, 1.0), 0.0)
    return a[k] + t[:, None] * (b[k] - a[k])


def point_polyline_distance(points, owners, rings: Sequence[np.ndarray]) -> np.ndarray:
    """Exact distance from each point to the closed polyline of its ring.

    Parameters
    ----------
    points : array-like of shape (N, 2)
        Query points.
    owners : array-like of shape (N,), int
        The ring of each point (an index into ``rings``).
    rings : sequence of ndarray of shape (P, 2)
        Closed polylines.

    Returns
    -------
    ndarray of shape (N,)
        Distances, the rings' units.
    """
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    owners = np.asarray(owners, dtype=np.int64)
    out = np.empty(len(pts))
    order = np.argsort(owners, kind="stable")
    bounds = np.searchsorted(owners[order], np.arange(len(rings) + 1))
    for r, ring in enumerate(rings):
        at = order[bounds[r]:bounds[r + 1]]
        if at.size:
            a, b = _closed_edges(np.asarray(ring, dtype=np.float64))
            out[at] = SegmentGrid(a, b).distances(pts[at])
    return out


def deviation(exact: Sequence[np.ndarray], output: Sequence[np.ndarray],
              spacing: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per ring, the largest and the mean distance between two curve sets (module notes).

    Parameters
    ----------
    exact, output : sequence of ndarray of shape (P, 2)
        The same number of closed polylines, ring ``r`` of one against ring ``r`` of the
        other.
    spacing : float
        Query spacing along both, the rings' units.

    Returns
    -------
    max, mean : ndarray of shape (R,)
        Both directions pooled, the rings' units.
    count : ndarray of shape (R,), int
        Query points of each ring, both directions (the weights of a pooled mean).

    Examples
    --------
    A unit square against itself moved up by 0.25: the top and bottom edges lie 0.25 apart,
    the sides mostly on each other.

    >>> square = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float)
    >>> [round(float(v[0]), 3) for v in deviation([square], [square + [0, 0.25]], 0.05)[:2]]
    [0.25, 0.125]
    """
    if len(exact) != len(output):
        raise InputError(f"output: expected {len(exact)} rings (as exact), got {len(output)}")
    if not spacing > 0:
        raise InputError(f"spacing: expected a positive number, got {spacing!r}")
    exact = [np.asarray(r, dtype=np.float64) for r in exact]
    output = [np.asarray(r, dtype=np.float64) for r in output]
    R = len(exact)
    if R == 0:
        return np.zeros(0), np.zeros(0), np.zeros(0, np.int64)
    dist, owner = [], []
    for source, target in ((exact, output), (output, exact)):
        samples = [resample(r, spacing) for r in source]
        own = np.repeat(np.arange(R), [len(s) for s in samples])
        dist.append(point_polyline_distance(np.concatenate(samples), own, target))
        owner.append(own)
    d, own = np.concatenate(dist), np.concatenate(owner)
    largest = np.full(R, -np.inf)
    np.maximum.at(largest, own, d)
    count = np.bincount(own, minlength=R)
    return largest, np.bincount(own, weights=d, minlength=R) / count, count
