"""Vector shortcuts, measured against the exactly deformed curves.

lianpu's own vector path (:class:`lianpu.MakeupRig`) flattens every cubic sub-path with a
deformation-aware refinement, so that its polyline stays within ``tol`` of the deformed
curve under every expression. Two cheaper vector methods a reviewer asks about, as methods
of the comparison sweep (:func:`lianpu.compare`):

- ``vector_points@TOL`` (``vector_points`` alone: ``TOL`` = :data:`DEFAULT_POINTS_TOL`): the
  paper's way. Flatten each sub-path once, within ``TOL`` canvas units of the *neutral*
  curve (:func:`lianpu._kernels.flatten_cubics`), and deform those points only. One method
  name per tolerance, so that a sweep over tolerances is a list of methods and every other
  column keeps its meaning.
- ``vector_controls``: deform the four Bézier control points of every segment and draw the
  cubics through the moved points. Exact for an affine map, not for FFD.

**The exact curve.** A ring (closed sub-path of cubics ``B_k``) bound to lattice ``F``
(:func:`lianpu.rig.bind.bound_instance`; the identity for a ring no lattice moves) deforms
exactly to ``t -> F(B_k(t))``: the lattice applied to points of the original cubic. Points
outside the lattice box do not move, so where a ring crosses a box whose boundary control
points move (in the bank: three face rings per makeup on the ``field`` lattice) the curve
jumps, and the exact ring is closed across the jump by the straight segment every sampling
of it converges to. :func:`exact_polyline` halves the parameter intervals of each segment
(from four) until the gap of every interval's parameter midpoint from its chord is at most
the tolerance, and returns the polyline with those midpoints included. The gap is
``h^2 |C''| / 8 + O(h^3)`` for an interval ``h`` of a smooth curve ``C``: it quarters at
every halving (tested), and the polyline returned, one halving finer, lies about four times
closer to the curve than the gap accepted (where the curve jumps or has a kink, the gap of
the one interval holding it halves instead). The sweep asks for :data:`REFERENCE_TOL_PX`
(0.001 px), far below the tolerances compared (0.05 px and up at 512 px).

**Deviation.** Per ring, the symmetric Hausdorff-style distance between the exact polyline
and the method's output (:mod:`lianpu.comparison.deviation`; the output of
``vector_controls`` sampled like the exact curve), in px at the sweep's resolution: the
largest over the rings, and the mean over all the query points, both directions pooled.
In the bank the largest deviation of both shortcuts sits on the face rings that cross the
``field`` box: neither a neutral flattening nor the control points know of the jump, while
:class:`~lianpu.MakeupRig`'s refinement sees it and keeps its own rings within ``tol``.

**A bound for vector_points** (:meth:`VectorMakeup.points_bound`). An edge ``[a, b]`` of the
neutral polyline lies within ``TOL`` of its arc, both ways (the flattening's guarantee one
way; the other because the arc, projected on the chord, covers it). With ``L`` a bound of
the Jacobian's norm of ``F`` over the box and ``M`` one of its second derivative along a
unit direction, ``F`` moves a point ``TOL`` from the arc at most ``L TOL`` from the deformed
arc, and the deformed chord lies within ``M |b - a|^2 / 8`` of the image of the chord, so
each ring deviates by at most ``L TOL + M max |b - a|^2 / 8``. For the polynomial lattice
(unit weights) of degrees ``(l, m)`` over ``W x H`` with displacements ``dP``, by the convex
hull property of the Bernstein derivatives::

    L <= 1 + sqrt((l max|D_s dP| / W)^2 + (m max|D_t dP| / H)^2)
    M <= largest eigenvalue of [[A / W^2, B / (W H)], [B / (W H), C / H^2]]

with ``A = l(l-1) max|D_ss dP|``, ``B = l m max|D_st dP|``, ``C = m(m-1) max|D_tt dP|``
(forward differences of the control-point grid). The bound holds for rings inside their box
and is NaN for those that cross it.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable

import numpy as np

from lianpu._kernels import Lattice, Rig, flatten_cubics
from lianpu.au.expression import Expression
from lianpu.bank.drawing import Drawing
from lianpu.bank.makeup import drawing_of
from lianpu.bank.schema import CANVAS
from lianpu.comparison.deviation import deviation
from lianpu.errors import InputError
from lianpu.rig.bind import bound_instance
from lianpu.rig.express import MakeupRig

__all__ = [
    "DEFAULT_POINTS_TOL",
    "QUERY_SPACING_PX",
    "REFERENCE_TOL_PX",
    "VECTOR_CONTROLS",
    "VECTOR_METHODS",
    "VECTOR_POINTS",
    "VectorMakeup",
    "exact_polyline",
    "ffd_derivative_bounds",
    "is_vector_method",
    "parse_vector_method",
    "sample_polyline",
]

VECTOR_POINTS = "vector_points"
VECTOR_CONTROLS = "vector_controls"
#: Flattening tolerance of ``vector_points`` without ``@TOL``, canvas units (the rig's).
DEFAULT_POINTS_TOL = 0.1
#: The vector methods of a default sweep: three tolerances (0.5, 0.15 and 0.05 px at 512 px
#: wide) and the control-point shortcut.
VECTOR_METHODS = ("vector_points@1", "vector_points@0.3", "vector_points@0.1", VECTOR_CONTROLS)
#: Gap of the exact curve's sampling, px at the sweep's resolution (module notes).
REFERENCE_TOL_PX = 1e-3
#: Query spacing of the deviation along both curves, px (the sampled largest distance is
#: within half of it of the true one at worst, and far closer near a smooth maximum).
QUERY_SPACING_PX = 0.2
_START_INTERVALS = 4  # per segment, before any halving
_MAX_HALVINGS = 24

Deform = Callable[[np.ndarray], np.ndarray]


def parse_vector_method(name: str) -> tuple[str, float | None]:
    """The kind of a vector method name and its flattening tolerance.

    Parameters
    ----------
    name : str
        ``"vector_points"``, ``"vector_points@TOL"`` (TOL a positive number, canvas units)
        or ``"vector_controls"``.

    Returns
    -------
    kind : str
        :data:`VECTOR_POINTS` or :data:`VECTOR_CONTROLS`.
    tol : float or None
        Canvas units for ``vector_points``; None for ``vector_controls``.

    Examples
    --------
    >>> parse_vector_method("vector_points@0.25")
    ('vector_points', 0.25)
    """
    if not isinstance(name, str):
        raise InputError(f"methods: expected a method name, got {type(name).__name__}")
    if name == VECTOR_CONTROLS:
        return VECTOR_CONTROLS, None
    if name == VECTOR_POINTS:
        return VECTOR_POINTS, DEFAULT_POINTS_TOL
    head, sep, tail = name.partition("@")
    if head == VECTOR_POINTS and sep:
        try:
            tol = float(tail)
        except ValueError:
            tol = math.nan
        if math.isfinite(tol) and tol > 0:
            return VECTOR_POINTS, tol
        raise InputError(f"methods: {name!r}: expected vector_points@TOL with TOL a positive "
                         f"number of canvas units, got {tail!r}")
    raise InputError(f"methods: expected {VECTOR_POINTS}[@TOL] or {VECTOR_CONTROLS}, "
                     f"got {name!r}")


def is_vector_method(name) -> bool:
    """Whether ``name`` is a well-formed vector method name (:func:`parse_vector_method`)."""
    try:
        parse_vector_method(name)
    except InputError:
        return False
    return True


def _bezier(ctrl: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Points of cubic segments ``(S, 4, 2)`` at parameters ``t (n,)``: ``(S, n, 2)``."""
    u, t = (1.0 - t)[None, :, None], t[None, :, None]
    c = ctrl[:, :, None, :]
    return (u**3 * c[:, 0] + 3 * u * u * t * c[:, 1] + 3 * u * t * t * c[:, 2]
            + t**3 * c[:, 3])


def _bezier_at(ctrl: np.ndarray, seg: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Points of segments ``ctrl[seg]`` at parameters ``t (n, k)``: ``(n, k, 2)``."""
    c = ctrl[seg][:, :, None, :]
    u, t = (1.0 - t)[..., None], t[..., None]
    return (u**3 * c[:, 0] + 3 * u * u * t * c[:, 1] + 3 * u * t * t * c[:, 2]
            + t**3 * c[:, 3])


def _apply(deform: Deform | None, pts: np.ndarray) -> np.ndarray:
    if deform is None:
        return pts
    return deform(pts.reshape(-1, 2)).reshape(pts.shape)


def sample_polyline(ctrl, deform: Deform | None, intervals: int) -> np.ndarray:
    """A closed sub-path's curve ``F(B(t))`` sampled uniformly: ``intervals`` per segment.

    Parameters
    ----------
    ctrl : array-like of shape (S, 4, 2)
        The closed sub-path's cubic segments, canvas units.
    deform : callable or None
        ``F``: ``(N, 2)`` points to ``(N, 2)`` points (a lattice with its displacements);
        None for the identity.
    intervals : int
        Intervals per segment, uniform in ``t``.

    Returns
    -------
    ndarray of shape (S * intervals, 2)
        The closed polyline (the closing edge implicit).
    """
    ctrl = np.asarray(ctrl, dtype=np.float64).reshape(-1, 4, 2)
    t = np.linspace(0.0, 1.0, int(intervals) + 1)[:-1]
    return _apply(deform, _bezier(ctrl, t)).reshape(-1, 2)


def _gap(a: np.ndarray, m: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance of points ``m`` from the segments ``[a, b]`` (rows)."""
    ab = b - a
    den = np.einsum("ij,ij->i", ab, ab)
    u = np.einsum("ij,ij->i", m - a, ab) / np.where(den > 0, den, 1.0)
    u = np.clip(np.where(den > 0, u, 0.0), 0.0, 1.0)
    return np.hypot(*(m - (a + u[:, None] * ab)).T)


def exact_polyline(ctrl, deform: Deform | None, tol: float) -> tuple[np.ndarray, float]:
    """The exactly deformed curve of a closed sub-path, sampled within ``tol`` (module notes).

    Every segment starts as :data:`_START_INTERVALS` equal parameter intervals; an interval
    whose parameter midpoint lies farther than ``tol`` from its chord is halved, until none
    does (or after :data:`_MAX_HALVINGS` halvings, at a jump of the curve). The polyline
    returned has every accepted interval's ends *and* midpoint.

    Parameters
    ----------
    ctrl : array-like of shape (S, 4, 2)
        The closed sub-path's cubic segments, canvas units.
    deform : callable or None
        ``F`` (``(N, 2) -> (N, 2)``); None for the identity.
    tol : float
        Largest accepted midpoint gap, canvas units.

    Returns
    -------
    polyline : ndarray of shape (P, 2)
        Closed (the closing edge implicit), every vertex on the curve.
    gap : float
        The largest midpoint gap accepted, canvas units: the error estimate (the polyline
        returned is one halving finer, about four times closer on smooth arcs).
    """
    ctrl = np.asarray(ctrl, dtype=np.float64).reshape(-1, 4, 2)
    if not (isinstance(tol, (int, float)) and tol > 0):
        raise InputError(f"tol: expected a positive number (canvas units), got {tol!r}")
    n0 = _START_INTERVALS
    seg = np.repeat(np.arange(len(ctrl)), n0)
    t0 = np.tile(np.arange(n0) / n0, len(ctrl))
    width = np.full(seg.size, 1.0 / n0)
    done_seg, done_t, done_pts = [], [], []
    worst = 0.0
    for halvings in range(_MAX_HALVINGS + 1):
        ts = np.stack([t0, t0 + 0.5 * width, t0 + width], axis=1)  # (n, 3)
        pts = _apply(deform, _bezier_at(ctrl, seg, ts))
        gap = _gap(pts[:, 0], pts[:, 1], pts[:, 2])
        ok = gap <= tol if halvings < _MAX_HALVINGS else np.ones(seg.size, bool)
        if ok.any():
            worst = max(worst, float(gap[ok].max()))
            done_seg.append(np.repeat(seg[ok], 2))
            done_t.append(ts[ok, :2].ravel())
            done_pts.append(pts[ok, :2].reshape(-1, 2))
        bad = ~ok
        if not bad.any():
            break
        seg = np.repeat(seg[bad], 2)
        width = np.repeat(0.5 * width[bad], 2)
        t0 = np.repeat(t0[bad], 2) + np.tile([0.0, 1.0], int(bad.sum())) * width
    order = np.lexsort((np.concatenate(done_t), np.concatenate(done_seg)))
    return np.concatenate(done_pts)[order], worst


def ffd_derivative_bounds(lattice: Lattice, dP) -> tuple[float, float]:
    """Bounds ``(L, M)`` of the first and second derivatives of an FFD over its box.

    Parameters
    ----------
    lattice : Lattice
        A lattice with unit weights (a polynomial map).
    dP : array-like of shape (l+1, m+1, 2)
        Control-point displacements, canvas units.

    Returns
    -------
    L : float
        Bound of the operator norm of the Jacobian of ``x -> x + D(x)`` (dimensionless).
    M : float
        Bound of ``|d^2/du^2 F(x + u v)|`` over unit directions ``v``, per canvas unit.
    """
    if not np.all(np.asarray(lattice.weights) == 1.0):
        raise InputError("lattice: expected unit weights (the derivative bounds are those of "
                         "the polynomial FFD)")
    d = np.asarray(dP, dtype=np.float64)
    (l, m), (x0, y0, x1, y1) = lattice.degree, lattice.box
    W, H = x1 - x0, y1 - y0

    def largest(a: np.ndarray) -> float:
        return float(np.hypot(a[..., 0], a[..., 1]).max()) if a.size else 0.0

    ds, dt = np.diff(d, axis=0), np.diff(d, axis=1)
    L = 1.0 + math.hypot(l * largest(ds) / W, m * largest(dt) / H)
    A = l * (l - 1) * largest(np.diff(d, 2, axis=0))
    B = l * m * largest(np.diff(ds, axis=1))
    C = m * (m - 1) * largest(np.diff(d, 2, axis=1))
    q = np.array([[A / W**2, B / (W * H)], [B / (W * H), C / H**2]])
    return L, float(np.linalg.eigvalsh(q)[-1])


@dataclasses.dataclass(frozen=True)
class _Ring:
    ctrl: np.ndarray  # (S, 4, 2) neutral cubic segments
    key: tuple[str, str] | None  # the class instance whose lattice moves it
    # every control point in the lattice box and, with a detail lattice, all in its box or
    # the control polygon's bounds clear of it: one polynomial piece moves the ring (always
    # True for key None)
    inside: bool
    in_detail: bool = False  # every control point in the detail box


class VectorMakeup:
    """A makeup's rings ready for the vector methods and the exact curves.

    Parameters
    ----------
    rig : MakeupRig
        The makeup bound to its AU bank (its lattices and displacements are used).

    Examples
    --------
    >>> vm = VectorMakeup(MakeupRig(PatternBank().makeup("guan_yu")))
    >>> drawing, seconds = vm.drawing("vector_controls", preset("angry"))
    >>> drawing.cubic
    True
    """

    def __init__(self, rig: MakeupRig):
        self.rig = rig
        self.makeup = rig.makeup
        lattices = rig.au_bank.lattices
        self.parts = rig.makeup.parts(face=True)
        self.lattices: dict[tuple[str, str], Lattice] = {}
        rings: list[_Ring] = []
        for part in self.parts:
            key = bound_instance(part.pattern, lattices)
            if key is not None and key not in self.lattices:
                self.lattices[key] = lattices[key[0]].lattice(key[1])
            for shape in part.shapes:
                for sub in shape.subpaths:
                    ctrl = np.ascontiguousarray(sub, dtype=np.float64)
                    inside, in_detail = True, False
                    if key is not None:
                        x0, y0, x1, y1 = self.lattices[key].box
                        p = ctrl.reshape(-1, 2)
                        inside = bool(np.all((p[:, 0] >= x0) & (p[:, 0] <= x1)
                                             & (p[:, 1] >= y0) & (p[:, 1] <= y1)))
                        motion = rig.motions[key]
                        if motion.detail is not None:
                            in_detail = bool(motion.in_detail(p).all())
                            x0, y0, x1, y1 = motion.detail.box
                            clear = (p[:, 0].max() < x0 or p[:, 0].min() > x1
                                     or p[:, 1].max() < y0 or p[:, 1].min() > y1)
                            inside = inside and (in_detail or clear)
                    rings.append(_Ring(ctrl, key, inside, in_detail))
        self.rings = rings
        self._cubic = rig.makeup.drawing(face=True)
        self._controls = self._bind([r.ctrl.reshape(-1, 2) for r in rings])
        self._points: dict[float, tuple[Rig, Drawing, list[np.ndarray]]] = {}

    # -- the methods' geometry --------------------------------------------------------------
    def _bind(self, rings: list[np.ndarray]) -> Rig:
        """A compiled rig of these point rings, one set per run on one class instance."""
        names = self.rig.names
        out = Rig(len(names))
        start = 0
        while start < len(rings):
            key, stop = self.rings[start].key, start + 1
            while stop < len(rings) and self.rings[stop].key == key:
                stop += 1
            pts = np.concatenate(rings[start:stop])
            if key is None:  # a still lattice: the points come back bit for bit
                lo, hi = pts.min(axis=0) - 1.0, pts.max(axis=0) + 1.0
                lattice = Lattice((lo[0], lo[1], hi[0], hi[1]), (1, 1))
                D = np.zeros((len(names), 2, 2, 2))
            else:  # the class lattice, and its composite inside a detail box
                motion = self.rig.motions[key]
                sets = motion.sets()
                for a, b, inside in motion.runs(pts):
                    lattice, D = sets[int(inside)]
                    out.add(lattice.bind(pts[a:b]), D)
                start = stop
                continue
            out.add(lattice.bind(pts), D)
            start = stop
        out.evaluate(np.zeros(len(names)))  # freezes it
        return out

    def _points_rig(self, tol: float) -> tuple[Rig, Drawing, list[np.ndarray]]:
        if tol not in self._points:
            flat = [flatten_cubics(r.ctrl, tol)[0] for r in self.rings]
            it = iter(flat)
            rest = [[[next(it) for _ in shape.subpaths] for shape in part.shapes]
                    for part in self.parts]
            self._points[tol] = (self._bind(flat), drawing_of(self.makeup, self.parts, rest),
                                 flat)
        return self._points[tol]

    def prepare(self, method: str) -> None:
        """Flatten and bind what ``method`` needs, once (not part of its time per frame)."""
        kind, tol = parse_vector_method(method)
        if kind == VECTOR_POINTS:
            assert tol is not None
            self._points_rig(tol)

    def drawing(self, method: str, expression: Expression) -> tuple[Drawing, float]:
        """The makeup deformed by a vector method, and the deformation's time.

        Parameters
        ----------
        method : str
            A vector method (:func:`parse_vector_method`).
        expression : Expression
            The expression.

        Returns
        -------
        drawing : Drawing
            Polylines (``vector_points``) or cubics (``vector_controls``), canvas units.
        seconds : float
            Wall time of the deformation of the points (one call into the core), s.
        """
        kind, tol = parse_vector_method(method)
        alpha = self.rig.alpha(expression)
        if kind == VECTOR_CONTROLS:
            t0 = time.perf_counter()
            pts = self._controls.evaluate(alpha)
            seconds = time.perf_counter() - t0
            return self._cubic.with_points(pts), seconds
        assert tol is not None
        rig, template, _ = self._points_rig(tol)
        t0 = time.perf_counter()
        pts = rig.evaluate(alpha)
        seconds = time.perf_counter() - t0
        return template.with_points(pts), seconds

    # -- the exact curves and the deviation --------------------------------------------------
    def _deforms(self, expression: Expression) -> list[Deform | None]:
        dPs = self.rig.displacements(expression)
        details = self.rig.detail_displacements(expression)

        def bound(key):
            motion, dP, dPd = self.rig.motions[key], dPs[key], details.get(key)
            if not np.any(dP) and (dPd is None or not np.any(dPd)):
                return None
            return lambda p: motion.deform(p, dP, dPd)

        per_key = {key: bound(key) for key in self.lattices}
        return [None if r.key is None else per_key[r.key] for r in self.rings]

    def exact(self, expression: Expression, tol: float) -> tuple[list[np.ndarray], float]:
        """Every ring's exactly deformed curve (:func:`exact_polyline`), in painting order.

        Parameters
        ----------
        expression : Expression
            The expression.
        tol : float
            Midpoint gap of the sampling, canvas units.

        Returns
        -------
        rings : list of ndarray of shape (P, 2)
            Closed polylines, canvas units.
        gap : float
            The largest accepted midpoint gap, canvas units.
        """
        out, worst = [], 0.0
        for ring, deform in zip(self.rings, self._deforms(expression), strict=True):
            poly, gap = exact_polyline(ring.ctrl, deform, tol)
            out.append(poly)
            worst = max(worst, gap)
        return out, worst

    def exact_drawing(self, expression: Expression, resolution: int) -> Drawing:
        """The makeup's exactly deformed curves as a polyline drawing, the shortcuts' truth.

        Every ring as :meth:`exact` samples it, within :data:`REFERENCE_TOL_PX` at
        ``resolution``: the class lattices' motion, with neither the rig's coupled pieces nor
        its rigid emblems (what the shortcuts approximate).

        Parameters
        ----------
        expression : Expression
            The expression.
        resolution : int
            Image width, px (``resolution / 1000`` px per canvas unit).

        Returns
        -------
        Drawing
            Polylines, canvas units, laid out as the makeup's drawing.
        """
        rings = iter(self.exact(expression, REFERENCE_TOL_PX * CANVAS[2] / resolution)[0])
        rest = [[[next(rings) for _ in shape.subpaths] for shape in part.shapes]
                for part in self.parts]
        return drawing_of(self.makeup, self.parts, rest)

    def output_rings(self, method: str, drawing: Drawing, tol: float) -> list[np.ndarray]:
        """A method's deformed rings as polylines: its own, or its cubics sampled within tol."""
        kind, _ = parse_vector_method(method)
        lay = drawing.layout
        rings = [drawing.points[a:b] for a, b in
                 zip(lay.ring_starts[:-1], lay.ring_starts[1:], strict=True)]
        if kind == VECTOR_CONTROLS:
            return [exact_polyline(r.reshape(-1, 4, 2), None, tol)[0] for r in rings]
        return rings

    def ring_deviations(self, method: str, expression: Expression, resolution: int,
                        drawing: Drawing | None = None) -> dict[str, np.ndarray | float]:
        """Per ring, how far a method's curve lies from the exact one, px at ``resolution``.

        Parameters
        ----------
        method : str
            A vector method.
        expression : Expression
            The expression.
        resolution : int
            Image width, px (``resolution / 1000`` px per canvas unit).
        drawing : Drawing, optional
            The method's drawing of the expression, when made already.

        Returns
        -------
        dict
            ``max``, ``mean`` (ndarray of shape (R,), px) and ``count`` (query points, the
            weights of a pooled mean) per ring in painting order, and ``gap`` (float, px: the
            exact curves' sampling gap, at most :data:`REFERENCE_TOL_PX`).
        """
        px = resolution / CANVAS[2]
        tol = REFERENCE_TOL_PX / px
        if drawing is None:
            drawing = self.drawing(method, expression)[0]
        exact, gap = self.exact(expression, tol)
        output = self.output_rings(method, drawing, tol)
        largest, mean, count = deviation(exact, output, QUERY_SPACING_PX / px)
        return {"max": largest * px, "mean": mean * px, "count": count, "gap": gap * px}

    def deviation(self, method: str, expression: Expression, resolution: int,
                  drawing: Drawing | None = None) -> dict[str, float]:
        """How far a method's rings lie from the exact curves, px at ``resolution``.

        Parameters
        ----------
        method, expression, resolution, drawing
            As :meth:`ring_deviations`.

        Returns
        -------
        dict
            ``deviation_max`` (the largest over the rings) and ``deviation_mean`` (over every
            query point of every ring, both directions), px.
        """
        d = self.ring_deviations(method, expression, resolution, drawing)
        return {"deviation_max": float(np.max(d["max"])),
                "deviation_mean": float(np.average(d["mean"], weights=d["count"]))}

    def points_bound(self, tol: float, expression: Expression) -> np.ndarray:
        """Per ring, the bound of ``vector_points@tol``'s deviation, canvas units (notes).

        Parameters
        ----------
        tol : float
            Flattening tolerance, canvas units.
        expression : Expression
            The expression.

        Returns
        -------
        ndarray of shape (R,)
            ``L tol + M c^2 / 8`` with ``c`` the ring's longest neutral edge; NaN for a
            ring crossing its lattice box or its detail box (where the map has a kink).
        """
        dPs = self.rig.displacements(expression)
        details = self.rig.detail_displacements(expression)
        bounds = {key: ffd_derivative_bounds(lat, dPs[key]) for key, lat in self.lattices.items()}
        composite = {key: ffd_derivative_bounds(*self.rig.motions[key].composite_displacement(
            dPs[key], d)) for key, d in details.items()}
        flat = self._points_rig(tol)[2]
        out = np.empty(len(self.rings))
        for i, (ring, poly) in enumerate(zip(self.rings, flat, strict=True)):
            L, M = (1.0, 0.0) if ring.key is None else bounds[ring.key]
            if ring.in_detail and ring.key is not None:
                L, M = composite[ring.key]
            c = float(np.hypot(*(np.roll(poly, -1, axis=0) - poly).T).max())
            out[i] = L * tol + M * c * c / 8 if ring.inside else math.nan
        return out
