"""Expression animation: keyframes, all frames in one core call, and GIF / MP4 / SVG / PNG export.

**Keyframes.** A :class:`Keyframe` is a time (seconds) and an :class:`~lianpu.Expression`.
Between keyframes ``k`` and ``k + 1`` the *effective* intensities (global intensity x
per-AU intensity: what the lattices receive) are interpolated as
``alpha(t) = (1 - s) alpha_k + s alpha_{k+1}``, ``s = ease((t - t_k) / (t_{k+1} - t_k))``,
with the easing of keyframe ``k`` (the segment *leaving* it, as in CSS keyframes) or else the
animation's. At a keyframe time the intensities are the keyframe's exactly (``s`` is exactly
0 or 1); before the first keyframe and after the last they hold. The deformation is linear in
the intensities, so interpolating intensities is interpolating the geometry. The easings of
:data:`EASINGS`, all monotone from exactly 0 to exactly 1:

- ``"linear"``: ``s = u``;
- ``"smoothstep"``: ``3u^2 - 2u^3`` (zero velocity at both keyframes);
- ``"ease-in"``, ``"ease-out"``, ``"ease-in-out"``: cubic, ``u^3``, ``1 - (1 - u)^3``, and
  ``4u^3`` / ``1 - (2 - 2u)^3 / 2`` on the two halves;
- ``"hold"``: the keyframe's intensities until the next keyframe (a cut).

**Frames.** An :class:`Animation` holds a :class:`~lianpu.rig.express.MakeupRig`, a constant frame
rate ``fps``, the frame times (seconds) and the ``(F, A)`` intensity matrix; the geometry of
every frame is **one** call into the core, ``rig.rig.evaluate(alpha)`` -> ``(F, N, 2)``, the
same numbers bit for bit as ``rig.points`` frame by frame. A keyframed animation has frames at
``t = k / fps`` for ``0 <= t <= duration`` (default duration: the last keyframe's time), so
a keyframe on that grid is a frame.

**Real AU data.** :meth:`Animation.from_track` takes an
:class:`~lianpu.au.channel_map.ExpressionTrack`
(:func:`~lianpu.read_au_file` then :func:`~lianpu.to_expressions`) and its timestamps. The
file's frames are used **as they are** when, played at the constant rate ``fps``, every frame
stays within a quarter frame period of its timestamp (``|t_k - t_0 - k / fps| <= 0.25 / fps``;
by default ``fps`` is the file's mean rate ``(F - 1) / (t_last - t_0)``, kept when at most
:data:`MAX_TRACK_FPS`). Otherwise -- dropped or skipped frames, jittered timestamps, a rate no
display shows, or another ``fps`` asked for (default :data:`TRACK_FPS`) -- the track is
**resampled** at ``t_0 + k / fps`` by linear interpolation of each intensity in time (which
keeps them in [0, 1]); resampling to a lower rate does not low-pass, so smooth a jittery track
first (``to_expressions(..., smoothing="ema")``). Timestamps that repeat (Py-Feat's
``approx_time`` has whole-second resolution) are refused: pass ``fps`` to
:func:`~lianpu.read_pyfeat`. ``video_fps`` re-times a file whose timestamps are not capture
times (the OpenFace sample of ``shared/samples`` steps by 1 ms): row ``k`` is at
``t_0 + k / video_fps``, valid when every row is a frame (failed frames held or kept).

**Export** (:meth:`Animation.write` chooses by the suffix):

- ``.gif`` (Pillow): one **shared palette** for all frames, so colours do not flicker between
  frames: every flat colour of the makeup (background, skin, each layer) is an exact entry,
  and the remaining entries are blends of every pair of them at 1/2, then 1/4 and 3/4, and so
  on until 256 -- the antialiased edge pixels, which the reference rasteriser composites as
  exactly such blends in sRGB. Each pixel takes the nearest entry (no dithering, which would
  speckle the flat areas). Delays are whole centiseconds, rounded cumulatively so that frame
  ``k`` starts at ``round(100 k / fps)`` cs and the clip keeps its length; browsers play
  delays under 2 cs as 10 cs, so ``fps`` must be at most 50. Pillow stores consecutive
  identical frames once with their delays summed (same timing, fewer frames). The frames are
  held in memory as palette indices (1 byte per pixel) until the file is written.
- ``.mp4``: H.264, ``yuv420p``, BT.709 colour tagged, ``+faststart`` (the index first, so it
  streams), written by the ffmpeg binary that the **imageio-ffmpeg** wheel carries, with
  frames streamed through a pipe. Browsers (and Jupyter's ``Video``) play H.264 ``yuv420p``;
  OpenCV's pip wheel cannot be used for this: it is built without an H.264 encoder, so its
  ``VideoWriter`` opens ``.mp4`` only with ``mp4v`` (MPEG-4 Part 2, which no browser plays;
  ``avc1``, ``H264`` and ``X264`` fail to open). yuv420p needs even sizes: an odd width or
  height is padded by one pixel of background on the right or bottom.
- ``.svg``: SMIL animation, one ``<path>`` per pattern shape (and the face outline) with
  ``<animate attributeName="d" values="..." keyTimes="..." dur="..." calcMode="linear"
  repeatCount="indefinite">``; every frame's path data has the same commands and vertex
  count (the rig's polylines have a fixed vertex count per piece), so browsers interpolate
  between the stored frames. Shapes that do not move get no ``<animate>``. Coordinates are
  written with ``precision`` decimals (default 1: a tenth of a canvas unit) and every
  ``stride``-th frame (the last always), which bounds the file size; the loop lasts
  ``(F - 1) / fps`` seconds.
- a **folder** (a name without a suffix, or ending in ``/``): a PNG sequence
  ``frame_00000.png``, ``frame_00001.png``, ... (RGBA, transparent unless a background is
  given), at ``fps`` frames per second (``ffmpeg -framerate FPS -i frame_%05d.png``).
  A ``.png`` name is refused: one file cannot hold the sequence.

Rasters are the reference rasteriser's (:func:`lianpu.render.raster.layer_coverages` and
:func:`lianpu.render.raster.composite`), at :data:`DEFAULT_SS` samples per pixel axis. GIF and
MP4 have no useful transparency, so they are painted on white unless ``background`` is given.

**Files are never half-written nor silently replaced.** An existing file or folder is an
error naming it unless ``overwrite=True``. GIF and SVG are made in memory and written by
:func:`lianpu._util.files.write_atomic`. MP4 and PNG sequences are streamed, frame by frame, to a
hidden temporary in the destination folder, ``.<name>.<pid>-<hex>.lianpu-tmp`` (ffmpeg
writes the MP4 one; a folder for PNGs), which is renamed to its name when complete
(:func:`lianpu._util.files.staged_file`, :func:`~lianpu._util.files.staged_folder`); without
``overwrite`` the MP4 takes its name with a hard link, which fails if the name exists. A
replaced PNG folder must hold only ``frame_*.png`` files, so a mistyped ``--force`` cannot
delete a folder of other things. An export killed outright (SIGKILL) leaves no file under
the final name, only its hidden temporary; the next export to the same name removes the
temporaries whose process (the pid in the name) no longer runs, on this machine, and puts
back an old PNG folder that a killed replacement had moved aside.

**Keyframe files** (TOML) for ``lianpu animate --keyframes``; all fields but ``keyframe``
are optional::

    makeup = "guan_yu"      # a makeup id of the bank (or pass --makeup)
    fps = 25                # frames per second, > 0 (default 25)
    easing = "smoothstep"   # default easing of every segment (default "linear")
    duration = 4.0          # seconds, >= the last keyframe time (default: that time)

    [[keyframe]]
    time = 0.0              # seconds, >= 0, strictly increasing
    expression = "neutral"  # a preset or AU items, as lianpu.parse_expression reads them

    [[keyframe]]
    time = 1.0
    expression = "happy, AU26=0.2"
    intensity = 0.8         # global intensity 0..1 (default 1)
    easing = "ease-out"     # this keyframe to the next (default: the file's easing)

Errors name the file and the field, ``keyframe[i]`` counting the ``[[keyframe]]`` tables
from 0. ``lianpu.data.keyframes_file()`` is an example.
"""

from __future__ import annotations

import dataclasses
import functools
import io
import math
import os
import re
import subprocess
import tempfile
import typing
import warnings
from collections.abc import Callable, Iterator, Sequence
from fractions import Fraction
from pathlib import Path

import numpy as np

from lianpu._util import budget as _budget
from lianpu._util.budget import MAX_FRAMES, MAX_KEYFRAMES, MAX_PIXELS
from lianpu._util.files import excerpt, staged_file, staged_folder, write_atomic
from lianpu._util.optional import require
from lianpu._util.progress import bar
from lianpu._util.toml import check_fields, read_toml
from lianpu._util.validate import is_int, is_number
from lianpu.au.channel_map import ExpressionTrack
from lianpu.au.expression import Expression, parse_expression
from lianpu.bank.colour import opaque_hex
from lianpu.bank.drawing import Drawing
from lianpu.bank.palette import parse_hex
from lianpu.bank.schema import CANVAS
from lianpu.bank.svgpath import number
from lianpu.bank.svgwrite import drawing_groups, drawing_root, path_element, shape_path_data
from lianpu.errors import AUBankError, InputError, LianpuError, LianpuWarning, WriteError
from lianpu.render.raster import check_raster_budget, encode_png, image_shape, rasterize_makeup
from lianpu.rig.express import MakeupRig

# The inline player of a notebook (Animation._repr_html_): its width, px, and most frames.
REPR_SIZE = 256
REPR_FRAMES = 50

__all__ = [
    "DEFAULT_SIZE",
    "DEFAULT_SS",
    "EASINGS",
    "KEYFRAME_FPS",
    "MAX_FPS",
    "MAX_GIF_FPS",
    "MIN_FPS",
    "MAX_TRACK_FPS",
    "TRACK_FPS",
    "Animation",
    "Keyframe",
    "KeyframeFile",
    "gif_palette",
    "keyframe_intensities",
    "read_keyframes",
]

#: Default frame width of exports, px (height 1.25 times that).
DEFAULT_SIZE = 256
#: Default samples per pixel along each axis of export rasters: 17 coverage levels, enough
#: for video frames, and about 5 times faster at 512 px than the reference rasteriser's 16.
DEFAULT_SS = 4
#: Slowest and fastest frame rates accepted, frames per second: a frame a minute and a half
#: (a GIF delay has 16 bits of centiseconds; ffmpeg's rate a denominator of 1001) to a
#: thousand a second.
MIN_FPS = 0.01
MAX_FPS = 1000.0
#: Fastest frame rate of a GIF that browsers play at its stated speed.
MAX_GIF_FPS = 50.0
#: Fastest file frame rate that :meth:`Animation.from_track` keeps without resampling.
MAX_TRACK_FPS = 60.0
#: Frame rate a track is resampled at when its own cannot be kept and none is asked for.
TRACK_FPS = 30.0
#: Default frame rate of keyframed animations.
KEYFRAME_FPS = 25.0
_WHITE = "#ffffff"
_FRAME = re.compile(r"frame_\d+\.png")


# -- easing and keyframes ---------------------------------------------------------------------

def _ease_in_out(u: np.ndarray) -> np.ndarray:
    return np.where(u < 0.5, 4.0 * u**3, 1.0 - (2.0 - 2.0 * u) ** 3 / 2.0)


def _hold(u: np.ndarray) -> np.ndarray:
    return np.where(u < 1.0, 0.0, 1.0)


#: Easing name -> ``s(u)`` on [0, 1], vectorised, with ``s(0) = 0`` and ``s(1) = 1`` exactly.
EASINGS: dict[str, Callable[[np.ndarray], np.ndarray]] = {
    "linear": lambda u: u,
    "smoothstep": lambda u: u * u * (3.0 - 2.0 * u),
    "ease-in": lambda u: u**3,
    "ease-out": lambda u: 1.0 - (1.0 - u) ** 3,
    "ease-in-out": _ease_in_out,
    "hold": _hold,
}


def _check_easing(easing, what: str) -> str:
    if easing not in EASINGS:
        raise InputError(f"{what}: expected one of {', '.join(EASINGS)}, got {easing!r}")
    return easing


def _fps(v, what: str) -> float:
    v = _number(v, what, positive=True)
    if not MIN_FPS <= v <= MAX_FPS:
        raise InputError(f"{what}: expected {MIN_FPS:g} to {MAX_FPS:g} frames per second, got "
                         f"{v:g}")
    return v


def _frame_count(span: float, fps: float, what: str, max_frames: int) -> int:
    """``floor(span * fps) + 1`` frames, refused over the budget before anything is made."""
    max_frames = _budget.limit(max_frames, "max_frames")
    _budget.check(what, span * fps + 1, max_frames, "max_frames", "frames")
    return math.floor(span * fps + 1e-9) + 1


def _number(v, what: str, *, minimum: float | None = None, positive: bool = False) -> float:
    if not is_number(v):
        raise InputError(f"{what}: expected a number, got {v!r}")
    v = float(v)
    if not math.isfinite(v):
        raise InputError(f"{what}: expected a finite number, got {v!r}")
    if positive and v <= 0:
        raise InputError(f"{what}: expected a number > 0, got {v!r}")
    if minimum is not None and v < minimum:
        raise InputError(f"{what}: expected a number >= {minimum:g}, got {v!r}")
    return v


@dataclasses.dataclass(frozen=True)
class Keyframe:
    """An expression at a time.

    Attributes
    ----------
    time : float
        Seconds, >= 0.
    expression : Expression
        Its intensities and global intensity.
    easing : str or None
        The easing of the segment from this keyframe to the next (a name of
        :data:`EASINGS`); None: the animation's.
    """

    time: float
    expression: Expression
    easing: str | None = None

    def __post_init__(self):
        object.__setattr__(self, "time", _number(self.time, "keyframe time", minimum=0.0))
        if not isinstance(self.expression, Expression):
            raise InputError(f"keyframe expression: expected an Expression, got "
                             f"{type(self.expression).__name__}")
        if self.easing is not None:
            _check_easing(self.easing, "keyframe easing")


def _as_keyframes(keyframes, au_bank) -> list[Keyframe]:
    out = []
    for i, k in enumerate(keyframes):
        if not isinstance(k, Keyframe):
            try:
                time, expression, *rest = k
            except (TypeError, ValueError):
                raise InputError(f"keyframes[{i}]: expected a Keyframe or a (time, expression"
                                 f"[, easing]) tuple, got {k!r}") from None
            if isinstance(expression, str):
                expression = parse_expression(expression, au_bank)
            k = Keyframe(time, expression, *rest)
        out.append(k)
    if not out:
        raise InputError("keyframes: expected at least one keyframe, got none")
    for i in range(1, len(out)):
        if not out[i].time > out[i - 1].time:
            raise InputError(f"keyframes[{i}].time: {out[i].time:g} s is not after "
                             f"keyframes[{i - 1}].time {out[i - 1].time:g} s: expected "
                             "strictly increasing times")
    return out


def keyframe_intensities(keyframes: Sequence[Keyframe], times, names: Sequence[str], *,
                         easing: str = "linear") -> np.ndarray:
    """Effective intensities of keyframes interpolated at given times.

    Parameters
    ----------
    keyframes : sequence of Keyframe
        Strictly increasing times.
    times : array-like of shape (F,)
        Seconds.
    names : sequence of str
        AU order of the columns (:attr:`lianpu.rig.express.MakeupRig.names`).
    easing : str, default "linear"
        Easing of the segments whose keyframe has none (see :data:`EASINGS`).

    Returns
    -------
    ndarray of shape (F, A)
        float64 in [0, 1]; a keyframe's effective intensities exactly at its time, held
        before the first keyframe and after the last.

    Raises
    ------
    InputError
        Unsorted keyframes, an unknown easing, non-finite times.
    AUBankError
        An expression uses an AU that is not in ``names``.
    """
    _check_easing(easing, "easing")
    keyframes = _as_keyframes(keyframes, None)
    t = np.asarray(times, dtype=np.float64)
    if t.ndim != 1 or not np.isfinite(t).all():
        raise InputError(f"times: expected finite seconds of shape (F,), got shape {t.shape}")
    names = list(names)
    values = np.stack([k.expression.vector(names) for k in keyframes])  # (K, A)
    knots = np.array([k.time for k in keyframes])
    out = np.empty((len(t), len(names)))
    out[t <= knots[0]] = values[0]
    out[t >= knots[-1]] = values[-1]
    # Segment j holds knots[j] <= t < knots[j + 1]. One pass per easing, not per segment:
    # the work is frames x log(keyframes), not frames x keyframes.
    inside = (t > knots[0]) & (t < knots[-1])
    seg = np.clip(np.searchsorted(knots, t, side="right") - 1, 0, max(len(knots) - 2, 0))
    eases = np.array([k.easing or easing for k in keyframes])
    for name in np.unique(eases[:-1]) if len(keyframes) > 1 else ():
        sel = inside & (eases[seg] == name)
        if not sel.any():
            continue
        j = seg[sel]
        u = (t[sel] - knots[j]) / (knots[j + 1] - knots[j])
        s = EASINGS[name](u)[:, None]
        out[sel] = (1.0 - s) * values[j] + s * values[j + 1]
    # (1 - s) a + s b can round a hair above max(a, b); Expression refuses values above 1.
    return np.clip(out, 0.0, 1.0)


# -- the animation ----------------------------------------------------------------------------

class Animation:
    """A makeup rig, a constant frame rate and the intensities of every frame.

    Parameters
    ----------
    rig : MakeupRig
        The bound makeup.
    alpha : array-like of shape (F, A)
        Effective intensities (0..1) per frame, columns in ``rig.names`` order.
    fps : float
        Frames per second of playback, > 0.
    times : array-like of shape (F,), optional
        Seconds of each frame (kept for plots beside the source, e.g. a track's clock);
        ``k / fps`` by default.

    Attributes
    ----------
    rig : MakeupRig
        The rig.
    alpha : ndarray of shape (F, A)
        Read-only intensities.
    fps : float
        Frames per second.
    times : ndarray of shape (F,)
        Seconds.

    Examples
    --------
    >>> rig = MakeupRig(PatternBank().makeup("guan_yu"))
    >>> anim = Animation.from_keyframes(rig, [(0, "neutral"), (1, "happy")],
    ...                                 easing="smoothstep")
    >>> len(anim), anim.fps
    (26, 25.0)
    >>> anim.write("smile.mp4", size=256)                                   # doctest: +SKIP
    """

    def __init__(self, rig: MakeupRig, alpha, fps: float, times=None):
        if not isinstance(rig, MakeupRig):
            raise InputError(f"rig: expected a MakeupRig, got {type(rig).__name__}")
        a = np.array(alpha, dtype=np.float64, order="C")
        if a.ndim != 2 or a.shape[0] < 1 or a.shape[1] != len(rig.names):
            raise InputError(f"alpha: expected shape (F >= 1, {len(rig.names)}) (one column "
                             f"per AU of the rig), got {a.shape}")
        if not np.isfinite(a).all() or a.min() < 0.0 or a.max() > 1.0:
            raise InputError("alpha: expected intensities in [0, 1], got values from "
                             f"{np.nanmin(a):g} to {np.nanmax(a):g}")
        self.fps = _fps(fps, "fps")
        if times is None:
            t = np.arange(len(a)) / self.fps
        else:
            t = np.array(times, dtype=np.float64)
            if t.shape != (len(a),) or not np.isfinite(t).all() or np.any(np.diff(t) < 0):
                raise InputError(f"times: expected {len(a)} finite, non-decreasing seconds, "
                                 f"got shape {t.shape}")
        a.setflags(write=False)
        t.setflags(write=False)
        self.rig = rig
        self.alpha = a
        self.times = t

    # -- construction -----------------------------------------------------------------------
    @classmethod
    def from_keyframes(cls, rig: MakeupRig, keyframes, *, fps: float = KEYFRAME_FPS,
                       easing: str = "linear", duration: float | None = None,
                       max_frames: int = MAX_FRAMES, max_keyframes: int = MAX_KEYFRAMES
                       ) -> Animation:
        """Frames at ``k / fps`` through keyframes.

        Parameters
        ----------
        rig : MakeupRig
            The bound makeup.
        keyframes : sequence of Keyframe or (time, expression[, easing])
            Strictly increasing times (seconds); an expression may be a spec string for
            :func:`~lianpu.parse_expression` (read with ``rig.au_bank``).
        fps : float, default 25
            Frames per second.
        easing : str, default "linear"
            Easing of segments whose keyframe has none (:data:`EASINGS`).
        duration : float, optional
            Seconds, at least the last keyframe's time; by default that time.
        max_frames : int, default :data:`lianpu._util.budget.MAX_FRAMES`
            Budget: more frames than this are refused before any is made.
        max_keyframes : int, default :data:`lianpu._util.budget.MAX_KEYFRAMES`
            Budget of keyframes.

        Returns
        -------
        Animation
            ``floor(duration * fps) + 1`` frames at ``t = k / fps`` (one more frame when
            ``duration * fps`` is within 1e-9 below a whole number, so that a keyframe that
            ends the animation on the frame grid is its last frame).

        Raises
        ------
        InputError
            Bad keyframes, ``fps`` outside :data:`MIN_FPS` to :data:`MAX_FPS`, or more frames
            or keyframes than the budgets.
        """
        fps = _fps(fps, "fps")
        _check_easing(easing, "easing")
        if hasattr(keyframes, "__len__"):
            _budget.check("keyframes", len(keyframes),
                          _budget.limit(max_keyframes, "max_keyframes"), "max_keyframes",
                          "keyframes")
        frames = _as_keyframes(keyframes, rig.au_bank)
        last = frames[-1].time
        end = last if duration is None else _number(duration, "duration", minimum=0.0)
        if end < last:
            raise InputError(f"duration: expected at least the last keyframe's time "
                             f"{last:g} s, got {end:g} s")
        n = _frame_count(end, fps, f"an animation of {end:g} s at {fps:g} fps", max_frames)
        times = np.arange(n) / fps
        return cls(rig, keyframe_intensities(frames, times, rig.names, easing=easing), fps,
                   times)

    @classmethod
    def from_track(cls, rig: MakeupRig, track: ExpressionTrack, *, fps: float | None = None,
                   video_fps: float | None = None, max_frames: int = MAX_FRAMES) -> Animation:
        """Frames from real AU data, timed by the file's timestamps.

        Parameters
        ----------
        rig : MakeupRig
            The bound makeup.
        track : ExpressionTrack
            From :func:`lianpu.to_expressions`.
        fps : float, optional
            Output frames per second. By default the file's own rate when its frames are
            evenly spaced and at most :data:`MAX_TRACK_FPS`, else :data:`TRACK_FPS` (see the
            module notes for when the track is resampled).
        video_fps : float, optional
            The tracker's frame rate, replacing the file's timestamps: row ``k`` at
            ``t_0 + k / video_fps`` (for files whose timestamps are not capture times).
        max_frames : int, default :data:`lianpu._util.budget.MAX_FRAMES`
            Budget: a track, or its resampling, of more frames is refused before any is
            made (timestamps that jump 0, 1, 1e9 s would resample to 3e10 frames).

        Returns
        -------
        Animation
            ``times`` on the file's clock (seconds from its start, not shifted).

        Raises
        ------
        InputError
            An empty track, timestamps that are not finite, decrease or repeat, a bad
            ``fps`` / ``video_fps``, or more frames than ``max_frames``.
        AUBankError
            The track drives an AU that is not in the rig's bank.
        """
        if not isinstance(track, ExpressionTrack):
            raise InputError(f"track: expected an ExpressionTrack (lianpu.to_expressions), "
                             f"got {type(track).__name__}")
        values = np.asarray(track.values, dtype=np.float64)
        t = np.asarray(track.timestamps, dtype=np.float64)
        if len(t) == 0:
            raise InputError("track: no frames")
        max_frames = _budget.limit(max_frames, "max_frames")
        _budget.check("track", len(t), max_frames, "max_frames", "frames")
        if not np.isfinite(t).all():
            raise InputError("track timestamps: expected finite seconds")
        if video_fps is not None:
            t = t[0] + np.arange(len(t)) / _fps(video_fps, "video_fps")
        if fps is not None:
            fps = _fps(fps, "fps")
        steps = np.diff(t)
        if np.any(steps <= 0):
            i = int(np.flatnonzero(steps <= 0)[0])
            raise InputError(f"track timestamps: frame {i + 1} at {t[i + 1]:g} s is not after "
                             f"frame {i} at {t[i]:g} s: expected increasing times (Py-Feat's "
                             "approx_time has whole seconds only: give the video's frame "
                             "rate, read_pyfeat(..., fps=) or lianpu animate --video-fps)")
        index = {n: i for i, n in enumerate(rig.names)}
        missing = [a for a in track.aus if a not in index]
        if missing:
            raise AUBankError(f"track: AU {missing[0]!r} is not in the rig's AU bank "
                              f"(expected one of {', '.join(rig.names)})")
        alpha = np.zeros((len(t), len(rig.names)))
        alpha[:, [index[a] for a in track.aus]] = values
        if len(t) == 1:
            return cls(rig, alpha, fps or TRACK_FPS, t)
        span = t[-1] - t[0]
        own = (len(t) - 1) / span

        def on_grid(rate: float) -> bool:
            grid = t[0] + np.arange(len(t)) / rate
            return bool(np.max(np.abs(t - grid)) <= 0.25 / rate)

        if fps is None:
            if MIN_FPS <= own <= MAX_TRACK_FPS and on_grid(own):
                return cls(rig, alpha, own, t)
            fps = TRACK_FPS
        elif on_grid(fps):
            return cls(rig, alpha, fps, t)
        n = _frame_count(span, fps, f"track timestamps over {span:g} s, resampled at {fps:g} "
                         "fps", max_frames)
        if n < len(t) / 2:
            # Most often a file whose timestamps are not capture times (the shipped OpenFace
            # sample steps by 1 ms): say so, since the clip silently loses most frames.
            warnings.warn(f"track: {len(t)} frames over {span:g} s become {n} frames at "
                          f"{fps:g} fps; if its timestamps are not capture times, give the "
                          "video's frame rate as video_fps= (lianpu animate --video-fps)",
                          LianpuWarning, stacklevel=2)
        out_t = t[0] + np.arange(n) / fps
        resampled = np.stack([np.interp(out_t, t, alpha[:, j]) for j in range(alpha.shape[1])],
                             axis=1)
        return cls(rig, np.clip(resampled, 0.0, 1.0), fps, out_t)

    # -- frames -----------------------------------------------------------------------------
    def __len__(self) -> int:
        return len(self.alpha)

    @property
    def duration(self) -> float:
        """Playback length, seconds: ``F / fps`` (each frame shows for ``1 / fps``)."""
        return len(self) / self.fps

    @functools.cached_property
    def points(self) -> np.ndarray:
        """Every bound point of every frame ``(F, N, 2)``, canvas units: one core call."""
        p = self.rig.rig.evaluate(self.alpha)
        p.setflags(write=False)
        return p

    def _index(self, k: int) -> int:
        if not is_int(k) \
                or not -len(self) <= k < len(self):
            raise InputError(f"frame: expected an index in [0, {len(self)}), got {k!r}")
        return int(k) % len(self)

    def expression(self, k: int) -> Expression:
        """Frame ``k`` as an Expression (its effective intensities, global intensity 1)."""
        row = self.alpha[self._index(k)]
        return Expression({n: float(v) for n, v in zip(self.rig.names, row, strict=True)
                           if v > 0})

    def drawing(self, k: int) -> Drawing:
        """Frame ``k`` as a :class:`~lianpu.bank.drawing.Drawing` (every renderer takes it)."""
        k = self._index(k)
        if "points" in self.__dict__:  # already evaluated, all frames at once
            return self.rig.drawing_at(self.points[k])
        # One frame only: an export never holds the geometry of every frame (38 KB each).
        return self.rig.drawing_at(self.rig.rig.evaluate(self.alpha[k:k + 1])[0])

    def frame(self, k: int, size: int = DEFAULT_SIZE, *, background: str | None = None,
              ss: int = DEFAULT_SS) -> np.ndarray:
        """Frame ``k`` rendered by the reference rasteriser.

        Parameters
        ----------
        k : int
            Frame index.
        size : int, default 256
            Width, px (height ``round(1.25 size)``).
        background : str, optional
            Opaque ``#rrggbb`` behind the face; transparent by default.
        ss : int, default 4
            Samples per pixel along each axis.

        Returns
        -------
        ndarray of shape (rows, size, 4), uint8
            Straight RGBA, ``rasterize_makeup(self.drawing(k), size, background=background,
            ss=ss)`` (:func:`lianpu.rasterize_makeup`).
        """
        background = _check_background(background)
        return rasterize_makeup(self.drawing(k), size, background=background, ss=ss)

    def colours(self, background: str | None = None) -> list[str]:
        """The flat colours of every frame: background, skin, then each layer's.

        Parameters
        ----------
        background : str, optional
            ``#rrggbb`` first when given.

        Returns
        -------
        list of str
            Lower-case ``#rrggbb``, distinct, in painting order.
        """
        background = _check_background(background)
        out = [] if background is None else [background]
        out += self.rig.layout.fills  # the skin, the layers, then the hair and contour
        return list(dict.fromkeys(c.lower() for c in out))

    def __repr__(self) -> str:
        return (f"<Animation {self.rig.makeup.id}: {len(self)} frames at {self.fps:g} fps "
                f"({self.duration:.2f} s)>")

    def _repr_html_(self) -> str:
        """An inline player for Jupyter: the SMIL SVG, at most :data:`REPR_FRAMES` frames.

        SMIL interpolates between the frames it keeps, so a long clip stays smooth while the
        notebook stays small (about 25 kB per kept frame for a full makeup).
        """
        from html import escape

        stride = max(1, math.ceil(len(self) / REPR_FRAMES))
        return (f"<div><div>{escape(repr(self))}</div>"
                f"{self.svg(size=REPR_SIZE, stride=stride)}</div>")

    # -- export -----------------------------------------------------------------------------
    def write(self, path: str | os.PathLike, *, size: int = DEFAULT_SIZE,
              background: str | None = None, ss: int = DEFAULT_SS, overwrite: bool = True,
              format: str | None = None, stride: int | None = None,
              precision: int | None = None, crf: int | None = None,
              max_pixels: int = MAX_PIXELS, progress: bool | None = None) -> Path:
        """Export, the format chosen from the path (see the module notes).

        Parameters
        ----------
        path : path-like
            ``.gif``, ``.mp4``, ``.svg``, or a folder name (no suffix, or a trailing ``/``)
            for a PNG sequence.
        size : int, default 256
            Frame width, px; for SVG the ``width`` attribute.
        background : str, optional
            Opaque ``#rrggbb``; by default white for GIF and MP4, transparent for SVG and
            PNG.
        ss : int, default 4
            Samples per pixel along each axis of the rasters (not used by SVG).
        overwrite : bool, default True
            Replace an existing file or PNG folder as a whole, atomically; False refuses
            one.
        format : {"gif", "mp4", "svg", "png"}, optional
            Overrides the suffix.
        stride, precision : int, optional
            SVG only: see :meth:`write_svg`.
        crf : int, optional
            MP4 only: see :meth:`write_mp4`.
        max_pixels : int, default :data:`lianpu._util.budget.MAX_PIXELS`
            Budget of the memory an export holds, checked before any frame is made: the
            pixels of one frame (MP4, PNG, GIF); the pixels of all frames over 32 (GIF keeps
            every frame, a byte a pixel); the vertices of all stored frames (SVG).
        progress : bool, optional
            A progress bar of the frames rendered (GIF, MP4, PNG), with a count and an ETA:
            by default on a terminal or in Jupyter when tqdm (``lianpu[progress]``) is
            installed, never into a file or pipe.

        Returns
        -------
        Path
            What was written.
        """
        fmt = format if format is not None else _format_of(path)
        if fmt not in ("gif", "mp4", "svg", "png"):
            raise InputError(f"format: expected gif, mp4, svg or png, got {fmt!r}")
        if fmt != "svg" and (stride is not None or precision is not None):
            raise InputError(f"{path}: stride and precision apply to SVG output only")
        if fmt != "mp4" and crf is not None:
            raise InputError(f"{path}: crf applies to MP4 output only")
        if fmt == "gif":
            return self.write_gif(path, size=size, background=background, ss=ss,
                                  overwrite=overwrite, max_pixels=max_pixels,
                                  progress=progress)
        if fmt == "mp4":
            return self.write_mp4(path, size=size, background=background, ss=ss,
                                  overwrite=overwrite, crf=18 if crf is None else crf,
                                  max_pixels=max_pixels, progress=progress)
        if fmt == "svg":
            return self.write_svg(path, size=size, background=background,
                                  overwrite=overwrite, stride=1 if stride is None else stride,
                                  precision=1 if precision is None else precision,
                                  max_pixels=max_pixels)
        return self.write_png_sequence(path, size=size, background=background, ss=ss,
                                       overwrite=overwrite, max_pixels=max_pixels,
                                       progress=progress)

    def _frames(self, size: int, background: str | None, ss: int, progress,
                label: str) -> Iterator[np.ndarray]:
        """Each frame rendered (RGBA), one at a time, counted by a progress bar."""
        with bar(len(self), label, progress, unit="frame") as counter:
            for k in range(len(self)):
                yield self.frame(k, size, background=background, ss=ss)
                counter.update()

    def write_gif(self, path: str | os.PathLike, *, size: int = DEFAULT_SIZE,
                  background: str | None = None, ss: int = DEFAULT_SS,
                  overwrite: bool = True, max_pixels: int = MAX_PIXELS,
                  progress: bool | None = None) -> Path:
        """A looping GIF with one shared palette (see the module notes).

        Parameters
        ----------
        path : path-like
            Destination.
        size : int, default 256
            Width, px.
        background : str, optional
            Opaque ``#rrggbb``; white by default.
        ss : int, default 4
            Samples per pixel along each axis.
        overwrite : bool, default True
            Replace an existing file, atomically; False refuses one.
        max_pixels : int, default :data:`lianpu._util.budget.MAX_PIXELS`
            Budget: one frame at most this many pixels, all frames (held until the file is
            written, a byte a pixel) at most 32 times that.
        progress : bool, optional
            A progress bar of the frames (see :meth:`write`).

        Returns
        -------
        Path
            The file.

        Raises
        ------
        InputError
            The file exists and ``overwrite`` is False, ``fps`` is above
            :data:`MAX_GIF_FPS`, or the frames are over the budget.
        """
        Image = require("PIL.Image", "GIF export")

        path = Path(path)
        rows, cols, background = _check_raster(size, ss, background, max_pixels)
        _budget.check(f"{path}: {len(self)} frames of {cols} x {rows} px (a GIF holds them "
                      "all)", len(self) * rows * cols, 32 * max_pixels, "max_pixels",
                      "pixels (32 x max_pixels)")
        _refuse_existing(path, overwrite, folder=False)
        if self.fps > MAX_GIF_FPS:
            raise InputError(f"{path}: GIF delays are whole centiseconds and browsers play "
                             f"delays under 20 ms at 100 ms: expected fps <= {MAX_GIF_FPS:g}, "
                             f"got {self.fps:g} (make the animation at a lower fps, or "
                             "write MP4)")
        bg = background or _WHITE
        palette = gif_palette(self.colours(bg))
        pal_bytes = palette.tobytes()
        frames = []
        for rgba in self._frames(size, bg, ss, progress, path.name):
            rgb = rgba[..., :3]
            im = Image.frombytes("P", (rgb.shape[1], rgb.shape[0]),
                                 _nearest(rgb, palette).tobytes())
            im.putpalette(pal_bytes)
            frames.append(im)
        starts = [round(100 * k / self.fps) for k in range(len(self) + 1)]
        delays = [10 * (b - a) for a, b in zip(starts, starts[1:], strict=False)]
        data = io.BytesIO()  # a GIF of flat colours is small: write it in one piece
        frames[0].save(data, format="GIF", save_all=True, append_images=frames[1:],
                       duration=delays, loop=0, palette=pal_bytes, optimize=False)
        return write_atomic(path, data.getvalue(), overwrite=overwrite)

    def write_mp4(self, path: str | os.PathLike, *, size: int = DEFAULT_SIZE,
                  background: str | None = None, ss: int = DEFAULT_SS, crf: int = 18,
                  overwrite: bool = True, max_pixels: int = MAX_PIXELS,
                  progress: bool | None = None) -> Path:
        """An H.264 / yuv420p MP4 through imageio-ffmpeg's ffmpeg (see the module notes).

        Parameters
        ----------
        path : path-like
            Destination.
        size : int, default 256
            Width, px (padded to even).
        background : str, optional
            Opaque ``#rrggbb``; white by default.
        ss : int, default 4
            Samples per pixel along each axis.
        crf : int, default 18
            x264 constant rate factor 0..51: lower is better and larger; 18 keeps the flat
            colours and thin strokes visually lossless.
        overwrite : bool, default True
            Replace an existing file, atomically; False refuses one.
        max_pixels : int, default :data:`lianpu._util.budget.MAX_PIXELS`
            Budget of one frame (frames are streamed, one at a time).
        progress : bool, optional
            A progress bar of the frames (see :meth:`write`).

        Returns
        -------
        Path
            The file.

        Raises
        ------
        InputError
            The file exists and ``overwrite`` is False, a bad ``crf``, or a frame over
            the budget.
        WriteError
            ffmpeg failed (its messages included): the file cannot be written.
        """
        imageio_ffmpeg = require("imageio_ffmpeg", "MP4 export")

        path = Path(path)
        *_, background = _check_raster(size, ss, background, max_pixels)
        _refuse_existing(path, overwrite, folder=False)
        if not is_int(crf) or not 0 <= crf <= 51:
            raise InputError(f"crf: expected an integer 0..51, got {crf!r}")
        bg = background or _WHITE
        rows, cols = image_shape(size)
        height, width = rows + rows % 2, cols + cols % 2
        exe = imageio_ffmpeg.get_ffmpeg_exe()
        with staged_file(path, overwrite=overwrite) as tmp, tempfile.TemporaryFile() as log:
            cmd = [exe, "-hide_banner", "-loglevel", "error", "-y",
                   "-f", "rawvideo", "-pix_fmt", "rgb24", "-s", f"{width}x{height}",
                   "-r", str(Fraction(self.fps).limit_denominator(1001)), "-i", "pipe:0",
                   "-an", "-vf", "scale=out_color_matrix=bt709:out_range=tv,format=yuv420p,"
                   "setparams=colorspace=bt709:color_primaries=bt709:color_trc=bt709:range=tv",
                   "-c:v", "libx264", "-preset", "medium", "-crf", str(crf),
                   "-movflags", "+faststart", "-f", "mp4", str(tmp)]
            # stderr goes to a file, not a pipe: a full pipe would block ffmpeg and us.
            proc = subprocess.Popen(cmd, stdin=subprocess.PIPE, stdout=subprocess.DEVNULL,
                                    stderr=log)
            stdin = typing.cast(typing.IO[bytes], proc.stdin)  # a pipe: stdin=PIPE above
            try:
                fill = np.array(parse_hex(bg), np.uint8)
                for rgba in self._frames(size, bg, ss, progress, path.name):
                    rgb = rgba[..., :3]
                    if (height, width) != rgb.shape[:2]:
                        padded = np.empty((height, width, 3), np.uint8)
                        padded[:] = fill
                        padded[:rows, :cols] = rgb
                        rgb = padded
                    stdin.write(np.ascontiguousarray(rgb).data)
                stdin.close()
                status = proc.wait()
            except BrokenPipeError:  # ffmpeg stopped reading: its log says why
                status = proc.wait()
            except BaseException:
                proc.kill()
                proc.wait()
                raise
            if status != 0:
                # The input is well-formed raw video: a failure is the output's (no space,
                # a quota, a file-size limit), so the same error as any unwritable file.
                log.seek(0)
                message = log.read().decode("utf-8", "replace").strip()[-2000:]
                raise WriteError(f"{path}: cannot be written: ffmpeg ({exe}) failed with exit "
                                 f"status {status}: {message or 'no message'}")
        return path

    def svg(self, *, size: int | None = DEFAULT_SIZE, background: str | None = None,
            stride: int = 1, precision: int = 1, max_pixels: int = MAX_PIXELS) -> str:
        """The animation as one SMIL-animated SVG document (see the module notes).

        Parameters
        ----------
        size : int or None, default 256
            ``width`` attribute, px (height follows); None: no size, the document scales to
            its container.
        background : str, optional
            Opaque ``#rrggbb`` rectangle under the face; none by default.
        stride : int, default 1
            Keep every ``stride``-th frame (and the last).
        precision : int, default 1
            Decimal places of coordinates, 0..6 (a tenth of a canvas unit is 0.05 px at
            512 px wide).
        max_pixels : int, default :data:`lianpu._util.budget.MAX_PIXELS`
            Budget of the vertices held: stored frames x vertices per frame (the document
            holds them all), checked before any frame is made.

        Returns
        -------
        str
            The document.
        """
        if not is_int(stride) or stride < 1:
            raise InputError(f"stride: expected an integer >= 1, got {stride!r}")
        if not is_int(precision) \
                or not 0 <= precision <= 6:
            raise InputError(f"precision: expected an integer 0..6 (decimal places), got "
                             f"{precision!r}")
        if size is not None and (not is_int(size)
                                 or size < 1):
            raise InputError(f"size: expected a positive integer (px) or None, got {size!r}")
        background = _check_background(background)
        keep = list(range(0, len(self), stride))
        if keep[-1] != len(self) - 1:
            keep.append(len(self) - 1)
        _budget.check(f"{len(keep)} stored frames of {self.rig.rig.size} vertices (raise "
                      "stride to store fewer)", len(keep) * self.rig.rig.size,
                      _budget.limit(max_pixels, "max_pixels"), "max_pixels", "vertices")
        # Every kept frame is the same layout with other points, so each <path> keeps its
        # commands and SMIL interpolates them (the same ids and titles as a still document).
        drawings = [self.drawing(k) for k in keep]
        span = keep[-1] - keep[0]
        key_times = ";".join(number(k / span if span else 0.0, 6) for k in keep)
        dur = number(span / self.fps, 6)
        x0, y0, w, h = CANVAS
        out = [drawing_root(drawings[0], size),
               f"<desc>lianpu animation: {len(self)} frames at {self.fps:g} fps, "
               f"{len(keep)} stored</desc>"]
        if background is not None:
            out.append(f'<rect x="{x0:g}" y="{y0:g}" width="{w:g}" height="{h:g}" '
                       f'fill="{background.lower()}"/>')
        for head, shapes, fill in drawing_groups(drawings[0]):
            out.append(head)
            for k in shapes:
                ds = [shape_path_data(d, k, precision) for d in drawings]
                path = path_element(drawings[0], k, ds[0], fill)
                if len(set(ds)) > 1:
                    path = (path[:-2] + f'><animate attributeName="d" dur="{dur}s" '
                            f'repeatCount="indefinite" calcMode="linear" '
                            f'keyTimes="{key_times}" values="{";".join(ds)}"/></path>')
                out.append(path)
            out.append("</g>")
        out.append("</svg>")
        return "\n".join(out) + "\n"

    def write_svg(self, path: str | os.PathLike, *, size: int | None = DEFAULT_SIZE,
                  background: str | None = None, stride: int = 1, precision: int = 1,
                  overwrite: bool = True, max_pixels: int = MAX_PIXELS) -> Path:
        """Write :meth:`svg` to a file.

        Parameters
        ----------
        path : path-like
            Destination.
        size, background, stride, precision, max_pixels
            As :meth:`svg`.
        overwrite : bool, default True
            Replace an existing file, atomically; False refuses one.

        Returns
        -------
        Path
            The file.
        """
        path = Path(path)
        _refuse_existing(path, overwrite, folder=False)
        text = self.svg(size=size, background=background, stride=stride, precision=precision,
                        max_pixels=max_pixels)
        return write_atomic(path, text, overwrite=overwrite)

    def write_png_sequence(self, folder: str | os.PathLike, *, size: int = DEFAULT_SIZE,
                           background: str | None = None, ss: int = DEFAULT_SS,
                           overwrite: bool = True, max_pixels: int = MAX_PIXELS,
                           progress: bool | None = None) -> Path:
        """A folder of ``frame_00000.png``, ``frame_00001.png``, ... (RGBA).

        Parameters
        ----------
        folder : path-like
            The folder to create.
        size : int, default 256
            Width, px.
        background : str, optional
            Opaque ``#rrggbb``; transparent by default.
        ss : int, default 4
            Samples per pixel along each axis.
        overwrite : bool, default True
            Replace an existing folder that holds only ``frame_*.png`` files, as a whole;
            False refuses one.
        max_pixels : int, default :data:`lianpu._util.budget.MAX_PIXELS`
            Budget of one frame (frames are streamed, one at a time).
        progress : bool, optional
            A progress bar of the frames (see :meth:`write`).

        Returns
        -------
        Path
            The folder.
        """
        folder = Path(folder)
        *_, background = _check_raster(size, ss, background, max_pixels)
        _refuse_existing(folder, overwrite, folder=True)
        digits = max(5, len(str(len(self) - 1)))
        with staged_folder(folder, overwrite=overwrite,
                           replaceable=lambda p: _refuse_existing(p, True, folder=True)) as tmp:
            for k, rgba in enumerate(self._frames(size, background, ss, progress, folder.name)):
                target = tmp / f"frame_{k:0{digits}d}.png"
                with open(target, "wb") as f:
                    f.write(encode_png(rgba))
                    f.flush()
                    os.fsync(f.fileno())
        return folder


# -- rasters ----------------------------------------------------------------------------------

def gif_palette(colours: Sequence[str]) -> np.ndarray:
    """A GIF palette: the flat colours exactly, then blends of every pair of them.

    Parameters
    ----------
    colours : sequence of str
        ``#rrggbb`` flat colours, most important first (at most 256 are kept).

    Returns
    -------
    ndarray of shape (P, 3), uint8
        ``P <= 256`` distinct colours: the flat ones, then for every pair ``(a, b)`` the
        blends ``(1 - f) a + f b`` at ``f = 1/2``, then ``1/4, 3/4``, then ``1/8, ...``
        (each round for every pair) until 256 entries.
    """
    flat = [parse_hex(c) for c in dict.fromkeys(c.lower() for c in colours)]
    seen: dict[tuple[int, ...], None] = dict.fromkeys(flat[:256])
    base = np.array(list(seen), dtype=np.float64)
    pairs = [(i, j) for i in range(len(base)) for j in range(i + 1, len(base))]
    level = 1
    while pairs and len(seen) < 256 and level <= 8:
        fractions = np.arange(1, 2**level, 2) / 2**level
        for f in fractions:
            for i, j in pairs:
                blend = tuple(int(v) for v in np.rint((1 - f) * base[i] + f * base[j]))
                seen.setdefault(blend)
                if len(seen) == 256:
                    break
            if len(seen) == 256:
                break
        level += 1
    return np.array(list(seen), dtype=np.uint8).reshape(-1, 3)


def _nearest(rgb: np.ndarray, palette: np.ndarray) -> np.ndarray:
    """Index of the nearest palette colour (RGB distance) of every pixel, uint8."""
    packed = (rgb[..., 0].astype(np.uint32) << 16) | (rgb[..., 1].astype(np.uint32) << 8) \
        | rgb[..., 2]
    # Few distinct colours per frame (flat areas and their edges): search those only.
    uniq, inverse = np.unique(packed.ravel(), return_inverse=True)
    colours = np.stack([uniq >> 16, (uniq >> 8) & 255, uniq & 255], axis=1).astype(np.int32)
    d = ((colours[:, None, :] - palette[None].astype(np.int32)) ** 2).sum(axis=2)
    return d.argmin(axis=1).astype(np.uint8)[inverse].reshape(rgb.shape[:2])


# -- options and destinations ----------------------------------------------------------------

def _check_raster(size, ss, background, max_pixels: int) -> tuple[int, int, str | None]:
    """Refuse bad raster options, or a frame over the budget, before any file is touched.

    Returns the frame's ``(rows, columns)`` and the background as ``#rrggbb`` (or None).
    """
    rows, cols = check_raster_budget(None, size, max_pixels)
    if not is_int(ss) or not 1 <= ss <= 32:
        raise InputError(f"ss: expected an integer 1..32 (samples per pixel along each axis), "
                         f"got {ss!r}")
    return rows, cols, _check_background(background)


def _check_background(background) -> str | None:
    """Any accepted colour form (:mod:`lianpu.bank.colour`) as ``#rrggbb``; None stays None."""
    return None if background is None else opaque_hex(background, "background")


def _format_of(path) -> str:
    text = os.fspath(path)
    p = Path(text)
    suffix = p.suffix.lower()
    if text.endswith(("/", os.sep)) or (not suffix and p.name) or p.is_dir():
        return "png"
    if suffix in (".gif", ".mp4", ".svg"):
        return suffix[1:]
    if suffix == ".png":
        raise InputError(f"{path}: a PNG sequence is written to a folder: expected a name "
                         "without a suffix (e.g. out/frames, or out/frames/), got a .png name")
    raise InputError(f"{path}: expected a .gif, .mp4 or .svg file name, or a folder name for "
                     f"a PNG sequence, got suffix {suffix!r}")


def _refuse_existing(path: Path, overwrite: bool, *, folder: bool) -> None:
    exists = path.exists() or path.is_symlink()
    if exists and not overwrite:
        raise InputError(f"{path}: exists; pass overwrite=True (or --force) to replace it")
    if exists and folder and not path.is_dir():
        raise InputError(f"{path}: exists and is not a folder: expected a folder name for the "
                         "PNG sequence")
    if exists and not folder and path.is_dir():
        raise InputError(f"{path}: is a folder: expected a file name")
    if exists and folder:
        other = sorted(e.name for e in path.iterdir() if not _FRAME.fullmatch(e.name))
        if other:
            raise InputError(f"{path}: not replacing a folder that holds more than frame_*.png "
                             f"files (it has {other[0]!r})")


# -- keyframe files ---------------------------------------------------------------------------

@dataclasses.dataclass(frozen=True)
class KeyframeFile:
    """A keyframe file, read and checked (see the module notes for the format).

    Attributes
    ----------
    path : Path
        The file.
    makeup : str or None
        The makeup id, if the file names one.
    fps : float
        Frames per second.
    easing : str
        Default easing of the segments.
    duration : float or None
        Seconds, if given.
    keyframes : tuple of Keyframe
        Strictly increasing times.
    """

    path: Path
    makeup: str | None
    fps: float
    easing: str
    duration: float | None
    keyframes: tuple[Keyframe, ...]

    def animation(self, rig: MakeupRig, *, fps: float | None = None,
                  easing: str | None = None, max_frames: int = MAX_FRAMES) -> Animation:
        """The animation of this file on a rig.

        Parameters
        ----------
        rig : MakeupRig
            The bound makeup (normally of :attr:`makeup`).
        fps : float, optional
            Replaces the file's frame rate.
        easing : str, optional
            Replaces the file's default easing (keyframes with their own keep theirs).
        max_frames : int, default :data:`lianpu._util.budget.MAX_FRAMES`
            Budget of frames, checked before any is made.

        Returns
        -------
        Animation
            As :meth:`Animation.from_keyframes`.
        """
        try:
            return Animation.from_keyframes(rig, self.keyframes,
                                            fps=self.fps if fps is None else fps,
                                            easing=self.easing if easing is None else easing,
                                            duration=self.duration, max_frames=max_frames,
                                            max_keyframes=len(self.keyframes))
        except InputError as e:
            raise InputError(f"{self.path}: {e}") from None


_TOP = ("duration", "easing", "fps", "keyframe", "makeup")
_KEY = ("easing", "expression", "intensity", "time")


def read_keyframes(path: str | os.PathLike, au_bank=None, *,
                   max_keyframes: int = MAX_KEYFRAMES) -> KeyframeFile:
    """Read a keyframe file (TOML; the format is in the module notes).

    Parameters
    ----------
    path : path-like
        The file.
    au_bank : AUBank, optional
        Resolves presets and AU names; the bundled bank by default.
    max_keyframes : int, default :data:`lianpu._util.budget.MAX_KEYFRAMES`
        Budget: a file of more ``[[keyframe]]`` tables is refused before they are read.

    Returns
    -------
    KeyframeFile
        The checked content.

    Raises
    ------
    InputError
        Unreadable or invalid TOML, an unknown or missing field, a value of the wrong type
        or range, times that do not strictly increase, an expression that does not parse
        (unknown preset or AU), more keyframes than the budget; the file and field are
        named.
    """
    from lianpu.au.aubank import AUBank

    max_keyframes = _budget.limit(max_keyframes, "max_keyframes")

    path = Path(path)
    doc = read_toml(path, error=InputError)
    unknown = sorted(set(doc) - set(_TOP))
    if unknown:
        raise InputError(f"{path}: {unknown[0]}: unknown field: expected only {list(_TOP)}")

    def field(name: str, check, default=None):
        if name not in doc:
            return default
        try:
            return check(doc[name])
        except InputError as e:
            raise InputError(f"{path}: {name}: {_reason(e, name)}") from None

    def text(v):
        if not isinstance(v, str) or not v:
            raise InputError(f"expected a non-empty string, got {v!r}")
        return v

    makeup = field("makeup", text)
    fps = field("fps", lambda v: _fps(v, "fps"), KEYFRAME_FPS)
    easing = field("easing", lambda v: _check_easing(v, "easing"), "linear")
    duration = field("duration", lambda v: _number(v, "duration", minimum=0.0))
    tables = doc.get("keyframe")
    if tables is None:
        raise InputError(f"{path}: keyframe: missing field: expected [[keyframe]] tables with "
                         "time and expression")
    if not isinstance(tables, list) or not tables or \
            not all(isinstance(t, dict) for t in tables):
        raise InputError(f"{path}: keyframe: expected one or more [[keyframe]] tables, got "
                         f"{excerpt(tables)}")
    _budget.check(f"{path}: keyframe", len(tables), max_keyframes, "max_keyframes",
                  "keyframes")
    bank = au_bank if au_bank is not None else AUBank()
    frames: list[Keyframe] = []
    for i, table in enumerate(tables):
        where = f"{path}: keyframe[{i}]"
        check_fields(table, where, _KEY, ("time", "expression"), error=InputError)
        try:
            time = _number(table["time"], "time", minimum=0.0)
        except InputError as e:
            raise InputError(f"{where}.time: {_reason(e, 'time')}") from None
        if frames and not time > frames[-1].time:
            raise InputError(f"{where}.time: {time:g} s is not after keyframe[{i - 1}].time "
                             f"{frames[-1].time:g} s: expected strictly increasing times")
        try:
            intensity = _number(table.get("intensity", 1.0), "intensity", minimum=0.0)
            if intensity > 1.0:
                raise InputError(f"expected a number in [0, 1], got {intensity!r}")
        except InputError as e:
            raise InputError(f"{where}.intensity: {_reason(e, 'intensity')}") from None
        spec = table["expression"]
        if not isinstance(spec, str):
            raise InputError(f"{where}.expression: expected a string (a preset or AU=value "
                             f"items), got {spec!r}")
        try:
            expression = parse_expression(spec, bank, intensity)
        except LianpuError as e:
            raise InputError(f"{where}.expression: {_reason(e, 'expression')}") from None
        seg = table.get("easing")
        if seg is not None:
            try:
                _check_easing(seg, "easing")
            except InputError as e:
                raise InputError(f"{where}.easing: {_reason(e, 'easing')}") from None
        frames.append(Keyframe(time, expression, seg))
    if duration is not None and duration < frames[-1].time:
        raise InputError(f"{path}: duration: expected at least the last keyframe's time "
                         f"{frames[-1].time:g} s, got {duration:g} s")
    return KeyframeFile(path, makeup, fps, easing, duration, tuple(frames))


def _reason(e: LianpuError, name: str) -> str:
    """The message of a check of field ``name`` without its leading ``name:``."""
    text = str(e)
    return text.removeprefix(f"{name}: ")
