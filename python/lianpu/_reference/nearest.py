"""NumPy twin of ``lianpu._core.SegmentGrid``: the nearest segment by brute force.

Every point is measured against every segment, in blocks of points so that memory stays
bounded; the compiled kernel prunes the same minimum with a grid. Same formula, same
results up to rounding.
"""

from __future__ import annotations

import numpy as np

from lianpu.errors import InputError

__all__ = ["SegmentGrid"]

_BLOCK = 1 << 20  # point-segment pairs per block


def _rows(value, name: str, count: int | None = None) -> np.ndarray:
    a = np.asarray(value, dtype=np.float64)
    if a.ndim != 2 or a.shape[1] != 2 or (count is not None and len(a) != count):
        want = "(N, 2)" if count is None else f"({count}, 2)"
        raise InputError(f"{name}: expected shape {want}, got {a.shape}")
    if not np.isfinite(a).all():
        raise InputError(f"{name}: expected finite coordinates")
    return a


class SegmentGrid:
    """Segments for nearest-distance queries (see ``lianpu._core.SegmentGrid``).

    Parameters
    ----------
    starts, ends : array-like of shape (M, 2)
        The segments' end points; M >= 1, finite.
    """

    def __init__(self, starts, ends):
        self._a = _rows(starts, "starts")
        if len(self._a) == 0:
            raise InputError("starts: expected at least one segment, got none")
        self._b = _rows(ends, "ends", len(self._a))

    @property
    def segments(self) -> int:
        """How many segments, M."""
        return len(self._a)

    def __len__(self) -> int:
        return len(self._a)

    def distances(self, points) -> np.ndarray:
        """The distance from each point ``(N, 2)`` to the nearest segment ``(N,)``."""
        p = _rows(points, "points")
        a, ab = self._a, self._b - self._a
        den = np.einsum("ij,ij->i", ab, ab)
        out = np.empty(len(p))
        step = max(1, _BLOCK // len(a))
        for s in range(0, len(p), step):
            ap = p[s:s + step, None, :] - a[None]
            t = np.einsum("nij,ij->ni", ap, ab) / np.where(den > 0, den, 1.0)
            t = np.clip(np.where(den > 0, t, 0.0), 0.0, 1.0)
            d = ap - t[..., None] * ab
            out[s:s + step] = np.sqrt(np.einsum("nij,nij->ni", d, d).min(axis=1))
        return out
