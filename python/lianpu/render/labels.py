"""Tile labels for contact sheets, in Chinese when a CJK font is at hand.

:func:`draw_label` writes a label on a band at the foot of an RGB tile. With Pillow and a
font that has the CJK glyphs (Noto Sans CJK from Debian's ``fonts-noto-cjk``, WenQuanYi,
the system fonts of macOS and Windows, or the file named by ``$LIANPU_CJK_FONT``) the text
is drawn as given, ``"关羽 Guan Yu"``; without them the ASCII fallback is drawn with
OpenCV's Hershey font, as before. :func:`cjk_font` says which font was found.
"""

from __future__ import annotations

import functools
import os
from pathlib import Path

import cv2
import numpy as np

__all__ = ["cjk_font", "draw_label", "label_height"]

#: Where CJK fonts usually are; the first file that exists is used.
FONT_CANDIDATES = (
    "/usr/share/fonts/opentype/noto/NotoSansCJK-Regular.ttc",
    "/usr/share/fonts/noto-cjk/NotoSansCJK-Regular.ttc",
    "/usr/share/fonts/google-noto-cjk/NotoSansCJK-Regular.ttc",
    "/usr/share/fonts/truetype/wqy/wqy-zenhei.ttc",
    "/usr/share/fonts/truetype/wqy/wqy-microhei.ttc",
    "/System/Library/Fonts/PingFang.ttc",
    "/System/Library/Fonts/STHeiti Light.ttc",
    "C:/Windows/Fonts/msyh.ttc",
    "C:/Windows/Fonts/simhei.ttf",
)


@functools.lru_cache(maxsize=1)
def cjk_font() -> Path | None:
    """The CJK font file labels are drawn with, or None (ASCII labels).

    Returns
    -------
    Path or None
        ``$LIANPU_CJK_FONT`` when it names a file, else the first of
        :data:`FONT_CANDIDATES` that exists; None without Pillow or without any of them.
    """
    try:
        import PIL.ImageFont  # noqa: F401
    except ImportError:
        return None
    env = os.environ.get("LIANPU_CJK_FONT")
    for name in ((env,) if env else ()) + FONT_CANDIDATES:
        if Path(name).is_file():
            return Path(name)
    return None


@functools.lru_cache(maxsize=8)
def _font(path: Path, px: int):
    from PIL import ImageFont

    return ImageFont.truetype(str(path), px)


def _band(tile: np.ndarray, height: int) -> None:
    band = tile[-height:]
    band[:] = (band.astype(np.float32) * 0.45 + 0.55 * 24).astype(np.uint8)


def label_height(width: int) -> int:
    """Rows of the band :func:`draw_label` writes on a tile ``width`` px wide."""
    return (11 if width < 160 else 13) + 6


def draw_label(tile: np.ndarray, text: str, fallback: str | None = None) -> None:
    """Write ``text`` on a dark band at the foot of ``tile`` (RGB uint8, in place).

    Parameters
    ----------
    tile : ndarray of shape (rows, columns, 3), uint8
        The tile, changed in place.
    text : str
        The label, Chinese allowed.
    fallback : str, optional
        What to write when no CJK font is found (default: ``text`` with non-ASCII
        characters replaced by ``?``).
    """
    w = tile.shape[1]
    height = label_height(w)
    px = height - 6
    _band(tile, height)
    font = cjk_font()
    if font is not None:
        try:
            from PIL import Image, ImageDraw

            f = _font(font, px)
            while len(text) > 1 and f.getlength(text) > w - 6:
                text = text[:-1]
            img = Image.fromarray(np.ascontiguousarray(tile[-height:]))
            ImageDraw.Draw(img).text((3, height - 4), text, font=f, fill=(245, 242, 236),
                                     anchor="ls")
            tile[-height:] = np.asarray(img)
            return
        except (OSError, ValueError):
            pass  # an unreadable font file: fall back to ASCII
    ascii_text = fallback if fallback is not None else text
    ascii_text = ascii_text.encode("ascii", "replace").decode()
    scale = 0.32 if w < 160 else 0.42
    cv2.putText(tile, ascii_text[:28], (3, tile.shape[0] - 5), cv2.FONT_HERSHEY_SIMPLEX,
                scale, (245, 242, 236), 1, cv2.LINE_AA)
