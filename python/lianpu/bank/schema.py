"""The vocabulary of the pattern bank, as ``patterns/FORMAT.md`` fixes it.

One table, used by the loaders and the validators: the face canvas, the painting layers in
order, the pattern classes with their region, layer and allowed sides, and the colour roles.
"""

from __future__ import annotations

import re
from typing import NamedTuple

__all__ = [
    "CANVAS",
    "CLASSES",
    "FILL_RULES",
    "LAYERS",
    "MIDLINE",
    "MOTIONS",
    "ROLES",
    "SIDES",
    "ClassSpec",
    "is_snake_case",
]

#: The face canvas ``(x0, y0, width, height)`` in SVG user units, y down.
CANVAS: tuple[float, float, float, float] = (0.0, 0.0, 1000.0, 1250.0)

#: The vertical midline, canvas units; mirroring maps ``X -> 2 * MIDLINE - X``.
MIDLINE: float = 500.0


class ClassSpec(NamedTuple):
    """A pattern class: what one FFD lattice deforms."""

    region: str
    name: str
    layer: str
    sides: tuple[str, ...]

    @property
    def key(self) -> str:
        """``region/class``, the folder of its files under ``patterns/``."""
        return f"{self.region}/{self.name}"


#: Painting layers, in painting order, with their rank (1 is painted first).
LAYERS: dict[str, int] = {
    "field": 1,
    "ground": 2,
    "brow": 3,
    "socket": 3,
    "forehead": 4,
    "nose": 4,
    "mouth": 4,
    "cheek": 4,
    "eye": 5,
    "mouth_interior": 5,
}

_R, _C, _RC = ("right",), ("centre",), ("right", "centre")

#: Pattern classes by class name (class names are unique across regions).
CLASSES: dict[str, ClassSpec] = {
    spec.name: spec
    for spec in [
        ClassSpec("field", "field", "field", _C),
        # FORMAT.md gives the white grounds "right / centre": a brow or eye ground may be a
        # one-sided shape or a band across the midline, so both sides are accepted.
        ClassSpec("ground", "brow_ground", "ground", _RC),
        ClassSpec("ground", "eye_ground", "ground", _RC),
        ClassSpec("ground", "nose_ground", "ground", _RC),
        ClassSpec("brow", "brow", "brow", _R),
        ClassSpec("eye", "socket", "socket", _R),
        ClassSpec("forehead", "forehead", "forehead", _C),
        ClassSpec("nose", "nose", "nose", _C),
        ClassSpec("mouth", "mouth_corner", "mouth", _R),
        ClassSpec("cheek", "cheek", "cheek", _R),
        ClassSpec("eye", "eyeball", "eye", _R),
        ClassSpec("eye", "pupil", "eye", _R),
        ClassSpec("eye", "lid", "eye", _R),
        ClassSpec("mouth", "teeth", "mouth_interior", _C),
        ClassSpec("mouth", "interior", "mouth_interior", _C),
    ]
}

SIDES: tuple[str, ...] = ("right", "centre")

ROLES: tuple[str, ...] = (
    "main",
    "white",
    "black",
    "accent",
    "accent2",
    "skin",
    "eye_white",
    "pupil",
    "teeth",
    "mouth",
)

FILL_RULES: tuple[str, ...] = ("nonzero", "evenodd")

#: How expressions move a pattern (``data-motion``): by its class's lattice point by point,
#: or rigidly, by the best-fit similarity of that motion (emblems that must not squash).
MOTIONS: tuple[str, ...] = ("lattice", "rigid")

_SNAKE = re.compile(r"[a-z][a-z0-9]*(?:_[a-z0-9]+)*")


def is_snake_case(name: str) -> bool:
    """Whether ``name`` is ASCII snake_case (``bang_chui_mei``, ``eye2``).

    Parameters
    ----------
    name : str
        The candidate identifier.

    Returns
    -------
    bool
        True for lower-case ASCII words of letters and digits joined by single underscores,
        starting with a letter.

    Examples
    --------
    >>> is_snake_case("bang_chui_mei"), is_snake_case("BangChui"), is_snake_case("a__b")
    (True, False, False)
    """
    return isinstance(name, str) and _SNAKE.fullmatch(name) is not None
