"""The field lattice's pinned side edges: the face's rings that cross them do not jump."""

import numpy as np
import pytest

import lianpu
from lianpu.au.aubank import AUBank
from lianpu.au.lattices import load_lattices
from lianpu.errors import AUBankError
from lianpu.rig.express import MakeupRig

FACE_GROUPS = ("face", "hair", "contour")


@pytest.fixture(scope="module")
def bank():
    return AUBank()


def test_the_field_pins_its_side_edges(bank):
    spec = bank.lattices["field"]
    assert spec.pinned == ("x0", "x1")
    x0, y0, x1, y1 = spec.box
    y = np.linspace(y0, y1, 101)
    size = np.array(spec.size)
    lattice = spec.lattice("centre")
    for x in (x0, x1):
        edge = np.stack([np.full_like(y, x), y], axis=1)
        for name in bank.names:  # every AU at full intensity leaves the edge where it is
            dP = bank.displacement(name, "field") * size
            np.testing.assert_allclose(lattice.deform(edge, dP), edge, atol=1e-9, err_msg=name)


def test_a_moved_pinned_edge_is_refused(tmp_path, bank):
    import shutil

    folder = tmp_path / "bank"
    shutil.copytree(bank.folder, folder, ignore=shutil.ignore_patterns("authoring", "fit"))
    path = folder / "actions" / "AU26.toml"
    text = path.read_text(encoding="utf-8")
    # the first number of the first matrix is control point (0, 0) of the field: pinned
    head, rest = text.split("dx = [\n  [", 1)
    first, tail = rest.split(",", 1)
    path.write_text(f"{head}dx = [\n  [0.01,{tail}", encoding="utf-8")
    with pytest.raises(AUBankError, match=r"AU26\.toml.*field.*pinned"):
        AUBank(folder)


@pytest.mark.parametrize("text, match", [
    ('pinned = ["x9"]', "pinned"),
    ('pinned = ["x0"]', "together"),
    ('pinned = ["x0", "x0", "x1"]', "distinct"),
])
def test_bad_pins_are_refused(tmp_path, text, match):
    path = tmp_path / "lattices.toml"
    path.write_text(f'[field]\nside = "centre"\ndegree = [2, 2]\nbox = [0, 0, 1000, 10]\n{text}\n',
                    encoding="utf-8")
    with pytest.raises(AUBankError, match=match):
        load_lattices(path)


#: Largest change of displacement across an edge of a face ring that crosses the box edge,
#: canvas units. Measured 0.50 (surprise; 0.35 angry): the inside end moves by the motion's
#: gradient times its distance from the pinned edge. With the edges free it was 2.2 to 12.6
#: under the presets (disgust: 12.6).
MAX_JUMP = 1.0


@pytest.mark.parametrize("makeup_id", ["guan_yu", "sun_wukong"])
def test_rings_cross_the_box_edge_without_a_jump(bank, makeup_id):
    rig = MakeupRig(lianpu.PatternBank().makeup(makeup_id), bank)
    x0, _, x1, _ = bank.lattices["field"].box
    still = rig.drawing(bank.preset("neutral"))
    lay = still.layout
    crossings = 0
    for name, e in bank.presets().items():
        moved = rig.drawing(e)
        for k, g in enumerate(lay.shape_groups):
            if lay.groups[int(g)].id not in FACE_GROUPS:
                continue
            for r0, r1 in zip(still.rings(k), moved.rings(k), strict=True):
                u = r1 - r0
                jump = np.hypot(*(np.roll(u, -1, axis=0) - u).T)
                a, b = r0[:, 0], np.roll(r0[:, 0], -1)
                cross = ((a - x0) * (b - x0) <= 0) | ((a - x1) * (b - x1) <= 0)
                crossings += int(cross.sum())
                if cross.any():
                    assert jump[cross].max() <= MAX_JUMP, (name, jump[cross].max())
    assert crossings >= 8  # the skin and the contour cross both edges twice
