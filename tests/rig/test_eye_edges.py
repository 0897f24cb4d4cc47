"""The eye white and its lid share their edge under every expression (lianpu.rig.couple)."""

import pytest

import lianpu
from lianpu.au.aubank import AUBank
from lianpu.rig.express import MakeupRig
from slivers import lid_gap

#: 关羽's eye white against its socket: what shows between them beyond neutral, px at 1024
#: px. Measured: 0.8 (angry), 7.1 at most (disgust), against 8.1 px of antialiasing along
#: the shared edges at neutral; the bound is that antialiasing once more, no visible gap
#: (the whites lie on a larger black socket, and stay on it).
GUAN_YU_BOUND = 8.1
#: Every makeup under every preset, px at 1024 px: measured 19.2 at most (鲁智深 happy,
#: where the white's outer corner leaves the socket by under a pixel), 9.9 (蒋干 disgust),
#: 7.1 (关羽 disgust); the rest below 7.
EVERY_BOUND = 20.0


@pytest.fixture(scope="module")
def bank():
    return AUBank()


def test_guan_yu_angry_eye_white_meets_its_lid(bank):
    rig = MakeupRig(lianpu.PatternBank().makeup("guan_yu"), bank)
    assert lid_gap(rig, bank.preset("angry")) <= GUAN_YU_BOUND


def test_lid_gap_sees_a_gap(bank):
    """The measure is not blind: an eye white moved off its lid shows a gap.

    包拯's lids are painted over his eye whites, and those over the white eye ground: moved
    3 units down, the whites leave a band of ground under the lids (关羽's whites lie on a
    larger black socket, which no gap can show through).
    """
    rig = MakeupRig(lianpu.PatternBank().makeup("bao_zheng"), bank)

    class Shifted:  # the rig's drawing with the eye whites moved 3 units down
        makeup, au_bank = rig.makeup, rig.au_bank

        def drawing(self, e):
            d = rig.drawing(e)
            if e is bank.preset("neutral"):  # presets are shared objects
                return d
            lay = d.layout
            pts = d.points.copy()
            starts = lay.ring_starts
            for k, g in enumerate(lay.shape_groups):
                if lay.groups[int(g)].id.endswith("yan_qiu"):
                    for r in range(lay.shape_rings[k], lay.shape_rings[k + 1]):
                        pts[starts[r]:starts[r + 1], 1] += 3.0
            return d.with_points(pts)

    assert lid_gap(Shifted(), bank.preset("angry")) > 5 * EVERY_BOUND  # measured 126


@pytest.mark.slow
def test_every_eye_white_meets_its_lid(bank):
    worst = {}
    for makeup in lianpu.PatternBank().makeups():
        rig = MakeupRig(makeup, bank)
        for name, e in bank.presets().items():
            worst[(makeup.id, name)] = lid_gap(rig, e)
    bad = {k: v for k, v in worst.items() if v > EVERY_BOUND}
    assert not bad, bad
    guan = max(v for (m, _), v in worst.items() if m == "guan_yu")
    assert guan <= GUAN_YU_BOUND
