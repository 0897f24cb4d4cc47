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

Nearest edges are found with one k-d tree over every ring: edge pieces (edges cut to at most
:data:`PIECE` spacings) are filed by their midpoints, lifted to 3-D with the ring index as a
third coordinate far apart, so that a query only ever meets its own ring and the in-plane
distances are computed exactly as in 2-D.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from lianpu.errors import InputError

__all__ = ["PIECE", "deviation", "point_polyline_distance", "resample"]

#: Edge pieces filed in the tree are at most this many query spacings long.
PIECE = 1.0
_LIFT = 1.0e6  # ring index -> third coordinate: rings this far apart never meet
_K = 4  # nearest midpoints asked first; more for the few points that need them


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


def _pieces(rings: Sequence[np.ndarray], length: float):
    """Edges of every ring cut to at most ``length``: starts, ends and ring index."""
    starts, ends, owner = [], [], []
    for r, ring in enumerate(rings):
        a, b = _closed_edges(ring)
        n = np.maximum(1, np.ceil(np.hypot(*(b - a).T) / length).astype(np.int64))
        k = np.repeat(np.arange(len(a)), n)
        j = np.arange(k.size) - np.repeat(np.cumsum(n) - n, n)
        d = (b - a)[k]
        starts.append(a[k] + (j / n[k])[:, None] * d)
        ends.append(a[k] + ((j + 1) / n[k])[:, None] * d)
        owner.append(np.full(k.size, r))
    return np.concatenate(starts), np.concatenate(ends), np.concatenate(owner)


def _segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance from points ``p`` to segments ``[a, b]`` (broadcasting over leading axes)."""
    ab = b - a
    den = np.einsum("...i,...i->...", ab, ab)
    t = np.einsum("...i,...i->...", p - a, ab) / np.where(den > 0, den, 1.0)
    t = np.clip(np.where(den > 0, t, 0.0), 0.0, 1.0)
    q = a + t[..., None] * ab
    return np.hypot(*np.moveaxis(p - q, -1, 0))


def point_polyline_distance(points, owners, rings: Sequence[np.ndarray],
                            spacing: float) -> np.ndarray:
    """Exact distance from each point to the closed polyline of its ring.

    Parameters
    ----------
    points : array-like of shape (N, 2)
        Query points.
    owners : array-like of shape (N,), int
        The ring of each point (an index into ``rings``).
    rings : sequence of ndarray of shape (P, 2)
        Closed polylines.
    spacing : float
        Scale of the search (the query spacing); edges are filed in pieces of at most
        :data:`PIECE` times it. Any positive value gives the same distances.

    Returns
    -------
    ndarray of shape (N,)
        Distances, the rings' units.
    """
    from scipy.spatial import cKDTree

    pts = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    owners = np.asarray(owners, dtype=np.int64)
    if len(pts) == 0:
        return np.zeros(0)
    piece = PIECE * spacing
    a, b, seg_owner = _pieces(rings, piece)
    mid = 0.5 * (a + b)
    half = 0.5 * float(np.hypot(*(b - a).T).max())
    tree = cKDTree(np.column_stack([mid, seg_owner * _LIFT]))
    q = np.column_stack([pts, owners * _LIFT])
    # The distance to any piece already measured is >= the true distance d, and the nearest
    # piece has its midpoint within d + half of the point: so every piece whose midpoint is
    # within (the best distance so far) + half is a candidate, and no other is.
    out = np.empty(len(pts))
    todo = np.arange(len(pts))
    k = _K
    while todo.size:
        k = min(k, len(mid))
        dist, idx = tree.query(q[todo], k=k)
        dist, idx = dist.reshape(len(todo), k), idx.reshape(len(todo), k)
        d = _segment_distance(pts[todo, None, :], a[idx], b[idx])
        best = d.min(axis=1)
        near = dist <= (best + half)[:, None]
        out[todo] = np.where(near, d, np.inf).min(axis=1)
        # Points whose k nearest all lie inside the radius may have more candidates.
        more = near[:, -1] & (k < len(mid))
        todo = todo[more]
        k *= 4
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
        dist.append(point_polyline_distance(np.concatenate(samples), own, target, spacing))
        owner.append(own)
    d, own = np.concatenate(dist), np.concatenate(owner)
    largest = np.full(R, -np.inf)
    np.maximum.at(largest, own, d)
    count = np.bincount(own, minlength=R)
    return largest, np.bincount(own, weights=d, minlength=R) / count, count
