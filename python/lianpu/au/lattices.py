"""The FFD lattice of each pattern class (``au_bank/lattices.toml``).

One lattice per pattern class (Cai & Yu §3.1): its box is the bounding box of *all* bank
patterns of the class, padded by ``pad`` canvas units, so that one action fits every
pattern of the class; its degree ``(l, m)`` says how finely the class moves (4 x 3 control
points, degree ``(3, 2)``, for the eye socket as in the paper); optional positive weights.

A ``right`` class (authored on the subject's right, X < 500) has two instances: the stored
lattice for the right patterns and its mirror image ``X -> 1000 - X`` for their mirrored
left copies. A ``centre`` class has one lattice whose box is symmetric about the midline
(``x0 + x1 == 1000``), so that a left action is the mirror of a right one within it.
The boxes are computed by :func:`compute_lattices` (``lianpu au-bank lattices``), stored,
and checked against the pattern bank by :func:`check_lattices`.

Pinned edges. Points outside a box do not move, and a Bernstein lattice moves the points on
its edge ``x = x0`` by its control column 0 alone (likewise the other edges), so a ring that
crosses the box edge jumps there unless that edge's control points stay still. ``pinned``
names the edges ``"x0"``, ``"y0"``, ``"x1"``, ``"y1"`` whose control points every action
leaves at rest (the AU bank refuses an action that moves them): the face's skin, hair and
contour cross the colour field's box at the ears, so its side edges are pinned and the
motion is continuous there (:meth:`LatticeSpec.free`).

Detail lattices. A Bernstein lattice's basis spans its whole box, so a class lattice cannot
follow a band a few units high (the upper lid under AU5) or a local pull (the dimple of
AU14) without moving the rest of the class. ``detail = {box, degree}`` adds a second,
finer lattice inside the class box; an action may move its *interior* control points
(``detail_dx``, ``detail_dy`` in the action files), never its edge ones, so the detail
motion is zero on and outside the detail box's edges and the class's motion
(class lattice plus detail lattice) stays continuous. Inside the detail box the sum is one
polynomial of the detail box: the class lattice restricted to the box
(:func:`bernstein_restriction`) plus the detail, both at the higher degree
(:meth:`LatticeSpec.composite`), which is what the rig binds the points there to.
"""

from __future__ import annotations

import dataclasses
import math
import os
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from lianpu._kernels import Lattice, accumulate
from lianpu._util.toml import check_fields, read_toml
from lianpu._util.validate import is_int, is_number
from lianpu.bank.schema import CLASSES, MIDLINE
from lianpu.errors import AUBankError, PatternError

__all__ = [
    "DEFAULT_DEGREES",
    "DEFAULT_PAD",
    "INSTANCES",
    "DetailSpec",
    "InstanceMotion",
    "LatticeSpec",
    "bernstein_restriction",
    "check_lattices",
    "compute_lattices",
    "format_lattices",
    "load_lattices",
]

#: The instances of a class lattice: ``right`` and ``left`` for bilateral classes,
#: ``centre`` for the midline ones.
INSTANCES: tuple[str, ...] = ("right", "left", "centre")

#: Degrees ``(l, m)`` per class, chosen by how much and how locally the class moves (the
#: large classes finer since the actions were fitted to measured faces, whose motions are
#: local; the eye socket keeps the paper's 4 x 3).
#: Midline classes have an even ``l`` so that a control column sits on the midline.
DEFAULT_DEGREES: dict[str, tuple[int, int]] = {
    "field": (8, 10),
    "brow_ground": (5, 4),
    "eye_ground": (5, 4),
    "nose_ground": (6, 7),
    "brow": (7, 4),
    "socket": (3, 2),
    "forehead": (2, 4),
    "nose": (6, 4),
    "mouth_corner": (3, 3),
    "cheek": (3, 3),
    "eyeball": (3, 2),
    "pupil": (2, 2),
    "lid": (3, 2),
    "teeth": (4, 2),
    "interior": (6, 4),
}

#: Padding of the boxes around the patterns, canvas units.
DEFAULT_PAD = 8.0

_FIELDS = {"side", "degree", "pad", "box", "weights", "pinned", "detail"}
#: The edges of a box that can be pinned, in (x0, y0, x1, y1) order.
EDGES = ("x0", "y0", "x1", "y1")


def bernstein_restriction(n: int, a: float, b: float, degree: int) -> np.ndarray:
    """The Bernstein coefficients of a polynomial restricted to ``[a, b]``, degree raised.

    A polynomial of degree ``n`` on ``[0, 1]`` with Bernstein coefficients ``c`` is, on the
    sub-interval ``[a, b]`` reparametrised to ``[0, 1]``, the polynomial of degree
    ``degree >= n`` with coefficients ``M @ c`` (subdivision and degree elevation are exact,
    so ``M`` is found by interpolation at ``degree + 1`` points).

    Parameters
    ----------
    n : int
        Degree of the polynomial.
    a, b : float
        The sub-interval, ``0 <= a < b <= 1``.
    degree : int
        Degree of the result, at least ``n``.

    Returns
    -------
    ndarray of shape (degree + 1, n + 1)
        ``M``.

    Examples
    --------
    >>> bernstein_restriction(1, 0.0, 0.5, 1).tolist()   # a line on its left half
    [[1.0, 0.0], [0.5, 0.5]]
    """
    s = np.linspace(0.0, 1.0, degree + 1)
    return np.linalg.solve(_bernstein(degree, s), _bernstein(n, a + s * (b - a)))


def _bernstein(n: int, t: np.ndarray) -> np.ndarray:
    """``B[k, i] = C(n, i) t_k^i (1 - t_k)^(n - i)``."""
    i = np.arange(n + 1)
    binom = np.array([math.comb(n, k) for k in i], dtype=np.float64)
    return binom * t[:, None] ** i * (1.0 - t[:, None]) ** (n - i)


def _net_shape(self) -> tuple[int, int]:
    """``(l+1, m+1)``."""
    return (self.degree[0] + 1, self.degree[1] + 1)


def _box_size(self) -> tuple[float, float]:
    """``(W, H)`` of the box, canvas units."""
    x0, y0, x1, y1 = self.box
    return (x1 - x0, y1 - y0)


@dataclasses.dataclass(frozen=True, eq=False)
class DetailSpec:
    """A class's detail lattice (module notes): a finer lattice inside the class box.

    Attributes
    ----------
    box : tuple of 4 floats
        ``(x0, y0, x1, y1)`` in the authored instance's frame, inside the class box, canvas
        units.
    degree : tuple of 2 ints
        ``(l, m)``, at least 2 each (an edge-pinned lattice of degree 1 cannot move).
    """

    box: tuple[float, float, float, float]
    degree: tuple[int, int]
    shape = property(_net_shape)
    size = property(_box_size)

    def free(self) -> np.ndarray:
        """Which control points an action may move: the interior ones ``(l+1, m+1)`` bool."""
        free = np.zeros(self.shape, bool)
        free[1:-1, 1:-1] = True
        return free


@dataclasses.dataclass(frozen=True, eq=False)
class LatticeSpec:
    """The lattice of one pattern class.

    Attributes
    ----------
    class_ : str
        Pattern class (a folder name of the bank, e.g. ``"socket"``).
    side : str
        ``"right"`` (two mirrored instances) or ``"centre"`` (one, symmetric box).
    degree : tuple of 2 ints
        ``(l, m)``; ``(l+1) x (m+1)`` control points.
    box : tuple of 4 floats
        ``(x0, y0, x1, y1)`` of the authored (right or centre) instance, canvas units.
    pad : float
        Units of padding around the union of the class's patterns when it was computed.
    weights : ndarray of shape (l+1, m+1) or None
        Positive weights; all ones when None.
    pinned : tuple of str
        Box edges (of :data:`EDGES`) whose control points no action moves (see the module
        notes); a centre class pins ``x0`` and ``x1`` together.
    detail : DetailSpec or None
        The detail lattice inside the box (module notes), or None.
    """

    class_: str
    side: str
    degree: tuple[int, int]
    box: tuple[float, float, float, float]
    pad: float = DEFAULT_PAD
    weights: np.ndarray | None = None
    pinned: tuple[str, ...] = ()
    detail: DetailSpec | None = None
    shape = property(_net_shape)
    size = property(_box_size)

    def free(self, instance: str | None = None) -> np.ndarray:
        """Which control points of an instance's lattice actions may move, ``(l+1, m+1)`` bool.

        All but the pinned edges' (module notes).

        Parameters
        ----------
        instance : str, optional
            ``"right"``, ``"left"`` or ``"centre"`` (the authored one by default); the left
            instance's are the mirror image (rows reversed), as its box and weights are
            (:meth:`lattice`).

        Examples
        --------
        >>> spec = LatticeSpec("field", "centre", (2, 1), (0.0, 0.0, 1000.0, 10.0),
        ...                    pinned=("x0", "x1"))
        >>> spec.free().astype(int).tolist()
        [[0, 0], [1, 1], [0, 0]]
        """
        free = np.ones(self.shape, bool)
        for edge in self.pinned:
            if edge == "x0":
                free[0] = False
            elif edge == "x1":
                free[-1] = False
            elif edge == "y0":
                free[:, 0] = False
            else:
                free[:, -1] = False
        return free[::-1].copy() if (instance or self.instances[0]) == "left" else free

    @property
    def instances(self) -> tuple[str, ...]:
        """``("right", "left")`` or ``("centre",)``."""
        return ("right", "left") if self.side == "right" else ("centre",)

    def instance_box(self, instance: str) -> tuple[float, float, float, float]:
        """The box of one instance: the left one is the mirror image of the right one.

        Parameters
        ----------
        instance : str
            ``"right"``, ``"left"`` or ``"centre"``.

        Returns
        -------
        tuple of 4 floats
            ``(x0, y0, x1, y1)``, canvas units.
        """
        return self._mirrored(self.box, instance)

    def lattice(self, instance: str | None = None) -> Lattice:
        """The :class:`lianpu.Lattice` of one instance (the authored one by default).

        Parameters
        ----------
        instance : str, optional
            ``"right"``, ``"left"`` or ``"centre"``.

        Returns
        -------
        Lattice
            Mirrored box and weights for ``"left"``.
        """
        instance = instance or self.instances[0]
        w = self.weights
        if w is not None and instance == "left":
            w = w[::-1].copy()
        return Lattice(self.instance_box(instance), self.degree, w)

    def detail_lattice(self, instance: str | None = None) -> Lattice | None:
        """The detail lattice of one instance (mirrored for ``"left"``), or None."""
        if self.detail is None:
            return None
        return Lattice(self._mirrored(self.detail.box, instance or self.instances[0]),
                       self.detail.degree)

    def composite(self, instance: str | None = None) -> tuple[Lattice, np.ndarray,
                                                              np.ndarray] | None:
        """The class's motion inside the detail box as one lattice (module notes).

        Returns
        -------
        lattice : Lattice
            The detail box of the instance, degree ``max`` of the two lattices' per axis.
        from_class : ndarray of shape (L+1, M+1, l+1, m+1)
            The composite's control displacements per class-lattice control displacement
            (both absolute): the class lattice restricted to the detail box.
        from_detail : ndarray of shape (L+1, M+1, ld+1, md+1)
            The same per detail-lattice control displacement: degree elevation.

        None without a detail lattice. Needs unit weights (a rational lattice does not
        restrict to a polynomial one).
        """
        if self.detail is None:
            return None
        instance = instance or self.instances[0]
        bx0, by0, bx1, by1 = self.instance_box(instance)
        dx0, dy0, dx1, dy1 = self._mirrored(self.detail.box, instance)
        (l, m), (ld, md) = self.degree, self.detail.degree
        L, M = max(l, ld), max(m, md)
        W, H = bx1 - bx0, by1 - by0
        rx = bernstein_restriction(l, (dx0 - bx0) / W, (dx1 - bx0) / W, L)
        ry = bernstein_restriction(m, (dy0 - by0) / H, (dy1 - by0) / H, M)
        ex = bernstein_restriction(ld, 0.0, 1.0, L)
        ey = bernstein_restriction(md, 0.0, 1.0, M)
        return (Lattice((dx0, dy0, dx1, dy1), (L, M)), np.einsum("Ii,Jj->IJij", rx, ry),
                np.einsum("Ii,Jj->IJij", ex, ey))

    def _mirrored(self, box, instance: str) -> tuple[float, float, float, float]:
        self._check_instance(instance)
        x0, y0, x1, y1 = box
        return (2.0 * MIDLINE - x1, y0, 2.0 * MIDLINE - x0, y1) if instance == "left" else box

    def _check_instance(self, instance: str) -> None:
        if instance not in self.instances:
            raise AUBankError(f"class {self.class_!r}: instance: expected one of "
                              f"{list(self.instances)}, got {instance!r}")


def compute_lattices(pattern_bank, previous: Mapping[str, LatticeSpec] | None = None,
                     *, pad: float = DEFAULT_PAD) -> dict[str, LatticeSpec]:
    """The lattice of every class of a pattern bank, boxes computed from its patterns.

    Parameters
    ----------
    pattern_bank : PatternBank
        The bank whose patterns the boxes must hold.
    previous : mapping of str to LatticeSpec, optional
        Stored lattices: their degree, padding and weights are kept (only the box is
        recomputed).
    pad : float, default 8.0
        Padding of new classes, canvas units.

    Returns
    -------
    dict of str to LatticeSpec
        By class, in the order of :data:`lianpu.bank.schema.CLASSES`.
    """
    previous = previous or {}
    present = pattern_bank.classes()
    out: dict[str, LatticeSpec] = {}
    for cls in CLASSES:
        if cls not in present:
            continue
        old = previous.get(cls)
        p = old.pad if old is not None else pad
        x0, y0, x1, y1 = pattern_bank.class_box(cls)
        sides = {pattern_bank.pattern(k).side for k in present[cls]}
        side = "centre" if sides == {"centre"} else "right"
        if side == "right" and "centre" in sides:
            raise PatternError(f"class {cls!r}: mixes right and centre patterns; one lattice "
                               "box cannot hold both")
        x0, y0, x1, y1 = (math.floor(x0 - p), math.floor(y0 - p), math.ceil(x1 + p),
                          math.ceil(y1 + p))
        if side == "centre":
            half = max(MIDLINE - x0, x1 - MIDLINE)
            x0, x1 = MIDLINE - half, MIDLINE + half
        degree = old.degree if old is not None else DEFAULT_DEGREES.get(cls, (3, 3))
        weights = old.weights if old is not None else None
        pinned = old.pinned if old is not None else ()
        detail = old.detail if old is not None else None
        out[cls] = LatticeSpec(cls, side, degree, (float(x0), float(y0), float(x1),
                                                   float(y1)), p, weights, pinned, detail)
    return out


class InstanceMotion:
    """One class instance's motion under every AU: its lattice and its detail lattice.

    AU ``a`` moves a point ``p`` by ``R(p) @ dP[a] + Rd(p) @ dPd[a]`` canvas units: ``R``
    the class lattice's Bernstein weights, ``Rd`` the detail lattice's (zero outside its
    box), ``dP`` and ``dPd`` their absolute control displacements. Linear in the stacked
    displacements, so :meth:`weights_matrix` and :meth:`absolute` serve every consumer that
    evaluates a lattice's motion (the rig's certified flattening, the coupling); the rig
    binds points by :meth:`sets`.

    Parameters
    ----------
    spec : LatticeSpec
        The class.
    instance : str
        ``"right"``, ``"left"`` or ``"centre"``.
    stack : ndarray of shape (A, l+1, m+1, 2)
        Relative displacements of the class lattice (:meth:`lianpu.AUBank.stack`).
    detail_stack : ndarray of shape (A, ld+1, md+1, 2) or None
        Relative to the detail box (:meth:`lianpu.AUBank.detail_stack`); None without one.

    Examples
    --------
    >>> from lianpu import AUBank
    >>> m = AUBank().motion("socket", "right")
    >>> m.weights_matrix(np.array([[300.0, 560.0]])).shape[1] == m.absolute().shape[1]
    True
    """

    def __init__(self, spec: LatticeSpec, instance: str, stack: np.ndarray,
                 detail_stack: np.ndarray | None):
        self.spec, self.instance = spec, instance
        self.lattice = spec.lattice(instance)
        self.stack = stack
        composite = spec.composite(instance) if detail_stack is not None else None
        self.detail = None if composite is None else spec.detail_lattice(instance)
        self.detail_stack = None if composite is None else detail_stack
        self._composite = composite
        self._sets = [(self.lattice, stack)]
        self._detail_size = None
        if composite is not None and detail_stack is not None:
            # the composite's stack, computed once: the rig binds with it, the checks read it
            x0, y0, x1, y1 = composite[0].box
            self._detail_size = np.array([x1 - x0, y1 - y0])
            absolute = self._compose(stack * np.array(spec.size), detail_stack * self._detail_size)
            self._sets.append((composite[0], absolute / self._detail_size))

    @property
    def box(self) -> tuple[float, float, float, float]:
        """The class lattice's box (the detail box is inside it), canvas units."""
        return self.lattice.box

    def weights_matrix(self, points: np.ndarray) -> np.ndarray:
        """``[R | Rd]`` at ``points`` ``(N, K + Kd)``: both lattices' weights side by side."""
        R = self.lattice.weights_matrix(points)
        if self.detail is None:
            return R
        return np.hstack([R, self.detail.weights_matrix(points)])

    def absolute(self) -> np.ndarray:
        """``[dP; dPd]`` ``(A, K + Kd, 2)``: both stacks, absolute (canvas units)."""
        A = len(self.stack)
        out = (self.stack * np.array(self.spec.size)).reshape(A, -1, 2)
        if self.detail_stack is None or self._detail_size is None:
            return out
        d = (self.detail_stack * self._detail_size).reshape(A, -1, 2)
        return np.concatenate([out, d], axis=1)

    def accumulated(self, alpha: np.ndarray) -> np.ndarray:
        """The class lattice's displacements for intensities ``alpha`` ``(A,)``, canvas units.

        Eq. 3 of the design (the core's ``accumulate``), as :meth:`deform` takes them.
        """
        return np.asarray(accumulate(self.stack, alpha, self.spec.size))

    def accumulated_detail(self, alpha: np.ndarray) -> np.ndarray | None:
        """As :meth:`accumulated`, for the detail lattice; None without one."""
        if self.detail_stack is None or self._detail_size is None:
            return None
        return np.asarray(accumulate(self.detail_stack, alpha, tuple(self._detail_size)))

    def motion(self, points: np.ndarray) -> np.ndarray:
        """Every AU's displacement of ``points`` ``(A, N, 2)``, canvas units."""
        return self.weights_matrix(points) @ self.absolute()

    def in_detail(self, points: np.ndarray) -> np.ndarray:
        """Which points the detail lattice moves (inside its box) ``(N,)`` bool."""
        if self.detail is None:
            return np.zeros(len(points), bool)
        x0, y0, x1, y1 = self.detail.box
        return ((points[:, 0] >= x0) & (points[:, 0] <= x1) & (points[:, 1] >= y0)
                & (points[:, 1] <= y1))

    def runs(self, points: np.ndarray) -> list[tuple[int, int, bool]]:
        """``(start, stop, inside)`` runs of consecutive points in and out of the detail box.

        The rig binds those inside to the composite lattice, the others to the class lattice.
        """
        inside = self.in_detail(points)
        cuts = [0, *(np.flatnonzero(np.diff(inside)) + 1), len(points)]
        return [(int(a), int(b), bool(inside[a])) for a, b in zip(cuts, cuts[1:], strict=False)
                if b > a]

    def deform(self, points: np.ndarray, dP: np.ndarray,
               dPd: np.ndarray | None = None) -> np.ndarray:
        """``points`` moved by accumulated displacements ``(N, 2)``, canvas units.

        ``dP`` ``(l+1, m+1, 2)`` of the class lattice and ``dPd`` ``(ld+1, md+1, 2)`` of
        the detail lattice, absolute (:meth:`lianpu.MakeupRig.displacements`).
        """
        points = np.ascontiguousarray(points, dtype=np.float64)
        out = self.lattice.deform(points, dP)
        if self.detail is not None and dPd is not None:
            out += self.detail.weights_matrix(points) @ dPd.reshape(-1, 2)
        return out

    def _compose(self, dP: np.ndarray, dPd: np.ndarray) -> np.ndarray:
        """The composite's absolute displacements for those of the two lattices.

        Any leading axes (one per AU, say) are kept.
        """
        if self._composite is None:
            raise AUBankError(f"class {self.spec.class_!r}: no detail lattice")
        _, from_class, from_detail = self._composite
        return (np.einsum("IJij,...ijc->...IJc", from_class, dP)
                + np.einsum("IJij,...ijc->...IJc", from_detail, dPd))

    def composite_displacement(self, dP: np.ndarray, dPd: np.ndarray) -> tuple[Lattice,
                                                                             np.ndarray]:
        """The composite lattice and its absolute displacements for ``dP`` and ``dPd``.

        :meth:`LatticeSpec.composite` for accumulated displacements (as :meth:`deform`).
        """
        return self._sets[-1][0], self._compose(dP, dPd)

    def jacobian_det(self, points: np.ndarray, alpha: np.ndarray) -> np.ndarray:
        """The Jacobian determinant of ``x -> x + motion`` at ``points`` ``(N,)``.

        ``alpha`` ``(A,)`` are the AUs' intensities; inside the detail box the composite
        lattice is differentiated (the motion has a kink on the detail box's edges, where
        either side's value is returned).
        """
        points = np.ascontiguousarray(points, dtype=np.float64)
        out = np.empty(len(points))
        inside = self.in_detail(points)
        for (lattice, rel), sel in zip(self._sets, (~inside, inside), strict=False):
            x0, y0, x1, y1 = lattice.box
            if sel.any():
                out[sel] = lattice.jacobian_det(
                    points[sel], np.tensordot(alpha, rel, 1) * np.array([x1 - x0, y1 - y0]))
        return out

    def grid(self, n: int = 41) -> np.ndarray:
        """``n x n`` points over the class box, and as many over the detail box ``(K, 2)``."""
        boxes = [self.box] + ([] if self.detail is None else [self.detail.box])
        out = []
        for x0, y0, x1, y1 in boxes:
            g = np.stack(np.meshgrid(np.linspace(x0, x1, n), np.linspace(y0, y1, n)), -1)
            out.append(g.reshape(-1, 2))
        return np.concatenate(out)

    def sets(self) -> list[tuple[Lattice, np.ndarray]]:
        """``(lattice, relative stack)`` pairs for :class:`lianpu.Rig`.

        The class lattice, then, with a detail lattice, the composite that moves the points
        inside the detail box (:meth:`LatticeSpec.composite`) exactly as the two lattices
        together.
        """
        return list(self._sets)


def format_lattices(specs: Mapping[str, LatticeSpec]) -> str:
    """``lattices.toml`` text for some lattices.

    Parameters
    ----------
    specs : mapping of str to LatticeSpec
        By class.

    Returns
    -------
    str
        The TOML document, one table per class.
    """
    lines = [
        "# The FFD lattice of every pattern class (Cai & Yu §3.1). Written by",
        "# `lianpu au-bank lattices`, which recomputes the boxes from the pattern bank and keeps",
        "# degree, pad and weights; edit those here. box = [x0, y0, x1, y1] canvas units: the",
        "# bounding box of every bank pattern of the class, padded by `pad` (centre classes:",
        "# widened to be symmetric about X = 500). side = right: the left instance is the mirror",
        "# image X -> 1000 - X. degree = [l, m]: (l+1) x (m+1) control points. weights: optional",
        "# (l+1) rows of (m+1) positive numbers. pinned: optional box edges (\"x0\", \"y0\",",
        "# \"x1\", \"y1\") whose control points no action moves, for the rings that cross them.",
        "#",
        "# The field's side edges are pinned: the face's skin, hair and contour (bound to the",
        "# field lattice) cross its box at the ears, and points outside a box do not move, so an",
        "# edge whose control points moved would cut those rings with a jump (up to 12 units",
        "# under the presets). Pinning the outer control columns makes the motion continuous",
        "# across x0 and x1; the box keeps the patterns' extent (grown to the canvas, the same",
        "# control net would be spread over the ears and the face would move more coarsely).",
        "# The authoring tools fit pinned edges (au_bank/authoring); the AU bank checks them.",
        "#",
        "# detail = { box, degree }: a finer lattice inside the class box whose interior control",
        "# points an action may move too (detail_dx, detail_dy), its edge ones never, for motions",
        "# too local for the class lattice's basis: the upper lid's band under AU5 (the brow",
        "# ground, eye ground and socket) and the pulls at the mouth of AU14 and AU28 (the field).",
        "",
    ]
    for cls, s in specs.items():
        lines += [f"[{cls}]", f'side = "{s.side}"', f"degree = [{s.degree[0]}, {s.degree[1]}]",
                  f"pad = {s.pad:g}", "box = [" + ", ".join(f"{v:g}" for v in s.box) + "]"]
        if s.weights is not None:
            rows = ", ".join("[" + ", ".join(f"{w:g}" for w in row) + "]" for row in s.weights)
            lines.append(f"weights = [{rows}]")
        if s.pinned:
            lines.append("pinned = [" + ", ".join(f'"{e}"' for e in s.pinned) + "]")
        if s.detail is not None:
            lines.append("detail = { box = [" + ", ".join(f"{v:g}" for v in s.detail.box)
                         + f"], degree = [{s.detail.degree[0]}, {s.detail.degree[1]}] }}")
        lines.append("")
    return "\n".join(lines)


def _number(v, where: str) -> float:
    if not is_number(v) or not math.isfinite(v):
        raise AUBankError(f"{where}: expected a finite number, got {v!r}")
    return float(v)


def load_lattices(path: str | os.PathLike) -> dict[str, LatticeSpec]:
    """Read and validate ``lattices.toml``.

    Parameters
    ----------
    path : path-like
        The file.

    Returns
    -------
    dict of str to LatticeSpec
        By class.

    Raises
    ------
    AUBankError
        Unknown class or field, a missing field, a degree outside 1..12, a box that is not
        finite or has no area, a centre box that is not symmetric, non-positive weights, an
        unknown or one-sided (centre class) pinned edge. The
        message names the file and the field.
    """
    path = Path(path)
    doc = read_toml(path, error=AUBankError)
    out: dict[str, LatticeSpec] = {}
    for cls, table in doc.items():
        where = f"{path}: [{cls}]"
        if cls not in CLASSES:
            raise AUBankError(f"{where}: unknown class: expected one of {sorted(CLASSES)}")
        if not isinstance(table, dict):
            raise AUBankError(f"{where}: expected a table, got {table!r}")
        check_fields(table, where, _FIELDS, ("side", "degree", "box"), AUBankError)
        side = table["side"]
        if side not in ("right", "centre"):
            raise AUBankError(f"{where}.side: expected 'right' or 'centre', got {side!r}")
        deg = table["degree"]
        if (not isinstance(deg, list) or len(deg) != 2
                or not all(is_int(d) and 1 <= d <= 12
                           for d in deg)):
            raise AUBankError(f"{where}.degree: expected [l, m], integers 1..12, got {deg!r}")
        box = table["box"]
        if not isinstance(box, list) or len(box) != 4:
            raise AUBankError(f"{where}.box: expected [x0, y0, x1, y1], got {box!r}")
        box = tuple(_number(v, f"{where}.box") for v in box)
        if not (box[2] > box[0] and box[3] > box[1]):
            raise AUBankError(f"{where}.box: expected x1 > x0 and y1 > y0, got {list(box)}")
        if side == "centre" and box[0] + box[2] != 2.0 * MIDLINE:
            raise AUBankError(f"{where}.box: a centre class needs a box symmetric about "
                              f"X = {MIDLINE:g} (x0 + x1 = {2 * MIDLINE:g}), got {list(box)}")
        pad = _number(table.get("pad", DEFAULT_PAD), f"{where}.pad")
        weights = None
        if "weights" in table:
            try:
                weights = np.array(table["weights"], dtype=np.float64)
            except (TypeError, ValueError):
                raise AUBankError(f"{where}.weights: expected rows of numbers") from None
            shape = (deg[0] + 1, deg[1] + 1)
            if weights.shape != shape:
                raise AUBankError(f"{where}.weights: expected {shape[0]} rows of {shape[1]}, "
                                  f"got shape {weights.shape}")
            if not np.all(np.isfinite(weights)) or np.any(weights <= 0):
                raise AUBankError(f"{where}.weights: expected finite positive numbers")
            if side == "centre" and not np.array_equal(weights, weights[::-1]):
                raise AUBankError(f"{where}.weights: a centre class needs weights symmetric "
                                  "about the midline (row i equal to row l - i)")
        pinned = table.get("pinned", [])
        if (not isinstance(pinned, list) or any(e not in EDGES for e in pinned)
                or len(set(pinned)) != len(pinned)):
            raise AUBankError(f"{where}.pinned: expected a list of distinct edges among "
                              f"{list(EDGES)}, got {pinned!r}")
        if side == "centre" and ("x0" in pinned) != ("x1" in pinned):
            raise AUBankError(f"{where}.pinned: a centre class pins x0 and x1 together (its "
                              f"actions are mirror symmetric), got {pinned!r}")
        pinned = tuple(e for e in EDGES if e in pinned)
        detail = _detail(table.get("detail"), f"{where}.detail", side, box, weights)
        out[cls] = LatticeSpec(cls, side, (deg[0], deg[1]), box, pad, weights, pinned, detail)
    return out


def _detail(table, where: str, side: str, box, weights) -> DetailSpec | None:
    if table is None:
        return None
    if not isinstance(table, dict):
        raise AUBankError(f"{where}: expected a table {{box = [x0, y0, x1, y1], degree = "
                          f"[l, m]}}, got {table!r}")
    check_fields(table, where, {"box", "degree"}, ("box", "degree"), AUBankError)
    deg = table["degree"]
    if (not isinstance(deg, list) or len(deg) != 2
            or not all(is_int(d) and 2 <= d <= 12 for d in deg)):
        raise AUBankError(f"{where}.degree: expected [l, m], integers 2..12 (its edge control "
                          f"points stay still), got {deg!r}")
    d = table["box"]
    if not isinstance(d, list) or len(d) != 4:
        raise AUBankError(f"{where}.box: expected [x0, y0, x1, y1], got {d!r}")
    d = tuple(_number(v, f"{where}.box") for v in d)
    if not (box[0] <= d[0] < d[2] <= box[2] and box[1] <= d[1] < d[3] <= box[3]):
        raise AUBankError(f"{where}.box: expected a box with area inside the class box "
                          f"{list(box)}, got {list(d)}")
    if side == "centre" and (d[0] + d[2] != 2.0 * MIDLINE or deg[0] % 2):
        raise AUBankError(f"{where}: a centre class needs a detail box symmetric about X = "
                          f"{MIDLINE:g} and an even degree l, got box {list(d)}, degree {deg}")
    if weights is not None:
        raise AUBankError(f"{where}: a class with weights cannot have a detail lattice (a "
                          "rational lattice does not restrict to a polynomial one)")
    return DetailSpec(d, (deg[0], deg[1]))


def check_lattices(specs: Mapping[str, LatticeSpec], pattern_bank) -> list[str]:
    """Every problem between stored lattices and a pattern bank.

    Parameters
    ----------
    specs : mapping of str to LatticeSpec
        The lattices.
    pattern_bank : PatternBank
        The bank.

    Returns
    -------
    list of str
        One message per class without a lattice, pattern outside its class's box, or side
        mismatch; empty when they agree.
    """
    problems = []
    for cls, keys in pattern_bank.classes().items():
        spec = specs.get(cls)
        if spec is None:
            problems.append(f"class {cls!r}: no lattice (run `lianpu au-bank lattices`)")
            continue
        x0, y0, x1, y1 = spec.box
        for key in keys:
            p = pattern_bank.pattern(key)
            if (p.side == "centre") != (spec.side == "centre"):
                problems.append(f"{key}: side {p.side!r} on a {spec.side} lattice")
            bx0, by0, bx1, by1 = p.right_bounds
            if bx0 < x0 or by0 < y0 or bx1 > x1 or by1 > y1:
                problems.append(
                    f"{key}: outside the {cls} lattice box {list(spec.box)}: its bounds are "
                    f"[{bx0:.1f}, {by0:.1f}, {bx1:.1f}, {by1:.1f}] (run `lianpu au-bank "
                    "lattices`)")
    return problems
