"""Matching a drawing's fills to the named palette, adding custom colours where none is close.

The distance is CIE76, the Euclidean distance ΔE*ab in CIELAB (sRGB with the D65 white,
IEC 61966-2-1 and CIE 15:2004): about 2.3 is a just noticeable difference, and a fill
within :data:`DEFAULT_MAX_DISTANCE` of a palette colour takes that colour's name. Farther
fills become custom palette entries ``custom_rrggbb`` of the imported folder.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping

import numpy as np

from lianpu.bank.palette import Colour, parse_hex

__all__ = ["DEFAULT_MAX_DISTANCE", "ColourMatch", "delta_e", "lab", "match_colours"]

#: Largest ΔE*ab (CIE76) at which a fill takes a palette colour's name.
DEFAULT_MAX_DISTANCE = 6.0

_WHITE = np.array([0.95047, 1.0, 1.08883])  # D65, Y = 1
_RGB_TO_XYZ = np.array([[0.4124564, 0.3575761, 0.1804375],
                        [0.2126729, 0.7151522, 0.0721750],
                        [0.0193339, 0.1191920, 0.9503041]])


def lab(hex_colour: str) -> np.ndarray:
    """CIELAB ``(L*, a*, b*)`` of an sRGB ``"#rrggbb"`` colour (D65 white).

    Parameters
    ----------
    hex_colour : str
        ``"#rrggbb"``.

    Returns
    -------
    ndarray of shape (3,)
        ``L*`` in 0..100, ``a*`` and ``b*`` roughly -128..128.

    Examples
    --------
    >>> [round(float(v), 3) + 0.0 for v in lab("#ffffff")]
    [100.0, 0.0, 0.0]
    """
    c = np.array(parse_hex(hex_colour), dtype=np.float64) / 255.0
    linear = np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)
    xyz = _RGB_TO_XYZ @ linear / _WHITE
    eps = (6.0 / 29.0) ** 3
    f = np.where(xyz > eps, np.cbrt(xyz), xyz / (3 * (6.0 / 29.0) ** 2) + 4.0 / 29.0)
    return np.array([116.0 * f[1] - 16.0, 500.0 * (f[0] - f[1]), 200.0 * (f[1] - f[2])])


def delta_e(a: str, b: str) -> float:
    """ΔE*ab (CIE76) between two ``"#rrggbb"`` colours.

    Examples
    --------
    >>> delta_e("#d23a22", "#d23a22")
    0.0
    """
    return float(np.linalg.norm(lab(a) - lab(b)))


@dataclasses.dataclass(frozen=True)
class ColourMatch:
    """What one fill of the drawing became.

    Attributes
    ----------
    fill : str
        The drawing's ``"#rrggbb"``.
    name : str
        The palette name it takes (a bank colour, or a new ``custom_rrggbb``).
    distance : float
        ΔE*ab to that palette colour (0 for a custom one).
    custom : Colour or None
        The new palette entry, when no bank colour was close enough.
    """

    fill: str
    name: str
    distance: float
    custom: Colour | None = None


def match_colours(fills, palette: Mapping[str, Colour], *,
                  max_distance: float = DEFAULT_MAX_DISTANCE) -> dict[str, ColourMatch]:
    """The palette name of every fill, adding a custom colour where none is close.

    Parameters
    ----------
    fills : iterable of str
        ``"#rrggbb"`` colours (repeats are matched once).
    palette : mapping of str to Colour
        The named colours to match against.
    max_distance : float, default :data:`DEFAULT_MAX_DISTANCE`
        Largest ΔE*ab (CIE76) at which a palette colour is taken.

    Returns
    -------
    dict of str to ColourMatch
        By fill, lower case. An exact hex match is always taken (the first such name in
        palette order); otherwise the nearest colour within ``max_distance``.

    Examples
    --------
    >>> from lianpu.bank.palette import Colour
    >>> pal = {"mo_hei": Colour("mo_hei", "#171515", "墨黑", "ink black")}
    >>> m = match_colours(["#181616", "#3366ff"], pal)
    >>> m["#181616"].name, m["#3366ff"].name
    ('mo_hei', 'custom_3366ff')
    """
    names = list(palette)
    table = np.array([lab(palette[n].hex) for n in names]) if names else np.zeros((0, 3))
    out: dict[str, ColourMatch] = {}
    for fill in fills:
        fill = fill.lower()
        if fill in out:
            continue
        exact = next((n for n in names if palette[n].hex == fill), None)
        if exact is not None:
            out[fill] = ColourMatch(fill, exact, 0.0)
            continue
        d = np.linalg.norm(table - lab(fill), axis=1) if names else np.zeros(0)
        k = int(np.argmin(d)) if len(d) else -1
        if k >= 0 and d[k] <= max_distance:
            out[fill] = ColourMatch(fill, names[k], float(d[k]))
        else:
            name = f"custom_{fill[1:]}"
            out[fill] = ColourMatch(fill, name, 0.0,
                                    Colour(name, fill, "自定义色", f"custom colour {fill}"))
    return out
