"""Twin of ``fit_cubics``: closed polylines re-fitted as chains of cubics within a tolerance.

One cubic per piece as in Schneider's fit ("An algorithm for automatically fitting
digitized curves", Graphics Gems, 1990): end tangents fixed, the two handle lengths by least
squares at chord-length parameters; then Newton steps of the parameters towards the closest
curve points, each followed by a refit along the normals (tangent distance minimisation,
Wang, Pottmann & Liu 2006). Each run of vertices between corners is cut greedily: from its
start, the longest piece that fits (grown from the previous piece's length, then bisected),
and on from its end, where both pieces take the tangent estimated from the data (a G1 join).
"""

import math

import numpy as np

from lianpu.errors import InputError

__all__ = ["fit_cubics", "fit_error"]

_REFITS = 3  # refits of a piece (each after a Newton step on its parameters) at most
_CORNER_REFITS = 4  # of one with a free handle (at a corner), which converges more slowly
_REPARAM_REACH = 2.0  # from the second refit, a piece missing by more tolerances (and not
#                       halving its miss) is given up
_FIRST_REACH = 16  # vertices the first piece of a run tries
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


def _fit_handles(q, u, ta, tb, free_a=False, free_b=False, previous=None):
    """The handles of the cubic from q[0] to q[-1] by least squares at the parameters ``u``.

    Each handle is a length along its unit tangent (``ta`` leaving q[0], ``tb`` leaving
    q[-1] backwards) or, at a corner (``free_a``, ``free_b``), a free vector. Without
    ``previous``, of the point distances (Schneider); with it, of the distances along the
    previous cubic's normals at ``u`` (tangent distance minimisation, Wang, Pottmann & Liu
    2006). None when singular or a handle is degenerate.
    """
    p0, p3 = q[0], q[-1]
    b = _bernstein3(u)
    cols = []  # (n, 2) each: the curve points' derivatives by each unknown
    zero = np.zeros_like(b[:, 1])
    cols += ([np.column_stack([b[:, 1], zero]), np.column_stack([zero, b[:, 1]])] if free_a
             else [b[:, 1:2] * ta])
    cols += ([np.column_stack([b[:, 2], zero]), np.column_stack([zero, b[:, 2]])] if free_b
             else [b[:, 2:3] * tb])
    rest = q - ((b[:, 0] + b[:, 1])[:, None] * p0 + (b[:, 2] + b[:, 3])[:, None] * p3)
    if previous is not None:
        d = _bezier_d1(previous, u)
        normal = np.column_stack([-d[:, 1], d[:, 0]])
        normal /= np.where((length := np.hypot(*normal.T)) > 0, length, 1.0)[:, None]
        rows = np.column_stack([(col * normal).sum(axis=1) for col in cols])  # (n, k)
        r = (rest * normal).sum(axis=1)
        M, x = rows.T @ rows, rows.T @ r
    else:
        J = np.stack(cols, axis=2)  # (n, 2, k)
        M = np.einsum("ida,idb->ab", J, J)
        x = np.einsum("ida,id->a", J, rest)
    if not np.all(np.abs(np.diag(np.linalg.qr(M)[1])) > 1e-12 * np.abs(np.diag(M)).max()):
        return None
    z = np.linalg.solve(M, x)
    h1 = z[:2] if free_a else z[0] * ta
    second = 2 if free_a else 1
    h2 = z[second:second + 2] if free_b else z[second] * tb
    eps = 1e-6 * math.hypot(*(p3 - p0))
    good_a = math.hypot(*h1) > eps if free_a else z[0] > eps
    good_b = math.hypot(*h2) > eps if free_b else z[second] > eps
    if not (good_a and good_b):
        return None
    return np.array([p0, p0 + h1, p3 + h2, p3])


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


def _fit_piece(q, ta, tb, tol, free_a=False, free_b=False):
    """One cubic through ``q`` (leaving along ``ta`` and, backwards, ``tb``) within ``tol``.

    At a corner (``free_a``, ``free_b``) the handle is free, its tangent only a first guess.

    None when it does not fit: after its last refit, or, from the second on, when it is more
    than ``_REPARAM_REACH`` tolerances off and the last refit did not halve its miss.
    """
    if len(q) == 2:
        return _line(q[0], q[1])
    steps = np.hypot(*np.diff(q, axis=0).T)
    length = float(steps.sum())
    u = np.concatenate([[0.0], np.cumsum(steps)]) / length
    scale = max(1.0, float(np.abs(q).max()))
    if _collinear(q, scale):
        return _line(q[0], q[-1])
    c = _fit_handles(q, u, ta, tb, free_a, free_b)
    if c is None:
        c = _third_handles(q, ta, tb, length)
    refits = _CORNER_REFITS if free_a or free_b else _REFITS
    before = math.inf
    for step in range(refits + 1):
        u = _reparametrise(c, q, u)  # gaps measured from (nearly) the closest points
        err, _ = fit_error(c, q, u)
        if err <= tol:
            return c
        # From the second refit on: given up when far off and not converging fast.
        if step == refits or (step >= 2 and err > max(_REPARAM_REACH * tol, 0.5 * before)):
            return None
        c = _fit_handles(q, u, ta, tb, free_a, free_b, c)
        if c is None:
            return None
        before = err
    return None


def _fit_run(q, ta, tb, tol, out, corners):
    """Greedy: from the start, the longest piece that fits, then on from its end.

    With ``corners``, the run starts and ends at corners, where the handles are free.
    """
    n = len(q)
    a, reach, leaving = 0, _FIRST_REACH, ta

    def attempt(b):
        back = tb if b == n - 1 else -_smooth_tangent(q[b - 1], q[b], q[b + 1])
        return _fit_piece(q[a:b + 1], leaving, back, tol, corners and a == 0,
                          corners and b == n - 1)

    while a + 1 < n:
        fits, misses, best = a + 1, n, _line(q[a], q[a + 1])
        b = min(a + reach, n - 1)
        while b > fits:  # grow by half the reach at a time until a fit fails
            c = attempt(b)
            if c is None:
                misses = b
                break
            fits, best = b, c
            b = min(a + (3 * (b - a) + 1) // 2, n - 1)
        while misses - fits > max(1, (fits - a) // 4):  # bisect to a quarter of the reach
            mid = fits + (misses - fits) // 2
            c = attempt(mid)
            if c is None:
                misses = mid
            else:
                fits, best = mid, c
        out.append(best)
        reach, a = fits - a, fits
        if a + 1 < n:
            leaving = _smooth_tangent(q[a - 1], q[a], q[a + 1])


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
        _fit_run(q, t, -t, tol, out, corners=False)
        return
    stops = [*(corners - start), n]
    for a, b in zip(stops[:-1], stops[1:], strict=True):
        run = q[a:b + 1]
        third = len(run) > 2
        ta = _end_tangent(run[0], run[1], run[2] if third else None)
        tb = _end_tangent(run[-1], run[-2], run[-3] if third else None)
        _fit_run(run, ta, tb, tol, out, corners=True)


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
    points = np.asarray(points, dtype=np.float64)
    if points.ndim != 2 or points.shape[1] != 2 or not len(points):
        raise InputError(f"points: expected shape (N, 2) with N >= 1, got {points.shape}")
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
    out = []
    starts = [0]
    for r in range(len(offsets) - 1):
        _fit_ring(points[offsets[r]:offsets[r + 1]], float(tol), corner_cos, out)
        starts.append(len(out))
    return np.array(out).reshape(-1, 4, 2), np.array(starts, dtype=np.int64)
