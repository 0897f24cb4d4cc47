"""Readable NumPy twin of the compiled kernels in ``lianpu._core``.

This module is the *executable specification* of ``docs/core-api.md``. Every public name
here has the same signature, shapes, dtypes and semantics as its C++ counterpart, and one
test suite (``tests/test_kernels.py``, plus the property tests in
``tests/test_properties.py``) runs against both, checking the C++ against this code.

It is written to be read: each kernel is the formula of the spec, vectorised over points
but with no attempt at the compiled core's speed. Where the core may approximate, this
module is exact (:meth:`Lattice.inverse_map` solves every pixel by Newton and ignores
``tol``). Input validation is basic; the compiled core does the thorough checking.

Coordinates are face-canvas user units (SVG, y down). Points are ``(N, 2)`` float64 rows
``(x, y)``; batches add a leading axis.
"""

import math

import numpy as np

from lianpu._core import InverseStatus as _InverseStatus

__all__ = [
    "FOLD",
    "INSIDE",
    "NONE",
    "OUTSIDE",
    "OVERLAP",
    "BoundPoints",
    "Lattice",
    "accumulate",
    "flatten_cubics",
]

#: :meth:`Lattice.invert` status: pre-image in the box with positive Jacobian determinant.
INSIDE = int(_InverseStatus.INSIDE)
#: Target outside the box and no pre-image inside: the source is the target itself.
OUTSIDE = int(_InverseStatus.OUTSIDE)
#: Target outside the box but also a pre-image inside: the source is the inside pre-image.
OVERLAP = int(_InverseStatus.OVERLAP)
#: Pre-image in the box with Jacobian determinant <= 0 (the lattice folds there).
FOLD = int(_InverseStatus.FOLD)
#: Target inside the box without any pre-image: the source is NaN.
NONE = int(_InverseStatus.NONE)

_MAX_DEGREE = 12
_MAX_DEPTH = 40  # flatten_cubics: deepest bisection level of a segment
_NEWTON_ITERATIONS = 50
_MAX_HALVINGS = 30  # backtracking steps per Newton iteration
_RESIDUAL_TOL = 1e-10  # Newton converged when |residual| <= this * max(W, H)
_BOX_SLACK = 1e-9  # a pre-image this close (* max(W, H)) to the box counts as inside
_MAP_NONE = -16.0  # inverse_map value of pixels without a pre-image


# --------------------------------------------------------------------------- helpers


def _as_points(points, name):
    """Return ``points`` as an ``(N, 2)`` float64 array or raise ``ValueError``."""
    array = np.asarray(points, dtype=np.float64)
    if array.ndim != 2 or array.shape[1] != 2:
        raise ValueError(f"{name} must have shape (N, 2), got {array.shape}")
    if len(array) == 0:
        raise ValueError(f"{name} must hold at least one point, got none")
    return array


def _bernstein(n, s):
    """Bernstein basis ``B_i^n(s) = C(n, i) s^i (1-s)^(n-i)``, shape ``(len(s), n+1)``.

    Valid for any real ``s`` (the polynomial extends beyond ``[0, 1]``).
    """
    s = np.asarray(s, dtype=np.float64)[:, None]
    i = np.arange(n + 1)
    binomial = np.array([math.comb(n, k) for k in range(n + 1)], dtype=np.float64)
    return binomial * s**i * (1.0 - s) ** (n - i)


def _bernstein_derivative(n, s):
    """``d/ds B_i^n(s) = n (B_{i-1}^{n-1}(s) - B_i^{n-1}(s))``, shape ``(len(s), n+1)``."""
    lower = _bernstein(n - 1, s)
    zero = np.zeros((lower.shape[0], 1))
    return n * (np.hstack([zero, lower]) - np.hstack([lower, zero]))


# ------------------------------------------------------------------------ flattening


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


# --------------------------------------------------------------------------- lattice


class Lattice:
    """A rational tensor-product Bernstein FFD lattice (Sederberg & Parry 1986).

    For a point inside the box, ``s = (x-x0)/W``, ``t = (y-y0)/H`` and the deformed point
    is ``x' = x + sum_ij R_ij(s, t) dP_ij`` with
    ``R_ij = w_ij B_i^l(s) B_j^m(t) / sum_kl w_kl B_k^l(s) B_l^m(t)``. Points outside the
    box do not move; the boundary counts as inside.

    Parameters
    ----------
    box : sequence of 4 floats
        ``(x0, y0, x1, y1)``, user units, with ``x1 > x0`` and ``y1 > y0``.
    degree : sequence of 2 ints
        ``(l, m)``, the degrees along x and y, each in 1..12.
    weights : array_like, shape (l+1, m+1), optional
        Positive control-point weights ``w_ij`` (dimensionless); default all ones.

    Raises
    ------
    ValueError
        If an argument is out of range or has the wrong shape.
    """

    def __init__(self, box, degree, weights=None):
        box = tuple(float(v) for v in np.asarray(box, dtype=np.float64).ravel())
        if len(box) != 4 or not all(math.isfinite(v) for v in box):
            raise ValueError(f"box must be 4 finite numbers (x0, y0, x1, y1), got {box}")
        x0, y0, x1, y1 = box
        if not (x1 - x0 > 0.0 and y1 - y0 > 0.0):
            raise ValueError(f"box must have x1 > x0 and y1 > y0, got {box}")
        values = np.asarray(degree, dtype=np.float64).ravel()
        if len(values) != 2 or not all(d == int(d) and 1 <= d <= _MAX_DEGREE for d in values):
            raise ValueError(f"degree must be 2 whole numbers in 1..{_MAX_DEGREE}, got {degree}")
        degree = (int(values[0]), int(values[1]))
        shape = (degree[0] + 1, degree[1] + 1)
        if weights is None:
            weights = np.ones(shape)
        weights = np.array(weights, dtype=np.float64)
        if weights.shape != shape:
            raise ValueError(f"weights must have shape {shape}, got {weights.shape}")
        if not np.all(np.isfinite(weights) & (weights > 0.0)):
            raise ValueError("weights must be finite and > 0")
        weights.setflags(write=False)
        self._box = box
        self._size = (x1 - x0, y1 - y0)
        self._degree = degree
        self._weights = weights

    # ---------------------------------------------------------------- attributes

    @property
    def box(self):
        """Tuple of float: ``(x0, y0, x1, y1)``, user units."""
        return self._box

    @property
    def degree(self):
        """Tuple of int: ``(l, m)``, the degrees along x and y."""
        return self._degree

    @property
    def shape(self):
        """Tuple of int: ``(l+1, m+1)``, the control-point grid shape."""
        return (self._degree[0] + 1, self._degree[1] + 1)

    @property
    def weights(self):
        """ndarray, shape (l+1, m+1): the control-point weights ``w_ij``."""
        return self._weights.copy()

    @property
    def rest_points(self):
        """ndarray, shape (l+1, m+1, 2): ``P_ij = (x0 + W*i/l, y0 + H*j/m)``, user units."""
        (x0, y0, _, _), (w, h), (l, m) = self._box, self._size, self._degree
        i, j = np.meshgrid(np.arange(l + 1), np.arange(m + 1), indexing="ij")
        return np.stack([x0 + w * i / l, y0 + h * j / m], axis=-1)

    # ------------------------------------------------------------------- private

    def _inside(self, points):
        """Boolean mask of the points in the closed box."""
        x0, y0, x1, y1 = self._box
        x, y = points[:, 0], points[:, 1]
        return (x0 <= x) & (x <= x1) & (y0 <= y) & (y <= y1)

    def _params(self, points):
        """Lattice parameters ``(s, t)`` of points (any points, not only inside)."""
        (x0, y0, _, _), (w, h) = self._box, self._size
        return (points[:, 0] - x0) / w, (points[:, 1] - y0) / h

    def _displacements(self, dP, batched_ok=True):
        """Validate dP: a float64 ``(l+1, m+1, 2)`` or ``(F, l+1, m+1, 2)`` array."""
        dP = np.asarray(dP, dtype=np.float64)
        single = self.shape + (2,)
        if dP.shape[-3:] != single or dP.ndim not in ((3, 4) if batched_ok else (3,)):
            expected = f"{single} or (F, *{single})" if batched_ok else f"{single}"
            raise ValueError(f"dP must have shape {expected}, got {dP.shape}")
        return dP

    def _displacement(self, s, t, dP):
        """Displacement ``D = sum_ij R_ij(s, t) dP_ij`` at any ``(s, t)``, ``(n, 2)``.

        Written ``D = N / Wt`` with ``N = sum w_ij B_i B_j dP_ij`` and
        ``Wt = sum w_ij B_i B_j``. Evaluated at any ``(s, t)``, also outside ``[0, 1]^2``:
        that is the extension of the map beyond the box used by :meth:`invert`.
        """
        (l, m), w = self._degree, self._weights
        bs, bt = _bernstein(l, s), _bernstein(m, t)
        numerator = np.einsum("ni,nj,ijd->nd", bs, bt, w[:, :, None] * dP)
        denominator = np.einsum("ni,nj,ij->n", bs, bt, w)
        return numerator / denominator[:, None]

    def _displacement_derivatives(self, s, t, dP):
        """``(D_s, D_t)``, the derivatives of :meth:`_displacement`, each ``(n, 2)``.

        Quotient rule on ``D = N / Wt``: ``D_s = (N_s Wt - N Wt_s) / Wt^2``, likewise for
        ``t``, with ``d/ds B_i^l = l (B_{i-1}^{l-1} - B_i^{l-1})``. User units per unit of
        ``s`` (resp. ``t``).
        """
        (l, m), w = self._degree, self._weights
        bs, bt = _bernstein(l, s), _bernstein(m, t)
        dbs, dbt = _bernstein_derivative(l, s), _bernstein_derivative(m, t)
        wdp = w[:, :, None] * dP

        def contract(a, b, values):  # sum_ij a_i b_j values_ij, per point
            return np.einsum("ni,nj,ij...->n...", a, b, values)

        wt = contract(bs, bt, w)[:, None]
        wt_s = contract(dbs, bt, w)[:, None]
        wt_t = contract(bs, dbt, w)[:, None]
        num = contract(bs, bt, wdp)
        num_s = contract(dbs, bt, wdp)
        num_t = contract(bs, dbt, wdp)
        d_s = (num_s * wt - num * wt_s) / wt**2
        d_t = (num_t * wt - num * wt_t) / wt**2
        return d_s, d_t

    def _jacobian(self, points, dP):
        """Entries ``(a, b, c, d)`` of ``d x'/d x = [[a, b], [c, d]]`` (extended map)."""
        s, t = self._params(points)
        d_s, d_t = self._displacement_derivatives(s, t, dP)
        w, h = self._size
        return 1.0 + d_s[:, 0] / w, d_t[:, 0] / h, d_s[:, 1] / w, 1.0 + d_t[:, 1] / h

    def _residual(self, x, y, dP):
        """``F(x) - y`` for the extended map ``F(x) = x + D(x)``, as ``(x - y) + D(x)``."""
        s, t = self._params(x)
        return (x - y) + self._displacement(s, t, dP)

    def _newton(self, x, y, dP):
        """Damped Newton for ``F(x) = y``; returns ``(x, converged)``.

        Each step ``J^-1 r`` is halved while the residual norm does not decrease; a point
        whose residual cannot be decreased stops. A point that has converged (residual at
        most ``1e-10 * max(W, H)``) keeps taking full steps while they decrease the
        residual, to polish it to rounding level. At most 50 iterations.
        """
        tol = _RESIDUAL_TOL * max(self._size)
        x = x.copy()
        r = self._residual(x, y, dP)
        res = np.hypot(r[:, 0], r[:, 1])
        active = np.isfinite(res) & (res > 0.0)
        for _ in range(_NEWTON_ITERATIONS):
            idx = np.flatnonzero(active)
            if idx.size == 0:
                break
            a, b, c, d = self._jacobian(x[idx], dP)
            det = a * d - b * c
            ra, rb = r[idx, 0], r[idx, 1]
            step = np.column_stack([d * ra - b * rb, a * rb - c * ra]) / det[:, None]
            lam = np.ones(idx.size)
            improved = np.zeros(idx.size, dtype=bool)
            searching = np.ones(idx.size, dtype=bool)
            for _ in range(_MAX_HALVINGS):
                k = np.flatnonzero(searching)
                if k.size == 0:
                    break
                trial = x[idx[k]] - lam[k, None] * step[k]
                trial_r = self._residual(trial, y[idx[k]], dP)
                trial_res = np.hypot(trial_r[:, 0], trial_r[:, 1])
                better = trial_res < res[idx[k]]  # False for NaN
                polished = ~better & (res[idx[k]] <= tol)  # converged: no shorter steps
                x[idx[k[better]]] = trial[better]
                r[idx[k[better]]] = trial_r[better]
                res[idx[k[better]]] = trial_res[better]
                improved[k[better]] = True
                searching[k[better | polished]] = False
                lam[k] *= 0.5
            active[idx] = improved & (res[idx] > 0.0)
        return x, res <= tol

    def _near_box(self, points):
        """Mask of points within the box expanded by ``1e-9 * max(W, H)``."""
        x0, y0, x1, y1 = self._box
        e = _BOX_SLACK * max(self._size)
        x, y = points[:, 0], points[:, 1]
        return (x0 - e <= x) & (x <= x1 + e) & (y0 - e <= y) & (y <= y1 + e)

    def _grid_seeds(self, targets, dP):
        """For each target, the (2l+3) x (2m+3) box sample whose image is closest."""
        (x0, y0, x1, y1), (l, m) = self._box, self._degree
        gx, gy = np.meshgrid(
            np.linspace(x0, x1, 2 * l + 3), np.linspace(y0, y1, 2 * m + 3), indexing="ij"
        )
        samples = np.column_stack([gx.ravel(), gy.ravel()])
        images = self.deform(samples, dP)
        best = np.full(len(targets), np.inf)
        seeds = np.empty_like(targets)
        for sample, image in zip(samples, images, strict=True):  # over samples, not points
            distance = np.hypot(*(targets - image).T)
            closer = distance < best
            best[closer] = distance[closer]
            seeds[closer] = sample
        return seeds

    # -------------------------------------------------------------------- public

    def weights_matrix(self, points):
        """Rational basis functions at points, as a matrix.

        Parameters
        ----------
        points : array_like, shape (N, 2)
            Points, user units.

        Returns
        -------
        ndarray, shape (N, K), float64
            ``R[n, k] = R_ij(s_n, t_n)`` with ``k = i*(m+1) + j``; rows of inside points sum
            to 1, rows of outside points are zero.
        """
        points = _as_points(points, "points")
        inside = self._inside(points)
        s, t = self._params(points[inside])
        (l, m), w = self._degree, self._weights
        numerator = w * _bernstein(l, s)[:, :, None] * _bernstein(m, t)[:, None, :]
        matrix = np.zeros((len(points), (l + 1) * (m + 1)))
        rows = numerator / numerator.sum(axis=(1, 2), keepdims=True)
        matrix[inside] = rows.reshape(len(rows), (l + 1) * (m + 1))
        return matrix

    def deform(self, points, dP):
        """Deform points by control-point displacements.

        Parameters
        ----------
        points : array_like, shape (N, 2)
            Points, user units.
        dP : array_like, shape (l+1, m+1, 2) or (F, l+1, m+1, 2)
            Absolute control-point displacements, user units, for one or ``F`` frames.

        Returns
        -------
        ndarray, shape (N, 2) or (F, N, 2), float64
            ``x + sum_ij R_ij dP_ij`` inside the box; outside points are copied bitwise.
        """
        points = _as_points(points, "points")
        return _displace(points, self._inside(points), self.weights_matrix(points),
                         self._displacements(dP))

    def jacobian_det(self, points, dP):
        """Determinant of the deformation's Jacobian ``d x' / d x`` at points.

        Analytic: the derivative of the rational form by the quotient rule, with the chain
        rule factors ``1/W`` and ``1/H``.

        Parameters
        ----------
        points : array_like, shape (N, 2)
            Points, user units.
        dP : array_like, shape (l+1, m+1, 2)
            Control-point displacements, user units.

        Returns
        -------
        ndarray, shape (N,), float64
            ``det(d x'/d x)`` (dimensionless); exactly 1.0 outside the box.
        """
        points = _as_points(points, "points")
        dP = self._displacements(dP, batched_ok=False)
        inside = self._inside(points)
        det = np.ones(len(points))
        a, b, c, d = self._jacobian(points[inside], dP)
        det[inside] = a * d - b * c
        return det

    def invert(self, targets, dP):
        """Pre-images of target points under the deformation.

        Damped Newton on the map ``x + D(x)``, with ``D`` the rational form extended beyond
        the box, from the seed ``y - d(y)`` (``d`` the displacement at the target); points
        not converged to a pre-image in the box are re-seeded from the best of a
        ``(2l+3) x (2m+3)`` grid of box samples (closest image) and solved again.
        Converged means ``|x + D(x) - y| <= 1e-10 * max(W, H)``; a pre-image within
        ``1e-9 * max(W, H)`` of the box counts as inside and is clamped onto it.

        Parameters
        ----------
        targets : array_like, shape (N, 2)
            Deformed points, user units, finite.
        dP : array_like, shape (l+1, m+1, 2)
            Control-point displacements, user units.

        Returns
        -------
        sources : ndarray, shape (N, 2), float64
            Source points, user units (see ``status``).
        status : ndarray, shape (N,), int8
            Per target, first match wins:

            - ``FOLD`` (3): a pre-image inside with det <= 0 (source = the pre-image);
            - ``INSIDE`` (0): a pre-image inside (det > 0), target inside the box;
            - ``OVERLAP`` (2): a pre-image inside (det > 0), target outside the box
              (source = the inside pre-image);
            - ``NONE`` (4): no pre-image, target inside the box (source = NaN);
            - ``OUTSIDE`` (1): no pre-image inside, target outside (source = target).
        """
        targets = _as_points(targets, "targets")
        if not np.all(np.isfinite(targets)):
            raise ValueError("targets must be finite")
        dP = self._displacements(dP, batched_ok=False)
        with np.errstate(all="ignore"):  # the extended map may overflow far away
            seeds = targets - (self.deform(targets, dP) - targets)
            x, found = self._newton(seeds, targets, dP)
            found &= self._near_box(x)
            retry = np.flatnonzero(~found)
            if retry.size:
                x_retry, ok = self._newton(self._grid_seeds(targets[retry], dP),
                                           targets[retry], dP)
                x[retry] = x_retry
                found[retry] = ok & self._near_box(x_retry)
        x0, y0, x1, y1 = self._box
        x = np.column_stack([np.clip(x[:, 0], x0, x1), np.clip(x[:, 1], y0, y1)])
        det = np.ones(len(x))
        if found.any():
            det[found] = self.jacobian_det(x[found], dP)
        target_inside = self._inside(targets)
        status = np.select(
            [found & ~(det > 0.0), found & target_inside, found, target_inside],
            [FOLD, INSIDE, OVERLAP, NONE],
            OUTSIDE,
        ).astype(np.int8)
        sources = np.where(found[:, None], x, np.where(target_inside[:, None], np.nan, targets))
        return sources, status

    def inverse_map(self, shape, dP, rect=None, tol=0.01):
        """Per-pixel source coordinates of the inverse deformation, for ``cv2.remap``.

        Pixel ``(r, c)`` has its centre at the canvas point
        ``(rx0 + (c+0.5)*sx, ry0 + (r+0.5)*sy)`` with ``sx = (rx1-rx0)/W`` and
        ``sy = (ry1-ry0)/H``; its map value is the source canvas point of :meth:`invert`
        in the same pixel convention, ``(xs - rx0)/sx - 0.5``.

        Parameters
        ----------
        shape : (int, int)
            Image shape ``(H, W)``, pixels.
        dP : array_like, shape (l+1, m+1, 2)
            Control-point displacements, user units.
        rect : sequence of 4 floats, optional
            ``(rx0, ry0, rx1, ry1)``, the canvas region the image covers, user units;
            default ``(0, 0, W, H)``.
        tol : float, optional
            Accuracy the compiled core may trade for speed, pixels. Ignored here: every
            pixel is inverted exactly.

        Returns
        -------
        map_x, map_y : ndarray, shape (H, W), float32
            Source pixel coordinates; -16 where the pixel has no pre-image (``NONE``).
        """
        del tol  # the reference is exact
        rows, cols = (int(n) for n in shape)
        if rows <= 0 or cols <= 0:
            raise ValueError(f"shape must be 2 positive integers (H, W), got {shape}")
        rx0, ry0, rx1, ry1 = (0.0, 0.0, float(cols), float(rows)) if rect is None else (
            float(v) for v in rect)
        sx, sy = (rx1 - rx0) / cols, (ry1 - ry0) / rows
        if not (sx > 0.0 and sy > 0.0):
            raise ValueError(f"rect must have rx1 > rx0 and ry1 > ry0, got {rect}")
        cx = rx0 + (np.arange(cols) + 0.5) * sx
        cy = ry0 + (np.arange(rows) + 0.5) * sy
        gx, gy = np.meshgrid(cx, cy)  # (H, W)
        sources, status = self.invert(np.column_stack([gx.ravel(), gy.ravel()]), dP)
        map_x = (sources[:, 0] - rx0) / sx - 0.5
        map_y = (sources[:, 1] - ry0) / sy - 0.5
        map_x[status == NONE] = _MAP_NONE
        map_y[status == NONE] = _MAP_NONE
        return (map_x.reshape(rows, cols).astype(np.float32),
                map_y.reshape(rows, cols).astype(np.float32))

    def bind(self, points):
        """Bind points to this lattice: precompute their weight matrix.

        Parameters
        ----------
        points : array_like, shape (N, 2)
            Points, user units.

        Returns
        -------
        BoundPoints
        """
        return BoundPoints(self, points)

    def __repr__(self):
        return f"Lattice(box={self._box}, degree={self._degree})"


def _displace(points, inside, matrix, dP):
    """``points + matrix @ dP`` for inside rows; outside rows copied bitwise.

    ``dP`` is ``(l+1, m+1, 2)`` or ``(F, l+1, m+1, 2)``, flattened here to ``(K, 2)`` or
    ``(F, K, 2)`` (``k = i*(m+1) + j``); the result is ``(N, 2)`` or ``(F, N, 2)``.
    """
    dP = dP.reshape(dP.shape[:-3] + (-1, 2))
    out = np.broadcast_to(points, dP.shape[:-2] + points.shape).copy()
    out[..., inside, :] += matrix[inside] @ dP
    return out


class BoundPoints:
    """Points bound to a lattice, with their dense weight matrix ``R (N, K)``.

    Since the deformation is linear in ``dP``, :meth:`apply` is ``points + R @ dP``.

    Parameters
    ----------
    lattice : Lattice
        The lattice.
    points : array_like, shape (N, 2)
        Points, user units.
    """

    def __init__(self, lattice, points):
        points = _as_points(points, "points").copy()
        points.setflags(write=False)
        self._lattice = lattice
        self._points = points
        self._inside = lattice._inside(points)
        self._matrix = lattice.weights_matrix(points)

    @property
    def points(self):
        """ndarray, shape (N, 2): the bound (undeformed) points, user units."""
        return self._points.copy()

    @property
    def lattice(self):
        """Lattice: the lattice the points are bound to."""
        return self._lattice

    def apply(self, dP):
        """Deform the bound points; same shapes and results as :meth:`Lattice.deform`.

        Parameters
        ----------
        dP : array_like, shape (l+1, m+1, 2) or (F, l+1, m+1, 2)
            Control-point displacements, user units.

        Returns
        -------
        ndarray, shape (N, 2) or (F, N, 2), float64
        """
        return _displace(self._points, self._inside, self._matrix,
                         self._lattice._displacements(dP))


# ----------------------------------------------------------------------- expressions


def accumulate(D, alpha, box_size, gain=1.0):
    """Control-point displacements of an expression from action-unit intensities.

    ``dP = gain * sum_a alpha_a * D_a * (W, H)``.

    Parameters
    ----------
    D : array_like, shape (A, l+1, m+1, 2)
        Per action unit, displacements relative to the box size (dimensionless).
    alpha : array_like, shape (A,) or (F, A)
        Intensities, 0..1, for one or ``F`` frames.
    box_size : (float, float)
        ``(W, H)`` of the lattice box, user units.
    gain : float, optional
        Global intensity (the paper's 0-100 % slider as 0..1).

    Returns
    -------
    ndarray, shape (l+1, m+1, 2) or (F, l+1, m+1, 2), float64
        Absolute displacements, user units.
    """
    D = np.asarray(D, dtype=np.float64)
    alpha = np.asarray(alpha, dtype=np.float64)
    size = np.asarray(box_size, dtype=np.float64)
    if D.ndim != 4 or D.shape[-1] != 2:
        raise ValueError(f"D must have shape (A, l+1, m+1, 2), got {D.shape}")
    if alpha.ndim not in (1, 2) or alpha.shape[-1] != D.shape[0]:
        raise ValueError(f"alpha must have shape ({D.shape[0]},) or (F, {D.shape[0]}), "
                         f"got {alpha.shape}")
    if size.shape != (2,):
        raise ValueError(f"box_size must be (W, H), got shape {size.shape}")
    return float(gain) * np.tensordot(alpha, D, axes=([-1], [0])) * size
