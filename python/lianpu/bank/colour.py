"""Colours at the boundary: CSS names, ``#rgb``, ``#rrggbb``, ``#rrggbbaa`` and RGB(A) tuples.

Every colour a user passes (a render's ``background``, the command line's ``--background``) is
parsed here once, without matplotlib, into straight RGBA floats 0..1; the rest of lianpu
works with ``"#rrggbb"`` strings. The names are the 148 of CSS Color Module Level 4
(https://www.w3.org/TR/css-color-4/#named-colors), plus ``transparent``.
"""

from __future__ import annotations

import re

from lianpu._util.validate import is_number
from lianpu.errors import InputError

__all__ = ["CSS_COLOURS", "opaque_hex", "parse_colour"]

_HEX = re.compile(r"#(?:[0-9a-f]{3}|[0-9a-f]{4}|[0-9a-f]{6}|[0-9a-f]{8})")

CSS_COLOURS = {
    "aliceblue": "#f0f8ff", "antiquewhite": "#faebd7", "aqua": "#00ffff", "aquamarine": "#7fffd4",
    "azure": "#f0ffff", "beige": "#f5f5dc", "bisque": "#ffe4c4", "black": "#000000",
    "blanchedalmond": "#ffebcd", "blue": "#0000ff", "blueviolet": "#8a2be2", "brown": "#a52a2a",
    "burlywood": "#deb887", "cadetblue": "#5f9ea0", "chartreuse": "#7fff00",
    "chocolate": "#d2691e", "coral": "#ff7f50", "cornflowerblue": "#6495ed", "cornsilk": "#fff8dc",
    "crimson": "#dc143c", "cyan": "#00ffff", "darkblue": "#00008b", "darkcyan": "#008b8b",
    "darkgoldenrod": "#b8860b", "darkgray": "#a9a9a9", "darkgreen": "#006400",
    "darkgrey": "#a9a9a9", "darkkhaki": "#bdb76b", "darkmagenta": "#8b008b",
    "darkolivegreen": "#556b2f", "darkorange": "#ff8c00", "darkorchid": "#9932cc",
    "darkred": "#8b0000", "darksalmon": "#e9967a", "darkseagreen": "#8fbc8f",
    "darkslateblue": "#483d8b", "darkslategray": "#2f4f4f", "darkslategrey": "#2f4f4f",
    "darkturquoise": "#00ced1", "darkviolet": "#9400d3", "deeppink": "#ff1493",
    "deepskyblue": "#00bfff", "dimgray": "#696969", "dimgrey": "#696969", "dodgerblue": "#1e90ff",
    "firebrick": "#b22222", "floralwhite": "#fffaf0", "forestgreen": "#228b22",
    "fuchsia": "#ff00ff", "gainsboro": "#dcdcdc", "ghostwhite": "#f8f8ff", "gold": "#ffd700",
    "goldenrod": "#daa520", "gray": "#808080", "green": "#008000", "greenyellow": "#adff2f",
    "grey": "#808080", "honeydew": "#f0fff0", "hotpink": "#ff69b4", "indianred": "#cd5c5c",
    "indigo": "#4b0082", "ivory": "#fffff0", "khaki": "#f0e68c", "lavender": "#e6e6fa",
    "lavenderblush": "#fff0f5", "lawngreen": "#7cfc00", "lemonchiffon": "#fffacd",
    "lightblue": "#add8e6", "lightcoral": "#f08080", "lightcyan": "#e0ffff",
    "lightgoldenrodyellow": "#fafad2", "lightgray": "#d3d3d3", "lightgreen": "#90ee90",
    "lightgrey": "#d3d3d3", "lightpink": "#ffb6c1", "lightsalmon": "#ffa07a",
    "lightseagreen": "#20b2aa", "lightskyblue": "#87cefa", "lightslategray": "#778899",
    "lightslategrey": "#778899", "lightsteelblue": "#b0c4de", "lightyellow": "#ffffe0",
    "lime": "#00ff00", "limegreen": "#32cd32", "linen": "#faf0e6", "magenta": "#ff00ff",
    "maroon": "#800000", "mediumaquamarine": "#66cdaa", "mediumblue": "#0000cd",
    "mediumorchid": "#ba55d3", "mediumpurple": "#9370db", "mediumseagreen": "#3cb371",
    "mediumslateblue": "#7b68ee", "mediumspringgreen": "#00fa9a", "mediumturquoise": "#48d1cc",
    "mediumvioletred": "#c71585", "midnightblue": "#191970", "mintcream": "#f5fffa",
    "mistyrose": "#ffe4e1", "moccasin": "#ffe4b5", "navajowhite": "#ffdead", "navy": "#000080",
    "oldlace": "#fdf5e6", "olive": "#808000", "olivedrab": "#6b8e23", "orange": "#ffa500",
    "orangered": "#ff4500", "orchid": "#da70d6", "palegoldenrod": "#eee8aa",
    "palegreen": "#98fb98", "paleturquoise": "#afeeee", "palevioletred": "#db7093",
    "papayawhip": "#ffefd5", "peachpuff": "#ffdab9", "peru": "#cd853f", "pink": "#ffc0cb",
    "plum": "#dda0dd", "powderblue": "#b0e0e6", "purple": "#800080", "rebeccapurple": "#663399",
    "red": "#ff0000", "rosybrown": "#bc8f8f", "royalblue": "#4169e1", "saddlebrown": "#8b4513",
    "salmon": "#fa8072", "sandybrown": "#f4a460", "seagreen": "#2e8b57", "seashell": "#fff5ee",
    "sienna": "#a0522d", "silver": "#c0c0c0", "skyblue": "#87ceeb", "slateblue": "#6a5acd",
    "slategray": "#708090", "slategrey": "#708090", "snow": "#fffafa", "springgreen": "#00ff7f",
    "steelblue": "#4682b4", "tan": "#d2b48c", "teal": "#008080", "thistle": "#d8bfd8",
    "tomato": "#ff6347", "turquoise": "#40e0d0", "violet": "#ee82ee", "wheat": "#f5deb3",
    "white": "#ffffff", "whitesmoke": "#f5f5f5", "yellow": "#ffff00", "yellowgreen": "#9acd32",
}

_EXPECTED = ("a CSS colour name, '#rgb', '#rrggbb', '#rrggbbaa', or an RGB(A) tuple of "
             "0-1 floats or 0-255 integers")


def parse_colour(value, name: str = "colour") -> tuple[float, float, float, float]:
    """A colour in any accepted form as straight RGBA floats.

    Parameters
    ----------
    value : str or sequence of 3 or 4 numbers
        A CSS name (``"white"``, case-insensitive), ``"#rgb"``, ``"#rgba"``,
        ``"#rrggbb"``, ``"#rrggbbaa"``, or a tuple of 3 or 4 components: all floats in 0..1,
        or all integers in 0..255 (an integer tuple's alpha may be a 0..1 float).
    name : str, default "colour"
        The argument's name, for the error message.

    Returns
    -------
    tuple of 4 floats
        ``(r, g, b, a)``, each in 0..1.

    Raises
    ------
    InputError
        Anything else; the message names the argument.

    Examples
    --------
    >>> parse_colour("#f80")
    (1.0, 0.5333333333333333, 0.0, 1.0)
    >>> parse_colour((255, 0, 0, 0.5))
    (1.0, 0.0, 0.0, 0.5)
    """
    if isinstance(value, str):
        text = value.strip().lower()
        if text == "transparent":
            return (0.0, 0.0, 0.0, 0.0)
        text = CSS_COLOURS.get(text, text)
        if _HEX.fullmatch(text) is None:
            raise InputError(f"{name}: expected {_EXPECTED}, got {value[:80]!r}")
        digits = text[1:]
        if len(digits) <= 4:
            digits = "".join(d + d for d in digits)
        channels = [int(digits[k : k + 2], 16) / 255.0 for k in range(0, len(digits), 2)]
        return tuple(channels + [1.0] * (4 - len(channels)))  # type: ignore[return-value]
    try:
        parts = list(value)
    except TypeError:
        raise InputError(f"{name}: expected {_EXPECTED}, got {value!r}") from None
    if len(parts) not in (3, 4) or any(not is_number(p)
                                       for p in parts):
        raise InputError(f"{name}: expected {_EXPECTED}, got {value!r}"[:300])
    rgb = parts[:3]
    alpha = float(parts[3]) if len(parts) == 4 else 1.0
    if all(isinstance(p, int) for p in rgb):
        if len(parts) == 4 and isinstance(parts[3], int):
            alpha = parts[3] / 255.0
        channels = [p / 255.0 for p in rgb]
        ok = all(0 <= p <= 255 for p in rgb)
    else:
        channels = [float(p) for p in rgb]
        ok = all(0.0 <= p <= 1.0 for p in channels)
    if not ok or not 0.0 <= alpha <= 1.0:
        raise InputError(f"{name}: components out of range in {value!r}: expected 0-1 "
                         "floats or 0-255 integers (alpha 0-1 or 0-255)")
    return (channels[0], channels[1], channels[2], alpha)


def opaque_hex(value, name: str = "colour") -> str:
    """An opaque colour in any accepted form as ``"#rrggbb"``.

    Parameters
    ----------
    value : str or sequence of 3 or 4 numbers
        As for :func:`parse_colour`; its alpha must be 1.
    name : str, default "colour"
        The argument's name, for the error message.

    Returns
    -------
    str
        ``"#rrggbb"``, lower case.

    Raises
    ------
    InputError
        Not a colour, or not opaque.

    Examples
    --------
    >>> opaque_hex("White"), opaque_hex((0.5, 0.5, 0.5))
    ('#ffffff', '#808080')
    """
    r, g, b, a = parse_colour(value, name)
    if a != 1.0:
        raise InputError(f"{name}: expected an opaque colour, got {value!r} (alpha {a:g}); "
                         "leave it out for a transparent background")
    return "#" + "".join(f"{round(c * 255):02x}" for c in (r, g, b))
