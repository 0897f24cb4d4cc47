"""Pairing the left and right shapes that mirror each other into bilateral patterns.

A shape on the subject's right (X <= 500) and one on the left (X >= 500) of the same
class, fill and fill rule are a pair when the mirror image ``X -> 1000 - X`` of the left one
lies within ``tol`` of the right one: the symmetric Hausdorff distance between their
outlines, in canvas units, measured on the outlines flattened within 0.05 units and
sampled every 0.5 units (so the measured distance is within 0.3 units of the exact one;
OpenCV measures in float32, 1e-4 units on the canvas).
Pairs are taken closest first, each shape in one pair at most; the rest stay one-sided
(``right`` or ``left`` patterns without a mirror, so asymmetric 歪脸 work).
"""

from __future__ import annotations

from collections.abc import Sequence

import cv2
import numpy as np

from lianpu._kernels import flatten_cubics
from lianpu.bank.schema import MIDLINE

__all__ = ["DEFAULT_PAIR_TOL", "hausdorff", "mirror_pairs", "outline_samples"]

#: Largest Hausdorff distance between a right shape and a mirrored left one that makes them
#: a pair, canvas units (2 px on a 512 px wide render).
DEFAULT_PAIR_TOL = 4.0

_FLAT = 0.05
_STEP = 0.5


def _rings(subpaths: Sequence[np.ndarray]) -> list[np.ndarray]:
    return [flatten_cubics(np.ascontiguousarray(s, dtype=np.float64), _FLAT)[0]
            for s in subpaths]


def outline_samples(subpaths: Sequence[np.ndarray]) -> np.ndarray:
    """Points along every closed sub-path, at most 0.5 canvas units apart.

    Parameters
    ----------
    subpaths : sequence of ndarray of shape (S, 4, 2)
        Closed cubic sub-paths, canvas units.

    Returns
    -------
    ndarray of shape (N, 2)
    """
    out = []
    for ring in _rings(subpaths):
        a, b = ring, np.roll(ring, -1, axis=0)
        n = np.maximum(np.ceil(np.hypot(*(b - a).T) / _STEP), 1).astype(int)
        for k in range(len(a)):
            t = np.arange(n[k])[:, None] / n[k]
            out.append(a[k] + t * (b[k] - a[k]))
    return np.concatenate(out) if out else np.zeros((0, 2))


def _directed(points: np.ndarray, rings: list[np.ndarray], limit: float = np.inf) -> float:
    """Largest distance from ``points`` to the nearest edge of ``rings``.

    Point-to-polygon distances by OpenCV (``cv2.pointPolygonTest``, float32 vertices: 1e-4
    units on the canvas); stops early, returning a value above ``limit``, once some point
    is farther than it.
    """
    polys = [np.ascontiguousarray(r, dtype=np.float32).reshape(-1, 1, 2) for r in rings]
    worst = 0.0
    for x, y in points.tolist():
        d = min(abs(cv2.pointPolygonTest(poly, (x, y), True)) for poly in polys)
        if d > worst:
            worst = d
            if worst > limit:
                break
    return worst


def hausdorff(a: Sequence[np.ndarray], b: Sequence[np.ndarray],
              limit: float = np.inf) -> float:
    """Symmetric Hausdorff distance between two outlines, canvas units (within 0.3).

    Parameters
    ----------
    a, b : sequence of ndarray of shape (S, 4, 2)
        Closed cubic sub-paths.
    limit : float, optional
        Stop measuring once the distance is known to exceed it (then some value above it
        is returned).

    Returns
    -------
    float

    Examples
    --------
    >>> from lianpu.bank.svgpath import parse_path
    >>> sq = parse_path("M0 0 H10 V10 H0 Z")
    >>> round(hausdorff(sq, parse_path("M0 0 H10 V12 H0 Z")), 6)
    2.0
    """
    return max(_directed(outline_samples(a), _rings(b), limit),
               _directed(outline_samples(b), _rings(a), limit))


def _mirror(subpaths: Sequence[np.ndarray]) -> list[np.ndarray]:
    out = []
    for s in subpaths:
        m = np.array(s, dtype=np.float64)
        m[..., 0] = 2.0 * MIDLINE - m[..., 0]
        out.append(m)
    return out


def mirror_pairs(right: Sequence[Sequence[np.ndarray]], left: Sequence[Sequence[np.ndarray]],
                 tol: float = DEFAULT_PAIR_TOL, boxes=None
                 ) -> list[tuple[int, int, float]]:
    """Which right outlines the mirrored left ones match.

    Parameters
    ----------
    right, left : sequence of outlines
        Each a sequence of closed ``(S, 4, 2)`` sub-paths, canvas units; the caller has
        already grouped them by class, fill and fill rule.
    tol : float, default :data:`DEFAULT_PAIR_TOL`
        Largest Hausdorff distance of a pair, canvas units.
    boxes : tuple of two sequences of 4-tuples, optional
        The bounding boxes of ``right`` and ``left`` (computed when not given).

    Returns
    -------
    list of (int, int, float)
        ``(index in right, index in left, distance)``, closest pairs first.
    """
    from lianpu.bank.pattern import cubic_bounds

    if boxes is None:
        boxes = ([cubic_bounds(np.concatenate(r)) for r in right],
                 [cubic_bounds(np.concatenate(m)) for m in left])
    mirrored = [_mirror(m) for m in left]
    mboxes = [(2 * MIDLINE - b[2], b[1], 2 * MIDLINE - b[0], b[3]) for b in boxes[1]]
    found = []
    for i, r in enumerate(right):
        for j, m in enumerate(mirrored):
            # The boxes' largest side offset is a lower bound of the Hausdorff distance.
            if max(abs(u - v) for u, v in zip(boxes[0][i], mboxes[j], strict=True)) > tol:
                continue
            d = hausdorff(r, m, tol)
            if d <= tol:
                found.append((d, i, j))
    out, used_r, used_l = [], set(), set()
    for d, i, j in sorted(found):
        if i not in used_r and j not in used_l:
            used_r.add(i)
            used_l.add(j)
            out.append((i, j, d))
    return out
