"""The clip: an animation's frames as one intensity matrix, evaluated in one core call.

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

**Export** (:meth:`Animation.write` chooses by the suffix): ``.gif``, ``.mp4``, ``.svg`` (SMIL)
or a folder of PNGs, one module each in :mod:`lianpu.animate.export`.

Rasters are the exact-area rasteriser's (:func:`lianpu.render.raster.layer_coverages` and
:func:`lianpu.render.raster.composite`), exact in area (:data:`DEFAULT_SS`). GIF and
MP4 have no useful transparency, so they are painted on white unless ``background`` is given.
"""

from __future__ import annotations

import functools
import math
import os
import warnings
from collections import deque
from collections.abc import Iterator
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np

from lianpu._util import budget as _budget
from lianpu._util.budget import MAX_FRAMES, MAX_KEYFRAMES, MAX_PIXELS
from lianpu._util.files import write_atomic
from lianpu._util.progress import bar
from lianpu._util.validate import is_int
from lianpu.animate.keyframes import (
    as_keyframes,
    check_easing,
    check_fps,
    check_number,
    frame_count,
    keyframe_intensities,
)
from lianpu.animate.outputs import (
    DEFAULT_SIZE,
    DEFAULT_SS,
    KEYFRAME_FPS,
    MAX_TRACK_FPS,
    MIN_FPS,
    REPR_FRAMES,
    REPR_SIZE,
    TRACK_FPS,
    check_background,
    format_of,
    refuse_existing,
)
from lianpu.au.channel_map import ExpressionTrack
from lianpu.au.expression import Expression
from lianpu.bank.drawing import Drawing
from lianpu.errors import AUBankError, InputError, LianpuWarning
from lianpu.render.raster import rasterize_makeup
from lianpu.rig.express import MakeupRig

__all__ = ["Animation"]

#: Threads that render an export's frames (at most; one per core).
MAX_RENDER_THREADS = 8
#: Frames rendered ahead of the one being written, per thread.
FRAMES_AHEAD = 2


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
        self.fps = check_fps(fps, "fps")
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
        fps = check_fps(fps, "fps")
        check_easing(easing, "easing")
        if hasattr(keyframes, "__len__"):
            _budget.check("keyframes", len(keyframes),
                          _budget.limit(max_keyframes, "max_keyframes"), "max_keyframes",
                          "keyframes")
        frames = as_keyframes(keyframes, rig.au_bank)
        last = frames[-1].time
        end = last if duration is None else check_number(duration, "duration", minimum=0.0)
        if end < last:
            raise InputError(f"duration: expected at least the last keyframe's time "
                             f"{last:g} s, got {end:g} s")
        n = frame_count(end, fps, f"an animation of {end:g} s at {fps:g} fps", max_frames)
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
            t = t[0] + np.arange(len(t)) / check_fps(video_fps, "video_fps")
        if fps is not None:
            fps = check_fps(fps, "fps")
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
        n = frame_count(span, fps, f"track timestamps over {span:g} s, resampled at {fps:g} "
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
              ss: int | None = DEFAULT_SS) -> np.ndarray:
        """Frame ``k`` rendered by the exact-area rasteriser.

        Parameters
        ----------
        k : int
            Frame index.
        size : int, default 256
            Width, px (height ``round(1.25 size)``).
        background : str, optional
            Opaque ``#rrggbb`` behind the face; transparent by default.
        ss : int, optional
            None: exact area (the compiled rasteriser); an integer: ``ss x ss`` samples
            per pixel (the NumPy twin).

        Returns
        -------
        ndarray of shape (rows, size, 4), uint8
            Straight RGBA, ``rasterize_makeup(self.drawing(k), size, background=background,
            ss=ss)`` (:func:`lianpu.rasterize_makeup`).
        """
        background = check_background(background)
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
        background = check_background(background)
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
              background: str | None = None, ss: int | None = DEFAULT_SS, overwrite: bool = True,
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
        ss : int, optional
            None: exact area (the compiled rasteriser); an integer: ``ss x ss`` samples
            per pixel (the NumPy twin); not used by SVG.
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
        fmt = format if format is not None else format_of(path)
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

    def _frames(self, size: int, background: str | None, ss: int | None, progress,
                label: str) -> Iterator[np.ndarray]:
        """Each frame rendered (RGBA), in order, counted by a progress bar.

        Frames render on every core (the compiled rasteriser releases the GIL), at most
        :data:`FRAMES_AHEAD` per thread ahead of the one handed out, so an export holds a
        few frames in memory, never the clip.
        """
        workers = max(1, min(os.cpu_count() or 1, MAX_RENDER_THREADS))
        with bar(len(self), label, progress, unit="frame") as counter, \
                ThreadPoolExecutor(workers) as pool:
            pending: deque = deque()
            k = 0
            while k < len(self) or pending:
                while k < len(self) and len(pending) < FRAMES_AHEAD * workers:
                    pending.append(pool.submit(self.frame, k, size, background=background,
                                               ss=ss))
                    k += 1
                yield pending.popleft().result()
                counter.update()

    def write_gif(self, path: str | os.PathLike, *, size: int = DEFAULT_SIZE,
                  background: str | None = None, ss: int | None = DEFAULT_SS,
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
        ss : int, optional
            None: exact area (the compiled rasteriser); an integer: ``ss x ss`` samples
            per pixel (the NumPy twin).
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
        from lianpu.animate.export.gif import write_gif

        return write_gif(self, path, size=size, background=background, ss=ss, overwrite=overwrite,
                         max_pixels=max_pixels, progress=progress)

    def write_mp4(self, path: str | os.PathLike, *, size: int = DEFAULT_SIZE,
                  background: str | None = None, ss: int | None = DEFAULT_SS, crf: int = 18,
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
        ss : int, optional
            None: exact area (the compiled rasteriser); an integer: ``ss x ss`` samples
            per pixel (the NumPy twin).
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
        from lianpu.animate.export.mp4 import write_mp4

        return write_mp4(self, path, size=size, background=background, ss=ss, crf=crf,
                         overwrite=overwrite, max_pixels=max_pixels, progress=progress)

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
        from lianpu.animate.export.svg import animation_svg

        return animation_svg(self, size=size, background=background, stride=stride,
                             precision=precision, max_pixels=max_pixels)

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
        refuse_existing(path, overwrite, folder=False)
        text = self.svg(size=size, background=background, stride=stride, precision=precision,
                        max_pixels=max_pixels)
        return write_atomic(path, text, overwrite=overwrite)

    def write_png_sequence(self, folder: str | os.PathLike, *, size: int = DEFAULT_SIZE,
                           background: str | None = None, ss: int | None = DEFAULT_SS,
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
        ss : int, optional
            None: exact area (the compiled rasteriser); an integer: ``ss x ss`` samples
            per pixel (the NumPy twin).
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
        from lianpu.animate.export.png import write_png_sequence

        return write_png_sequence(self, folder, size=size, background=background, ss=ss,
                                  overwrite=overwrite, max_pixels=max_pixels, progress=progress)

