"""Tile labels for contact sheets, in Chinese when a CJK font is at hand.

:func:`draw_label` writes a label on a band at the foot of an RGB tile. With Pillow and a
font that has the CJK glyphs (Noto Sans CJK from Debian's ``fonts-noto-cjk``, WenQuanYi,
the system fonts of macOS and Windows, or the file named by ``$LIANPU_CJK_FONT``) the text
is drawn as given, ``"关羽 Guan Yu"``; without them the ASCII fallback is drawn with
OpenCV's Hershey font, as before. :func:`draw_lines` writes centred lines the same way (the
row headings of a contact sheet, on a band left of each row), :func:`text_width` measures
them. :func:`cjk_font` says which font was found.
"""

from __future__ import annotations

import functools
import os
from pathlib import Path

import cv2
import numpy as np

__all__ = ["cjk_font", "draw_label", "draw_lines", "label_height", "text_width"]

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


def _ascii(text: str, fallback: str | None) -> str:
    return (fallback if fallback is not None else text).encode("ascii", "replace").decode()


def _hershey_scale(px: int) -> float:
    return 0.32 if px < 13 else 0.42


def _pil_font(px: int):
    """The CJK font at ``px`` pixels, or None (no font, or an unreadable file)."""
    path = cjk_font()
    if path is None:
        return None
    try:
        return _font(path, px)
    except (OSError, ValueError):
        return None  # an unreadable font file: fall back to ASCII


def text_width(text: str, px: int, fallback: str | None = None) -> int:
    """Width in pixels of ``text`` as :func:`draw_lines` writes it at ``px`` pixels.

    Parameters
    ----------
    text : str
        One line, Chinese allowed.
    px : int
        Font size, px (the tile labels use ``label_height(width) - 6``).
    fallback : str, optional
        The ASCII text measured when no CJK font is found.

    Returns
    -------
    int
        Pixels.
    """
    f = _pil_font(px)
    if f is not None:
        return int(np.ceil(f.getlength(text)))
    (w, _), _ = cv2.getTextSize(_ascii(text, fallback), cv2.FONT_HERSHEY_SIMPLEX,
                                _hershey_scale(px), 1)
    return int(w)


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
    f = _pil_font(px)
    if f is not None:
        from PIL import Image, ImageDraw

        while len(text) > 1 and f.getlength(text) > w - 6:
            text = text[:-1]
        img = Image.fromarray(np.ascontiguousarray(tile[-height:]))
        ImageDraw.Draw(img).text((3, height - 4), text, font=f, fill=(245, 242, 236),
                                 anchor="ls")
        tile[-height:] = np.asarray(img)
        return
    cv2.putText(tile, _ascii(text, fallback)[:28], (3, tile.shape[0] - 5),
                cv2.FONT_HERSHEY_SIMPLEX, _hershey_scale(px), (245, 242, 236), 1, cv2.LINE_AA)


def draw_lines(box: np.ndarray, lines, px: int, fallbacks=None) -> None:
    """Write lines of text centred in ``box`` (RGB uint8, in place), one under the other.

    The heading of a contact sheet's row: the same font and colour as :func:`draw_label`,
    without its band (``box`` is the heading's band).

    Parameters
    ----------
    box : ndarray of shape (rows, columns, 3), uint8, C-contiguous
        Where to write, changed in place.
    lines : sequence of str
        The lines, Chinese allowed; a line wider than ``box`` is cut.
    px : int
        Font size, px; lines are ``1.3 px`` apart.
    fallbacks : sequence of str, optional
        The ASCII lines written when no CJK font is found (default: the lines with
        non-ASCII characters replaced by ``?``).
    """
    rows, w = box.shape[:2]
    lines = [str(s) for s in lines]
    fallbacks = list(fallbacks) if fallbacks is not None else [None] * len(lines)
    if len(fallbacks) != len(lines):
        raise ValueError(f"fallbacks: expected {len(lines)} (one per line), got {len(fallbacks)}")
    step = round(1.3 * px)
    top = (rows - step * len(lines)) / 2 + step / 2  # centre of the first line
    f = _pil_font(px)
    if f is not None:
        from PIL import Image, ImageDraw

        img = Image.fromarray(box)
        draw = ImageDraw.Draw(img)
        for k, text in enumerate(lines):
            while len(text) > 1 and f.getlength(text) > w - 6:
                text = text[:-1]
            draw.text((w / 2, top + k * step), text, font=f, fill=(245, 242, 236), anchor="mm")
        box[:] = np.asarray(img)
        return
    scale = _hershey_scale(px)
    for k, (text, fb) in enumerate(zip(lines, fallbacks, strict=True)):
        s = _ascii(text, fb)
        (tw, th), _ = cv2.getTextSize(s, cv2.FONT_HERSHEY_SIMPLEX, scale, 1)
        org = (max(2, (w - tw) // 2), int(top + k * step + th / 2))
        cv2.putText(box, s, org, cv2.FONT_HERSHEY_SIMPLEX, scale, (245, 242, 236), 1,
                    cv2.LINE_AA)
