"""The face canvas' outline and hairline, from the ICT FaceKit neutral head (authoring only).

Reads ``facekit.npz`` (the repacked neutral mesh of the ICT FaceKit, USC Institute for
Creative Technologies, MIT licence: https://github.com/ICT-VGL/ICT-FaceKit) from
``../shared/facekit/`` at authoring time and writes into ``patterns/canvas.toml`` only what it
computes: the ``outline`` and ``hairline`` path data and the landmarks measured on them. The
FaceKit data itself is never copied into the repository.

What it does:

1. **Pose.** The mesh is turned about its x axis (a pitch of a few degrees) so that the top of
   the ear is level with the natural brow (mean of Multi-PIE landmarks 17-26), the frontal
   convention of ``shared/reference/classic-makeups.md`` §0 (the FaceKit head is tilted
   slightly chin-up, which puts its ears at eye height).
2. **Silhouette.** Orthographic frontal projection (x toward the subject's left, y up, view
   along -z). Every triangle is painted into a depth buffer on a grid of ``PX`` samples per
   cm; the head's silhouette is the union of the projected triangles minus the neck. The neck
   is the region connected to a seed below the chin once steep surfaces (depth slope above
   ``STEEP`` cm per sample) below the nose are cut away: the jaw's occluding contour is where
   the visible surface drops from the face onto the neck.
3. **Hairline.** The FaceKit's own front-of-face region (``fitting_vertices``, the vertices it
   fits faces with) ends at the generic head's hairline: its upper boundary, where it lies
   inside the silhouette, is the hairline (发际), running from temple to temple.
4. **Canvas frame.** ``X = 500 + SX x`` with ``SX`` chosen so that the head's edge at the eye
   line (mean of the four eye corners) falls at X = 100 / 900 (the frame's "face edge at eye
   level", x = +-1); ``Y = 625 - S (y - y_eye)`` with one scale below the eye line (the chin,
   the silhouette's lowest point, at Y = 1242: y = -1) and one above (the crown at
   ``CROWN_Y``), so that the landmarks every pattern is drawn against (eye line, brows, nose,
   mouth) stay where they are.
5. **Curves.** The subject's right half (X <= 500) of each curve is fitted with cubic Béziers
   (least squares with fixed end tangents, split until within ``TOL`` canvas units) and
   mirrored, so the outline is exactly symmetric about X = 500.

Run ``python patterns/authoring/canvas_from_facekit.py [--facekit PATH] [--preview PNG]``
(needs numpy and OpenCV, both lianpu dependencies).
"""

from __future__ import annotations

import argparse
import math
import os
import re
import sys
from pathlib import Path

import cv2
import numpy as np

ROOT = Path(__file__).resolve().parents[1]  # patterns/
FACEKIT = Path(os.environ.get("LIANPU_FACEKIT",
                              ROOT.parents[1] / "shared" / "facekit" / "facekit.npz"))
PX = 60.0        # depth-buffer samples per cm
STEEP = 0.25     # cm of depth per sample: steeper surfaces below the nose bound the neck
CROWN_Y = 8.0    # canvas Y of the top of the head
CHIN_Y = 1242.0  # canvas Y of the chin (y = -1)
EYE_Y = 625.0    # canvas Y of the eye line (y = 0)
EDGE_X = 100.0   # canvas X of the head's edge on the eye line (x = -1)
TOL = 1.5        # canvas units: Bézier fit tolerance
SMOOTH = 10      # canvas units: moving-average half-width over the silhouette (the depth
                 # buffer's triangle steps along the jaw are a few units high)
JAW_SMOOTH = 30  # the same along the jaw, below the ear lobe
HAIRLINE_Y = 150.0  # canvas Y the hairline's centre is lifted to (module notes, step 3)


# ------------------------------------------------------------------------------ the mesh
def load(path: Path):
    d = np.load(path)
    return d["neutral"].astype(np.float64), d["triangles"], d["landmarks68"], \
        d["fitting_vertices"]


def pitch(v: np.ndarray, deg: float) -> np.ndarray:
    """Turn about the x axis by ``deg`` (positive: chin down, the crown toward the viewer)."""
    a = math.radians(deg)
    c, s = math.cos(a), math.sin(a)
    out = v.copy()
    out[:, 1] = c * v[:, 1] - s * v[:, 2]
    out[:, 2] = s * v[:, 1] + c * v[:, 2]
    return out


def level_ears(v: np.ndarray, lm: np.ndarray) -> float:
    """The pitch (degrees) that puts the top of the ear level with the mean natural brow."""
    skull = np.abs(v[:, 0]) > 8.3  # only the ears stick out this far (the skull is <= 8 cm)

    def gap(deg):
        w = pitch(v, deg)
        return w[skull, 1].max() - w[lm[17:27], 1].mean()

    lo, hi = -5.0, 30.0
    for _ in range(50):
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if gap(mid) < 0 else (lo, mid)
    return (lo + hi) / 2


# ------------------------------------------------------------------------------ raster
class Grid:
    """Frontal projection onto a sample grid, ``PX`` per cm; rows grow downward."""

    def __init__(self, v: np.ndarray):
        self.x0, self.y0 = v[:, 0].min() - 0.5, v[:, 1].max() + 0.5
        self.shape = (int((self.y0 - v[:, 1].min() + 1) * PX),
                      int((v[:, 0].max() + 0.5 - self.x0) * PX))

    def to_px(self, xy: np.ndarray) -> np.ndarray:
        return np.stack([(xy[:, 0] - self.x0) * PX, (self.y0 - xy[:, 1]) * PX], 1)

    def to_cm(self, px: np.ndarray) -> np.ndarray:
        return np.stack([px[:, 0] / PX + self.x0, self.y0 - px[:, 1] / PX], 1)


def paint(grid: Grid, v: np.ndarray, tris: np.ndarray, value: np.ndarray | None = None,
          order: np.ndarray | None = None) -> np.ndarray:
    """Triangles filled in ``order`` (later ones win) with ``value`` (default: index)."""
    out = np.full(grid.shape, -1.0 if value is not None else -1, np.float64)
    pts = np.round(grid.to_px(v[:, :2]) * 4).astype(np.int32)  # 2 fractional bits
    for k in (range(len(tris)) if order is None else order):
        cv2.fillConvexPoly(out, pts[tris[k]], float(k if value is None else value[k]),
                           cv2.LINE_8, 2)
    return out


def silhouette(grid: Grid, v: np.ndarray, tris: np.ndarray, lm: np.ndarray) -> np.ndarray:
    """The head without the neck, uint8 mask (module notes, step 2)."""
    zc = v[tris, 2].mean(1)
    depth = paint(grid, v, tris, zc, np.argsort(zc))
    depth[depth == -1.0] = -50.0
    mask = (depth > -50).astype(np.uint8)
    g = np.maximum(np.abs(np.diff(depth, axis=0, append=depth[-1:])),
                   np.abs(np.diff(depth, axis=1, append=depth[:, -1:])))
    below = (np.arange(grid.shape[0])[:, None] > grid.to_px(v[lm[[33]], :2])[0, 1] + 0.3 * PX)
    bar = cv2.dilate(((g > STEEP) & below).astype(np.uint8), np.ones((3, 3), np.uint8))
    _, lab = cv2.connectedComponents((mask & (1 - bar)).astype(np.uint8), connectivity=4)
    seed = grid.to_px(np.array([[0.0, v[lm[8], 1] - 2.0]]))[0].astype(int)
    neck = (lab == lab[seed[1], seed[0]]).astype(np.uint8)
    for _ in range(8):  # take the steep band along the neck's sides with it
        neck = (cv2.dilate(neck, np.ones((3, 3), np.uint8)) & mask & (bar | neck))
    head = (mask & (1 - neck)).astype(np.uint8)
    head = cv2.morphologyEx(head, cv2.MORPH_OPEN,
                            cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (9, 9)))
    _, lab = cv2.connectedComponents(head)
    sizes = np.bincount(lab.ravel())
    sizes[0] = 0
    return (lab == sizes.argmax()).astype(np.uint8)


def face_region(grid: Grid, v: np.ndarray, tris: np.ndarray, fit: np.ndarray) -> np.ndarray:
    keep = np.zeros(len(v), bool)
    keep[fit] = True
    sel = tris[keep[tris].all(1)]
    m = (paint(grid, v, sel, np.ones(len(sel))) > 0).astype(np.uint8)
    return cv2.morphologyEx(m, cv2.MORPH_CLOSE, np.ones((7, 7), np.uint8))


def outer_contour(mask: np.ndarray) -> np.ndarray:
    cs, _ = cv2.findContours(mask, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    return max(cs, key=len)[:, 0, :].astype(np.float64)


# ------------------------------------------------------------------------------ fitting
def resample(p: np.ndarray, step: float) -> np.ndarray:
    d = np.concatenate([[0], np.cumsum(np.hypot(*np.diff(p, axis=0).T))])
    s = np.linspace(0, d[-1], max(2, int(d[-1] / step) + 1))
    return np.stack([np.interp(s, d, p[:, 0]), np.interp(s, d, p[:, 1])], 1)


def smooth_open(p: np.ndarray, k: int) -> np.ndarray:
    """Moving average over 2k+1 samples, ends kept."""
    if k <= 0:
        return p
    q = np.vstack([np.repeat(p[:1], k, 0), p, np.repeat(p[-1:], k, 0)])
    ker = np.ones(2 * k + 1) / (2 * k + 1)
    out = np.stack([np.convolve(q[:, 0], ker, "valid"), np.convolve(q[:, 1], ker, "valid")], 1)
    out[0], out[-1] = p[0], p[-1]
    return out


def _unit(a):
    n = np.hypot(*a)
    return a / n if n > 1e-12 else a


def _fit_one(p, t0, t1):
    """Least-squares cubic through the ends of ``p`` with end tangents ``t0``, ``t1``."""
    d = np.concatenate([[0], np.cumsum(np.hypot(*np.diff(p, axis=0).T))])
    u = d / d[-1]
    b = np.stack([(1 - u) ** 3, 3 * u * (1 - u) ** 2, 3 * u ** 2 * (1 - u), u ** 3], 1)
    a0, a1 = b[:, 1:2] * t0, b[:, 2:3] * t1
    rhs = p - np.outer(b[:, 0] + b[:, 1], p[0]) - np.outer(b[:, 2] + b[:, 3], p[-1])
    m = np.array([[np.sum(a0 * a0), np.sum(a0 * a1)], [np.sum(a0 * a1), np.sum(a1 * a1)]])
    r = np.array([np.sum(a0 * rhs), np.sum(a1 * rhs)])
    try:
        al = np.linalg.solve(m, r)
    except np.linalg.LinAlgError:
        al = np.array([d[-1] / 3, d[-1] / 3])
    if (al <= 1e-3 * d[-1]).any() or (al > d[-1]).any():
        al = np.array([d[-1] / 3, d[-1] / 3])
    c = np.array([p[0], p[0] + al[0] * t0, p[-1] + al[1] * t1, p[-1]])
    # error: distance of each sample from the curve, measured densely
    s = np.linspace(0, 1, 200)[:, None]
    curve = ((1 - s) ** 3 * c[0] + 3 * s * (1 - s) ** 2 * c[1] + 3 * s ** 2 * (1 - s) * c[2]
             + s ** 3 * c[3])
    err = np.sqrt(((p[:, None, :] - curve[None]) ** 2).sum(-1).min(1))
    return c, err


def fit_cubics(p: np.ndarray, t_start=None, t_end=None, tol: float = TOL) -> list[np.ndarray]:
    """Cubics within ``tol`` of the open polyline ``p``, G1 at the joints."""
    n = len(p)
    tang = [_unit(p[min(i + 3, n - 1)] - p[max(i - 3, 0)]) for i in range(n)]
    t0 = _unit(np.asarray(t_start, float)) if t_start is not None else _unit(p[3] - p[0])
    t1 = _unit(np.asarray(t_end, float)) if t_end is not None else _unit(p[-1] - p[-4])

    def rec(i, j, ta, tb):
        c, err = _fit_one(p[i:j + 1], ta, -tb)
        if err.max() <= tol or j - i < 8:
            return [c]
        k = i + int(np.argmax(err[4:-4])) + 4 if j - i > 10 else (i + j) // 2
        return rec(i, k, ta, tang[k]) + rec(k, j, tang[k], tb)

    return rec(0, n - 1, t0, t1)


def mirror_closed(right: list[np.ndarray]) -> list[np.ndarray]:
    """Right-half cubics from the top midline point to the bottom one, closed by their mirror."""
    left = [np.array([[1000 - q[0], q[1]] for q in c[::-1]]) for c in right[::-1]]
    return right + left


def to_d(segs: list[np.ndarray]) -> str:
    f = lambda q: f"{q[0]:.1f},{q[1]:.1f}"  # noqa: E731
    out = [f"M{f(segs[0][0])}"]
    out += [f"C{f(c[1])} {f(c[2])} {f(c[3])}" for c in segs]
    return " ".join(out) + " Z"


# ------------------------------------------------------------------------------ main
def compute(path: Path = FACEKIT):
    v0, tris, lm, fit = load(path)
    deg = level_ears(v0, lm)
    v = pitch(v0, deg)
    grid = Grid(v)
    head = silhouette(grid, v, tris, lm)
    face = face_region(grid, v, tris, fit)
    c = grid.to_cm(outer_contour(head))
    y_eye = v[lm[[36, 39, 42, 45]], 1].mean()
    # the head's edge just above the ear (the eye line itself crosses the ears)
    y_temple = v[np.abs(v[:, 0]) > 8.3, 1].max() + 0.3
    near = np.abs(c[:, 1] - y_temple) < 0.05
    half_eye = np.abs(c[near, 0]).min()
    y_top, y_bot = c[:, 1].max(), c[:, 1].min()
    sx = (500 - EDGE_X) / half_eye
    s_up, s_down = (EYE_Y - CROWN_Y) / (y_top - y_eye), (CHIN_Y - EYE_Y) / (y_eye - y_bot)

    def to_canvas(xy):
        dy = xy[:, 1] - y_eye
        return np.stack([500 + sx * xy[:, 0],
                         EYE_Y - np.where(dy > 0, s_up, s_down) * dy], 1)

    # the right half (x < 0 in FaceKit: the subject's right), top midline to bottom midline
    C = to_canvas(c)
    mid = np.flatnonzero(np.abs(C[:, 0] - 500) < 1.5)
    i_top, i_bot = mid[np.argmin(C[mid, 1])], mid[np.argmax(C[mid, 1])]
    n = len(C)
    a = C[np.arange(i_top, i_top + (i_bot - i_top) % n + 1) % n]
    b = C[np.arange(i_top, i_top - (i_top - i_bot) % n - 1, -1) % n]
    right = a if a[:, 0].mean() < b[:, 0].mean() else b
    right = np.vstack([[500, right[0, 1]], right[1:-1], [500, right[-1, 1]]])
    right = smooth_open(resample(right, 1.0), SMOOTH)
    # the jaw, from below the ear lobe's notch to the chin, once more and wider
    i_out = int(np.argmin(right[:, 0]))
    below = np.flatnonzero((np.arange(len(right)) > i_out) & (right[:, 1] < right[i_out, 1] + 300))
    i_lobe = below[np.argmax(right[below, 0])] + 25
    right[i_lobe:] = smooth_open(right[i_lobe:], JAW_SMOOTH)
    above = np.flatnonzero((np.arange(len(right)) < i_out) & (right[:, 1] > right[i_out, 1] - 200))
    ear_top_x = right[above[np.argmax(right[above, 0])], 0]
    # hairline: the face region's top edge, per column, where it is inside the head
    fr = grid.to_cm(np.argwhere(face.T > 0)[:, [0, 1]].astype(float))
    cols = {}
    for x, y in fr:
        k = round(x * 20)
        cols[k] = max(cols.get(k, -99.0), y)
    xs = np.array(sorted(k for k in cols if k <= 0)) / 20
    ys = np.array([cols[round(x * 20)] for x in xs])
    H = to_canvas(np.stack([xs, ys], 1))
    # where the hairline meets the outline: the outermost hairline point inside the head,
    # at least 6 units inside the edge
    inside = np.array([cv2.pointPolygonTest(np.vstack([right, right[::-1] * [-1, 1] +
                                                        [1000, 0]]).astype(np.float32),
                                            (float(px), float(py)), True) for px, py in H])
    H = H[(inside > 6) & (H[:, 0] > ear_top_x + 4)]
    H = H[np.argsort(H[:, 0])]  # outer (temple) end first
    end_y = H[0, 1]
    print(f"FaceKit hairline at the midline: Y {H[-1, 1]:.0f}, lifted to {HAIRLINE_Y:.0f}",
          file=sys.stderr)
    H[:, 1] = end_y + (H[:, 1] - end_y) * (end_y - HAIRLINE_Y) / (end_y - H[-1, 1])
    outline_poly = np.vstack([right, right[::-1] * [-1, 1] + [1000, 0]]).astype(np.float32)
    inside = np.array([cv2.pointPolygonTest(outline_poly, (float(px), float(py)), True)
                       for px, py in H])
    H = H[np.argmax(inside > 8):]
    H = smooth_open(resample(H, 1.0), 8)
    return dict(deg=deg, sx=sx, s_up=s_up, s_down=s_down, half_eye=half_eye, right=right,
                hair=H, v=v, lm=lm, to_canvas=to_canvas)


def _split(c: np.ndarray, t: float) -> tuple[np.ndarray, np.ndarray]:
    """De Casteljau: one cubic ``(4, 2)`` cut at ``t`` into two."""
    a = c[:-1] + t * (c[1:] - c[:-1])
    b = a[:-1] + t * (a[1:] - a[:-1])
    m = b[0] + t * (b[1] - b[0])
    return np.array([c[0], a[0], b[0], m]), np.array([m, b[1], a[2], c[3]])


def curves(r):
    right, hair = r["right"], r["hair"]
    half = fit_cubics(right, (-1, 0), (1, 0))
    outline = mirror_closed(half)
    # hair cap, right half: from the crown down the outline itself (so the hair meets the
    # contour with no gap) to the point nearest the hairline's outer end, then in along the
    # hairline to the midline; closed by its mirror image
    end = hair[0]
    ts = np.linspace(0, 1, 201)[:, None]
    best = (np.inf, 0, 0.0)
    for k, c in enumerate(half):
        q = ((1 - ts) ** 3 * c[0] + 3 * ts * (1 - ts) ** 2 * c[1]
             + 3 * ts ** 2 * (1 - ts) * c[2] + ts ** 3 * c[3])
        d = np.hypot(*(q - end).T)
        i = int(np.argmin(d))
        if d[i] < best[0]:
            best = (float(d[i]), k, float(ts[i, 0]))
    _, k, t = best
    top = half[:k] + [_split(half[k], t)[0]]
    line = fit_cubics(hair, None, (1, 0))
    line[0] = line[0].copy()
    line[0][0] = top[-1][3]
    hair_right = top + line
    left = [np.array([[1000 - q[0], q[1]] for q in c[::-1]]) for c in hair_right[::-1]]
    return outline, hair_right + left


def face_without_ears(r) -> list[np.ndarray]:
    """The outline with each ear cut off by one cubic from the notch above it to the notch
    below it (the head's edge behind the ear): the 整脸 field, the painted face."""
    right = r["right"]
    i_out = int(np.argmin(right[:, 0]))
    idx = np.arange(len(right))
    up = np.flatnonzero((idx < i_out) & (right[:, 1] > right[i_out, 1] - 200))
    dn = np.flatnonzero((idx > i_out) & (right[:, 1] < right[i_out, 1] + 300))
    a, b = up[np.argmax(right[up, 0])], dn[np.argmax(right[dn, 0])]
    ta = _unit(right[a] - right[a - 6])
    tb = _unit(right[b + 6] - right[b])
    top = fit_cubics(right[:a + 1], (-1, 0), ta)
    bottom = fit_cubics(right[b:], tb, (1, 0))
    gap = np.hypot(*(right[b] - right[a])) / 3
    bridge = np.array([right[a], right[a] + ta * gap, right[b] - tb * gap, right[b]])
    return mirror_closed(top + [bridge] + bottom)


def write_field(face, path=ROOT / "field" / "field" / "zheng_lian.svg"):
    text = path.read_text(encoding="utf-8")
    text = re.sub(r'<path d="[^"]*"', f'<path d="{to_d(face)}"', text, count=1)
    path.write_text(text, encoding="utf-8")


def landmarks(r):
    """Landmarks measured on the fitted curves (canvas units, the subject's right)."""
    right, hair = r["right"], r["hair"]
    i_out = int(np.argmin(right[:, 0]))
    ear_out = right[i_out]
    up = right[:i_out][right[:i_out, 1] > ear_out[1] - 200]
    down = right[i_out:][right[i_out:, 1] < ear_out[1] + 300]
    ear_top, ear_bottom = up[np.argmax(up[:, 0])], down[np.argmax(down[:, 0])]

    def at(y):
        below = right[right[:, 1] > ear_bottom[1]]
        return below[np.argmin(np.abs(below[:, 1] - y))]

    return {
        "crown_top": [500.0, float(right[0, 1])],
        "hairline": [500.0, float(hair[-1, 1])],
        "hairline_temple_r": [float(hair[0, 0]), float(hair[0, 1])],
        "ear_top_r": [float(ear_top[0]), float(ear_top[1])],
        "ear_outer_r": [float(ear_out[0]), float(ear_out[1])],
        "ear_bottom_r": [float(ear_bottom[0]), float(ear_bottom[1])],
        "jaw_r": [float(at(1065)[0]), 1065.0],
        "chin": [500.0, float(right[-1, 1])],
    }


def write(outline, hair, marks, r, path=ROOT / "canvas.toml"):
    text = path.read_text(encoding="utf-8")
    text = re.sub(r'^outline = ".*"$', f'outline = "{to_d(outline)}"', text, flags=re.M)
    hd = f'hair = "{to_d(hair)}"'
    if re.search(r'^hair = ".*"$', text, flags=re.M):
        text = re.sub(r'^hair = ".*"$', hd, text, flags=re.M)
    else:
        text = text.replace("\n[landmarks]", f"\n{hd}\n\n[landmarks]", 1)
    for k, (x, y) in marks.items():
        line = f"{k} = [{x:.0f}, {y:.0f}]"
        if re.search(rf"^{k} = \[.*\]$", text, flags=re.M):
            text = re.sub(rf"^{k} = \[.*\]$", line, text, flags=re.M)
        else:
            text = text.rstrip("\n") + "\n" + line + "\n"
    path.write_text(text, encoding="utf-8")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--facekit", type=Path, default=FACEKIT)
    ap.add_argument("--preview", type=Path, help="also draw the curves into this PNG")
    ap.add_argument("--dry-run", action="store_true", help="print, do not write canvas.toml")
    a = ap.parse_args(argv)
    r = compute(a.facekit)
    outline, hair = curves(r)
    marks = landmarks(r)
    print(f"pitch {r['deg']:.2f} deg, SX {r['sx']:.2f}, S up {r['s_up']:.2f}, "
          f"S down {r['s_down']:.2f} units/cm; {len(outline)} outline cubics, "
          f"{len(hair)} hair cubics", file=sys.stderr)
    for k, p in marks.items():
        print(f"  {k} = {p[0]:.0f}, {p[1]:.0f}", file=sys.stderr)
    if a.preview:
        img = np.full((1250, 1000, 3), 255, np.uint8)
        for segs, col in ((outline, (0, 0, 0)), (hair, (200, 0, 0))):
            s = np.linspace(0, 1, 30)[:, None]
            for c in segs:
                q = ((1 - s) ** 3 * c[0] + 3 * s * (1 - s) ** 2 * c[1]
                     + 3 * s ** 2 * (1 - s) * c[2] + s ** 3 * c[3])
                cv2.polylines(img, [np.round(q).astype(np.int32)], False, col, 2, cv2.LINE_AA)
        cv2.polylines(img, [np.round(r["right"]).astype(np.int32)], False, (0, 0, 255), 1)
        cv2.imwrite(str(a.preview), img)
    if not a.dry_run:
        write(outline, hair, marks, r)
        write_field(face_without_ears(r))
    return 0


if __name__ == "__main__":
    sys.exit(main())
