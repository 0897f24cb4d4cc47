"""Benchmarks of lianpu's compiled core, with ratios against baselines run alongside.

Usage::

    python benchmarks/run.py [--quick] [--out DIR] [--only NAME ...]

What is measured (one function per benchmark, registered in :data:`BENCHMARKS`):

deform
    ``Lattice.deform`` on N = 1e3..1e6 points (``--quick``: 1e4, 1e6), control-point grids
    2x2, 4x3, 4x4, 6x6, 8x8, plain and with random weights in [0.5, 2], with ``out=`` and
    allocating: M points/s against ``_reference.Lattice.deform``; at the largest N the
    rational path's cost relative to the plain one.
apply
    ``BoundPoints.apply`` (one frame) on the same grid against ``_reference``, and its
    effective bandwidth against ``np.copyto`` of a 256 MB array.
frames
    One ``apply`` of F = 1..1000 frames (4x3, N = 1e4) against F single-frame calls.
overhead
    Median microseconds per ``deform`` call on 10 and 1000 points.
flatten
    ``flatten_cubics`` on 2000 random and 470 adversarial cubics at tol 1, 0.25, 0.05:
    points/s, pieces against the optimal count and Wang's bound, error / tol.
inverse_map
    ``Lattice.inverse_map`` of a 1024 x 1024 image: ms, max error in pixels against the
    exact inverse, against the exact per-pixel route and against the warp (``cv2.remap``).
accumulate, rig
    ``accumulate`` of 50 AUs x 10 000 control points, every intensity nonzero and as many
    as the median preset; ``Rig.evaluate`` of a 12-class makeup-like rig for 1 and 1000
    frames against the same work composed in Python.
makeup
    End to end on the bundled guan_yu: ``MakeupRig.points`` for one expression (and its
    parts, and ``MakeupRig.drawing`` for information), and for a 1000-frame animation (its
    Python and core parts), against the NumPy twin and against one call per frame.
pipeline
    The user's path (``bench_pipeline.py``): warm ``express`` to a Drawing, ``preset`` on a
    held bank, the README's Expressions block, 100 tracker frames to Drawings; each against
    ``MakeupRig.points`` of the same work.
editor, render, warp
    One slider move in the editor (deform + SVG) against the deformation alone; one animation
    frame rendered, and exported to GIF and MP4, against the sampling twin at 4
    samples; the FFD bitmap warp of 1024 x 1024 end to end against scikit-image's ``warp``
    (``bench_views.py``).
raster
    ``lianpu._core.rasterize`` of guan_yu under "angry" at 256..2048 px against cairo's
    fills of the same polylines (ratio lianpu / cairo time, target <= 1), and at 1024 px
    against ``rasterize_makeup(..., ss=16)`` (the NumPy twin, target >= 100x), and the
    whole ``rasterize_makeup`` call (``bench_raster.py``).
clip
    A 100-frame OpenFace clip of guan_yu to MP4 at 512 px end to end (target <= 4 s), the
    encoder's share, and frames rendered on 2 threads against 1 (target >= 1.7x), beside
    the same frames' bare kernel calls on 2 threads against 1 (what this machine's two
    cores give the kernel at that minute) and the frames' share of that.
landmarks
    Every landmark-driven bitmap warp of ``lianpu compare`` (guan_yu angry, 512 px) against
    the thin-plate spline: moving least squares and ARAP at most 1 s each
    (``bench_landmarks.py``).
vector
    The comparison's vector shortcuts (``vector_points@TOL``, ``vector_controls``) per
    frame against ``MakeupRig``, and their deviation from the exact curves at 512 px on
    three makeups (``bench_vector.py``).
cubic_fit
    Cubic output of guan_yu under "angry" at tol 0.25, 0.1, 0.05: the polyline SVG's size
    over the cubic SVG's (target >= 3), the largest deviation from the exactly deformed
    curves over tol (target <= 1), one refit of the whole makeup (target <= 5 ms) against
    ``flatten_cubics`` of its art, and the NumPy twin (``bench_cubic_fit.py``).
compare
    One ``lianpu compare`` job (guan_yu angry, 256 px, every method, the default zooms): the
    time of each stage from the job's own timing columns, and the render stage's share
    (target <= 10 %).
compare_job
    One ``lianpu compare --report`` job (guan_yu angry, 512 px, every bitmap and vector
    method, zooms 1 and 4) stage by stage against the former code paths (scikit-image's
    metrics, contours and landmark warps, the backward map rebuilt per resampling method;
    ``bench_compare.py``, ``compare_baseline.py``): one measured row (target <= 0.25 s, and
    <= 0.12 s without FLIP), the 15 warps (target <= 2.5 s), the job's seconds per core
    (target <= 11.25 s).
pygem
    ``deform`` at 1e6 points against a re-implementation of PyGeM's FFD algorithm
    (``pygem_like.py``: Python loop over control points, NumPy over points).
threads
    ``deform`` of a large batch split over every core with Python threads (the kernels
    release the GIL) against one call on one thread: the speed-up.

How: every input comes from a generator seeded by the benchmark's name. Times are
:func:`time.perf_counter`, best of several samples after a warm-up (``timing.Timer``),
on one thread (except ``threads``): the thread-count variables of OpenBLAS and OpenMP are
set before NumPy loads, OpenCV is told ``setNumThreads(1)``, and lianpu's kernels are
single-threaded.
A call slower than the time budget (the NumPy baselines at 1e6 points) is timed once.
Compiled results are checked against their baselines before they are timed.

Output: a header describing the machine, then one row per measurement: value and unit,
the baseline and ``ratio = baseline time / measured time`` (> 1: faster than the
baseline), and where a target applies, the target, ``measured / target`` and ``ok`` or
``MISS``. The same table goes to ``DIR/bench-<mode>.csv`` and ``.json`` (default
``benchmarks/results/``). Missed targets are reported, not fatal: the exit status is 0
unless a benchmark fails.
"""

import argparse
import os
import sys
import time
from pathlib import Path

for _variable in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_variable] = "1"


# Imported after the thread counts are pinned: these modules import NumPy.
import bench_bound  # noqa: E402
import bench_compare  # noqa: E402
import bench_cubic_fit  # noqa: E402
import bench_deform  # noqa: E402
import bench_flatten  # noqa: E402
import bench_inverse  # noqa: E402
import bench_landmarks  # noqa: E402
import bench_pipeline  # noqa: E402
import bench_raster  # noqa: E402
import bench_rig  # noqa: E402
import bench_scaling  # noqa: E402
import bench_vector  # noqa: E402
import bench_views  # noqa: E402
import machine  # noqa: E402
import report  # noqa: E402
from timing import Timer  # noqa: E402

#: The registry, ``{name: function(timer, quick) -> list of Row}``, in run order.
BENCHMARKS = {
    "deform": bench_deform.deform,
    "apply": bench_bound.apply,
    "frames": bench_bound.frames,
    "overhead": bench_deform.overhead,
    "flatten": bench_flatten.flatten,
    "inverse_map": bench_inverse.inverse_map,
    "accumulate": bench_rig.accumulate,
    "rig": bench_rig.rig,
    "makeup": bench_rig.makeup,
    "pipeline": bench_pipeline.pipeline,
    "editor": bench_views.editor,
    "render": bench_views.render,
    "warp": bench_views.warp,
    "raster": bench_raster.raster,
    "cubic_fit": bench_cubic_fit.cubic_fit,
    "clip": bench_raster.clip,
    "landmarks": bench_landmarks.landmark_warps,
    "compare": bench_raster.compare_stages,
    "compare_job": bench_compare.compare,
    "vector": bench_vector.vector,
    "pygem": bench_scaling.pygem,
    "threads": bench_scaling.threads,
}


def main(argv=None):
    """Run the selected benchmarks, print the table, write CSV and JSON."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    parser.add_argument("--quick", action="store_true", help="smaller grid, about a minute")
    parser.add_argument("--out", type=Path, default=Path(__file__).parent / "results",
                        help="directory for the CSV and JSON (default: %(default)s)")
    parser.add_argument("--only", action="append", choices=BENCHMARKS, metavar="NAME",
                        help=f"run only this benchmark (repeatable): {', '.join(BENCHMARKS)}")
    args = parser.parse_args(argv)

    timer = Timer(budget=0.05, repeat=3, blocks=100) if args.quick else Timer()
    mode = "quick" if args.quick else "full"
    info = machine.describe(mode)
    rows = []
    started = time.perf_counter()
    for name in args.only or BENCHMARKS:
        t0 = time.perf_counter()
        rows += BENCHMARKS[name](timer, args.quick)
        print(f"  {name}: {time.perf_counter() - t0:.1f} s", file=sys.stderr, flush=True)
    info["wall time"] = f"{time.perf_counter() - started:.1f} s"

    width = max(map(len, info))
    print("\n".join(f"{key:<{width}}  {value}" for key, value in info.items()))
    print()
    print(report.table(rows))
    missed = [r for r in rows if r.ok is False]
    print(f"\n{len(missed)} of {sum(r.ok is not None for r in rows)} targets missed"
          + "".join(f"\n  MISS {r.bench} {r.case}: {report.fmt(r.value)} {r.unit}, "
                    f"target {r.target_text}" for r in missed))

    args.out.mkdir(parents=True, exist_ok=True)
    stem = "bench-" + mode + "".join(f"-{name}" for name in args.only or ())
    paths = report.write(rows, info, args.out / stem)
    print("\nwrote " + ", ".join(map(str, paths)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
