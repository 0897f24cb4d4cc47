"""Reading the bank's TOML files with errors that name the file."""

from __future__ import annotations

import os
import sys
from pathlib import Path

from lianpu._util.files import read_bounded
from lianpu._util.validate import is_int
from lianpu.errors import LianpuError, PatternError

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.10
    import tomli as tomllib  # type: ignore[import-not-found, no-redef, unused-ignore]

__all__ = ["MAX_DEPTH", "check_fields", "read_toml"]

MAX_BYTES = 1_000_000
#: Deepest nesting of arrays and tables accepted (the bank's files nest 3 deep).
MAX_DEPTH = 32
_INT64 = (-(2**63), 2**63 - 1)


def read_toml(path: str | os.PathLike, *, max_bytes: int = MAX_BYTES,
              error: type[LianpuError] = PatternError) -> dict:
    """Parse a TOML file of the bank.

    Parameters
    ----------
    path : path-like
        The file.
    max_bytes : int, default 1_000_000
        Largest accepted size, bytes.
    error : LianpuError subclass, default PatternError
        The error raised, so that each reader raises its own kind (a missing file is also
        a :class:`~lianpu.errors.MissingFileError`).

    Returns
    -------
    dict
        The parsed document.

    Raises
    ------
    error
        The file is missing, too large, not UTF-8, not valid TOML, nested more than
        :data:`MAX_DEPTH` deep, or has an integer outside TOML's 64-bit range (which TOML
        requires a reader to refuse, and which no float conversion survives).
    """
    path = Path(path)
    data = read_bounded(path, max_bytes, error)
    try:
        doc = tomllib.loads(data.decode("utf-8"))
    except UnicodeDecodeError as e:
        raise error(f"{path}: expected UTF-8 text, got {e.reason}") from None
    except RecursionError:  # tomllib parses nested arrays and tables recursively
        raise error(f"{path}: not valid TOML: nested too deep (expected at most "
                           f"{MAX_DEPTH} levels)") from None
    except ValueError as e:  # TOMLDecodeError, or an integer of more than 4300 digits
        raise error(f"{path}: not valid TOML: {e}") from None
    _check_values(doc, path, "", 0, error)
    return doc


def _check_values(value, path: Path, key: str, depth: int, error: type[LianpuError]) -> None:
    if depth > MAX_DEPTH:
        raise error(f"{path}: {key}: nested too deep: expected at most {MAX_DEPTH} "
                           "levels of arrays and tables")
    if isinstance(value, dict):
        for k, v in value.items():
            _check_values(v, path, f"{key}.{k}" if key else k, depth + 1, error)
    elif isinstance(value, list):
        for i, v in enumerate(value):
            _check_values(v, path, f"{key}[{i}]", depth + 1, error)
    elif is_int(value) and not (
            _INT64[0] <= value <= _INT64[1]):
        raise error(f"{path}: {key}: expected an integer in TOML's 64-bit range, got "
                           f"one of {len(str(abs(value)))} digits")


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
