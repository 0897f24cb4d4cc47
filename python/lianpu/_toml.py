"""Reading the bank's TOML files with errors that name the file."""

from __future__ import annotations

import os
import sys
from pathlib import Path

from lianpu._files import read_bounded
from lianpu.errors import PatternError

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10
    import tomli as tomllib

__all__ = ["check_fields", "read_toml"]

MAX_BYTES = 1_000_000


def read_toml(path: str | os.PathLike, *, max_bytes: int = MAX_BYTES) -> dict:
    """Parse a TOML file of the bank.

    Parameters
    ----------
    path : path-like
        The file.
    max_bytes : int, default 1_000_000
        Largest accepted size, bytes.

    Returns
    -------
    dict
        The parsed document.

    Raises
    ------
    PatternError
        The file is missing, too large, not UTF-8 or not valid TOML.
    """
    path = Path(path)
    data = read_bounded(path, max_bytes, PatternError)
    try:
        return tomllib.loads(data.decode("utf-8"))
    except UnicodeDecodeError as e:
        raise PatternError(f"{path}: expected UTF-8 text, got {e.reason}") from None
    except tomllib.TOMLDecodeError as e:
        raise PatternError(f"{path}: not valid TOML: {e}") from None


def check_fields(table: dict, where: str, allowed, required=(), error=PatternError) -> None:
    """Refuse a TOML table with a field it may not have, or without one it must have.

    Parameters
    ----------
    table : dict
        The parsed table.
    where : str
        How to name it in the message (file and table, e.g. ``"x.toml: [brow]"``).
    allowed : iterable of str
        Every field it may have.
    required : iterable of str, default ()
        The fields it must have.
    error : exception class, default PatternError
        Raised, with the field named.
    """
    allowed = sorted(allowed)
    unknown = sorted(set(table) - set(allowed))
    if unknown:
        raise error(f"{where}.{unknown[0]}: unknown field: expected only {allowed}")
    for field in required:
        if field not in table:
            raise error(f"{where}.{field}: missing field")
