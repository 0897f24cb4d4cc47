"""Expressions applied to a makeup: bind once, then deform in the C++ core.

:class:`MakeupRig` flattens every painted pattern of a makeup (the right patterns, their
mirrored left copies, the midline ones, and the face outline on the field lattice) and binds
the points of each class instance to its lattice, once, in a :class:`lianpu.Rig`. Every
expression after that is one call into the core (any number of frames at once), and
:meth:`MakeupRig.deform` returns an ordinary :class:`~lianpu.makeup.Makeup` whose patterns
carry the deformed polylines (as straight cubic segments), so the existing renderers
(:mod:`lianpu.svgout`, :mod:`lianpu.raster`) draw it unchanged.

Deformation-aware flattening. FFD does not map a cubic to a cubic, so the deformed
*polyline* is what is drawn, and a large deformation stretches its chords. For one edge of
the polyline and a curve point at parameter ``u`` between its ends, the gap between the
deformed curve point and the deformed chord point is affine in the intensities (the
deformation is linear in the displacements), ``e = e0 + g * sum_a alpha_a e_a``. Binding
refines every edge until ``|e0| + sum_a |e_a| <= tol`` at ``u = 1/4, 1/2, 3/4``, so the
bound holds for *every* expression with intensities in [0, 1] and global intensity <= 1.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence

import numpy as np

from lianpu._budget import MAX_LAYERS, check_layers
from lianpu._core import Rig, flatten_cubics
from lianpu.aubank import AUBank
from lianpu.errors import AUBankError, InputError
from lianpu.expression import Expression
from lianpu.makeup import Layer, Makeup
from lianpu.pattern import Pattern, Shape
from lianpu.svgpath import line_cubics

__all__ = ["DEFAULT_TOL", "MakeupRig", "express", "polyline_cubics", "refine_polyline"]

#: Default flattening tolerance of deformed output, canvas units (0.05 px at 512 px wide).
DEFAULT_TOL = 0.1
_SAMPLES = (0.25, 0.5, 0.75)
_MAX_ROUNDS = 12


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
    K = dP.shape[1] * dP.shape[2]
    moving = dP.reshape(len(dP), K, 2)
    moving = moving[np.abs(moving).reshape(len(dP), -1).max(axis=1) > 0]
    for _ in range(_MAX_ROUNDS):
        nxt_seg, nxt_t = np.roll(seg, -1), np.roll(t, -1)
        t_end = np.where(nxt_seg == seg, nxt_t, 1.0)
        a = _bezier(ctrl, seg, t)
        b = _bezier(ctrl, seg, t_end)
        bad = np.zeros(len(seg), bool)
        Ra, Rb = lattice.weights_matrix(a), lattice.weights_matrix(b)
        for u in _SAMPLES:
            tm = t + u * (t_end - t)
            c = _bezier(ctrl, seg, tm)
            e0 = np.linalg.norm(c - ((1 - u) * a + u * b), axis=1)
            bound = e0
            if len(moving):
                delta = lattice.weights_matrix(c) - ((1 - u) * Ra + u * Rb)  # (N, K)
                e = np.einsum("nk,akc->anc", delta, moving)
                bound = e0 + np.linalg.norm(e, axis=2).sum(axis=0)
            bad |= bound > tol
        if not bad.any():
            break
        seg = np.concatenate([seg, seg[bad]])
        t = np.concatenate([t, 0.5 * (t[bad] + t_end[bad])])
        order = np.lexsort((t, seg))
        seg, t = seg[order], t[order]
    return _bezier(ctrl, seg, t)


def polyline_cubics(points: np.ndarray) -> np.ndarray:
    """A closed polyline as straight cubic segments ``(P, 4, 2)``, closing exactly.

    The same as :func:`lianpu.svgpath.line_cubics`: the handles sit where the SVG parser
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


@dataclasses.dataclass
class _Piece:
    layer: int  # -1: the face outline, -2: the hair
    copy: int  # 0: as authored, 1: mirrored copy
    shape: int
    sub: int
    start: int
    stop: int


class MakeupRig:
    """A makeup bound to the AU bank's lattices, ready to deform under any expression.

    Parameters
    ----------
    makeup : Makeup
        The makeup (its layers, mirrored copies and canvas outline).
    au_bank : AUBank, optional
        The action units; the bundled bank by default.
    tol : float, default 0.1
        Flattening tolerance of the deformed output, canvas units (see the module notes).
    max_layers : int, default :data:`lianpu._budget.MAX_LAYERS`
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

    Examples
    --------
    >>> rig = MakeupRig(PatternBank().makeup("guan_yu"))          # doctest: +SKIP
    >>> angry = rig.deform(preset("angry").at(0.6))               # doctest: +SKIP
    """

    def __init__(self, makeup: Makeup, au_bank: AUBank | None = None, *,
                 tol: float = DEFAULT_TOL, max_layers: int = MAX_LAYERS):
        if not (isinstance(tol, (int, float)) and tol > 0):
            raise InputError(f"tol: expected a positive number (canvas units), got {tol!r}")
        check_layers(makeup, max_layers)
        self.makeup = makeup
        self.au_bank = au_bank if au_bank is not None else AUBank()
        self.names = self.au_bank.names
        self.tol = float(tol)
        groups: dict[tuple[str, str], list[tuple[_Piece, np.ndarray]]] = {}
        self._static: list[tuple[_Piece, np.ndarray]] = []
        lattices = {}
        stacks = {}

        def add(piece: _Piece, ctrl: np.ndarray, cls: str, instance: str) -> None:
            key = (cls, instance)
            if key not in lattices:
                spec = self.au_bank.lattices[cls]
                lattices[key] = spec.lattice(instance)
                stacks[key] = self.au_bank.stack(cls, instance, self.names)
            D = stacks[key]
            dP = D * np.array(self.au_bank.lattices[cls].size)
            pts = refine_polyline(ctrl, lattices[key], dP, self.tol)
            groups.setdefault(key, []).append((piece, pts))

        for li, layer in enumerate(makeup.layers):
            for ci, pattern in enumerate(layer.painted):
                cls = pattern.class_
                spec = self.au_bank.lattices.get(cls)
                instance = None
                if spec is not None:
                    instance = "centre" if spec.side == "centre" else (
                        "left" if pattern.side == "left" else "right")
                    if spec.side == "right" and pattern.side == "centre":
                        instance = None  # a centre pattern in a bilateral class: not moved
                for si, shape in enumerate(pattern.shapes):
                    for ki, sub in enumerate(shape.subpaths):
                        piece = _Piece(li, ci, si, ki, 0, 0)
                        if instance is None:
                            self._static.append((piece, flatten_cubics(sub, self.tol)[0]))
                        else:
                            add(piece, sub, cls, instance)
        canvas = makeup.canvas
        if canvas is not None and canvas.outline and "field" in self.au_bank.lattices:
            for ki, sub in enumerate(canvas.outline):
                add(_Piece(-1, 0, 0, ki, 0, 0), np.asarray(sub), "field", "centre")
            for ki, sub in enumerate(canvas.hair):
                add(_Piece(-2, 0, 0, ki, 0, 0), np.asarray(sub), "field", "centre")
        self.rig = Rig(len(self.names))
        self._pieces: list[_Piece] = []
        self.instances: list[tuple[str, str]] = []
        for key, items in groups.items():
            pts = np.concatenate([p for _, p in items])
            bound = lattices[key].bind(pts)
            offset = self.rig.add(bound, stacks[key])
            for piece, p in items:
                piece.start, piece.stop = offset, offset + len(p)
                offset += len(p)
                self._pieces.append(piece)
            self.instances.append(key)
        self._rest = self.rig.evaluate(np.zeros(len(self.names)))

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
            Canvas units.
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

    def deform(self, expression: Expression) -> Makeup:
        """The makeup under one expression, as a Makeup the renderers draw.

        Parameters
        ----------
        expression : Expression
            Intensities and global intensity.

        Returns
        -------
        Makeup
            Same id, colours and layers; each layer's pattern (and its mirrored copy, now
            deformed on its own) carries the deformed polylines as straight cubics, with
            ``mirror = False``; the canvas outline follows the field lattice.
        """
        return self.from_points(self.points(expression))

    def frames(self, expressions: Sequence[Expression]) -> list[Makeup]:
        """One deformed makeup per expression, all evaluated in one call."""
        return [self.from_points(p) for p in self.points(expressions)]

    def from_points(self, points: np.ndarray) -> Makeup:
        """A deformed makeup from the rig's output ``(N, 2)`` (see :meth:`points`)."""
        points = np.asarray(points, dtype=np.float64)
        if points.shape != self._rest.shape:
            raise InputError(f"points: expected shape {self._rest.shape}, got {points.shape}")
        subs: dict[tuple[int, int, int], dict[int, np.ndarray]] = {}
        for piece in self._pieces:
            cubics = polyline_cubics(points[piece.start:piece.stop])
            subs.setdefault((piece.layer, piece.copy, piece.shape), {})[piece.sub] = cubics
        for piece, pts in self._static:
            subs.setdefault((piece.layer, piece.copy, piece.shape), {})[piece.sub] = \
                polyline_cubics(pts)
        layers = []
        for li, layer in enumerate(self.makeup.layers):
            shapes = []
            for ci, pattern in enumerate(layer.painted):
                for si, shape in enumerate(pattern.shapes):
                    got = subs[(li, ci, si)]
                    shapes.append(Shape(tuple(got[k] for k in sorted(got)), shape.fill_rule))
            p: Pattern = dataclasses.replace(layer.pattern, shapes=tuple(shapes))
            layers.append(Layer(p, layer.role, False, layer.colour))
        canvas = self.makeup.canvas
        outline = subs.get((-1, 0, 0))
        if canvas is not None and outline:
            canvas = dataclasses.replace(canvas, outline=tuple(outline[k] for k in
                                                               sorted(outline)))
        hair = subs.get((-2, 0, 0))
        if canvas is not None and hair:
            canvas = dataclasses.replace(canvas, hair=tuple(hair[k] for k in sorted(hair)))
        return dataclasses.replace(self.makeup, layers=tuple(layers), canvas=canvas)

    def __repr__(self) -> str:
        return (f"<MakeupRig {self.makeup.id}: {self.rig.size} points in "
                f"{len(self.instances)} class instances, {len(self.names)} AUs>")


def express(makeup: Makeup, expression: Expression | str, *, au_bank: AUBank | None = None,
            intensity: float | None = None, tol: float = DEFAULT_TOL) -> Makeup:
    """A makeup under an expression, in one call (binds a :class:`MakeupRig`).

    Parameters
    ----------
    makeup : Makeup
        The neutral makeup.
    expression : Expression or str
        An expression, or a spec for :func:`lianpu.expression.parse_expression` (a preset
        name, ``"AU12R=0.8,AU6=0.5"``, or both mixed).
    au_bank : AUBank, optional
        The bundled bank by default.
    intensity : float, optional
        Global intensity 0..1 replacing the expression's.
    tol : float, default 0.1
        Flattening tolerance, canvas units.

    Returns
    -------
    Makeup
        The deformed makeup.
    """
    from lianpu.expression import parse_expression

    bank = au_bank if au_bank is not None else AUBank()
    if isinstance(expression, str):
        expression = parse_expression(expression, bank)
    if not isinstance(expression, Expression):
        raise AUBankError(f"expression: expected an Expression or a string, got "
                          f"{type(expression).__name__}")
    if intensity is not None:
        expression = expression.at(intensity)
    return MakeupRig(makeup, bank, tol=tol).deform(expression)
