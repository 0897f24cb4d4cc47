"""Twin of ``flatten_cubics``: cubic sub-paths to polylines within a tolerance."""

import math

import numpy as np

from lianpu._reference.common import _bernstein

__all__ = ["flatten_cubics"]

_MAX_DEPTH = 40  # flatten_cubics: deepest bisection level of a segment


def _quadratic_roots(a, b, c):
    """Real roots of ``a t^2 + b t + c`` (numerically stable form), possibly none."""
    if a == 0.0:
        return [-c / b] if b != 0.0 else []
    discriminant = b * b - 4.0 * a * c
    if discriminant < 0.0:
        return []
    q = -0.5 * (b + math.copysign(math.sqrt(discriminant), b))
    roots = [q / a]
    if q != 0.0:
        roots.append(c / q)
    return roots


def _cubic_range(b0, b1, b2, b3):
    """Exact ``(min, max)`` over ``t in [0, 1]`` of the cubic Bezier with coefficients b.

    The extremes lie at the endpoints or at roots of the derivative, a quadratic Bezier
    with coefficients ``3 (b1-b0, b2-b1, b3-b2)``.
    """
    q0, q1, q2 = b1 - b0, b2 - b1, b3 - b2
    roots = _quadratic_roots(q0 - 2.0 * q1 + q2, 2.0 * (q1 - q0), q0)
    ts = [0.0, 1.0] + [r for r in roots if 0.0 < r < 1.0]
    values = [
        (1 - t) ** 3 * b0 + 3 * (1 - t) ** 2 * t * b1 + 3 * (1 - t) * t**2 * b2 + t**3 * b3
        for t in ts
    ]
    return min(values), max(values)


def _chord_error_bound(ctrl):
    """Upper bound on the distance from a cubic Bezier to the chord ``P0-P3``.

    In the frame of the chord (unit direction ``u``, normal ``n``), the curve is
    ``P0 + g(t) u + h(t) n`` with the cubic Beziers ``g`` (coefficients ``u.(P_k-P0)``) and
    ``h(t) = 3(1-t)^2 t d1 + 3(1-t) t^2 d2`` (``d_k = n.(P_k-P0)``). The distance of a curve
    point from the chord is ``sqrt(h^2 + overshoot^2)`` with
    ``overshoot = max(0, -g, g-|c|)``, so ``sqrt(max h^2 + max overshoot^2)`` bounds it.

    Parameters
    ----------
    ctrl : ndarray, shape (4, 2)
        Control points, user units.

    Returns
    -------
    float
        The bound, user units.
    """
    offsets = ctrl - ctrl[0]
    chord = offsets[3]
    length = math.hypot(chord[0], chord[1])
    scale = float(np.abs(ctrl).max())  # magnitude of the coordinates
    if length <= 1e-12 * scale:
        # No usable chord direction: the convex hull lies within max |P_k - P0| of P0.
        return float(np.hypot(offsets[:, 0], offsets[:, 1]).max())
    u = chord / length
    n = np.array([-u[1], u[0]])
    d = offsets @ n
    g = offsets @ u
    h_min, h_max = _cubic_range(0.0, d[1], d[2], 0.0)
    g_min, g_max = _cubic_range(*g)
    height = max(-h_min, h_max)
    overshoot = max(0.0, -g_min, g_max - length)
    return math.hypot(height, overshoot)


def _split_half(ctrl):
    """De Casteljau split of a cubic at ``t = 1/2`` into its two halves."""
    p01, p12, p23 = (ctrl[:-1] + ctrl[1:]) / 2.0
    p012, p123 = (p01 + p12) / 2.0, (p12 + p23) / 2.0
    mid = (p012 + p123) / 2.0
    return np.array([ctrl[0], p01, p012, mid]), np.array([mid, p123, p23, ctrl[3]])


def _piece_ends(ctrl, tol, segment):
    """Increasing parameters ``t`` of the ends of the pieces of one segment.

    Adaptive bisection: a piece is accepted when :func:`_chord_error_bound` is at most
    ``tol``, else split in half. The last value is always 1.0.
    """
    ends = []
    stack = [(ctrl, 0.0, 1.0, 0)]  # (piece, t_start, t_end, depth); left half on top
    while stack:
        piece, t0, t1, depth = stack.pop()
        if _chord_error_bound(piece) <= tol:
            ends.append(t1)
            continue
        if depth == _MAX_DEPTH:
            raise ValueError(
                f"ctrl[{segment}] cannot be flattened to tol={tol!r}: bisection depth "
                f"exceeded {_MAX_DEPTH} (tol too small for the coordinates' precision?)"
            )
        left, right = _split_half(piece)
        mid = 0.5 * (t0 + t1)
        stack.append((right, mid, t1, depth + 1))
        stack.append((left, t0, mid, depth + 1))
    return ends


def _subpaths(ctrl):
    """Split segments into sub-paths: ``[(first, last, closed), ...]`` (inclusive)."""
    subpaths = []
    first = 0
    for s in range(1, len(ctrl) + 1):
        if s == len(ctrl) or not np.array_equal(ctrl[s, 0], ctrl[s - 1, 3]):
            closed = bool(np.array_equal(ctrl[s - 1, 3], ctrl[first, 0]))
            subpaths.append((first, s - 1, closed))
            first = s
    return subpaths


def flatten_cubics(ctrl, tol):
    """Flatten cubic Bezier segments into polylines within a tolerance.

    Each segment is bisected adaptively (De Casteljau) until every piece lies within
    ``tol`` of its chord, with a rigorous bound (see :func:`_chord_error_bound`). The
    vertices are the piece ends, evaluated on the original segment, so every vertex is
    ``B_s(t)`` of its segment.

    Segment ``s+1`` continues segment ``s`` iff ``ctrl[s+1, 0] == ctrl[s, 3]`` exactly; the
    shared point is then emitted once, as ``(s+1, t=0)``. A sub-path (a maximal run of
    continuing segments) is closed iff its last ``P3`` equals its first ``P0`` exactly;
    its closing point is then not emitted again (the closing edge is implicit, as SVG
    ``Z``). An open sub-path ends with its last segment's ``t = 1`` point. A single
    segment with ``P3 == P0`` (e.g. four coincident control points) is thus a closed
    sub-path.

    Parameters
    ----------
    ctrl : array_like, shape (S, 4, 2)
        Control points ``P0..P3`` of ``S`` segments, user units.
    tol : float
        Largest allowed distance from any curve point to the polyline, user units, > 0.

    Returns
    -------
    points : ndarray, shape (P, 2), float64
        Polyline vertices, user units, sub-path after sub-path.
    segment : ndarray, shape (P,), int64
        Index of the segment each vertex lies on.
    t : ndarray, shape (P,), float64
        Curve parameter of each vertex on its segment, in ``[0, 1]``.

    Raises
    ------
    ValueError
        If ``ctrl`` is not a finite ``(S, 4, 2)`` array, ``tol`` is not a finite positive
        number, or a segment needs more than 40 bisection levels.
    """
    ctrl = np.asarray(ctrl, dtype=np.float64)
    if ctrl.ndim != 3 or ctrl.shape[1:] != (4, 2):
        raise ValueError(f"ctrl must have shape (S, 4, 2), got {ctrl.shape}")
    if len(ctrl) == 0:
        raise ValueError("ctrl must hold at least one segment, got none")
    if not np.all(np.isfinite(ctrl)):
        raise ValueError("ctrl must be finite")
    tol = float(tol)
    if not (math.isfinite(tol) and tol > 0.0):
        raise ValueError(f"tol must be a finite number > 0, got {tol!r}")

    # Bisection works on the curves scaled by an exact (even) power of two that brings the
    # largest coordinate below 2^32, as the core does: squares of coordinates near 1e300
    # overflow. The vertices are evaluated on the original curves below.
    exponent = max(0, math.frexp(float(np.abs(ctrl).max()))[1] - 32)
    exponent += exponent % 2
    work, work_tol = np.ldexp(ctrl, -exponent), math.ldexp(tol, -exponent)
    segments, params = [], []
    for first, last, closed in _subpaths(ctrl):
        for s in range(first, last + 1):
            ends = _piece_ends(work[s], work_tol, s)
            ts = [0.0] + ends[:-1]  # t = 1 is the next segment's t = 0 ...
            if s == last and not closed:
                ts.append(1.0)  # ... except at the end of an open sub-path
            segments += [s] * len(ts)
            params += ts
    segment = np.array(segments, dtype=np.int64)
    t = np.array(params, dtype=np.float64)
    # B_s(t) = sum_k B_k^3(t) P_k, evaluated on the original segments.
    points = np.einsum("pk,pkd->pd", _bernstein(3, t), ctrl[segment]).reshape(-1, 2)
    return points, segment, t
