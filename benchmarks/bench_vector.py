"""The vector shortcuts of the comparison against lianpu's own vector path.

Per frame of one expression (guan_yu angry at full intensity): each method's deformed
Drawing (``vector_points@TOL`` deforms the points of a plain flattening, ``vector_controls``
the Bézier control points) and the frame drawn at 512 px (deformation + exact-area raster),
each against the same work of :class:`lianpu.MakeupRig` (the deformation-aware polylines)
in the same process. Then, for information, how far each method's curves (and MakeupRig's
own) lie from the exactly deformed ones (:mod:`lianpu.comparison.vector`), px at 512 px, on
three makeups.
"""

from functools import partial

from lianpu.au.aubank import AUBank
from lianpu.au.expression import parse_expression
from lianpu.bank.patternbank import PatternBank
from lianpu.comparison.vector import VECTOR_METHODS, VectorMakeup
from lianpu.render.raster import rasterize_makeup
from lianpu.rig.express import MakeupRig
from report import Row

MAKEUP, EXPRESSION, SIZE = "guan_yu", "angry", 512
DEVIATION_MAKEUPS = ("guan_yu", "cao_cao", "ma_wu")
CURRENT = "MakeupRig (deformation-aware polylines)"


def vector(timer, quick):
    """Rows: µs per deformation and ms per drawn frame of each vector method, and deviations."""
    pb, ab = PatternBank(), AUBank()
    rig = MakeupRig(pb.makeup(MAKEUP), ab)
    vm = VectorMakeup(rig)
    expr = parse_expression(EXPRESSION, ab, 1.0)
    t_rig = timer.best(partial(rig.drawing, expr))  # a Drawing, as the methods give
    t_rig_frame = timer.best(lambda: rasterize_makeup(rig.drawing(expr), SIZE))
    rows = [Row("vector", f"{MAKEUP} {EXPRESSION}: {CURRENT}, {rig.rig.size} points",
                t_rig * 1e6, "us/frame")]
    for method in VECTOR_METHODS:
        vm.prepare(method)
        drawing = vm.drawing(method, expr)[0]
        t = timer.best(partial(vm.drawing, method, expr))
        t_frame = timer.best(lambda m=method: rasterize_makeup(vm.drawing(m, expr)[0], SIZE))
        case = f"{MAKEUP} {EXPRESSION}: {method}, {len(drawing.points)} points"
        rows.append(Row("vector", case + ", deformation", t * 1e6, "us/frame", CURRENT,
                        t_rig / t))
        rows.append(Row("vector", case + f", frame at {SIZE} px", t_frame * 1e3, "ms/frame",
                        CURRENT, t_rig_frame / t_frame))
    for makeup in DEVIATION_MAKEUPS[:1] if quick else DEVIATION_MAKEUPS:
        rig = MakeupRig(pb.makeup(makeup), ab)
        vm = VectorMakeup(rig)
        d = vm.deviation("vector_points", expr, SIZE, rig.drawing(expr))  # its rings, as drawn
        rows.append(Row("vector", f"{makeup} {EXPRESSION}: {CURRENT} at {SIZE} px, largest "
                                  "deviation", d["deviation_max"], "px"))
        for method in VECTOR_METHODS:
            d = vm.deviation(method, expr, SIZE)
            case = f"{makeup} {EXPRESSION}: {method} at {SIZE} px"
            rows.append(Row("vector", case + ", largest deviation", d["deviation_max"], "px"))
            rows.append(Row("vector", case + ", mean deviation", d["deviation_mean"], "px"))
    return rows
