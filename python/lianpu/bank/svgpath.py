"""SVG path data to cubic Bézier sub-paths, and back.

:func:`parse_path` reads the ``d`` attribute of an SVG ``<path>`` (SVG 2 path grammar, every
command ``M L H V C S Q T A Z`` in absolute and relative form, implicit repetition, compact
number and flag syntax) into a list of sub-paths, each a ``(S, 4, 2)`` float64 array of cubic
segments in the canvas' user units. Lines and quadratics become cubics exactly; elliptical
arcs are split into cubics whose distance from the true ellipse is at most ``arc_tol``.
:func:`path_data` writes sub-paths back as absolute ``M C Z`` data that parses to the same
floats, bit for bit.

A closed sub-path (``Z``) ends exactly at its first point, which is what
:func:`lianpu.flatten_cubics` takes as closed.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterable

import numpy as np

from lianpu.errors import InputError, SvgError

__all__ = ["arc_error_bound", "arc_to_cubics", "line_cubics", "number", "number_texts",
           "parse_path", "path_data", "polyline_data"]

_ARITY = {"M": 2, "L": 2, "H": 1, "V": 1, "C": 6, "S": 4, "Q": 4, "T": 2, "A": 7, "Z": 0}
_COMMANDS = frozenset(_ARITY) | frozenset(c.lower() for c in _ARITY)
_NUMBER = re.compile(r"[+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?")
_WSP = " \t\n\r\f"
_NUMBER_START = frozenset("0123456789+-.")
_MAX_ARC_PIECES = 100_000


def arc_error_bound(angle: float) -> float:
    """Largest radial error of the standard cubic approximation of a unit circular arc.

    The arc of ``angle`` radians is approximated by the cubic whose inner control points lie
    on the end tangents at distance ``k = 4/3 tan(angle/4)`` (exact end points and
    tangents). Its radial deviation from the unit circle is at most
    ``2 sin^6(angle/4) / (27 cos^2(angle/4))`` (Goldapp 1991), e.g. 2.7e-4 for a quarter
    circle. For an ellipse, multiply by the larger radius.

    Parameters
    ----------
    angle : float
        Arc angle, radians, ``0 <= |angle| <= pi``.

    Returns
    -------
    float
        The error bound, in units of the radius.

    Examples
    --------
    >>> round(arc_error_bound(math.pi / 2), 7)
    0.0002726
    """
    q = abs(angle) / 4.0
    return 2.0 * math.sin(q) ** 6 / (27.0 * math.cos(q) ** 2)


def arc_to_cubics(
    p0, rx: float, ry: float, rotation: float, large_arc: bool, sweep: bool, p1,
    tol: float = 1e-3,
) -> np.ndarray:
    """Cubic segments of an SVG elliptical arc (the ``A`` command).

    Follows the SVG implementation notes: zero radii make a straight line, equal end points
    make nothing, radii too small to reach the end point are scaled up uniformly (F.6.6),
    and the centre parameterisation is F.6.5. The arc is cut into ``n`` equal angular
    pieces, at most 90 degrees each, with ``n`` the smallest count for which
    ``max(rx, ry) * arc_error_bound(dtheta / n) <= tol``.

    Parameters
    ----------
    p0, p1 : array-like of 2 floats
        Start and end point, canvas units.
    rx, ry : float
        Radii, canvas units (signs ignored).
    rotation : float
        Rotation of the ellipse's x axis, degrees.
    large_arc, sweep : bool
        The SVG flags: the arc spans more than 180 degrees; the arc runs in the positive
        angle direction (clockwise on screen, y down).
    tol : float, default 1e-3
        Largest allowed distance from the exact ellipse, canvas units.

    Returns
    -------
    ndarray of shape (S, 4, 2)
        The segments; ``S = 0`` when the end points coincide. The first control point is
        exactly ``p0`` and the last exactly ``p1``.

    Raises
    ------
    InputError
        ``tol`` is not a finite number > 0, the arc needs more than 100 000 pieces for it,
        or the radii and end points overflow double precision.

    Examples
    --------
    >>> arc_to_cubics((0, 0), 1, 1, 0, False, True, (2, 0)).shape   # a half circle
    (2, 4, 2)
    """
    if not (math.isfinite(tol) and tol > 0):
        raise InputError(f"tol: expected a finite number > 0, got {tol!r}")
    x0, y0 = float(p0[0]), float(p0[1])
    x1, y1 = float(p1[0]), float(p1[1])
    if x0 == x1 and y0 == y1:
        return np.empty((0, 4, 2))
    rx_given, ry_given = rx, ry
    rx, ry = abs(float(rx)), abs(float(ry))
    if rx == 0.0 or ry == 0.0:
        return _line(np.array([x0, y0]), np.array([x1, y1]))[None]
    phi = math.radians(float(rotation) % 360.0)
    cos_p, sin_p = math.cos(phi), math.sin(phi)
    # F.6.5 step 1: the start point in the ellipse's own axes, centred on the chord.
    dx2, dy2 = (x0 - x1) / 2.0, (y0 - y1) / 2.0
    xp = cos_p * dx2 + sin_p * dy2
    yp = -sin_p * dx2 + cos_p * dy2
    # F.6.6: scale the radii up when they cannot span the chord.
    try:
        lam = (xp / rx) ** 2 + (yp / ry) ** 2
    except OverflowError:  # a float power raises where a product would become inf
        lam = math.inf  # refused below, as every other overflow
    if lam > 1.0:
        s = math.sqrt(lam)
        rx, ry = rx * s, ry * s
    # Step 2: the centre in those axes.
    num = rx * rx * ry * ry - rx * rx * yp * yp - ry * ry * xp * xp
    den = rx * rx * yp * yp + ry * ry * xp * xp
    coef = math.sqrt(max(num, 0.0) / den) if den > 0 else 0.0
    if large_arc == sweep:
        coef = -coef
    cxp, cyp = coef * rx * yp / ry, -coef * ry * xp / rx
    # Step 3: the centre on the canvas.
    cx = cos_p * cxp - sin_p * cyp + (x0 + x1) / 2.0
    cy = sin_p * cxp + cos_p * cyp + (y0 + y1) / 2.0
    # Step 4: start angle and sweep.
    ux, uy = (xp - cxp) / rx, (yp - cyp) / ry
    vx, vy = (-xp - cxp) / rx, (-yp - cyp) / ry
    theta = math.atan2(uy, ux)
    dtheta = math.atan2(ux * vy - uy * vx, ux * vx + uy * vy)
    if not sweep and dtheta > 0:
        dtheta -= 2.0 * math.pi
    elif sweep and dtheta < 0:
        dtheta += 2.0 * math.pi
    radius = max(rx, ry)
    if not all(math.isfinite(v) for v in (radius, cx, cy, theta, dtheta)):
        raise InputError(f"arc: radii ({float(rx_given)!r}, {float(ry_given)!r}) and end "
                         f"points ({x0!r}, {y0!r}), ({x1!r}, {y1!r}) overflow double precision")
    n = max(1, math.ceil(abs(dtheta) / (math.pi / 2.0) - 1e-12))
    # The bound is at least q^6 (q = |dtheta| / 4n, at most 1.0035 q^6 for pieces of 90
    # degrees or less), so the smallest n lies just above this lower bound: start there
    # rather than step up from 4, which takes a long loop for huge radii.
    q_max = (13.5 * tol / radius) ** (1.0 / 6.0)
    if q_max > 0.0:
        n = max(n, math.floor(abs(dtheta) / (4.0 * q_max)) - 1)
    while n <= _MAX_ARC_PIECES and radius * arc_error_bound(dtheta / n) > tol:
        n += 1
    if n > _MAX_ARC_PIECES:
        raise InputError(f"tol: {tol!r} is too small for an arc of radius {radius!r} (it "
                         f"needs more than {_MAX_ARC_PIECES} pieces)")
    angles = theta + dtheta * np.arange(n + 1) / n
    k = 4.0 / 3.0 * math.tan(dtheta / n / 4.0)
    cos_a, sin_a = np.cos(angles), np.sin(angles)
    unit = np.empty((n, 4, 2))
    unit[:, 0] = np.stack([cos_a[:-1], sin_a[:-1]], axis=1)
    unit[:, 3] = np.stack([cos_a[1:], sin_a[1:]], axis=1)
    unit[:, 1] = unit[:, 0] + k * np.stack([-sin_a[:-1], cos_a[:-1]], axis=1)
    unit[:, 2] = unit[:, 3] - k * np.stack([-sin_a[1:], cos_a[1:]], axis=1)
    linear = np.array([[rx * cos_p, -ry * sin_p], [rx * sin_p, ry * cos_p]])
    out = unit @ linear.T + (cx, cy)
    out[0, 0] = (x0, y0)
    out[-1, 3] = (x1, y1)
    out[1:, 0] = out[:-1, 3]
    return out


def _line(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    d = q - p
    return np.array([p, p + d / 3.0, q - d / 3.0, q])


def line_cubics(points) -> np.ndarray:
    """A closed polyline as straight cubic segments ``(P, 4, 2)``.

    Parameters
    ----------
    points : array-like of shape (P, 2)
        Vertices; the closing edge back to the first is implicit.

    Returns
    -------
    ndarray of shape (P, 4, 2)
        Segment ``k`` runs from vertex ``k`` to vertex ``k + 1`` (the last back to vertex 0,
        bit for bit), its handles at a third of the chord from each end: exactly what
        :func:`parse_path` makes of an ``L`` command, so :func:`path_data` writes these
        segments as ``L`` and reads them back bit for bit.
    """
    p = np.asarray(points, dtype=np.float64)
    q = np.roll(p, -1, axis=0)
    d = q - p
    return np.stack([p, p + d / 3.0, q - d / 3.0, q], axis=1)


def _quad(p: np.ndarray, c: np.ndarray, q: np.ndarray) -> np.ndarray:
    return np.array([p, p + 2.0 / 3.0 * (c - p), q + 2.0 / 3.0 * (c - q), q])


class _Scanner:
    """A cursor over path data, raising :class:`SvgError` that names the position."""

    def __init__(self, data: str, where: str):
        self.data = data
        self.pos = 0
        self.where = where

    def fail(self, expected: str, pos: int | None = None) -> SvgError:
        pos = self.pos if pos is None else pos
        rest = self.data[pos : pos + 12]
        got = f"{rest!r}" + ("..." if len(self.data) > pos + 12 else "") if rest else "the end"
        return SvgError(f"{self.where}character {pos}: expected {expected}, got {got}")

    def skip_wsp(self) -> None:
        data, n = self.data, len(self.data)
        while self.pos < n and data[self.pos] in _WSP:
            self.pos += 1

    def skip_comma_wsp(self) -> bool:
        """Skip ``wsp* ,? wsp*``; True when a comma was skipped."""
        self.skip_wsp()
        if self.pos < len(self.data) and self.data[self.pos] == ",":
            self.pos += 1
            self.skip_wsp()
            return True
        return False

    def at_number(self) -> bool:
        return self.pos < len(self.data) and self.data[self.pos] in _NUMBER_START

    def number(self, expected: str) -> float:
        m = _NUMBER.match(self.data, self.pos)
        if m is None:
            raise self.fail(expected)
        self.pos = m.end()
        value = float(m.group())
        if not math.isfinite(value):
            raise self.fail(f"{expected} (a finite number)", m.start())
        return value

    def flag(self, expected: str) -> bool:
        if self.pos < len(self.data) and self.data[self.pos] in "01":
            self.pos += 1
            return self.data[self.pos - 1] == "1"
        raise self.fail(f"{expected} (0 or 1)")


_ARG_NAMES = {
    "M": ("x", "y"),
    "L": ("x", "y"),
    "H": ("x",),
    "V": ("y",),
    "C": ("x1", "y1", "x2", "y2", "x", "y"),
    "S": ("x2", "y2", "x", "y"),
    "Q": ("x1", "y1", "x", "y"),
    "T": ("x", "y"),
    "A": ("rx", "ry", "x-axis-rotation", "large-arc-flag", "sweep-flag", "x", "y"),
}


def _arguments(sc: _Scanner, cmd: str) -> list[float]:
    upper = cmd.upper()
    args: list[float] = []
    for k, name in enumerate(_ARG_NAMES[upper]):
        if k > 0:
            sc.skip_comma_wsp()
        what = f"{name} of {cmd}"
        if upper == "A" and k in (3, 4):
            args.append(float(sc.flag(what)))
        else:
            args.append(sc.number(f"a number ({what})"))
    return args


# Overflow to inf (and inf - inf) is expected from hostile data; add() reports it as an
# SvgError instead of numpy printing a warning.
@np.errstate(over="ignore", invalid="ignore")
def parse_path(
    d: str, *, arc_tol: float = 1e-3, require_closed: bool = True, where: str = "",
    max_segments: int | None = 100_000, closed: list[bool] | None = None,
) -> list[np.ndarray]:
    """Parse SVG path data into sub-paths of cubic Bézier segments.

    Parameters
    ----------
    d : str
        Path data, as in the ``d`` attribute (SVG 2 grammar).
    arc_tol : float, default 1e-3
        Largest distance between an arc's cubics and the exact ellipse, canvas units.
    require_closed : bool, default True
        Every sub-path must end with ``Z``/``z``; an open one raises :class:`SvgError`.
        With False, open sub-paths are returned as they are.
    where : str, default ""
        Prefix for error messages (e.g. the file and element).
    max_segments : int or None, default 100_000
        Refuse data that makes more cubic segments than this (an arc of huge radius makes
        thousands from a few bytes); None for no limit.
    closed : list of bool, optional
        When given, one flag per returned sub-path is appended to it: True when the sub-path
        ended with ``Z`` (a stroke joins its ends), False when it was left open (a stroke
        caps them).

    Returns
    -------
    list of ndarray of shape (S, 4, 2)
        One float64 array per sub-path, in order. A closed sub-path's last point is exactly
        its first: ``Z`` adds a straight segment back unless the current point is already
        there (within 1e-9 of the coordinates' magnitude, when it is snapped). Sub-paths that
        draw nothing (a lone moveto, zero-length segments only) are dropped, and so are
        segments whose four points coincide.

    Raises
    ------
    SvgError
        Malformed data, coordinates that overflow double precision, an arc that ``arc_tol``
        cannot approximate, or more than ``max_segments`` segments: the message gives the
        character position, what was expected there and what came.

    Examples
    --------
    >>> [s.shape for s in parse_path("M0 0 H10 V10 Z m20 0 q5-5 10 0z")]
    [(3, 4, 2), (2, 4, 2)]
    >>> parse_path("M0 0 L10 0 L10 10")
    Traceback (most recent call last):
    ...
    lianpu.errors.SvgError: character 17: expected Z or z to close the sub-path started at character 0, got the end
    """  # noqa: E501
    if not isinstance(d, str):
        raise SvgError(f"{where}path data: expected a string, got {type(d).__name__}")
    where = f"{where}: " if where else ""
    sc = _Scanner(d, where)
    subpaths: list[np.ndarray] = []
    segments: list[np.ndarray] = []
    start = cur = np.zeros(2)
    started_at = -1  # position of the moveto of the current sub-path; -1: none yet
    is_closed = True
    prev = ""  # previous command letter (after implicit repetition)
    last_ctrl = None  # reflection source for S/T

    count = 0  # segments so far, for max_segments

    def finish(at: int) -> None:
        nonlocal segments
        if segments and not is_closed and require_closed:
            raise sc.fail(f"Z or z to close the sub-path started at character {started_at}", at)
        if segments:
            subpaths.append(np.array(segments))
            if closed is not None:
                closed.append(is_closed)
        segments = []

    def add(seg: np.ndarray) -> None:
        nonlocal count
        # Relative moves can add up past the largest double; refuse rather than return inf
        # or NaN, which every later stage would take for geometry.
        if not np.isfinite(seg).all():
            raise sc.fail(f"coordinates that stay finite (the {cmd} here takes them past "
                          "1.8e308)", cmd_pos)
        if not (seg == seg[0]).all():
            count += 1
            if max_segments is not None and count > max_segments:
                raise sc.fail(f"at most {max_segments} cubic segments in all, got more at "
                              f"this {cmd}", cmd_pos)
            segments.append(seg)

    sc.skip_wsp()
    if sc.pos == len(d):
        return []
    while True:
        sc.skip_wsp()
        if sc.pos >= len(d):
            break
        ch = d[sc.pos]
        if ch in _COMMANDS:
            cmd, cmd_pos = ch, sc.pos
            sc.pos += 1
            sc.skip_wsp()
        elif prev and prev not in "Zz" and ch in _NUMBER_START:
            cmd, cmd_pos = {"M": "L", "m": "l"}.get(prev, prev), sc.pos
        elif not prev:
            raise sc.fail("a moveto (M or m) to start the path data")
        else:
            raise sc.fail("a command letter (M L H V C S Q T A Z, or lower case)")
        if not prev and cmd not in "Mm":
            raise sc.fail("a moveto (M or m) to start the path data", cmd_pos)
        upper = cmd.upper()
        relative = cmd.islower()
        if upper == "Z":
            if segments:
                gap = np.abs(cur - start).max()
                if gap > 0 and gap <= 1e-9 * max(1.0, float(np.abs(start).max())):
                    segments[-1] = segments[-1].copy()
                    segments[-1][3] = start
                elif gap > 0:
                    segments.append(_line(cur, start))
            is_closed = True
            cur = start
            prev, last_ctrl = cmd, None
            continue
        # After Z, any command other than a moveto starts a new sub-path at the same point.
        if upper != "M" and is_closed and prev in ("Z", "z"):
            finish(cmd_pos)
            start, started_at, is_closed = cur, cmd_pos, False
        first = True
        while first or sc.at_number():
            a = _arguments(sc, cmd)
            base = cur if relative else np.zeros(2)
            if upper == "M":
                finish(cmd_pos)
                cur = start = base + a[:2]
                started_at, is_closed = cmd_pos, False
                if first:
                    # Extra pairs after a moveto are linetos.
                    cmd, upper = ("l" if relative else "L"), "L"
            elif upper == "L":
                p = base + a[:2]
                add(_line(cur, p))
                cur = p
            elif upper == "H":
                p = np.array([(cur[0] if relative else 0.0) + a[0], cur[1]])
                add(_line(cur, p))
                cur = p
            elif upper == "V":
                p = np.array([cur[0], (cur[1] if relative else 0.0) + a[0]])
                add(_line(cur, p))
                cur = p
            elif upper == "C":
                c1, c2, p = base + a[0:2], base + a[2:4], base + a[4:6]
                add(np.array([cur, c1, c2, p]))
                last_ctrl, cur = ("C", c2), p
            elif upper == "S":
                c1 = 2 * cur - last_ctrl[1] if last_ctrl and last_ctrl[0] == "C" else cur
                c2, p = base + a[0:2], base + a[2:4]
                add(np.array([cur, c1, c2, p]))
                last_ctrl, cur = ("C", c2), p
            elif upper == "Q":
                c, p = base + a[0:2], base + a[2:4]
                add(_quad(cur, c, p))
                last_ctrl, cur = ("Q", c), p
            elif upper == "T":
                c = 2 * cur - last_ctrl[1] if last_ctrl and last_ctrl[0] == "Q" else cur
                p = base + a[0:2]
                add(_quad(cur, c, p))
                last_ctrl, cur = ("Q", c), p
            else:  # A
                p = base + a[5:7]
                try:
                    arc = arc_to_cubics(cur, a[0], a[1], a[2], bool(a[3]), bool(a[4]), p,
                                        arc_tol)
                except InputError as e:
                    raise sc.fail(f"an arc that can be approximated ({e})", cmd_pos) from None
                for seg in arc:
                    add(seg)
                cur = p
            if upper not in "CSQT":
                last_ctrl = None
            prev, first = cmd, False
            comma = sc.skip_comma_wsp()
            if comma and not sc.at_number():
                raise sc.fail(f"a number after ',' (another argument set of {cmd})")
    finish(len(d))
    return subpaths


def number(v: float, precision: int | None = None) -> str:
    """A coordinate as SVG text.

    Parameters
    ----------
    v : float
        The value.
    precision : int, optional
        Decimal places, trailing zeros dropped; by default the shortest text that reads back
        as the same float.

    Returns
    -------
    str
        ``"12.5"``, ``"3"``, ``"0"`` (never ``"-0"``).

    Examples
    --------
    >>> number(2.0), number(1 / 3, 2), number(-0.001, 2)
    ('2', '0.33', '0')
    """
    if precision is None:
        s = repr(float(v))
        s = s[:-2] if s.endswith(".0") else s
    else:
        s = f"{float(v):.{precision}f}"
        if "." in s:
            s = s.rstrip("0").rstrip(".")
    return "0" if s in ("-0", "") else s


# What number() strips, for many numbers at once: a ".0" that repr gives integral floats,
# zeros after the last significant decimal (then a bare "."), and the sign of a zero.
_POINT_ZERO = re.compile(r"\.0(?![0-9])")
_TRAILING_ZEROS = re.compile(r"(\.[0-9]*?)0+(?![0-9])")
_BARE_POINT = re.compile(r"\.(?![0-9])")
_NEGATIVE_ZERO = re.compile(r"(?<![0-9.e])-0(?![0-9.])")


def number_texts(values, precision: int | None = None) -> list[str]:
    """Many coordinates as SVG text: ``[number(v, precision) for v in values]``, faster.

    One ``repr`` or ``format`` per value and a few regular-expression passes over the joined
    text, instead of a Python call per value (deformed drawings have thousands of points).

    Parameters
    ----------
    values : array-like of float
        The values, flattened.
    precision : int, optional
        As :func:`number`.

    Returns
    -------
    list of str
        One text per value.

    Examples
    --------
    >>> number_texts([2.0, -0.0, 1 / 3, -0.001, 12.5], 2)
    ['2', '0', '0.33', '0', '12.5']
    >>> number_texts([2.0, -0.0, 0.1, 1e-05])
    ['2', '0', '0.1', '1e-05']
    """
    v = (np.asarray(values, dtype=float).ravel() + 0.0).tolist()  # + 0.0: -0.0 becomes 0.0
    if not v:
        return []
    if precision is None:
        text = _POINT_ZERO.sub("", " ".join(map(repr, v)))
    else:
        text = " ".join(map(f"{{:.{int(precision)}f}}".format, v))
        if precision > 0:
            text = _BARE_POINT.sub("", _TRAILING_ZEROS.sub(r"\1", text))
        text = _NEGATIVE_ZERO.sub("0", text)
    return text.split(" ")


def path_data(subpaths: Iterable, *, precision: int | None = None) -> str:
    """Absolute ``M C L Z`` path data for cubic sub-paths.

    A segment that is exactly what :func:`parse_path` makes of a line (handles at a third of
    the chord from each end, as :func:`line_cubics` builds them: deformed polylines) is
    written as ``L x y``, a third of the text of its ``C``.

    Parameters
    ----------
    subpaths : iterable of array-like of shape (S, 4, 2)
        Cubic segments per sub-path. A sub-path whose last point equals its first is written
        closed (``Z``), others open.
    precision : int, optional
        Decimal places. By default every float is written in its shortest form that reads
        back exactly, so ``parse_path(path_data(s))`` returns ``s`` bit for bit (except that
        ``-0.0`` reads back as ``0.0``).

    Returns
    -------
    str
        The path data.

    Examples
    --------
    >>> path_data([[[[0, 0], [1, 2], [3, 2], [4, 0]], [[4, 0], [3, -1], [1, -1], [0, 0]]]])
    'M0 0C1 2 3 2 4 0C3 -1 1 -1 0 0Z'
    >>> path_data([line_cubics([[0, 0], [3, 0], [0, 3]])])
    'M0 0L3 0L0 3L0 0Z'
    """
    def fmt(v: float) -> str:
        return number(v, precision)

    parts = []
    for sub in subpaths:
        sub = np.asarray(sub, dtype=float)
        if sub.size == 0:
            continue
        d = sub[:, 3] - sub[:, 0]
        straight = ((sub[:, 1] == sub[:, 0] + d / 3.0).all(axis=1)
                    & (sub[:, 2] == sub[:, 3] - d / 3.0).all(axis=1))
        out = [f"M{fmt(sub[0, 0, 0])} {fmt(sub[0, 0, 1])}"]
        for seg, line in zip(sub, straight, strict=True):
            if line:
                out.append(f"L{fmt(seg[3, 0])} {fmt(seg[3, 1])}")
            else:
                out.append("C" + " ".join(fmt(v) for v in seg[1:].ravel()))
        if (sub[-1, 3] == sub[0, 0]).all():
            out.append("Z")
        parts.append("".join(out))
    return "".join(parts)


def polyline_data(rings: Iterable, *, precision: int | None = None) -> str:
    """Absolute ``M L Z`` path data for closed polylines (deformed output).

    The same text as :func:`path_data` of the rings as :func:`line_cubics`: each ring ends
    with an ``L`` back to its first vertex, then ``Z``, so it reads back as those cubics.

    Parameters
    ----------
    rings : iterable of array-like of shape (P, 2)
        Vertices of closed rings, the closing edge implicit.
    precision : int, optional
        As :func:`path_data`.

    Returns
    -------
    str
        The path data.

    Examples
    --------
    >>> polyline_data([[[0, 0], [3, 0], [0, 3]]])
    'M0 0L3 0L0 3L0 0Z'
    """
    parts = []
    for ring in rings:
        ring = np.asarray(ring, dtype=float)
        if len(ring) == 0:
            continue
        t = number_texts(ring, precision)
        text = [x + " " + y for x, y in zip(t[0::2], t[1::2], strict=True)]
        parts.append("M" + text[0] + "".join("L" + p for p in text[1:]) + "L" + text[0] + "Z")
    return "".join(parts)
