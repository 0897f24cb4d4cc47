"""Cubic output (``fit_cubics``): SVG size against polylines, deviation, refit time.

关羽 guan_yu under "angry", the project's usual heavy case, at the tolerances 0.25, 0.1
and 0.05 canvas units (``--quick``: 0.1):

- size: the polyline SVG (the rig at ``tol``, ``L`` commands) over the cubic SVG
  (:func:`lianpu.render.curves.express_curves`: the rig at ``tol / 4``, re-fitted within
  ``3 tol / 4``), both with exact round-trip numbers and both with 2 decimals (a
  rounding of at most 0.007 units); target >= 3;
- deviation: the largest Hausdorff distance of the cubic rings from dense samples of the
  exactly deformed curves F(B(t)) (the tests' measure), over ``tol``; target <= 1;
- time: one ``fit_cubics`` call on the whole makeup (9000 points at 0.1), ms, wall clock
  and CPU time, target <= 5 at 0.1; the ratio against ``flatten_cubics`` of the makeup's
  bank art (a baseline of the same order of work, in the same process); and the NumPy
  twin's time over the core's.
"""

import sys
import time
from pathlib import Path

import lianpu
import lianpu._reference as reference
from lianpu._kernels import fit_cubics, flatten_cubics
from lianpu.au.aubank import AUBank
from lianpu.au.expression import presets
from lianpu.render.curves import RIG_SHARE, express_curves
from lianpu.render.svg import makeup_svg
from lianpu.rig.express import MakeupRig
from report import Row

# The exact-curve measure is the tests' (tests/kernels/test_cubic_fit.py).
sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests" / "kernels"))
from test_cubic_fit import check_makeup  # noqa: E402

SIZE_TARGET = 3.0  # polyline SVG bytes / cubic SVG bytes
TIME_TARGET = 5.0  # ms per full makeup, at the default tolerance 0.1


def cpu_best(fn, repeat=40):
    """Least CPU time of one call of ``fn`` over ``repeat`` calls, seconds.

    Beside the wall-clock rows: on a shared machine the wall clock also counts the time
    other processes hold the core.
    """
    fn()
    best = float("inf")
    for _ in range(repeat):
        start = time.process_time()
        fn()
        best = min(best, time.process_time() - start)
    return best


def cubic_fit(timer, quick):
    """The rows of the ``cubic_fit`` benchmark."""
    bank = AUBank.bundled()
    makeup = lianpu.PatternBank().makeup("guan_yu")
    rows = []
    for tol in (0.1,) if quick else (0.25, 0.1, 0.05):
        rows += _at_tolerance(timer, makeup, bank, tol)
    return rows


def _at_tolerance(timer, makeup, bank, tol):
    angry = presets(bank)["angry"]
    case = f"guan_yu angry, tol {tol:g}"
    rows = []
    polylines = MakeupRig(makeup, bank, tol=tol).drawing(angry)
    cubics = express_curves(makeup, angry, au_bank=bank, tol=tol)
    for precision, label in ((None, "exact numbers"), (2, "2 decimals")):
        poly_bytes = len(makeup_svg(polylines, curves="polyline", precision=precision))
        cubic_bytes = len(makeup_svg(cubics, precision=precision))
        rows.append(Row("cubic_fit", f"{case}: SVG size, {label}", poly_bytes / cubic_bytes,
                        "x smaller", f"polyline SVG {poly_bytes} B, cubic {cubic_bytes} B",
                        target=(">=", SIZE_TARGET)))
    rows.append(Row("cubic_fit", f"{case}: segments", len(cubics.points) // 4, "segments",
                    f"{len(polylines.points)} polyline vertices"))
    worst, _ = check_makeup(makeup, angry, bank, tol)
    rows.append(Row("cubic_fit", f"{case}: max deviation / tol", float(worst / tol), "",
                    "dense F(B(t))", target=("<=", 1.0)))
    dense = MakeupRig(makeup, bank, tol=RIG_SHARE * tol).drawing(angry)
    points, starts = dense.points, dense.layout.ring_starts
    fit_tol = (1 - RIG_SHARE) * tol
    art = makeup.drawing().points.reshape(-1, 4, 2)

    def refit():
        return fit_cubics(points, starts, fit_tol)

    def flatten():
        return flatten_cubics(art, tol)

    target = ("<=", TIME_TARGET) if tol == 0.1 else None
    for clock, best in (("wall", timer.best), ("CPU", cpu_best)):
        t_fit, t_flat = best(refit), best(flatten)
        rows.append(Row("cubic_fit", f"{case}: refit of {len(points)} points, {clock}",
                        1e3 * t_fit, "ms", f"flatten_cubics of the art: {1e3 * t_flat:.3g} ms",
                        t_flat / t_fit, target=target))
    if tol == 0.1:
        t_fit = timer.best(refit)
        t_twin = timer.best(lambda: reference.fit_cubics(points, starts, fit_tol))
        rows.append(Row("cubic_fit", f"{case}: NumPy twin", 1e3 * t_twin, "ms",
                        "the compiled core", t_fit / t_twin))
    return rows
