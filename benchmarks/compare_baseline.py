"""The comparison's former metric and warp code paths, kept callable for ``bench_compare``.

These are the implementations the package used before the speed-up (issue 18), rewritten
here as plain functions over the package's public pieces: PSNR and SSIM through
scikit-image, the outline points and lengths through ``skimage.measure.find_contours``
(twice per region: the points, then ``edge_width``'s length), FLIP through NVIDIA's
``flip-evaluator`` (both images filtered anew on every row), the four resampling
methods each rebuilding the backward map, and the thin-plate spline and piecewise-affine
warps through scikit-image's transforms and ``skimage.transform.warp``.
"""

import math

import numpy as np
from scipy.spatial import cKDTree

from lianpu.comparison import metrics
from lianpu.comparison.bitmap import RESAMPLE_METHODS, _landmark_pixels

__all__ = ["OldReference", "contour_points", "edge_width", "flip", "measure", "psnr",
           "resample", "ssim", "tps_or_affine"]

STEP = 0.25


def psnr(a, b):
    """scikit-image's PSNR (inf for identical images)."""
    from skimage.metrics import peak_signal_noise_ratio

    if np.array_equal(a, b):
        return math.inf
    return float(peak_signal_noise_ratio(a, b, data_range=255))


def ssim(a, b):
    """scikit-image's SSIM, 7 x 7 window, data range 255, channel mean."""
    from skimage.metrics import structural_similarity

    return float(structural_similarity(a, b, data_range=255, channel_axis=2))


def flip(a, b):
    """Mean LDR-FLIP through NVIDIA's flip-evaluator package (2-D filters, float32)."""
    from flip_evaluator import evaluate

    ref = np.ascontiguousarray(a, dtype=np.float32) / np.float32(255)
    test = np.ascontiguousarray(b, dtype=np.float32) / np.float32(255)
    error, _, _ = evaluate(ref, test, "LDR", inputsRGB=True, applyMagma=False,
                           computeMeanError=False)
    return float(np.asarray(error, dtype=np.float32).mean(dtype=np.float64))


def contour_points(m):
    """find_contours at 0.5, each contour resampled every <= 0.25 px, and the length."""
    from skimage.measure import find_contours

    pts, total = [], 0.0
    for c in find_contours(m, 0.5):
        seg = np.diff(c, axis=0)
        length = np.hypot(seg[:, 0], seg[:, 1])
        total += float(length.sum())
        n = np.maximum(1, np.ceil(length / STEP).astype(np.int64))
        k = np.repeat(np.arange(len(seg)), n)
        t = (np.arange(k.size) - np.repeat(np.cumsum(n) - n, n)) / n[k]
        pts.append(c[k] + t[:, None] * seg[k])
        pts.append(c[-1:])
    return (np.concatenate(pts) if pts else np.zeros((0, 2))), total


def edge_width(m):
    """The band of (0.1, 0.9) per pixel of find_contours' outline length."""
    from skimage.measure import find_contours

    length = float(sum(np.hypot(*np.diff(c, axis=0).T).sum() for c in find_contours(m, 0.5)))
    return math.nan if length == 0 else float(((m > 0.1) & (m < 0.9)).sum() / length)


class OldReference:
    """The truth's part of :func:`measure`, as the package built it."""

    def __init__(self, truth, palette, members=None):
        # ``members``: the exact memberships the present sweep passes; the former code
        # derived them from the truth image, as below, so they are not used.
        del members
        self.truth = truth
        self.palette = np.asarray(palette, dtype=np.float64)
        self.pairs = metrics._neighbour_pairs(truth, self.palette)
        self.off_palette = metrics._off(truth, self.palette, self.pairs, 8.0)
        self.ambiguous = metrics.ambiguous_colours(self.palette)
        self.regions = []
        for k, m in enumerate(metrics.memberships(truth, self.palette)):
            if k in self.ambiguous:
                continue
            pts, length = contour_points(m)
            if length > 0:
                self.regions.append((k, pts, cKDTree(pts), length, edge_width(m)))


def measure(truth, image, palette, ref):
    """The former ``measure``: every metric, FLIP included, on the former code paths."""
    mb = metrics.memberships(image, ref.palette)
    regions = []
    for k, pa, tree, length, width_truth in ref.regions:
        pb, _ = contour_points(mb[k])
        if len(pb) == 0:
            mean, haus = math.nan, math.inf
        else:
            d = np.concatenate([tree.query(pb)[0], cKDTree(pb).query(pa)[0]])
            mean, haus = float(d.mean()), float(d.max())
        regions.append({"colour": k, "length": length, "edge_width": edge_width(mb[k]),
                        "edge_width_truth": width_truth, "contour_mean": mean,
                        "contour_hausdorff": haus})
    def weighted(key):
        vals = [(r[key], r["length"]) for r in regions if math.isfinite(r[key])]
        w = sum(n for _, n in vals)
        return sum(v * n for v, n in vals) / w if w else math.nan

    overall = {"psnr": psnr(truth, image), "ssim": ssim(truth, image),
               "flip": flip(truth, image),
               "off_palette": metrics._off(image, ref.palette, ref.pairs, 8.0),
               "off_palette_truth": ref.off_palette,
               "edge_width": weighted("edge_width"),
               "edge_width_truth": weighted("edge_width_truth"),
               "contour_mean": weighted("contour_mean"),
               "contour_hausdorff": max((r["contour_hausdorff"] for r in regions),
                                        default=0.0)}
    return overall, regions


def resample(scene, expression, method):
    """A resampling warp with the backward map built anew (no cache)."""
    import cv2

    mx, my = scene._build_backward_map(scene._displacements(expression))
    return cv2.remap(scene.image, mx, my, RESAMPLE_METHODS[method],
                     borderMode=cv2.BORDER_REPLICATE)


def tps_or_affine(scene, expression, method):
    """The ``tps`` or ``piecewise_affine`` warp through scikit-image."""
    from skimage.transform import PiecewiseAffineTransform, ThinPlateSplineTransform
    from skimage.transform import warp as sk_warp

    src_px, dst_px = _landmark_pixels(scene, expression)
    cls = ThinPlateSplineTransform if method == "tps" else PiecewiseAffineTransform
    tform = cls.from_estimate(dst_px, src_px)
    out = sk_warp(scene.image, tform, order=1, mode="edge", preserve_range=True)
    return np.clip(np.rint(out), 0, 255).astype(np.uint8)
