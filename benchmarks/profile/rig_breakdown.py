"""Where ``Rig.evaluate`` spends its time on a makeup, set by set, grouped by lattice degree.

Usage::

    python benchmarks/profile/rig_breakdown.py [--makeup guan_yu] [--preset angry]

The ``makeup`` rows of ``benchmarks/run.py`` time one call for the whole makeup. This
splits the call: each group of the rig's sets with the same lattice degree is bound into
a Rig of its own and timed in the same process (each row includes about 3 us of Python
call). The Rig keeps each point's displacement under each action that moves its set, so a
set costs about 2 products per point and active action plus a fixed part per set, whatever
its degree; the lattice's (l + 1)(m + 1) products per point were paid once, by ``add``.
Before it did so, the field's 3110 points on its (8, 10) lattice took 137 of 181 us of
guan_yu angry@0.6 (44 ns a point); now they take about half of a call five times
shorter (18 of 34 us on 18 December).

The last table times the same sums from one dense stack of every action's displacements
(actions x points x 16 bytes, zeros included) through ``accumulate``: the Rig's stacks,
per set and only of the actions that move it, read about half the bytes.
"""

import argparse
import collections
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import lianpu  # noqa: E402
from lianpu._core import Rig, accumulate  # noqa: E402
from timing import Timer  # noqa: E402

TIMER = Timer(budget=0.5, repeat=7)


def by_degree(rig, alpha):
    """Rows (degree, sets, points, us per call) of the rig's sets grouped by lattice degree."""
    ends = rig.rig.offsets[1:] + [rig.rig.size]
    rest = rig.rig.evaluate(np.zeros(len(rig.names)))
    groups = collections.defaultdict(list)
    for (lattice, D), start, stop in zip(rig.set_lattices, rig.rig.offsets, ends, strict=True):
        groups[lattice.degree].append((lattice, D, rest[start:stop]))
    rows = []
    for degree, sets in sorted(groups.items()):
        part = Rig(len(rig.names))
        for lattice, D, points in sets:
            part.add(lattice.bind(points), D)
        points = sum(len(p) for _, _, p in sets)
        rows.append((degree, len(sets), points, TIMER.best(lambda r=part: r.evaluate(alpha)) * 1e6))
    return rows


def stacked(rig, alpha, frames=1000, seed=0):
    """Rows (case, rig us, dense us, largest difference) of the Rig against one dense stack."""
    aus = len(rig.names)
    rest = rig.rig.evaluate(np.zeros(aus))
    # u_a: every point's displacement under action a alone, shaped as accumulate's D.
    u = np.stack([rig.rig.evaluate(np.eye(aus)[a]) - rest for a in range(aus)])[:, :, None, :]
    many = np.random.default_rng(seed).uniform(0, 1, (frames, aus)) * (alpha != 0)
    def dense(a):
        return rest + accumulate(u, a, (1.0, 1.0))[..., 0, :]

    rows = []
    for case, a in (("one expression", alpha), (f"{frames} frames", many)):
        t_rig, t_dense = TIMER.best_pair(lambda a=a: rig.rig.evaluate(a), lambda a=a: dense(a))
        diff = float(np.abs(rig.rig.evaluate(a) - dense(a)).max())
        rows.append((case, t_rig * 1e6, t_dense * 1e6, diff))
    return rows, u.nbytes


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--makeup", default="guan_yu", help="a bank makeup id")
    parser.add_argument("--preset", default="angry", help="an expression preset, at 60 %%")
    args = parser.parse_args()
    rig = lianpu.MakeupRig(lianpu.PatternBank().makeup(args.makeup))
    alpha = rig.alpha(lianpu.preset(args.preset).at(0.6))
    print(f"{args.makeup} {args.preset}@0.6: {rig.rig.size} points in {rig.rig.classes} sets, "
          f"{np.count_nonzero(alpha)} of {len(rig.names)} actions active; the whole "
          f"Rig.evaluate {TIMER.best(lambda: rig.rig.evaluate(alpha)) * 1e6:.1f} us")
    print(f"{'degree':>8} {'sets':>5} {'points':>7} {'us':>8} {'ns/point':>9}")
    for degree, sets, points, us in by_degree(rig, alpha):
        print(f"{str(degree):>8} {sets:5d} {points:7d} {us:8.1f} {us / points * 1e3:9.1f}")
    rows, nbytes = stacked(rig, alpha)
    print(f"dense stack: {nbytes / 1e6:.1f} MB")
    print(f"{'case':>15} {'rig us':>10} {'dense us':>10} {'ratio':>6} {'largest diff':>13}")
    for case, t_rig, t_stack, diff in rows:
        print(f"{case:>15} {t_rig:10.1f} {t_stack:10.1f} {t_rig / t_stack:6.2f} {diff:13.2e}")


if __name__ == "__main__":
    main()
