"""A faithful re-implementation of PyGeM's FFD algorithm, written from its description.

PyGeM (``pygem.FFD``) maps the points into the lattice's unit box, then for every control
point evaluates the tensor-product Bernstein weight of all points at once with NumPy and adds
that weight times the control point's displacement: a Python loop over control points,
vectorised over points. Points outside the unit box are left where they are. This is the
baseline the issue names ("vs PyGeM's algorithm"); it is not PyGeM's code, and it drops
PyGeM's rotation of the box and its third axis, which a 2-D frontal face does not need.
"""

from math import comb

import numpy as np

__all__ = ["pygem_deform"]


def _bernstein(n: int, i: int, s: np.ndarray) -> np.ndarray:
    return comb(n, i) * s**i * (1.0 - s) ** (n - i)


def pygem_deform(box, degree, points: np.ndarray, dP: np.ndarray) -> np.ndarray:
    """Deform ``points (N, 2)`` by absolute displacements ``dP (l+1, m+1, 2)`` (unit weights).

    Parameters
    ----------
    box : (x0, y0, x1, y1)
        The lattice box, canvas units.
    degree : (l, m)
        Bernstein degrees.
    points : ndarray, shape (N, 2)
        Canvas units.
    dP : ndarray, shape (l+1, m+1, 2)
        Control-point displacements, canvas units.

    Returns
    -------
    ndarray, shape (N, 2)
    """
    x0, y0, x1, y1 = box
    l, m = degree
    s = (points[:, 0] - x0) / (x1 - x0)
    t = (points[:, 1] - y0) / (y1 - y0)
    inside = (s >= 0) & (s <= 1) & (t >= 0) & (t <= 1)
    s, t = s[inside], t[inside]
    shift = np.zeros((len(s), 2))
    for i in range(l + 1):
        bs = _bernstein(l, i, s)
        for j in range(m + 1):
            shift += (bs * _bernstein(m, j, t))[:, None] * dP[i, j]
    out = points.copy()
    out[inside] += shift
    return out
