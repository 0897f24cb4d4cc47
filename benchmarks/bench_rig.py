"""Expressions: ``accumulate`` of many action units, the fused ``Rig`` against the same
work composed in Python (``accumulate`` then ``apply`` per class, then concatenated), and a
real makeup bound by ``MakeupRig`` under one expression and under an animation.

``accumulate`` runs with every intensity nonzero (dense, the most work) and with as many
nonzero as the median preset of the bundled AU bank has (typical: the kernel skips the
rows of idle actions, though it still checks that they are finite).

``rig`` is makeup-like: 12 classes of 1500-2500 points, each on its own lattice (degrees
from (1, 1) to (5, 5), boxes scattered over a 1000-unit canvas), 50 AUs of which 8 random
ones act on each class.

``makeup`` is the bundled guan_yu with the bundled AU bank (see :func:`makeup`).
"""

from functools import partial

import numpy as np

import lianpu
from fixtures import check_close, rng
from lianpu import _reference
from lianpu.au.aubank import AUBank
from lianpu.au.expression import presets
from lianpu.bank.patternbank import PatternBank
from lianpu.rig.express import MakeupRig
from report import Row

AUS = 50
ACCUMULATE_TARGET = 0.25  # ms
DEGREES = ((3, 3), (3, 2), (5, 5), (1, 1), (4, 4), (2, 3), (3, 3), (5, 3), (2, 2), (4, 3),
           (3, 4), (1, 2))
LOOP = "accumulate+apply per class (Python loop)"
MAKEUP, EXPRESSION = "guan_yu", "angry"  # a full makeup, and a preset that moves much of it
FRAMES = 1000
EXPRESSION_TARGET = 50.0  # us, one expression on a full makeup
ANIMATION_TARGET = 50.0  # ms, the geometry of FRAMES frames
TWIN = "NumPy twin per class"


def typical_active(aus):
    """int: nonzero intensities of the median preset of the bundled bank (at most aus)."""
    bank = AUBank()
    counts = [int(np.count_nonzero(e.vector(bank.names))) for e in presets(bank).values()]
    return min(aus, int(np.median(counts)))


def accumulate(timer, quick):
    """Rows of ms per ``accumulate`` of 50 AUs x 10 000 control points, dense and typical,
    and the dense case's read rate."""
    del quick
    gen = rng("accumulate")
    D = gen.normal(0.0, 0.02, (AUS, 100, 100, 2))
    size = (320.0, 240.0)
    dense = gen.uniform(0.0, 1.0, AUS)
    active = typical_active(AUS)
    typical = np.zeros(AUS)
    typical[gen.choice(AUS, active, replace=False)] = gen.uniform(0.0, 1.0, active)
    rows = []
    for name, alpha in ((f"dense ({AUS} nonzero)", dense),
                        (f"typical ({active} nonzero, median preset)", typical)):
        check_close(lianpu.accumulate(D, alpha, size), _reference.accumulate(D, alpha, size),
                    f"accumulate {name}")
        t = timer.best(partial(lianpu.accumulate, D, alpha, size))
        t_ref = timer.best(partial(_reference.accumulate, D, alpha, size))
        case = f"A={AUS} K=10000 (D {D.nbytes / 1e6:.0f} MB) {name}"
        rows.append(Row("accumulate", case, t * 1e3, "ms", "_reference.accumulate", t_ref / t,
                        ("<=", ACCUMULATE_TARGET)))
        if alpha is dense:
            rows.append(Row("accumulate", case, D.nbytes / t / 1e9, "GB/s read"))
    return rows


def _makeup(gen):
    """A list of (BoundPoints, D) per class."""
    classes = []
    for degree in DEGREES:
        corner = gen.uniform(0.0, 700.0, 2)
        box = tuple(corner) + tuple(corner + gen.uniform(80.0, 300.0, 2))
        lattice = lianpu.Lattice(box, degree)
        n = int(gen.integers(1500, 2501))
        pts = gen.uniform(box[:2], box[2:], (n, 2))
        D = np.zeros((AUS,) + lattice.shape + (2,))
        acting = gen.choice(AUS, 8, replace=False)
        D[acting] = gen.normal(0.0, 0.03, (8,) + lattice.shape + (2,))
        classes.append((lattice.bind(pts), D))
    return classes


def _loop(classes, alpha):
    """The rig's work composed in Python: per class accumulate, apply; concatenate."""
    parts = []
    for bound, D in classes:
        x0, y0, x1, y1 = bound.lattice.box
        parts.append(bound.apply(lianpu.accumulate(D, alpha, (x1 - x0, y1 - y0))))
    return np.concatenate(parts, axis=-2)


def rig(timer, quick):
    """Rows of ``Rig.evaluate`` time for 1 and 1000 frames against the Python loop."""
    del quick
    gen = rng("rig")
    classes = _makeup(gen)
    the_rig = lianpu.Rig(AUS)
    for bound, D in classes:
        the_rig.add(bound, D)
    case = f"{len(classes)} classes {the_rig.size} pts A={AUS}"
    rows = []
    for frames, scale, unit in ((1, 1e6, "us"), (1000, 1e3, "ms")):
        alpha = gen.uniform(0.0, 1.0, (AUS,) if frames == 1 else (frames, AUS))
        check_close(the_rig.evaluate(alpha), _loop(classes, alpha), f"rig F={frames}")
        t = timer.best(partial(the_rig.evaluate, alpha))
        t_loop = timer.best(partial(_loop, classes, alpha))
        rows.append(Row("rig", f"{case} F={frames}", t * scale, unit, LOOP, t_loop / t))
    return rows


def _twin(makeup_rig):
    """The NumPy twin (``_reference.Rig``) of a MakeupRig's compiled rig, in its order."""
    rest = makeup_rig.rig.evaluate(np.zeros(len(makeup_rig.names)))
    ends = makeup_rig.rig.offsets[1:] + [makeup_rig.rig.size]
    twin = _reference.Rig(len(makeup_rig.names))
    for (lattice, D), start, stop in zip(makeup_rig.set_lattices, makeup_rig.rig.offsets, ends,
                                         strict=True):
        lat = _reference.Lattice(lattice.box, lattice.degree, lattice.weights)
        twin.add(lat.bind(rest[start:stop]), D)
    return twin


def _twin_points(twin, alpha):
    """Every point under intensities alpha (A,) or (F, A), by the NumPy twin."""
    return twin.evaluate(alpha)


def makeup(timer, quick):
    """Rows of a real makeup under one expression and under a 1000-frame animation.

    One expression (a preset at 60 %): ``MakeupRig.points`` (intensity vector, then the
    fused rig), its parts ``MakeupRig.alpha`` and ``Rig.evaluate``, and for information
    ``MakeupRig.drawing``, which also gathers the points into a Drawing. The animation: presets
    at random intensities, frame by frame; ``MakeupRig.points`` of the whole list (Python
    builds the (F, A) intensities, one core call evaluates them) and its two parts. Baselines:
    the NumPy twin (``_reference.accumulate`` and ``_reference.Lattice.deform`` per class
    instance), and for the animation also one ``MakeupRig.points`` call per frame.
    """
    del quick
    gen = rng("makeup")
    rig = MakeupRig(PatternBank().makeup(MAKEUP))
    twin = _twin(rig)
    named = presets(rig.au_bank)
    expression = named[EXPRESSION].at(0.6)
    alpha = rig.alpha(expression)
    check_close(rig.points(expression), _twin_points(twin, alpha), "makeup one expression")
    case = f"{MAKEUP} {rig.rig.size} pts {rig.rig.classes} classes {EXPRESSION}@0.6"
    t_twin = timer.best(partial(_twin_points, twin, alpha))
    t_points = timer.best(partial(rig.points, expression))
    t_alpha = timer.best(partial(rig.alpha, expression))
    t_evaluate = timer.best(partial(rig.rig.evaluate, alpha))
    t_deform = timer.best(partial(rig.drawing, expression))
    rows = [
        Row("makeup", f"{case} MakeupRig.points", t_points * 1e6, "us", TWIN, t_twin / t_points,
            ("<=", EXPRESSION_TARGET)),
        Row("makeup", f"{case} of which MakeupRig.alpha", t_alpha * 1e6, "us"),
        Row("makeup", f"{case} of which Rig.evaluate", t_evaluate * 1e6, "us", TWIN,
            t_twin / t_evaluate),
        Row("makeup", f"{case} MakeupRig.drawing (info)", t_deform * 1e6, "us", TWIN,
            t_twin / t_deform),
    ]

    names = sorted(named)
    frames = [named[names[k]].at(float(u))
              for k, u in zip(gen.integers(0, len(names), FRAMES), gen.uniform(0.0, 1.0, FRAMES),
                              strict=True)]
    stacked = np.stack([rig.alpha(f) for f in frames])
    check_close(rig.points(frames), _twin_points(twin, stacked), "makeup animation")
    case = f"{MAKEUP} F={FRAMES} random presets"
    t_anim = timer.best(partial(rig.points, frames))
    t_stack = timer.best(lambda: np.stack([rig.alpha(f) for f in frames]))
    t_batch = timer.best(partial(rig.rig.evaluate, stacked))
    t_single = timer.best(lambda: [rig.points(f) for f in frames])
    t_twin = timer.best(partial(_twin_points, twin, stacked))
    return rows + [
        Row("animation", f"{case} MakeupRig.points", t_anim * 1e3, "ms",
            f"{FRAMES} MakeupRig.points calls", t_single / t_anim, ("<=", ANIMATION_TARGET)),
        Row("animation", f"{case} MakeupRig.points", t_anim * 1e3, "ms", TWIN, t_twin / t_anim),
        Row("animation", f"{case} of which (F, A) intensities (Python)", t_stack * 1e3, "ms"),
        Row("animation", f"{case} of which Rig.evaluate", t_batch * 1e3, "ms", TWIN,
            t_twin / t_batch, ("<=", ANIMATION_TARGET)),
        Row("animation", f"{case} intensities' share", t_stack / t_anim, "of points"),
    ]
