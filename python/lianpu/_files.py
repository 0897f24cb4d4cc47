"""Bundled data folders, bounded reads, and atomic writes that never overwrite silently."""

from __future__ import annotations

import contextlib
import errno
import os
import secrets
from pathlib import Path

from lianpu.errors import InputError, WriteError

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
    """Write ``data`` to ``path`` so that it is either all there or not there at all.

    The content goes to a file without a name in the destination folder (Linux
    ``O_TMPFILE``; elsewhere a hidden temporary file), is flushed to disk, and only then
    given its name: a reader, another process or a crash never sees a half-written file,
    and a run killed mid-write leaves the old file (or none) and no temporary file behind.
    Without ``overwrite`` the name is taken with a hard link, which fails if the file
    exists, so two processes writing the same new file never silently replace each other.

    Parameters
    ----------
    path : path-like
        Destination; its folder is created when missing.
    data : bytes or str
        Content; ``str`` is written as UTF-8.
    overwrite : bool, default False
        Replace an existing file (keeping its permissions). Without it an existing file is
        an error.

    Returns
    -------
    Path
        The path written.

    Raises
    ------
    InputError
        The file exists and ``overwrite`` is False.
    WriteError
        The file cannot be written (also an :class:`OSError`); the message names it.
    """
    path = Path(path)
    if not overwrite and os.path.lexists(path):
        raise _exists(path)
    payload = memoryview(data.encode("utf-8") if isinstance(data, str) else data)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        mode = path.stat().st_mode & 0o7777 if overwrite and path.is_file() else None
        folder = os.open(path.parent, os.O_RDONLY | os.O_DIRECTORY)
        try:
            fd, tmp = _unnamed_file(folder, path.name)
            try:
                for k in range(0, len(payload), _CHUNK):  # os.write may write less
                    view = payload[k:k + _CHUNK]
                    while view:
                        view = view[os.write(fd, view):]
                if mode is not None:
                    os.fchmod(fd, mode)
                os.fsync(fd)
                if tmp is None:
                    # Name the unnamed file: linkat through /proc follows the descriptor
                    # (the dir_fd makes os.link call linkat with AT_SYMLINK_FOLLOW).
                    source = f"/proc/self/fd/{fd}"
                    if overwrite:
                        tmp = _temporary_name(path.name)
                        os.link(source, tmp, dst_dir_fd=folder, follow_symlinks=True)
                        os.replace(tmp, path.name, src_dir_fd=folder, dst_dir_fd=folder)
                    else:
                        os.link(source, path.name, dst_dir_fd=folder, follow_symlinks=True)
                elif overwrite:
                    os.replace(tmp, path.name, src_dir_fd=folder, dst_dir_fd=folder)
                else:
                    _link_new(folder, tmp, path)
            finally:
                os.close(fd)
                if tmp is not None:
                    with contextlib.suppress(FileNotFoundError):
                        os.unlink(tmp, dir_fd=folder)
            # The new name is durable once the folder is flushed too. Best effort: not
            # every file system can flush a folder, and the file is complete either way.
            with contextlib.suppress(OSError):
                os.fsync(folder)
        finally:
            os.close(folder)
    except FileExistsError as e:
        if os.path.lexists(path):  # taken meanwhile (not a file where a folder should be)
            raise _exists(path) from None
        raise WriteError(f"{path}: cannot be written: {e.strerror or e}") from None
    except OSError as e:
        raise WriteError(f"{path}: cannot be written: {e.strerror or e}") from None
    return path


_CHUNK = 1 << 20


def _exists(path: Path) -> InputError:
    return InputError(f"{path}: exists; pass overwrite=True (or --force) to replace it")


def _temporary_name(name: str) -> str:
    return f".{name}.{secrets.token_hex(6)}.tmp"


def _unnamed_file(folder: int, name: str) -> tuple[int, str | None]:
    """An open file in ``folder``: unnamed (None) where the system allows, else named."""
    if hasattr(os, "O_TMPFILE") and os.path.isdir("/proc/self/fd"):
        try:
            return os.open(".", os.O_TMPFILE | os.O_WRONLY, 0o666, dir_fd=folder), None
        except OSError as e:
            # Not every file system has unnamed files; fall back to a named temporary.
            if e.errno not in (errno.EOPNOTSUPP, errno.EISDIR, errno.EINVAL):
                raise
    tmp = _temporary_name(name)
    return os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666, dir_fd=folder), tmp


def _link_new(folder: int, tmp: str, path: Path) -> None:
    # A hard link takes the name only if it is free, atomically.
    try:
        os.link(tmp, path.name, src_dir_fd=folder, dst_dir_fd=folder)
    except OSError as e:
        if e.errno not in (errno.EPERM, errno.EOPNOTSUPP, errno.EMLINK):
            raise
        # A file system without hard links: check, then rename (a race remains there).
        if os.path.lexists(path):
            raise FileExistsError(errno.EEXIST, "exists", str(path)) from None
        os.replace(tmp, path.name, src_dir_fd=folder, dst_dir_fd=folder)
