"""Bundled data folders, bounded reads, and atomic writes that never overwrite silently."""

from __future__ import annotations

import contextlib
import errno
import hashlib
import os
import re
import secrets
import shutil
import stat
from collections.abc import Callable, Iterator
from pathlib import Path

from lianpu.errors import InputError, WriteError, missing_file_error

__all__ = ["bundled_folder", "excerpt", "read_bounded", "staged_file", "staged_folder",
           "sweep_stale", "write_atomic"]


def bundled_folder(name: str, markers: tuple[str, ...], env: str) -> Path | None:
    """A data folder that ships with lianpu (``patterns``, ``au_bank``), or None.

    Looked up in order: the environment variable ``env``; ``name/`` inside the installed
    package (wheels); the repository's ``name/`` beside ``python/lianpu/`` (development
    tree). A candidate counts when it holds one of the ``markers`` files.
    """
    override = os.environ.get(env)
    if override:
        return Path(override)
    here = Path(__file__).resolve().parent.parent  # the lianpu package folder
    for candidate in (here / name, here.parent.parent / name):
        if any((candidate / m).is_file() for m in markers):
            return candidate
    return None


#: Longest quotation of a user value in a message, characters.
EXCERPT = 80


def excerpt(value, limit: int = EXCERPT) -> str:
    """``repr(value)``, cut to about ``limit`` characters, for quoting in a message.

    An error message names what came, but a value may be a 990 KB id or a table of 240 000
    rows: the start is quoted and the length given.
    """
    text = value if isinstance(value, str) else None
    shown = repr(value) if text is None else repr(text[:limit])
    if text is not None and len(text) > limit:
        return f"{shown[:-1]}...{shown[-1]} ({len(text)} characters)"
    if text is None and len(shown) > limit:
        return f"{shown[:limit]}... ({len(shown)} characters)"
    return shown


def read_bounded(path: str | os.PathLike, max_bytes: int, error: type[Exception], *,
                 hint: str = "") -> bytes:
    """The bytes of a file that may come from anyone, refusing one larger than ``max_bytes``.

    Parameters
    ----------
    path : path-like
        The file.
    max_bytes : int
        The largest size accepted.
    error : exception class
        Raised (with the path and the reason) when the file cannot be read or is too large.
    hint : str, optional
        Added to the message of a file too large: how to raise the limit.

    Returns
    -------
    bytes
        The content.
    """
    path = Path(path)
    try:
        # O_NONBLOCK: opening a FIFO for reading would wait for a writer, forever; opened
        # without waiting, anything but a regular file is refused before a byte is read.
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
        with open(fd, "rb") as f:
            if not stat.S_ISREG(os.fstat(fd).st_mode):
                raise error(f"{path}: cannot be read: not a regular file (a FIFO, device or "
                            "socket): expected a file")
            os.set_blocking(fd, True)
            # Never more than the limit, whatever stat says; but no buffer of the limit's
            # size either (read(n) allocates n bytes first): the size stat gives, then, for a
            # file that grows meanwhile, the rest up to the limit.
            size = os.fstat(fd).st_size
            data = f.read(min(size, max_bytes) + 1)
            if size < len(data) <= max_bytes:
                data += f.read(max_bytes + 1 - len(data))
    except FileNotFoundError:
        raise missing_file_error(error)(f"{path}: cannot be read: no such file") from None
    except OSError as e:
        raise error(f"{path}: cannot be read: {e.strerror or e}") from None
    if len(data) > max_bytes:
        raise error(f"{path}: too large: expected at most {max_bytes} bytes"
                    + (f"; {hint}" if hint else ""))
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
    return f".{_short(name)}.{secrets.token_hex(6)}.tmp"


# A file name has at most 255 bytes; the hidden names add up to about 45 to the target's.
_MAX_STEM = 160


def _short(name: str) -> str:
    """``name``, or for a long one a prefix and a hash of it.

    So that any valid target name leaves room for the hidden suffixes; the hash keeps two
    long names apart.
    """
    encoded = name.encode("utf-8", "surrogateescape")
    if len(encoded) <= _MAX_STEM:
        return name
    digest = hashlib.sha256(encoded).hexdigest()[:16]
    return encoded[:_MAX_STEM - 17].decode("utf-8", "ignore") + "~" + digest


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


# -- streamed outputs: a file or folder written piece by piece, then named ------------------

# Hidden names beside the destination, ``.<name>.<pid>-<hex><suffix>``: the pid lets a later
# run tell the leftovers of a killed process from the work of a live one.
_STAGED = ".lianpu-tmp"  # being written
_ASIDE = ".lianpu-old"  # a replaced folder, moved aside for the moment of the swap


def _staged_name(path: Path, suffix: str) -> Path:
    return path.parent / f".{_short(path.name)}.{os.getpid()}-{secrets.token_hex(4)}{suffix}"


def _alive(pid: int) -> bool:
    if pid == os.getpid():
        return True
    if pid <= 0:  # os.kill would probe a process group, not a process
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (OverflowError, ValueError):  # not a pid any process can have: never ours
        return False
    except PermissionError:  # another user's process
        return True
    return True


def sweep_stale(path: str | os.PathLike) -> None:
    """Clean up after exports to ``path`` that were killed (same machine, POSIX).

    A staged temporary whose process no longer runs is deleted. A folder that was moved
    aside to be replaced, by a process killed before the new one took its name, is put
    back when nothing has the name: a killed run never loses the previous result.
    """
    path = Path(path)
    if os.name != "posix":  # os.kill(pid, 0) would not be a harmless probe elsewhere
        return
    pattern = re.compile(rf"\.{re.escape(_short(path.name))}\.(\d+)-[0-9a-f]+"
                         rf"({re.escape(_STAGED)}|{re.escape(_ASIDE)})")
    try:
        entries = list(os.scandir(path.parent))
    except OSError:
        return
    for entry in entries:
        match = pattern.fullmatch(entry.name)
        if match is None or _alive(int(match.group(1))):
            continue
        if match.group(2) == _ASIDE and not os.path.lexists(path):
            with contextlib.suppress(OSError):
                os.rename(entry.path, path)
                continue
        if entry.is_dir(follow_symlinks=False):
            shutil.rmtree(entry.path, ignore_errors=True)
        else:
            with contextlib.suppress(FileNotFoundError):
                os.unlink(entry.path)


@contextlib.contextmanager
def _as_write_error(path: Path) -> Iterator[None]:
    """An OSError in the block becomes the WriteError naming ``path``."""
    try:
        yield
    except WriteError:
        raise
    except OSError as e:
        raise WriteError(f"{path}: cannot be written: {e.strerror or e}") from None


@contextlib.contextmanager
def staged_file(path: str | os.PathLike, *, overwrite: bool = False) -> Iterator[Path]:
    """A hidden file beside ``path`` to write (by any program), named ``path`` when done.

    For outputs streamed by another program (ffmpeg writes an MP4 itself), where
    :func:`write_atomic` cannot hold the content. If the block raises, or the process is
    killed, nothing appears under ``path``; a killed run's temporary is removed by the next
    export to the same name (:func:`sweep_stale`).

    Parameters
    ----------
    path : path-like
        The destination.
    overwrite : bool, default False
        Replace an existing file; without it the name is taken with a hard link, which
        fails if the file exists meanwhile.

    Yields
    ------
    Path
        The temporary file (created empty, with the permissions of a new file).

    Raises
    ------
    InputError
        ``path`` exists (without ``overwrite``) or is a folder.
    WriteError
        The file cannot be written.
    """
    path = Path(path)
    with _as_write_error(path):
        path.parent.mkdir(parents=True, exist_ok=True)
        sweep_stale(path)
        tmp = _staged_name(path, _STAGED)
        # os.open with 0o666, not mkstemp (0o600): the umask decides, as for any new file.
        os.close(os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666))
    try:
        with _as_write_error(path):  # the disk filled up (no space, a quota) while written
            yield tmp
        try:
            fd = os.open(tmp, os.O_RDONLY)
            try:
                os.fsync(fd)
            finally:
                os.close(fd)
            if path.is_dir():
                raise InputError(f"{path}: is a folder: expected a file name")
            if overwrite:
                os.replace(tmp, path)
            else:
                folder = os.open(path.parent, os.O_RDONLY | os.O_DIRECTORY)
                try:
                    _link_new(folder, tmp.name, path)
                finally:
                    os.close(folder)
        except FileExistsError:
            raise _exists(path) from None
        except OSError as e:
            raise WriteError(f"{path}: cannot be written: {e.strerror or e}") from None
    finally:
        tmp.unlink(missing_ok=True)


@contextlib.contextmanager
def staged_folder(path: str | os.PathLike, *, overwrite: bool = False,
                  replaceable: Callable[[Path], None] | None = None) -> Iterator[Path]:
    """A hidden folder beside ``path`` to fill, renamed to ``path`` when done.

    Parameters
    ----------
    path : path-like
        The destination folder.
    overwrite : bool, default False
        Replace an existing folder (after ``replaceable`` agrees).
    replaceable : callable, optional
        Called with ``path`` just before an existing folder is replaced; it raises to
        refuse (say, a folder holding files the export did not make).

    Yields
    ------
    Path
        The temporary folder.

    Raises
    ------
    InputError
        ``path`` exists and ``overwrite`` is False.
    WriteError
        The folder cannot be written.

    Notes
    -----
    A folder cannot be renamed over a non-empty one, so an old folder is first moved aside
    to a hidden name, the new one takes the name, and the old one is deleted. A run killed
    between the two renames leaves the old folder aside; :func:`sweep_stale`, which every
    staged export to the same name runs first, puts it back.
    """
    path = Path(path)
    with _as_write_error(path):
        path.parent.mkdir(parents=True, exist_ok=True)
        sweep_stale(path)
        tmp = _staged_name(path, _STAGED)
        os.mkdir(tmp, 0o777)  # the umask decides, as for any new folder
    try:
        with _as_write_error(path):  # the disk filled up (no space, a quota) while written
            yield tmp
        with _as_write_error(path):
            if os.path.lexists(path):
                if not overwrite:
                    raise _exists(path)
                if replaceable is not None:
                    replaceable(path)
                aside = _staged_name(path, _ASIDE)
                os.rename(path, aside)
                os.rename(tmp, path)
                _remove(aside)
            else:
                os.rename(tmp, path)
    finally:
        if os.path.lexists(tmp):
            _remove(tmp)


def _remove(path: Path) -> None:
    """Delete a staged or replaced folder.

    A symbolic link (to a folder) is unlinked, not followed: a replaced link leaves no
    hidden link behind, and its target is kept.
    """
    if os.path.islink(path):
        with contextlib.suppress(FileNotFoundError):
            os.unlink(path)
    else:
        shutil.rmtree(path, ignore_errors=True)


def folder_stamp(*roots: Path, suffixes: tuple[str, ...] = (".toml", ".svg"),
                 skip: tuple[str, ...] = ("authoring",)) -> tuple:
    """What identifies the state of data folders: every data file's path, size and mtime.

    A bank cached per folder is reused while its folders' stamp is unchanged, so an edited,
    added or removed file gives a fresh bank at the next construction.

    Parameters
    ----------
    *roots : Path
        The folders, walked recursively.
    suffixes : tuple of str
        The files that count.
    skip : tuple of str
        Sub-folders not walked (the authoring tools beside a bank).
    """
    out = []
    pending = [os.fspath(r) for r in roots]
    while pending:
        folder = pending.pop()
        try:
            entries = list(os.scandir(folder))
        except OSError:
            continue
        for entry in entries:
            try:
                if entry.is_dir():
                    if entry.name not in skip:
                        pending.append(entry.path)
                elif entry.name.endswith(suffixes):
                    st = entry.stat()
                    out.append((entry.path, st.st_size, st.st_mtime_ns))
            except OSError:
                continue
    return tuple(sorted(out))
