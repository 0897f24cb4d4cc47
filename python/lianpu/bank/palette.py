"""The palette of named traditional colours (``patterns/palette.toml``)."""

from __future__ import annotations

import os
import re
from pathlib import Path
from typing import NamedTuple

from lianpu._util.toml import read_toml
from lianpu.bank.schema import is_snake_case
from lianpu.errors import PatternError

__all__ = ["Colour", "load_palette", "parse_hex"]

_HEX = re.compile(r"#[0-9a-fA-F]{6}")


class Colour(NamedTuple):
    """A named colour of the palette.

    Attributes
    ----------
    name : str
        snake_case name (``"zhu_hong"``).
    hex : str
        ``"#rrggbb"``, lower case.
    zh, en : str
        Chinese and English names.
    """

    name: str
    hex: str
    zh: str = ""
    en: str = ""

    @property
    def rgb(self) -> tuple[int, int, int]:
        """``(r, g, b)``, 0..255."""
        return parse_hex(self.hex)


def parse_hex(value: str) -> tuple[int, int, int]:
    """``"#rrggbb"`` to ``(r, g, b)`` in 0..255.

    Parameters
    ----------
    value : str
        The colour.

    Returns
    -------
    tuple of 3 ints
        Red, green, blue.

    Examples
    --------
    >>> parse_hex("#ff8000")
    (255, 128, 0)
    """
    if not isinstance(value, str) or _HEX.fullmatch(value) is None:
        raise PatternError(f"colour: expected '#rrggbb', got {value!r}")
    return int(value[1:3], 16), int(value[3:5], 16), int(value[5:7], 16)


def load_palette(path: str | os.PathLike) -> dict[str, Colour]:
    """Read ``palette.toml``: ``name = { hex = "#rrggbb", zh = "…", en = "…" }`` lines.

    Parameters
    ----------
    path : path-like
        The file.

    Returns
    -------
    dict of str to Colour
        The colours by name, in file order.

    Raises
    ------
    PatternError
        A name is not snake_case, an entry is not a table, or ``hex``, ``zh`` or ``en`` is
        missing or malformed; the message names the file and the entry.
    """
    path = Path(path)
    doc = read_toml(path)
    out: dict[str, Colour] = {}
    for name, entry in doc.items():
        where = f"{path}: {name}"
        if not is_snake_case(name):
            raise PatternError(f"{where}: name: expected ASCII snake_case, got {name!r}")
        if not isinstance(entry, dict):
            raise PatternError(f"{where}: expected a table {{ hex = ..., zh = ..., en = ... }},"
                               f" got {type(entry).__name__}")
        unknown = set(entry) - {"hex", "zh", "en"}
        if unknown:
            raise PatternError(f"{where}: unknown field(s) {sorted(unknown)}: expected hex, "
                               "zh and en")
        hexv = entry.get("hex")
        if not isinstance(hexv, str) or _HEX.fullmatch(hexv) is None:
            raise PatternError(f"{where}: hex: expected '#rrggbb', got {hexv!r}")
        for field in ("zh", "en"):
            if not isinstance(entry.get(field), str) or not entry[field].strip():
                raise PatternError(f"{where}: {field}: expected a non-empty string, got "
                                   f"{entry.get(field)!r}")
        out[name] = Colour(name, hexv.lower(), entry["zh"].strip(), entry["en"].strip())
    if not out:
        raise PatternError(f"{path}: expected at least one colour, got none")
    return out
