"""Bitmap baselines: the makeup rasterised neutral, then its *pixels* warped.

Two families, both aiming at exactly the expression lianpu deforms in vector space:

1. **Same deformation, resampled** (``nearest``, ``bilinear``, ``bicubic``, ``lanczos``).
   The neutral raster is warped by the expression's own FFD through one backward map and
   ``cv2.remap``; only resampling differs from the vector result.
2. **Landmark-driven whole-image warps** (``tps``, ``piecewise_affine``, ``field_remap``,
   ``mls_affine``, ``mls_similarity``, ``mls_rigid``, ``arap``), as morphing and puppet tools
   do: facial feature points (the canvas landmarks, both sides, and points along the face
   outline) are moved by the same vector deformation, then a thin-plate spline or a
   piecewise-affine mesh (:mod:`lianpu.comparison.landmark_maps`, both exact per pixel),
   OpenCV's remap of a dense field (the spline evaluated every 8 px and upsampled
   bicubically), moving least squares (:mod:`lianpu.comparison.mls`, exact per pixel) or an
   as-rigid-as-possible mesh (:mod:`lianpu.comparison.arap`) warps the image, every one by
   a backward map and bilinear ``cv2.remap`` with the edge pixels repeated outside the
   image. All of them but ``arap`` hold the image frame fixed by the same 16 anchor points
   just outside it; ``arap`` fixes the frame's four corners and lets the mesh's frame edges
   follow the landmarks.

One backward map for several lattices. An expression moves every class instance's lattice
on its own (a brow, each eye socket, the face field, ...), and the lattices overlap. The
vector result paints the deformed patterns in order, so a target pixel ``q`` shows the
*topmost* pattern whose deformed region covers it. The backward map inverts that piecewise
map per pixel: walking the painted patterns from the top down, ``q`` takes its source from
the first pattern ``P`` (lattice ``k``) with a pre-image ``s = F_k^-1(q)`` (status not
``NONE``) at which ``P``'s neutral coverage is positive (bilinearly sampled, so an
antialiased rim counts); a pattern no expression moves uses the identity. A pixel no pattern
claims follows the face field lattice (identity outside its box). This is exact wherever one
pattern shows; across an antialiased rim between patterns on different lattices the pixel's
blend is sampled with the upper pattern's inverse, the unavoidable error of any single map
(the under-layer's share of that pixel comes from a slightly different place). What no
single map over a flat bitmap can do is show what the neutral raster hid: where a pattern
moves off another (a pupil inside the eye white, lids, an opening mouth) the lower pattern's
source pixels show the upper pattern in the neutral raster, so the warp paints *ghosts* of
it, and a region the expression reveals (the mouth interior) is only stretched from the
sliver the neutral raster shows. These are the bitmap's real costs, not the map's. Lattices
whose displacements are all zero contribute the identity exactly, so the neutral expression
reproduces the raster bit for bit with ``nearest``.

Landmarks move by the same rule forwards: a landmark follows the topmost pattern covering
it in the neutral raster, else the field lattice. Pixel coordinates follow OpenCV and
scikit-image: pixel ``(r, c)`` has its centre at ``(c, r)``, canvas point
``((c + 1/2) / s, (r + 1/2) / s)`` with ``s = size / 1000`` px per unit.
"""

from __future__ import annotations

import math

import cv2
import numpy as np

from lianpu._kernels import InverseStatus
from lianpu.au.aubank import AUBank
from lianpu.au.expression import Expression
from lianpu.bank.makeup import Makeup
from lianpu.bank.schema import CANVAS
from lianpu.comparison.arap import ArapMesh
from lianpu.comparison.landmark_maps import ThinPlateSpline, piecewise_affine_map
from lianpu.comparison.mls import mls_backward_map
from lianpu.errors import InputError
from lianpu.render.raster import image_shape, rasterize_makeup, shape_coverage
from lianpu.rig.bind import bound_instance
from lianpu.rig.express import MakeupRig

__all__ = [
    "LANDMARK_METHODS",
    "METHODS",
    "RESAMPLE_METHODS",
    "Scene",
    "warp",
]

#: Same-deformation resampling: method name -> OpenCV interpolation flag.
RESAMPLE_METHODS = {
    "nearest": cv2.INTER_NEAREST,
    "bilinear": cv2.INTER_LINEAR,
    "bicubic": cv2.INTER_CUBIC,
    "lanczos": cv2.INTER_LANCZOS4,
}
#: Landmark-driven whole-image warps.
LANDMARK_METHODS = ("tps", "piecewise_affine", "field_remap", "mls_affine", "mls_similarity",
                    "mls_rigid", "arap")
#: Every bitmap method, in table order.
METHODS = tuple(RESAMPLE_METHODS) + LANDMARK_METHODS

_RECT = (CANVAS[0], CANVAS[1], CANVAS[0] + CANVAS[2], CANVAS[1] + CANVAS[3])
_OUTLINE_SAMPLES = 24
_FIELD_STEP = 8  # px between the nodes of the dense field of ``field_remap``
_ARAP_CELLS = 24  # mesh cells across the image width of ``arap`` (about 42 canvas units)


class Scene:
    """A makeup rasterised neutral at one resolution, ready for bitmap warps.

    Parameters
    ----------
    makeup : Makeup
        The neutral makeup.
    size : int
        Image width, px (height ``round(1.25 size)``).
    au_bank : AUBank, optional
        The bundled bank by default.
    rig : MakeupRig, optional
        A rig of this makeup and bank, to share one binding.
    background : str, default "#ffffff"
        Opaque colour behind the face, so images are plain RGB.

    Attributes
    ----------
    image : ndarray of shape (rows, size, 3), uint8
        The neutral raster (the exact-area rasteriser).
    pieces : list of (tuple or None, ndarray)
        Painted patterns bottom first: ``(class, instance)`` of the lattice (None for a
        pattern nothing moves) and its neutral coverage ``(rows, size)`` float32.
    """

    def __init__(self, makeup: Makeup, size: int, *, au_bank: AUBank | None = None,
                 rig: MakeupRig | None = None, background: str = "#ffffff"):
        self.shape = image_shape(size)
        self.size = int(size)
        self.makeup = makeup
        self.rig = rig if rig is not None else MakeupRig(makeup, au_bank)
        self.au_bank = self.rig.au_bank
        self.background = background
        # The neutral raster is drawn from the rig's own polylines (the neutral expression),
        # so that the identity warp of it equals the ground truth of the neutral expression.
        neutral = self.rig.drawing(Expression())
        self.image = np.ascontiguousarray(
            rasterize_makeup(neutral, size, background=background)[..., :3])
        tol = 0.05 * CANVAS[2] / size
        self.pieces: list[tuple[tuple[str, str] | None, np.ndarray]] = []
        for part in makeup.parts(face=True):
            fills = [(shape.flatten(tol), shape.fill_rule) for shape in part.shapes]
            self.pieces.append((bound_instance(part.pattern, self.au_bank.lattices),
                                shape_coverage(fills, size)))
        rows, cols = self.shape
        self._arap: ArapMesh | None = None  # the rest mesh of ``arap``, built on first use
        # The last backward map and the displacements it was built for: a sweep resamples
        # one expression by four methods, and the map is most of each one's time.
        self._last_map: tuple[dict, tuple[np.ndarray, np.ndarray]] | None = None
        self._gx, self._gy = np.meshgrid(np.arange(cols, dtype=np.float32),
                                         np.arange(rows, dtype=np.float32))

    # -- the expression's lattices -----------------------------------------------------------
    def _motion(self, key):
        return self.rig.motions[key]

    def backward_map(self, expression: Expression) -> tuple[np.ndarray, np.ndarray]:
        """The one backward map of the expression's piecewise FFD (see the module notes).

        Parameters
        ----------
        expression : Expression
            The expression.

        Returns
        -------
        map_x, map_y : ndarray of shape (rows, size), float32
            Source pixel coordinates for ``cv2.remap``, new arrays on every call. The map
            of the last expression is kept: an expression with the same lattice
            displacements (equal arrays) reuses it.
        """
        dPs = self._displacements(expression)
        if self._last_map is not None and _same_displacements(self._last_map[0], dPs):
            return self._last_map[1][0].copy(), self._last_map[1][1].copy()
        map_x, map_y = self._build_backward_map(dPs)
        self._last_map = ({k: np.array(v, copy=True) for k, v in dPs.items()},
                          (map_x.copy(), map_y.copy()))
        return map_x, map_y

    def _displacements(self, expression: Expression) -> dict:
        """What the backward map is built from: every lattice's displacements.

        The class lattices' keyed by instance, the detail lattices' by
        ``(class, instance, "detail")``.
        """
        dPs: dict = self.rig.displacements(expression)
        dPs.update({(*key, "detail"): d
                    for key, d in self.rig.detail_displacements(expression).items()})
        return dPs

    def _build_backward_map(self, dPs: dict) -> tuple[np.ndarray, np.ndarray]:
        dPs = dict(dPs)
        maps: dict = {}

        def invert(lattice, dP):
            mx, my, st = lattice.inverse_map(self.shape, dP, rect=_RECT, return_status=True)
            return mx, my, np.asarray(st) != int(InverseStatus.NONE)

        def invert_detail(motion, dP, dPd):
            """The composite lattice's inverse where the source lies in its box.

            Solved over the pixels the box can reach (grown by its largest displacement).
            """
            lattice, dPc = motion.composite_displacement(dP, dPd)
            rows, cols = self.shape
            s = self.size / CANVAS[2]
            reach = float(np.abs(dPc).max()) + 1.0
            x0, y0, x1, y1 = lattice.box
            c0, r0 = max(0, int((x0 - reach) * s)), max(0, int((y0 - reach) * s))
            c1 = min(cols, int(np.ceil((x1 + reach) * s)))
            r1 = min(rows, int(np.ceil((y1 + reach) * s)))
            cx, cy, cvalid = self._gx.copy(), self._gy.copy(), np.zeros(self.shape, bool)
            if c1 > c0 and r1 > r0:
                mx, my, st = lattice.inverse_map((r1 - r0, c1 - c0), dPc,
                                                 rect=(c0 / s, r0 / s, c1 / s, r1 / s),
                                                 return_status=True)
                # the sub-image's own pixel coordinates; its source pixels in the box only
                cx[r0:r1, c0:c1], cy[r0:r1, c0:c1] = mx + c0, my + r0
                st = np.asarray(st)
                cvalid[r0:r1, c0:c1] = ((st == int(InverseStatus.INSIDE))
                                        | (st == int(InverseStatus.OVERLAP)))
            return cx, cy, cvalid

        def inverse(key):
            if key not in maps:
                dP, dPd = dPs[key], dPs.get((*key, "detail")) if key is not None else None
                if key is None or not (np.any(dP) or (dPd is not None and np.any(dPd))):
                    maps[key] = (self._gx, self._gy, None)
                elif dPd is None:
                    maps[key] = invert(self._motion(key).lattice, dP)
                else:  # the detail box's composite lattice where it is the inverse
                    motion = self._motion(key)
                    mx, my, valid = invert(motion.lattice, dP)
                    cx, cy, take = invert_detail(motion, dP, dPd)
                    maps[key] = (np.where(take, cx, mx), np.where(take, cy, my),
                                 valid | take)
            return maps[key]

        dPs[None] = np.zeros(1)
        map_x, map_y = self._gx.copy(), self._gy.copy()
        owned = np.zeros(self.shape, bool)
        for key, cov in reversed(self.pieces):
            mx, my, valid = inverse(key)
            c = cv2.remap(cov, mx, my, cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT,
                          borderValue=0)
            take = ~owned & (c > 0)
            if valid is not None:
                take &= valid
            map_x[take], map_y[take] = mx[take], my[take]
            owned |= take
        if ("field", "centre") in dPs:
            mx, my, valid = inverse(("field", "centre"))
            take = ~owned if valid is None else ~owned & valid
            map_x[take], map_y[take] = mx[take], my[take]
        return map_x, map_y

    # -- landmarks ---------------------------------------------------------------------------
    def landmarks(self) -> np.ndarray:
        """Neutral feature points: canvas landmarks and face-outline samples ``(K, 2)``."""
        canvas = self.makeup.canvas
        found = [] if canvas is None else [canvas.landmarks[k] for k in sorted(canvas.landmarks)]
        if canvas is not None and canvas.outline:
            from lianpu._kernels import flatten_cubics

            poly = flatten_cubics(np.asarray(canvas.outline[0]), 0.5)[0]
            step = max(1, len(poly) // _OUTLINE_SAMPLES)
            found.extend(map(tuple, poly[::step]))
        pts = np.asarray(found, dtype=np.float64).reshape(-1, 2)
        # Drop near-duplicates (crown and chin are outline points too): a spline through two
        # coincident points is singular.
        keep: list[int] = []
        for i, p in enumerate(pts):
            if all(np.hypot(*(p - pts[j])) > 2.0 for j in keep):
                keep.append(i)
        return pts[keep]

    def move_points(self, points, expression: Expression) -> np.ndarray:
        """Points moved by the expression's piecewise FFD (topmost covering pattern's lattice).

        Parameters
        ----------
        points : array-like of shape (K, 2)
            Neutral canvas points.
        expression : Expression
            The expression.

        Returns
        -------
        ndarray of shape (K, 2)
            Moved points, canvas units.
        """
        pts = np.asarray(points, dtype=np.float64).reshape(-1, 2)
        dPs = self.rig.displacements(expression)
        details = self.rig.detail_displacements(expression)
        s = self.size / CANVAS[2]
        rows, cols = self.shape
        c = np.clip(np.floor(pts[:, 0] * s).astype(int), 0, cols - 1)
        r = np.clip(np.floor(pts[:, 1] * s).astype(int), 0, rows - 1)
        owner: list = [("field", "centre") if ("field", "centre") in dPs else None] * len(pts)
        done = np.zeros(len(pts), bool)
        for key, cov in reversed(self.pieces):
            hit = ~done & (cov[r, c] > 0)
            for i in np.flatnonzero(hit):
                owner[i] = key
            done |= hit
        out = pts.copy()
        for key in set(owner) - {None}:
            idx = [i for i, k in enumerate(owner) if k == key]
            out[idx] = self._motion(key).deform(pts[idx], dPs[key], details.get(key))
        return out

    def pixel(self, points) -> np.ndarray:
        """Canvas points as pixel coordinates ``(x, y)`` (centres at integers)."""
        return np.asarray(points, dtype=np.float64) * (self.size / CANVAS[2]) - 0.5


def _same_displacements(a: dict, b: dict) -> bool:
    """Whether two expressions' lattice displacements are the same (keys and values)."""
    return a.keys() == b.keys() and all(np.array_equal(a[k], b[k]) for k in a)


def _anchors(shape) -> np.ndarray:
    rows, cols = shape
    xs = np.linspace(-1.0, cols, 5)
    ys = np.linspace(-1.0, rows, 5)
    border = [(x, y) for x in xs for y in (ys[0], ys[-1])] + \
        [(x, y) for y in ys[1:-1] for x in (xs[0], xs[-1])]
    return np.asarray(border, dtype=np.float64)


def _landmark_pixels(scene: Scene, expression: Expression, anchors: np.ndarray | None = None
                     ) -> tuple[np.ndarray, np.ndarray]:
    """Neutral and moved landmarks in pixels, each followed by the fixed anchors.

    The anchors are :func:`_anchors` (16 points around the frame) unless given.
    """
    src = scene.landmarks()
    dst = scene.move_points(src, expression)
    if anchors is None:
        anchors = _anchors(scene.shape)
    return (np.concatenate([scene.pixel(src), anchors]),
            np.concatenate([scene.pixel(dst), anchors]))


def _frame_corners(shape) -> np.ndarray:
    rows, cols = shape
    return np.array([(-1.0, -1.0), (cols, -1.0), (-1.0, rows), (cols, rows)])


def _arap_mesh(scene: Scene, neutral_px: np.ndarray) -> ArapMesh:
    # The rest mesh depends on the neutral landmarks only: one triangulation and
    # factorisation per scene, reused by every expression.
    if scene._arap is None:
        rows, cols = scene.shape
        scene._arap = ArapMesh(neutral_px, cols / _ARAP_CELLS, box=(-1.0, -1.0, cols, rows))
    return scene._arap


def _spline(scene: Scene, expression: Expression) -> ThinPlateSpline:
    """The thin-plate spline from the moved landmarks (and anchors) back to the neutral."""
    src_px, dst_px = _landmark_pixels(scene, expression)
    return ThinPlateSpline(dst_px, src_px)


def warp(scene: Scene, expression: Expression, method: str) -> np.ndarray:
    """The neutral raster warped to the expression by one bitmap method.

    Parameters
    ----------
    scene : Scene
        The neutral raster.
    expression : Expression
        The expression.
    method : str
        One of :data:`METHODS`.

    Returns
    -------
    ndarray of shape (rows, size, 3), uint8
        The warped image.

    Examples
    --------
    >>> scene = Scene(PatternBank().makeup("guan_yu"), 64)
    >>> warp(scene, preset("angry"), "bilinear").shape
    (80, 64, 3)
    """
    if method in RESAMPLE_METHODS:
        mx, my = scene.backward_map(expression)
        return cv2.remap(scene.image, mx, my, RESAMPLE_METHODS[method],
                         borderMode=cv2.BORDER_REPLICATE)
    if method == "field_remap":
        spline = _spline(scene, expression)
        rows, cols = scene.shape
        nr, nc = math.ceil(rows / _FIELD_STEP) + 1, math.ceil(cols / _FIELD_STEP) + 1
        gx, gy = np.meshgrid(np.arange(nc) * _FIELD_STEP, np.arange(nr) * _FIELD_STEP)
        coarse = spline(np.column_stack([gx.ravel(), gy.ravel()])).reshape(nr, nc, 2)
        # Bicubic spline upsampling of the coarse field, in float64 (OpenCV's own remap of
        # the coarse grid would quantise it to 1/32 of a node cell).
        from scipy.interpolate import RectBivariateSpline

        ys, xs = np.arange(nr) * float(_FIELD_STEP), np.arange(nc) * float(_FIELD_STEP)
        fine = [RectBivariateSpline(ys, xs, coarse[..., k])(np.arange(rows), np.arange(cols))
                .astype(np.float32) for k in (0, 1)]
        return cv2.remap(scene.image, fine[0], fine[1], cv2.INTER_LINEAR,
                         borderMode=cv2.BORDER_REPLICATE)
    if method in LANDMARK_METHODS:
        if method == "arap":
            # Only the frame's corners are fixed; the free frame edges let a landmark near
            # the border (the chin) move out without folding the mesh against an anchor.
            src_px, dst_px = _landmark_pixels(scene, expression, _frame_corners(scene.shape))
            mx, my = _arap_mesh(scene, src_px).backward_map(scene.shape, dst_px)
        elif method == "tps":
            mx, my = _spline(scene, expression).backward_map(scene.shape)
        else:
            src_px, dst_px = _landmark_pixels(scene, expression)
            if method == "piecewise_affine":
                mx, my = piecewise_affine_map(scene.shape, dst_px, src_px)
            else:
                mx, my = mls_backward_map(scene.shape, dst_px, src_px, method[4:])
        # Bilinear sampling, the edge pixels repeated outside the image (scikit-image's
        # order=1, mode="edge").
        return cv2.remap(scene.image, mx.astype(np.float32), my.astype(np.float32),
                         cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
    raise InputError(f"method: expected one of {list(METHODS)}, got {method!r}")
