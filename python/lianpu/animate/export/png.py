"""PNG-sequence export: a folder of frames, staged and renamed whole.

a **folder** (a name without a suffix, or ending in ``/``): a PNG sequence
``frame_00000.png``, ``frame_00001.png``, ... (RGBA, transparent unless a background is
given), at ``fps`` frames per second (``ffmpeg -framerate FPS -i frame_%05d.png``).
A ``.png`` name is refused: one file cannot hold the sequence.
"""

from __future__ import annotations

import os
import typing
from pathlib import Path

from lianpu._util.budget import MAX_PIXELS
from lianpu._util.files import staged_folder
from lianpu.animate.outputs import DEFAULT_SIZE, DEFAULT_SS, check_raster, refuse_existing
from lianpu.render.raster import encode_png

if typing.TYPE_CHECKING:
    from lianpu.animate.clip import Animation


def write_png_sequence(anim: Animation, folder: str | os.PathLike, *, size: int = DEFAULT_SIZE,
                       background: str | None = None, ss: int | None = DEFAULT_SS,
                       overwrite: bool = True, max_pixels: int = MAX_PIXELS,
                       progress: bool | None = None) -> Path:
    """The body of :meth:`Animation.write_png_sequence` (its documentation)."""
    folder = Path(folder)
    *_, background = check_raster(size, ss, background, max_pixels)
    refuse_existing(folder, overwrite, folder=True)
    digits = max(5, len(str(len(anim) - 1)))
    with staged_folder(folder, overwrite=overwrite,
                       replaceable=lambda p: refuse_existing(p, True, folder=True)) as tmp:
        for k, rgba in enumerate(anim._frames(size, background, ss, progress, folder.name)):
            target = tmp / f"frame_{k:0{digits}d}.png"
            with open(target, "wb") as f:
                f.write(encode_png(rgba))
                f.flush()
                os.fsync(f.fileno())
    return folder
