"""Twin of ``fit_cubics``: closed polylines re-fitted as chains of cubics within a tolerance.

The method is Schneider's ("An algorithm for automatically fitting digitized curves",
Graphics Gems, 1990): each run of vertices between corners is fitted by one cubic whose end
tangents are fixed, its two handle lengths found by least squares at chord-length
parameters; parameters are improved by Newton steps towards the closest curve points and
the fit by tangent distance minimisation (Wang, Pottmann & Liu 2006); a
run that still misses the tolerance is split (at its worst vertex when the fit is near, in
the middle by length when it is far off), where both halves take the tangent estimated
from the data (a G1 join).
"""

import math

import numpy as np

from lianpu._reference.common import _as_points
from lianpu.errors import InputError

__all__ = ["fit_cubics", "fit_error"]

_REFITS = 3  # refits of a run (each after a Newton step on its parameters) before a split
_REPARAM_REACH = 2.0  # a run missing by more tolerances after its first refit is halved
_COLLINEAR = 1e-9  # points this close to the chord (relative to the coordinates) are on it


def _unit(v):
    n = math.hypot(v[0], v[1])
    return v / n if n > 0 else np.zeros(2)


def _bernstein3(u):
    """The cubic Bernstein basis at the parameters ``u``, shape ``(len(u), 4)``."""
    u = np.asarray(u, dtype=np.float64)[:, None]
    s = 1.0 - u
    return np.hstack([s**3, 3 * s * s * u, 3 * s * u * u, u**3])


def _bezier(c, u):
    return _bernstein3(u) @ c


def _bezier_d1(c, u):
    u = np.asarray(u, dtype=np.float64)[:, None]
    s = 1.0 - u
    return 3.0 * (s * s * (c[1] - c[0]) + 2 * s * u * (c[2] - c[1]) + u * u * (c[3] - c[2]))


def _bezier_d2(c, u):
    u = np.asarray(u, dtype=np.float64)[:, None]
    return 6.0 * ((1 - u) * (c[2] - 2 * c[1] + c[0]) + u * (c[3] - 2 * c[2] + c[1]))


def _segment_distance(p, a, b):
    """Distance of the points ``p`` (n, 2) from the segments ``a``-``b`` (n, 2 each)."""
    ab = b - a
    len2 = np.einsum("ij,ij->i", ab, ab)
    t = np.where(len2 > 0, np.einsum("ij,ij->i", p - a, ab) / np.where(len2 > 0, len2, 1), 0)
    t = np.clip(t, 0.0, 1.0)
    return np.hypot(*(p - (a + t[:, None] * ab)).T)


def _smooth_tangent(prev, here, nxt):
    """Bessel's tangent: the parabola through three points at chord-length nodes."""
    a, b = here - prev, nxt - here
    la, lb = math.hypot(*a), math.hypot(*b)
    return _unit(lb / (la + lb) * (a / la) + la / (la + lb) * (b / lb))


def _end_tangent(q0, q1, q2=None):
    """The direction leaving ``q0``: the one-sided parabola's through q0, q1, q2."""
    chord = _unit(q1 - q0)
    if q2 is None:
        return chord
    h1, h2 = math.hypot(*(q1 - q0)), math.hypot(*(q2 - q1))
    d = (-(2 * h1 + h2) / (h1 * (h1 + h2)) * q0 + (h1 + h2) / (h1 * h2) * q1
         - h1 / (h2 * (h1 + h2)) * q2)
    t = _unit(d)
    return t if t @ chord > 0 else chord


def _line(p, q):
    d = q - p
    return np.array([p, p + d / 3.0, q - d / 3.0, q])


def fit_error(c, q, u):
    """The distance the kernel measures between a cubic and the points fitted through it.

    Parameters
    ----------
    c : ndarray, shape (4, 2)
        Control points.
    q : ndarray, shape (n, 2)
        The points, in order, canvas units.
    u : ndarray, shape (n,)
        Their parameters on the cubic.

    Returns
    -------
    error : float
        The largest of the vertex gaps ``|c(u_i) - q_i|`` and the edge gaps (``c`` at the
        midpoint parameter of edge ``i``, to the nearest of edges ``i - 1, i, i + 1``).
    worst : int
        The vertex of the largest gap (an edge's end with the larger vertex gap).
    """
    n = len(q)
    gaps = np.hypot(*(_bezier(c, u) - q).T)
    mid = _bezier(c, 0.5 * (u[:-1] + u[1:]))
    edge = _segment_distance(mid, q[:-1], q[1:])
    edge[1:] = np.minimum(edge[1:], _segment_distance(mid[1:], q[:-2], q[1:-1]))
    edge[:-1] = np.minimum(edge[:-1], _segment_distance(mid[:-1], q[1:-1], q[2:]))
    worst = int(np.argmax(gaps))
    error = float(gaps[worst])
    if n > 1 and edge.max() > error:
        i = int(np.argmax(edge))
        error = float(edge[i])
        worst = i if gaps[i] > gaps[i + 1] else i + 1
    return error, worst


def _fit_handles(q, u, ta, tb, previous=None):
    """Handle lengths along ``ta`` (at q[0]) and ``tb`` (at q[-1]) by least squares.

    Without ``previous``, of the point distances at the parameters ``u`` (Schneider); with
    it, of the distances along the previous cubic's normals at ``u`` (tangent distance
    minimisation, Wang, Pottmann & Liu 2006). None when singular or a handle turns back.
    """
    p0, p3 = q[0], q[-1]
    b = _bernstein3(u)
    a1, a2 = b[:, 1:2] * ta, b[:, 2:3] * tb
    rest = q - ((b[:, 0] + b[:, 1])[:, None] * p0 + (b[:, 2] + b[:, 3])[:, None] * p3)
    if previous is not None:
        d = _bezier_d1(previous, u)
        normal = np.column_stack([-d[:, 1], d[:, 0]])
        normal /= np.where((length := np.hypot(*normal.T)) > 0, length, 1.0)[:, None]
        a1, a2 = (a1 * normal).sum(axis=1), (a2 * normal).sum(axis=1)
        rest = (rest * normal).sum(axis=1)
    c11, c12, c22 = (a1 * a1).sum(), (a1 * a2).sum(), (a2 * a2).sum()
    x1, x2 = (a1 * rest).sum(), (a2 * rest).sum()
    det = c11 * c22 - c12 * c12
    if not abs(det) > 1e-12 * c11 * c22:
        return None
    alpha1 = (x1 * c22 - x2 * c12) / det
    alpha2 = (c11 * x2 - c12 * x1) / det
    eps = 1e-6 * math.hypot(*(p3 - p0))
    if not (alpha1 > eps and alpha2 > eps):
        return None
    return np.array([p0, p0 + alpha1 * ta, p3 + alpha2 * tb, p3])


def _third_handles(q, ta, tb, length):
    """Schneider's fallback: handles a third of the chord (or of the length) long."""
    chord = math.hypot(*(q[-1] - q[0]))
    h = (chord if chord > 1e-6 * length else length) / 3.0
    return np.array([q[0], q[0] + h * ta, q[-1] + h * tb, q[-1]])


def _reparametrise(c, q, u):
    """One Newton step of every inner parameter towards its point's closest curve point."""
    d = _bezier(c, u) - q
    d1, d2 = _bezier_d1(c, u), _bezier_d2(c, u)
    den = (d1 * d1).sum(axis=1) + (d * d2).sum(axis=1)
    step = np.where(den > 0, (d * d1).sum(axis=1) / np.where(den > 0, den, 1), 0.0)
    out = np.clip(u - step, 0.0, 1.0)
    out[0], out[-1] = u[0], u[-1]
    return out


def _collinear(q, scale):
    chord = q[-1] - q[0]
    length = math.hypot(*chord)
    if not length > _COLLINEAR * scale:
        return False
    d = q[1:] - q[0]
    off = np.abs(chord[0] * d[:, 1] - chord[1] * d[:, 0])
    along = d @ chord
    return bool(np.all(off <= _COLLINEAR * scale * length) and np.all(np.diff(along) >= 0)
                and along[0] >= 0)


def _fit_piece(q, ta, tb, tol):
    """One cubic through ``q`` within ``tol``, or None and the vertex to split at."""
    if len(q) == 2:
        return _line(q[0], q[1]), 0
    steps = np.hypot(*np.diff(q, axis=0).T)
    length = float(steps.sum())
    u = np.concatenate([[0.0], np.cumsum(steps)]) / length
    scale = max(1.0, float(np.abs(q).max()))
    if _collinear(q, scale):
        return _line(q[0], q[-1]), 0
    c = _fit_handles(q, u, ta, tb)
    if c is None:
        c = _third_handles(q, ta, tb, length)
    step = 0
    while True:
        u = _reparametrise(c, q, u)  # gaps measured from (nearly) the closest points
        err, worst = fit_error(c, q, u)
        if err <= tol or step == _REFITS:
            break
        if step >= 1 and err > _REPARAM_REACH * tol:
            # Far off: halve by length (a poor fit's worst vertex tends to lie near an end).
            return None, int(np.searchsorted(u, 0.5))
        refit = _fit_handles(q, u, ta, tb, c)
        if refit is None:
            break
        c, step = refit, step + 1
    return (c if err <= tol else None), worst


def _fit_run(q, ta, tb, tol, out):
    stack = [(0, len(q) - 1, ta, tb)]
    while stack:
        a, b, ta, tb = stack.pop()
        c, worst = _fit_piece(q[a:b + 1], ta, tb, tol)
        if c is not None:
            out.append(c)
            continue
        k = min(max(a + worst, a + 1), b - 1)
        t = _smooth_tangent(q[k - 1], q[k], q[k + 1])
        stack.append((k, b, t, tb))
        stack.append((a, k, ta, -t))


def _fit_ring(ring, tol, corner_cos, out):
    keep = np.ones(len(ring), bool)
    keep[1:] = np.any(ring[1:] != ring[:-1], axis=1)
    ring = ring[keep]
    while len(ring) > 1 and np.all(ring[-1] == ring[0]):
        ring = ring[:-1]
    n = len(ring)
    if n == 1:
        out.append(np.repeat(ring, 4, axis=0))
        return
    if n == 2:
        out += [_line(ring[0], ring[1]), _line(ring[1], ring[0])]
        return
    a = ring - np.roll(ring, 1, axis=0)
    b = np.roll(ring, -1, axis=0) - ring
    turn = (a * b).sum(axis=1) < corner_cos * np.hypot(*a.T) * np.hypot(*b.T)
    corners = np.flatnonzero(turn)
    start = int(corners[0]) if len(corners) else 0
    ring = np.roll(ring, -start, axis=0)
    q = np.vstack([ring, ring[:1]])
    if not len(corners):
        t = _smooth_tangent(ring[-1], ring[0], ring[1])
        _fit_run(q, t, -t, tol, out)
        return
    stops = [*(corners - start), n]
    for a, b in zip(stops[:-1], stops[1:], strict=True):
        run = q[a:b + 1]
        third = len(run) > 2
        ta = _end_tangent(run[0], run[1], run[2] if third else None)
        tb = _end_tangent(run[-1], run[-2], run[-3] if third else None)
        _fit_run(run, ta, tb, tol, out)


def fit_cubics(points, ring_offsets, tol, corner_angle=35.0):
    """Fit closed polylines with closed chains of cubic Bézier segments within ``tol``.

    Parameters
    ----------
    points : array_like, shape (N, 2)
        The vertices of every ring, one ring after another, canvas units.
    ring_offsets : array_like of int, shape (R + 1,)
        Ring ``r`` is ``points[ring_offsets[r]:ring_offsets[r + 1]]``.
    tol : float
        Largest distance between the cubics and the polyline (as :func:`fit_error`
        measures it), canvas units.
    corner_angle : float, default 35.0
        Turns sharper than this at a vertex, degrees, make it a corner.

    Returns
    -------
    ctrl : ndarray, shape (S, 4, 2)
        The segments of every ring in turn; each ring's chain closes exactly.
    ring_starts : ndarray of int64, shape (R + 1,)
        Ring ``r`` has the segments ``ring_starts[r]:ring_starts[r + 1]``.
    """
    if isinstance(tol, bool) or not isinstance(tol, (int, float, np.floating, np.integer)):
        raise InputError(f"tol: expected a real number, got {type(tol).__name__} {tol!r}")
    if not (math.isfinite(tol) and tol > 0):
        raise InputError(f"tol: expected a finite number > 0 (canvas units), got {float(tol)!r}")
    if not 0 < corner_angle <= 180:
        raise InputError(f"corner_angle: expected degrees in (0, 180], got {corner_angle!r}")
    points = _as_points(points, "points")
    offsets = np.asarray(ring_offsets)
    if offsets.dtype.kind not in "iu" or offsets.ndim != 1 or len(offsets) < 2:
        raise InputError(f"ring_offsets: expected shape (R + 1,) of whole numbers with R >= 1, "
                         f"got shape {offsets.shape} of dtype {offsets.dtype}")
    if offsets[0] != 0 or offsets[-1] != len(points):
        raise InputError(f"ring_offsets: expected offsets from 0 to the point count "
                         f"{len(points)}, one more than the rings")
    empty = np.flatnonzero(np.diff(offsets) <= 0)
    if len(empty):
        r = int(empty[0])
        raise InputError(f"ring_offsets: ring {r} is empty or reversed (offsets "
                         f"{offsets[r]}, {offsets[r + 1]}): expected at least one point per ring")
    bad = np.flatnonzero(~np.isfinite(points).all(axis=1))
    if len(bad):
        x, y = points[bad[0]]
        raise InputError(f"points: expected finite coordinates, got ({x!r}, {y!r}) in row "
                         f"{bad[0]}")
    corner_cos = math.cos(math.radians(corner_angle))
    out: list[np.ndarray] = []
    starts = [0]
    for r in range(len(offsets) - 1):
        _fit_ring(points[offsets[r]:offsets[r + 1]], float(tol), corner_cos, out)
        starts.append(len(out))
    return np.array(out).reshape(-1, 4, 2), np.array(starts, dtype=np.int64)
