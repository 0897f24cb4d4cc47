"""孙悟空's heart and muzzle against his features: the known state, measured (issue 15).

Not yet what the art asks (the heart's rims keeping their distance to the brows and eye
rings, the lips inside the beak): the bounds are today's figures, so that the tests fail
when either grows, and say where the coupling stands. Why it falls short: the heart's rims
lie 1 to 86 units from the brows (reach 30 holds only the brows' outer tips, which touch
the rims) and 97 to 142 from the gold eye rings (reach 60 holds none of them), so the
field's coupling does not reach the heart's edge; and the mouth's slit is drawn past the
beak at neutral and painted over it, so when the jaw drops its tips open outside the beak
whatever the beak does.
"""

import numpy as np
import pytest
from matplotlib.path import Path as MplPath
from scipy.spatial import ConvexHull, cKDTree

import lianpu
from lianpu.au.aubank import AUBank
from lianpu.render.raster import layer_coverages
from lianpu.rig.express import MakeupRig

RIMS = ("hou_lian_jin", "hou_lian_mo", "hou_lian")
FEATURES = ("yun_mei", "jin_yan_di")
LIPS = ("kou_qiang", "ya_chi", "jian_zui_hong")
#: Largest change of a rim point's distance to the brows and eye rings (points within 60
#: units of them at neutral), canvas units. Measured: surprise 18.4, angry 13.1, happy
#: 10.3, sad 8.8, fear 8.0, disgust 3.8, contempt 1.3 (16.9 under surprise before the
#: field's side edges were pinned).
MAX_RIM_DRIFT = 19.0
#: Area of the lips (mouth interior, teeth, red beak) outside the convex hull of the black
#: beak, canvas units squared, at 512 px. Measured 136 at neutral (the slit's tips); 363
#: at most (disgust; 358 before the fit sampled each lattice at the patterns bound to it),
#: surprise 315.
MAX_LIPS_OUTSIDE = 366.0


@pytest.fixture(scope="module")
def rig():
    return MakeupRig(lianpu.PatternBank().makeup("sun_wukong"), AUBank())


def _rings(drawing, pattern_id):
    lay = drawing.layout
    return [r for k, g in enumerate(lay.shape_groups)
            if lay.groups[int(g)].id.endswith("-" + pattern_id) for r in drawing.rings(k)]


def _points(drawing, ids):
    return np.concatenate([r for i in ids for r in _rings(drawing, i)])


def _rim_drift(rig, expression) -> float:
    still, moved = rig.drawing(rig.au_bank.preset("neutral")), rig.drawing(expression)
    d0 = cKDTree(_points(still, FEATURES)).query(_points(still, RIMS))[0]
    d1 = cKDTree(_points(moved, FEATURES)).query(_points(moved, RIMS))[0]
    near = d0 < 60.0
    return float(np.abs(d1[near] - d0[near]).max())


def _lips_outside(rig, expression, size=512) -> float:
    drawing = rig.drawing(expression)
    beak = _points(drawing, ("jian_zui",))
    hull = MplPath(beak[ConvexHull(beak).vertices])
    lips = None
    for gid, _, cov in layer_coverages(drawing, size):
        if gid.endswith(LIPS):
            lips = cov if lips is None else np.maximum(lips, cov)
    rows, cols = np.mgrid[0:lips.shape[0], 0:lips.shape[1]]
    scale = 1000.0 / size
    centres = np.stack([(cols.ravel() + 0.5) * scale, (rows.ravel() + 0.5) * scale], axis=1)
    inside = hull.contains_points(centres).reshape(lips.shape)
    return float(lips[~inside].sum()) * scale**2


def test_heart_rims_keep_near_their_features(rig):
    drift = {name: _rim_drift(rig, e) for name, e in rig.au_bank.presets().items()}
    assert drift["neutral"] == 0.0
    assert max(drift.values()) <= MAX_RIM_DRIFT, drift


@pytest.mark.slow
def test_lips_outside_the_beak(rig):
    area = {name: _lips_outside(rig, e) for name, e in rig.au_bank.presets().items()}
    assert 100.0 < area["neutral"] < 200.0  # the slit's tips, drawn past the beak
    assert max(area.values()) <= MAX_LIPS_OUTSIDE, area
