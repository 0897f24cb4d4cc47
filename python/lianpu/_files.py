"""Writing files without ever losing what is there: atomic, and no silent overwrite."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from lianpu.errors import InputError

__all__ = ["bundled_folder", "read_bounded", "write_atomic"]


def bundled_folder(name: str, markers: tuple[str, ...], env: str) -> Path | None:
    """A data folder that ships with lianpu (``patterns``, ``au_bank``), or None.

    Looked up in order: the environment variable ``env``; ``name/`` inside the installed
    package (wheels); the repository's ``name/`` beside ``python/lianpu/`` (development
    tree). A candidate counts when it holds one of the ``markers`` files.
    """
    override = os.environ.get(env)
    if override:
        return Path(override)
    here = Path(__file__).resolve().parent
    for candidate in (here / name, here.parent.parent / name):
        if any((candidate / m).is_file() for m in markers):
            return candidate
    return None


def read_bounded(path: str | os.PathLike, max_bytes: int, error: type[Exception]) -> bytes:
    """The bytes of a file that may come from anyone, refusing one larger than ``max_bytes``.

    Parameters
    ----------
    path : path-like
        The file.
    max_bytes : int
        The largest size accepted.
    error : exception class
        Raised (with the path and the reason) when the file cannot be read or is too large.

    Returns
    -------
    bytes
        The content.
    """
    path = Path(path)
    try:
        with open(path, "rb") as f:
            data = f.read(max_bytes + 1)  # never more than the limit, whatever stat says
    except OSError as e:
        raise error(f"{path}: cannot be read: {e.strerror or e}") from None
    if len(data) > max_bytes:
        raise error(f"{path}: too large: expected at most {max_bytes} bytes")
    return data


def write_atomic(path: str | os.PathLike, data: bytes | str, *, overwrite: bool = False) -> Path:
    """Write ``data`` to ``path`` through a temporary file and a rename.

    A reader (or a crash) never sees a half-written file.

    Parameters
    ----------
    path : path-like
        Destination; its folder is created when missing.
    data : bytes or str
        Content; ``str`` is written as UTF-8.
    overwrite : bool, default False
        Replace an existing file. Without it an existing file is an error.

    Returns
    -------
    Path
        The path written.
    """
    path = Path(path)
    if path.exists() and not overwrite:
        raise InputError(f"{path}: exists; pass overwrite=True (or --force) to replace it")
    path.parent.mkdir(parents=True, exist_ok=True)
    payload = data.encode("utf-8") if isinstance(data, str) else data
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(payload)
            f.flush()
            os.fsync(f.fileno())
        # mkstemp makes the file private; give it the mode of an ordinary new file.
        os.chmod(tmp, path.stat().st_mode & 0o777 if path.exists() else 0o644)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path
