"""The landmark-driven bitmap warps of ``lianpu compare``, each against the thin-plate spline.

One makeup, 关羽 guan_yu under "angry" at full intensity, its neutral raster 512 px wide
(512 x 640, 74 landmarks and 16 frame anchors; 256 px with ``--quick``): the time of
``warp(scene, expression, method)`` end to end (landmarks moved, the backward map, the
remap) for every landmark method, with the thin-plate spline (scikit-image) as the
baseline in the same process: ``ratio`` = tps time / method time. The scene is built and
every method run once before the clock, so ``arap``'s rest mesh and factorisation (built
once per scene) are not in its time. Target for the moving least squares and ARAP warps:
at most 1 s each at 512 px.
"""

import lianpu
from lianpu.au.expression import presets
from lianpu.comparison.bitmap import LANDMARK_METHODS, Scene, warp
from report import Row

SIZE = 512
QUICK_SIZE = 256
TARGET = 1.0  # s per MLS or ARAP warp at 512 px
NEW = ("mls_affine", "mls_similarity", "mls_rigid", "arap")


def landmark_warps(timer, quick):
    """Rows: the seconds of each landmark warp, with its speed-up over ``tps``."""
    size = QUICK_SIZE if quick else SIZE
    au_bank = lianpu.AUBank()
    scene = Scene(lianpu.PatternBank().makeup("guan_yu"), size, au_bank=au_bank)
    angry = presets(au_bank)["angry"]
    for method in LANDMARK_METHODS:  # warm: imports, the ARAP mesh
        warp(scene, angry, method)
    seconds = {m: timer.best(lambda m=m: warp(scene, angry, m)) for m in LANDMARK_METHODS}
    case = f"guan_yu angry, {size} px"
    return [
        Row("landmarks", f"{case}: {m}", seconds[m], "s", "tps", seconds["tps"] / seconds[m],
            ("<=", TARGET) if m in NEW and size == SIZE else None)
        for m in LANDMARK_METHODS
    ]
