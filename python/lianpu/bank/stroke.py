"""Strokes as filled outlines: what an SVG stroke paints, as rings to fill with ``nonzero``.

The stroke of a sub-path is the region swept by a segment of the stroke width held normal
to the path, plus the joins at its corners and the caps at its open ends (SVG 2, section
13.5). Each cubic is flattened to chords (Wang's bound: ``n`` chords of a cubic with second
differences ``M`` lie within ``0.75 M / n^2`` of it); each chord's sweep is a rectangle,
each corner's join a wedge on the outer side (miter within the miter limit, else bevel;
round; bevel) and each vertex inside a flattened curve a round wedge (the sweep of the normal
around it; a bevel where that differs by less than the tolerance).

Those pieces all have the same orientation, so the ring that goes round them all, one side
forward and the other back, the inner side of every turn through the path's own vertex,
has a winding number that is the sum of theirs: nonzero exactly on their union. Where the
two inner edges of a turn cross within both chords, the ring goes through that crossing
instead, which leaves out once the kite both rectangles cover (so the inner side is the
plain offset wherever the curve is not tighter than the stroke). Filled with
``nonzero`` it paints the stroke, loops and overlaps included, without any boolean operation.
A closed sub-path gives two rings (the two sides); an open one gives one, with its caps. The
outline lies within ``tol`` of the exact stroke.
"""

from __future__ import annotations

import math

import numpy as np

from lianpu.bank.svgpath import arc_error_bound
from lianpu.errors import InputError

__all__ = ["CAPS", "JOINS", "chord_count", "dash", "flatten_segment", "stroke_outline"]

#: ``stroke-linejoin`` values honoured.
JOINS = ("miter", "round", "bevel")
#: ``stroke-linecap`` values honoured.
CAPS = ("butt", "round", "square")
_MAX_CHORDS = 10_000
#: Most dashes one sub-path is cut into (a pattern of tiny lengths asks for millions).
MAX_DASHES = 100_000


def chord_count(segment: np.ndarray, tol: float) -> int:
    """Chords that flatten a cubic segment within ``tol`` (Wang's bound), at most 10 000.

    Parameters
    ----------
    segment : ndarray of shape (4, 2)
        Control points.
    tol : float
        Largest distance of the chords from the curve, in the points' units.

    Returns
    -------
    int
        ``ceil(sqrt(0.75 M / tol))`` for the largest second difference ``M`` of the control
        points (1 for a straight segment).
    """
    d2 = segment[2:] - 2.0 * segment[1:-1] + segment[:-2]
    m = float(np.hypot(d2[:, 0], d2[:, 1]).max())
    n = max(1, math.ceil(math.sqrt(0.75 * m / tol))) if m > 0 else 1
    return min(n, _MAX_CHORDS)


def flatten_segment(segment: np.ndarray, tol: float) -> np.ndarray:
    """A cubic segment as chords within ``tol`` of it (Wang's bound, uniform in ``t``).

    Parameters
    ----------
    segment : ndarray of shape (4, 2)
        Control points.
    tol : float
        Largest distance of the chords from the curve, in the points' units.

    Returns
    -------
    ndarray of shape (n + 1, 2)
        The points at ``t = k / n``; the first and last are the end points, bit for bit.
    """
    n = chord_count(segment, tol)
    t = np.linspace(0.0, 1.0, n + 1)[:, None]
    s = 1.0 - t
    p = segment
    out = s**3 * p[0] + 3 * s * s * t * p[1] + 3 * s * t * t * p[2] + t**3 * p[3]
    out[0], out[-1] = p[0], p[3]
    return out


def _portion(seg: np.ndarray, t0: float, t1: float) -> np.ndarray:
    """The part of a cubic segment between parameters ``t0 <= t1`` (de Casteljau)."""
    def split(p, t):  # the part before t
        a = p[:-1] + t * (p[1:] - p[:-1])
        b = a[:-1] + t * (a[1:] - a[:-1])
        c = b[:-1] + t * (b[1:] - b[:-1])
        return np.array([p[0], a[0], b[0], c[0]])

    head = split(seg, t1) if t1 < 1.0 else seg
    if t0 <= 0.0:
        return head
    # The part of head after t0 / t1: split the reversed curve.
    return split(head[::-1], 1.0 - t0 / t1)[::-1] if t1 > 0 else np.repeat(seg[:1], 4, 0)


def dash(subpath, pattern, offset: float = 0.0, tol: float = 0.01) -> list[np.ndarray]:
    """Cut a sub-path into the dashes of ``stroke-dasharray`` (SVG 2, 13.5.5).

    Parameters
    ----------
    subpath : array-like of shape (S, 4, 2)
        Cubic segments end to end, user units.
    pattern : sequence of float
        Dash and gap lengths, user units, >= 0 and not all 0; an odd count is repeated once
        (as SVG does).
    offset : float, default 0
        ``stroke-dashoffset``: how far into the pattern the path starts, user units.
    tol : float, default 0.01
        Arc lengths are measured along chords within ``tol`` of the curve.

    Returns
    -------
    list of ndarray of shape (K, 4, 2)
        The dashes, open sub-paths in order; a dash of zero length is one segment of four
        equal points (a round or square cap paints it as a dot).

    Raises
    ------
    InputError
        A bad pattern, or more than :data:`MAX_DASHES` dashes.
    """
    lengths = [float(v) for v in pattern]
    if not lengths or any(not math.isfinite(v) or v < 0 for v in lengths) or sum(
            lengths) <= 0:
        raise InputError(f"pattern: expected lengths >= 0, not all 0, got {pattern!r}")
    if len(lengths) % 2:
        lengths = lengths * 2
    sub = np.asarray(subpath, dtype=np.float64).reshape(-1, 4, 2)
    # Arc length at the chord ends of every segment, and the parameter there.
    where: list[tuple[np.ndarray, np.ndarray]] = []
    total = 0.0
    for seg in sub:
        pts = flatten_segment(seg, tol)
        run = total + np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(pts, axis=0).T))])
        where.append((run, np.linspace(0.0, 1.0, len(pts))))
        total = float(run[-1])
    period = sum(lengths)
    if total / period * len(lengths) > 2 * MAX_DASHES:
        raise InputError(f"pattern: {pattern!r} cuts a path of length {total:g} into more "
                         f"than {MAX_DASHES} dashes")

    def locate(s: float) -> tuple[int, float]:
        for k, (run, ts) in enumerate(where):
            if s <= run[-1] or k == len(where) - 1:
                return k, float(np.interp(s, run, ts)) if run[-1] > run[0] else 0.0
        raise AssertionError  # pragma: no cover

    out = []
    pos, k, on = -(float(offset) % period), 0, True
    while pos <= total:
        end = pos + lengths[k]
        a, b = max(pos, 0.0), min(end, total)
        if on and (a < b or (a == b and pos >= 0.0 and lengths[k] == 0.0)):
            (ka, ta), (kb, tb) = locate(a), locate(b)
            if ka == kb:
                pieces = [_portion(sub[ka], ta, tb)]
            else:
                pieces = [_portion(sub[ka], ta, 1.0), *sub[ka + 1:kb],
                          _portion(sub[kb], 0.0, tb)]
            out.append(np.array(pieces))
        pos, k, on = end, (k + 1) % len(lengths), not on
    return out


class _Chain:
    """Cubic segments end to end, starting at a point."""

    def __init__(self, start: np.ndarray):
        self.segments: list[np.ndarray] = []
        self.current = np.asarray(start, float)

    def line(self, p: np.ndarray) -> None:
        p = np.asarray(p, float)
        if (p != self.current).any():
            d = p - self.current
            self.segments.append(np.array([self.current, self.current + d / 3.0,
                                           p - d / 3.0, p]))
            self.current = p

    def arc(self, centre: np.ndarray, radius: float, angle: float, end: np.ndarray,
            tol: float) -> None:
        """Round about ``centre`` by ``angle`` radians (the sign: its direction) to ``end``."""
        if angle == 0.0:
            self.line(end)
            return
        n = max(1, math.ceil(abs(angle) / (math.pi / 2) - 1e-12))
        while n < 1000 and radius * arc_error_bound(angle / n) > tol:
            n += 1
        start = math.atan2(*(self.current - centre)[::-1])
        k = 4.0 / 3.0 * math.tan(angle / n / 4.0)
        for i in range(n):
            a0, a1 = start + angle * i / n, start + angle * (i + 1) / n
            u0, u1 = np.array([math.cos(a0), math.sin(a0)]), np.array([math.cos(a1),
                                                                         math.sin(a1)])
            p0 = self.current
            p3 = end if i == n - 1 else centre + radius * u1
            t0, t1 = np.array([-u0[1], u0[0]]), np.array([-u1[1], u1[0]])
            self.segments.append(np.array([p0, p0 + k * radius * t0, p3 - k * radius * t1,
                                           p3]))
            self.current = p3


def _join(chain: _Chain, v, n0, n1, side: float, h: float, kind: str, limit: float,
          tol: float, forward) -> None:
    """Go round vertex ``v`` on the outer side ``side`` (+1: along +n), from n0 to n1."""
    a, b = v + side * h * n0, v + side * h * n1
    chain.line(a)
    cos = float(np.clip(n0 @ n1, -1.0, 1.0))
    turn = math.acos(cos)  # the angle between the chords, 0..pi
    if kind == "round" or (kind == "smooth" and h * (1.0 - math.cos(turn / 2)) > tol):
        # The sweep from n0 to n1 the short way round; a reversal goes round the front.
        cross = float(n0[0] * n1[1] - n0[1] * n1[0])
        if cross == 0.0 and cos < 0.0:
            front = v + h * forward
            direction = math.copysign(1.0, (side * n0)[0] * forward[1]
                                      - (side * n0)[1] * forward[0])
            chain.arc(v, h, direction * math.pi / 2, front, tol)
            chain.arc(v, h, direction * math.pi / 2, b, tol)
            return
        chain.arc(v, h, math.copysign(turn, cross), b, tol)
        return
    if kind == "miter" and cos > -1.0:
        # The tip where the two offset edges meet: h / cos(turn / 2) from v.
        ratio = math.sqrt(2.0 / (1.0 + cos))
        if ratio <= limit:
            chain.line(v + side * h * (n0 + n1) / (1.0 + cos))
    chain.line(b)


def _cap(chain: _Chain, p, d, n, h: float, kind: str, tol: float) -> None:
    """From ``p + h n`` round the end of the path (it runs along ``d``) to ``p - h n``."""
    if kind == "square":
        chain.line(p + h * n + h * d)
        chain.line(p - h * n + h * d)
    elif kind == "round":
        sweep = math.copysign(math.pi / 2, n[0] * d[1] - n[1] * d[0])
        chain.arc(p, h, sweep, p + h * d, tol)
        chain.arc(p, h, sweep, p - h * n, tol)
    chain.line(p - h * n)


def _dot(p, h: float, kind: str, tol: float) -> list[np.ndarray]:
    """What a zero-length sub-path paints with caps: a disc or an axis-aligned square."""
    if kind == "butt":
        return []
    d, n = np.array([1.0, 0.0]), np.array([0.0, 1.0])
    chain = _Chain(p - h * n)
    _cap(chain, p, -d, -n, h, kind, tol)
    _cap(chain, p, d, n, h, kind, tol)
    return [np.array(chain.segments)]


def stroke_outline(subpath, closed: bool, width: float, *, join: str = "miter",
                   cap: str = "butt", miter_limit: float = 4.0, tol: float = 0.01,
                   max_segments: int | None = None) -> list[np.ndarray]:
    """The outline of the stroke of one sub-path, as closed cubic rings.

    Parameters
    ----------
    subpath : array-like of shape (S, 4, 2)
        Cubic segments end to end, in user units.
    closed : bool
        The sub-path is closed (``Z``): its ends are joined, not capped.
    width : float
        Stroke width, user units, > 0.
    join : {"miter", "round", "bevel"}, default "miter"
        ``stroke-linejoin`` at the corners between segments.
    cap : {"butt", "round", "square"}, default "butt"
        ``stroke-linecap`` at the ends of an open sub-path.
    miter_limit : float, default 4
        ``stroke-miterlimit``: the largest ratio of a miter's length (vertex to tip, twice)
        to the stroke width; longer miters are bevelled.
    tol : float, default 0.01
        Largest distance of the outline from the exact stroke, user units.
    max_segments : int, optional
        Refuse, before any work, a sub-path whose outline would take more cubic segments
        than this (two per chord at least): a few bytes of path data with huge coordinates
        and a small ``tol`` ask for millions.

    Returns
    -------
    list of ndarray of shape (K, 4, 2)
        Closed rings (each ends at its first point) to fill together with ``nonzero``: one
        for an open sub-path, two for a closed one, none for a zero-length butt-capped one.

    Raises
    ------
    InputError
        A width that is not > 0, an unknown join or cap, a miter limit below 1, or an
        outline over ``max_segments``.
    """
    if not (math.isfinite(width) and width > 0):
        raise InputError(f"width: expected a finite number > 0, got {width!r}")
    if join not in JOINS:
        raise InputError(f"join: expected one of {JOINS}, got {join!r}")
    if cap not in CAPS:
        raise InputError(f"cap: expected one of {CAPS}, got {cap!r}")
    if not (miter_limit >= 1.0):
        raise InputError(f"miter_limit: expected a number >= 1, got {miter_limit!r}")
    h = width / 2.0
    sub = np.asarray(subpath, dtype=np.float64).reshape(-1, 4, 2)
    if max_segments is not None:
        need = 2 * sum(chord_count(seg, tol) for seg in sub)
        if need > max_segments:
            raise InputError(f"stroke: the outline needs {need} cubic segments or more, "
                             f"expected at most {max_segments}")
    # The polyline, and which of its vertices are corners between segments.
    points: list[np.ndarray] = [sub[0, 0]] if len(sub) else []
    corner: list[bool] = [True] if len(sub) else []
    for seg in sub:
        chords = flatten_segment(seg, tol)[1:]
        for k, p in enumerate(chords):
            end = k == len(chords) - 1
            if (p == points[-1]).all():
                corner[-1] = corner[-1] or end
                continue
            points.append(p)
            corner.append(end)
    if not points:
        return []
    pts = np.array(points)
    is_corner = np.array(corner)
    if closed and len(pts) > 1 and (pts[-1] == pts[0]).all():
        pts, is_corner = pts[:-1], is_corner[:-1]
        is_corner[0] = True
    if len(pts) < 2:
        return _dot(pts[0], h, cap, tol)
    closed = closed and len(pts) > 2
    nxt = np.roll(pts, -1, axis=0) if closed else pts[1:]
    chords = nxt - pts[: len(nxt)]
    lengths = np.hypot(chords[:, 0], chords[:, 1])
    d = chords / lengths[:, None]
    n = np.stack([-d[:, 1], d[:, 0]], axis=1)
    count = len(d)

    def vertex(chain_l: _Chain, chain_r: _Chain, i: int, j: int) -> None:
        # Vertex between chord i and chord j: pts[j].
        v = pts[j]
        cross = float(d[i, 0] * d[j, 1] - d[i, 1] * d[j, 0])
        dot = float(d[i] @ d[j])
        kind = join if is_corner[j] else "smooth"
        if cross == 0.0 and dot > 0.0:
            return
        outer_left = cross < 0.0 or (cross == 0.0)
        outer, inner = (chain_l, chain_r) if outer_left else (chain_r, chain_l)
        side = 1.0 if outer_left else -1.0
        _join(outer, v, n[i], n[j], side, h, kind, miter_limit, tol, d[i])
        cos = float(np.clip(n[i] @ n[j], -1.0, 1.0))
        # Where the two inner edges cross, h tan(turn / 2) before the vertex on each: going
        # through that point instead of the vertex leaves out once the kite the two
        # rectangles share (winding 2 there, 1 after), when it lies within both chords'
        # halves (so that no two kites overlap).
        if cos > -1.0 and h * math.sqrt((1.0 - cos) / (1.0 + cos)) <= 0.5 * min(
                lengths[i], lengths[j]):
            inner.line(v - side * h * (n[i] + n[j]) / (1.0 + cos))
        else:
            inner.line(v - side * h * n[i])
            inner.line(v)
            inner.line(v - side * h * n[j])

    if closed:
        left, right = _Chain(pts[0] + h * n[0]), _Chain(pts[0] - h * n[0])
        for i in range(count):
            j = (i + 1) % count
            left.line(pts[j] + h * n[i])
            right.line(pts[j] - h * n[i])
            vertex(left, right, i, j)
        left.line(pts[0] + h * n[0])
        right.line(pts[0] - h * n[0])
        return [np.array(left.segments), _reverse(np.array(right.segments))]
    left, right = _Chain(pts[0] + h * n[0]), _Chain(pts[0] - h * n[0])
    for i in range(count):
        left.line(pts[i + 1] + h * n[i])
        right.line(pts[i + 1] - h * n[i])
        if i + 1 < count:
            vertex(left, right, i, i + 1)
    # Left side forward, the end cap, the right side back, the start cap.
    _cap(left, pts[-1], d[-1], n[-1], h, cap, tol)
    back = _reverse(np.array(right.segments))
    left.segments.extend(back)
    left.current = back[-1, 3] if len(back) else left.current
    _cap(left, pts[0], -d[0], -n[0], h, cap, tol)
    ring = np.array(left.segments)
    ring[-1, 3] = ring[0, 0]
    return [ring]


def _reverse(segments: np.ndarray) -> np.ndarray:
    return segments[::-1, ::-1].copy() if len(segments) else segments
