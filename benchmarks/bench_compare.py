"""One ``lianpu compare --report`` job, stage by stage, against the former code paths.

The job of issue 18: 关羽 guan_yu under "angry" at full intensity, 512 px (256 px with
``--quick``), every bitmap method and :data:`lianpu.comparison.vector.VECTOR_METHODS`, zooms
1 and 4. Each stage is timed with the package's present code and with the former code path
(``compare_baseline.py``: scikit-image's PSNR, SSIM, ``find_contours``, thin-plate spline and
piecewise-affine transforms with ``skimage.transform.warp``, NVIDIA's ``flip-evaluator``,
the backward map rebuilt by each resampling method) in the same process; ``ratio`` =
former time / present time.

Stages: one measured row (``measure`` with and without FLIP, the bilinear warp against the
truth; targets <= 0.25 s and <= 0.12 s at 512 px), its parts (PSNR, SSIM, the outline
metrics of every region, FLIP), the truth's :class:`~lianpu.comparison.metrics.Reference`, the
four resampling warps of one expression, ``tps``, ``piecewise_affine``, the 15 warps of the
job together (target <= 2.5 s at 512 px) and the whole ``run_job`` (seconds on one core; the
issue's 30 minutes on 2 cores for 320 jobs allow 11.25 s). The present and former results
are checked against each other before they are timed; how much the outline metrics moved
(the former points repeated the first vertex of every closed contour) is reported too.
"""

import math
import time
from functools import partial

import cv2
import numpy as np

import compare_baseline as old
import lianpu
from lianpu.au.expression import parse_expression
from lianpu.comparison import bitmap, metrics
from lianpu.comparison.bitmap import METHODS, RESAMPLE_METHODS, Scene, warp
from lianpu.comparison.metrics import Reference, measure, palette_rgb
from lianpu.comparison.vector import VECTOR_METHODS, VectorMakeup
from lianpu.render.raster import rasterize_makeup
from report import Row

MAKEUP, EXPRESSION, INTENSITY = "guan_yu", "angry", 1.0
SIZE, QUICK_SIZE = 512, 256
ZOOMS = (1, 4)
#: Seconds per job on one core: 320 jobs in 30 minutes on 2 cores.
JOB_TARGET = 30 * 60 * 2 / 320
ROW_TARGET, ROW_TARGET_NO_FLIP, WARPS_TARGET = 0.25, 0.12, 2.5


def _fresh(scene):
    scene._last_map = None  # the next resampling warp builds its backward map


def _old_warp(scene, expression, method):
    if method in RESAMPLE_METHODS:
        return old.resample(scene, expression, method)
    if method in ("tps", "piecewise_affine"):
        return old.tps_or_affine(scene, expression, method)
    return warp(scene, expression, method)


def _check(new, former, what, grey=3, share=1e-3):
    d = np.abs(new.astype(int) - former.astype(int)).max(axis=2)
    if not (d.max() <= grey and np.mean(d > 1) <= share):
        raise AssertionError(f"{what}: max |present - former| = {d.max()}, "
                             f"{np.mean(d > 1):.2%} of pixels off by more than 1")


def _job(methods, zooms, size):
    from lianpu.comparison.sweep import run_job

    t0 = time.process_time()
    run_job(MAKEUP, EXPRESSION, INTENSITY, size, methods, zooms)
    return time.process_time() - t0


def _old_measure(truth, image, palette, ref, *, flip=True):
    # The former measure always computed FLIP: the jobs compared measure it on every row.
    if not flip:
        raise ValueError("the former code path cannot leave FLIP out")
    return old.measure(truth, image, palette, ref)


def _former_job(methods, zooms, size):
    saved = metrics.measure, metrics.Reference, bitmap.warp
    metrics.measure = _old_measure
    metrics.Reference, bitmap.warp = old.OldReference, _old_warp
    try:
        return _job(methods, zooms, size)
    finally:
        metrics.measure, metrics.Reference, bitmap.warp = saved


def compare(timer, quick):
    """Rows: each stage's seconds, present against former; the job's seconds per core."""
    cv2.setNumThreads(1)
    size = QUICK_SIZE if quick else SIZE
    full = size == SIZE
    ab = lianpu.AUBank()
    scene = Scene(lianpu.PatternBank().makeup(MAKEUP), size, au_bank=ab)
    expr = parse_expression(EXPRESSION, ab, INTENSITY)
    truth = rasterize_makeup(scene.rig.drawing(expr), size, background=scene.background)[..., :3]
    palette = palette_rgb(list(dict.fromkeys([scene.background, *scene.rig.layout.fills])))
    image = warp(scene, expr, "bilinear")
    ref, ref_old = Reference(truth, palette), old.OldReference(truth, palette)
    case = f"{MAKEUP} {EXPRESSION} {size} px"
    rows = []

    def row(what, fn, former, unit="s", target=None, baseline="former code path"):
        t = timer.best(fn)
        t_old = timer.best(former) if former is not None else None
        rows.append(Row("compare", f"{case}: {what}", t, unit,
                        baseline if former is not None else "",
                        None if t_old is None else t_old / t,
                        target if full else None))
        return t

    # The metrics of one row, after checking them against the former ones.
    got, _ = measure(truth, image, palette, ref)
    was, _ = old.measure(truth, image, palette, ref_old)
    for key in ("psnr", "ssim", "flip", "off_palette"):
        tol = 2e-4 if key == "flip" else 1e-9  # flip-evaluator computes in float32
        if not math.isclose(got[key], was[key], rel_tol=tol, abs_tol=1e-12):
            raise AssertionError(f"measure {key}: {got[key]} against {was[key]}")
    # The outline distances are now to the other line itself, not to its samples 0.25 px
    # apart: the same or shorter, by at most half the spacing.
    gap = was["contour_hausdorff"] - got["contour_hausdorff"]
    if not -1e-9 <= gap <= 0.125 + 1e-9:
        raise AssertionError(f"measure contour_hausdorff: {got['contour_hausdorff']} against "
                             f"{was['contour_hausdorff']}")
    row("measure, one row", partial(measure, truth, image, palette, ref),
        partial(old.measure, truth, image, palette, ref_old), target=("<=", ROW_TARGET))
    row("measure, one row without FLIP",
        partial(measure, truth, image, palette, ref, flip=False),
        partial(old.measure, truth, image, palette, ref_old),
        target=("<=", ROW_TARGET_NO_FLIP))
    row("  PSNR", partial(metrics.psnr, truth, image), partial(old.psnr, truth, image))
    row("  SSIM", partial(metrics.ssim, truth, image), partial(old.ssim, truth, image))
    row("  FLIP, the truth's part kept", partial(metrics._flip, ref.flip_image, image),
        partial(old.flip, truth, image), baseline="flip-evaluator")
    row("  FLIP of two images", partial(metrics.flip, truth, image),
        partial(old.flip, truth, image), baseline="flip-evaluator")
    mb = metrics.memberships(image, palette)
    ks = [k for k, *_ in ref.regions]

    def outlines_new():
        for k in ks:
            line, _ = metrics._outline(mb[k])
            metrics._edge_width(np.count_nonzero((mb[k] > 0.1) & (mb[k] < 0.9)), line.length)

    def outlines_old():
        for k in ks:
            old.contour_points(mb[k])
            old.edge_width(mb[k])

    row(f"  outline points, lengths and edge widths of {len(ks)} regions", outlines_new,
        outlines_old)
    row("  memberships", partial(metrics.memberships, image, palette), None)
    row("Reference of the truth", partial(Reference, truth, palette),
        partial(old.OldReference, truth, palette))

    # How far the outline metrics moved, over the bitmap methods' images.
    shift = 0.0
    for method in METHODS:
        img = warp(scene, expr, method)
        a = measure(truth, img, palette, ref, flip=False)[0]["contour_mean"]
        b = old.measure(truth, img, palette, ref_old)[0]["contour_mean"]
        shift = max(shift, abs(a - b) / b)
    rows.append(Row("compare", f"{case}: contour_mean, largest relative change over the "
                               f"{len(METHODS)} bitmap methods", shift, "of the value"))

    # Warps.
    _check(warp(scene, expr, "piecewise_affine"),
           old.tps_or_affine(scene, expr, "piecewise_affine"), "piecewise_affine")
    _check_tps(scene, expr)

    def resampled_new():
        _fresh(scene)
        for m in RESAMPLE_METHODS:
            warp(scene, expr, m)

    def resampled_old():
        for m in RESAMPLE_METHODS:
            old.resample(scene, expr, m)

    for m in RESAMPLE_METHODS:
        _fresh(scene)
        if not np.array_equal(warp(scene, expr, m), old.resample(scene, expr, m)):
            raise AssertionError(f"{m}: the kept backward map changed the image")
    row("the 4 resampling warps of one expression", resampled_new, resampled_old)
    row("tps warp", partial(warp, scene, expr, "tps"),
        partial(old.tps_or_affine, scene, expr, "tps"))
    row("piecewise_affine warp", partial(warp, scene, expr, "piecewise_affine"),
        partial(old.tps_or_affine, scene, expr, "piecewise_affine"))
    vm = VectorMakeup(scene.rig)
    for m in VECTOR_METHODS:
        vm.prepare(m)

    def all_warps(warp_fn):
        _fresh(scene)
        for m in METHODS:
            warp_fn(scene, expr, m)
        for m in VECTOR_METHODS:
            rasterize_makeup(vm.drawing(m, expr)[0], size, background=scene.background)

    warp(scene, expr, "arap")  # the rest mesh, once per scene
    row(f"the {len(METHODS) + len(VECTOR_METHODS)} warps of a job", partial(all_warps, warp),
        partial(all_warps, _old_warp), target=("<=", WARPS_TARGET))

    # The whole job on one core (CPU seconds, the scene built before).
    methods = METHODS + VECTOR_METHODS
    _job(methods, ZOOMS, size)
    t = min(_job(methods, ZOOMS, size) for _ in range(1 if quick else 2))
    t_old = _former_job(methods, ZOOMS, size)
    rows.append(Row("compare", f"{case}: one job, {len(methods)} methods, zooms {ZOOMS}, "
                               "FLIP on every row", t, "s/core", "former code path", t_old / t,
                    ("<=", JOB_TARGET) if full else None))
    return rows


def _check_tps(scene, expr):
    """The present tps warp: checked against scikit-image's sampling of the same spline."""
    from skimage.transform import warp as sk_warp

    from lianpu.comparison.landmark_maps import ThinPlateSpline

    src, dst = bitmap._landmark_pixels(scene, expr)
    out = sk_warp(scene.image, ThinPlateSpline(dst, src), order=1, mode="edge",
                  preserve_range=True)
    _check(warp(scene, expr, "tps"), np.clip(np.rint(out), 0, 255).astype(np.uint8),
           "tps against skimage.transform.warp of the same spline")
