"""Baselines beyond the NumPy twin: PyGeM's FFD algorithm, and thread scaling.

``pygem``: unbound ``deform`` at N = 1e6 against :func:`pygem_like.pygem_deform` (a loop
over control points in Python, NumPy over points). ``threads``: the kernels release the
GIL, so splitting a large batch over the machine's cores with Python threads should scale;
the row reports the speed-up of ``os.cpu_count()`` threads over one call on all points.
"""

import os
from concurrent.futures import ThreadPoolExecutor
from functools import partial

import numpy as np

from fixtures import BOX, check_close, grid_name, lattices, points, rng
from pygem_like import pygem_deform
from report import Row

#: The issue's targets: at least this many times the PyGeM algorithm at 1e6 points.
PYGEM_TARGET = 50.0


def pygem(timer, quick):
    """Rows of the speed-up of ``deform`` over the PyGeM algorithm, N = 1e6."""
    del quick
    gen = rng("pygem")
    n = 10**6
    pts = points(n, gen)
    out = np.empty_like(pts)
    rows = []
    for grid in ((4, 3), (4, 4), (6, 6)):
        core, _, dP = lattices(grid, gen)
        degree = (grid[0] - 1, grid[1] - 1)
        check_close(core.deform(pts[:1000], dP), pygem_deform(BOX, degree, pts[:1000], dP),
                    f"pygem {grid_name(grid)}")
        t = timer.best(partial(core.deform, pts, dP, out=out))
        t_pygem = timer.best(partial(pygem_deform, BOX, degree, pts, dP))
        case = f"{grid_name(grid)} N=1e6 out="
        rows.append(Row("pygem", case, n / t / 1e6, "M pt/s", "PyGeM algorithm (NumPy)",
                        t_pygem / t))
        rows.append(Row("pygem_speedup", case, t_pygem / t, "x PyGeM algorithm", "", None,
                        (">=", PYGEM_TARGET)))
    return rows


def threads(timer, quick):
    """Rows of the speed-up of deforming N points split over all cores with threads."""
    gen = rng("threads")
    n = 2 * 10**6 if quick else 8 * 10**6
    workers = os.cpu_count() or 1
    core, _, dP = lattices((4, 4), gen)
    pts = points(n, gen)
    out = np.empty_like(pts)
    parts = np.array_split(np.arange(n), workers)
    slices = [slice(int(p[0]), int(p[-1]) + 1) for p in parts]

    def split(pool):
        list(pool.map(lambda s: core.deform(pts[s], dP, out=out[s]), slices))

    with ThreadPoolExecutor(workers) as pool:
        split(pool)
        check_close(out, core.deform(pts, dP), "threads")
        t_split = timer.best(partial(split, pool))
    t_one = timer.best(partial(core.deform, pts, dP, out=out))
    return [Row("threads", f"4x4 N={n // 10**6}e6 {workers} threads", n / t_split / 1e6,
                "M pt/s", "one call, one thread", t_one / t_split)]
