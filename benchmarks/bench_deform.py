"""Unbound ``Lattice.deform``: throughput over a size grid, and per-call overhead."""

from functools import partial

import numpy as np

from fixtures import GRIDS, check_close, count_name, grid_name, lattices, points, rng
from report import Row

#: Throughput targets, M points/s: unweighted, N = 1e6, with ``out=``.
TARGETS = {(4, 4): 150.0, (4, 3): 200.0, (6, 6): 45.0}
#: Largest allowed cost of the rational path relative to the plain one.
RATIONAL_COST = 2.0
BASELINE = "_reference.deform"


def deform(timer, quick):
    """Rows of M points/s, plain and rational, with ``out=`` and allocating."""
    sizes = (10**4, 10**6) if quick else (10**3, 10**4, 10**5, 10**6)
    gen = rng("deform")
    rows = []
    for grid in GRIDS:
        cases = {w: lattices(grid, gen, weighted=w) for w in (False, True)}
        for n in sizes:
            pts = points(n, gen)
            out = np.empty_like(pts)
            best = {}
            for weighted, (core, ref, dP) in cases.items():
                kind = "rational" if weighted else "plain"
                if n == sizes[0]:
                    check_close(core.deform(pts, dP), ref.deform(pts, dP),
                                f"deform {grid_name(grid)} {kind}")
                t_ref = timer.best(partial(ref.deform, pts, dP))
                for use_out in (True, False):
                    call = partial(core.deform, pts, dP, out=out) if use_out else partial(
                        core.deform, pts, dP)
                    t = timer.best(call)
                    best[weighted, use_out] = t
                    goal = TARGETS.get(grid) if (n == 10**6 and use_out and not weighted) else None
                    rows.append(Row(
                        "deform",
                        f"{grid_name(grid)} N={count_name(n)} {kind} "
                        f"{'out=' if use_out else 'alloc'}",
                        n / t / 1e6, "M pt/s", BASELINE, t_ref / t,
                        None if goal is None else (">=", goal)))
            if n == sizes[-1]:
                rows.append(Row(
                    "rational_cost", f"{grid_name(grid)} N={count_name(n)} out=",
                    best[True, True] / best[False, True], "x plain", "", None,
                    ("<=", RATIONAL_COST)))
    return rows


def overhead(timer, quick):
    """Rows of microseconds per ``deform`` call on 10 and 1000 points (4x4 lattice)."""
    del quick  # the timer already scales the number of calls
    gen = rng("overhead")
    core, ref, dP = lattices((4, 4), gen)
    rows = []
    for n, goal in ((10, 2.0), (1000, 10.0)):
        pts = points(n, gen)
        out = np.empty_like(pts)
        t_ref = timer.per_call(partial(ref.deform, pts, dP))
        for use_out in (True, False):
            call = partial(core.deform, pts, dP, out=out) if use_out else partial(
                core.deform, pts, dP)
            t = timer.per_call(call)
            rows.append(Row("overhead", f"4x4 N={n} {'out=' if use_out else 'alloc'}",
                            t * 1e6, "us/call", BASELINE, t_ref / t, ("<=", goal)))
    return rows
