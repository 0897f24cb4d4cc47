"""One pattern of the bank: a closed shape of cubic Béziers with its metadata.

A :class:`Pattern` is what one SVG file of ``patterns/<region>/<class>/<id>.svg`` holds
(``lianpu.bank.svgfile`` reads and validates it). Its geometry is one or more :class:`Shape` (one
per ``<path>`` element, each with its fill rule), each a tuple of closed sub-paths of cubic
segments ``(S, 4, 2)`` in face-canvas units (y down). Patterns are immutable; their arrays
are read-only.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import NamedTuple

import numpy as np

from lianpu._kernels import flatten_cubics
from lianpu.bank.schema import CLASSES, FILL_RULES, MIDLINE, MOTIONS, ROLES
from lianpu.errors import PatternError

__all__ = ["Pattern", "Shape", "cubic_bounds"]


def _frozen(a) -> np.ndarray:
    a = np.array(a, dtype=np.float64, order="C")
    a.flags.writeable = False
    return a


class Shape(NamedTuple):
    """The geometry of one ``<path>`` element.

    Attributes
    ----------
    subpaths : tuple of ndarray of shape (S, 4, 2)
        Closed sub-paths of cubic segments, canvas units; each ends exactly at its start.
    fill_rule : str
        ``"nonzero"`` or ``"evenodd"``.
    """

    subpaths: tuple[np.ndarray, ...]
    fill_rule: str = "nonzero"

    def mirrored(self) -> Shape:
        """The mirror image about the midline, ``X -> 1000 - X`` (computed exactly so)."""
        out = []
        for sub in self.subpaths:
            m = np.array(sub)
            m[..., 0] = 2.0 * MIDLINE - m[..., 0]
            out.append(_frozen(m))
        return Shape(tuple(out), self.fill_rule)

    def flatten(self, tol: float) -> list[np.ndarray]:
        """Each sub-path as a closed polyline ``(P, 2)`` within ``tol`` canvas units."""
        return [flatten_cubics(s, tol)[0] for s in self.subpaths]


def cubic_bounds(ctrl) -> tuple[float, float, float, float]:
    """Exact bounding box ``(x0, y0, x1, y1)`` of cubic Bézier segments.

    The extremes are taken at the segment ends and at the roots of the derivative, not
    at the control points, so the box is tight.

    Parameters
    ----------
    ctrl : array-like of shape (S, 4, 2)
        Control points, canvas units.

    Returns
    -------
    tuple of 4 floats
        ``(x0, y0, x1, y1)``, canvas units.

    Examples
    --------
    >>> cubic_bounds([[[0, 0], [0, 4], [4, 4], [4, 0]]])
    (0.0, 0.0, 4.0, 3.0)
    """
    c = np.asarray(ctrl, dtype=np.float64).reshape(-1, 4, 2)
    p0, p1, p2, p3 = c[:, 0], c[:, 1], c[:, 2], c[:, 3]
    # B'(t) / 3 = a t^2 + b t + k, per segment and axis.
    a = -p0 + 3.0 * p1 - 3.0 * p2 + p3
    b = 2.0 * (p0 - 2.0 * p1 + p2)
    k = p1 - p0
    scale = np.maximum(np.abs(c).max(axis=1), 1.0)
    quad = np.abs(a) > 1e-12 * scale
    with np.errstate(divide="ignore", invalid="ignore"):
        disc = b * b - 4.0 * a * k
        sq = np.sqrt(np.where(disc >= 0, disc, np.nan))
        t1 = np.where(quad, (-b + sq) / (2.0 * a), -k / b)
        t2 = np.where(quad, (-b - sq) / (2.0 * a), np.nan)
    ts = np.stack([np.zeros_like(t1), np.ones_like(t1), t1, t2], axis=-1)  # (S, 2, 4)
    ts = np.where(np.isfinite(ts) & (ts >= 0) & (ts <= 1), ts, 0.0)
    u = 1.0 - ts
    pts = (
        u**3 * p0[..., None]
        + 3 * u**2 * ts * p1[..., None]
        + 3 * u * ts**2 * p2[..., None]
        + ts**3 * p3[..., None]
    )
    lo, hi = pts.min(axis=(0, 2)), pts.max(axis=(0, 2))
    return (float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1]))


@dataclasses.dataclass(frozen=True, eq=False)
class Pattern:
    """A pattern of the bank: closed cubic shapes on the face canvas, with metadata.

    Attributes
    ----------
    id : str
        ASCII snake_case identifier, the file's stem (e.g. ``"bang_chui_mei"``).
    class_ : str
        Pattern class, what one FFD lattice deforms (e.g. ``"brow"``).
    region : str
        Region folder (e.g. ``"brow"``, ``"eye"``).
    layer : str
        Painting layer (``"field"``, ``"ground"``, ``"brow"``, ...).
    side : str
        ``"right"`` (authored on the subject's right, X < 500, mirrored for the left),
        ``"centre"``, or ``"left"``: a mirrored copy, or a pattern drawn on the subject's
        left only (X > 500, ``data-side="left"``), bound to the left lattice instance.
    role : str
        Colour role the makeup fills it with (``"main"``, ``"black"``, ...).
    name_zh, name_en : str
        Chinese and English names.
    shapes : tuple of Shape
        Geometry, one per ``<path>`` element, in painting order.
    source : str or None
        Credit of the reference painting or text.
    motion : str
        How expressions move it (:data:`MOTIONS`, ``data-motion``): ``"lattice"`` (the
        default: every point by its class's lattice) or ``"rigid"`` (the whole pattern by the
        best-fit similarity of that lattice motion, an emblem that must not squash).
    file : Path or None
        The file it was read from.
    """

    id: str
    class_: str
    region: str
    layer: str
    side: str
    role: str
    name_zh: str
    name_en: str
    shapes: tuple[Shape, ...]
    source: str | None = None
    file: Path | None = None
    motion: str = "lattice"

    def __post_init__(self):
        spec = CLASSES.get(self.class_)
        if spec is None:
            raise PatternError(f"pattern {self.id!r}: class: expected one of "
                               f"{sorted(CLASSES)}, got {self.class_!r}")
        if self.role not in ROLES:
            raise PatternError(f"pattern {self.id!r}: role: expected one of {list(ROLES)}, "
                               f"got {self.role!r}")
        if self.motion not in MOTIONS:
            raise PatternError(f"pattern {self.id!r}: motion: expected one of "
                               f"{list(MOTIONS)}, got {self.motion!r}")
        shapes = []
        for shape in self.shapes:
            if shape.fill_rule not in FILL_RULES:
                raise PatternError(f"pattern {self.id!r}: fill-rule: expected nonzero or "
                                   f"evenodd, got {shape.fill_rule!r}")
            subs = tuple(_frozen(s) for s in shape.subpaths)
            for s in subs:
                if s.ndim != 3 or s.shape[1:] != (4, 2) or len(s) == 0:
                    raise PatternError(f"pattern {self.id!r}: sub-path: expected shape "
                                       f"(S, 4, 2) with S >= 1, got {s.shape}")
            shapes.append(Shape(subs, shape.fill_rule))
        if not shapes or not any(s.subpaths for s in shapes):
            raise PatternError(f"pattern {self.id!r}: expected at least one sub-path, got none")
        object.__setattr__(self, "shapes", tuple(shapes))

    # -- naming ---------------------------------------------------------------------------
    @property
    def key(self) -> str:
        """``region/class/id``, as makeups name it."""
        return f"{self.region}/{self.class_}/{self.id}"

    @property
    def names(self) -> tuple[str, str]:
        """``(name_zh, name_en)``."""
        return (self.name_zh, self.name_en)

    @property
    def title(self) -> str:
        """``"中文名 English name"``, as in the file's ``<title>``."""
        return f"{self.name_zh} {self.name_en}"

    # -- geometry -------------------------------------------------------------------------
    @property
    def subpaths(self) -> tuple[np.ndarray, ...]:
        """Every sub-path of every shape, in order; each ``(S, 4, 2)``, canvas units."""
        return tuple(s for shape in self.shapes for s in shape.subpaths)

    @property
    def cubics(self) -> np.ndarray:
        """All cubic segments concatenated, ``(S_total, 4, 2)``, canvas units."""
        return np.concatenate(self.subpaths)

    @property
    def fill_rule(self) -> str | None:
        """The fill rule shared by every shape, or None when the shapes differ."""
        rules = {s.fill_rule for s in self.shapes}
        return rules.pop() if len(rules) == 1 else None

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        """Exact bounding box of the curves ``(x0, y0, x1, y1)``, canvas units."""
        return cubic_bounds(self.cubics)

    @property
    def right_bounds(self) -> tuple[float, float, float, float]:
        """:attr:`bounds` on the subject's right: mirrored for a ``left`` pattern.

        The box a class lattice's authored (right or centre) instance must hold.
        """
        x0, y0, x1, y1 = self.bounds
        if self.side == "left":
            return (2.0 * MIDLINE - x1, y0, 2.0 * MIDLINE - x0, y1)
        return (x0, y0, x1, y1)

    def mirrored(self) -> Pattern:
        """The mirror image about the face's midline.

        Every x coordinate becomes exactly ``1000 - X`` (one correctly rounded float64
        subtraction); y is untouched. A ``right`` pattern becomes ``left`` and vice versa;
        a ``centre`` pattern stays ``centre``. Mirroring reverses every sub-path's winding,
        which changes neither fill rule's result.

        Returns
        -------
        Pattern
            A new pattern with the same metadata.
        """
        side = {"right": "left", "left": "right"}.get(self.side, self.side)
        return dataclasses.replace(
            self, side=side, shapes=tuple(s.mirrored() for s in self.shapes)
        )

    def flatten(self, tol: float = 0.25) -> list[np.ndarray]:
        """Polylines of every sub-path, by :func:`lianpu.flatten_cubics`.

        Parameters
        ----------
        tol : float, default 0.25
            Largest distance between the curves and the polylines, canvas units.

        Returns
        -------
        list of ndarray of shape (P, 2)
            One closed polyline per sub-path (the closing edge is implicit), in the order of
            :attr:`subpaths`.
        """
        return [flatten_cubics(s, tol)[0] for s in self.subpaths]

    def __repr__(self) -> str:
        n = len(self.subpaths)
        return f"<Pattern {self.key} {self.title!r} side={self.side} role={self.role} " \
               f"{n} sub-path{'s' if n != 1 else ''}>"

    def _repr_svg_(self) -> str:
        from lianpu.bank.svgwrite import pattern_svg

        return pattern_svg(self, crop=True, width=320)
