"""Writing an import as a bank folder, and :func:`import_drawing`, the whole importer.

The folder (FORMAT.md's layout, read with ``lianpu.PatternBank(DIR)`` beside the bundled
bank)::

    DIR/<region>/<class>/<id>_<class>_<n>.svg   the patterns, strict bank SVG
    DIR/makeups/<id>.toml                       the makeup
    DIR/palette.toml                            custom colours (only when there are some)
    DIR/au_bank/                                the AU bank with grown lattices (only when
                                                a pattern leaves today's class boxes)

It is written into a hidden folder beside ``DIR`` and renamed into place when complete
(:func:`lianpu._util.files.staged_folder`): a failed import leaves nothing, and an
existing ``DIR`` is replaced (the Python API's default, ``overwrite=True``; the command line
needs ``--force``) only when it holds nothing but bank files.
"""

from __future__ import annotations

import json
import os
import re
from pathlib import Path
from typing import Any

import numpy as np

from lianpu._util.files import staged_folder, write_atomic
from lianpu._util.toml import read_toml
from lianpu.au.aubank import AUBank
from lianpu.au.lattices import format_lattices
from lianpu.bank.drawing import Drawing
from lianpu.bank.patternbank import PatternBank
from lianpu.bank.svgread import read_svg
from lianpu.bank.svgwrite import pattern_file_svg
from lianpu.errors import AUBankError, InputError
from lianpu.importer.build import ImportResult, build_import

__all__ = ["import_drawing", "makeup_toml", "palette_toml", "write_import"]

_BANK_SUFFIXES = {".svg", ".toml", ".md"}


def _s(text: str) -> str:
    """A TOML basic string (JSON's escapes are TOML's)."""
    return json.dumps(text, ensure_ascii=False)


def makeup_toml(result: ImportResult) -> str:
    """The text of ``makeups/<id>.toml`` for an import."""
    m = result.makeup
    lines = [f"# Written by `lianpu import` ({result.placement.how}).",
             f"id = {_s(m.id)}", f"name_zh = {_s(m.name_zh)}", f"name_en = {_s(m.name_en)}"]
    if m.face_type:
        lines.append(f"face_type = {_s(m.face_type)}")
    if m.credits:
        lines.append(f"credits = {_s(m.credits)}")
    lines += ["", "[colours]"] + [f"{role} = {_s(name)}" for role, name in m.colours.items()]
    for layer in m.layers:
        lines += ["", "[[layers]]", f"pattern = {_s(layer.pattern.key)}",
                  f"mirror = {str(layer.mirror).lower()}"]
    return "\n".join(lines) + "\n"


def palette_toml(result: ImportResult) -> str:
    """The text of ``palette.toml`` with the import's custom colours."""
    lines = [f"# Colours of {result.id} no bank colour is within ΔE*ab "
             f"{result.colour_distance:g} of (CIE76), added by `lianpu import`."]
    lines += [f"{c.name} = {{ hex = {_s(c.hex)}, zh = {_s(c.zh)}, en = {_s(c.en)} }}"
              for c in result.custom_colours]
    return "\n".join(lines) + "\n"


def _number(v: float) -> str:
    text = repr(float(v))
    return "0.0" if text == "-0.0" else text


def _matrix(rows: np.ndarray) -> list[str]:
    return ["  [" + ", ".join(_number(v) for v in row) + "]," for row in rows]


def _actions_toml(path: Path, au_bank: AUBank, result: ImportResult) -> str | None:
    """A rewritten ``actions/<AU>.toml`` with the grown classes re-expressed, or None."""
    doc = read_toml(path, error=AUBankError)
    au = au_bank.au(doc["au"])
    grown = result.lattices.grown
    actions = doc.get("action", [])
    if not any(a["class"] in grown for a in actions):
        return None
    lines = [f"# {au.name}: the bundled actions, those on the grown lattices "
             f"({', '.join(c for c in grown)})",
             "# re-expressed by `lianpu import`: the same displacement field on the old "
             "boxes (see lianpu.importer.lattices).", f"au = {_s(au.name)}"]
    for a in actions:
        cls = a["class"]
        spec = au_bank.lattices[cls]
        default = "left" if au.side == "L" and spec.side == "right" else spec.instances[0]
        inst = a.get("instance", default)
        D = result.lattices.actions.get((au.name, cls, inst))
        lines += ["", "[[action]]", f"class = {_s(cls)}"]
        if "instance" in a:
            lines.append(f"instance = {_s(inst)}")
        if "note" in a:
            lines.append(f"note = {_s(a['note'])}")
        if D is None:
            D = np.stack([np.array(a["dx"], float), np.array(a["dy"], float)], axis=-1)
        lines += ["dx = ["] + _matrix(D[..., 0]) + ["]", "dy = ["] + _matrix(D[..., 1]) + ["]"]
    return "\n".join(lines) + "\n"


def _write_au_bank(folder: Path, au_bank: AUBank, result: ImportResult) -> None:
    src = au_bank.folder
    for path in sorted(src.glob("*.toml")):
        if path.name != "lattices.toml":
            write_atomic(folder / path.name, path.read_bytes())
    write_atomic(folder / "lattices.toml", format_lattices(result.lattices.lattices))
    for path in sorted((src / "actions").glob("*.toml")):
        text = _actions_toml(path, au_bank, result)
        write_atomic(folder / "actions" / path.name,
                     path.read_bytes() if text is None else text)
    write_atomic(folder / "README.md", "\n".join([
        f"# au_bank/ of the imported makeup {result.id}", "",
        f"The bundled AU bank ({src}) with the lattices its patterns need grown; written by",
        "`lianpu import`. A bank folder with an `au_bank/` uses it by default.", "",
        *[f"- {line}" for line in result.lattices.report()], ""]))


def _replaceable(path: Path) -> None:
    if not path.is_dir():
        raise InputError(f"{path}: exists and is not a folder: expected a bank folder to "
                         "replace")
    for p in path.rglob("*"):
        if p.is_file() and p.suffix not in _BANK_SUFFIXES:
            raise InputError(f"{path}: not replaced: it holds {p.relative_to(path)}, which "
                             "an import does not write (expected only .svg, .toml and .md "
                             "files); choose another --out")


def write_import(result: ImportResult, out_dir: str | os.PathLike, *,
                 overwrite: bool = True, au_bank: AUBank | None = None) -> Path:
    """Write an import as a bank folder, atomically.

    Parameters
    ----------
    result : ImportResult
        From :func:`~lianpu.importer.build.build_import`.
    out_dir : path-like
        The folder to create.
    overwrite : bool, default True
        Replace an existing folder (only one holding nothing but bank files: anything
        else in it is refused, never lost); False refuses any existing folder.
    au_bank : AUBank, optional
        The AU bank the import was built against (copied when lattices grew); the
        bundled one by default.

    Returns
    -------
    Path
        The folder.
    """
    out = Path(out_dir)
    aub = au_bank if au_bank is not None else AUBank()
    with staged_folder(out, overwrite=overwrite, replaceable=_replaceable) as tmp:
        for p in result.patterns:
            write_atomic(tmp / p.region / p.class_ / f"{p.id}.svg", pattern_file_svg(p))
        write_atomic(tmp / "makeups" / f"{result.id}.toml", makeup_toml(result))
        if result.custom_colours:
            write_atomic(tmp / "palette.toml", palette_toml(result))
        if result.lattices.grown:
            _write_au_bank(tmp / "au_bank", aub, result)
    return out


def _default_id(path: Path) -> str:
    stem = re.sub(r"[^a-z0-9]+", "_", path.stem.lower()).strip("_")
    if not stem or not stem[0].isalpha():
        stem = "imported_" + stem if stem else "imported"
    return re.sub(r"_+", "_", stem)


def import_drawing(path: str | os.PathLike | Drawing, out_dir: str | os.PathLike,
                   id: str | None = None, mapping: Any = None, *, overwrite: bool = True,
                   au_bank: AUBank | None = None) -> ImportResult:
    """Import a makeup drawn in a vector editor as a bank folder with its makeup.

    Reads the drawing (:func:`lianpu.read_svg`), places it on the face canvas, assigns each
    shape a pattern class, pairs mirrored left and right shapes into bilateral patterns,
    names its colours from the palette (adding custom ones), grows the class lattices
    its patterns need, and writes the folder (see :mod:`lianpu.importer.write`).
    ``lianpu.PatternBank(out_dir).makeup(id)`` then loads it.

    Parameters
    ----------
    path : path-like or Drawing
        The SVG file, or a cubic drawing in its own units.
    out_dir : path-like
        The bank folder to write.
    id : str, optional
        The makeup id (ASCII snake_case); from the file name by default.
    mapping : path-like or dict, optional
        ``map.toml`` (:mod:`lianpu.importer.mapping`): landmarks, class overrides, names,
        tolerances.
    overwrite : bool, default True
        Replace an existing ``out_dir``, atomically, as the Python API replaces what it is
        given (only a folder holding nothing but bank files); False refuses it.
    au_bank : AUBank, optional
        The AU bank to fit; the bundled one by default.

    Returns
    -------
    ImportResult
        What was made and why (``print`` it for the table of assignments).

    Raises
    ------
    InputError
        Bad arguments or mapping, shapes the importer cannot place (the message names
        them), an existing ``out_dir`` with ``overwrite=False`` or holding other files.
    SvgError
        The file is not an SVG document it can read.
    """
    if not isinstance(path, (str, os.PathLike, Drawing)):
        raise InputError(f"path: expected an SVG file name or a lianpu.Drawing, got "
                         f"{type(path).__name__}")
    if isinstance(path, Drawing):
        drawing, source = path, path.title or "a drawing"
        ident = id if id is not None else "imported"
    else:
        p = Path(path)
        drawing, source = read_svg(p), p.name
        ident = id if id is not None else _default_id(p)
    aub = au_bank if au_bank is not None else AUBank()
    result = build_import(drawing, ident, mapping, pattern_bank=PatternBank(), au_bank=aub,
                          source=source)
    write_import(result, out_dir, overwrite=overwrite, au_bank=aub)
    return result
