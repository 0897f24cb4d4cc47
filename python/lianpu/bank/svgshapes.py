"""SVG geometry for :func:`lianpu.read_svg`: lengths, transforms, viewports and basic shapes.

Affine maps are ``(3, 3)`` float64 matrices acting on column vectors ``(x, y, 1)``, as the
SVG ``matrix(a b c d e f)`` is written. Shapes become sub-paths of cubic segments
``(S, 4, 2)`` in the element's user units, each with a flag saying whether it is closed
(a stroke joins its ends) or open (a stroke caps them): lines exactly, the rounded corners
of ``rect``, ``circle`` and ``ellipse`` as arcs within a tolerance (SVG 2, section 10).
"""

from __future__ import annotations

import math
import re

import numpy as np

from lianpu.bank.svgpath import arc_to_cubics
from lianpu.errors import InputError, SvgError

__all__ = ["LENGTH_UNITS", "apply", "parse_length", "parse_numbers", "parse_transform",
           "shape_geometry", "viewbox_transform"]

#: CSS pixels per unit (96 per inch, CSS Values 3); ``em`` and ``ex`` at the initial font size.
LENGTH_UNITS = {"": 1.0, "px": 1.0, "in": 96.0, "cm": 96.0 / 2.54, "mm": 96.0 / 25.4,
                "q": 96.0 / 101.6, "pt": 96.0 / 72.0, "pc": 16.0, "em": 16.0, "ex": 8.0}

_NUMBER = r"[+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?"
_LENGTH = re.compile(rf"\s*({_NUMBER})\s*([a-zA-Z]*|%)\s*")
_NUMBERS = re.compile(_NUMBER)
_SEPARATORS = re.compile(r"[\s,]*")
_TRANSFORM = re.compile(r"\s*([a-zA-Z]+)\s*\(([^()]*)\)\s*,?")
_ARITIES = {"matrix": (6,), "translate": (1, 2), "scale": (1, 2), "rotate": (1, 3),
            "skewx": (1,), "skewy": (1,)}


def parse_length(text: str, where: str, reference: float = 0.0) -> float:
    """A length or coordinate in user units (px).

    Parameters
    ----------
    text : str
        A number with an optional unit (``px``, ``mm``, ``cm``, ``in``, ``pt``, ``pc``,
        ``q``, ``em``, ``ex``) or a percentage.
    where : str
        The file, element and attribute, for the error message.
    reference : float, default 0
        What 100 % is, user units.

    Returns
    -------
    float

    Raises
    ------
    SvgError
        Not a finite length.
    """
    m = _LENGTH.fullmatch(text)
    unit = m.group(2).lower() if m else None
    if m is None or (unit != "%" and unit not in LENGTH_UNITS):
        raise SvgError(f"{where}: expected a length (a number with an optional unit px, mm, "
                       f"cm, in, pt, pc, em, ex or %), got {text.strip()[:80]!r}")
    value = float(m.group(1))
    value = value * reference / 100.0 if unit == "%" else value * LENGTH_UNITS[unit]
    if not math.isfinite(value):
        raise SvgError(f"{where}: expected a finite length, got {text.strip()[:80]!r}")
    return value


def parse_numbers(text: str, where: str) -> list[float]:
    """The numbers of a list separated by white space and/or commas (``points``, ``viewBox``).

    Raises
    ------
    SvgError
        Something else than numbers and separators, or a number that overflows.
    """
    pos, out = 0, []
    text = text.strip()
    while pos < len(text):
        m = _NUMBERS.match(text, pos)
        if m is None:
            raise SvgError(f"{where}: expected numbers separated by spaces or commas, got "
                           f"{text[pos:pos + 20]!r} at character {pos}")
        value = float(m.group())
        if not math.isfinite(value):
            raise SvgError(f"{where}: expected finite numbers, got {m.group()!r}")
        out.append(value)
        pos = _SEPARATORS.match(text, m.end()).end()  # type: ignore[union-attr]
    return out


def parse_transform(text: str, where: str) -> np.ndarray:
    """The matrix of an SVG ``transform`` list.

    Parameters
    ----------
    text : str
        ``matrix(a b c d e f)``, ``translate(x [y])``, ``scale(x [y])``,
        ``rotate(angle [cx cy])`` (degrees, about ``(cx, cy)``), ``skewX(angle)``,
        ``skewY(angle)``, any number of them separated by white space or commas; applied
        right to left, as composed left to right.
    where : str
        The file, element and attribute, for the error message.

    Returns
    -------
    ndarray of shape (3, 3)
        The affine map from the element's user units to its parent's.

    Raises
    ------
    SvgError
        An unknown function, a wrong number of arguments, or malformed numbers.

    Examples
    --------
    >>> parse_transform("translate(10) scale(2)", "t")[:2]
    array([[ 2.,  0., 10.],
           [ 0.,  2.,  0.]])
    """
    out = np.eye(3)
    pos = 0
    text = text.strip()
    while pos < len(text):
        m = _TRANSFORM.match(text, pos)
        name = m.group(1).lower() if m else None
        if m is None or name not in _ARITIES:
            raise SvgError(f"{where}: expected a transform list (matrix, translate, scale, "
                           f"rotate, skewX, skewY), got {text[pos:pos + 30]!r} at character "
                           f"{pos}")
        args = parse_numbers(m.group(2), f"{where}: {m.group(1)}")
        if len(args) not in _ARITIES[name]:
            counts = " or ".join(map(str, _ARITIES[name]))
            raise SvgError(f"{where}: {m.group(1)}: expected {counts} numbers, got "
                           f"{len(args)}")
        out = out @ _transform(name, args)
        pos = m.end()
    return out


def _transform(name: str, a: list[float]) -> np.ndarray:
    m = np.eye(3)
    if name == "matrix":
        m[0], m[1] = (a[0], a[2], a[4]), (a[1], a[3], a[5])
    elif name == "translate":
        m[0, 2], m[1, 2] = a[0], a[1] if len(a) > 1 else 0.0
    elif name == "scale":
        m[0, 0], m[1, 1] = a[0], a[1] if len(a) > 1 else a[0]
    elif name == "rotate":
        t = math.radians(a[0])
        c, s = math.cos(t), math.sin(t)
        cx, cy = (a[1], a[2]) if len(a) == 3 else (0.0, 0.0)
        # translate(cx, cy) rotate(t) translate(-cx, -cy)
        m[0] = (c, -s, cx - c * cx + s * cy)
        m[1] = (s, c, cy - s * cx - c * cy)
    elif name == "skewx":
        m[0, 1] = math.tan(math.radians(a[0]))
    else:  # skewy
        m[1, 0] = math.tan(math.radians(a[0]))
    return m


def apply(matrix: np.ndarray, points: np.ndarray) -> np.ndarray:
    """``points`` (any shape ending in 2) mapped by the affine ``matrix`` (3, 3)."""
    return points @ matrix[:2, :2].T + matrix[:2, 2]


def viewbox_transform(viewbox: tuple[float, float, float, float],
                      viewport: tuple[float, float, float, float],
                      aspect: str | None, where: str) -> np.ndarray:
    """The map of a ``viewBox`` onto a viewport under ``preserveAspectRatio``.

    Parameters
    ----------
    viewbox : tuple of 4 floats
        ``(x, y, width, height)`` in the inner user units.
    viewport : tuple of 4 floats
        ``(x, y, width, height)`` in the outer user units.
    aspect : str or None
        ``preserveAspectRatio``: ``none`` or ``x(Min|Mid|Max)Y(Min|Mid|Max)`` with an optional
        ``meet`` (default) or ``slice``; None for ``xMidYMid meet``.
    where : str
        The file and element, for the error message.

    Returns
    -------
    ndarray of shape (3, 3)
    """
    vx, vy, vw, vh = viewbox
    x, y, w, h = viewport
    words = (aspect or "xMidYMid meet").split()
    align = words[0] if words else "xMidYMid"
    mode = words[1] if len(words) > 1 else "meet"
    ok = re.fullmatch(r"none|x(Min|Mid|Max)Y(Min|Mid|Max)", align) and mode in ("meet", "slice")
    if not ok or len(words) > 2:
        raise SvgError(f"{where}: preserveAspectRatio: expected 'none' or "
                       f"x(Min|Mid|Max)Y(Min|Mid|Max) [meet|slice], got {aspect!r}")
    sx, sy = w / vw, h / vh
    tx = ty = 0.0
    if align != "none":
        sx = sy = min(sx, sy) if mode == "meet" else max(sx, sy)
        share = {"Min": 0.0, "Mid": 0.5, "Max": 1.0}
        tx = (w - vw * sx) * share[align[1:4]]
        ty = (h - vh * sy) * share[align[5:8]]
    return np.array([[sx, 0.0, x + tx - vx * sx], [0.0, sy, y + ty - vy * sy], [0, 0, 1.0]])


def _line(p, q) -> np.ndarray:
    p, q = np.asarray(p, float), np.asarray(q, float)
    d = q - p
    return np.array([p, p + d / 3.0, q - d / 3.0, q])


def _ellipse(cx: float, cy: float, rx: float, ry: float, tol: float) -> np.ndarray:
    # From (cx + rx, cy), in the positive angle direction (clockwise on screen), as SVG 2's
    # equivalent path: two half arcs.
    right, left = (cx + rx, cy), (cx - rx, cy)
    return np.concatenate([arc_to_cubics(right, rx, ry, 0, False, True, left, tol),
                           arc_to_cubics(left, rx, ry, 0, False, True, right, tol)])


def _rect(x: float, y: float, w: float, h: float, rx: float, ry: float, tol: float
          ) -> np.ndarray:
    if rx <= 0 or ry <= 0:
        corners = [(x, y), (x + w, y), (x + w, y + h), (x, y + h), (x, y)]
        return np.array([_line(p, q) for p, q in zip(corners[:-1], corners[1:], strict=True)])
    segments = []
    points = [((x + rx, y), (x + w - rx, y)), ((x + w, y + ry), (x + w, y + h - ry)),
              ((x + w - rx, y + h), (x + rx, y + h)), ((x, y + h - ry), (x, y + ry))]
    for k, (a, b) in enumerate(points):
        if a != b:
            segments.append(_line(a, b)[None])
        corner = points[(k + 1) % 4][0]
        segments.append(arc_to_cubics(b, rx, ry, 0, False, True, corner, tol))
    out = np.concatenate(segments)
    out[-1, 3] = out[0, 0]
    return out


def shape_geometry(tag: str, get, length, tol: float, where: str
                   ) -> list[tuple[np.ndarray, bool]]:
    """The sub-paths of a basic shape, in its user units.

    Parameters
    ----------
    tag : str
        ``rect``, ``circle``, ``ellipse``, ``line``, ``polyline`` or ``polygon``.
    get : callable
        ``get(attribute)``: the attribute's text or None.
    length : callable
        ``length(attribute, axis)``: the attribute as a length in user units, 0 when absent;
        ``axis`` is ``"x"``, ``"y"`` or ``"xy"`` (what a percentage refers to).
    tol : float
        Largest distance of the arcs from the exact ellipse, user units.
    where : str
        The file and element, for error messages.

    Returns
    -------
    list of (ndarray of shape (S, 4, 2), bool)
        Sub-paths and whether each is closed; empty when the shape draws nothing (a zero
        width, height or radius, as SVG 2 says).
    """
    try:
        return _geometry(tag, get, length, tol, where)
    except InputError as e:  # an arc the tolerance cannot approximate, or overflow
        raise SvgError(f"{where}: {e}") from None


def _geometry(tag: str, get, length, tol: float, where: str
              ) -> list[tuple[np.ndarray, bool]]:
    if tag == "rect":
        x, y, w, h = length("x", "x"), length("y", "y"), length("width", "x"), length(
            "height", "y")
        rx = length("rx", "x") if get("rx") not in (None, "auto") else None
        ry = length("ry", "y") if get("ry") not in (None, "auto") else None
        rx, ry = (rx if rx is not None else ry or 0.0), (ry if ry is not None else rx or 0.0)
        if w <= 0 or h <= 0:
            return []
        rx, ry = min(abs(rx), w / 2.0), min(abs(ry), h / 2.0)
        return [(_rect(x, y, w, h, rx, ry, tol), True)]
    if tag in ("circle", "ellipse"):
        cx, cy = length("cx", "x"), length("cy", "y")
        if tag == "circle":
            rx = ry = length("r", "xy")
        else:
            rx = length("rx", "x") if get("rx") not in (None, "auto") else None
            ry = length("ry", "y") if get("ry") not in (None, "auto") else None
            rx, ry = (rx if rx is not None else ry or 0.0), (ry if ry is not None else rx or 0.0)
        if rx <= 0 or ry <= 0:
            return []
        return [(_ellipse(cx, cy, rx, ry, tol), True)]
    if tag == "line":
        p = (length("x1", "x"), length("y1", "y"))
        q = (length("x2", "x"), length("y2", "y"))
        return [(_line(p, q)[None], False)] if p != q else []
    # polyline, polygon
    values = parse_numbers(get("points") or "", f"{where}: points")
    if len(values) % 2:
        raise SvgError(f"{where}: points: expected pairs of coordinates, got {len(values)} "
                       "numbers")
    points = np.array(values, float).reshape(-1, 2)
    if tag == "polygon" and len(points) > 1:
        points = np.concatenate([points, points[:1]])
    segments = [_line(p, q) for p, q in zip(points[:-1], points[1:], strict=True)
                if (p != q).any()]
    if not segments:
        return []
    return [(np.array(segments), tag == "polygon")]
