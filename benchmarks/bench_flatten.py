"""``flatten_cubics``: speed, point count against the optimum and Wang's bound, error.

Per set (random, adversarial) and tolerance:

- output points per second, and the ratio of that rate to ``_reference.flatten_cubics``'
  on the set's first segments;
- pieces (chords) per segment against the optimal count ``∫√κ ds / √(8 tol)``, rounded up
  to a whole number of pieces and at least 1: median and max of the per-segment ratio,
  and the ratio of the totals (unrounded). On the adversarial set the max comes from
  straight curves that double back: their ``∫√κ ds`` is ~0, so the yardstick says 1 piece
  where at least 3 are needed;
- mean pieces per segment, with the ratio of Wang's uniform count to it;
- the largest curve-to-chord distance over tol, by dense sampling of every piece of the
  checked segments (must be <= 1).
"""

from functools import partial

import numpy as np

import cubics
import lianpu
from fixtures import rng
from lianpu import _reference
from report import Row

TOLERANCES = (1.0, 0.25, 0.05)
RATE_TARGET = 40.0  # M points/s
OPTIMAL_TARGET = 1.5  # median pieces / optimal pieces
REF_SEGMENTS = 100  # segments flattened by the slow reference


def _rows(timer, name, ctrl, checked, tol):
    """The rows of one set of segments at one tolerance."""
    points, segment, t = lianpu.flatten_cubics(ctrl, tol)
    elapsed = timer.best(partial(lianpu.flatten_cubics, ctrl, tol))
    sub = ctrl[:REF_SEGMENTS]
    ref_elapsed = timer.best(partial(_reference.flatten_cubics, sub, tol))
    ref_rate = len(_reference.flatten_cubics(sub, tol)[0]) / ref_elapsed
    rate = len(points) / elapsed

    seg, t0, t1 = cubics.pieces(segment, t)
    count = np.bincount(seg, minlength=len(ctrl))
    optimal = cubics.curvature_integral(ctrl) / np.sqrt(8.0 * tol)
    vs_optimal = count / np.maximum(1.0, np.ceil(optimal))
    wang = cubics.wang_pieces(ctrl, tol)
    mask = seg < checked
    error = cubics.piece_errors(ctrl, seg[mask], t0[mask], t1[mask]).max() / tol

    case = f"{name} S={len(ctrl)} tol={tol:g}"
    opt = "∫√κds/√(8tol)"
    return [
        Row("flatten", case, rate / 1e6, "M pt/s", "_reference.flatten_cubics",
            rate / ref_rate, (">=", RATE_TARGET)),
        Row("flatten_pieces", case, count.mean(), "pieces/seg", "Wang uniform",
            wang.sum() / count.sum()),
        Row("flatten_vs_optimal", f"{case} median", float(np.median(vs_optimal)),
            "x optimal", opt, None, ("<=", OPTIMAL_TARGET)),
        Row("flatten_vs_optimal", f"{case} max", float(vs_optimal.max()), "x optimal", opt),
        Row("flatten_vs_optimal", f"{case} total", count.sum() / optimal.sum(), "x optimal",
            opt),
        Row("flatten_error", f"{case} {checked} segs checked", float(error), "x tol",
            "dense sampling", None, ("<=", 1.0)),
    ]


def flatten(timer, quick):
    """Rows for the random and the adversarial sets at every tolerance."""
    gen = rng("flatten")
    sets = {"random": cubics.random_cubics(gen, 2000),
            "adversarial": cubics.adversarial_cubics(gen)}
    checked = {"random": 200 if quick else 2000, "adversarial": len(sets["adversarial"])}
    return [row for tol in TOLERANCES for name, ctrl in sets.items()
            for row in _rows(timer, name, ctrl, checked[name], tol)]
