"""Growing the class lattices that imported patterns leave, and carrying every action over.

A class lattice's box holds every bank pattern of the class; points outside it do not
move, so an imported pattern that sticks out would tear under an expression. Such a
class gets a box grown to hold the new patterns (padded like the others, kept symmetric
about the midline for a centre class), and each of its actions is re-expressed on the
grown lattice.

Re-expressing is exact for lattices without weights: an FFD displacement field on a box is
a tensor polynomial of degree ``(l, m)`` (Bernstein basis, Cai & Yu eq. 2), and a larger box
of the same degree spans the same polynomials, so the new control displacements that give
the same field are found by least squares on a grid of ``3(l+1) x 3(m+1)`` points of the old
box (the residual, reported, is round-off). Inside the old box every pattern moves as
before; the grown margin continues the same polynomial. Each action is then re-checked at
full intensity: the Jacobian determinant of the deformation on a 41 x 41 grid of the grown
box must stay positive (no fold). An action that folds there, and did not on its old box,
no longer fits, and the report names it.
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

__all__ = ["LatticeGrowth", "grow_lattices", "reexpress"]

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
    """

    lattices: dict[str, LatticeSpec]
    grown: dict[str, tuple[tuple[float, ...], tuple[float, ...]]]
    actions: dict[tuple[str, str, str], np.ndarray]
    residual: float = 0.0
    folds: list[tuple[str, str, str, float]] = dataclasses.field(default_factory=list)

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
        if self.folds:
            out += [f"action {au} on {cls} ({inst}) no longer fits: it folds on the grown box "
                    f"at full intensity (least Jacobian determinant {det:.3f})"
                    for au, cls, inst, det in self.folds]
        else:
            out.append("every action re-checked: none folds on the grown boxes at full "
                       "intensity")
        return out


def _grid(box, nx: int, ny: int) -> np.ndarray:
    x0, y0, x1, y1 = box
    xs, ys = np.meshgrid(np.linspace(x0, x1, nx), np.linspace(y0, y1, ny), indexing="ij")
    return np.stack([xs.ravel(), ys.ravel()], axis=1)


def reexpress(old: Lattice, new: Lattice, dP: np.ndarray) -> tuple[np.ndarray, float]:
    """Absolute control displacements on ``new`` giving ``dP``'s field on ``old``'s box.

    Parameters
    ----------
    old, new : Lattice
        Lattices of one degree; ``new``'s box holds ``old``'s.
    dP : ndarray of shape (l+1, m+1, 2)
        Absolute control displacements on ``old``, canvas units.

    Returns
    -------
    (ndarray of shape (l+1, m+1, 2), float)
        The displacements on ``new``, and the largest difference of the two fields on a
        check grid of the old box, canvas units.
    """
    l, m = old.degree
    fit = _grid(old.box, 3 * (l + 1), 3 * (m + 1))
    field = old.weights_matrix(fit) @ dP.reshape(-1, 2)
    sol, *_ = np.linalg.lstsq(new.weights_matrix(fit), field, rcond=None)
    check = _grid(old.box, 4 * l + 5, 4 * m + 5)
    err = old.weights_matrix(check) @ dP.reshape(-1, 2) - new.weights_matrix(check) @ sol
    return sol.reshape(dP.shape), float(np.abs(err).max())


def _grown_box(spec: LatticeSpec, members: Sequence[Pattern]):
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
    folds = []
    residual = 0.0
    for cls in grown:
        old_spec, new_spec = au_bank.lattices[cls], specs[cls]
        for inst in old_spec.instances:
            old, new = old_spec.lattice(inst), new_spec.lattice(inst)
            old_grid, new_grid = _grid(old.box, _CHECK, _CHECK), _grid(new.box, _CHECK, _CHECK)
            for au in au_bank.names:
                if cls not in au_bank.classes_moved(au):
                    continue
                D = au_bank.displacement(au, cls, inst)
                if not np.any(D):
                    continue
                dP = D * np.array(old_spec.size)
                dP_new, err = reexpress(old, new, dP)
                residual = max(residual, err)
                actions[(au, cls, inst)] = dP_new / np.array(new_spec.size)
                det_new = float(new.jacobian_det(new_grid, dP_new).min())
                det_old = float(old.jacobian_det(old_grid, dP).min())
                if det_new <= 0 < det_old:
                    folds.append((au, cls, inst, det_new))
    return LatticeGrowth(specs, grown, actions, residual, folds)
