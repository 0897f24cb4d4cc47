"""Fit the AU bank's actions to the measured faces of the ICT FaceKit (authoring only).

Run from the repository root:

    .venv/bin/python au_bank/authoring/fit_facekit.py extract   # FaceKit -> facekit/front.npz
    .venv/bin/python au_bank/authoring/fit_facekit.py register  # residuals per landmark
    .venv/bin/python au_bank/authoring/fit_facekit.py fit       # front.npz -> actions/, fit/
    .venv/bin/python au_bank/authoring/fit_facekit.py quiver --au AU1R,AU5R -o q.png

The ICT FaceKit (USC Institute for Creative Technologies, MIT licence, see
``facekit/LICENSE``) is read from ``../shared/facekit/facekit.npz`` (``$LIANPU_FACEKIT``) by
``extract`` only; what the repository keeps is what this tool computes from it.

1. **Extract.** The head is pitched exactly as the face canvas was
   (``patterns/authoring/canvas_from_facekit.py``: the top of the ear level with the natural
   brow) and projected orthographically onto the frontal plane. The *front vertices* are the
   vertices of the skin's triangles visible in that view (a depth buffer; the skin is the
   mesh component holding the landmarks). ``facekit/front.npz``
   keeps their projected neutral positions and depths (float32), the visible triangles, the
   68 Multi-PIE landmarks and, per expression shape, the projected displacement field
   (float16, cm).
2. **Register.** Named landmarks of the projected neutral face (:data:`LANDMARKS`) are fitted
   to the landmarks of ``patterns/canvas.toml``: first a similarity (scale, rotation,
   translation), then a thin-plate spline through the similarity's residuals (smoothing
   :data:`TPS_SMOOTH`). Each measured displacement field is carried to the canvas through the
   warp's Jacobian at each vertex, so that fields stay linear in the shape weight.
3. **Sample.** The registered mesh is painted into a canvas-sized triangle-id buffer (front-most
   triangle wins); the field at a pattern point is the barycentric interpolation on its
   triangle; points in a hole of the skin (the eye openings, the mouth slit) or off it blend
   the :data:`HOLE_K` nearest vertices by inverse squared distance, a membrane over the hole.
4. **Fit.** For every fitted AU (:data:`RECIPES`: which shapes, at which weights) and every
   class instance it moves by at least :data:`MIN_MOTION` canvas units, the lattice
   displacements minimise the squared error against ``gain * field`` at the class's pattern
   points (every second point of every bank pattern of the class flattened at 1 unit) plus the
   thin-plate term of ``author.py`` (second differences of the control net, weight
   ``author.SMOOTH``) and a small ridge; the thin-plate weight is raised until the lattice
   cannot fold (Jacobian determinant >= :data:`MARGIN`). ``gain`` is the opera gain of the
   AU's region (:data:`GAINS`): direction from the measured face, size from the stage.
   A class with a detail lattice (``lattices.toml``) has its interior control points
   fitted in the same system, with the thin-plate term on its net too (at the class's
   weight or a tenth of it, :data:`DETAIL_SMOOTH`); of the fold-free solutions over the
   weights tried, the one closest to the measured motion is kept.
5. **Write.** ``actions/<AU>.toml`` for the fitted AUs (hand-authored AUs keep author.py's
   actions, their files marked so), ``fit/fit.toml`` (recipes, gains, registration) and
   ``fit/measured.npz`` (pattern points and registered measured fields per class instance,
   what ``lianpu au-bank fit --report`` needs; see ``au_bank/fit/README.md``).
"""

from __future__ import annotations

import argparse
import tomllib
import os
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
sys.path.insert(0, str(ROOT / "python"))
sys.path.insert(0, str(ROOT / "patterns" / "authoring"))
sys.path.insert(0, str(HERE))

FACEKIT = Path(os.environ.get("LIANPU_FACEKIT",
                              ROOT.parent / "shared" / "facekit" / "facekit.npz"))
FRONT = HERE / "facekit" / "front.npz"
PX = 40.0          # depth-buffer samples per cm when finding the front vertices
TPS_SMOOTH = 0.001 # thin-plate smoothing (relative to the mean kernel value on the diagonal)
MIN_MOTION = 1.0   # canvas units: a class instance moved less than this is not stored
MARGIN = 0.5       # least Jacobian determinant of a fitted lattice (as author.py)
HOLE_K = 24        # vertices blended at a point in a hole of the skin (the eyes, the mouth)
SMOOTH_SCALE = float(os.environ.get("FIT_SMOOTH_SCALE", "1"))
RIDGE = 1e-3       # ridge towards zero, relative to the data term's mean diagonal
#: Thin-plate weights of a detail lattice relative to its class lattice's: it exists to bend
#: where the class lattice cannot, so it is also tried at a tenth of the class's weight; the
#: fit keeps the fold-free combination closest to the measured motion (highest cosine).
DETAIL_SMOOTH = (1.0, 0.1)

#: (canvas landmark, FaceKit Multi-PIE landmarks averaged, mirrored left partner's) pairs.
#: Bilateral ones are used on both sides: the canvas' left landmark is X -> 1000 - X.
LANDMARKS = [
    ("brow_outer_r", (17,), (26,)),
    ("brow_inner_r", (21,), (22,)),
    ("eye_outer_r", (36,), (45,)),
    ("eye_inner_r", (39,), (42,)),
    ("eye_centre_r", (36, 37, 38, 39, 40, 41), (42, 43, 44, 45, 46, 47)),
    ("nostril_wing_r", (31,), (35,)),
    ("mouth_corner_r", (48,), (54,)),
    ("face_edge_eye_r", (0,), (16,)),
    ("jaw_r", (4,), (12,)),
    ("nose_tip", (30,), None),
    ("subnasale", (33,), None),
    ("upper_lip", (51,), None),
    ("mouth_centre", (62, 66), None),
    ("lower_lip", (57,), None),
    ("chin", (8,), None),
]

#: Opera gain per region: how much larger than the measured face the stage moves. Chosen
#: (once, by hand) as the median, over the region's AUs, of the peak motion of the
#: hand-authored actions they replace over the peak of the registered measured field,
#: rounded to a half and never below 1: the painted brows and eyes move about twice as far
#: as the measured ones, nose and mouth about as far.
GAINS = {"brow": 2.0, "eye": 1.5, "cheek": 1.5, "nose": 1.0, "mouth": 1.0, "jaw": 1.0}

#: Fitted AUs: (region, {shape: weight}). R AUs use the subject's right shapes; a C AU's
#: field is made exactly symmetric (mean of it and its mirror image).
RECIPES = {
    "AU1R": ("brow", {"browInnerUp_R": 1.0}),
    "AU2R": ("brow", {"browOuterUp_R": 1.0}),
    "AU4R": ("brow", {"browDown_R": 1.0}),
    "AU5R": ("eye", {"eyeWide_R": 1.0}),
    "AU6R": ("cheek", {"cheekSquint_R": 1.0}),
    "AU7R": ("eye", {"eyeSquint_R": 1.0}),
    "AU9R": ("nose", {"noseSneer_R": 1.0}),
    # FaceKit's table says mouthShrugUpper; ARKit trackers say mouthUpperUp. The fields:
    # mouthUpperUp_R raises the upper lip on its side (0.57 cm at landmark 50) with the
    # corner (0.44) and the nostril wing (0.51), the signs FACS gives AU10; mouthShrugUpper
    # is a midline shape that pushes only the centre of the upper lip up (0.57 at 51, nothing
    # at the corner) and cannot be split by side. AU10 is mouthUpperUp.
    "AU10R": ("nose", {"mouthUpperUp_R": 1.0}),
    "AU12R": ("mouth", {"mouthSmile_R": 1.0}),
    "AU14R": ("mouth", {"mouthDimple_R": 1.0}),
    "AU15R": ("mouth", {"mouthFrown_R": 1.0}),
    "AU16R": ("mouth", {"mouthLowerDown_R": 1.0}),
    "AU20R": ("mouth", {"mouthStretch_R": 1.0}),
    "AU17": ("mouth", {"mouthShrugLower": 1.0}),
    "AU18": ("mouth", {"mouthPucker": 1.0}),
    "AU22": ("mouth", {"mouthFunnel": 1.0}),
    "AU24": ("mouth", {"mouthPress_L": 1.0, "mouthPress_R": 1.0}),
    "AU28": ("mouth", {"mouthRollLower": 1.0, "mouthRollUpper": 1.0}),
    # AU26 (jaw drop) is half of jawOpen, the lips following the jaw; AU27 (mouth stretch)
    # the whole of it.
    "AU26": ("jaw", {"jawOpen": 0.5}),
    "AU27": ("jaw", {"jawOpen": 1.0}),
}

#: Hand-authored AUs (author.py's pulls) and why.
HAND = {
    "AU11R": "FaceKit gives AU11 the same shape as AU10 (mouthUpperUp); the nasolabial "
             "deepener is a furrow, with no displacement of its own",
    "AU13R": "no FaceKit shape (cheek puffer)",
    "AU23": "no FaceKit shape (lip tightener)",
    "AU25": "no FaceKit shape parts the lips without the jaw (jawOpen drops the jaw, "
            "mouthClose closes lips over an open jaw)",
    "AU38": "no FaceKit shape (nostril dilator)",
    "AU29": "companion: teeth shown, not a skin motion",
    "AU41R": "companion: no FaceKit shape (lid droop)",
    "AU43": "companion: no FaceKit shape (eyes closed); the painted eye is squashed by design",
    "AU45R": "companion: eyeBlink moves the lid over an eyeball that stays; the painted eye "
             "is squashed by design",
    "AU61": "companion: gaze moves the painted pupil rigidly",
    "AU62": "companion: gaze moves the painted pupil rigidly",
    "AU63": "companion: gaze moves the painted pupil rigidly",
    "AU64": "companion: gaze moves the painted pupil rigidly",
}


# ----------------------------------------------------------------------------- 1. extract
def skin(tris: np.ndarray, n: int, lm: np.ndarray) -> np.ndarray:
    """Which triangles belong to the mesh component of the landmarks (the skin of the head,
    not the eyeballs, teeth, lacrimal and occlusion shells, which lie over the lid margins).
    """
    import scipy.sparse as sp
    from scipy.sparse.csgraph import connected_components

    e = np.concatenate([tris[:, [0, 1]], tris[:, [1, 2]], tris[:, [2, 0]]])
    _, label = connected_components(sp.coo_matrix((np.ones(len(e)), (e[:, 0], e[:, 1])),
                                                  shape=(n, n)), directed=False)
    if len(set(label[lm])) != 1:
        raise SystemExit("the landmarks lie on more than one mesh component")
    return label[tris[:, 0]] == label[lm[0]]


def extract(path: Path = FACEKIT, out: Path = FRONT) -> Path:
    """The front vertices of the pitched, frontally projected FaceKit head, into ``out``."""
    import cv2
    from canvas_from_facekit import level_ears, pitch

    d = np.load(path)
    v0 = d["neutral"].astype(np.float64)
    tris, lm = d["triangles"], d["landmarks68"]
    deg = level_ears(v0, lm)
    v = pitch(v0, deg)
    tris = tris[skin(tris, len(v), lm)]
    # visible triangles: painted far to near into a depth-ordered id buffer
    x0, y1 = v[:, 0].min() - 0.5, v[:, 1].max() + 0.5
    shape = (int((y1 - v[:, 1].min() + 1) * PX), int((v[:, 0].max() + 0.5 - x0) * PX))
    px = np.stack([(v[:, 0] - x0) * PX, (y1 - v[:, 1]) * PX], 1)
    pts = np.round(px * 4).astype(np.int32)
    ids = np.full(shape, -1.0)
    for k in np.argsort(v[tris, 2].mean(1)):
        cv2.fillConvexPoly(ids, pts[tris[k]], float(k), cv2.LINE_8, 2)
    visible = np.unique(ids[ids >= 0]).astype(np.int64)
    front_tris = tris[visible]
    keep = np.union1d(np.unique(front_tris), lm)  # the inner mouth corners (60, 64) hide
    new = np.full(len(v), -1, np.int64)
    new[keep] = np.arange(len(keep))
    names = [str(n) for n in d["shape_names"]]
    off = d["delta_offsets"]
    fields = np.zeros((len(names), len(keep), 2), np.float32)
    for k in range(len(names)):
        idx, val = d["delta_index"][off[k]:off[k + 1]], d["delta_value"][off[k]:off[k + 1]]
        full = np.zeros_like(v)
        full[idx] = val
        full = pitch(full, deg)  # a rotation: displacements turn with the head
        fields[k] = full[keep, :2]
    # every expression shape that moves a front vertex (the pupil dilations are no expression)
    moving = (np.abs(fields).max(axis=(1, 2)) > 1e-3) & ~np.char.startswith(names, "Pupil")
    out.parent.mkdir(exist_ok=True)
    np.savez_compressed(
        out, neutral=v[keep, :2].astype(np.float32), depth=v[keep, 2].astype(np.float32),
        triangles=new[front_tris].astype(np.int32), landmarks68=new[lm].astype(np.int32),
        shape_names=np.array([n for n, m in zip(names, moving, strict=True) if m]),
        fields=fields[moving].astype(np.float16), pitch=np.float64(deg))
    print(f"{out}: {len(keep)} front vertices, {len(front_tris)} triangles, "
          f"{int(moving.sum())} expression shapes, "

          f"{out.stat().st_size / 1e6:.2f} MB", file=sys.stderr)
    return out


def load_front(path: Path = FRONT) -> dict:
    d = np.load(path)
    return {"neutral": d["neutral"].astype(np.float64), "depth": d["depth"].astype(np.float64),
            "triangles": d["triangles"], "landmarks68": d["landmarks68"],
            "names": [str(n) for n in d["shape_names"]],
            "fields": d["fields"].astype(np.float64), "pitch": float(d["pitch"])}


def shape_field(front: dict, weights: dict[str, float]) -> np.ndarray:
    """The projected displacement field (cm, FaceKit x and y) of a weighted sum of shapes."""
    out = np.zeros_like(front["neutral"])
    for name, w in weights.items():
        out += w * front["fields"][front["names"].index(name)]
    return out


# ----------------------------------------------------------------------------- 2. register
def landmark_pairs(front: dict, canvas_landmarks: dict) -> tuple[list[str], np.ndarray,
                                                                  np.ndarray]:
    """Names, FaceKit positions (cm) and canvas positions of the registration landmarks."""
    lm = front["landmarks68"]
    src, dst, names = [], [], []
    for name, right, left in LANDMARKS:
        X, Y = canvas_landmarks[name]
        src.append(front["neutral"][lm[list(right)]].mean(0))
        dst.append((X, Y))
        names.append(name)
        if left is not None:
            src.append(front["neutral"][lm[list(left)]].mean(0))
            dst.append((1000.0 - X, Y))
            names.append(name[:-2] + "_l")
    return names, np.array(src), np.array(dst, float)


def similarity(src: np.ndarray, dst: np.ndarray) -> np.ndarray:
    """The 2x3 similarity (no reflection after the y flip) best mapping ``src`` onto ``dst``.

    FaceKit's y is up and the canvas' Y down, so ``src`` is flipped first; then the
    least-squares scale, rotation and translation (Umeyama).
    """
    flip = np.diag([1.0, -1.0])
    a = src @ flip
    ma, mb = a.mean(0), dst.mean(0)
    A, B = a - ma, dst - mb
    U, S, Vt = np.linalg.svd(B.T @ A)
    d = np.sign(np.linalg.det(U @ Vt))
    Rot = U @ np.diag([1.0, d]) @ Vt
    s = (S * [1.0, d]).sum() / (A ** 2).sum()
    M = s * Rot @ flip
    return np.hstack([M, (mb - s * Rot @ ma)[:, None]])


def _tps_kernel(r2: np.ndarray) -> np.ndarray:
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(r2 > 0, 0.5 * r2 * np.log(r2), 0.0)  # r^2 log r


class Warp:
    """FaceKit (cm) -> canvas: a similarity, then a thin-plate spline on its residuals.

    Parameters
    ----------
    src, dst : ndarray of shape (n, 2)
        Landmarks, FaceKit cm and canvas units.
    smooth : float
        Thin-plate smoothing, relative to the mean kernel value (0: interpolating).
    """

    def __init__(self, src: np.ndarray, dst: np.ndarray, smooth: float = TPS_SMOOTH):
        self.S = similarity(src, dst)
        self.c = self._sim(src)
        n = len(src)
        K = _tps_kernel(((self.c[:, None] - self.c[None]) ** 2).sum(-1))
        lam = smooth * np.abs(K).mean()
        P = np.hstack([np.ones((n, 1)), self.c])
        M = np.zeros((n + 3, n + 3))
        M[:n, :n] = K + lam * np.eye(n)
        M[:n, n:], M[n:, :n] = P, P.T
        rhs = np.zeros((n + 3, 2))
        rhs[:n] = dst
        sol = np.linalg.solve(M, rhs)
        self.w, self.a = sol[:n], sol[n:]

    def _sim(self, p: np.ndarray) -> np.ndarray:
        return p @ self.S[:, :2].T + self.S[:, 2]

    def similarity_only(self, p: np.ndarray) -> np.ndarray:
        return self._sim(np.asarray(p, float))

    def __call__(self, p: np.ndarray) -> np.ndarray:
        q = self._sim(np.asarray(p, float))
        U = _tps_kernel(((q[:, None] - self.c[None]) ** 2).sum(-1))
        return self.a[0] + q @ self.a[1:] + U @ self.w

    def jacobian(self, p: np.ndarray) -> np.ndarray:
        """D canvas / d FaceKit at ``p``, shape (n, 2, 2)."""
        q = self._sim(np.asarray(p, float))
        diff = q[:, None] - self.c[None]  # (n, k, 2)
        r2 = (diff ** 2).sum(-1)
        with np.errstate(divide="ignore", invalid="ignore"):
            g = np.where(r2 > 0, np.log(r2) + 1.0, 0.0)  # d(r^2 log r)/dq = diff (2 log r + 1)
        # J_tps[o, i] = a[1 + i, o] + sum_k w[k, o] g_k diff_k,i
        Jt = self.a[1:].T[None] + np.einsum("ko,nk,nki->noi", self.w, g, diff)
        return Jt @ self.S[:, :2]


def register(front: dict, canvas_landmarks: dict, smooth: float = TPS_SMOOTH) -> dict:
    """The warp and its residuals per landmark (canvas units).

    Returns a dict: ``warp``, ``names``, ``similarity`` (residual of the similarity alone),
    ``tps`` (of the warp), ``leave_one_out`` (of a warp fitted without that landmark) and
    ``min_det`` (the warp's least Jacobian determinant over the front vertices, relative to
    the similarity's).
    """
    names, src, dst = landmark_pairs(front, canvas_landmarks)
    warp = Warp(src, dst, smooth)
    sim = np.hypot(*(warp.similarity_only(src) - dst).T)
    tps = np.hypot(*(warp(src) - dst).T)
    loo = np.empty(len(src))
    for k in range(len(src)):
        keep = np.arange(len(src)) != k
        loo[k] = np.hypot(*(Warp(src[keep], dst[keep], smooth)(src[k:k + 1])[0] - dst[k]))
    s2 = np.linalg.det(warp.S[:, :2])  # negative: the y flip
    min_det = (np.linalg.det(warp.jacobian(front["neutral"])) / s2).min()
    return dict(warp=warp, names=names, src=src, dst=dst, similarity=sim, tps=tps,
                leave_one_out=loo, min_det=float(min_det))


# ----------------------------------------------------------------------------- 3. sample
class Sampler:
    """Registered fields at canvas points: barycentric on the front-most registered triangle."""

    def __init__(self, front: dict, warp: Warp, scale: int = 2):
        import cv2

        self.front, self.scale = front, scale
        self.P = warp(front["neutral"])
        self.J = warp.jacobian(front["neutral"])
        tris = front["triangles"]
        self.shape = (1300 * scale, 1100 * scale)  # canvas plus a margin of 50 on each side
        pts = np.round((self.P + 50.0) * scale * 4).astype(np.int32)
        ids = np.full(self.shape, -1.0)
        for k in np.argsort(front["depth"][tris].mean(1)):
            cv2.fillConvexPoly(ids, pts[tris[k]], float(k), cv2.LINE_8, 2)
        self.ids = ids.astype(np.int64)

    def canvas_field(self, field_cm: np.ndarray) -> np.ndarray:
        """A FaceKit field (cm) carried to the canvas through the warp's Jacobian."""
        return np.einsum("nij,nj->ni", self.J, field_cm)

    def weights(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Vertex indices and weights (n, HOLE_K) of canvas points ``q``."""
        q = np.asarray(q, float)
        ij = np.clip(np.round((q + 50.0) * self.scale).astype(int), 0,
                     np.array(self.shape)[::-1] - 1)
        t = self.ids[ij[:, 1], ij[:, 0]]
        tris = self.front["triangles"]
        vi = np.zeros((len(q), HOLE_K), np.int64)
        bw = np.zeros((len(q), HOLE_K))
        on = t >= 0
        if on.any():
            a, b, c = (self.P[tris[t[on], k]] for k in range(3))
            m = np.stack([b - a, c - a], -1)  # (n, 2, 2)
            det = np.linalg.det(m)
            ok = np.abs(det) > 1e-9
            uv = np.zeros((on.sum(), 2))
            uv[ok] = np.linalg.solve(m[ok], (q[on][ok] - a[ok])[..., None])[..., 0]
            uv = np.clip(uv, 0.0, 1.0)
            s = uv.sum(1)
            uv[s > 1] /= s[s > 1, None]
            vi[on, :3] = tris[t[on]]
            bw[on, :3] = np.stack([1 - uv.sum(1), uv[:, 0], uv[:, 1]], 1)
        off = ~on
        if off.any():  # in a hole of the skin (eyes, mouth slit) or off it: a membrane,
            # inverse squared distance over the HOLE_K nearest vertices
            d2 = ((q[off, None] - self.P[None]) ** 2).sum(-1)
            near = np.argsort(d2, axis=1)[:, :HOLE_K]
            w = 1.0 / (np.take_along_axis(d2, near, 1) + 1e-6)
            vi[off] = near
            bw[off] = w / w.sum(1, keepdims=True)
        return vi, bw

    def sample(self, canvas_field: np.ndarray, q: np.ndarray, weights=None) -> np.ndarray:
        vi, bw = self.weights(q) if weights is None else weights
        return (canvas_field[vi] * bw[..., None]).sum(1)


# ----------------------------------------------------------------------------- 4. fit
def bound_polylines(bank, cls: str, spec) -> list[np.ndarray]:
    """The bank's patterns of class ``cls`` that the rig moves with its lattice, flattened
    at 1 unit, in the frame of its first instance (:func:`lianpu.rig.bind.bound_instance`):
    for a bilateral class the right-side patterns and the mirror images of the left-side
    ones (its midline patterns follow no lattice); every pattern of a midline class."""
    bilateral = spec.side != "centre"
    polys = []
    for pat in bank.patterns(class_=cls):
        if bilateral and pat.side == "centre":
            continue
        flat = pat.flatten(1.0)
        polys += [mirror_points(p) for p in flat] if bilateral and pat.side == "left" else flat
    return polys


def class_points(bank, specs) -> dict[tuple[str, str], np.ndarray]:
    """Pattern points per class instance (every second point of :func:`bound_polylines`;
    the left instance's are the right one's mirror images).

    The field class also has the canvas' outline and hair, which ride on its lattice.
    """
    import lianpu

    out = {}
    for cls, spec in specs.items():
        polys = bound_polylines(bank, cls, spec)
        if cls == "field":
            polys += [lianpu.flatten_cubics(np.asarray(sub), 1.0)[0]
                      for sub in (*bank.canvas.outline, *bank.canvas.hair)]
        pts = np.concatenate([p[::2] for p in polys])
        for inst in spec.instances:
            q = pts.copy()
            if inst == "left":
                q[:, 0] = 1000.0 - q[:, 0]
            out[(cls, inst)] = q
    return out


def fit_lattice(spec, instance, points, target, margin=MARGIN):
    """Relative displacements reproducing ``target`` (n, 2) at ``points``, fold-free.

    With a detail lattice (``spec.detail``), its interior control points are fitted
    together with the class lattice's (one least-squares system, the thin-plate term on
    both nets); the fold-free rule then holds for the class lattice alone and for the two
    together inside the detail box.

    Returns ``(D, Dd, smooth, scale)``: the class lattice's displacements, the detail
    lattice's (None without one), the thin-plate weight used and the factor they were
    scaled down by (1 unless no weight kept the lattice from folding).
    """
    from author import SMOOTH, second_differences

    R = spec.lattice(instance).weights_matrix(points)
    nets = [(spec.shape, spec.size, spec.free(instance).ravel())]
    if spec.detail is not None:
        R = np.hstack([R, spec.detail_lattice(instance).weights_matrix(points)])
        nets.append((spec.detail.shape, spec.detail.size, spec.detail.free().ravel()))
    A = R.T @ R
    base = np.trace(A) / len(A)
    T_class, T_detail = np.zeros_like(A), np.zeros_like(A)
    at = 0
    for shape, _, _ in nets:
        k = shape[0] * shape[1]
        L = second_differences(shape)
        if len(L):
            (T_detail if at else T_class)[at:at + k, at:at + k] = L.T @ L
        at += k
    rhs = R.T @ target
    free = np.concatenate([f for _, _, f in nets])  # pinned and detail-edge points stay
    best = None
    for smooth in (SMOOTH * SMOOTH_SCALE, 0.3, 1.0, 3.0, 10.0, 30.0):
        for detail_smooth in DETAIL_SMOOTH if len(nets) > 1 else (1.0,):
            T = T_class + detail_smooth * T_detail
            M = A + base * (RIDGE * np.eye(len(A)) + smooth * T)
            X = np.zeros_like(rhs)
            X[free] = np.linalg.solve(M[np.ix_(free, free)], rhs[free])
            D, Dd = _split(X, nets)
            if least_jacobian(spec, instance, D, Dd) >= margin:
                f = R @ X
                cos = (f * target).sum() / (np.linalg.norm(f) * np.linalg.norm(target) + 1e-12)
                if best is None or cos > best[0]:
                    best = (cos, D, Dd, smooth)
        if best is not None and len(nets) == 1:
            break  # one net: the least smoothing that keeps it fold-free, as author.py
    if best is not None:
        return best[1], best[2], best[3], 1.0
    scale = 1.0
    while least_jacobian(spec, instance, D * scale, None if Dd is None else Dd * scale) < margin:
        scale *= 0.9
    return D * scale, None if Dd is None else Dd * scale, smooth, scale


def _split(X, nets):
    """The stacked absolute solution as relative nets: the class lattice's, the detail's."""
    out, at = [], 0
    for shape, size, _ in nets:
        k = shape[0] * shape[1]
        out.append(X[at:at + k].reshape(shape + (2,)) / np.array(size))
        at += k
    return out[0], (out[1] if len(out) > 1 else None)


def least_jacobian(spec, instance, D, Dd=None, n=61) -> float:
    """The least Jacobian determinant of one action, sampled on an ``n x n`` grid of the
    class box (as ``author.min_jacobian``) and, with a detail lattice, of the detail box,
    where the two lattices move the points together."""
    from lianpu.au.lattices import InstanceMotion

    motion = InstanceMotion(spec, instance, D[None], None if Dd is None else Dd[None])
    return float(motion.jacobian_det(motion.grid(n), np.ones(1)).min())


def fitted_motion(spec, instance, D, points, Dd=None) -> np.ndarray:
    """The motion of one action at ``points`` ``(n, 2)``: class lattice plus detail."""
    from lianpu.au.lattices import InstanceMotion

    detail = None if Dd is None or spec.detail is None else Dd[None]
    return InstanceMotion(spec, instance, D[None], detail).motion(points)[0]


def mirror_points(p: np.ndarray) -> np.ndarray:
    return p * (-1.0, 1.0) + (1000.0, 0.0)


def run_fit(write: bool = True) -> dict:
    from author import fmt_matrix

    import lianpu
    from lianpu.au.aubank import AUBank, read_catalogue, mirror_displacement
    from lianpu.au.lattices import load_lattices

    front = load_front()
    canvas = lianpu.PatternBank().canvas
    reg = register(front, dict(canvas.landmarks))
    sampler = Sampler(front, reg["warp"])
    bank = lianpu.PatternBank()
    specs = load_lattices(ROOT / "au_bank" / "lattices.toml")
    cat = read_catalogue(ROOT / "au_bank" / "action_units.toml")
    points = class_points(bank, specs)
    bary = {k: sampler.weights(q) for k, q in points.items()}
    bary_m = {k: sampler.weights(mirror_points(q)) for k, q in points.items()}
    measured: dict[str, np.ndarray] = {}
    actions: dict[str, list] = {}
    summary = []
    for name, (region, weights) in RECIPES.items():
        au = cat[name]
        gain = GAINS[region]
        F = sampler.canvas_field(shape_field(front, weights))
        acts = []
        for (cls, inst), q in points.items():
            spec = specs[cls]
            if au.side == "R" and inst == "left":
                continue
            if au.side == "C" and inst == "left":
                continue  # mirrored from the right instance
            m = sampler.sample(F, q, bary[(cls, inst)])
            if au.side == "C":  # exactly symmetric: the mean with the mirror image
                mm = sampler.sample(F, q, bary_m[(cls, inst)]) * (-1.0, 1.0)
                m = 0.5 * (m + mm)
            if gain * np.hypot(*m.T).max() < MIN_MOTION:
                continue
            D, Dd, smooth, scale = fit_lattice(spec, inst, q, gain * m)
            if au.side == "C" and spec.side == "centre":
                D = 0.5 * (D + mirror_displacement(D))
                Dd = None if Dd is None else 0.5 * (Dd + mirror_displacement(Dd))
            f = fitted_motion(spec, inst, D, q, Dd)
            t = gain * m
            cos = float((f * t).sum() / (np.linalg.norm(f) * np.linalg.norm(t) + 1e-12))
            summary.append((name, cls, inst, gain * np.hypot(*m.T).max(), cos, smooth, scale))
            measured[f"field/{name}/{cls}/{inst}"] = m.astype(np.float16)
            acts.append((cls, inst if (au.side == "C" and spec.side == "right") else None, D, Dd,
                         f"fitted: FaceKit {' + '.join(f'{w:g} {s}' for s, w in weights.items())}"
                         f", opera gain {gain:g} ({region})" +
                         (f", scaled by {scale:.2f} to stay fold-free" if scale < 1 else "")))
        actions[name] = acts
    for name, cls, inst, peak, cos, smooth, scale in summary:
        print(f"{name:6s} {cls:13s} {inst:6s} peak {peak:6.1f}  cos {cos:.3f}  smooth "
              f"{smooth:g}" +
              (f"  scaled {scale:.2f}" if scale < 1 else ""), file=sys.stderr)
    if write:
        _write(actions, cat, specs, points, measured, reg, fmt_matrix)
        AUBank(ROOT / "au_bank", pattern_bank=bank)  # what was written loads
    return dict(reg=reg, summary=summary)


def hand_authored(name, cat, specs, points, folder):
    """Write one hand-authored AU's file: author.py's pulls, fitted on the current lattices
    (the loop of ``author.main`` for one AU), marked as not fitted.
    """
    import author

    from lianpu.au.aubank import mirror_displacement

    for table, symmetric in ((author.R_AUS, False), (author.C_AUS, True),
                             (author.GAZE, False)):
        if name in table:
            break
    else:
        raise SystemExit(f"{name}: not one of author.py's AUs")
    pulls, classes = table[name]
    field = author.field_of(pulls, symmetric)
    acts = []
    for cls in (c for c in specs if c in classes):
        spec = specs[cls]
        D = author.fit_fold_free(spec, spec.instances[0], field, points[cls])
        if cat[name].side == "C" and spec.side == "centre":
            D = 0.5 * (D + mirror_displacement(D))
        acts.append((cls, None, D))
        if table is author.GAZE and spec.side == "right":
            acts.append((cls, "left", author.fit_fold_free(spec, "left", field, points[cls])))
    author.write(name, cat[name], acts, folder)
    path = folder / f"{name}.toml"
    path.write_text(f"# Hand-authored (au_bank/authoring/author.py), not fitted: {HAND[name]}.\n"
                    + path.read_text(encoding="utf-8"), encoding="utf-8")


def _write(actions, cat, specs, points, measured, reg, fmt_matrix):
    folder = ROOT / "au_bank" / "actions"
    for name, acts in actions.items():
        au = cat[name]
        where = {"R": "the subject's right", "C": "midline"}[au.side]
        lines = [f"# {name} {au.facs_name} ({where}): {au.muscle}.",
                 "# Fitted to the ICT FaceKit's measured face (USC ICT, MIT licence) by",
                 "# au_bank/authoring/fit_facekit.py: relative control-point displacements",
                 "# d = (dx / W, dy / H) (Cai & Yu eq. 3) on each class lattice of",
                 "# au_bank/lattices.toml, l+1 rows (i along x) of m+1 numbers (j along y, down).",
                 "# Fidelity: au_bank/FIT.md (`lianpu au-bank fit --report`).",
                 f'au = "{name}"', ""]
        for cls, inst, D, Dd, note in acts:
            lines += ["[[action]]", f'class = "{cls}"']
            if inst is not None:
                lines.append(f'instance = "{inst}"')
            lines += [f'note = "{note}"', f"dx = {fmt_matrix(D[..., 0])}",
                      f"dy = {fmt_matrix(D[..., 1])}"]
            if Dd is not None and np.any(np.abs(Dd) >= 5e-6):
                lines += [f"detail_dx = {fmt_matrix(Dd[..., 0])}",
                          f"detail_dy = {fmt_matrix(Dd[..., 1])}"]
            lines.append("")
        (folder / f"{name}.toml").write_text("\n".join(lines), encoding="utf-8")
    import lianpu

    bank = lianpu.PatternBank()
    pattern_points = {c: bound_polylines(bank, c, spec) for c, spec in specs.items()}
    for name in HAND:
        hand_authored(name, cat, specs, pattern_points, folder)
    out = ROOT / "au_bank" / "fit"
    out.mkdir(exist_ok=True)
    arrays = {f"points/{c}/{i}": q.astype(np.float32) for (c, i), q in points.items()}
    np.savez_compressed(out / "measured.npz", **arrays, **measured)
    lines = ["# The fit of the AU bank to the ICT FaceKit (USC Institute for Creative Technologies,",
             "# MIT licence: au_bank/authoring/facekit/LICENSE), written by",
             "# au_bank/authoring/fit_facekit.py. Read by `lianpu au-bank fit --report`.",
             "# [gains]: opera gain per region (stage motion / measured motion).",
             "# [fitted.<AU>]: region and FaceKit shapes with weights; [hand.<AU>]: why not fitted.",
             "# [registration]: residual per landmark, canvas units (similarity alone, thin-plate",
             "# warp, thin-plate warp fitted without that landmark).",
             "", "[gains]"]
    lines += [f"{k} = {v:g}" for k, v in GAINS.items()]
    lines.append("")
    for name, (region, weights) in RECIPES.items():
        shapes = ", ".join(f'{s} = {w:g}' for s, w in weights.items())
        lines += [f"[fitted.{name}]", f'region = "{region}"', f"shapes = {{ {shapes} }}", ""]
    for name, why in HAND.items():
        lines += [f"[hand.{name}]", f'why = "{why}"', ""]
    lines += ["[registration]", f"tps_smooth = {TPS_SMOOTH:g}",
              f"min_relative_jacobian = {reg['min_det']:.3f}"]
    for k, n in enumerate(reg["names"]):
        lines.append(f"{n} = [{reg['similarity'][k]:.1f}, {reg['tps'][k]:.1f}, "
                     f"{reg['leave_one_out'][k]:.1f}]")
    (out / "fit.toml").write_text("\n".join(lines) + "\n", encoding="utf-8")


def quiver(aus: list[str], out: Path, every: int = 2) -> Path:
    """A figure per AU: the fitted lattice motion against ``gain * measured`` at the pattern
    points of every class instance it moves (from ``au_bank/fit/``), over the canvas.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    import lianpu
    from lianpu.au.fit import load_fit

    au_bank = lianpu.AUBank()
    doc, arrays = load_fit(au_bank.folder)
    outline = np.concatenate([lianpu.flatten_cubics(np.asarray(s), 1.0)[0]
                              for s in lianpu.PatternBank().canvas.outline])
    fig, axes = plt.subplots(1, len(aus), figsize=(4.2 * len(aus), 5.6), squeeze=False)
    for ax, name in zip(axes[0], aus, strict=True):
        gain = doc["gains"][doc["fitted"][name]["region"]]
        ax.plot(*outline.T, color="0.6", lw=0.8)
        for key, m in arrays.items():
            parts = key.split("/")
            if parts[0] != "field" or parts[1] != name:
                continue
            cls, inst = parts[2], parts[3]
            q = arrays[f"points/{cls}/{inst}"][::every]
            f = au_bank.motion(cls, inst, [name]).motion(q.astype(np.float64))[0]
            t = gain * m[::every]
            kw = dict(angles="xy", scale_units="xy", scale=1.0, width=0.004)
            ax.quiver(*q.T, *t.T, color="tab:blue", alpha=0.6, **kw)
            ax.quiver(*q.T, *f.T, color="tab:red", alpha=0.6, **kw)
        ax.set_xlim(0, 1000)
        ax.set_ylim(1250, 0)
        ax.set_aspect("equal")
        ax.set_title(f"{name}: measured x {gain:g} (blue), fitted (red)", fontsize=9)
        ax.set_xticks([])
        ax.set_yticks([])
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("step", choices=("extract", "register", "fit", "quiver"))
    ap.add_argument("--au", default="AU1R,AU5R,AU9R,AU12R",
                    help="quiver: the AUs, comma list")
    ap.add_argument("-o", "--out", type=Path, default=Path("fit-quiver.png"),
                    help="quiver: the figure")
    ap.add_argument("--facekit", type=Path, default=FACEKIT)
    ap.add_argument("--dry-run", action="store_true", help="fit: print, write nothing")
    a = ap.parse_args(argv)
    if a.step == "extract":
        extract(a.facekit)
    elif a.step == "register":
        import lianpu

        reg = register(load_front(), dict(lianpu.PatternBank().canvas.landmarks))
        for k, n in enumerate(reg["names"]):
            print(f"{n:18s} similarity {reg['similarity'][k]:6.1f}  tps {reg['tps'][k]:5.1f}  "
                  f"leave-one-out {reg['leave_one_out'][k]:5.1f}")
        rms = lambda r: float(np.sqrt((r ** 2).mean()))  # noqa: E731
        print(f"RMS: similarity {rms(reg['similarity']):.1f}, tps {rms(reg['tps']):.1f}, "
              f"leave-one-out {rms(reg['leave_one_out']):.1f}; least relative Jacobian "
              f"{reg['min_det']:.2f}")
    elif a.step == "quiver":
        print(quiver(a.au.split(","), a.out))
    else:
        run_fit(write=not a.dry_run)
    return 0


if __name__ == "__main__":
    sys.exit(main())
