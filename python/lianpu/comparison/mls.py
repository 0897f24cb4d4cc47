"""Moving least squares image deformation (Schaefer, McPhail & Warren, SIGGRAPH 2006).

Handles ``p_i`` go to targets ``q_i``. At a point ``v`` each handle weighs
``w_i = 1 / |p_i - v|^(2 alpha)`` (``alpha = 1`` as in the paper); with the weighted centroids
``p*``, ``q*`` and the centred handles ``p^_i = p_i - p*``, ``q^_i = q_i - q*``, the
deformation is the best map of the chosen family in the weighted least-squares sense::

    f(v) = (v - p*) M(v) + q*

where ``M`` minimises ``sum_i w_i |p^_i M - q^_i|^2`` over

- ``affine``: every 2 x 2 matrix, ``M = (sum w p^T p^)^-1 sum w p^T q^`` (the paper's Eq. 5);
- ``similarity``: rotations times a scale. In complex numbers ``M`` is multiplication by
  ``z = sum w conj(p^) q^ / sum w |p^|^2`` (Eq. 7, ``mu_s = sum w |p^|^2``);
- ``rigid``: rotations only, ``z / |z|`` (Eq. 8's ``mu_r = |sum w conj(p^) q^|``): the
  paper's ``|v - p*| f_r / |f_r| + q*`` is the same map written with the rotated vector.

A point exactly on a handle takes its target (the weight is infinite there; the limit is
``q_i``). The deformation reproduces any map of its family: if every ``q_i`` is ``A(p_i)``
for one affine (similarity, rigid) ``A``, then ``f = A`` everywhere.

Evaluation is exact per point and vectorised: the weighted sums over handles are one matrix
product per chunk of points, the chunk sized so that the ``(points, handles)`` weight matrix
stays near :data:`CHUNK_ELEMENTS` float64 values (memory bounded whatever the image size).
Squared distances come from the coordinate differences (an exact zero on a handle); the
weighted sums are taken about a local origin (the handles' mean, the targets' mean) to keep
the cancellation of the centred moments small, and the few points within 1e-3 of the
handles' spread from a handle (where the centred moments shrink with the distance) sum the
centred handles directly. Agreement with a point-by-point evaluation of the paper's
formulas is tested to 1e-9.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.distance import cdist

from lianpu._util.validate import is_number
from lianpu.errors import InputError

__all__ = ["CHUNK_ELEMENTS", "MLS_KINDS", "mls_backward_map", "mls_deform", "pixel_centres"]

#: The three deformation families of the paper.
MLS_KINDS = ("affine", "similarity", "rigid")
#: Points x handles per chunk of the evaluation: 512 kB of float64 per chunk array, which
#: stays in a core's cache (2-4x faster than chunks of 8 MB, measured at 512 px).
CHUNK_ELEMENTS = 1 << 16


def as_points(value, name: str) -> np.ndarray:
    """``value`` as finite ``(N, 2)`` float64 points, or an error naming ``name``."""
    try:
        pts = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{name}: expected an array of (x, y) points, got {value!r:.80}"
                         ) from exc
    if pts.ndim != 2 or pts.shape[1] != 2:
        raise InputError(f"{name}: expected an array of shape (N, 2), got shape {pts.shape}")
    if not np.all(np.isfinite(pts)):
        raise InputError(f"{name}: expected finite coordinates, got NaN or infinity")
    return np.ascontiguousarray(pts)


def pixel_centres(shape) -> np.ndarray:
    """Every pixel centre ``(x, y)`` of a ``(rows, cols)`` image, row by row: ``(N, 2)``."""
    rows, cols = (int(n) for n in shape)
    gx, gy = np.meshgrid(np.arange(cols, dtype=np.float64), np.arange(rows, dtype=np.float64))
    return np.column_stack([gx.ravel(), gy.ravel()])


def _check_handles(handles, targets, kind: str) -> tuple[np.ndarray, np.ndarray]:
    if kind not in MLS_KINDS:
        raise InputError(f"kind: expected one of {list(MLS_KINDS)}, got {kind!r}")
    p, q = as_points(handles, "handles"), as_points(targets, "targets")
    if len(p) != len(q):
        raise InputError(f"targets: expected one per handle ({len(p)}), got {len(q)}")
    if len(np.unique(p, axis=0)) != len(p):
        raise InputError("handles: expected distinct points (the deformation is undefined "
                         "at a point claimed by two handles), got duplicates")
    spread = p - p.mean(axis=0)
    # Affine needs three handles off one line, the others two distinct handles; otherwise
    # the weighted normal equations are singular everywhere.
    need = 2 if kind == "affine" else 1
    if len(p) < need + 1 or np.linalg.matrix_rank(spread) < need:
        raise InputError(f"handles: {kind} moving least squares needs at least "
                         f"{'three handles not on one line' if need == 2 else 'two handles'}, "
                         f"got {len(p)}")
    return p, q


def mls_deform(points, handles, targets, kind: str = "rigid", *, alpha: float = 1.0
               ) -> np.ndarray:
    """The moving-least-squares deformation taking ``handles`` to ``targets``, at ``points``.

    Parameters
    ----------
    points : array-like of shape (N, 2)
        Where to evaluate, in the handles' units (pixels in the image warps).
    handles : array-like of shape (K, 2)
        Control points ``p_i``, distinct.
    targets : array-like of shape (K, 2)
        Their images ``q_i``, same units.
    kind : {"rigid", "similarity", "affine"}
        The family of local maps (see the module notes).
    alpha : float, default 1.0
        Weight exponent, ``w_i = |p_i - v|^(-2 alpha)``; the paper uses 1.

    Returns
    -------
    ndarray of shape (N, 2)
        ``f(v)`` for every point, float64; ``q_i`` exactly where a point equals ``p_i``.

    Examples
    --------
    >>> p = [(0, 0), (10, 0), (0, 10), (10, 10)]
    >>> mls_deform([(10, 0), (5, 5)], p, np.add(p, (3, -1)), "rigid").round(9)
    array([[13., -1.],
           [ 8.,  4.]])
    """
    p, q = _check_handles(handles, targets, kind)
    v = as_points(points, "points")
    if not is_number(alpha) or not alpha > 0:
        raise InputError(f"alpha: expected a positive number, got {alpha!r}")
    # A local origin in each space: the map commutes with translating p and v together,
    # and with translating q.
    p0, q0 = p.mean(axis=0), q.mean(axis=0)
    p, q, v = p - p0, q - q0, v - p0
    table = _moment_table(p, q, kind)
    # Below this squared distance to a handle the expanded moments lose too many digits
    # (the centred spread shrinks with the distance); those few points are centred directly.
    near = _NEAR * float(np.mean(np.sum(p * p, axis=1)))
    out = np.empty_like(v)
    step = max(1, CHUNK_ELEMENTS // len(p))
    for start in range(0, len(v), step):
        chunk = v[start:start + step]
        out[start:start + step] = _evaluate(chunk, p, q, table, kind, float(alpha), near)
    return out + q0


#: Squared distance to a handle, relative to the handles' mean square spread, below which a
#: point's moments are centred directly: a relative error of about 1e-16 / _NEAR in ``M``
#: times ``|v - p*|`` (about the distance), far below 1e-9 in the units of the handles.
_NEAR = 1e-6


def _moment_table(p, q, kind):
    """Columns whose weighted sums give the weights, centroids and moments ``M`` needs."""
    px, py, qx, qy = p[:, 0], p[:, 1], q[:, 0], q[:, 1]
    columns = [np.ones(len(p)), px, py, qx, qy]
    if kind == "affine":
        columns += [px * px, px * py, py * py, px * qx, px * qy, py * qx, py * qy]
    else:
        # conj(p) q = (p.q) + i (p x q), and |p|^2.
        columns += [px * qx + py * qy, px * qy - py * qx, px * px + py * py]
    return np.stack(columns, axis=1)


def _evaluate(v, p, q, table, kind, alpha, near):
    # Squared distances from the differences themselves (exact zeros on a handle), in C.
    d2 = cdist(v, p, "sqeuclidean")
    closest = d2.min(axis=1)
    # A point on a handle: its row's weights are infinite; the row is replaced below.
    on_handle = np.flatnonzero(closest == 0.0)
    hit = d2[on_handle].argmin(axis=1)
    d2[on_handle] = 1.0
    w = np.reciprocal(d2, out=d2) if alpha == 1.0 else d2 ** -alpha
    s = w @ table  # (n, columns): the weighted sums
    W = s[:, :1]
    ps, qs = s[:, 1:3] / W, s[:, 3:5] / W  # p*, q*
    # Centred moments from the expanded sums: sum w a^ b^ = sum w a b - W a* b*.
    if kind == "affine":
        a = [ps[:, 0], ps[:, 0], ps[:, 1], ps[:, 0], ps[:, 0], ps[:, 1], ps[:, 1]]
        b = [ps[:, 0], ps[:, 1], ps[:, 1], qs[:, 0], qs[:, 1], qs[:, 0], qs[:, 1]]
        mom = s[:, 5:] - W * np.stack([x * y for x, y in zip(a, b, strict=True)], axis=1)
    else:
        dot = ps[:, 0] * qs[:, 0] + ps[:, 1] * qs[:, 1]
        cross = ps[:, 0] * qs[:, 1] - ps[:, 1] * qs[:, 0]
        mom = s[:, 5:] - W * np.stack([dot, cross, ps[:, 0] ** 2 + ps[:, 1] ** 2], axis=1)
    close = np.flatnonzero((closest < near) & (closest > 0.0))
    if close.size:
        mom[close] = _centred_moments(w[close], p, q, ps[close], qs[close], kind)
    f = _apply(v - ps, mom, kind) + qs
    f[on_handle] = q[hit]
    return f


def _centred_moments(w, p, q, ps, qs, kind):
    """The moments of :func:`_evaluate`, summed over the centred handles themselves."""
    ph, qh = p[None] - ps[:, None], q[None] - qs[:, None]  # (n, K, 2)
    if kind == "affine":
        pairs = [(ph, 0, ph, 0), (ph, 0, ph, 1), (ph, 1, ph, 1),
                 (ph, 0, qh, 0), (ph, 0, qh, 1), (ph, 1, qh, 0), (ph, 1, qh, 1)]
        return np.stack([np.sum(w * a[..., i] * b[..., j], axis=1) for a, i, b, j in pairs],
                        axis=1)
    dot = np.sum(w * (ph[..., 0] * qh[..., 0] + ph[..., 1] * qh[..., 1]), axis=1)
    cross = np.sum(w * (ph[..., 0] * qh[..., 1] - ph[..., 1] * qh[..., 0]), axis=1)
    return np.stack([dot, cross, np.sum(w * np.sum(ph * ph, axis=2), axis=1)], axis=1)


def _apply(d, mom, kind):
    """``(v - p*) M`` from the centred moments, ``d = v - p*`` as ``(n, 2)``."""
    x, y = d[:, 0], d[:, 1]
    if kind == "affine":
        sxx, sxy, syy, m00, m01, m10, m11 = mom.T
        det = sxx * syy - sxy * sxy
        # Row vector (x, y) times P^-1 Q, with P^-1 = [[syy, -sxy], [-sxy, sxx]] / det.
        a, b = (x * syy - y * sxy) / det, (y * sxx - x * sxy) / det
        return np.stack([a * m00 + b * m10, a * m01 + b * m11], axis=1)
    re, im, mu = mom.T
    if kind == "rigid":
        mu = np.hypot(re, im)
    re, im = re / mu, im / mu
    return np.stack([x * re - y * im, x * im + y * re], axis=1)


def mls_backward_map(shape, moved, neutral, kind: str = "rigid"
                     ) -> tuple[np.ndarray, np.ndarray]:
    """The backward map of an MLS image warp, for ``cv2.remap``.

    An output pixel centre ``v`` samples the neutral image at ``f(v)``, where ``f`` is the
    MLS deformation taking the *moved* landmarks to the *neutral* ones: warping an image
    needs the map from the deformed picture back into the source.

    Parameters
    ----------
    shape : tuple of int
        ``(rows, cols)`` of the output image.
    moved : array-like of shape (K, 2)
        Landmarks where the expression puts them, pixel coordinates (centres at integers).
    neutral : array-like of shape (K, 2)
        The same landmarks in the neutral image, pixel coordinates.
    kind : {"rigid", "similarity", "affine"}
        The family of local maps.

    Returns
    -------
    map_x, map_y : ndarray of shape (rows, cols), float64
        Source pixel coordinates of every output pixel (``cv2.remap`` wants them as
        float32).
    """
    rows, cols = (int(n) for n in shape)
    src = mls_deform(pixel_centres(shape), moved, neutral, kind)
    return src[:, 0].reshape(rows, cols), src[:, 1].reshape(rows, cols)
