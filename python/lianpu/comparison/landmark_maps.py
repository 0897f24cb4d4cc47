"""Backward maps of two landmark warps: the thin-plate spline and the piecewise-affine mesh.

Both map every output pixel centre to the point of the neutral image it shows, as
``cv2.remap`` wants, and both are evaluated exactly per pixel.

- :class:`ThinPlateSpline` (Bookstein, "Principal warps: thin-plate splines and the
  decomposition of deformations", IEEE PAMI 1989): ``f(v) = a + A v + sum_i w_i U(|v -
  p_i|)`` with ``U(r) = r^2 log r^2``, interpolating ``f(p_i) = q_i`` with ``sum w_i = 0``
  and ``sum w_i p_i = 0``: one ``(K + 3)`` linear system, solved in float64. (scikit-image's
  ``ThinPlateSplineTransform`` uses the same kernel but rounds the system matrix to
  float32; the maps differ by that rounding, a few thousandths of a pixel on the
  comparison's landmarks.) The kernel sums are one matrix product per chunk of pixels,
  the chunk sized so that the ``(pixels, landmarks)`` kernel matrix stays near
  :data:`lianpu.comparison.mls.CHUNK_ELEMENTS` values (as the MLS evaluation).
- :func:`piecewise_affine_map`: the Delaunay triangulation of the moved landmarks
  (:class:`scipy.spatial.Delaunay`, as scikit-image's ``PiecewiseAffineTransform``); a
  pixel inside triangle ``t`` takes the neutral point of its barycentric coordinates in
  ``t``, which is ``t``'s affine map. A pixel outside the triangulation maps to ``(-1,
  -1)``, as scikit-image's transform does.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import Delaunay
from scipy.spatial.distance import cdist

from lianpu.comparison.mls import CHUNK_ELEMENTS, as_points, pixel_centres
from lianpu.errors import InputError

__all__ = ["ThinPlateSpline", "piecewise_affine_map"]


def _pairs(source, target) -> tuple[np.ndarray, np.ndarray]:
    p, q = as_points(source, "source"), as_points(target, "target")
    if len(p) != len(q):
        raise InputError(f"target: expected one point per source point ({len(p)}), got "
                         f"{len(q)}")
    if len(p) < 3:
        raise InputError(f"source: expected at least 3 points, got {len(p)}")
    return p, q


def _kernel(d2: np.ndarray) -> np.ndarray:
    """``U = r^2 log r^2`` from squared distances, in place; 0 at ``r = 0``."""
    zero = d2 == 0.0
    d2[zero] = 1.0  # log 1 = 0 gives U = 0 there
    return np.multiply(d2, np.log(d2), out=d2)


class ThinPlateSpline:
    """The thin-plate spline through ``source -> target`` point pairs (module notes).

    Parameters
    ----------
    source : array-like of shape (K, 2)
        Distinct points, not all on one line.
    target : array-like of shape (K, 2)
        Their images.

    Examples
    --------
    >>> tps = ThinPlateSpline([(0, 0), (4, 0), (0, 4), (4, 4)], [(1, 0), (5, 0), (1, 4), (6, 5)])
    >>> tps([(4, 4), (0, 0)]).round(12)
    array([[6., 5.],
           [1., 0.]])
    """

    def __init__(self, source, target):
        p, q = _pairs(source, target)
        if np.linalg.matrix_rank(p - p.mean(axis=0)) < 2:
            raise InputError("source: expected points not all on one line (the spline's "
                             "affine part is undefined), got collinear points")
        k = len(p)
        # A local origin keeps the affine columns of the system of the kernel's scale.
        self._origin = p.mean(axis=0)
        self.source = p
        c = p - self._origin
        system = np.zeros((k + 3, k + 3))
        system[:k, :k] = _kernel(cdist(c, c, "sqeuclidean"))
        system[:k, k] = system[k, :k] = 1.0
        system[:k, k + 1:] = c
        system[k + 1:, :k] = c.T
        rhs = np.zeros((k + 3, 2))
        rhs[:k] = q
        try:
            coef = np.linalg.solve(system, rhs)
        except np.linalg.LinAlgError as exc:
            raise InputError("source: expected distinct points, got a singular spline "
                             "system") from exc
        self._weights, self._affine = coef[:k], coef[k:]  # (K, 2); rows 1, x, y

    def __call__(self, points) -> np.ndarray:
        """The spline at ``points`` ``(N, 2)``: ``(N, 2)`` float64."""
        v = as_points(points, "points") - self._origin
        c = self.source - self._origin
        out = np.empty_like(v)
        step = max(1, CHUNK_ELEMENTS // len(c))
        for start in range(0, len(v), step):
            chunk = v[start:start + step]
            out[start:start + step] = (_kernel(cdist(chunk, c, "sqeuclidean")) @ self._weights
                                       + chunk @ self._affine[1:] + self._affine[0])
        return out

    def backward_map(self, shape) -> tuple[np.ndarray, np.ndarray]:
        """The spline at every pixel centre of a ``(rows, cols)`` image (float64 maps)."""
        rows, cols = (int(n) for n in shape)
        out = self(pixel_centres(shape))
        return out[:, 0].reshape(rows, cols), out[:, 1].reshape(rows, cols)


def piecewise_affine_map(shape, moved, neutral) -> tuple[np.ndarray, np.ndarray]:
    """The backward map of the piecewise-affine warp taking ``neutral`` to ``moved``.

    Parameters
    ----------
    shape : tuple of int
        ``(rows, cols)`` of the output image.
    moved : array-like of shape (K, 2)
        Landmarks where the expression puts them, pixel coordinates; their Delaunay
        triangulation is the mesh.
    neutral : array-like of shape (K, 2)
        The same landmarks in the neutral image.

    Returns
    -------
    map_x, map_y : ndarray of shape (rows, cols), float64
        The neutral point of every output pixel centre; ``-1`` outside the mesh.
    """
    q, p = _pairs(moved, neutral)
    rows, cols = (int(n) for n in shape)
    mesh = Delaunay(q)
    v = pixel_centres(shape)
    simplex = mesh.find_simplex(v)
    out = np.full_like(v, -1.0)
    inside = np.flatnonzero(simplex >= 0)
    s = simplex[inside]
    # Barycentric coordinates from scipy's affine transform of each triangle: the first
    # two are T (v - r), the third completes the sum to 1.
    T = mesh.transform[s]
    b = np.einsum("nij,nj->ni", T[:, :2], v[inside] - T[:, 2])
    corners = p[mesh.simplices[s]]  # (n, 3, 2)
    out[inside] = (b[:, :1] * corners[:, 0] + b[:, 1:] * corners[:, 1]
                   + (1.0 - b.sum(axis=1, keepdims=True)) * corners[:, 2])
    return out[:, 0].reshape(rows, cols), out[:, 1].reshape(rows, cols)
