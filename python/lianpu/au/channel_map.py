"""From AU-file channels to lianpu expressions: the channel map, mirroring and smoothing.

The map is ``au_bank/channel_map.toml`` (documented there and editable): per source, each
channel drives lianpu AUs with weights; a bilateral source (OpenFace ``AU12_r``, Py-Feat
``AU12``, ``browInnerUp``) is split 1:1 to both sides; blendshapes map side by side
(subject-relative). Per frame, ``AU = sum(weight * channel)`` is then **clamped into
[0, 1]**, because :class:`lianpu.Expression` refuses values outside [0, 1].
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from lianpu._util.optional import require
from lianpu._util.summary import few_names, time_span
from lianpu._util.toml import read_toml
from lianpu._util.validate import is_int, is_number
from lianpu.au.expression import Expression
from lianpu.au.tracks import AUTrack
from lianpu.errors import AUBankError, InputError

__all__ = ["ExpressionTrack", "load_channel_map", "smooth", "to_expressions"]

SECTIONS = ("openface", "pyfeat", "blendshapes")
_DEFAULT_SECTION = {"openface1": "openface", "openface2": "openface", "pyfeat": "pyfeat"}


def _bank_names(folder: Path) -> dict:
    from lianpu.au.aubank import read_catalogue

    return read_catalogue(folder / "action_units.toml")


def load_channel_map(path: str | os.PathLike | None = None
                     ) -> dict[str, dict[str, dict[str, float]]]:
    """Load and validate a channel map.

    Parameters
    ----------
    path : path-like, optional
        A TOML file; ``channel_map.toml`` of the bundled AU bank by default. Its AU names
        are checked against the ``action_units.toml`` beside it.

    Returns
    -------
    dict
        Section -> channel -> {full AU name (with side) -> weight}; sideless bilateral
        names already expanded to R and L.

    Raises
    ------
    AUBankError
        Not valid TOML, an unknown section, an AU not in the bank, or a weight that is not
        a finite number >= 0 (file and field named).
    """
    from lianpu.au.aubank import au_bank_path

    if path is None:
        folder = au_bank_path()
        if folder is None:
            raise AUBankError("channel map: no bundled au_bank/ found; pass a path")
        path = folder / "channel_map.toml"
    path = Path(path)
    doc = read_toml(path, error=AUBankError)
    folder = path.parent if (path.parent / "action_units.toml").is_file() else au_bank_path()
    if folder is None:
        raise AUBankError(f"{path}: no action_units.toml beside it and no bundled au_bank/ "
                          "to check its AU names against")
    aus = _bank_names(folder)
    out: dict[str, dict[str, dict[str, float]]] = {}
    for section, table in doc.items():
        if section not in SECTIONS:
            raise AUBankError(f"{path}: [{section}]: unknown section: expected one of "
                              f"{', '.join(SECTIONS)}")
        if not isinstance(table, dict):
            raise AUBankError(f"{path}: {section}: expected a table")
        out[section] = {}
        for channel, targets in table.items():
            where = f"{path}: [{section}].{channel}"
            if not isinstance(targets, dict):
                raise AUBankError(f"{where}: expected an inline table {{ AU = weight }}, got "
                                  f"{targets!r}")
            full: dict[str, float] = {}
            for au, w in targets.items():
                if not is_number(w) \
                        or not math.isfinite(w) or w < 0:
                    raise AUBankError(f"{where}.{au}: expected a weight >= 0, got {w!r}")
                if au in aus:
                    names = [au]
                elif au + "R" in aus and au + "L" in aus:
                    names = [au + "R", au + "L"]
                else:
                    raise AUBankError(f"{where}.{au}: not an AU of the bank (expected a name "
                                      "of action_units.toml, or AU<number> for both sides)")
                for n in names:
                    full[n] = full.get(n, 0.0) + float(w)
            out[section][channel] = full
    return out


def _mirror_name(au: str) -> str:
    if au.endswith("R"):
        return au[:-1] + "L"
    if au.endswith("L"):
        return au[:-1] + "R"
    return au


def smooth(values, timestamps, method: str | None, window: float | None = None) -> np.ndarray:
    """Temporal smoothing of per-frame values.

    Parameters
    ----------
    values : array-like of shape (F, C)
        Per-frame values.
    timestamps : array-like of shape (F,)
        Seconds (used by ``"ema"``).
    method : {None, "ema", "centred"}
        None: unchanged. ``"ema"``: causal exponential moving average with time constant
        ``window`` seconds (default 0.1): ``y_i = y_{i-1} + a (x_i - y_{i-1})``,
        ``a = 1 - exp(-dt / window)``. ``"centred"``: centred moving average over
        ``window`` frames (odd integer, default 5), the window shrunk at both ends.
    window : float, optional
        See ``method``.

    Returns
    -------
    ndarray of shape (F, C)
        float64; convex combinations of the input, so values in [0, 1] stay in it.

    Raises
    ------
    InputError
        Values that are not a finite ``(F, C)`` array, timestamps that are not ``F``
        finite numbers, an unknown method or a bad window.
    """
    try:
        x = np.asarray(values, dtype=float)
        t = np.asarray(timestamps, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"values, timestamps: expected arrays of numbers, got "
                         f"{type(values).__name__} and {type(timestamps).__name__}") from None
    if x.ndim != 2 or not np.isfinite(x).all():
        raise InputError(f"values: expected a finite (F, C) array, got shape {x.shape}"
                         f"{'' if np.isfinite(x).all() else ' with non-finite values'}")
    if t.shape != (len(x),) or not np.isfinite(t).all():
        raise InputError(f"timestamps: expected {len(x)} finite numbers (seconds), got shape "
                         f"{t.shape}{'' if np.isfinite(t).all() else ' with non-finite values'}")
    if method is None:
        return x.copy()
    if method == "ema":
        tau = 0.1 if window is None else window
        if not is_number(tau) \
                or not math.isfinite(tau) or tau <= 0:
            raise InputError(f"window: expected a time constant > 0 seconds, got {window!r}")
        y = x.copy()
        for i in range(1, len(y)):
            a = 1.0 - math.exp(-max(t[i] - t[i - 1], 0.0) / tau)
            y[i] = y[i - 1] + a * (x[i] - y[i - 1])
        return y
    if method == "centred":
        w = 5 if window is None else window
        if not is_int(w) or w < 1 or w % 2 == 0:
            raise InputError(f"window: expected an odd number of frames >= 1, got {window!r}")
        h = int(w) // 2
        c = np.vstack([np.zeros((1, x.shape[1])), np.cumsum(x, axis=0)])
        n = len(x)
        lo = np.maximum(np.arange(n) - h, 0)
        hi = np.minimum(np.arange(n) + h + 1, n)
        return (c[hi] - c[lo]) / (hi - lo)[:, None]
    raise InputError(f"smoothing: expected None, 'ema' or 'centred', got {method!r}")


@dataclass(frozen=True)
class ExpressionTrack:
    """Expressions per frame, with their timestamps.

    Attributes
    ----------
    timestamps : ndarray of shape (F,)
        Seconds, from the file.
    expressions : list of Expression
        One per frame.
    aus : tuple of str
        The lianpu AUs driven, column order of ``values``.
    values : ndarray of shape (F, A)
        The intensities (0..1) behind ``expressions``.
    """

    timestamps: np.ndarray
    expressions: list
    aus: tuple[str, ...]
    values: np.ndarray

    def __len__(self) -> int:
        return len(self.expressions)

    def __repr__(self) -> str:
        peak = ""
        if self.values.size:
            f, a = np.unravel_index(int(np.argmax(self.values)), self.values.shape)
            peak = f", peak {self.aus[a]} {self.values[f, a]:.2f} at {self.timestamps[f]:g} s"
        return (f"<ExpressionTrack: {len(self)} frames, {time_span(self.timestamps)}, "
                f"{len(self.aus)} AUs ({few_names(self.aus)}){peak}>")

    def to_pandas(self):
        """The intensities as a DataFrame: one column per AU, indexed by time.

        Returns
        -------
        pandas.DataFrame
            Index ``time`` (seconds), columns :attr:`aus`, values 0..1.

        Raises
        ------
        MissingExtraError
            pandas is not installed (``pip install "lianpu[pandas]"``).
        """
        pd = require("pandas", "ExpressionTrack.to_pandas")
        return pd.DataFrame(self.values, columns=list(self.aus),
                            index=pd.Index(self.timestamps, name="time"))


def to_expressions(track: AUTrack, *, section: str | None = None, channel_map=None,
                   mirror: bool = False, smoothing: str | None = None,
                   window: float | None = None) -> ExpressionTrack:
    """Map an :class:`~lianpu.au.tracks.AUTrack` to a sequence of expressions.

    Parameters
    ----------
    track : AUTrack
        From :func:`lianpu.au.tracks.read_openface` or :func:`~lianpu.au.tracks.read_pyfeat`.
    section : {"openface", "pyfeat", "blendshapes"}, optional
        The map section; by default ``"openface"`` or ``"pyfeat"`` after ``track.source``
        (choose ``"blendshapes"`` to drive a Py-Feat file by its blendshapes).
    channel_map : dict or path-like, optional
        A map as :func:`load_channel_map` returns, or a file; the bundled one by default.
    mirror : bool, default False
        Swap R and L (webcam footage shown mirrored).
    smoothing : {None, "ema", "centred"}, default None
        Temporal smoothing, see :func:`smooth`.
    window : float, optional
        Its window (seconds for ``"ema"``, frames for ``"centred"``).

    Returns
    -------
    ExpressionTrack
        Intensities clamped into [0, 1] after mapping, then smoothed.

    Raises
    ------
    AUBankError
        The section is not in the map.
    InputError
        No channel of the section is in the track, or bad smoothing options.
    """
    if channel_map is None or isinstance(channel_map, (str, os.PathLike)):
        channel_map = load_channel_map(channel_map)
    section = section or _DEFAULT_SECTION.get(track.source)
    if section not in channel_map:
        raise AUBankError(f"channel map: no section [{section}] (has "
                          f"{', '.join(channel_map)})")
    table = channel_map[section]
    used = [c for c in table if c in track.channels]
    if not used:
        raise InputError(f"{track.path or 'track'}: none of the channels of [{section}] is in "
                         f"this {track.source} file (it has {', '.join(track.channels[:5])}, "
                         "...)")
    aus: list[str] = []
    for c in used:
        for au in table[c]:
            name = _mirror_name(au) if mirror else au
            if name not in aus:
                aus.append(name)
    weights = np.zeros((len(used), len(aus)))
    for i, c in enumerate(used):
        for au, w in table[c].items():
            weights[i, aus.index(_mirror_name(au) if mirror else au)] += w
    x = np.stack([track.channel(c) for c in used], axis=1) if len(track) else \
        np.zeros((0, len(used)))
    values = np.clip(x @ weights, 0.0, 1.0)
    values = np.clip(smooth(values, track.timestamps, smoothing, window), 0.0, 1.0)
    expressions = [Expression({a: float(v) for a, v in zip(aus, row, strict=True)})
                   for row in values]
    return ExpressionTrack(np.asarray(track.timestamps, dtype=float).copy(), expressions,
                           tuple(aus), values)
