"""Which pattern class each shape of a drawing belongs to: by its label, else by position.

A label names a class when one of its ``/``-separated components (the shape's own label
first, then its groups and layers outwards) contains an English or Chinese name of the
class (:data:`CLASS_NAMES`: ``brow``, ``eye socket``, ``眉``, ``眼窝`` ...); the longest
name found wins (a Chinese character counting as five letters), so ``眼白底`` (an eye
ground) is not read as ``眼白`` (an eyeball). Other shapes go to the class whose lattice
box (today's, ``au_bank/lattices.toml``) holds them best: the largest held
share of the shape's box, the smallest box among near ties (see :func:`position_class`).
"""

from __future__ import annotations

import dataclasses
import math
import re
from collections.abc import Mapping

from lianpu.au.lattices import LatticeSpec
from lianpu.bank.schema import CLASSES, MIDLINE

__all__ = ["CLASS_NAMES", "SKIP_WORDS", "Assignment", "label_class", "position_class",
           "side_of"]

#: Names that identify each class in a label: English (matched as whole words, plural
#: ``s`` allowed, ``_`` and ``-`` read as spaces; none is a pinyin syllable, since ids are
#: often pinyin) and Chinese (matched anywhere). The
#: longest name found wins, a Chinese character counting as five letters (one word).
CLASS_NAMES: dict[str, tuple[str, ...]] = {
    "field": ("field", "face field", "主色", "脸膛", "整脸"),
    "brow_ground": ("brow ground", "eyebrow ground", "眉白底", "眉底"),
    "eye_ground": ("eye ground", "socket ground", "眼白底", "眼底", "眼圈", "眼窝底"),
    "nose_ground": ("nose ground", "nose bridge", "鼻白底", "鼻底", "鼻梁", "豆腐块"),
    "brow": ("brow", "eyebrow", "眉"),
    "socket": ("socket", "eye socket", "eye outline", "眼窝", "眼眶", "眼"),
    "forehead": ("forehead", "third eye", "emblem", "脑门", "印堂", "额", "天眼", "月牙"),
    "nose": ("nose", "nose socket", "nostril", "鼻窝", "鼻"),
    "mouth_corner": ("mouth corner", "嘴叉", "嘴角", "嘴", "獠牙"),
    "cheek": ("cheek", "mole", "腮", "颊", "痣"),
    "eyeball": ("eyeball", "eye white", "sclera", "眼白", "眼球"),
    "pupil": ("pupil", "iris", "瞳"),
    "lid": ("lid", "eyelid", "lid line", "眼睑", "睑"),
    "teeth": ("teeth", "tooth", "牙"),
    "interior": ("interior", "mouth", "lips", "mouth interior", "mouth opening", "口腔", "口",
                 "嘴唇"),
}

#: Labels of shapes the canvas draws itself (its hair and contour go over every makeup):
#: such shapes are not imported.
SKIP_WORDS = ("hair", "发", "contour", "轮廓")

_CJK = re.compile(r"[\u3400-\u9fff]")
#: Weight of the size mismatch ``|log(shape box area / class box area)|`` against the
#: centre offset (in box halves) when boxes tie (see :func:`position_class`).
_SIZE_WEIGHT = 0.5


def _normal(text: str) -> str:
    return " ".join(text.lower().replace("_", " ").replace("-", " ").split())


def _names():
    out = []
    for cls, names in CLASS_NAMES.items():
        for name in names:
            if _CJK.search(name):
                out.append((5 * len(name), cls, name, None))
            else:
                phrase = _normal(name)
                rx = re.compile(r"(?<![a-z0-9])" + re.escape(phrase) + r"s?(?![a-z0-9])")
                out.append((len(phrase), cls, phrase, rx))
    return sorted(out, key=lambda t: -t[0])


_NAMES = _names()


def label_class(label: str, id: str = "", group: str = "") -> tuple[str, str] | None:
    """The class a label names, and the name found.

    The shape's id is read first (editors make up ids like ``path12``, so an id that names
    a class was given by the artist; a clone's ``use/source`` id is read use first), then
    the innermost label component, the group's id, and the outer label components (its
    groups' and layers' labels) inwards out.

    Parameters
    ----------
    label : str
        ``/``-separated labels (layers and groups outwards in, the shape's own last).
    id, group : str, optional
        The shape's id and its group's id.

    Returns
    -------
    (str, str) or None
        ``(class, name)``; None when no component names a class.

    Examples
    --------
    >>> label_class("Layer 1/眼白底 left")
    ('eye_ground', '眼白底')
    >>> label_class("brows/sleeping-silkworm")
    ('brow', 'brow')
    >>> label_class("path12") is None
    True
    """
    parts = label.split("/") if label else []
    for part in [*id.split("/"), *parts[-1:], group, *reversed(parts[:-1])]:
        text = _normal(part)
        for _, cls, name, rx in _NAMES:
            if (name in text) if rx is None else rx.search(text):
                return cls, name
    return None


def side_of(bounds: tuple[float, float, float, float], eps: float = 1e-6) -> str:
    """Where a box lies: ``"right"`` (X <= 500), ``"left"`` (X >= 500) or ``"across"``."""
    x0, _, x1, _ = bounds
    if x1 <= MIDLINE + eps:
        return "right"
    if x0 >= MIDLINE - eps:
        return "left"
    return "across"


def position_class(bounds: tuple[float, float, float, float],
                   lattices: Mapping[str, LatticeSpec], light: bool = True
                   ) -> tuple[str, float]:
    """The class whose lattice box best holds a shape's bounding box.

    The smallest box that holds (nearly) as much of the shape as the best one does: among
    the classes whose box holds at least 95 % of the largest share of the shape's box any
    class holds, the one with the smallest box, so that a pupil goes to ``pupil`` rather
    than to ``socket`` or ``field``, whose boxes hold it too.

    Parameters
    ----------
    bounds : tuple of 4 floats
        The shape's ``(x0, y0, x1, y1)``, canvas units.
    lattices : mapping of str to LatticeSpec
        The class lattices (their authored boxes; a left shape is compared mirrored).
    light : bool, default True
        The shape's fill is light (CIELAB L* >= 70): only light shapes may be white
        grounds (``brow_ground``, ``eye_ground``, ``nose_ground``).

    Returns
    -------
    (str, float)
        The class and the share of the shape's box its box holds (0..1).
    """
    side = side_of(bounds)
    x0, y0, x1, y1 = bounds
    right = (2 * MIDLINE - x1, y0, 2 * MIDLINE - x0, y1) if side == "left" else bounds
    area = max((x1 - x0) * (y1 - y0), 1e-12)
    held = {}
    for cls, spec in lattices.items():
        sides = CLASSES[cls].sides
        if "centre" not in sides if side == "across" else "right" not in sides:
            continue  # across the midline: a centre class; one-sided: a one-sided class
        if CLASSES[cls].region == "ground" and not light:
            continue
        b = bounds if spec.side == "centre" else right
        bx0, by0, bx1, by1 = spec.box
        ix = max(0.0, min(b[2], bx1) - max(b[0], bx0))
        iy = max(0.0, min(b[3], by1) - max(b[1], by0))
        # How far off the box's centre the shape's centre lies, in box halves.
        off = max(abs(b[0] + b[2] - bx0 - bx1) / (bx1 - bx0),
                  abs(b[1] + b[3] - by0 - by1) / (by1 - by0))
        held[cls] = (ix * iy / area, off + _SIZE_WEIGHT * abs(math.log(
            area / ((bx1 - bx0) * (by1 - by0)))))
    if not held:
        return "field", 0.0
    best = max(h for h, _ in held.values())
    cls = min((c for c, (h, _) in held.items() if h >= 0.95 * best), key=lambda c: held[c][1])
    return cls, held[cls][0]


@dataclasses.dataclass(frozen=True)
class Assignment:
    """What the importer made of one shape of the drawing (a row of the printed table).

    Attributes
    ----------
    index : int
        Index into the drawing's shapes.
    id, label : str
        The shape's.
    class_ : str or None
        The pattern class; None for the face outline and skipped shapes.
    how : str
        Why: ``label 'brow'``, ``position (97% in the brow box)``, ``map.toml``,
        ``face outline``, ``skipped (...)``.
    side : str
        ``"right"``, ``"left"`` or ``"across"`` the midline, on the canvas.
    bounds : tuple of 4 floats
        Its box on the canvas.
    """

    index: int
    id: str
    label: str
    class_: str | None
    how: str
    side: str
    bounds: tuple[float, float, float, float]
