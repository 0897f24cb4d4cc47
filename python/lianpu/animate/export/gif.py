"""GIF export: one shared palette, whole-centisecond delays.

``.gif`` (Pillow): one **shared palette** for all frames, so colours do not flicker between
frames: every flat colour of the makeup (background, skin, each layer) is an exact entry,
and the remaining entries are blends of every pair of them at 1/2, then 1/4 and 3/4, and so
on until 256 -- the antialiased edge pixels, which the rasteriser composites as
exactly such blends in sRGB. Each pixel takes the nearest entry (no dithering, which would
speckle the flat areas). Delays are whole centiseconds, rounded cumulatively so that frame
``k`` starts at ``round(100 k / fps)`` cs and the clip keeps its length; browsers play
delays under 2 cs as 10 cs, so ``fps`` must be at most 50. Pillow stores consecutive
identical frames once with their delays summed (same timing, fewer frames). The frames are
held in memory as palette indices (1 byte per pixel) until the file is written.
"""

from __future__ import annotations

import io
import os
import typing
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from lianpu._util import budget as _budget
from lianpu._util.budget import MAX_PIXELS
from lianpu._util.files import write_atomic
from lianpu._util.optional import require
from lianpu.animate.outputs import (
    DEFAULT_SIZE,
    DEFAULT_SS,
    MAX_GIF_FPS,
    WHITE,
    check_raster,
    refuse_existing,
)
from lianpu.bank.palette import parse_hex
from lianpu.errors import InputError

if typing.TYPE_CHECKING:
    from lianpu.animate.clip import Animation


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


def write_gif(anim: Animation, path: str | os.PathLike, *, size: int = DEFAULT_SIZE,
              background: str | None = None, ss: int | None = DEFAULT_SS,
              overwrite: bool = True, max_pixels: int = MAX_PIXELS,
              progress: bool | None = None) -> Path:
    """The body of :meth:`Animation.write_gif` (its documentation)."""
    Image = require("PIL.Image", "GIF export")

    path = Path(path)
    rows, cols, background = check_raster(size, ss, background, max_pixels)
    _budget.check(f"{path}: {len(anim)} frames of {cols} x {rows} px (a GIF holds them "
                  "all)", len(anim) * rows * cols, 32 * max_pixels, "max_pixels",
                  "pixels (32 x max_pixels)")
    refuse_existing(path, overwrite, folder=False)
    if anim.fps > MAX_GIF_FPS:
        raise InputError(f"{path}: GIF delays are whole centiseconds and browsers play "
                         f"delays under 20 ms at 100 ms: expected fps <= {MAX_GIF_FPS:g}, "
                         f"got {anim.fps:g} (make the animation at a lower fps, or "
                         "write MP4)")
    bg = background or WHITE
    palette = gif_palette(anim.colours(bg))
    pal_bytes = palette.tobytes()
    frames = []
    for rgba in anim._frames(size, bg, ss, progress, path.name):
        rgb = rgba[..., :3]
        im = Image.frombytes("P", (rgb.shape[1], rgb.shape[0]),
                             _nearest(rgb, palette).tobytes())
        im.putpalette(pal_bytes)
        frames.append(im)
    starts = [round(100 * k / anim.fps) for k in range(len(anim) + 1)]
    delays = [10 * (b - a) for a, b in zip(starts, starts[1:], strict=False)]
    data = io.BytesIO()  # a GIF of flat colours is small: write it in one piece
    frames[0].save(data, format="GIF", save_all=True, append_images=frames[1:],
                   duration=delays, loop=0, palette=pal_bytes, optimize=False)
    return write_atomic(path, data.getvalue(), overwrite=overwrite)
