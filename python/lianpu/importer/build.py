"""From a drawing to bank content: placed, classified, paired and coloured patterns.

:func:`build_import` is the importer without files: it takes a cubic
:class:`~lianpu.bank.drawing.Drawing` (what :func:`lianpu.read_svg` returns, or a makeup's
own drawing) and gives an :class:`ImportResult`, the patterns, the makeup and the palette
additions that :func:`lianpu.importer.write.write_import` writes as a bank folder.

The steps, each in its own module: place the drawing on the canvas
(:mod:`~lianpu.importer.place`), give each shape a class (:mod:`~lianpu.importer.classify`),
pair mirrored left and right shapes (:mod:`~lianpu.importer.pair`), name the colours
(:mod:`~lianpu.importer.colours`), and grow the class lattices the patterns leave
(:mod:`~lianpu.importer.lattices`).
"""

from __future__ import annotations

import dataclasses
import re
from collections.abc import Mapping
from typing import Any

import numpy as np

from lianpu.au.aubank import AUBank
from lianpu.bank.canvas import Canvas
from lianpu.bank.drawing import Drawing
from lianpu.bank.makeup import Layer, Makeup
from lianpu.bank.palette import Colour
from lianpu.bank.pattern import Pattern, Shape, cubic_bounds
from lianpu.bank.patternbank import PatternBank
from lianpu.bank.schema import CANVAS, CLASSES, is_snake_case
from lianpu.errors import InputError
from lianpu.importer.classify import (
    CLASS_NAMES,
    SKIP_WORDS,
    Assignment,
    label_class,
    position_class,
    side_of,
)
from lianpu.importer.colours import DEFAULT_MAX_DISTANCE, ColourMatch, lab, match_colours
from lianpu.importer.lattices import LatticeGrowth, grow_lattices
from lianpu.importer.mapping import ImportMap, read_mapping
from lianpu.importer.pair import DEFAULT_PAIR_TOL, mirror_pairs
from lianpu.importer.place import (
    Placement,
    face_placement,
    face_shape,
    landmark_placement,
    names_only,
)

__all__ = ["ImportResult", "Piece", "build_import"]

#: The role a class's patterns take when its colour has no other role yet.
CLASS_ROLES = {"field": "main", "eyeball": "eye_white", "pupil": "pupil", "teeth": "teeth",
               "interior": "mouth"}
#: The roles left for the other colours, in the order they are handed out.
SPARE_ROLES = ("accent", "accent2", "main", "white", "black", "eye_white", "pupil", "teeth",
               "mouth")
_CJK = re.compile(r"[\u3400-\u9fff]+")


@dataclasses.dataclass(frozen=True)
class Piece:
    """One imported pattern before it is written: its shapes and how it is painted.

    Attributes
    ----------
    class_ : str
        Pattern class.
    side : str
        ``"right"``, ``"left"`` or ``"centre"`` (the pattern's ``data-side``).
    mirror : bool
        Painted with its mirror image too (a left/right pair).
    fill, fill_rule : str
        Of its shapes.
    shapes : tuple of int
        Indices of the drawing's shapes it stands for (both of a pair).
    geometry : tuple of Shape
        Its shapes on the canvas (a pair's right shape).
    distance : float or None
        The pair's Hausdorff distance, canvas units.
    """

    class_: str
    side: str
    mirror: bool
    fill: str
    fill_rule: str
    shapes: tuple[int, ...]
    geometry: tuple[Shape, ...]
    distance: float | None = None


@dataclasses.dataclass(frozen=True, eq=False)
class ImportResult:
    """What an import makes: the makeup, its patterns and palette additions, and why.

    Attributes
    ----------
    id : str
        The makeup id; the patterns are ``<id>_<class>_<n>``.
    makeup : Makeup
        The makeup, bound to its new patterns (renders like a bank one).
    patterns : tuple of Pattern
        The new patterns, in painting order.
    custom_colours : tuple of Colour
        Palette entries added for fills no bank colour is close to.
    colours : dict of str to ColourMatch
        Every fill's palette name and ΔE*ab.
    assignments : tuple of Assignment
        One row per shape of the drawing.
    pieces : tuple of Piece
        What each pattern was made of.
    placement : Placement
        Drawing units to canvas units.
    lattices : LatticeGrowth
        The class lattices the patterns need, and what became of every action there.
    pair_tolerance, colour_distance : float
        The tolerances used (canvas units, ΔE*ab).
    notes : tuple of str
        What the reader could not honour (the drawing's ``warnings``) and what the import
        left out (opacities: bank patterns are opaque).
    """

    id: str
    makeup: Makeup
    patterns: tuple[Pattern, ...]
    custom_colours: tuple[Colour, ...]
    colours: dict[str, ColourMatch]
    assignments: tuple[Assignment, ...]
    pieces: tuple[Piece, ...]
    placement: Placement
    lattices: LatticeGrowth
    pair_tolerance: float = DEFAULT_PAIR_TOL
    colour_distance: float = DEFAULT_MAX_DISTANCE
    notes: tuple[str, ...] = ()

    def table(self) -> str:
        """The table of assignments: one line per shape, then the patterns and colours."""
        of = {k: n for n, piece in enumerate(self.pieces) for k in piece.shapes}
        rows = [("shape", "label", "class", "side", "pattern", "pair d", "why")]
        for a in self.assignments:
            n = of.get(a.index)
            name = self.patterns[n].id if n is not None else "-"
            pair = (f"{self.pieces[n].distance:.2f}" if n is not None and self.pieces[n].mirror
                    else "-")
            rows.append((a.id, a.label or "-", a.class_ or "-", a.side, name, pair, a.how))
        widths = [min(max(len(r[i]) for r in rows), 28) for i in range(6)]
        lines = ["  ".join(c[:w].ljust(w) for c, w in zip(r[:6], widths, strict=True))
                 + "  " + r[6] for r in rows]
        lines.append(f"placed by {self.placement.how}: scale {self.placement.scale:.4g} "
                     f"canvas units per drawing unit"
                     + (f", landmark residual {self.placement.residual:.2f} units"
                        if self.placement.residual else ""))
        lines.append(f"{len(self.patterns)} patterns ({sum(p.mirror for p in self.pieces)} "
                     f"mirrored pairs within {self.pair_tolerance:g} canvas units)")
        for m in self.colours.values():
            what = ("new custom colour" if m.custom is not None
                    else f"palette, ΔE*ab {m.distance:.2f}")
            lines.append(f"colour {m.fill} -> {m.name} ({what})")
        lines += [f"role {role} = {name}" for role, name in self.makeup.colours.items()]
        lines += self.lattices.report()
        lines += [f"note: {n}" for n in self.notes]
        return "\n".join(lines)

    def __str__(self) -> str:
        return self.table()

    def __repr__(self) -> str:
        return (f"<ImportResult {self.id}: {len(self.patterns)} patterns, "
                f"{len(self.custom_colours)} custom colours, "
                f"{len(self.lattices.grown)} lattices grown>")


def _names(label: str, cls: str, n: int) -> tuple[str, str]:
    """Chinese and English names of a pattern from its shape's own label."""
    own = label.split("/")[-1].strip() if label else ""
    zh = "".join(_CJK.findall(own))
    en = " ".join(_CJK.sub(" ", own).replace("(", " ").replace(")", " ").split())
    if not zh:
        zh = next(name for name in CLASS_NAMES[cls] if _CJK.fullmatch(name))
    return zh, en or f"imported {cls.replace('_', ' ')} {n}"


def _classify(drawing: Drawing, placed: list[list[np.ndarray]], face: int | None,
              lattices, overrides: Mapping[str, str]) -> list[Assignment]:
    rows = []
    for k, s in enumerate(drawing.shapes):
        bounds = cubic_bounds(np.concatenate(placed[k]))
        side = side_of(bounds)
        forced = overrides.get(s.id, overrides.get(s.label))
        if forced is not None:
            cls = None if forced in ("face", "skip") else forced
            how = {"face": "face outline (map.toml)", "skip": "skipped (map.toml)"}.get(
                forced, "map.toml")
        elif k == face:
            cls, how = None, "face outline"
        elif any(names_only(p, SKIP_WORDS) for p in [s.id, s.group, *s.label.split("/")]):
            cls, how = None, "skipped (the canvas draws its own hair and contour)"
        else:
            named = label_class(s.label, s.id, s.group)
            if named is not None and (side != "across" or "centre" in CLASSES[named[0]].sides):
                cls, how = named[0], f"label {named[1]!r}"
            else:
                cls, score = position_class(bounds, lattices, lab(s.fill)[0] >= 70)
                how = f"position ({score:.0%} in the {cls} box)"
                if named is not None:
                    how += f"; label {named[1]!r} names a one-sided class"
        if cls is not None and side == "across" and "centre" not in CLASSES[cls].sides:
            raise InputError(f"shape {s.id!r} ({s.label or 'no label'}): class {cls!r} has "
                             "one-sided patterns only, but the shape crosses the midline "
                             "X = 500: split it, or give another class in map.toml [classes]")
        rows.append(Assignment(k, s.id, s.label, cls, how, side, bounds))
    return rows


def _pieces(drawing: Drawing, rows: list[Assignment], placed, tol: float) -> list[Piece]:
    shapes = drawing.shapes
    taken: dict[int, Piece] = {}
    keyed: dict[tuple, tuple[list[int], list[int]]] = {}
    for a in rows:
        if a.class_ is None:
            continue
        s = shapes[a.index]
        if "right" in CLASSES[a.class_].sides and a.side != "across":
            r, left = keyed.setdefault((a.class_, s.fill, s.fill_rule), ([], []))
            (r if a.side == "right" else left).append(a.index)
    for (cls, fill, rule), (r, left) in keyed.items():
        for i, j, d in mirror_pairs([placed[k] for k in r], [placed[k] for k in left], tol,
                                    ([rows[k].bounds for k in r], [rows[k].bounds for k in left])):
            piece = Piece(cls, "right", True, fill, rule, (r[i], left[j]),
                          (Shape(tuple(placed[r[i]]), rule),), d)
            taken[r[i]] = taken[left[j]] = piece
    out: list[Piece] = []
    seen: set[int] = set()
    for a in rows:
        if a.class_ is None or a.index in seen:
            continue
        found = taken.get(a.index)
        if found is not None:
            piece = found
        else:
            s = shapes[a.index]
            side = {"across": "centre"}.get(a.side, a.side)
            if "right" not in CLASSES[a.class_].sides:
                side = "centre"
            piece = Piece(a.class_, side, False, s.fill, s.fill_rule, (a.index,),
                          (Shape(tuple(placed[a.index]), s.fill_rule),))
        seen.update(piece.shapes)
        # Consecutive pieces of one group, class, fill and side are one pattern of several
        # shapes (a bank pattern with several <path>s comes back as it was).
        prev = out[-1] if out else piece
        if (out and shapes[prev.shapes[0]].group == shapes[piece.shapes[0]].group
                and prev.class_ == piece.class_ and prev.fill == piece.fill
                and prev.side == piece.side and prev.mirror == piece.mirror):
            dist = max(d for d in (prev.distance, piece.distance, 0.0) if d is not None)
            out[-1] = dataclasses.replace(prev, shapes=prev.shapes + piece.shapes,
                                          geometry=prev.geometry + piece.geometry,
                                          distance=dist if piece.mirror else None)
        else:
            out.append(piece)
    return out


def _roles(pieces: list[Piece], names: dict[str, str], skin: str | None) -> tuple[
        dict[str, str], list[str]]:
    """Role -> palette name, and each piece's role: one colour per role.

    The eye, pupil, teeth, mouth and field classes take their own roles first; then a
    colour that has a role keeps it, and a new one takes ``white`` or ``black`` when it
    is a near-neutral light or dark (CIELAB chroma < 15, L* >= 80 or <= 25), else the first
    free spare role.
    """
    colours: dict[str, str] = {}
    if skin is not None:
        colours["skin"] = skin
    roles: list[str | None] = [None] * len(pieces)
    for k, piece in enumerate(pieces):
        role = CLASS_ROLES.get(piece.class_)
        if role is not None and colours.get(role, names[piece.fill]) == names[piece.fill]:
            colours[role] = names[piece.fill]
            roles[k] = role
    for k, piece in enumerate(pieces):
        if roles[k] is not None:
            continue
        name = names[piece.fill]
        had = next((r for r, n in colours.items() if n == name), None)
        L, a, b = lab(piece.fill)
        chroma = float(np.hypot(a, b))
        wanted = [had]
        if chroma < 15 and L >= 80:
            wanted.append("white")
        elif chroma < 15 and L <= 25:
            wanted.append("black")
        wanted += SPARE_ROLES
        role = next((r for r in wanted if r is not None and colours.get(r, name) == name),
                    None)
        if role is None:
            raise InputError(f"drawing: more colours than the makeup's {len(SPARE_ROLES) + 1} "
                             f"colour roles (main, white, black, accent, ...): {piece.class_} "
                             f"in {piece.fill} has none left; use fewer fills")
        colours[role] = name
        roles[k] = role
    return colours, [r for r in roles if r is not None]


def _makeup_names(drawing: Drawing, ident: str, mapping: ImportMap) -> tuple[str, str]:
    title = " ".join(drawing.title.split())
    zh = "".join(_CJK.findall(title))
    en = " ".join(_CJK.sub(" ", title).split())
    return (mapping.get("name_zh", zh or ident), mapping.get("name_en", en or ident))


def build_import(drawing: Drawing, id: str, mapping: Any = None, *,
                 pattern_bank: PatternBank | None = None, au_bank: AUBank | None = None,
                 source: str = "") -> ImportResult:
    """Turn a cubic drawing into patterns, a makeup and palette additions (no files).

    Parameters
    ----------
    drawing : Drawing
        Cubic sub-paths in the drawing's own units (any page size, y down).
    id : str
        The makeup id, ASCII snake_case, not one of the bundled bank's.
    mapping : path-like or dict, optional
        ``map.toml`` (:mod:`lianpu.importer.mapping`).
    pattern_bank : PatternBank, optional
        The bank the import extends (its canvas, palette, makeup ids); the bundled one
        by default.
    au_bank : AUBank, optional
        The AU bank whose lattices the patterns must fit; the bundled one by default.
    source : str, optional
        Where the drawing came from, for the patterns' ``data-source``.

    Returns
    -------
    ImportResult

    Raises
    ------
    InputError
        A polyline drawing, a bad id, a bad mapping, a shape off the canvas or on the
        wrong side for its class, more colours than roles.
    """
    if not isinstance(drawing, Drawing):
        raise InputError(f"drawing: expected a lianpu.Drawing, got {type(drawing).__name__}")
    if not drawing.cubic and len(drawing):
        raise InputError("drawing: expected cubic sub-paths (a vector drawing), got polylines")
    if not is_snake_case(id):
        raise InputError(f"id: expected ASCII snake_case (letters, digits, single "
                         f"underscores, starting with a letter), got {id!r}")
    bank = pattern_bank if pattern_bank is not None else PatternBank()
    aub = au_bank if au_bank is not None else AUBank()
    if id in bank.makeup_ids():
        raise InputError(f"id: {id!r} is a makeup of the bank already: choose another id")
    m = read_mapping(mapping)
    tol = m.get("pair_tolerance", DEFAULT_PAIR_TOL)
    max_distance = m.get("colour_distance", DEFAULT_MAX_DISTANCE)
    canvas: Canvas = bank.canvas
    face, labelled = face_shape(drawing)
    overrides = m.get("classes", {})
    forced_face = [k for k, s in enumerate(drawing.shapes)
                   if overrides.get(s.id, overrides.get(s.label)) == "face"]
    if forced_face:
        face, labelled = forced_face[0], True
    placement = (landmark_placement(m["landmarks"], canvas, "map.toml: landmarks")
                 if m.get("landmarks") else face_placement(drawing, canvas, face))
    placed = [[placement.apply(sub) for sub in s.subpaths or ()] for s in drawing.shapes]
    rows = _classify(drawing, placed, face if labelled else None, aub.lattices, overrides)
    x0, y0, w, h = CANVAS
    outside = [a for a in rows if a.class_ is not None and (
        a.bounds[0] < x0 - 1e-9 or a.bounds[1] < y0 - 1e-9 or a.bounds[2] > x0 + w + 1e-9
        or a.bounds[3] > y0 + h + 1e-9)]
    if outside:
        a = outside[0]
        raise InputError(
            f"shape {a.id!r} ({a.label or 'no label'}): off the face canvas 0..1000 x "
            f"0..1250 once placed ({placement.how}): its box is "
            f"({', '.join(f'{v:.1f}' for v in a.bounds)}); "
            f"{len(outside)} shape(s) so: crop them, mark them skip in map.toml [classes], "
            "or place the drawing by [landmarks]")
    pieces = _pieces(drawing, rows, placed, tol)
    if not pieces:
        raise InputError(f"drawing: no shape to import: its {len(rows)} shape(s) are the face "
                         "outline or skipped (a makeup needs at least one pattern)")
    fills = [p.fill for p in pieces]
    skin_fill = drawing.shapes[face].fill if labelled else None
    matches = match_colours(fills + ([skin_fill] if skin_fill else []), bank.palette,
                            max_distance=max_distance)
    names = {f: matches[f.lower()].name for f in matches}
    names.update({f: matches[f.lower()].name for f in fills})
    colours, roles = _roles(pieces, names, names[skin_fill] if skin_fill else None)
    custom = tuple(mt.custom for mt in matches.values() if mt.custom is not None)
    palette = {**bank.palette, **{c.name: c for c in custom}}
    patterns = []
    count: dict[str, int] = {}
    motions = m.get("motion", {})  # map.toml [motion]: shape id or label = motion
    for piece, role in zip(pieces, roles, strict=True):
        count[piece.class_] = n = count.get(piece.class_, 0) + 1
        spec = CLASSES[piece.class_]
        pid = f"{id}_{piece.class_}_{n}"
        if pid in bank:
            raise InputError(f"id: pattern {pid!r} exists in the bank already: choose another "
                             "makeup id")
        zh, en = _names(drawing.shapes[piece.shapes[0]].label, piece.class_, n)
        ids = ", ".join(drawing.shapes[k].id for k in piece.shapes)
        named = [motions.get(drawing.shapes[k].id) or motions.get(drawing.shapes[k].label)
                 for k in piece.shapes]
        patterns.append(Pattern(pid, piece.class_, spec.region, spec.layer, piece.side, role,
                                zh, en, piece.geometry,
                                source=f"imported from {source or 'a drawing'} (shapes {ids})",
                                motion=next((v for v in named if v), "lattice")))
    growth = grow_lattices(aub, patterns)
    name_zh, name_en = _makeup_names(drawing, id, m)
    layers = tuple(Layer(p, p.role, piece.mirror)
                   for p, piece in zip(patterns, pieces, strict=True))
    makeup = Makeup(id, name_zh, name_en, colours, layers, face_type=m.get("face_type", ""),
                    credits=m.get("credits", f"Imported from {source or 'a drawing'}."),
                    palette=palette, canvas=canvas)
    notes = [*drawing.warnings]
    notes += [f"shape {s.id!r}: opacity {s.opacity:.2f} not kept (bank patterns are opaque)"
              for k, s in enumerate(drawing.shapes)
              if s.opacity < 1 and rows[k].class_ is not None]
    return ImportResult(id, makeup, tuple(patterns), custom, matches, tuple(rows),
                        tuple(pieces), placement, growth, tol, max_distance, tuple(notes))
