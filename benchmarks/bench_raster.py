"""The compiled rasteriser ``lianpu._core.rasterize`` against cairo and the Python twin.

One full makeup, 关羽 guan_yu under "angry", as the polylines :mod:`lianpu.render.raster`
flattens (a hundredth of a pixel), at 256, 512, 1024 and 2048 px wide:

- against cairo (cairocffi) filling the same polylines into one ARGB32 surface at the
  same size: the time of ``rasterize`` (the arrays built before) over the time of cairo's
  fills (its paths built before the clock, as native ``cairo_path_t``; timed: clear the
  surface, then per fill append the path, set colour and rule, fill). Target: the ratio
  lianpu / cairo <= 1. Cairo antialiases by its own coverage estimate; ``rasterize``
  computes exact areas, and its layers are unions of their fills (cairo paints each fill
  on its own), so the work is comparable, not identical;
- against :func:`lianpu.render.raster.rasterize_makeup` with ``ss=16`` (16 x 16 samples,
  the NumPy twin) at 1024 px: the speed-up, target >= 100.
"""

import sys
from functools import partial
from pathlib import Path

import cairocffi
from cairocffi import cairo as cairo_lib

import lianpu
from lianpu._core import rasterize
from lianpu.render.raster import rasterize_makeup
from report import Row

# The drawing-to-arguments builder is the tests' (tests/makeup_drawing.py).
sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests"))
from makeup_drawing import makeup_drawing  # noqa: E402

SIZES = (256, 512, 1024, 2048)
CAIRO_TARGET = 1.0  # lianpu time / cairo time
TWIN_SIZE = 1024
TWIN_TARGET = 100.0  # speed-up over the Python twin


class CairoFills:
    """A drawing's fills as native cairo paths, and the surface they are filled into."""

    def __init__(self, d):
        self.surface = cairocffi.ImageSurface(cairocffi.FORMAT_ARGB32, d.width, d.height)
        self.context = cairocffi.Context(self.surface)
        self.context.set_antialias(cairocffi.ANTIALIAS_DEFAULT)
        self.fills = []
        ctx = self.context
        for layer, fills in enumerate(d.layer_fills):
            colour = d.colours[layer]
            for rings, rule in fills:
                ctx.new_path()
                for ring in rings:
                    ctx.move_to(*ring[0])
                    for x, y in ring[1:]:
                        ctx.line_to(x, y)
                    ctx.close_path()
                path = cairo_lib.cairo_copy_path(ctx._pointer)
                even = rule == "evenodd"
                self.fills.append((path, colour, cairocffi.FILL_RULE_EVEN_ODD if even
                                   else cairocffi.FILL_RULE_WINDING))
        ctx.new_path()

    def paint(self):
        """Clear the surface, then fill every path in order."""
        ctx = self.context
        ctx.set_operator(cairocffi.OPERATOR_CLEAR)
        ctx.paint()
        ctx.set_operator(cairocffi.OPERATOR_OVER)
        for path, colour, rule in self.fills:
            cairo_lib.cairo_append_path(ctx._pointer, path)
            ctx.set_source_rgba(*colour)
            ctx.set_fill_rule(rule)
            ctx.fill()

    def close(self):
        """Free the native paths."""
        for path, _, _ in self.fills:
            cairo_lib.cairo_path_destroy(path)
        self.fills = []


def raster(timer, quick):
    """Rows: lianpu / cairo per size, and the speed-up over the Python twin."""
    makeup = lianpu.MakeupRig(lianpu.PatternBank().makeup("guan_yu")).drawing(
        lianpu.preset("angry"))
    rows = []
    for size in (256, 1024) if quick else SIZES:
        d = makeup_drawing(makeup, size)
        cairo = CairoFills(d)
        try:
            ours, theirs = timer.best_pair(partial(rasterize, *d.arguments()), cairo.paint)
        finally:
            cairo.close()
        case = f"guan_yu angry {d.width}x{d.height} px, {len(d.points)} points"
        rows.append(Row("raster", case, ours * 1e3, "ms"))
        # What a user calls: the Drawing to an image, the arrays built on every call.
        whole = timer.best(partial(rasterize_makeup, makeup, size))
        rows.append(Row("raster", f"{case} rasterize_makeup (arrays included)", whole * 1e3,
                        "ms", "cairo fills", theirs / whole))
        rows.append(Row("raster_vs_cairo", case, ours / theirs, "x cairo time",
                        f"cairo {cairocffi.cairo_version_string()} fills", theirs / ours,
                        ("<=", CAIRO_TARGET)))
        if size == TWIN_SIZE:
            twin = timer.best(partial(rasterize_makeup, makeup, size, ss=16))
            rows.append(Row("raster_vs_twin", case, twin / ours, "x faster",
                            "the NumPy twin (rasterize_makeup ss=16)", twin / ours,
                            (">=", TWIN_TARGET)))
    return rows


CLIP_FRAMES = 100
CLIP_SIZE = 512
CLIP_TARGET = 4.0  # s, a 100-frame clip to MP4 at 512 px, end to end
THREADS_TARGET = 1.7  # frame rate on 2 threads over 1
CLIP_REPEATS = 3  # runs of the frames on 1 and on 2 threads, the best of each kept


def clip(timer, quick):
    """Rows: a 100-frame OpenFace clip to MP4 at 512 px (the encoder's share), and frames
    rendered on 2 threads against 1."""
    import os
    import tempfile
    import time
    from concurrent.futures import ThreadPoolExecutor

    del timer
    frames = 25 if quick else CLIP_FRAMES
    rig = lianpu.MakeupRig(lianpu.PatternBank().makeup("guan_yu"))
    track = lianpu.to_expressions(lianpu.read_au_file(lianpu.data.sample_track_file()))
    anim = lianpu.Animation.from_track(rig, track, video_fps=25)
    anim = lianpu.Animation(rig, anim.alpha[:frames], anim.fps)
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        anim.write_mp4(os.path.join(tmp, "clip.mp4"), size=CLIP_SIZE, progress=False)
        total = time.perf_counter() - t0

    def frame(k):
        return anim.frame(k, CLIP_SIZE)

    # The same frames' kernel calls alone, on their own arguments built beforehand: what
    # rendering frames on 2 threads would give if the rest of a frame (the rig, the
    # flattening, the arrays, all under the GIL) cost nothing. On this machine's two vCPUs
    # even the bare kernel scales by 1.2x to 2x from one minute to the next.
    kernel_args = [makeup_drawing(anim.drawing(k), CLIP_SIZE).arguments() for k in range(frames)]

    def kernel(args):
        return rasterize(*args)

    def on_one_thread(work, items):
        t0 = time.perf_counter()
        for item in items:
            work(item)
        return time.perf_counter() - t0

    def on_two_threads(pool, work, items):
        # Each result dropped as it is handed out, as the 1-thread loop and the export do:
        # kept in a list, the 100 frames (130 MB) would each need fresh pages, faulted in
        # at a few hundred a frame, which one thread reusing its memory never pays.
        t0 = time.perf_counter()
        for _ in pool.map(work, items):
            pass
        return time.perf_counter() - t0

    def on_a_fresh_pool():
        with ThreadPoolExecutor(2) as pool:
            return on_two_threads(pool, frame, range(frames))

    # The best of CLIP_REPEATS runs each, alternating, as the other rows take the best of
    # their samples (one run of 0.3 s swung from 1.06x to 1.57x between two invocations).
    # The rate on 2 threads is measured on a pool whose threads have rendered before, as
    # the 1-thread rate on a thread that has: a fresh pool also pays for starting its
    # threads and for their first frame's buffers, once per export (its own row).
    render = two = fresh = float("inf")
    bare_one = bare_two = float("inf")
    with ThreadPoolExecutor(2) as pool:
        list(pool.map(frame, range(4)))
        for _ in range(CLIP_REPEATS):
            render = min(render, on_one_thread(frame, range(frames)))
            two = min(two, on_two_threads(pool, frame, range(frames)))
            fresh = min(fresh, on_a_fresh_pool())
            bare_one = min(bare_one, on_one_thread(kernel, kernel_args))
            bare_two = min(bare_two, on_two_threads(pool, kernel, kernel_args))
    case = f"guan_yu, {frames} OpenFace frames at {CLIP_SIZE} px"
    return [
        Row("clip", f"{case} to MP4, end to end", total, "s",
            target=("<=", CLIP_TARGET * frames / CLIP_FRAMES)),
        Row("clip", f"{case}: the frames alone, rendered on 1 thread", render, "s"),
        Row("clip", f"{case}: the encoder's share (ffmpeg, the pipe; rendering on 2 threads "
            "overlaps it)", max(0.0, 1 - fresh / total), "of the time"),
        Row("clip", f"{case} rendered on 2 threads", render / two, "x 1 thread",
            "1 thread", render / two, (">=", THREADS_TARGET)),
        Row("clip", f"{case} rendered on 2 threads of a fresh pool (its start-up included)",
            render / fresh, "x 1 thread", "1 thread", render / fresh),
        Row("clip", f"{case}: their kernel calls alone (arguments built beforehand) on 2 threads",
            bare_one / bare_two, "x 1 thread", "1 thread", bare_one / bare_two),
        Row("clip", f"{case}: the frames' rate on 2 threads over their bare kernel calls' rate",
            (render / two) / (bare_one / bare_two), "of the kernel's scaling"),
    ]


COMPARE_TARGET = 0.10  # the render stage's share of a comparison job


def compare_stages(timer, quick):
    """Rows: the time of each stage of one ``lianpu compare`` job (guan_yu angry at full
    intensity, 256 px, every bitmap method, zooms 1, 4 and 8 as the defaults), from the
    job's own timings; the render stage's share of the job, target <= 10 %."""
    from lianpu.comparison.bitmap import METHODS
    from lianpu.comparison.sweep import DEFAULT_ZOOMS, run_job

    del timer
    zooms = (1, 4) if quick else DEFAULT_ZOOMS
    run_job("guan_yu", "angry", 1.0, 256, METHODS, zooms)  # the scene and the rig, once
    best = None
    for _ in range(1 if quick else 3):
        rows = run_job("guan_yu", "angry", 1.0, 256, METHODS, zooms)["rows"]
        render = rows[0]["render_seconds"]
        warp = sum(r["seconds"] for r in rows if r["zoom"] == zooms[0])
        metrics = sum(r["metrics_seconds"] for r in rows)
        total = render + warp + metrics
        if best is None or total < best[-1]:
            best = (render, warp, metrics, total)
    render, warp, metrics, total = best
    case = f"guan_yu angry 256 px, {len(METHODS)} methods, zooms {zooms}"
    return [
        Row("compare", f"{case}: one job", total, "s"),
        Row("compare", f"{case}: render (deform + every ground truth)", render, "s"),
        Row("compare", f"{case}: warps", warp, "s"),
        Row("compare", f"{case}: metrics", metrics, "s"),
        Row("compare", f"{case}: the render stage's share", render / total, "of the job",
            target=("<=", COMPARE_TARGET)),
    ]
