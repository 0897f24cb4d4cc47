"""Readers for real AU-intensity files: OpenFace FeatureExtraction and Py-Feat Fex CSVs.

Written to the documented formats (shared/reference/facs-and-au-data.md §2):

- **OpenFace** 2.x (``frame, face_id, timestamp, confidence, success, ...``) and 1.x (no
  ``face_id``) sequence CSVs, ``", "`` or ``","`` separators. Channels are ``AUxx_r``
  (intensity 0-5, **divided by 5** to 0-1) and ``AUxx_c`` (presence 0/1, parsed as float
  whatever its precision). Frames with ``success = 0`` carry zeros; they are held at the
  last successful frame (default), skipped, or kept as written.
- **Py-Feat** Fex CSVs: the AUs ``AU01 ... AU43`` (0-1) and, when present, the 52
  MediaPipe blendshapes (``_neutral``, ``browDownLeft`` ... ``noseSneerRight``, 0-1,
  Left/Right relative to the subject). Rows whose channels are empty or NaN (no face) are
  failed frames, handled like OpenFace's ``success = 0``.

Every value is **clamped into [0, 1]** by the reader (OpenFace's regressors overshoot
slightly, and :class:`lianpu.Expression` refuses values outside [0, 1]). Timestamps are in
seconds, taken from the file (OpenFace ``timestamp``; Py-Feat ``frame / fps`` when ``fps``
is given, else ``approx_time``, which has whole-second resolution).

Files that are not what they claim raise :class:`AUDataError` naming the file, the line
and the column.
"""

from __future__ import annotations

import csv
import math
import os
import re
from array import array
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from lianpu._util.files import excerpt, read_bounded
from lianpu._util.optional import require
from lianpu._util.summary import few_names, time_span
from lianpu._util.validate import is_int, is_number
from lianpu.errors import AUDataError

__all__ = [
    "BLENDSHAPES",
    "PYFEAT_AUS",
    "AUDataError",
    "AUTrack",
    "read_au_file",
    "read_openface",
    "read_pyfeat",
]

#: Budget of a CSV's size, bytes (its reading holds about twice that): 200 MB is some two
#: hours of OpenFace output at 30 fps.
MAX_BYTES = 200_000_000

#: The 20 AU columns of a Py-Feat Fex (0-1).
PYFEAT_AUS = ("AU01", "AU02", "AU04", "AU05", "AU06", "AU07", "AU09", "AU10", "AU11", "AU12",
              "AU14", "AU15", "AU17", "AU20", "AU23", "AU24", "AU25", "AU26", "AU28", "AU43")

#: The 52 MediaPipe Face Landmarker blendshapes in tensor order (subject-relative sides).
BLENDSHAPES = tuple("""
_neutral browDownLeft browDownRight browInnerUp browOuterUpLeft browOuterUpRight cheekPuff
cheekSquintLeft cheekSquintRight eyeBlinkLeft eyeBlinkRight eyeLookDownLeft eyeLookDownRight
eyeLookInLeft eyeLookInRight eyeLookOutLeft eyeLookOutRight eyeLookUpLeft eyeLookUpRight
eyeSquintLeft eyeSquintRight eyeWideLeft eyeWideRight jawForward jawLeft jawOpen jawRight
mouthClose mouthDimpleLeft mouthDimpleRight mouthFrownLeft mouthFrownRight mouthFunnel
mouthLeft mouthLowerDownLeft mouthLowerDownRight mouthPressLeft mouthPressRight mouthPucker
mouthRight mouthRollLower mouthRollUpper mouthShrugLower mouthShrugUpper mouthSmileLeft
mouthSmileRight mouthStretchLeft mouthStretchRight mouthUpperUpLeft mouthUpperUpRight
noseSneerLeft noseSneerRight""".split())

_OF_AU = re.compile(r"AU\d\d_[rc]")
_FAILED = ("hold", "skip", "keep")


@dataclass(frozen=True)
class AUTrack:
    """Per-frame AU channels read from a file.

    Attributes
    ----------
    timestamps : ndarray of shape (F,)
        Seconds, from the file.
    values : ndarray of shape (F, C)
        float64 in [0, 1] (clamped), one column per channel.
    channels : tuple of str
        Channel names as in the file (``"AU12_r"``, ``"AU12"``, ``"mouthSmileLeft"``).
    source : str
        ``"openface1"``, ``"openface2"`` or ``"pyfeat"``.
    success : ndarray of shape (F,)
        bool: False where the tracker failed (values held or kept as written).
    path : Path or None
        The file read.
    """

    timestamps: np.ndarray
    values: np.ndarray
    channels: tuple[str, ...]
    source: str
    success: np.ndarray
    path: Path | None = None

    def __len__(self) -> int:
        return len(self.timestamps)

    def __repr__(self) -> str:
        return (f"<AUTrack {self.source}: {len(self)} frames, {time_span(self.timestamps)}, "
                f"{len(self.channels)} channels ({few_names(self.channels)}), "
                f"{int(np.count_nonzero(self.success))} tracked"
                f"{f', from {self.path.name}' if self.path is not None else ''}>")

    def to_pandas(self):
        """The track as a DataFrame: one column per channel, ``success``, indexed by time.

        Returns
        -------
        pandas.DataFrame
            Index ``time`` (seconds); the channels' values (0..1) and the bool ``success``.

        Raises
        ------
        MissingExtraError
            pandas is not installed (``pip install "lianpu[pandas]"``).
        """
        pd = require("pandas", "AUTrack.to_pandas")
        frame = pd.DataFrame(self.values, columns=list(self.channels),
                             index=pd.Index(self.timestamps, name="time"))
        frame["success"] = self.success
        return frame

    def channel(self, name: str) -> np.ndarray:
        """The values ``(F,)`` of one channel (0..1)."""
        if name not in self.channels:
            raise AUDataError(f"channel {name!r}: not in this {self.source} track (expected "
                              f"one of {', '.join(self.channels)})")
        return self.values[:, self.channels.index(name)]


# -- shared CSV handling ----------------------------------------------------------------------

def _text(path: Path, what: str, max_bytes: int) -> str:
    if not is_int(max_bytes) or max_bytes < 1:
        raise AUDataError(f"max_bytes: expected a positive integer (a budget), got "
                          f"{excerpt(max_bytes)}")
    data = read_bounded(path, max_bytes, AUDataError,
                        hint="raise it with max_bytes= (--max-bytes on the command line)")
    if data.startswith((b"\xff\xfe", b"\xfe\xff")):
        raise AUDataError(f"{path}: expected UTF-8 text ({what} CSV), got UTF-16 (its "
                          "byte-order mark): save the file as UTF-8")
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as e:
        line = data[:e.start].count(b"\n") + 1
        raise AUDataError(f"{path}: line {line}: expected UTF-8 text ({what} CSV), got "
                          f"{e.reason} at byte {e.start}") from None
    if "\x00" in text:
        raise AUDataError(f"{path}: expected UTF-8 text ({what} CSV), got NUL bytes "
                          "(UTF-16 or a binary file?)")
    return text


# A line and its end (LF, CRLF or a lone CR, as csv's own reading of newline=""), or the
# last line without one.
_LINE = re.compile(r"[^\r\n]*(?:\r\n|\r|\n)|[^\r\n]+\Z")


class _Csv:
    """A tracker CSV read once: its header, then its data rows one at a time.

    The rows are parsed as they are iterated and never held, so a reader keeps only the
    columns it converts: the memory is the text (about the file's size) and those numbers,
    not a list of every field of every row (18 times the file's size).
    """

    def __init__(self, path: Path, what: str, max_bytes: int):
        self.path, self.what = path, what
        text = _text(path, what, max_bytes)
        lines = (m.group() for m in _LINE.finditer(text))
        self._reader = csv.reader(lines, skipinitialspace=True)
        first = self._next()
        if first is None or not any(c.strip() for c in first):
            raise AUDataError(f"{path}: empty file: expected a {what} CSV with a header line")
        self.header = [c.strip() for c in first]
        seen: dict[str, int] = {}
        for k, name in enumerate(self.header, start=1):
            if name and name in seen:
                # Channels are looked up by name: a second column of the same name would be
                # read from the first one.
                raise AUDataError(f"{path}: line 1: column {name!r} appears twice (columns "
                                  f"{seen[name]} and {k}): expected unique column names")
            seen[name] = k

    def _next(self) -> list[str] | None:
        try:
            return next(self._reader, None)
        except csv.Error as e:  # a field over csv.field_size_limit(), a stray quote
            raise AUDataError(f"{self.path}: line {self._reader.line_num}: not a {self.what} "
                              f"CSV row: {e}") from None

    def rows(self):
        """``(line number, fields)`` of every data row; refuses a file with none."""
        count = 0
        while (row := self._next()) is not None:
            if not row:  # blank line (e.g. a trailing one)
                continue
            n = self._reader.line_num
            if len(row) != len(self.header):
                raise AUDataError(f"{self.path}: line {n}: truncated or malformed row: "
                                  f"expected {len(self.header)} columns (as in the header), "
                                  f"got {len(row)}")
            count += 1
            yield n, row
        if not count:
            raise AUDataError(f"{self.path}: no data rows: expected at least one frame after "
                              "the header")


def _number(text: str, path: Path, line: int, column: str, *, empty_nan: bool = False) -> float:
    s = text.strip()
    if empty_nan and s.lower() in ("", "nan"):
        return math.nan
    try:
        v = float(s)
    except ValueError:
        raise AUDataError(f"{path}: line {line}, column {column!r}: expected a number, got "
                          f"{text!r}") from None
    if not math.isfinite(v):  # NaN marks a failed frame only where empty_nan says so
        raise AUDataError(f"{path}: line {line}, column {column!r}: expected a finite "
                          f"number{' (or empty for no face)' if empty_nan else ''}, got "
                          f"{text!r}")
    return v


def _column(header: list[str], name: str, path: Path, what: str) -> int:
    if name not in header:
        raise AUDataError(f"{path}: missing column {name!r}: expected a {what} CSV with it "
                          "in the header")
    return header.index(name)


def _apply_failed(values: np.ndarray, ok: np.ndarray, failed: str):
    keep = np.ones(len(ok), dtype=bool)
    if failed == "skip":
        keep = ok.copy()
    elif failed == "hold":
        last = np.zeros(values.shape[1])  # neutral until the first successful frame
        for i in range(len(ok)):
            if ok[i]:
                last = values[i]
            else:
                values[i] = last
    return keep


def _check_failed(failed: str) -> None:
    if failed not in _FAILED:
        raise AUDataError(f"failed: expected one of {', '.join(_FAILED)}, got {failed!r}")


def _check_fps(fps) -> None:
    if fps is not None and not (is_number(fps)
                                and math.isfinite(fps) and fps > 0):
        raise AUDataError(f"fps: expected a positive number, got {excerpt(fps)}")


# -- OpenFace ----------------------------------------------------------------------------------

def read_openface(path: str | os.PathLike, *, failed: str = "hold",
                  face_id: int | None = None, max_bytes: int = MAX_BYTES) -> AUTrack:
    """Read an OpenFace FeatureExtraction CSV (1.x or 2.x layout).

    Parameters
    ----------
    path : path-like
        The CSV (UTF-8; ``", "`` or ``","`` separators).
    failed : {"hold", "skip", "keep"}, default "hold"
        Frames with ``success = 0``: hold the last successful frame's values (neutral before
        the first), drop them, or keep the zeros OpenFace writes.
    face_id : int, optional
        The face to read from a multi-face 2.x file; needed only when it has several.
    max_bytes : int, default :data:`MAX_BYTES`
        Budget: a larger file is refused before it is read.

    Returns
    -------
    AUTrack
        Channels ``AUxx_r`` (intensity / 5) and ``AUxx_c`` (presence), in file order, all
        clamped into [0, 1]; timestamps in seconds from the ``timestamp`` column; source
        ``"openface2"`` when the file has ``face_id``, else ``"openface1"``.

    Raises
    ------
    AUDataError
        Not UTF-8, empty, a missing ``timestamp``/``success``/AU column, a column name
        given twice, a truncated row, a non-numeric or non-finite value (file, line and
        column named), or several faces without ``face_id``.
    """
    _check_failed(failed)
    path = Path(path)
    return _openface(_Csv(path, "OpenFace", max_bytes), failed, face_id)


def _openface(table: _Csv, failed: str, face_id: int | None) -> AUTrack:
    path, header = table.path, table.header
    it = _column(header, "timestamp", path, "OpenFace")
    isuc = _column(header, "success", path, "OpenFace")
    channels = [h for h in header if _OF_AU.fullmatch(h)]
    if not any(c.endswith("_r") for c in channels):
        raise AUDataError(f"{path}: missing AU columns: expected AUxx_r intensity columns "
                          "(run FeatureExtraction with -aus), got none")
    idx = [header.index(c) for c in channels]
    source = "openface2" if "face_id" in header else "openface1"
    if source == "openface1" and face_id not in (None, 0):
        raise AUDataError(f"{path}: face_id {face_id}: a 1.x file has one face only")
    ifid = header.index("face_id") if source == "openface2" else None
    # One pass, straight into typed arrays (8 bytes a number): only the columns used.
    id_buf, time_buf, ok_buf, value_buf = array("d"), array("d"), array("b"), array("d")
    for n, row in table.rows():
        if ifid is not None:
            id_buf.append(_number(row[ifid], path, n, "face_id"))
        time_buf.append(_number(row[it], path, n, "timestamp"))
        ok_buf.append(_number(row[isuc], path, n, "success") != 0)
        value_buf.extend(_number(row[i], path, n, c) for i, c in zip(idx, channels, strict=True))
    times, ok = np.frombuffer(time_buf), np.frombuffer(ok_buf, dtype=np.int8).astype(bool)
    values = np.frombuffer(value_buf).reshape(len(times), len(channels))
    if ifid is not None:
        ids = np.frombuffer(id_buf)
        faces = sorted({int(i) for i in np.unique(ids)})
        if face_id is None and len(faces) > 1:
            raise AUDataError(f"{path}: several faces (face_id {faces}): pass face_id to "
                              "choose one")
        if face_id is not None:
            mine = ids == face_id
            if not mine.any():
                raise AUDataError(f"{path}: face_id {face_id}: not in the file (expected one "
                                  f"of {faces})")
            times, ok, values = times[mine], ok[mine], values[mine]
    scale = np.array([0.2 if c.endswith("_r") else 1.0 for c in channels])
    values = np.clip(values * scale, 0.0, 1.0)
    keep = _apply_failed(values, ok, failed)
    return AUTrack(times[keep], values[keep], tuple(channels), source, ok[keep], path)


# -- Py-Feat -----------------------------------------------------------------------------------

def _approx_time(text: str, path: Path, line: int) -> float:
    try:
        parts = [float(p) for p in text.strip().split(":")]
    except ValueError:
        parts = []
    if not 1 <= len(parts) <= 3 or not all(math.isfinite(p) for p in parts):
        raise AUDataError(f"{path}: line {line}, column 'approx_time': expected MM:SS or "
                          f"HH:MM:SS, got {text!r}")
    secs = 0.0
    for p in parts:
        secs = 60.0 * secs + p
    return secs


def read_pyfeat(path: str | os.PathLike, *, failed: str = "hold",
                fps: float | None = None, max_bytes: int = MAX_BYTES) -> AUTrack:
    """Read a Py-Feat Fex CSV (Detector v1 or Detectorv2).

    Parameters
    ----------
    path : path-like
        The CSV written by ``Fex.to_csv``.
    failed : {"hold", "skip", "keep"}, default "hold"
        Rows whose channels are empty or NaN (no face found): hold the last good frame
        (neutral before the first), drop them, or keep them as zeros.
    fps : float, optional
        Frames per second of the video: timestamps become ``frame / fps``. Without it they
        come from ``approx_time`` (whole seconds, so several frames share a time).
    max_bytes : int, default :data:`MAX_BYTES`
        Budget: a larger file is refused before it is read.

    Returns
    -------
    AUTrack
        Channels: the AU columns present (of :data:`PYFEAT_AUS`) then the blendshapes
        present (of :data:`BLENDSHAPES`), values clamped into [0, 1]; source ``"pyfeat"``.
        A file with several faces per frame keeps the first row of each frame.

    Raises
    ------
    AUDataError
        Not UTF-8, empty, no AU or blendshape columns, no ``frame``/``approx_time`` column
        for the timestamps, a column name given twice, a truncated row, or a value that is
        neither a finite number nor empty/NaN (file, line and column named).
    """
    _check_failed(failed)
    _check_fps(fps)
    path = Path(path)
    return _pyfeat(_Csv(path, "Py-Feat", max_bytes), failed, fps)


def _pyfeat(table: _Csv, failed: str, fps: float | None) -> AUTrack:
    path, header = table.path, table.header
    channels = [c for c in PYFEAT_AUS if c in header] + [c for c in BLENDSHAPES if c in header]
    if not channels:
        raise AUDataError(f"{path}: missing AU columns: expected Py-Feat AU columns "
                          f"({', '.join(PYFEAT_AUS[:3])}, ...) or MediaPipe blendshapes, "
                          "got none")
    idx = [header.index(c) for c in channels]
    if fps is not None:
        _column(header, "frame", path, "Py-Feat (with fps)")
    else:
        iat = _column(header, "approx_time", path, "Py-Feat (or pass fps)")
    ifr = header.index("frame") if "frame" in header else None
    seen = set()
    # One pass, straight into typed arrays (8 bytes a number): only the columns used.
    time_buf, value_buf, ok_buf = array("d"), array("d"), array("b")
    for n, row in table.rows():
        if ifr is not None:
            frame = _number(row[ifr], path, n, "frame")
            if frame in seen:
                continue
            seen.add(frame)
        time_buf.append(frame / fps if fps is not None else _approx_time(row[iat], path, n))
        v = [_number(row[i], path, n, c, empty_nan=True)
             for i, c in zip(idx, channels, strict=True)]
        ok_buf.append(all(math.isfinite(x) for x in v))
        value_buf.extend(x if math.isfinite(x) else 0.0 for x in v)
    times = np.frombuffer(time_buf)
    values = np.clip(np.frombuffer(value_buf).reshape(len(times), len(channels)), 0.0, 1.0)
    ok = np.frombuffer(ok_buf, dtype=np.int8).astype(bool)
    keep = _apply_failed(values, ok, failed)
    return AUTrack(times[keep], values[keep], tuple(channels), "pyfeat", ok[keep], path)


def read_au_file(path: str | os.PathLike, *, failed: str = "hold", max_bytes: int = MAX_BYTES,
                 **options) -> AUTrack:
    """Read an OpenFace or Py-Feat CSV, recognised by its header.

    Parameters
    ----------
    path : path-like
        The CSV.
    failed : {"hold", "skip", "keep"}, default "hold"
        Failed frames, as in :func:`read_openface`.
    max_bytes : int, default :data:`MAX_BYTES`
        Budget: a larger file is refused before it is read.
    **options
        ``face_id`` (OpenFace) or ``fps`` (Py-Feat).

    Returns
    -------
    AUTrack
        As the matching reader returns.

    Raises
    ------
    AUDataError
        Neither format, or the reader's errors.
    """
    path = Path(path)
    _check_failed(failed)
    unknown = sorted(set(options) - {"face_id", "fps"})
    if unknown:
        raise AUDataError(f"{unknown[0]}: unknown option: expected face_id (OpenFace) or fps "
                          "(Py-Feat)")
    table = _Csv(path, "OpenFace or Py-Feat", max_bytes)  # read and parsed once, whichever it is
    header = table.header
    if "success" in header and "timestamp" in header:
        if "fps" in options:
            raise AUDataError(f"{path}: fps: applies to Py-Feat files, this is OpenFace")
        table.what = "OpenFace"
        return _openface(table, failed, options.get("face_id"))
    if any(c in header for c in PYFEAT_AUS + BLENDSHAPES):
        if "face_id" in options:
            raise AUDataError(f"{path}: face_id: applies to OpenFace files, this is Py-Feat")
        fps = options.get("fps")
        _check_fps(fps)
        table.what = "Py-Feat"
        return _pyfeat(table, failed, fps)
    raise AUDataError(f"{path}: not an OpenFace CSV (no 'timestamp' and 'success' columns) "
                      "nor a Py-Feat CSV (no AU01 ... or blendshape columns)")
