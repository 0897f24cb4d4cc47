"""One-sided patterns (``data-side="left"``, patterns/SIDES.md): reading, boxes, binding."""

import shutil

import numpy as np
import pytest

from lianpu.au.aubank import AUBank
from lianpu.au.expression import parse_expression
from lianpu.au.lattices import check_lattices, load_lattices
from lianpu.bank.patternbank import PatternBank
from lianpu.bank.svgfile import parse_pattern_svg
from lianpu.errors import SvgError
from lianpu.render.files import rasterize_makeup
from lianpu.rig.express import MakeupRig
from paths import ROOT, TESTS

REPO = ROOT
DATA = TESTS / "data" / "bank"


@pytest.fixture(scope="module")
def real():
    return PatternBank()


@pytest.fixture(scope="module")
def aus():
    return AUBank()


def _d(pattern):
    out = []
    for sub in pattern.subpaths:
        out.append("M{:.17g},{:.17g}".format(*sub[0, 0]))
        out += ["C" + " ".join("{:.17g},{:.17g}".format(*q) for q in seg[1:]) for seg in sub]
        out.append("Z")
    return " ".join(out)


def _svg(pattern, side, ident="zuo_mei", cls=None, region=None, layer=None):
    cls = cls or pattern.class_
    return (f'<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 1000 1250" '
            f'data-id="{ident}" data-class="{cls}" data-region="{region or pattern.region}" '
            f'data-layer="{layer or pattern.layer}" data-side="{side}" '
            f'data-role="{pattern.role}" data-name-zh="左眉" data-name-en="left brow">'
            f'<title>左眉 left brow</title><path d="{_d(pattern)}"/></svg>')


@pytest.fixture(scope="module")
def left_brow(real):
    """直眉 redrawn on the subject's left: the mirror image of the right one, read from SVG."""
    return parse_pattern_svg(_svg(real.pattern("brow/brow/zhi_mei").mirrored(), "left"))


def test_a_left_pattern_is_read(left_brow, real):
    assert left_brow.side == "left"
    assert left_brow.bounds[0] >= 500
    right = real.pattern("brow/brow/zhi_mei")
    assert np.allclose(left_brow.right_bounds, right.bounds, atol=1e-9)
    assert right.right_bounds == right.bounds


def test_a_left_pattern_lies_on_the_left(real):
    right = real.pattern("brow/brow/zhi_mei")
    with pytest.raises(SvgError, match="'left' pattern lies on the subject's left"):
        parse_pattern_svg(_svg(right, "left"))


def test_left_is_for_bilateral_classes_only(real):
    emblem = real.pattern("forehead/forehead/yue_ya")
    with pytest.raises(SvgError, match="data-side: expected 'centre'"):
        parse_pattern_svg(_svg(emblem, "left"))
    with pytest.raises(SvgError, match="data-side: expected 'right' or 'centre' or 'left'"):
        parse_pattern_svg(_svg(real.pattern("ground/brow_ground/zhi_mei_di"), "up"))


def test_a_left_pattern_is_painted_once(left_brow, real):
    m = real.new_makeup("t", "试", "test", {"black": "mo_hei"}).add(left_brow)
    assert m.layers[0].mirror is False
    assert m.layers[0].painted == (left_brow,)


def _rings(rig, expression):
    """The deformed rings of the makeup's first layer (both copies of a mirrored one)."""
    layer = rig.makeup.layer_id(0)
    return [r for s in rig.drawing(expression).shapes if s.group == layer for r in s.polylines]


@pytest.mark.parametrize("spec", ["AU1L", "AU4L,AU2L=0.5", "AU1R", "angry", "contempt"])
def test_a_left_pattern_moves_as_the_mirrored_copy(left_brow, real, aus, spec):
    """Bound to the left lattice instance and moved by the left AUs: exactly as the mirror
    image of the right pattern moves."""
    colours = {"black": "mo_hei"}
    one_sided = real.new_makeup("a", "甲", "a", colours).add(left_brow)
    mirrored = real.new_makeup("b", "乙", "b", colours).add("brow/brow/zhi_mei", mirror=True)
    e = parse_expression(spec, aus)
    got = _rings(MakeupRig(one_sided, aus), e)
    want = _rings(MakeupRig(mirrored, aus), e)[1:]
    assert len(got) == len(want)
    for g, w in zip(got, want, strict=True):
        assert g.shape == w.shape
        assert np.abs(g - w).max() < 1e-9


def test_only_the_left_aus_move_it(left_brow, real, aus):
    m = real.new_makeup("a", "甲", "a", {"black": "mo_hei"}).add(left_brow)
    rig = MakeupRig(m, aus)
    assert ("brow", "left") in rig.instances and ("brow", "right") not in rig.instances
    rest, right, left = (np.concatenate(_rings(rig, parse_expression(s, aus)))
                         for s in ("neutral", "AU1R,AU4R", "AU1L,AU4L"))
    assert np.abs(right - rest).max() < 1e-9
    assert np.abs(left - rest).max() > 2


def test_boxes_hold_left_patterns_on_the_authored_side(tmp_path, left_brow):
    root = tmp_path / "bank"
    shutil.copytree(DATA, root)
    before = PatternBank(root, bundled=False)
    folder = root / "brow" / "brow"
    right_key = next(k for k in before.keys() if k.startswith("brow/brow/"))
    right = before.pattern(right_key)
    (folder / "zuo_mei.svg").write_text(_svg(right.mirrored(), "left"), encoding="utf-8")
    after = PatternBank(root, bundled=False)
    report = after.check()
    assert report.ok, str(report)
    assert after.pattern("brow/brow/zuo_mei").side == "left"
    assert np.allclose(after.class_box("brow"), before.class_box("brow"), atol=1e-9)


def test_the_bundled_bank_and_its_lattices_agree(real):
    assert check_lattices(load_lattices(REPO / "au_bank" / "lattices.toml"), real) == []


def test_the_slanting_face_has_its_own_left_side(real, aus):
    m = real.makeup("zheng_ziming")
    sides = {ly.pattern.side for ly in m.layers}
    assert {"left", "right", "centre"} <= sides
    one_sided = {ly.pattern.class_ for ly in m.layers if ly.pattern.side == "left"}
    assert all(not ly.mirror for ly in m.layers if ly.pattern.class_ in one_sided)
    rig = MakeupRig(m, aus)
    for cls in ("brow", "socket", "brow_ground", "eye_ground", "mouth_corner", "cheek"):
        assert (cls, "left") in rig.instances, cls
    image = rasterize_makeup(rig.drawing(parse_expression("angry", aus)), 64)
    assert image.shape[1] == 64
