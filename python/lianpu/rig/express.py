"""Expressions applied to a makeup: bind once, then deform in the C++ core.

:class:`MakeupRig` flattens every painted part of a makeup (:meth:`lianpu.Makeup.parts`: the
right patterns, their mirrored left copies, the midline ones, and the face's skin, hair and
contour on the field lattice) and binds the points of each class instance to its lattice
(:func:`lianpu.rig.bind.bound_instance`), once, in a :class:`lianpu.Rig`. Every expression
after that is one call into the core (any number of frames at once), and the rig's output
is gathered into a :class:`~lianpu.bank.drawing.Drawing` over one shared layout: the
deformed polylines as they come out of the core, drawn by every renderer as they are.

Layers that move together (:mod:`lianpu.rig.couple`). Binding fits the coupled classes of
the bank (``au_bank/coupling.toml``) to their leaders' motion at this makeup's outlines,
and gives every rigid pattern (``data-motion="rigid"``) a degree-1 lattice of the best-fit
similarity of its class's motion: both are displacement stacks, so evaluation is unchanged.

Deformation-aware flattening. FFD does not map a cubic to a cubic, so the deformed
*polyline* is what is drawn, and a large deformation stretches its chords. For one edge of
the polyline and a curve point at parameter ``u`` between its ends, the gap between the
deformed curve point and the deformed chord point is affine in the intensities (the
deformation is linear in the displacements), ``e = e0 + g * sum_a alpha_a e_a``. Binding
refines every edge until ``|e0| + sum_a |e_a| <= tol`` at ``u = 1/4, 1/2, 3/4``, so the
bound holds for *every* expression with intensities in [0, 1] and global intensity <= 1.
The refinement is against the class lattices: the points that a coupled follower's local
pieces move are not refined again for the pieces' own lattices, so there the chords can
leave the curve by more than ``tol`` (up to about 1 canvas unit under the presets).
"""

from __future__ import annotations

import threading
from collections import OrderedDict
from collections.abc import Sequence
from typing import ClassVar

import numpy as np

from lianpu._kernels import Lattice, Rig, flatten_cubics
from lianpu._util.budget import MAX_LAYERS, check_layers
from lianpu.au.aubank import AUBank
from lianpu.au.expression import Expression, parse_expression
from lianpu.au.lattices import InstanceMotion
from lianpu.bank.drawing import Drawing, Frames
from lianpu.bank.makeup import Makeup, drawing_of
from lianpu.bank.svgpath import line_cubics
from lianpu.errors import AUBankError, InputError
from lianpu.rig.bind import bound_instance
from lianpu.rig.couple import couple_rings, fold_free_mixes, rigid_stack

__all__ = ["DEFAULT_TOL", "MakeupRig", "express", "polyline_cubics", "refine_polyline"]

#: Default flattening tolerance of deformed output, canvas units (0.05 px at 512 px wide).
DEFAULT_TOL = 0.1
_SAMPLES = (0.25, 0.5, 0.75)
_MAX_ROUNDS = 12
#: Rounds of fitting the coupled pieces and certifying their edges (see MakeupRig.__init__).
_COUPLING_PASSES = 2


def _bezier(ctrl: np.ndarray, seg: np.ndarray, t: np.ndarray) -> np.ndarray:
    c = ctrl[seg]
    u = (1.0 - t)[:, None]
    t = t[:, None]
    return (u**3 * c[:, 0] + 3 * u * u * t * c[:, 1] + 3 * u * t * t * c[:, 2]
            + t**3 * c[:, 3])


def refine_polyline(ctrl, lattice, dP: np.ndarray, tol: float):
    """Flatten one closed sub-path so that it stays within ``tol`` under any expression.

    Parameters
    ----------
    ctrl : array-like of shape (S, 4, 2)
        A closed sub-path of cubic segments, canvas units.
    lattice : Lattice
        The lattice the points will be bound to.
    dP : ndarray of shape (A, l+1, m+1, 2)
        Absolute control-point displacements of every AU at full intensity, canvas units.
    tol : float
        Largest distance between the deformed polyline and the exactly deformed curve, for
        every expression with intensities in [0, 1] and global intensity <= 1; canvas units.

    Returns
    -------
    ndarray of shape (P, 2)
        Polyline vertices (each on the curve), closed implicitly.
    """
    ctrl = np.ascontiguousarray(ctrl, dtype=np.float64)
    _, seg, t = flatten_cubics(ctrl, tol / 2)
    seg, t, _ = refine_edges(ctrl, seg, t, np.ones(len(seg), bool), lattice, dP, tol)
    return _bezier(ctrl, seg, t)


def refine_edges(ctrl: np.ndarray, seg: np.ndarray, t: np.ndarray, todo: np.ndarray,
                 lattice, dP: np.ndarray, tol: float):
    """Split the edges ``todo`` of a flattened sub-path until each is within ``tol`` of the curve.

    The points are ``(seg, t)``, curve parameters in order along the closed sub-path ``ctrl``;
    edge ``i`` runs from point ``i`` to the next. An edge is certified when, at three points
    inside it, the chord gap of the neutral curve plus every AU's own chord gap under
    ``lattice`` (a bound for any intensities in [0, 1]) is at most ``tol``; an uncertified
    edge is split at its parameter midpoint and both halves are checked again.

    Returns
    -------
    seg, t : ndarray
        The refined points' segments and parameters, in order.
    origin : ndarray of int
        For each refined point, its index among the given points, or -1 for a new one.
    """
    moving = dP.reshape(len(dP), -1, 2)
    moving = moving[np.abs(moving).reshape(len(dP), -1).max(axis=1) > 0]
    origin = np.arange(len(seg))
    # Only edges not yet certified are checked: those of the last round's splits.
    for _ in range(_MAX_ROUNDS):
        nxt_seg, nxt_t = np.roll(seg, -1), np.roll(t, -1)
        t_end = np.where(nxt_seg == seg, nxt_t, 1.0)
        idx = np.flatnonzero(todo)
        if not len(idx):
            break
        s_, t0, t1 = seg[idx], t[idx], t_end[idx]
        a = _bezier(ctrl, s_, t0)
        b = _bezier(ctrl, s_, t1)
        bad_checked = np.zeros(len(idx), bool)
        Ra, Rb = lattice.weights_matrix(a), lattice.weights_matrix(b)
        for u in _SAMPLES:
            c = _bezier(ctrl, s_, t0 + u * (t1 - t0))
            e0 = np.linalg.norm(c - ((1 - u) * a + u * b), axis=1)
            bound = e0
            if len(moving):
                delta = lattice.weights_matrix(c) - ((1 - u) * Ra + u * Rb)  # (N, K)
                e = delta @ moving  # (A, N, 2): every AU's chord gap, one BLAS product
                bound = e0 + np.linalg.norm(e, axis=2).sum(axis=0)
            bad_checked |= bound > tol
        bad = np.zeros(len(seg), bool)
        bad[idx[bad_checked]] = True
        if not bad.any():
            break
        # Split every bad edge at its parameter midpoint; both halves are checked next.
        seg = np.concatenate([seg, seg[bad]])
        t = np.concatenate([t, 0.5 * (t[bad] + t_end[bad])])
        origin = np.concatenate([origin, np.full(int(bad.sum()), -1)])
        todo = np.concatenate([bad, np.ones(int(bad.sum()), bool)])
        order = np.lexsort((t, seg))
        seg, t, todo, origin = seg[order], t[order], todo[order], origin[order]
    return seg, t, origin


def _refine_pieces(ctrl: np.ndarray, seg: np.ndarray, t: np.ndarray, pieces: list, tol: float):
    """Refine a follower's ring where its points moved to pieces' lattices.

    The ring was certified against its class lattice only; a piece moves its points by
    another motion (the coupled one), so each piece's edges are checked again under the
    piece's own lattice and displacements and split where needed.

    Returns
    -------
    points : ndarray of shape (P, 2)
        The ring's refined points, canvas units.
    seg, t : ndarray
        Their curve parameters.
    pieces : list of (int, int, Lattice, ndarray)
        The pieces with their point ranges moved to the refined ring.
    """
    count = len(seg)
    origin = np.arange(count)

    def where_now() -> np.ndarray:  # the refined index of every given point
        at = np.empty(count, np.intp)
        kept = np.flatnonzero(origin >= 0)
        at[origin[kept]] = kept
        return at

    for a, b, lattice, D in pieces:
        box = lattice.box
        dP = D * np.array([box[2] - box[0], box[3] - box[1]])
        at = where_now()
        todo = np.zeros(len(seg), bool)
        todo[at[a]:at[b - 1]] = True  # the edges between the piece's first and last point
        seg, t, step = refine_edges(ctrl, seg, t, todo, lattice, dP, tol)
        origin = np.where(step >= 0, origin[np.maximum(step, 0)], -1)
    at = where_now()
    moved = [(int(at[a]), int(at[b - 1]) + 1, lattice, D) for a, b, lattice, D in pieces]
    return _bezier(ctrl, seg, t), seg, t, moved


def polyline_cubics(points: np.ndarray) -> np.ndarray:
    """A closed polyline as straight cubic segments ``(P, 4, 2)``, closing exactly.

    The same as :func:`lianpu.bank.svgpath.line_cubics`: the handles sit where the SVG parser
    puts those of an ``L`` command, so the SVG of a deformed makeup is written with ``L``
    commands and reads back bit for bit.

    Parameters
    ----------
    points : ndarray of shape (P, 2)
        Vertices; the closing edge is implicit.

    Returns
    -------
    ndarray of shape (P, 4, 2)
        Segment ``k`` runs from vertex ``k`` to vertex ``k + 1`` (the last one back to
        vertex 0, bit for bit).
    """
    return line_cubics(points)


class MakeupRig:
    """A makeup bound to the AU bank's lattices, ready to deform under any expression.

    Parameters
    ----------
    makeup : Makeup
        The makeup (its layers, mirrored copies and canvas outline).
    au_bank : AUBank, optional
        The action units; by default the makeup's bank folder's own ``au_bank/`` when it
        has one (:meth:`AUBank.for_makeup`), else the bundled bank.
    tol : float, default 0.1
        Flattening tolerance of the deformed output, canvas units (see the module notes).
    max_layers : int, default :data:`lianpu._util.budget.MAX_LAYERS`
        Budget: a makeup of more layers is refused before any is bound (binding, and every
        frame drawn from the rig, costs work per layer).

    Attributes
    ----------
    makeup : Makeup
        The neutral makeup.
    au_bank : AUBank
        The bank.
    names : list of str
        The AU order of intensity vectors.
    rig : Rig
        The compiled rig: every class instance bound once.
    layout : Layout
        The structure of every drawing the rig makes (groups, shapes, rings).
    instances : list of (str, str)
        The bound class instances ``(class, "left" | "right" | "centre")``.
    coupling_report : dict of (str, str) to dict
        The coupled class instances of this makeup (:func:`lianpu.rig.couple.couple_rings`):
        how much of the fitted coupling each kept (``beta``) and how many points it moved.

    A rig is immutable once bound, and binding is the slow step, so constructing one again
    for the same makeup, bank and tolerance (the same objects) returns the rig already bound
    (the :attr:`CACHE_SIZE` most recent are kept).

    Examples
    --------
    >>> rig = MakeupRig(PatternBank().makeup("guan_yu"))
    >>> rig is MakeupRig(PatternBank().makeup("guan_yu"))
    True
    >>> angry = rig.drawing(preset("angry").at(0.6))
    >>> angry.layout is rig.layout, angry.cubic
    (True, False)
    """

    # Binding is the slow step (0.3 to 2 s per makeup, most of it fitting the coupling), and
    # a bound rig never changes (makeups and banks are immutable, the compiled Rig is frozen
    # by its first evaluation), so the rigs of recent (makeup, bank, tol) are kept and handed
    # out again.
    _cache: ClassVar[OrderedDict[tuple, MakeupRig]] = OrderedDict()
    _lock: ClassVar[threading.Lock] = threading.Lock()
    CACHE_SIZE: ClassVar[int] = 16
    _key: tuple

    def __new__(cls, makeup: Makeup | None = None, au_bank: AUBank | None = None, *,
                tol: float = DEFAULT_TOL, max_layers: int = MAX_LAYERS):
        """The rig already bound for these objects, or a new one (see the class notes)."""
        if makeup is None:  # copy.copy and pickle make the object, then fill it
            return super().__new__(cls)
        bank = au_bank if au_bank is not None else AUBank.for_makeup(makeup)
        key = (id(makeup), id(bank), tol if isinstance(tol, float) else repr(tol))
        with cls._lock:
            hit = cls._cache.get(key)
            if hit is not None and hit.makeup is makeup and hit.au_bank is bank:
                cls._cache.move_to_end(key)
                return hit
        self = super().__new__(cls)
        self._key = key
        return self

    def __init__(self, makeup: Makeup, au_bank: AUBank | None = None, *,
                 tol: float = DEFAULT_TOL, max_layers: int = MAX_LAYERS):
        if "rig" in self.__dict__:  # handed out again: bound already
            check_layers(makeup, max_layers)
            return
        if isinstance(tol, bool) or not (isinstance(tol, (int, float)) and tol > 0):
            raise InputError(f"tol: expected a positive number (canvas units), got {tol!r}")
        check_layers(makeup, max_layers)
        self.makeup = makeup
        self.au_bank = au_bank if au_bank is not None else AUBank.for_makeup(makeup)
        self.names = self.au_bank.names
        self.tol = float(tol)
        parts = makeup.parts(face=True)
        # Every ring in painting order: its neutral polyline, and the class instance it is
        # bound to (None: drawn as it is, a pattern no lattice moves).
        part_keys = [bound_instance(part.pattern, self.au_bank.lattices) for part in parts]
        # Each class instance's motion: its lattice, and its detail lattice if it has one
        # (lianpu.au.lattices); ``moving`` are both stacks in canvas units, side by side.
        motions_of: dict[tuple[str, str], InstanceMotion] = {}
        for key in part_keys:
            if key is not None and key not in motions_of:
                motions_of[key] = self.au_bank.motion(*key, self.names)
        moving = {key: m.absolute() for key, m in motions_of.items()}

        def flatten(part, key) -> list[list[tuple]]:
            """Every sub-path's ring as ``(points, ctrl, seg, t)``: points, curve, parameters."""
            shapes = []
            for shape in part.shapes:
                rings = []
                for sub in shape.subpaths:
                    ctrl = np.ascontiguousarray(sub, dtype=np.float64)
                    pts, seg, t = flatten_cubics(ctrl, self.tol if key is None else self.tol / 2)
                    if key is not None:
                        seg, t, _ = refine_edges(ctrl, seg, t, np.ones(len(seg), bool),
                                                 motions_of[key], moving[key], self.tol)
                        pts = _bezier(ctrl, seg, t)
                    rings.append((pts, ctrl, seg, t))
                shapes.append(rings)
            return shapes

        params = [flatten(part, key) for part, key in zip(parts, part_keys, strict=True)]
        rest = [[[ring[0] for ring in rings] for rings in shapes] for shapes in params]
        # Layers that move together (lianpu.rig.couple): the followers' points a leader
        # reaches get small lattices of their own, fitted to the coupled motion. A piece moves
        # its points otherwise than the class lattice they were flattened for, so its edges
        # are certified again under its own motion (more points on the same curve); the
        # pieces are then fitted again at all the points, and those certified once more.
        where: dict[tuple[str, str], list[tuple[int, int, int]]] = {}
        for i, (key, shapes) in enumerate(zip(part_keys, rest, strict=True)):
            if key is not None:
                for j, rings in enumerate(shapes):
                    where.setdefault(key, []).extend((i, j, k) for k in range(len(rings)))
        kept = {cls: np.isin(self.names, aus) for cls, aus in self.au_bank.kept_actions.items()}
        rigid_rings: dict[tuple[str, str], set[int]] = {}
        rigid_parts = {i for i, part in enumerate(parts)
                       if part.pattern is not None and part.pattern.motion == "rigid"}
        for key, places in where.items():
            rigid_rings[key] = {k for k, (i, _, _) in enumerate(places) if i in rigid_parts}
        for _ in range(_COUPLING_PASSES):
            outlines = {key: [rest[i][j][r] for i, j, r in at] for key, at in where.items()}
            pieces, motions, self.coupling_report = couple_rings(
                outlines, motions_of, moving, self.au_bank.coupling,
                fold_free_mixes(self.au_bank), kept, rigid_rings)
            for key, per_ring in pieces.items():
                for k, ring_pieces in enumerate(per_ring):
                    i, j, r = where[key][k]
                    pattern = parts[i].pattern
                    if not ring_pieces or (pattern is not None and pattern.motion == "rigid"):
                        continue  # a similarity keeps straight chords straight
                    _, ctrl, seg, t = params[i][j][r]
                    pts, seg, t, per_ring[k] = _refine_pieces(ctrl, seg, t, ring_pieces,
                                                              self.tol)
                    rest[i][j][r] = pts
                    params[i][j][r] = (pts, ctrl, seg, t)
        self._template = drawing_of(makeup, parts, rest)
        self.layout = self._template.layout
        #: Per ring of the drawing, in order: ``(ctrl, seg, t)``, the cubic sub-path it
        #: flattens and each point's segment and parameter on it (after the pieces' refinement).
        self.curves = [(ctrl, seg, t) for shapes in params for rings in shapes
                       for _, ctrl, seg, t in rings]
        # The rig's output is the drawing's points as they are: one Rig set per run of
        # consecutive points on the same lattice, in painting order: a class instance (its
        # points inside a detail box on the composite lattice there), a piece of a
        # follower, or a rigid pattern (a degree-1 lattice of its best-fit similarity). A
        # run no lattice moves is bound to a still lattice (degree 1, all displacements
        # zero), which gives its points back bit for bit.
        runs: list[list] = []  # [run id, key, points, (lattice, D) or None]
        ring_no: dict[tuple[str, str] | None, int] = {}

        def extend(run, key, pts, own=None) -> None:
            if runs and runs[-1][0] == run and (own is None or run[0] == "rigid"):
                runs[-1][2].append(pts)
                if own is not None:  # a rigid pattern's motions, ring by ring
                    runs[-1][3] = np.concatenate([runs[-1][3], own], axis=1)
            else:
                runs.append([run, key, [pts], own])

        def own_runs(key, pts) -> None:
            """Points on their class instance's own motion: in and out of its detail box."""
            if key is None:
                extend(key, key, pts)
                return
            for a, b, inside in motions_of[key].runs(pts):
                extend(("detail", key) if inside else key, key, pts[a:b])

        composite = {key: m.sets()[1] for key, m in motions_of.items() if m.detail is not None}
        for i, (part, key, shapes) in enumerate(zip(parts, part_keys, rest, strict=True)):
            rigid = part.pattern is not None and key is not None and (
                part.pattern.motion == "rigid")
            for r in (r for rings in shapes for r in rings):
                k = ring_no[key] = ring_no.get(key, -1) + 1
                if rigid:
                    extend(("rigid", i), key, r, motions[key][k])
                    continue
                at = 0
                for a, b, lattice, D in pieces[key][k] if key in pieces else ():
                    if a > at:
                        own_runs(key, r[at:a])
                    extend(("piece", len(runs)), key, r[a:b], (lattice, D))
                    at = b
                if at < len(r):
                    own_runs(key, r[at:])
        self.rig = Rig(len(self.names))
        #: The class instance of each Rig set (None: a still run), in output order.
        self.sets: list[tuple[str, str] | None] = []
        #: The lattice and displacement stack of each Rig set (for the NumPy twin).
        self.set_lattices: list[tuple[Lattice, np.ndarray]] = []
        for run, key, rings, own in runs:
            pts = np.concatenate(rings)
            if run is not None and run[0] == "rigid":
                lattice, D = rigid_stack(pts, own, affine=kept.get(key[0]) if key else None)
            elif own is not None:
                lattice, D = own
            elif run is not None and run[0] == "detail":
                lattice, D = composite[key]
            elif key is None:
                lo, hi = pts.min(axis=0) - 1.0, pts.max(axis=0) + 1.0
                lattice = Lattice((lo[0], lo[1], hi[0], hi[1]), (1, 1))
                D = np.zeros((len(self.names), 2, 2, 2))
            else:
                lattice, D = motions_of[key].lattice, motions_of[key].stack
            self.rig.add(lattice.bind(pts), D)
            self.sets.append(key)
            self.set_lattices.append((lattice, D))
        #: The bound class instances ``(class, side)``, each once.
        self.instances: list[tuple[str, str]] = list(motions_of)
        #: Each bound class instance's motion (its lattice and detail lattice, every AU).
        self.motions: dict[tuple[str, str], InstanceMotion] = motions_of
        self.rig.evaluate(np.zeros(len(self.names)))  # freezes it: the rig is complete
        with self._lock:
            self._cache[self._key] = self
            while len(self._cache) > self.CACHE_SIZE:
                self._cache.popitem(last=False)

    # -- evaluation -------------------------------------------------------------------------
    def alpha(self, expression: Expression) -> np.ndarray:
        """The effective intensity vector ``(A,)`` of an expression, in :attr:`names` order."""
        return expression.vector(self.names)

    def points(self, expressions: Expression | Sequence[Expression]) -> np.ndarray:
        """Every bound point under one expression ``(N, 2)`` or many ``(F, N, 2)``.

        Parameters
        ----------
        expressions : Expression or sequence of Expression
            One expression, or the frames of an animation (one call into the core).

        Returns
        -------
        ndarray
            Canvas units: the points of :attr:`layout`, in painting order (the drawing's
            own points, :meth:`drawing_at`).
        """
        if isinstance(expressions, Expression):
            return self.rig.evaluate(self.alpha(expressions))
        expressions = list(expressions)
        bad = next((e for e in expressions if not isinstance(e, Expression)), None)
        if bad is not None or not expressions:
            got = type(bad).__name__ if bad is not None else "none"
            raise InputError(f"expressions: expected one or more Expression objects, got {got}")
        alpha = np.stack([self.alpha(e) for e in expressions])
        return self.rig.evaluate(alpha)

    def displacements(self, expression: Expression) -> dict[tuple[str, str], np.ndarray]:
        """The control-point displacements of every bound class instance, canvas units.

        The accumulation the core does inside :meth:`points` (eq. 3 of the design: the
        intensity-weighted sum of the actions, times the lattice size), for the consumers
        that need the lattices themselves (the bitmap baselines, the editor's overlay).

        Parameters
        ----------
        expression : Expression
            Intensities and global intensity.

        Returns
        -------
        dict of (str, str) to ndarray of shape (l+1, m+1, 2)
            Keyed by :attr:`instances`.
        """
        alpha = self.alpha(expression)
        return {key: m.accumulated(alpha) for key, m in self.motions.items()}

    def detail_displacements(self, expression: Expression) -> dict[tuple[str, str], np.ndarray]:
        """The control-point displacements of every bound detail lattice, canvas units.

        As :meth:`displacements`, for the class instances with a detail lattice
        (:mod:`lianpu.au.lattices`); :meth:`InstanceMotion.deform` takes both.

        Returns
        -------
        dict of (str, str) to ndarray of shape (ld+1, md+1, 2)
        """
        alpha = self.alpha(expression)
        return {key: dPd for key, m in self.motions.items()
                if (dPd := m.accumulated_detail(alpha)) is not None}

    def drawing_at(self, points: np.ndarray) -> Drawing:
        """The drawing of the rig's output ``(N, 2)`` (see :meth:`points`): no copy."""
        return self._template.with_points(points)

    def drawing(self, expression: Expression) -> Drawing:
        """The makeup under one expression.

        Parameters
        ----------
        expression : Expression
            Intensities and global intensity.

        Returns
        -------
        Drawing
            Polylines over :attr:`layout`: the layers (a mirrored layer's copy deformed on
            its own), the face's skin, hair and contour moved by the field lattice.
        """
        return self._template.with_points(self.points(expression))

    def frames(self, expressions: Sequence[Expression]) -> Frames:
        """The drawings of many expressions, evaluated in one call, over one layout."""
        return Frames(self._template, self.points(expressions))

    def __repr__(self) -> str:
        return (f"<MakeupRig {self.makeup.id}: {self.rig.size} points in "
                f"{len(self.instances)} class instances, {len(self.names)} AUs>")


def express(makeup: Makeup, expression: Expression | str, *, au_bank: AUBank | None = None,
            intensity: float | None = None, tol: float = DEFAULT_TOL) -> Drawing:
    """A makeup under an expression, in one call.

    The makeup's :class:`MakeupRig` is bound on the first call and kept (the rig of recent
    makeups is handed out again), so the next expressions of the same makeup cost one
    evaluation in the core.

    Parameters
    ----------
    makeup : Makeup
        The neutral makeup.
    expression : Expression or str
        An expression, or a spec for :func:`lianpu.parse_expression` (a preset name,
        ``"AU12R=0.8,AU6=0.5"``, or both mixed).
    au_bank : AUBank, optional
        The makeup's folder's own ``au_bank/`` when it has one, else the bundled bank.
    intensity : float, optional
        Global intensity 0..1 replacing the expression's.
    tol : float, default 0.1
        Flattening tolerance, canvas units.

    Returns
    -------
    Drawing
        The deformed makeup, polylines in canvas units.

    Examples
    --------
    >>> angry = express(PatternBank().makeup("guan_yu"), "angry", intensity=0.6)
    >>> angry.title
    '关羽 Guan Yu'
    """
    if not isinstance(makeup, Makeup):
        raise InputError(f"makeup: expected a Makeup, got {type(makeup).__name__}")
    bank = au_bank if au_bank is not None else AUBank.for_makeup(makeup)
    if isinstance(expression, str):
        expression = parse_expression(expression, bank)
    if not isinstance(expression, Expression):
        raise AUBankError(f"expression: expected an Expression or a string, got "
                          f"{type(expression).__name__}")
    if intensity is not None:
        expression = expression.at(intensity)
    return MakeupRig(makeup, bank, tol=tol).drawing(expression)
