"""Growing the class lattices that imported patterns leave, and carrying every action over.

A class lattice's box holds every bank pattern of the class; points outside it do not
move, so an imported pattern that sticks out would tear under an expression. Such a
class gets a box grown to hold the new patterns (padded like the others, kept symmetric
about the midline for a centre class), and each of its actions is re-expressed on the
grown lattice.

Re-expressing is exact for lattices without weights: an FFD displacement field on a box is
a tensor polynomial of degree ``(l, m)`` (Bernstein basis, Cai & Yu eq. 2), and a larger box
of the same degree spans the same polynomials, so the new control displacements that give
the same field are found by interpolating it at the ``(l+1) x (m+1)`` Chebyshev points of
the old box (the difference on a finer grid, reported, is round-off). Inside the old box
every pattern moves as before; the grown margin continues the same polynomial. Each action
is then re-checked at full intensity: the Jacobian determinant of the deformation on a
41 x 41 grid of the grown box must stay positive (no fold).

The grown margin of a thin box (the mouth interior is 34 units tall) can carry the
polynomial far from where it was fitted, and an action may fold there. Such an action is
refitted instead (:func:`clamped_refit`): the new control displacements whose field best
matches, in the least-squares sense over the grown box, the old field continued outside
the old box by its value at the nearest point of the old box; no longer exact inside the old
box, so the report gives its largest difference there. An action that folds either way no
longer fits, and the report names it.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence

import numpy as np

from lianpu._kernels import Lattice
from lianpu.au.aubank import AUBank
from lianpu.au.lattices import LatticeSpec
from lianpu.bank.pattern import Pattern
from lianpu.bank.schema import MIDLINE

__all__ = ["LatticeGrowth", "clamped_refit", "grow_lattices", "reexpress"]

_CHECK = 41


@dataclasses.dataclass(frozen=True, eq=False)
class LatticeGrowth:
    """The lattices an import needs, and every action's fate on the grown ones.

    Attributes
    ----------
    lattices : dict of str to LatticeSpec
        Every class lattice, the grown ones replaced.
    grown : dict of str to (tuple, tuple)
        Class -> (old box, new box) for the classes that grew.
    actions : dict of (str, str, str) to ndarray
        ``(AU, class, instance)`` -> the relative displacements on the grown lattice, for
        every action of a grown class.
    residual : float
        Largest difference between an action's old and re-expressed displacement field on
        the old box, canvas units.
    folds : list of (str, str, str, float)
        ``(AU, class, instance, least Jacobian determinant)`` of the actions that fold on
        the grown box at full intensity and did not on the old one.
    refitted : list of (str, str, str, float)
        ``(AU, class, instance, largest change on the old box, canvas units)`` of the actions
        whose exact re-expression folded and whose clamped refit does not.
    """

    lattices: dict[str, LatticeSpec]
    grown: dict[str, tuple[tuple[float, float, float, float], tuple[float, float, float, float]]]
    actions: dict[tuple[str, str, str], np.ndarray]
    residual: float = 0.0
    folds: list[tuple[str, str, str, float]] = dataclasses.field(default_factory=list)
    refitted: list[tuple[str, str, str, float]] = dataclasses.field(default_factory=list)

    def report(self) -> list[str]:
        """Lines for the import's table."""
        if not self.grown:
            return ["every pattern lies inside today's class lattices: no au_bank/ written"]
        out = []
        for cls, (old, new) in self.grown.items():
            out.append(f"lattice {cls}: box {[round(v, 1) for v in old]} grown to "
                       f"{[round(v, 1) for v in new]}")
        n = len(self.actions)
        out.append(f"{n} actions re-expressed on the grown lattices (largest change of the "
                   f"field on the old boxes {self.residual:.2g} canvas units)")
        out += [f"action {au} on {cls} ({inst}) refitted: its exact re-expression folds on the "
                f"grown box, the clamped refit does not (within {err:.2f} units of the old "
                "field on the old box)" for au, cls, inst, err in self.refitted]
        if self.folds:
            out += [f"action {au} on {cls} ({inst}) no longer fits: it folds on the grown box "
                    f"at full intensity, exact or refitted (least Jacobian determinant "
                    f"{det:.3f})" for au, cls, inst, det in self.folds]
        else:
            out.append("every action re-checked: none folds on the grown boxes at full "
                       "intensity")
        return out


def _grid(box, nx: int, ny: int) -> np.ndarray:
    x0, y0, x1, y1 = box
    xs, ys = np.meshgrid(np.linspace(x0, x1, nx), np.linspace(y0, y1, ny), indexing="ij")
    return np.stack([xs.ravel(), ys.ravel()], axis=1)


def reexpress(old: Lattice, new: Lattice) -> tuple[np.ndarray, float]:
    """The map from control displacements on ``old`` to those on ``new`` with the same field.

    Parameters
    ----------
    old, new : Lattice
        Lattices of one degree ``(l, m)``; ``new``'s box holds ``old``'s.

    Returns
    -------
    (ndarray of shape (K, K), float)
        ``T`` with ``dP_new = T @ dP_old`` (``K = (l+1)(m+1)`` control points, rows of
        ``dP`` flattened ``i``-major), and the largest difference of the two fields over a
        check grid of the old box per canvas unit of control displacement (round-off for
        lattices without weights).

    Examples
    --------
    >>> from lianpu import Lattice
    >>> T, err = reexpress(Lattice((0, 0, 10, 10), (2, 2)), Lattice((-5, 0, 10, 20), (2, 2)))
    >>> T.shape, err < 1e-12
    ((9, 9), True)
    """
    l, m = old.degree
    # Interpolation at the (l+1) x (m+1) Chebyshev points of the old box: a tensor grid
    # of distinct nodes determines a polynomial of degree (l, m) uniquely.
    x0, y0, x1, y1 = old.box
    u = 0.5 - 0.5 * np.cos(np.pi * (np.arange(l + 1) + 0.5) / (l + 1))
    v = 0.5 - 0.5 * np.cos(np.pi * (np.arange(m + 1) + 0.5) / (m + 1))
    xs, ys = np.meshgrid(x0 + u * (x1 - x0), y0 + v * (y1 - y0), indexing="ij")
    fit = np.stack([xs.ravel(), ys.ravel()], axis=1)
    T = np.linalg.solve(new.weights_matrix(fit), old.weights_matrix(fit))
    check = _grid(old.box, 4 * l + 5, 4 * m + 5)
    err = np.abs(old.weights_matrix(check) - new.weights_matrix(check) @ T).sum(axis=1).max()
    return T, float(err)


def clamped_refit(old: Lattice, new: Lattice) -> np.ndarray:
    """The least-squares map to ``new`` of a field on ``old`` continued by clamping.

    Parameters
    ----------
    old, new : Lattice
        Lattices of one degree; ``new``'s box holds ``old``'s.

    Returns
    -------
    ndarray of shape (K, K)
        ``C`` with ``dP_new = C @ dP_old``: the control displacements on ``new`` whose field
        best matches, on a ``6(l+1) x 6(m+1)`` grid of the new box, the old field at each
        point's nearest point of the old box.
    """
    l, m = new.degree
    pts = _grid(new.box, 6 * (l + 1), 6 * (m + 1))
    x0, y0, x1, y1 = old.box
    clamped = np.column_stack([np.clip(pts[:, 0], x0, x1), np.clip(pts[:, 1], y0, y1)])
    C, *_ = np.linalg.lstsq(new.weights_matrix(pts), old.weights_matrix(clamped), rcond=None)
    return C


def _grown_box(spec: LatticeSpec, members: Sequence[Pattern]
               ) -> tuple[float, float, float, float]:
    x0, y0, x1, y1 = spec.box
    p = spec.pad
    for pat in members:
        bx0, by0, bx1, by1 = pat.right_bounds
        x0, y0 = min(x0, math.floor(bx0 - p)), min(y0, math.floor(by0 - p))
        x1, y1 = max(x1, math.ceil(bx1 + p)), max(y1, math.ceil(by1 + p))
    if spec.side == "centre":
        half = max(MIDLINE - x0, x1 - MIDLINE)
        x0, x1 = MIDLINE - half, MIDLINE + half
    return (float(x0), float(y0), float(x1), float(y1))


def _inside(pattern: Pattern, box) -> bool:
    bx0, by0, bx1, by1 = pattern.right_bounds
    return bx0 >= box[0] and by0 >= box[1] and bx1 <= box[2] and by1 <= box[3]


def grow_lattices(au_bank: AUBank, patterns: Sequence[Pattern]) -> LatticeGrowth:
    """The class lattices grown to hold ``patterns``, every action carried over and checked.

    Parameters
    ----------
    au_bank : AUBank
        Today's lattices and actions.
    patterns : sequence of Pattern
        The imported patterns.

    Returns
    -------
    LatticeGrowth
        Nothing grown when every pattern lies inside its class's box.
    """
    specs = dict(au_bank.lattices)
    grown = {}
    for cls, spec in au_bank.lattices.items():
        members = [p for p in patterns if p.class_ == cls]
        if all(_inside(p, spec.box) for p in members):
            continue
        box = _grown_box(spec, members)
        specs[cls] = dataclasses.replace(spec, box=box)
        grown[cls] = (spec.box, box)
    actions: dict[tuple[str, str, str], np.ndarray] = {}
    folds, refitted = [], []
    residual = 0.0
    for cls in grown:
        old_spec, new_spec = au_bank.lattices[cls], specs[cls]
        for inst in old_spec.instances:
            old, new = old_spec.lattice(inst), new_spec.lattice(inst)
            old_grid, new_grid = _grid(old.box, _CHECK, _CHECK), _grid(new.box, _CHECK, _CHECK)
            T, err = reexpress(old, new)
            C: np.ndarray | None = None  # the clamped refit, made when an action needs it
            check = _grid(old.box, 4 * old.degree[0] + 5, 4 * old.degree[1] + 5)
            for au in au_bank.names:
                if cls not in au_bank.classes_moved(au):
                    continue
                D = au_bank.displacement(au, cls, inst)
                if not np.any(D):
                    continue
                dP = D * np.array(old_spec.size)
                dP_new = (T @ dP.reshape(-1, 2)).reshape(dP.shape)
                residual = max(residual, err * float(np.abs(dP).max()))
                actions[(au, cls, inst)] = dP_new / np.array(new_spec.size)
                det_new = float(new.jacobian_det(new_grid, dP_new).min())
                det_old = float(old.jacobian_det(old_grid, dP).min())
                if not det_new <= 0 < det_old:
                    continue
                C = clamped_refit(old, new) if C is None else C
                dP_fit = (C @ dP.reshape(-1, 2)).reshape(dP.shape)
                det_fit = float(new.jacobian_det(new_grid, dP_fit).min())
                if det_fit > 0:
                    actions[(au, cls, inst)] = dP_fit / np.array(new_spec.size)
                    change = np.abs(new.deform(check, dP_fit) - old.deform(check, dP)).max()
                    refitted.append((au, cls, inst, float(change)))
                else:
                    folds.append((au, cls, inst, max(det_new, det_fit)))
    return LatticeGrowth(specs, grown, actions, residual, folds, refitted)
