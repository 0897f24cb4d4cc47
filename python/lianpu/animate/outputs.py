"""The rules every export follows: sizes, rates, backgrounds, file names, no half files.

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
"""

from __future__ import annotations

import os
import re
from pathlib import Path

from lianpu._util.validate import is_int
from lianpu.bank.colour import opaque_hex
from lianpu.errors import InputError
from lianpu.render.raster import check_raster_budget

# The inline player of a notebook (Animation._repr_html_): its width, px, and most frames.
REPR_SIZE = 256


REPR_FRAMES = 50


#: Default frame width of exports, px (height 1.25 times that).
DEFAULT_SIZE = 256


#: Default ``ss`` of export rasters: None, every pixel's exact covered area (the compiled
#: rasteriser); an integer asks for the NumPy twin's ``ss x ss`` samples instead.
DEFAULT_SS = None


#: Slowest frame rate accepted, frames per second: a frame a minute and a half (a GIF delay
#: has 16 bits of centiseconds; ffmpeg's rate a denominator of 1001).
MIN_FPS = 0.01
#: Fastest frame rate accepted, frames per second: a thousand a second.
MAX_FPS = 1000.0


#: Fastest frame rate of a GIF that browsers play at its stated speed.
MAX_GIF_FPS = 50.0


#: Fastest file frame rate that :meth:`Animation.from_track` keeps without resampling.
MAX_TRACK_FPS = 60.0


#: Frame rate a track is resampled at when its own cannot be kept and none is asked for.
TRACK_FPS = 30.0


#: Default frame rate of keyframed animations.
KEYFRAME_FPS = 25.0


WHITE = "#ffffff"


_FRAME = re.compile(r"frame_\d+\.png")


def check_raster(size, ss, background, max_pixels: int) -> tuple[int, int, str | None]:
    """Refuse bad raster options, or a frame over the budget, before any file is touched.

    Returns the frame's ``(rows, columns)`` and the background as ``#rrggbb`` (or None).
    """
    rows, cols = check_raster_budget(None, size, max_pixels)
    if ss is not None and (not is_int(ss) or not 1 <= ss <= 32):
        raise InputError(f"ss: expected None (exact area) or an integer 1..32 (samples per "
                         f"pixel along each axis, the NumPy twin), got {ss!r}")
    return rows, cols, check_background(background)


def check_background(background) -> str | None:
    """Any accepted colour form (:mod:`lianpu.bank.colour`) as ``#rrggbb``; None stays None."""
    return None if background is None else opaque_hex(background, "background")


def format_of(path) -> str:
    """The export format a path asks for: ``gif``, ``mp4``, ``svg`` or ``png`` (a folder)."""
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


def refuse_existing(path: Path, overwrite: bool, *, folder: bool) -> None:
    """Refuse an existing file (or a folder of more than PNG frames) unless ``overwrite``."""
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
