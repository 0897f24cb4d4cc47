"""The face canvas (``patterns/canvas.toml``): landmarks and the face outline.

Landmarks are canvas points ``[X, Y]`` (units, y down). Bilateral ones are stored for the
subject's right side only, with the suffix ``_r``; :class:`Canvas` adds their mirror images
``X -> 1000 - X`` under the suffix ``_l``. The outline is closed SVG path data.
"""

from __future__ import annotations

import dataclasses
import math
import os
from pathlib import Path

import numpy as np

from lianpu._util.toml import read_toml
from lianpu._util.validate import is_number
from lianpu.bank.schema import CANVAS, MIDLINE
from lianpu.bank.svgpath import parse_path
from lianpu.errors import PatternError, SvgError

__all__ = ["Canvas", "face_to_canvas", "load_canvas"]


def face_to_canvas(x: float, y: float) -> tuple[float, float]:
    """Face units to canvas units: ``X = 500 + 400 x``, ``Y = 625 - 625 y``.

    Parameters
    ----------
    x, y : float
        Face units (x = ±1 the face edge at eye level, y = 0 the eye line, y up).

    Returns
    -------
    tuple of 2 floats
        Canvas ``(X, Y)``, y down.

    Examples
    --------
    >>> face_to_canvas(-0.55, 0.0)
    (280.0, 625.0)
    """
    return (500.0 + 400.0 * x, 625.0 - 625.0 * y)


@dataclasses.dataclass(frozen=True, eq=False)
class Canvas:
    """The face frame every pattern is drawn on.

    Attributes
    ----------
    landmarks : dict of str to tuple of 2 floats
        Named canvas points; ``*_r`` (subject's right) ones come with their ``*_l`` mirrors.
    outline : tuple of ndarray of shape (S, 4, 2)
        The head's frontal outline (crown, ears, jaw, chin) as closed cubic sub-paths,
        canvas units.
    hair : tuple of ndarray of shape (S, 4, 2)
        The hair above the hairline (发际), closed cubic sub-paths inside the outline,
        painted over the patterns so that the painted face ends at the hairline; empty when
        the canvas has none.
    view_box : tuple of 4 floats
        ``(0, 0, 1000, 1250)``.
    file : Path or None
        The file it was read from.
    """

    landmarks: dict[str, tuple[float, float]]
    outline: tuple[np.ndarray, ...] = ()
    view_box: tuple[float, float, float, float] = CANVAS
    file: Path | None = None
    hair: tuple[np.ndarray, ...] = ()

    @property
    def size(self) -> tuple[float, float]:
        """``(width, height)``, canvas units."""
        return (self.view_box[2], self.view_box[3])


def load_canvas(path: str | os.PathLike) -> Canvas:
    """Read ``canvas.toml``.

    The landmarks are the ``[landmarks]`` table (each ``name = [X, Y]``); the outline is the
    string ``outline`` (SVG path data), at the top level or, as FORMAT.md's example leaves
    open, inside ``[landmarks]`` when it was written after that table's header; the
    optional string ``hair`` (closed path data, the hair above the hairline) likewise. Optional
    ``viewbox`` and ``midline_x`` must agree with the canvas; other keys are ignored.

    Parameters
    ----------
    path : path-like
        The file.

    Returns
    -------
    Canvas
        The canvas with mirrored ``_l`` landmarks added.

    Raises
    ------
    PatternError
        A landmark is not two finite numbers inside the canvas, a ``_r`` landmark lies right
        of the midline, a ``_l`` one is given (they are derived), or the outline is missing
        or not closed path data. The message names the file and the field.
    """
    path = Path(path)
    doc = read_toml(path)
    table = doc.get("landmarks")
    if not isinstance(table, dict) or not table:
        raise PatternError(f"{path}: [landmarks]: expected a table of name = [X, Y], got "
                           f"{type(table).__name__ if table is not None else 'nothing'}")
    table = dict(table)
    for key in ("viewbox", "viewBox", "view_box"):
        if key in doc and doc[key] != list(CANVAS):
            raise PatternError(f"{path}: {key}: expected [0, 0, 1000, 1250], got {doc[key]!r}")
    if "midline_x" in doc and doc["midline_x"] != MIDLINE:
        raise PatternError(f"{path}: midline_x: expected 500, got {doc['midline_x']!r}")
    outline = doc.get("outline")
    if outline is None and isinstance(table.get("outline"), str):
        outline = table.pop("outline")
    hair = doc.get("hair")
    if hair is None and isinstance(table.get("hair"), str):
        hair = table.pop("hair")
    landmarks: dict[str, tuple[float, float]] = {}
    w, h = CANVAS[2], CANVAS[3]
    for name, value in table.items():
        where = f"{path}: landmarks.{name}"
        ok = isinstance(value, list) and len(value) == 2 and all(
            is_number(v) and math.isfinite(v)
            for v in value
        )
        if not ok:
            raise PatternError(f"{where}: expected [X, Y] (two finite numbers), got {value!r}")
        x, y = float(value[0]), float(value[1])
        if not (0 <= x <= w and 0 <= y <= h):
            raise PatternError(f"{where}: expected inside the canvas 0..1000 x 0..1250, "
                               f"got [{x:g}, {y:g}]")
        if name.endswith("_l"):
            raise PatternError(f"{where}: left-side landmarks are derived by mirroring: give "
                               f"{name[:-2]}_r instead")
        if name.endswith("_r") and x > MIDLINE:
            raise PatternError(f"{where}: a _r landmark lies on the subject's right "
                               f"(X <= 500), got X = {x:g}")
        landmarks[name] = (x, y)
        if name.endswith("_r"):
            landmarks[name[:-2] + "_l"] = (2.0 * MIDLINE - x, y)
    if not isinstance(outline, str) or not outline.strip():
        raise PatternError(f'{path}: outline: expected SVG path data "M ... Z", got '
                           f"{outline!r}")
    try:
        subpaths = parse_path(outline, where=f"{path}: outline")
    except SvgError as e:
        raise PatternError(str(e)) from None
    if not subpaths:
        raise PatternError(f"{path}: outline: expected a closed shape, got no area")
    hair_paths: list[np.ndarray] = []
    if hair is not None:
        if not isinstance(hair, str) or not hair.strip():
            raise PatternError(f'{path}: hair: expected SVG path data "M ... Z", got {hair!r}')
        try:
            hair_paths = parse_path(hair, where=f"{path}: hair")
        except SvgError as e:
            raise PatternError(str(e)) from None
    for s in (*subpaths, *hair_paths):
        s.flags.writeable = False
    return Canvas(landmarks, tuple(subpaths), CANVAS, path, tuple(hair_paths))
