"""The 0.5 level line of a membership, cell by cell (marching squares), vectorised.

The outline metrics (:mod:`lianpu.comparison.metrics`) need three things of a level line:
its segments (to measure distances to the line itself), points along it every <= 0.25 px,
and its length. None needs the segments joined into contours, so each cell of four
neighbouring pixels gives its own segments and nothing is assembled.
The conventions are scikit-image's ``find_contours`` (Lorensen & Cline's
marching squares on the pixel grid): a pixel is *above* when its value is greater than the
level; an edge between an above and a below pixel is crossed at the linear interpolation
``a + (level - v_a) / (v_b - v_a) (b - a)``; in a saddle cell (two above pixels on a
diagonal) the above pixels are kept apart (``fully_connected="low"``); segments of zero
length are dropped. The segments are therefore exactly those ``find_contours`` joins, and
:attr:`LevelLine.length` is the same total length.

Every segment is oriented with the above side on its left, so along a closed level line
each vertex starts exactly one segment: the points of a segment are its start and the
points ``k / n`` of the way along it (``n = ceil(length / step)``), its end excluded, and
together they are the points of the joined contours resampled the same way, each vertex
once, and the last vertex of a line that ends at the image border is added.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

__all__ = ["LevelLine", "cell_segments", "level_segments"]

# Corners of a cell as (row, column) offsets; bit k of a cell's case is corner k above.
_CORNERS = np.array([(0, 0), (0, 1), (1, 0), (1, 1)], dtype=np.float64)
# Edges as pairs of corners: top, bottom, left, right.
_EDGES = ((0, 1), (2, 3), (0, 2), (1, 3))


def _segment_table() -> np.ndarray:
    """``(16, 2, 2)`` edge indices: for each case, up to two oriented segments, -1 for none."""
    table = np.full((16, 2, 2), -1, dtype=np.int64)
    mid = np.array([_CORNERS[list(e)].mean(axis=0) for e in _EDGES])
    for case in range(1, 15):
        above = np.array([(case >> k) & 1 for k in range(4)], dtype=bool)
        crossed = [i for i, (a, b) in enumerate(_EDGES) if above[a] != above[b]]
        if len(crossed) == 2:
            pairs = [tuple(crossed)]
        else:
            # A saddle: each above corner is cut off by the segment joining its two edges.
            pairs = [tuple(i for i in crossed if k in _EDGES[i]) for k in np.flatnonzero(above)]
        for slot, (i, j) in enumerate(pairs):
            d = mid[j] - mid[i]
            rel = _CORNERS - mid[i]
            side = np.sign(d[0] * rel[:, 1] - d[1] * rel[:, 0])
            # A majority of corners tells the sides apart, saddles included (the cut corner
            # and the far corner agree, the two others are on the line's other side).
            vote = np.sum(np.where(above, side, -side))
            table[case, slot] = (i, j) if vote > 0 else (j, i)
    return table


_TABLE = _segment_table()


class LevelLine(NamedTuple):
    """The segments of a level line (:func:`level_segments`), ``(row, column)`` px.

    Attributes
    ----------
    starts, ends : ndarray of shape (S, 2)
        Each segment, oriented with the above side on its left; none of zero length.
    tail : ndarray of shape (T, 2)
        The last vertex of every line that ends at the image border.
    """

    starts: np.ndarray
    ends: np.ndarray
    tail: np.ndarray

    @property
    def length(self) -> float:
        """Total length, px."""
        d = self.ends - self.starts
        return float(np.hypot(d[:, 0], d[:, 1]).sum())

    def points(self, step: float) -> np.ndarray:
        """Points every <= ``step`` px along the line ``(N, 2)`` (module notes)."""
        seg = self.ends - self.starts
        lengths = np.hypot(seg[:, 0], seg[:, 1])
        n = np.maximum(1, np.ceil(lengths / step).astype(np.int64))
        which = np.repeat(np.arange(len(seg)), n)
        t = (np.arange(which.size) - np.repeat(np.cumsum(n) - n, n)) / n[which]
        return np.concatenate([self.starts[which] + t[:, None] * seg[which], self.tail])


def level_segments(values: np.ndarray, level: float = 0.5) -> LevelLine:
    """The ``level`` line of an image as marching-squares segments (module notes).

    Parameters
    ----------
    values : ndarray of shape (rows, columns)
        Float image (a membership 0..1).
    level : float, default 0.5
        The level.

    Returns
    -------
    LevelLine
        ``(row, column)`` coordinates, pixel centres at integers (as ``find_contours``).

    Examples
    --------
    >>> m = np.zeros((5, 5))
    >>> m[1:4, 1:4] = 1.0
    >>> line = level_segments(m)
    >>> round(line.length, 6), len(line.points(0.25))
    (10.828427, 44)
    """
    v = np.asarray(values, dtype=np.float64)
    above = v > level
    case = (above[:-1, :-1].view(np.uint8) | (above[:-1, 1:].view(np.uint8) << 1)
            | (above[1:, :-1].view(np.uint8) << 2) | (above[1:, 1:].view(np.uint8) << 3))
    r, c = np.nonzero((case != 0) & (case != 15))
    corner = np.stack([v[r, c], v[r, c + 1], v[r + 1, c], v[r + 1, c + 1]], axis=1)
    return cell_segments(r, c, corner, v.shape, level)


def cell_segments(r: np.ndarray, c: np.ndarray, corner: np.ndarray, shape, level: float = 0.5
                  ) -> LevelLine:
    """The ``level`` line's segments in the given cells of an image (module notes).

    Parameters
    ----------
    r, c : ndarray of shape (n,), int
        The cells (their top-left pixels), in row-major order; they must include every cell
        the line crosses (others are skipped), so that a caller who knows where the image
        can change (where neighbouring pixels differ) need not look at the rest.
    corner : ndarray of shape (n, 4)
        Each cell's values at its top-left, top-right, bottom-left and bottom-right pixels.
    shape : (rows, columns)
        The image's size, px.
    level : float, default 0.5
        The level.

    Returns
    -------
    LevelLine
        The segments of :func:`level_segments` on the whole image, in the same order.
    """
    above = corner > level
    k = above[:, 0] | (above[:, 1] << 1) | (above[:, 2] << 2) | (above[:, 3] << 3)
    crossed = (k != 0) & (k != 15)
    if not crossed.any():
        return LevelLine(np.zeros((0, 2)), np.zeros((0, 2)), np.zeros((0, 2)))
    r, c, k, corner = r[crossed], c[crossed], k[crossed], corner[crossed]
    origin = np.stack([r, c], axis=1).astype(np.float64)
    # The crossing of each edge of each cell (meaningful where the edge is crossed).
    cross = np.empty((r.size, 4, 2))
    for e, (a, b) in enumerate(_EDGES):
        va, vb = corner[:, a], corner[:, b]
        den = vb - va
        t = np.divide(level - va, den, out=np.zeros_like(den), where=den != 0)
        cross[:, e] = origin + _CORNERS[a] + t[:, None] * (_CORNERS[b] - _CORNERS[a])
    rows, cols = shape
    # Which cell edges lie on the image border (top, bottom, left, right): a line leaving
    # the image there ends, and its last vertex is kept.
    border = np.stack([r == 0, r == rows - 2, c == 0, c == cols - 2], axis=1)
    starts, ends, last = [], [], []
    for slot in (0, 1):
        edges = _TABLE[k, slot]
        has = edges[:, 0] >= 0
        idx = np.flatnonzero(has)
        starts.append(cross[idx, edges[has, 0]])
        ends.append(cross[idx, edges[has, 1]])
        last.append(border[idx, edges[has, 1]])
    p, q = np.concatenate(starts), np.concatenate(ends)
    tail = q[np.concatenate(last)]
    seg = q - p
    keep = np.hypot(seg[:, 0], seg[:, 1]) > 0
    return LevelLine(p[keep], q[keep], tail)
