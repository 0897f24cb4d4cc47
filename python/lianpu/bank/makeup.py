"""A makeup: ordered layers of placed, coloured patterns (``patterns/makeups/<id>.toml``).

A :class:`Makeup` is a list of :class:`Layer` in painting order, each one bank pattern with
its colour role and whether its mirror image is painted too, plus the makeup's colours
(role -> palette name). Makeups are immutable: :meth:`Makeup.add`, :meth:`Makeup.swap`,
:meth:`Makeup.recolour` and :meth:`Makeup.with_colours` return new ones, so a notebook can
try variations side by side.
"""

from __future__ import annotations

import dataclasses
import os
import re
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from lianpu._util.files import excerpt
from lianpu._util.toml import read_toml
from lianpu._util.validate import is_int
from lianpu.bank.colour import opaque_hex
from lianpu.bank.drawing import Drawing, FilledShape, Group
from lianpu.bank.face import DEFAULT_SKIN, FACE_GROUPS, over, under
from lianpu.bank.palette import Colour
from lianpu.bank.pattern import Pattern, Shape
from lianpu.bank.schema import CANVAS, CLASSES, ROLES, is_snake_case
from lianpu.bank.svgwrite import drawing_svg
from lianpu.errors import InputError, PatternError

if TYPE_CHECKING:
    from lianpu.bank.canvas import Canvas

__all__ = ["Layer", "Makeup", "Part", "as_drawing", "drawing_of", "load_makeup"]

_HEX = re.compile(r"#[0-9a-fA-F]{6}")
_TOP_FIELDS = {"id", "name_zh", "name_en", "face_type", "credits", "follows", "marks", "colours",
               "layers"}
_LAYER_FIELDS = {"pattern", "mirror", "role"}


@dataclasses.dataclass(frozen=True, eq=False)
class Layer:
    """One painted pattern of a makeup.

    Attributes
    ----------
    pattern : Pattern
        The bank pattern, as authored (the subject's right for ``right`` patterns).
    role : str
        Colour role it is filled with (the pattern's own unless overridden).
    mirror : bool
        Also paint its mirror image ``X -> 1000 - X``.
    colour : str or None
        A colour for this layer only (palette name or ``#rrggbb``), overriding the role.
    """

    pattern: Pattern
    role: str
    mirror: bool
    colour: str | None = None

    @property
    def painted(self) -> tuple[Pattern, ...]:
        """The pattern and, when mirrored, its mirror image, in painting order."""
        return (self.pattern, self.pattern.mirrored()) if self.mirror else (self.pattern,)


@dataclasses.dataclass(frozen=True, eq=False)
class Part:
    """One painted part of a makeup: a pattern (or a face group) with its group and fill.

    Attributes
    ----------
    group : Group
        The SVG group it is drawn in (shared by a layer's pattern and its mirror image).
    fill : str
        ``#rrggbb``.
    shapes : tuple of Shape
        Its shapes, as authored (cubic sub-paths).
    pattern : Pattern or None
        The painted pattern (the mirror image for a mirrored copy); None for the face.
    """

    group: Group
    fill: str
    shapes: tuple[Shape, ...]
    pattern: Pattern | None


def drawing_of(makeup: Makeup, parts: list[Part], rings: list[list]) -> Drawing:
    """A drawing of ``parts`` whose shape ``j`` of part ``i`` has the rings ``rings[i][j]``.

    The one place that turns a makeup's parts into drawn shapes, for the bank art
    (:meth:`Makeup.drawing`, cubic rings) and the rig's output (polyline rings).
    """
    shapes: list[FilledShape] = []
    groups: dict[str, Group] = {}
    count: dict[str, int] = {}
    for part, part_rings in zip(parts, rings, strict=True):
        gid = part.group.id
        groups[gid] = part.group
        for shape, ring in zip(part.shapes, part_rings, strict=True):
            k = count.get(gid, 0)
            count[gid] = k + 1
            cubic = np.asarray(ring[0]).ndim == 3 if len(ring) else True
            shapes.append(FilledShape(f"{gid}.{k}", part.group.title, gid, part.fill, 1.0,
                                      shape.fill_rule, polylines=None if cubic else tuple(ring),
                                      subpaths=tuple(ring) if cubic else None))
    return Drawing.from_shapes(shapes, groups=list(groups.values()), view=CANVAS,
                               title=makeup.title, desc=makeup.credits,
                               attrs=(("data-makeup", makeup.id),))


def as_drawing(art: Makeup | Drawing, *, face: bool = True) -> Drawing:
    """The drawing of ``art``: a makeup's (:meth:`~lianpu.Makeup.drawing`) or ``art`` itself.

    Parameters
    ----------
    art : Makeup or Drawing
        What to draw (what every renderer accepts).
    face : bool, default True
        Keep the face's groups (skin, hair, contour); without them only the patterns.

    Returns
    -------
    Drawing
    """
    if isinstance(art, Makeup):
        return art.drawing(face=face)
    if not isinstance(art, Drawing):
        raise InputError(f"expected a Makeup or a Drawing, got {type(art).__name__}")
    if face:
        return art
    keep = [g.id for g in art.layout.groups if g.id not in FACE_GROUPS]
    return art.select(keep) if len(keep) < len(art.layout.groups) else art


def _check_colour(spec: Any, palette: Mapping[str, Colour], where: str) -> str:
    if isinstance(spec, str) and (spec in palette or _HEX.fullmatch(spec)):
        return spec
    names = ", ".join(sorted(palette)) or "(empty palette)"
    raise PatternError(f"{where}: expected a palette name ({names}) or '#rrggbb', got {spec!r}")


@dataclasses.dataclass(frozen=True, eq=False)
class Makeup:
    """A composed makeup.

    Attributes
    ----------
    id : str
        snake_case identifier (the file stem for bank makeups).
    name_zh, name_en : str
        Names of the role (``"关羽"``, ``"Guan Yu"``).
    colours : dict of str to str
        Colour role -> palette name or ``#rrggbb``.
    layers : tuple of Layer
        In painting order.
    face_type : str
        The 谱式 (``"整脸"``, ``"三块瓦"``, ...), free text.
    credits : str
        Where the design comes from.
    palette : dict of str to Colour
        The palette names resolve in.
    canvas : Canvas or None
        The face canvas (for the outline under the layers when rendering).
    lookup : callable or None
        Resolves a pattern id or ``region/class/id`` key to a :class:`Pattern`
        (a bank's :meth:`~lianpu.bank.patternbank.PatternBank.pattern`), for :meth:`add` and
        :meth:`swap` with names.
    file : Path or None
        The file it was read from.
    """

    id: str
    name_zh: str
    name_en: str
    colours: dict[str, str]
    layers: tuple[Layer, ...] = ()
    face_type: str = ""
    credits: str = ""
    palette: dict[str, Colour] = dataclasses.field(default_factory=dict)
    canvas: Canvas | None = None
    lookup: Callable[[str], Pattern] | None = None
    file: Path | None = None

    def __post_init__(self):
        where = f"makeup {self.id!r}"
        for role, spec in self.colours.items():
            if role not in ROLES:
                raise PatternError(f"{where}: colours.{role}: expected a role from "
                                   f"{list(ROLES)}, got {role!r}")
            _check_colour(spec, self.palette, f"{where}: colours.{role}")
        object.__setattr__(self, "colours", dict(self.colours))
        object.__setattr__(self, "layers", tuple(self.layers))
        for i, layer in enumerate(self.layers):
            if layer.colour is not None:
                _check_colour(layer.colour, self.palette, f"{where}: layer {i} colour")
            elif layer.role not in self.colours:
                raise PatternError(
                    f"{where}: layer {i} ({layer.pattern.key}): role {layer.role!r} has no "
                    f"colour: expected it in [colours] (which has {sorted(self.colours)})"
                )

    # -- reading ----------------------------------------------------------------------------
    @property
    def title(self) -> str:
        """``"中文名 English name"``."""
        return f"{self.name_zh} {self.name_en}"

    def hex(self, spec: str) -> str:
        """``#rrggbb`` of a palette name or hex colour.

        Parameters
        ----------
        spec : str
            Palette name or ``#rrggbb``.

        Returns
        -------
        str
            Lower-case ``#rrggbb``.
        """
        spec = _check_colour(spec, self.palette, f"makeup {self.id!r}: colour")
        return self.palette[spec].hex if spec in self.palette else spec.lower()

    def layer_colour(self, index: int) -> str:
        """``#rrggbb`` that layer ``index`` is painted in."""
        layer = self.layers[index]
        return self.hex(layer.colour if layer.colour is not None else self.colours[layer.role])

    def layer_id(self, index: int) -> str:
        """A document-unique id of layer ``index``: ``layer-03-bang_chui_mei``."""
        return f"layer-{index:02d}-{self.layers[index].pattern.id}"

    @property
    def skin(self) -> str:
        """``#rrggbb`` of the face under the layers: the ``skin`` role, or the default."""
        return self.hex(self.colours["skin"]) if "skin" in self.colours else DEFAULT_SKIN

    def parts(self, *, face: bool = True) -> list[Part]:
        """Everything the makeup paints, in painting order: the one list every drawing uses.

        Parameters
        ----------
        face : bool, default True
            Include the face (the skin first, the hair and contour last; needs a canvas).

        Returns
        -------
        list of Part
            One per SVG group: the face's groups with ``pattern=None``, then per layer its
            pattern and, when mirrored, its mirror image (one part each, one group id).
        """
        out: list[Part] = []
        if face:
            out += [Part(Group(gid, title, (("data-layer", gid),)), colour, shapes, None)
                    for gid, title, colour, shapes in under(self.canvas, self.skin)]
        for i, layer in enumerate(self.layers):
            p = layer.pattern
            group = Group(self.layer_id(i), p.title, (
                ("data-pattern", p.key), ("data-layer", p.layer), ("data-role", layer.role),
                ("data-mirror", str(layer.mirror).lower())))
            colour = self.layer_colour(i)
            out += [Part(group, colour, painted.shapes, painted) for painted in layer.painted]
        if face:
            out += [Part(Group(gid, title, (("data-layer", gid),)), colour, shapes, None)
                    for gid, title, colour, shapes in over(self.canvas)]
        return out

    def drawing(self, *, face: bool = True) -> Drawing:
        """The makeup as a :class:`~lianpu.bank.drawing.Drawing` of its cubic sub-paths.

        Parameters
        ----------
        face : bool, default True
            As :meth:`parts`.

        Returns
        -------
        Drawing
            One shape per pattern shape, ids ``<group id>.<k>``, canvas units.
        """
        parts = self.parts(face=face)
        return drawing_of(self, parts, [[shape.subpaths for shape in part.shapes]
                                        for part in parts])

    # -- editing ----------------------------------------------------------------------------
    def _resolve(self, pattern: Pattern | str) -> Pattern:
        if isinstance(pattern, Pattern):
            return pattern
        if self.lookup is None:
            raise PatternError(f"makeup {self.id!r}: pattern {pattern!r}: expected a Pattern "
                               "(this makeup has no bank to look names up in)")
        return self.lookup(pattern)

    def add(self, pattern: Pattern | str, *, role: str | None = None,
            mirror: bool | None = None, colour: str | None = None) -> Makeup:
        """A copy with one more layer painted on top.

        Parameters
        ----------
        pattern : Pattern or str
            The pattern, or its id or ``region/class/id`` key in the bank.
        role : str, optional
            Colour role; the pattern's own by default.
        mirror : bool, optional
            Paint the mirror image too; by default for ``right`` patterns.
        colour : str, optional
            Palette name or ``#rrggbb`` for this layer only.

        Returns
        -------
        Makeup
            The new makeup.
        """
        p = self._resolve(pattern)
        role = p.role if role is None else role
        if role not in ROLES:
            raise PatternError(f"role: expected one of {list(ROLES)}, got {role!r}")
        layer = Layer(p, role, p.side == "right" if mirror is None else bool(mirror), colour)
        return dataclasses.replace(self, layers=(*self.layers, layer))

    def _select(self, target: int | str) -> list[int]:
        if is_int(target):
            if not -len(self.layers) <= target < len(self.layers):
                raise PatternError(f"makeup {self.id!r}: layer index: expected 0.."
                                   f"{len(self.layers) - 1}, got {target}")
            return [target % len(self.layers)]
        tests = (
            lambda p: p.key == target,
            lambda p: p.id == target,
            lambda p: p.class_ == target,
            lambda p: p.layer == target,
        )
        for test in tests:
            hits = [i for i, layer in enumerate(self.layers) if test(layer.pattern)]
            if hits:
                return hits
        raise PatternError(
            f"makeup {self.id!r}: layer {target!r}: expected a layer index, pattern key or "
            f"id, class or painting layer of this makeup, got none matching "
            f"(layers: {[layer.pattern.key for layer in self.layers]})"
        )

    def swap(self, target: int | str, pattern: Pattern | str) -> Makeup:
        """A copy with one pattern replaced by another member of its class.

        Parameters
        ----------
        target : int or str
            The layer: index, pattern key or id, or class name (which must then match one
            layer only).
        pattern : Pattern or str
            The replacement, or its id or key in the bank; same class as the old one.

        Returns
        -------
        Makeup
            The new makeup; role, mirroring and colour of the layer are kept.
        """
        hits = self._select(target)
        if len(hits) != 1:
            raise PatternError(f"makeup {self.id!r}: swap {target!r}: expected one layer, got "
                               f"{len(hits)} (layers {hits}); give the index")
        i = hits[0]
        old = self.layers[i]
        new = self._resolve(pattern)
        if new.class_ != old.pattern.class_:
            raise PatternError(f"makeup {self.id!r}: swap: expected a pattern of class "
                               f"{old.pattern.class_!r}, got {new.key}")
        layers = list(self.layers)
        layers[i] = dataclasses.replace(old, pattern=new)
        return dataclasses.replace(self, layers=tuple(layers))

    def recolour(self, target: int | str, colour: str) -> Makeup:
        """A copy with some layers painted in another colour.

        Parameters
        ----------
        target : int or str
            Layer index, or every layer whose pattern key, id, class or painting layer
            (tried in that order) is ``target``.
        colour : str
            Palette name or ``#rrggbb``.

        Returns
        -------
        Makeup
            The new makeup.
        """
        _check_colour(colour, self.palette, f"makeup {self.id!r}: recolour")
        layers = list(self.layers)
        for i in self._select(target):
            layers[i] = dataclasses.replace(layers[i], colour=colour)
        return dataclasses.replace(self, layers=tuple(layers))

    def with_colours(self, **roles) -> Makeup:
        """A copy with some roles given other colours (``main="zi_hong"``, ``main="red"``).

        Parameters
        ----------
        **roles : str or tuple
            Role -> a palette name, or an opaque colour in any form of
            :func:`lianpu.bank.colour.parse_colour` (CSS name, ``#rgb``, ``#rrggbb``, RGB tuple).

        Returns
        -------
        Makeup
            The new makeup.

        Raises
        ------
        InputError
            A value that is neither a palette name nor an opaque colour.
        """
        parsed = {}
        for role, value in roles.items():
            if isinstance(value, str) and value in self.palette:
                parsed[role] = value
                continue
            try:
                parsed[role] = opaque_hex(value, role)
            except InputError as e:
                raise InputError(f"with_colours: {e} (or a palette name: "
                                 f"{', '.join(sorted(self.palette))})") from None
        return dataclasses.replace(self, colours={**self.colours, **parsed})

    def __repr__(self) -> str:
        return f"<Makeup {self.id} {self.title!r}, {len(self.layers)} layers>"

    def _repr_svg_(self) -> str:
        return drawing_svg(self.drawing(), width=320)


def load_makeup(
    path: str | os.PathLike,
    lookup: Callable[[str], Pattern],
    palette: Mapping[str, Colour],
    canvas: Canvas | None = None,
) -> Makeup:
    """Read and validate ``makeups/<id>.toml``.

    Parameters
    ----------
    path : path-like
        The file.
    lookup : callable
        Resolves ``region/class/id`` to a :class:`Pattern` (raising ``PatternError``).
    palette : mapping of str to Colour
        Palette names the colours must come from.
    canvas : Canvas, optional
        Attached to the makeup for rendering.

    Returns
    -------
    Makeup
        The makeup.

    Raises
    ------
    PatternError
        Unknown or missing fields, an id other than the file stem, a role or colour not in
        the vocabulary, a pattern that is not in the bank or is not ``region/class/id``, a
        layer whose role has no colour. The message names the file and the field.
    """
    path = Path(path)
    doc = read_toml(path)

    def fail(field: str, msg: str) -> PatternError:
        return PatternError(f"{path}: {field}: {msg}")

    unknown = set(doc) - _TOP_FIELDS
    if unknown:
        raise fail(sorted(unknown)[0], f"unknown field: expected only {sorted(_TOP_FIELDS)}")
    for field in ("id", "name_zh", "name_en"):
        if not isinstance(doc.get(field), str) or not doc[field].strip():
            raise fail(field, f"expected a non-empty string, got {excerpt(doc.get(field))}")
    for field in ("face_type", "credits", "follows"):
        if field in doc and not isinstance(doc[field], str):
            raise fail(field, f"expected a string, got {excerpt(doc[field])}")
    if not is_snake_case(doc["id"]) or doc["id"] != path.stem:
        raise fail("id", f"expected the file name without .toml, {path.stem!r} (ASCII "
                         f"snake_case), got {excerpt(doc['id'])}")
    colours = doc.get("colours")
    if not isinstance(colours, dict) or not colours:
        raise fail("colours", "expected a table role = palette name")
    for role, spec in colours.items():
        if role not in ROLES:
            raise fail(f"colours.{role}", f"expected a role from {list(ROLES)}")
        if not isinstance(spec, str) or (spec not in palette and not _HEX.fullmatch(spec)):
            raise fail(f"colours.{role}", f"expected a palette name ({', '.join(palette)}), "
                                          f"got {spec!r}")
    raw_layers = doc.get("layers")
    if not isinstance(raw_layers, list) or not raw_layers:
        raise fail("layers", "expected one or more [[layers]] tables")
    layers = []
    for i, entry in enumerate(raw_layers):
        where = f"layers[{i}]"
        if not isinstance(entry, dict):
            raise fail(where, f"expected a table, got {entry!r}")
        unknown = set(entry) - _LAYER_FIELDS
        if unknown:
            raise fail(f"{where}.{sorted(unknown)[0]}",
                       f"unknown field: expected only {sorted(_LAYER_FIELDS)}")
        key = entry.get("pattern")
        if not isinstance(key, str) or key.count("/") != 2:
            raise fail(f"{where}.pattern", f"expected 'region/class/id', got {key!r}")
        region, cls, _ = key.split("/")
        if cls not in CLASSES or CLASSES[cls].region != region:
            raise fail(f"{where}.pattern", f"expected a region/class from FORMAT.md, got "
                                           f"{key!r}")
        try:
            pattern = lookup(key)
        except PatternError as e:
            raise fail(f"{where}.pattern", f"{key!r}: {e}") from None
        mirror = entry.get("mirror", pattern.side == "right")
        if not isinstance(mirror, bool):
            raise fail(f"{where}.mirror", f"expected true or false, got {mirror!r}")
        role = entry.get("role", pattern.role)
        if role not in ROLES:
            raise fail(f"{where}.role", f"expected one of {list(ROLES)}, got {role!r}")
        if role not in colours:
            raise fail(f"{where}.role", f"role {role!r} of {key} has no colour: expected it "
                                        f"in [colours] (which has {sorted(colours)})")
        layers.append(Layer(pattern, role, mirror))
    marks = doc.get("marks", {})  # mark name -> the pattern key that draws it (FORMAT.md)
    if not isinstance(marks, dict):
        raise fail("marks", f"expected a table mark name = pattern key, got {excerpt(marks)}")
    drawn = {layer.pattern.key for layer in layers}
    for name, key in marks.items():
        if not isinstance(key, str) or key not in drawn:
            raise fail(f"marks.{name}", f"expected the key of a layer's pattern, got {key!r}")
    return Makeup(
        id=doc["id"], name_zh=doc["name_zh"].strip(), name_en=doc["name_en"].strip(),
        colours=dict(colours), layers=tuple(layers), face_type=doc.get("face_type", ""),
        credits=doc.get("credits", ""), palette=dict(palette), canvas=canvas, lookup=lookup,
        file=path,
    )
