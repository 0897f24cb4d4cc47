"""The path a user takes through the kernels: banks, presets, express, tracker frames.

Every row is a ratio to the compiled core doing the same expression's work in the same run
(``MakeupRig.points``: the intensity vector and ``Rig.evaluate``), so that what the Python
around the core costs is read directly:

``express``
    Warm ``lianpu.express(makeup, preset, intensity=0.6)`` of a full makeup to a Drawing
    (the rig bound on an earlier call): target <= 1 ms and within 20x of ``rig.points``.
``preset``
    ``lianpu.preset(name, bank)`` on a held bank, after the first call: target <= 50 us.
``readme``
    The README's "Expressions" block, warm (express, a MakeupRig, a 25-frame clip of one
    preset, a mixed spec): target <= 20 ms.
``track``
    100 frames of the bundled OpenFace sample to Drawings (``rig.frames`` of the track's
    expressions) against ``rig.points`` of the same frames: target <= 3x.
"""

from functools import partial

import lianpu
from report import Row

MAKEUP = "guan_yu"
EXPRESS_TARGET_MS = 1.0
EXPRESS_RATIO_TARGET = 20.0
PRESET_TARGET_US = 50.0
README_TARGET_MS = 20.0
TRACK_RATIO_TARGET = 3.0


def _readme_block(guan_yu):
    """The README's Expressions block, as a user runs it."""
    angry = lianpu.express(guan_yu, "angry", intensity=0.6)
    rig = lianpu.MakeupRig(guan_yu, lianpu.AUBank())
    clip = rig.frames([lianpu.preset("happy").at(k / 24) for k in range(25)])
    mixed = lianpu.parse_expression("sad, AU26=0.3")
    return angry, clip, mixed


def pipeline(timer, quick):
    """Rows of the user's path, each against the core's share of the same work."""
    del quick
    bank = lianpu.AUBank()
    guan_yu = lianpu.PatternBank().makeup(MAKEUP)
    rig = lianpu.MakeupRig(guan_yu, bank)
    angry = lianpu.preset("angry", bank).at(0.6)
    lianpu.express(guan_yu, "angry", au_bank=bank, intensity=0.6)  # binds, once
    t_core = timer.best(partial(rig.points, angry))
    t_express = timer.best(partial(lianpu.express, guan_yu, "angry", au_bank=bank,
                                   intensity=0.6))
    lianpu.preset("happy", bank)
    t_preset = timer.per_call(partial(lianpu.preset, "happy", bank))
    _readme_block(guan_yu)
    t_readme = timer.best(partial(_readme_block, guan_yu))

    track = lianpu.read_au_file(lianpu.data.sample_track_file())
    frames = lianpu.to_expressions(track).expressions
    t_points = timer.best(partial(rig.points, frames))
    t_frames = timer.best(partial(rig.frames, frames))
    case = f"{MAKEUP} {rig.rig.size} pts"
    return [
        Row("pipeline", f"express warm {case} angry@0.6", t_express * 1e3, "ms",
            "MakeupRig.points", t_core / t_express, ("<=", EXPRESS_TARGET_MS)),
        Row("pipeline", "express / rig.points (same expression)", t_express / t_core, "x",
            target=("<=", EXPRESS_RATIO_TARGET)),
        Row("pipeline", "preset on a held bank", t_preset * 1e6, "us",
            target=("<=", PRESET_TARGET_US)),
        Row("pipeline", "README Expressions block, warm", t_readme * 1e3, "ms",
            target=("<=", README_TARGET_MS)),
        Row("pipeline", f"{len(frames)} OpenFace frames to Drawings {case}", t_frames * 1e3,
            "ms", "MakeupRig.points", t_points / t_frames),
        Row("pipeline", "track frames / rig.points (same frames)", t_frames / t_points, "x",
            target=("<=", TRACK_RATIO_TARGET)),
    ]
