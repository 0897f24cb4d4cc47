"""The one shape type of the project: a Drawing, an ordered list of filled shapes.

Everything that draws takes a :class:`Drawing`: the rasteriser, the SVG writer, the plots,
the bitmap baselines, the editor and the animation. A :class:`~lianpu.Makeup` gives one
(:meth:`~lianpu.Makeup.drawing`, its bank art as cubic sub-paths), and so does a
:class:`~lianpu.MakeupRig` for any expression (the deformed points as they come out of the
rig, polylines, never re-flattened or rebuilt into patterns).

A drawing is two things:

- its :class:`Layout`, what every frame of an animation shares: the groups (an SVG ``<g>``
  each: a makeup layer, the face, the hair), the shapes in painting order (an SVG ``<path>``
  each, with its fill, opacity and fill rule) and the rings of every shape, as offsets into
- its ``points``, one ``(N, 2)`` float64 array of canvas units (user units of ``view``):
  for a polyline drawing the vertices of every ring in turn (each ring closed implicitly),
  for a cubic drawing four points per cubic segment, ``(S, 4, 2)`` per ring, flattened.

So a frame is only a new points array over the same layout (:meth:`Drawing.with_points`),
and the frames of an animation are one ``(F, N, 2)`` array (:class:`Frames`).
"""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Iterator, Sequence

import numpy as np

from lianpu.errors import InputError

__all__ = ["FILL_RULES", "Drawing", "FilledShape", "Frames", "Group", "Layout"]

#: The SVG fill rules a shape can have.
FILL_RULES = ("nonzero", "evenodd")


@dataclasses.dataclass(frozen=True)
class Group:
    """A group of shapes drawn as one SVG ``<g>``: a makeup layer, the face, the hair.

    Attributes
    ----------
    id : str
        Unique within the drawing (the layer ids of :meth:`lianpu.Makeup.layer_id`).
    title : str
        Its ``<title>``: the pattern's names, or the Inkscape labels of an imported group.
    attrs : tuple of (str, str)
        Extra attributes of the ``<g>`` (``data-pattern``, ``data-role``, ...), in order.
    """

    id: str
    title: str = ""
    attrs: tuple[tuple[str, str], ...] = ()


@dataclasses.dataclass(frozen=True)
class FilledShape:
    """One filled shape of a drawing (an SVG ``<path>``), with its geometry.

    Attributes
    ----------
    id : str
        Unique within the drawing.
    label : str
        What the shape is, for people: the group's title, or the Inkscape layer and group
        labels leading to it, joined by ``/``.
    group : str
        The id of its :class:`Group`.
    fill : str
        ``"#rrggbb"``.
    opacity : float
        0..1.
    fill_rule : str
        ``"nonzero"`` or ``"evenodd"``.
    polylines : tuple of ndarray of shape (P, 2), or None
        The closed rings of a polyline drawing, canvas units.
    subpaths : tuple of ndarray of shape (S, 4, 2), or None
        The closed cubic sub-paths of a cubic drawing, canvas units.
    """

    id: str
    label: str
    group: str
    fill: str
    opacity: float
    fill_rule: str
    polylines: tuple[np.ndarray, ...] | None = None
    subpaths: tuple[np.ndarray, ...] | None = None


def _offsets(name: str, a, size: int) -> np.ndarray:
    a = np.ascontiguousarray(a, dtype=np.int64)
    if a.ndim != 1 or len(a) < 1 or a[0] != 0 or a[-1] != size or np.any(np.diff(a) < 0):
        raise InputError(f"{name}: expected non-decreasing offsets from 0 to {size}")
    a.setflags(write=False)
    return a


@dataclasses.dataclass(frozen=True, eq=False)
class Layout:
    """What the frames of a drawing share: groups, shapes and rings, not the points.

    Attributes
    ----------
    groups : tuple of Group
        In painting order.
    ids, labels, fills, fill_rules : tuple of str
        Per shape, as :class:`FilledShape`.
    shape_groups : ndarray of shape (K,), int64
        Index into :attr:`groups` of each shape (non-decreasing: groups are contiguous).
    opacities : ndarray of shape (K,), float64
        Per shape, 0..1.
    shape_rings : ndarray of shape (K + 1,), int64
        Shape ``k`` has the rings ``shape_rings[k]:shape_rings[k + 1]``.
    ring_starts : ndarray of shape (R + 1,), int64
        Ring ``r`` has the points ``ring_starts[r]:ring_starts[r + 1]``.
    cubic : bool
        The points are cubic segments (4 per segment) rather than polyline vertices.
    """

    groups: tuple[Group, ...]
    ids: tuple[str, ...]
    labels: tuple[str, ...]
    fills: tuple[str, ...]
    fill_rules: tuple[str, ...]
    shape_groups: np.ndarray
    opacities: np.ndarray
    shape_rings: np.ndarray
    ring_starts: np.ndarray
    cubic: bool

    def __post_init__(self):
        k = len(self.ids)
        if not (len(self.labels) == len(self.fills) == len(self.fill_rules) == k):
            raise InputError("layout: ids, labels, fills and fill_rules differ in length")
        bad = next((r for r in self.fill_rules if r not in FILL_RULES), None)
        if bad is not None:
            raise InputError(f"fill_rule: expected one of {FILL_RULES}, got {bad!r}")
        groups = np.ascontiguousarray(self.shape_groups, dtype=np.int64)
        if groups.shape != (k,) or (k and (groups.min() < 0 or groups.max() >= len(self.groups)
                                           or np.any(np.diff(groups) < 0))):
            raise InputError("shape_groups: expected one non-decreasing group index per shape")
        opacities = np.ascontiguousarray(self.opacities, dtype=np.float64)
        if opacities.shape != (k,) or not np.all((opacities >= 0) & (opacities <= 1)):
            raise InputError("opacities: expected one value in [0, 1] per shape")
        shape_rings = np.ascontiguousarray(self.shape_rings, dtype=np.int64)
        rings = int(shape_rings[-1]) if len(shape_rings) else 0
        for name, a in (("shape_groups", groups), ("opacities", opacities)):
            a.setflags(write=False)
            object.__setattr__(self, name, a)
        object.__setattr__(self, "shape_rings", _offsets("shape_rings", shape_rings, rings))
        if len(self.shape_rings) != k + 1:
            raise InputError(f"shape_rings: expected {k + 1} offsets, got {len(self.shape_rings)}")
        starts = np.ascontiguousarray(self.ring_starts, dtype=np.int64)
        total = int(starts[-1]) if len(starts) else 0
        object.__setattr__(self, "ring_starts", _offsets("ring_starts", starts, total))
        if len(self.ring_starts) != rings + 1:
            raise InputError(f"ring_starts: expected {rings + 1} offsets")
        if self.cubic and np.any(np.diff(self.ring_starts) % 4):
            raise InputError("ring_starts: a cubic ring has 4 points per segment")

    @property
    def size(self) -> int:
        """Points every frame has."""
        return int(self.ring_starts[-1])

    def __len__(self) -> int:
        return len(self.ids)

    @functools.cached_property
    def group_index(self) -> dict[str, int]:
        """Index of each group by its id."""
        return {g.id: i for i, g in enumerate(self.groups)}


def _check_points(points, layout: Layout, frames: bool) -> np.ndarray:
    points = np.asarray(points, dtype=np.float64)
    want = (layout.size, 2)
    if (points.shape[1:] if frames else points.shape) != want or (frames and points.ndim != 3):
        expected = f"(F, {want[0]}, 2)" if frames else str(want)
        raise InputError(f"points: expected shape {expected}, got {points.shape}")
    return points


@dataclasses.dataclass(frozen=True, eq=False)
class Drawing:
    """An ordered list of filled shapes over one shared :class:`Layout`.

    Parameters
    ----------
    layout : Layout
        Groups, shapes and rings.
    points : ndarray of shape (N, 2)
        Canvas units (see the module notes).
    view : tuple of 4 floats, optional
        The rectangle ``(x0, y0, x1, y1)`` the drawing is made for, canvas units; the face
        canvas by default.
    title : str, optional
        The document's title (a makeup's names).
    desc : str, optional
        Its description (credits).
    attrs : tuple of (str, str), optional
        Attributes of the SVG root (``data-makeup``).
    warnings : tuple of str, optional
        What the reader of an imported file could not honour (:func:`lianpu.read_svg`), one
        line each; empty for bank art.

    Examples
    --------
    >>> import numpy as np
    >>> square = np.array([[0, 0], [10, 0], [10, 10], [0, 10]], float)
    >>> d = Drawing.from_shapes([FilledShape("sq", "a square", "g", "#d23a22", 1.0,
    ...                                      "nonzero", polylines=(square,))])
    >>> len(d), d.shapes[0].fill, d.bounds
    (1, '#d23a22', (0.0, 0.0, 10.0, 10.0))
    """

    layout: Layout
    points: np.ndarray
    view: tuple[float, float, float, float] = (0.0, 0.0, 1000.0, 1250.0)
    title: str = ""
    desc: str = ""
    attrs: tuple[tuple[str, str], ...] = ()
    warnings: tuple[str, ...] = ()

    def __post_init__(self):
        points = _check_points(self.points, self.layout, frames=False)
        if not np.all(np.isfinite(points)):
            raise InputError("points: expected finite coordinates")
        object.__setattr__(self, "points", points)
        object.__setattr__(self, "view", tuple(float(v) for v in self.view))

    # -- construction -----------------------------------------------------------------------
    @classmethod
    def from_shapes(cls, shapes: Sequence[FilledShape], *, groups: Sequence[Group] = (),
                    view: tuple[float, float, float, float] = (0.0, 0.0, 1000.0, 1250.0),
                    title: str = "", desc: str = "",
                    attrs: tuple[tuple[str, str], ...] = ()) -> Drawing:
        """A drawing from filled shapes, all polylines or all cubic sub-paths.

        Parameters
        ----------
        shapes : sequence of FilledShape
            In painting order; shapes of one group must be contiguous.
        groups : sequence of Group, optional
            The groups the shapes name; a bare :class:`Group` for each group id not given.
        view, title, desc, attrs
            As the class.

        Returns
        -------
        Drawing
        """
        shapes = list(shapes)
        cubic = bool(shapes) and shapes[0].subpaths is not None
        known = {g.id: g for g in groups}
        order: list[Group] = []
        index: dict[str, int] = {}
        rings: list[np.ndarray] = []
        shape_rings: list[int] = [0]
        shape_groups: list[int] = []
        for s in shapes:
            geometry = s.subpaths if cubic else s.polylines
            if geometry is None or (s.polylines is not None and s.subpaths is not None):
                raise InputError(f"shape {s.id!r}: expected {'subpaths' if cubic else 'polylines'}"
                                 " only (a drawing is all cubics or all polylines)")
            if s.group not in index:
                index[s.group] = len(order)
                order.append(known.get(s.group, Group(s.group)))
            elif shape_groups and shape_groups[-1] != index[s.group]:
                raise InputError(f"shape {s.id!r}: the shapes of group {s.group!r} are not "
                                 "contiguous")
            shape_groups.append(index[s.group])
            for ring in geometry:
                ring = np.asarray(ring, dtype=np.float64)
                if ring.ndim != (3 if cubic else 2) or ring.shape[-1] != 2 or (
                        cubic and ring.shape[1] != 4):
                    raise InputError(f"shape {s.id!r}: expected rings of shape "
                                     f"{'(S, 4, 2)' if cubic else '(P, 2)'}, got {ring.shape}")
                rings.append(ring.reshape(-1, 2))
            shape_rings.append(len(rings))
        starts = np.cumsum([0] + [len(r) for r in rings])
        layout = Layout(tuple(order), tuple(s.id for s in shapes), tuple(s.label for s in shapes),
                        tuple(s.fill for s in shapes), tuple(s.fill_rule for s in shapes),
                        np.array(shape_groups, np.int64),
                        np.array([s.opacity for s in shapes], np.float64),
                        np.array(shape_rings), starts, cubic)
        points = np.concatenate(rings) if rings else np.zeros((0, 2))
        return cls(layout, points, view, title, desc, attrs)

    def with_points(self, points) -> Drawing:
        """The same drawing with new points (another frame): no copy of the layout."""
        return dataclasses.replace(self, points=points)

    # -- reading ----------------------------------------------------------------------------
    def __len__(self) -> int:
        return len(self.layout)

    @property
    def cubic(self) -> bool:
        """The geometry is cubic sub-paths (bank and imported art), not polylines."""
        return self.layout.cubic

    def rings(self, k: int) -> list[np.ndarray]:
        """The rings of shape ``k``: ``(P, 2)`` polylines or ``(S, 4, 2)`` cubics (views)."""
        lay = self.layout
        starts = lay.ring_starts[lay.shape_rings[k]:lay.shape_rings[k + 1] + 1]
        out = [self.points[a:b] for a, b in zip(starts[:-1], starts[1:], strict=True)]
        return [r.reshape(-1, 4, 2) for r in out] if lay.cubic else out

    @functools.cached_property
    def shapes(self) -> tuple[FilledShape, ...]:
        """Every shape with its geometry, in painting order."""
        lay = self.layout
        out = []
        for k in range(len(lay)):
            rings = tuple(self.rings(k))
            out.append(FilledShape(
                lay.ids[k], lay.labels[k], lay.groups[lay.shape_groups[k]].id, lay.fills[k],
                float(lay.opacities[k]), lay.fill_rules[k],
                polylines=None if lay.cubic else rings, subpaths=rings if lay.cubic else None))
        return tuple(out)

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        """``(x0, y0, x1, y1)`` of every point (control points of a cubic drawing)."""
        if not len(self.points):
            return (0.0, 0.0, 0.0, 0.0)
        lo, hi = self.points.min(axis=0), self.points.max(axis=0)
        return (float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1]))

    def polylines(self, tol: float) -> Drawing:
        """The drawing with every cubic sub-path flattened within ``tol`` canvas units.

        A polyline drawing is returned as it is (its rings are already what is drawn).
        """
        if not self.cubic:
            return self
        from lianpu._kernels import flatten_cubics

        lay = self.layout
        rings = [flatten_cubics(np.ascontiguousarray(self.points[a:b].reshape(-1, 4, 2)),
                                tol)[0]
                 for a, b in zip(lay.ring_starts[:-1], lay.ring_starts[1:], strict=True)]
        starts = np.cumsum([0] + [len(r) for r in rings])
        flat = dataclasses.replace(lay, ring_starts=starts, cubic=False)
        points = np.concatenate(rings) if rings else np.zeros((0, 2))
        return dataclasses.replace(self, layout=flat, points=points)

    def cubics(self, tol: float, *, corner_angle: float = 35.0) -> Drawing:
        """The drawing with every polyline ring re-fitted as a closed chain of cubics.

        Parameters
        ----------
        tol : float
            Largest distance between each ring's cubics and its polyline, canvas units
            (measured as :func:`lianpu._kernels.fit_cubics` documents). A ring of the rig
            lies within the rig's tolerance of the exactly deformed curve, so its cubics lie
            within the sum of the two (:mod:`lianpu.render.curves` splits one tolerance
            between them).
        corner_angle : float, default 35.0
            A vertex where a ring turns by more than this, degrees, stays a corner; the
            other joins are G1.

        Returns
        -------
        Drawing
            The same layout but cubic, over new points (4 per segment). A cubic drawing is
            returned as it is.
        """
        if self.cubic:
            return self
        from lianpu._kernels import fit_cubics

        lay = self.layout
        if not len(self.points):
            return dataclasses.replace(self, layout=dataclasses.replace(lay, cubic=True))
        ctrl, seg_starts = fit_cubics(self.points, lay.ring_starts, tol, corner_angle)
        cubic = dataclasses.replace(lay, ring_starts=4 * seg_starts, cubic=True)
        return dataclasses.replace(self, layout=cubic, points=ctrl.reshape(-1, 2))

    def select(self, groups: Sequence[str]) -> Drawing:
        """Only the shapes of the named groups (in this drawing's order)."""
        lay = self.layout
        unknown = [g for g in groups if g not in lay.group_index]
        if unknown:
            raise InputError(f"groups: no group {unknown[0]!r} in the drawing "
                             f"(it has {', '.join(g.id for g in lay.groups)})")
        wanted = {lay.group_index[g] for g in groups}
        return Drawing.from_shapes([s for s, g in zip(self.shapes, lay.shape_groups, strict=True)
                                    if g in wanted],
                                   groups=[g for i, g in enumerate(lay.groups) if i in wanted],
                                   view=self.view, title=self.title, desc=self.desc,
                                   attrs=self.attrs)

    def __repr__(self) -> str:
        kind = "cubic" if self.cubic else "polyline"
        name = f" {self.title}" if self.title else ""
        return (f"<Drawing{name}: {len(self)} shapes in {len(self.layout.groups)} groups, "
                f"{len(self.points)} {kind} points>")

    def _repr_svg_(self) -> str:
        from lianpu.bank.svgwrite import drawing_svg

        return drawing_svg(self, width=256)


@dataclasses.dataclass(frozen=True, eq=False)
class Frames:
    """The frames of an animation: one ``(F, N, 2)`` points array over one :class:`Layout`.

    Indexing gives a :class:`Drawing`; ``first`` (frame 0) carries the view and title.
    """

    first: Drawing
    points: np.ndarray

    def __post_init__(self):
        object.__setattr__(self, "points", _check_points(self.points, self.first.layout, True))

    @property
    def layout(self) -> Layout:
        """The shared layout."""
        return self.first.layout

    def __len__(self) -> int:
        return len(self.points)

    def __getitem__(self, k: int) -> Drawing:
        return self.first.with_points(self.points[k])

    def __iter__(self) -> Iterator[Drawing]:
        return (self[k] for k in range(len(self)))

    def __repr__(self) -> str:
        return f"<Frames: {len(self)} frames of {len(self.layout)} shapes>"
