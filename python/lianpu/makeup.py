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

from lianpu._files import excerpt
from lianpu._toml import read_toml
from lianpu.colour import opaque_hex
from lianpu.errors import InputError, PatternError
from lianpu.palette import Colour
from lianpu.pattern import Pattern
from lianpu.schema import CLASSES, ROLES, is_snake_case

if TYPE_CHECKING:
    from lianpu.canvas import Canvas

__all__ = ["Layer", "Makeup", "load_makeup"]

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
        (a bank's :meth:`~lianpu.bank.PatternBank.pattern`), for :meth:`add` and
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
        if isinstance(target, int) and not isinstance(target, bool):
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
            :func:`lianpu.colour.parse_colour` (CSS name, ``#rgb``, ``#rrggbb``, RGB tuple).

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
        from lianpu.svgout import makeup_svg

        return makeup_svg(self, width=320)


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
