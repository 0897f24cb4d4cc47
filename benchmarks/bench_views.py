"""What a user waits for: one slider move in the editor, one animation frame, one bitmap warp.

``editor``: one AU slider move on a full makeup through :class:`lianpu.editor.model.EditorModel`
(``set_au`` then ``svg``: the rig's one core call and the SVG text), at the live view's
settings and at the exact ones, on the bundled guan_yu and on the makeup with the most
points; against :func:`lianpu.express` of the same expression (its rig bound and cached, so
the deformed Drawing alone, no SVG text): what the SVG costs on top of the deformation.

``render``: one frame of an animation (:meth:`lianpu.Animation.frame`, the compiled
exact-area rasteriser) at 256 and 512 px, and the whole per-frame cost of a GIF and an MP4
export (render, quantise or pipe, encode) over a short clip; against the same frame through
:func:`lianpu.render.raster.rasterize_makeup` with ``ss=4`` (the sampling twin).

``warp``: the FFD bitmap warp of a 1024 x 1024 RGB image end to end (``inverse_map`` then
``cv2.remap``, bilinear), against scikit-image's ``warp`` with the same coordinate map
(``order=1``) and against the inverse map computed per pixel by Newton.
"""

import tempfile
from functools import partial
from pathlib import Path

import cv2
import numpy as np
from skimage.transform import warp as skimage_warp

import bench_inverse
from fixtures import rng
from lianpu import Animation, Lattice, PatternBank, express
from lianpu.editor.model import LIVE_PRECISION, LIVE_TOL, EditorModel
from lianpu.render.raster import rasterize_makeup
from lianpu.rig.express import MakeupRig
from report import Row

EDITOR_TARGET = 30.0  # ms, one slider update (deform + SVG)
WARP_TARGET = 10.0  # ms, FFD bitmap warp of 1024 x 1024 end to end
CLIP_FRAMES = 24


def _largest(bank):
    """The id of the bank's makeup with the most bound points."""
    return max(bank.makeup_ids(), key=lambda m: MakeupRig(bank.makeup(m), tol=LIVE_TOL).rig.size)


def editor(timer, quick):
    """Rows of one slider update on two full makeups."""
    bank = PatternBank()
    rows = []
    for makeup in ("guan_yu",) if quick else ("guan_yu", _largest(bank)):
        model = EditorModel(makeup, preset="angry")
        values = iter(np.tile([0.2, 0.7], 100_000))

        def live(model=model, values=values):
            model.set_au("AU4R", next(values))
            return model.svg(precision=LIVE_PRECISION, tol=LIVE_TOL)

        def exact(model=model, values=values):
            model.set_au("AU4R", next(values))
            return model.svg()

        live(), exact()  # bind both tolerances once, as the editor does on its first draw
        t_live, t_exact = timer.best(live), timer.best(exact)
        neutral = bank.makeup(makeup)
        t_express = timer.best(lambda neutral=neutral, model=model: express(
            neutral, model.expression()))
        points = model.rig(LIVE_TOL).rig.size
        case = f"{makeup} {points} pts AU4R slider"
        rows += [
            Row("editor", f"{case} live (tol {LIVE_TOL}, {LIVE_PRECISION} decimals)",
                t_live * 1e3, "ms", "express() warm (no SVG)", t_express / t_live,
                ("<=", EDITOR_TARGET)),
            Row("editor", f"{case} exact (tol 0.1, round-trip floats)", t_exact * 1e3, "ms",
                "express() warm (no SVG)", t_express / t_exact, ("<=", EDITOR_TARGET)),
        ]
    return rows


def render(timer, quick):
    """Rows of one animation frame, rendered and exported."""
    rig = MakeupRig(PatternBank().makeup("guan_yu"))
    anim = Animation.from_keyframes(rig, [(0, "neutral"), (1, "happy"), (2, "angry")], fps=12)
    rows = []
    for size in (256,) if quick else (256, 512):
        drawing = anim.drawing(len(anim) // 2)
        t_frame = timer.best(partial(anim.frame, len(anim) // 2, size))
        t_reference = timer.best(partial(rasterize_makeup, drawing, size, ss=4))
        rows.append(Row("render", f"guan_yu frame {size} px (exact area)", t_frame * 1e3, "ms",
                        "the sampling twin (ss 4)", t_reference / t_frame))
    clip = Animation(rig, anim.alpha[:CLIP_FRAMES], anim.fps)
    with tempfile.TemporaryDirectory() as folder:
        for suffix in (".gif", ".mp4"):
            k = iter(range(10_000))

            def export(suffix=suffix, k=k):
                return clip.write(Path(folder) / f"clip{next(k)}{suffix}", size=256)

            t = timer.best(export) / len(clip)
            rows.append(Row("render", f"guan_yu {suffix[1:].upper()} export 256 px, per frame "
                            f"({len(clip)} frames)", t * 1e3, "ms"))
    return rows


def warp(timer, quick):
    """Rows of the FFD bitmap warp of 1024 x 1024, end to end."""
    del quick
    gen = rng("warp")
    lattice = Lattice(bench_inverse.BOX, (3, 3))  # 4 x 4, as the inverse_map rows
    dP = bench_inverse.fold_free_dP(lattice, gen)
    image = gen.integers(0, 256, bench_inverse.SHAPE + (3,), dtype=np.uint8)
    rect = bench_inverse.BOX

    def ffd_warp():
        map_x, map_y = lattice.inverse_map(bench_inverse.SHAPE, dP, rect=rect)
        return cv2.remap(image, map_x, map_y, cv2.INTER_LINEAR)

    map_x, map_y = lattice.inverse_map(bench_inverse.SHAPE, dP, rect=rect)
    t_warp = timer.best(ffd_warp)
    coords = np.stack([map_y, map_x]).astype(np.float64)
    as_float = image.astype(np.float64) / 255.0
    t_skimage = timer.best(lambda: np.stack([skimage_warp(as_float[..., c], coords, order=1)
                                             for c in range(3)], axis=-1))
    case = "4x4 1024x1024 RGB u8 inverse_map + cv2.remap (bilinear)"
    return [
        Row("warp", case, t_warp * 1e3, "ms", "skimage.transform.warp, same map, order 1",
            t_skimage / t_warp, ("<=", WARP_TARGET)),
    ]
