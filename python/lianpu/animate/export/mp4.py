"""MP4 export: H.264 yuv420p through the ffmpeg of imageio-ffmpeg, frames streamed.

``.mp4``: H.264, ``yuv420p``, BT.709 colour tagged, ``+faststart`` (the index first, so it
streams), written by the ffmpeg binary that the **imageio-ffmpeg** wheel carries, with
frames streamed through a pipe. Browsers (and Jupyter's ``Video``) play H.264 ``yuv420p``;
OpenCV's pip wheel cannot be used for this: it is built without an H.264 encoder, so its
``VideoWriter`` opens ``.mp4`` only with ``mp4v`` (MPEG-4 Part 2, which no browser plays;
``avc1``, ``H264`` and ``X264`` fail to open). yuv420p needs even sizes: an odd width or
height is padded by one pixel of background on the right or bottom.
"""

from __future__ import annotations

import os
import subprocess
import tempfile
import typing
from fractions import Fraction
from pathlib import Path

import numpy as np

from lianpu._util.budget import MAX_PIXELS
from lianpu._util.files import staged_file
from lianpu._util.optional import require
from lianpu._util.validate import is_int
from lianpu.animate.outputs import DEFAULT_SIZE, DEFAULT_SS, WHITE, check_raster, refuse_existing
from lianpu.bank.palette import parse_hex
from lianpu.errors import InputError, WriteError
from lianpu.render.raster import image_shape

if typing.TYPE_CHECKING:
    from lianpu.animate.clip import Animation


def write_mp4(anim: Animation, path: str | os.PathLike, *, size: int = DEFAULT_SIZE,
              background: str | None = None, ss: int | None = DEFAULT_SS, crf: int = 18,
              overwrite: bool = True, max_pixels: int = MAX_PIXELS,
              progress: bool | None = None) -> Path:
    """The body of :meth:`Animation.write_mp4` (its documentation)."""
    imageio_ffmpeg = require("imageio_ffmpeg", "MP4 export")

    path = Path(path)
    *_, background = check_raster(size, ss, background, max_pixels)
    refuse_existing(path, overwrite, folder=False)
    if not is_int(crf) or not 0 <= crf <= 51:
        raise InputError(f"crf: expected an integer 0..51, got {crf!r}")
    bg = background or WHITE
    rows, cols = image_shape(size)
    height, width = rows + rows % 2, cols + cols % 2
    exe = imageio_ffmpeg.get_ffmpeg_exe()
    with staged_file(path, overwrite=overwrite) as tmp, tempfile.TemporaryFile() as log:
        cmd = [exe, "-hide_banner", "-loglevel", "error", "-y",
               "-f", "rawvideo", "-pix_fmt", "rgb24", "-s", f"{width}x{height}",
               "-r", str(Fraction(anim.fps).limit_denominator(1001)), "-i", "pipe:0",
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
            for rgba in anim._frames(size, bg, ss, progress, path.name):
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
