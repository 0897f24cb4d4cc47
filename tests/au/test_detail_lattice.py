"""Detail lattices: a finer lattice inside a class box, exact as one lattice there."""

from __future__ import annotations

import math
import re
import shutil

import numpy as np
import pytest

import lianpu
from lianpu import AUBank, MakeupRig
from lianpu.au.lattices import bernstein_restriction, load_lattices
from lianpu.errors import AUBankError

rng = np.random.default_rng(7)


def _bernstein(n, t):
    return np.array([[math.comb(n, i) * x**i * (1 - x) ** (n - i) for i in range(n + 1)]
                     for x in t])


@pytest.mark.parametrize(("n", "a", "b", "degree"), [(3, 0.0, 1.0, 3), (3, 0.2, 0.7, 3),
                                                      (5, 0.31, 0.9, 8), (8, 0.0, 0.4, 8)])
def test_restriction_is_the_same_polynomial(n, a, b, degree):
    c = rng.normal(size=n + 1)
    M = bernstein_restriction(n, a, b, degree)
    s = rng.uniform(size=50)
    np.testing.assert_allclose(_bernstein(degree, s) @ (M @ c),
                               _bernstein(n, a + s * (b - a)) @ c, atol=1e-12)


@pytest.fixture(scope="module")
def bank():
    return AUBank()


def _detailed(bank):
    return [(cls, inst) for cls, spec in bank.lattices.items() if spec.detail is not None
            for inst in spec.instances]


def test_the_bundled_bank_has_detail_lattices_that_act(bank):
    assert {c for c, _ in _detailed(bank)} == {"field", "brow_ground", "eye_ground", "socket"}
    stack = bank.detail_stack("socket", "right")
    assert np.abs(stack[bank.names.index("AU5R")]).max() > 0.01
    # the edge control points never move: the detail motion vanishes on the box's edges
    assert not np.any(stack[:, [0, -1]]) and not np.any(stack[:, :, [0, -1]])


def test_composite_moves_as_the_two_lattices_together(bank):
    for cls, inst in _detailed(bank):
        motion = bank.motion(cls, inst)
        (_, _), (lattice, rel) = motion.sets()
        x0, y0, x1, y1 = lattice.box
        p = rng.uniform((x0, y0), (x1, y1), size=(200, 2))
        dsize = np.array([x1 - x0, y1 - y0])
        composite = lattice.weights_matrix(p) @ (rel * dsize).reshape(len(rel), -1, 2)
        np.testing.assert_allclose(composite, motion.motion(p), atol=1e-9)


def test_motion_is_continuous_across_the_detail_box_edge(bank):
    for cls, inst in _detailed(bank):
        motion = bank.motion(cls, inst)
        x0, y0, x1, y1 = motion.detail.box
        ys = np.linspace(y0, y1, 30)
        for x in (x0, x1):  # just inside and just outside the vertical edges
            inner = np.stack([np.full(30, x + (1e-7 if x == x0 else -1e-7)), ys], 1)
            outer = np.stack([np.full(30, x - (1e-7 if x == x0 else -1e-7)), ys], 1)
            np.testing.assert_allclose(motion.motion(inner), motion.motion(outer), atol=1e-4)


def test_rig_points_move_as_the_fitted_motion(bank):
    # Points on their class instance's own sets (not coupled pieces, not rigid emblems)
    # move exactly by class lattice plus detail lattice, in and out of the detail box.
    rig = MakeupRig(lianpu.PatternBank().makeup("cheng_yaojin"), bank)
    e = bank.preset("fear")
    alpha = rig.alpha(e)
    rest = rig.points(lianpu.Expression())
    moved = rig.points(e)
    offsets = [*rig.rig.offsets, rig.rig.size]
    checked = {True: 0, False: 0}
    for s, ((lattice, _), key) in enumerate(zip(rig.set_lattices, rig.sets, strict=True)):
        motion = rig.motions.get(key)
        if motion is None or motion.detail is None or lattice.box not in (
                motion.box, motion.detail.box):
            continue
        p = rest[offsets[s]:offsets[s + 1]]
        want = p + np.tensordot(alpha, motion.motion(p), 1)
        np.testing.assert_allclose(moved[offsets[s]:offsets[s + 1]], want, atol=1e-9)
        checked[lattice.box == motion.detail.box] += len(p)
    assert checked[True] > 100 and checked[False] > 100


@pytest.fixture
def folder(tmp_path):
    out = tmp_path / "au_bank"
    shutil.copytree(AUBank().folder, out, ignore=shutil.ignore_patterns("authoring"))
    return out


def _replace(path, old, new):
    text = path.read_text(encoding="utf-8")
    assert old in text
    path.write_text(text.replace(old, new, 1), encoding="utf-8")


@pytest.mark.parametrize(("old", "new", "message"), [
    ("detail = { box = [220, 480, 470, 660], degree = [8, 6] }",
     "detail = { box = [220, 480, 600, 660], degree = [8, 6] }", "inside the class box"),
    ("detail = { box = [220, 480, 470, 660], degree = [8, 6] }",
     "detail = { box = [220, 480, 470, 660], degree = [1, 6] }", "integers 2..12"),
    ("detail = { box = [220, 480, 470, 660], degree = [8, 6] }",
     "detail = { box = [220, 480, 470, 660] }", "degree"),
    ("detail = { box = [200, 820, 800, 1250], degree = [8, 6] }",
     "detail = { box = [210, 820, 800, 1250], degree = [8, 6] }", "symmetric"),
])
def test_bad_detail_specs_are_refused(folder, old, new, message):
    _replace(folder / "lattices.toml", old, new)
    with pytest.raises(AUBankError, match=message) as err:
        load_lattices(folder / "lattices.toml")
    assert "lattices.toml" in str(err.value) and "detail" in str(err.value)


def test_an_action_moving_a_detail_edge_is_refused(folder):
    path = folder / "actions" / "AU5R.toml"
    text = path.read_text(encoding="utf-8")
    start = text.index("detail_dx = [\n  [") + len("detail_dx = [\n  [")
    path.write_text(text[:start] + "0.5" + text[text.index(",", start):], encoding="utf-8")
    with pytest.raises(AUBankError, match="edge control points of the detail lattice") as err:
        AUBank(folder)
    assert "AU5R.toml" in str(err.value)


def test_detail_displacements_need_a_detail_lattice_and_both_axes(folder):
    path = folder / "actions" / "AU5R.toml"
    text = path.read_text(encoding="utf-8")
    path.write_text(re.sub(r"detail_dy = \[.*?\n\]\n", "", text, count=1, flags=re.S),
                    encoding="utf-8")
    with pytest.raises(AUBankError, match="detail_dx without detail_dy"):
        AUBank(folder)
    path.write_text(text, encoding="utf-8")
    _replace(folder / "lattices.toml",
             "detail = { box = [220, 480, 470, 660], degree = [8, 6] }\n", "")
    with pytest.raises(AUBankError, match="has no detail lattice"):
        AUBank(folder)
