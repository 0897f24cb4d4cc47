"""Geometry helpers for authoring the pattern bank (not part of the package).

Every helper returns a closed outline as a list of cubic segments
``[(p0, c1, c2, p3), ...]``; ``to_d`` writes absolute ``M``/``C``/``Z`` path data.
Handles are placed at one third of the neighbouring chord along a Catmull-Rom
tangent, so control points stay close to their curve.
"""

from __future__ import annotations

import math

import numpy as np

KAPPA = 0.5522847498


def _unit(v):
    n = float(np.hypot(*v))
    return v / n if n > 1e-12 else v * 0.0


def smooth(points, corners=(), tension=1.0):
    """Closed smooth curve through ``points``; indices in ``corners`` are sharp."""
    p = np.asarray(points, float)
    n = len(p)
    corners = {c % n for c in corners}
    t_in, t_out = [], []
    for i in range(n):
        a, b, c = p[i - 1], p[i], p[(i + 1) % n]
        if i in corners:
            t_in.append(_unit(b - a))
            t_out.append(_unit(c - b))
        else:
            # tangent weighted by chord lengths (avoids overshoot on uneven spacing)
            d1, d2 = np.hypot(*(b - a)), np.hypot(*(c - b))
            t = _unit((b - a) / max(d1, 1e-9) * d2 + (c - b) / max(d2, 1e-9) * d1)
            t_in.append(t)
            t_out.append(t)
    segs = []
    for i in range(n):
        a, b = p[i], p[(i + 1) % n]
        L = np.hypot(*(b - a)) / 3.0 * tension
        ka = 1.0 if i not in corners else 1.0
        segs.append((a, a + t_out[i] * L * ka, b - t_in[(i + 1) % n] * L, b))
    return segs


def polygon(points):
    """Straight-edged closed polygon written as cubics."""
    return smooth(points, corners=range(len(points)))


def ellipse(cx, cy, rx, ry=None, rot=0.0):
    ry = rx if ry is None else ry
    c, s = math.cos(math.radians(rot)), math.sin(math.radians(rot))

    def tf(x, y):
        return np.array([cx + c * x - s * y, cy + s * x + c * y])

    k = KAPPA
    q = [(rx, 0), (0, ry), (-rx, 0), (0, -ry)]
    segs = []
    for i in range(4):
        x0, y0 = q[i]
        x1, y1 = q[(i + 1) % 4]
        segs.append((tf(x0, y0), tf(x0 + k * x1, y0 + k * y1), tf(x1 + k * x0, y1 + k * y0), tf(x1, y1)))
    return segs


def _cr_sample(pts, n_per=16):
    """Open centripetal-ish Catmull-Rom samples through ``pts``."""
    p = np.asarray(pts, float)
    p = np.vstack([2 * p[0] - p[1], p, 2 * p[-1] - p[-2]])
    out = []
    for i in range(1, len(p) - 2):
        p0, p1, p2, p3 = p[i - 1], p[i], p[i + 1], p[i + 2]
        for j in range(n_per):
            t = j / n_per
            t2, t3 = t * t, t * t * t
            out.append(0.5 * ((2 * p1) + (-p0 + p2) * t + (2 * p0 - 5 * p1 + 4 * p2 - p3) * t2
                              + (-p0 + 3 * p1 - 3 * p2 + p3) * t3))
    out.append(p[-2])
    return np.array(out)


def stroke(spine, widths, n=9, caps=("point", "point"), tension=1.0):
    """Tapered band along ``spine`` (open polyline of key points).

    ``widths`` gives the full width at each spine point (0 makes a point there).
    ``caps``: 'point' (sharp tip) or 'round' (a rounded blunt end) per end.
    """
    s = _cr_sample(spine)
    seg = np.hypot(*np.diff(s, axis=0).T)
    arc = np.concatenate([[0], np.cumsum(seg)])
    key_arc = []
    for k in spine:
        key_arc.append(arc[np.argmin(np.hypot(*(s - np.asarray(k, float)).T))])
    w = np.interp(arc, key_arc, widths)
    tang = np.gradient(s, axis=0)
    tang /= np.hypot(*tang.T)[:, None]
    nor = np.stack([-tang[:, 1], tang[:, 0]], 1)
    idx = np.linspace(0, len(s) - 1, n).round().astype(int)
    left = [s[i] + nor[i] * w[i] / 2 for i in idx]
    right = [s[i] - nor[i] * w[i] / 2 for i in idx]
    pts, corners = [], []

    def cap(end, pt_l, pt_r, centre, tdir, width):
        nonlocal pts
        if caps[end] == "point" or width < 1e-6:
            pts.append(centre + tdir * 0.0)
            corners.append(len(pts) - 1)
        else:
            pts.append(centre + tdir * width * 0.45)

    # left side forward, end cap, right side backward, start cap
    pts.extend(left[1:-1])
    cap(1, left[-1], right[-1], s[idx[-1]], tang[idx[-1]], w[idx[-1]])
    if caps[1] == "round" and w[idx[-1]] > 1e-6:
        pts.insert(len(pts) - 1, left[-1])
        pts.append(right[-1])
    pts.extend(right[-2:0:-1])
    cap(0, left[0], right[0], s[idx[0]], -tang[idx[0]], w[idx[0]])
    if caps[0] == "round" and w[idx[0]] > 1e-6:
        pts.insert(len(pts) - 1, right[0])
        pts.append(left[0])
    return smooth(pts, corners=corners, tension=tension)


def arc_pts(cx, cy, r, a0, a1, n=7, ry=None):
    ry = r if ry is None else ry
    return [(cx + r * math.cos(math.radians(a)), cy + ry * math.sin(math.radians(a)))
            for a in np.linspace(a0, a1, n)]


def signed_area(segs):
    pts = np.array([s[0] for s in segs] + [segs[0][0]])
    return 0.5 * float(np.sum(pts[:-1, 0] * pts[1:, 1] - pts[1:, 0] * pts[:-1, 1]))


def reverse(segs):
    return [(d, c, b, a) for (a, b, c, d) in reversed(segs)]


def orient(segs, positive=True):
    return segs if (signed_area(segs) > 0) == positive else reverse(segs)


def mirror(segs):
    return reverse([tuple(np.array([1000 - q[0], q[1]]) for q in s) for s in segs])


def to_d(segs):
    def num(x):
        t = f"{x:.1f}"
        return t[:-2] if t.endswith(".0") else t

    def f(v):
        return f"{num(v[0])},{num(v[1])}"

    out = [f"M{f(segs[0][0])}"]
    for (_, c1, c2, p) in segs:
        out.append(f"C{f(c1)} {f(c2)} {f(p)}")
    out.append("Z")
    return " ".join(out)
