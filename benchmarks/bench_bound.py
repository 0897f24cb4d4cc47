"""Bound ``BoundPoints.apply``: throughput, memory-bandwidth bound, and many frames.

The bandwidth bound: a bound point keeps only its coordinates (re-evaluating the basis was
measured faster than streaming a stored one; see ``cpp/include/lianpu/bound.hpp``), so
``apply`` must read 16 bytes and write 16 bytes per point. Its effective bandwidth (those
bytes / time) is compared with ``np.copyto`` of a 256 MB float64 array (counted as 512 MB
moved: read + write) measured in the same run; below the bound, ``apply`` is limited by
arithmetic, not memory.
"""

from functools import partial

import numpy as np

from fixtures import GRIDS, check_close, count_name, grid_name, lattices, points, rng
from report import Row

#: ``apply`` should run within this factor of the bandwidth bound.
BANDWIDTH_SLACK = 1.5
COPY_BYTES = 256 * 2**20


def copy_bandwidth(timer):
    """Bytes per second moved by ``np.copyto`` of a 256 MB float64 array (read + write)."""
    src = np.ones(COPY_BYTES // 8)
    dst = np.zeros_like(src)
    return 2 * src.nbytes / timer.best(partial(np.copyto, dst, src))


def apply(timer, quick):
    """Rows of M points/s of single-frame ``apply`` and its fraction of copy bandwidth."""
    sizes = (10**4, 10**6) if quick else (10**3, 10**4, 10**5, 10**6)
    gen = rng("apply")
    bandwidth = copy_bandwidth(timer)
    rows = [Row("copy_bandwidth", "np.copyto 256 MB float64", bandwidth / 1e9, "GB/s")]
    for grid in GRIDS:
        core, ref, dP = lattices(grid, gen)
        for n in sizes:
            pts = points(n, gen)
            out = np.empty_like(pts)
            bound, ref_bound = core.bind(pts), ref.bind(pts)
            if n == sizes[0]:
                check_close(bound.apply(dP), ref_bound.apply(dP), f"apply {grid_name(grid)}")
            t = timer.best(partial(bound.apply, dP, out=out))
            t_ref = timer.best(partial(ref_bound.apply, dP))
            case = f"{grid_name(grid)} N={count_name(n)} out="
            rows.append(Row("apply", case, n / t / 1e6, "M pt/s",
                            "_reference.BoundPoints.apply", t_ref / t))
            if n == sizes[-1]:
                per_point = 32  # read (x, y), write (x', y')
                achieved = per_point * n / t
                rows.append(Row("apply_bandwidth", f"{case} {per_point} B/pt", achieved / 1e9,
                                "GB/s", "np.copyto", achieved / bandwidth,
                                (">=", bandwidth / BANDWIDTH_SLACK / 1e9)))
    return rows


def _one_by_one(bound, dP, out):
    """``apply`` frame after frame, one call each (the baseline of :func:`frames`)."""
    for f in range(len(dP)):
        bound.apply(dP[f], out=out[f])


def frames(timer, quick):
    """Rows of M point-frames/s of one many-frame ``apply`` call (4x3, N = 1e4)."""
    del quick  # cheap enough either way
    gen = rng("frames")
    n, grid = 10**4, (4, 3)
    core, _, _ = lattices(grid, gen)
    bound = core.bind(points(n, gen))
    rows = []
    for count in (1, 10, 100, 1000):
        dP = gen.normal(0.0, 5.0, (count,) + grid + (2,))
        out, out_loop = np.empty((count, n, 2)), np.empty((count, n, 2))
        bound.apply(dP, out=out)
        _one_by_one(bound, dP, out_loop)
        check_close(out, out_loop, f"apply F={count}")
        t = timer.best(partial(bound.apply, dP, out=out))
        t_loop = timer.best(partial(_one_by_one, bound, dP, out_loop))
        rows.append(Row("frames", f"4x3 N=1e4 F={count} out=", count * n / t / 1e6,
                        "M pt-frame/s", "F x apply(1 frame)", t_loop / t))
    return rows
