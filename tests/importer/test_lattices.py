"""Imported patterns that leave today's class boxes: grown lattices, every action carried over."""

import contextlib
import io

import numpy as np
import pytest

import lianpu
from lianpu.bank.drawing import Drawing, FilledShape
from lianpu.cli.main import main
from lianpu.importer import import_drawing
from lianpu.importer.lattices import reexpress

BANK = lianpu.PatternBank()
LIFT = np.array([60.0, -120.0])  # the brows raised and spread: out of the brow box


def _raised_brows(makeup):
    shapes = []
    for s in makeup.drawing().shapes:
        subs = s.subpaths
        if "brow" in s.label and "wo_can_mei" in s.group:
            side = -1.0 if s.subpaths[0][..., 0].max() <= 500 else 1.0
            subs = tuple(np.asarray(sub) + LIFT * [side, 1.0] for sub in subs)
        shapes.append(FilledShape(s.id, s.label, s.group, s.fill, s.opacity, s.fill_rule,
                                  subpaths=subs))
    return Drawing.from_shapes(shapes, title=makeup.title)


@pytest.fixture(scope="module")
def grown(tmp_path_factory):
    out = tmp_path_factory.mktemp("grown") / "bank"
    result = import_drawing(_raised_brows(BANK.makeup("guan_yu")), out, id="raised_brows")
    return out, result


def test_only_the_brow_lattice_grows_and_holds_the_new_brows(grown):
    out, result = grown
    assert list(result.lattices.grown) == ["brow"]
    old, new = result.lattices.grown["brow"]
    assert new[0] <= old[0] and new[1] < old[1] and new[2] >= old[2] and new[3] >= old[3]
    brow = next(p for p in result.patterns if p.class_ == "brow")
    x0, y0, x1, y1 = brow.right_bounds
    assert new[0] <= x0 - 8 + 1 and new[1] <= y0 - 8 + 1  # padded like the bank's boxes
    # The written AU bank loads, and every pattern of both folders lies in its box.
    folder = lianpu.PatternBank(out)
    assert folder.check().ok
    lianpu.AUBank(out / "au_bank", pattern_bank=folder)
    with pytest.raises(lianpu.AUBankError, match="outside the brow lattice box"):
        lianpu.AUBank(pattern_bank=folder)  # today's boxes do not hold the new brows


def test_every_action_moves_the_old_box_exactly_as_before(grown):
    out, result = grown
    before, after = lianpu.AUBank(), lianpu.AUBank(out / "au_bank")
    old_spec, new_spec = before.lattices["brow"], after.lattices["brow"]
    rng = np.random.default_rng(7)
    moved = 0
    for inst in old_spec.instances:
        old, new = old_spec.lattice(inst), new_spec.lattice(inst)
        x0, y0, x1, y1 = old.box
        pts = rng.uniform([x0, y0], [x1, y1], size=(200, 2))
        for au in before.names:
            D0 = before.displacement(au, "brow", inst)
            D1 = after.displacement(au, "brow", inst)
            a = old.deform(pts, D0 * np.array(old_spec.size))
            b = new.deform(pts, D1 * np.array(new_spec.size))
            np.testing.assert_allclose(b, a, rtol=0, atol=1e-9)
            moved += bool(np.any(D0))
    assert moved > 10
    # The other classes' actions are the bundled ones, bit for bit.
    for au in before.names:
        for cls in ("socket", "field"):
            assert np.array_equal(before.displacement(au, cls), after.displacement(au, cls))
    assert result.lattices.residual < 1e-9
    assert any("re-checked" in line for line in result.lattices.report())


def test_reexpress_is_exact_for_a_larger_box():
    rng = np.random.default_rng(3)
    old = lianpu.Lattice((10, 20, 110, 90), (3, 2))
    new = lianpu.Lattice((-40, 0, 130, 200), (3, 2))
    dP = rng.normal(size=(4, 3, 2))
    T, err = reexpress(old, new)
    dP_new = (T @ dP.reshape(-1, 2)).reshape(dP.shape)
    pts = rng.uniform([10, 20], [110, 90], size=(100, 2))
    np.testing.assert_allclose(new.deform(pts, dP_new), old.deform(pts, dP), atol=1e-10)
    assert err < 1e-10


def test_the_folders_makeup_uses_its_own_au_bank(grown, tmp_path):
    out, _ = grown
    imported = lianpu.PatternBank(out).makeup("raised_brows")
    rig = lianpu.MakeupRig(imported)
    assert rig.au_bank.folder == out / "au_bank"
    # The raised brows move under an expression that raises brows (none of their points
    # lies outside the grown box, where nothing would move).
    raised = rig.drawing(lianpu.parse_expression("AU1=1, AU2=1", rig.au_bank))
    rest = rig.drawing(lianpu.parse_expression("neutral", rig.au_bank))
    brows = [g.id for g in rest.layout.groups if "_brow_" in g.id]
    assert brows
    moved = raised.select(brows).points - rest.select(brows).points
    assert np.abs(moved).max() > 5  # canvas units
    png = tmp_path / "x.png"
    err = io.StringIO()
    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(err):
        status = main(["render", "--bank", str(out), "--makeup", "raised_brows",
                       "--expression", "angry", "--size", "96", "-o", str(png)])
    assert status == 0, err.getvalue()
    assert png.stat().st_size > 0


def test_actions_that_fold_on_a_thin_grown_box_are_refitted_fold_free(tmp_path):
    # The drawing's lips are taller than the 34-unit mouth-interior box: the exact
    # re-expression of the mouth-opening AUs folds in the grown margin, the refit does not.
    from paths import ROOT

    result = import_drawing(ROOT / "tests" / "data" / "inkscape" / "layers_css.svg",
                            tmp_path / "bank")
    growth = result.lattices
    assert "interior" in growth.grown and growth.refitted and not growth.folds
    written = lianpu.AUBank(tmp_path / "bank" / "au_bank")
    before = lianpu.AUBank()
    spec, old_spec = written.lattices["interior"], before.lattices["interior"]
    lat, old = spec.lattice("centre"), old_spec.lattice("centre")
    x0, y0, x1, y1 = spec.box
    xs, ys = np.meshgrid(np.linspace(x0, x1, 33), np.linspace(y0, y1, 33))
    grid = np.column_stack([xs.ravel(), ys.ravel()])
    ox0, oy0, ox1, oy1 = old_spec.box
    inside = np.column_stack([np.linspace(ox0, ox1, 50), np.linspace(oy0, oy1, 50)])
    for au, cls, inst, change in growth.refitted:
        dP = written.displacement(au, cls, inst) * np.array(spec.size)
        assert lat.jacobian_det(grid, dP).min() > 0, au
        dP0 = before.displacement(au, cls, inst) * np.array(old_spec.size)
        moved = np.abs(lat.deform(inside, dP) - old.deform(inside, dP0)).max()
        # The report measured on its own grid; these points lie between its nodes.
        assert moved <= 1.1 * change + 1e-9, au
    assert any("refitted" in line for line in growth.report())


def test_which_folders_carry_an_au_bank(grown, tmp_path):
    from lianpu.au.aubank import bank_au_folder

    out, _ = grown
    assert bank_au_folder(out) == out / "au_bank"
    assert bank_au_folder(tmp_path) is None and bank_au_folder(None) is None
    # Bundled makeups and makeups built in Python keep the bundled AU bank.
    assert lianpu.AUBank.for_makeup(BANK.makeup("guan_yu")) is lianpu.AUBank.bundled()
    made = BANK.new_makeup("made_here", "试", "Trial", {"main": "zhu_hong"})
    assert lianpu.AUBank.for_makeup(made) is lianpu.AUBank.bundled()
