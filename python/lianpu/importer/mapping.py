"""The importer's ``map.toml``: what the drawing cannot say by itself.

Every field is optional::

    name_zh = "关羽"                  # the makeup's names (default: the drawing's title)
    name_en = "Guan Yu"
    face_type = "整脸"
    credits = "Drawn in Inkscape by ..."
    pair_tolerance = 4.0              # canvas units (see lianpu.importer.pair)
    colour_distance = 6.0             # ΔE*ab (see lianpu.importer.colours)

    [landmarks]                       # place by these instead of the face outline:
    eye_centre_r = [120.5, 210.0]     # canvas landmark = [x, y] in the drawing's units
    eye_centre_l = [279.5, 210.0]
    chin = [200.0, 480.0]

    [classes]                         # shape id or label = class, "face" or "skip"
    path1234 = "brow"
    "Layer 2/blob" = "cheek"

    [motion]                          # shape id or label = "rigid" or "lattice"
    taiji = "rigid"                   # an emblem moved by a similarity, never squashed
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from lianpu._util.toml import check_fields, read_toml
from lianpu._util.validate import is_number
from lianpu.bank.schema import CLASSES, MOTIONS
from lianpu.errors import InputError

__all__ = ["ImportMap", "read_mapping"]

_FIELDS = ("name_zh", "name_en", "face_type", "credits", "pair_tolerance",
           "colour_distance", "landmarks", "classes", "motion")
#: What ``[classes]`` may say besides a class name.
SPECIAL = ("face", "skip")


class ImportMap(dict):
    """A checked ``map.toml`` (a dict of its fields, defaults filled in by the importer)."""


def read_mapping(mapping: str | os.PathLike | Mapping[str, Any] | None) -> ImportMap:
    """Read and check ``map.toml`` (or the same fields given as a dict).

    Parameters
    ----------
    mapping : path-like, mapping or None
        The file, its parsed content, or None for no mapping.

    Returns
    -------
    ImportMap
        The fields, checked.

    Raises
    ------
    InputError
        An unknown field, a wrong type, a landmark that is not ``[x, y]``, a class that is
        not one of the bank's (or ``face``/``skip``), a motion not in
        :data:`lianpu.bank.schema.MOTIONS`; the message names the file and field.
    """
    if mapping is None:
        return ImportMap()
    if isinstance(mapping, (str, os.PathLike)):
        where = str(Path(mapping))
        doc = read_toml(mapping, error=InputError)
    elif isinstance(mapping, Mapping):
        where, doc = "mapping", dict(mapping)
    else:
        raise InputError(f"mapping: expected a map.toml path or a dict, got "
                         f"{type(mapping).__name__}")
    check_fields(doc, where, _FIELDS, error=InputError)
    for field in ("name_zh", "name_en", "face_type", "credits"):
        if field in doc and not (isinstance(doc[field], str) and doc[field].strip()):
            raise InputError(f"{where}: {field}: expected a non-empty string, got "
                             f"{doc[field]!r}")
    for field in ("pair_tolerance", "colour_distance"):
        if field in doc:
            v = doc[field]
            if not (is_number(v) and math.isfinite(v) and v >= 0):
                raise InputError(f"{where}: {field}: expected a number >= 0, got {v!r}")
            doc[field] = float(v)
    marks = doc.get("landmarks", {})
    if not isinstance(marks, dict):
        raise InputError(f"{where}: landmarks: expected a table name = [x, y]")
    points = {}
    for name, value in marks.items():
        if not (isinstance(value, list) and len(value) == 2
                and all(is_number(v) and math.isfinite(v) for v in value)):
            raise InputError(f"{where}: landmarks.{name}: expected [x, y] (two finite "
                             f"numbers, drawing units), got {value!r}")
        points[name] = (float(value[0]), float(value[1]))
    doc["landmarks"] = points
    classes = doc.get("classes", {})
    if not isinstance(classes, dict):
        raise InputError(f"{where}: classes: expected a table shape id or label = class")
    for key, cls in classes.items():
        if cls not in CLASSES and cls not in SPECIAL:
            raise InputError(f"{where}: classes.{key}: expected a class "
                             f"({', '.join(CLASSES)}) or one of {SPECIAL}, got {cls!r}")
    doc["classes"] = dict(classes)
    motion = doc.get("motion", {})
    if not isinstance(motion, dict):
        raise InputError(f"{where}: motion: expected a table shape id or label = motion")
    for key, how in motion.items():
        if how not in MOTIONS:
            raise InputError(f"{where}: motion.{key}: expected one of {list(MOTIONS)}, "
                             f"got {how!r}")
    doc["motion"] = dict(motion)
    return ImportMap(doc)
