"""Applying expressions to makeups: binding, the fused rig, tolerance, rendering, CLI."""

import numpy as np
import pytest

import lianpu
from lianpu import _reference
from lianpu.au.aubank import AUBank
from lianpu.au.expression import Expression, presets
from lianpu.cli.main import main
from lianpu.render.files import makeup_svg, rasterize_makeup
from lianpu.rig.express import MakeupRig, express, refine_polyline


@pytest.fixture(scope="module")
def patterns():
    return lianpu.PatternBank()


@pytest.fixture(scope="module")
def bank():
    return AUBank()


@pytest.fixture(scope="module")
def rig(patterns, bank):
    return MakeupRig(patterns.makeup("jiang_wei"), bank)


def _seg_distance(q, a, b):
    """Distance of each point of q (M, 2) to the closed polyline with edges a -> b."""
    ab = b - a
    t = np.einsum("mnc,nc->mn", q[:, None] - a[None], ab) / np.maximum(
        np.einsum("nc,nc->n", ab, ab), 1e-300)
    t = np.clip(t, 0, 1)
    d = q[:, None] - (a[None] + t[..., None] * ab[None])
    return np.sqrt((d**2).sum(-1)).min(axis=1)


def _bezier(ctrl, t):
    u = 1 - t
    c = ctrl[:, None]
    return (u[None, :, None] ** 3 * c[:, :, 0] + 3 * (u**2 * t)[None, :, None] * c[:, :, 1]
            + 3 * (u * t**2)[None, :, None] * c[:, :, 2] + t[None, :, None] ** 3 * c[:, :, 3])


@pytest.mark.parametrize("cls,key,spec", [
    ("interior", "mouth/interior/kou_qiang", "AU27"),
    ("interior", "mouth/interior/kou_qiang", "surprise"),
    ("teeth", "mouth/teeth/ya_chi", "AU27"),
    ("mouth_corner", "mouth/mouth_corner/qiao_zui", "AU12R,AU26"),
    ("brow", "brow/brow/bang_chui_mei", "angry"),
    ("eyeball", "eye/eyeball/yan_qiu", "AU45R"),
])
def test_deformed_polyline_within_tolerance_of_exactly_deformed_curve(
        patterns, bank, cls, key, spec):
    tol = 0.1
    spec_ = bank.lattices[cls]
    lattice = spec_.lattice(spec_.instances[0])
    size = np.array(spec_.size)
    stack = bank.stack(cls, spec_.instances[0])
    e = lianpu.parse_expression(spec, bank)
    dP = np.tensordot(e.vector(bank.names), stack, 1) * size
    for ctrl in patterns.pattern(key).subpaths:
        pts = refine_polyline(ctrl, lattice, stack * size, tol)
        moved = lattice.deform(pts, dP)
        curve = _bezier(np.asarray(ctrl), np.linspace(0, 1, 400)).reshape(-1, 2)
        exact = lattice.deform(curve, dP)
        err = _seg_distance(exact, moved, np.roll(moved, -1, axis=0))
        assert err.max() <= tol + 1e-9, err.max()


def test_refinement_is_needed_where_the_mouth_opens(patterns, bank):
    # Without refinement the plain flattening drifts out of tolerance under a wide-open mouth.
    spec = bank.lattices["interior"]
    lattice = spec.lattice()
    dP = bank.displacement("AU27", "interior") * np.array(spec.size)
    ctrl = patterns.pattern("mouth/interior/kou_qiang").subpaths[0]
    plain = lianpu.flatten_cubics(ctrl, 0.1)[0]
    moved = lattice.deform(plain, dP)
    exact = lattice.deform(_bezier(np.asarray(ctrl), np.linspace(0, 1, 400)).reshape(-1, 2),
                           dP)
    assert _seg_distance(exact, moved, np.roll(moved, -1, axis=0)).max() > 0.1
    refined = refine_polyline(ctrl, lattice, dP[None], 0.1)
    assert len(refined) > len(plain)


def _pattern_class(drawing, shape):
    group = drawing.layout.groups[drawing.layout.group_index[shape.group]]
    key = dict(group.attrs).get("data-pattern")
    return key.split("/")[1] if key else None


def test_neutral_is_the_makeup(rig, patterns):
    d = rig.drawing(Expression())
    base = patterns.makeup("jiang_wei")
    assert d.layout is rig.layout and not d.cubic
    keys = [dict(g.attrs).get("data-pattern") for g in d.layout.groups]
    assert [k for k in keys if k] == [ly.pattern.key for ly in base.layers]
    for i, old in enumerate(base.layers):
        rings = sum(len(s.polylines) for s in d.shapes if s.group == base.layer_id(i))
        assert rings == sum(len(s.subpaths) for s in old.pattern.shapes) * (2 if old.mirror
                                                                            else 1)
    # The neutral polylines lie on the bank curves: the makeup's own drawing, flattened.
    np.testing.assert_allclose(d.bounds, base.drawing().polylines(0.1).bounds, atol=0.2)


def test_frames_in_one_call_match_single_evaluations(rig, bank):
    table = presets(bank)
    frames = [table["angry"].at(g) for g in (0.0, 0.3, 0.6, 1.0)]
    batch = rig.points(frames)
    assert batch.shape == (4, rig.rig.size, 2)
    for f, e in zip(batch, frames, strict=True):
        np.testing.assert_array_equal(f, rig.points(e))
    np.testing.assert_allclose(batch[0], rig.points(Expression()))
    # Linear in the global intensity.
    np.testing.assert_allclose(batch[2] - batch[0], 2 * (batch[1] - batch[0]), atol=1e-9)


def test_rig_matches_the_numpy_twin(patterns, bank):
    spec = bank.lattices["socket"]
    pts = patterns.pattern("fang_jiao_zhi_yan_wo").flatten(0.5)[0]
    alpha = presets(bank)["angry"].vector(bank.names)
    stack = bank.stack("socket", "right")
    rig = lianpu.Rig(len(bank.names))
    rig.add(spec.lattice("right").bind(pts), stack)
    ref_dp = _reference.accumulate(stack, alpha, spec.size)
    ref = _reference.Lattice(spec.box, spec.degree).deform(pts, ref_dp)
    np.testing.assert_allclose(rig.evaluate(alpha), ref, atol=1e-9)


def _area(points):
    x, y = points[:, 0], points[:, 1]
    return 0.5 * abs(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


def test_mouth_opens_and_teeth_show(rig, bank):
    def areas(d):
        out = {}
        for shape in d.shapes:
            cls = _pattern_class(d, shape)
            if cls in ("interior", "teeth"):
                out[cls] = out.get(cls, 0.0) + sum(_area(r) for r in shape.polylines)
        return out

    rest = areas(rig.drawing(Expression()))
    for au, factor in (("AU25", 1.5), ("AU26", 2.0), ("AU27", 3.0), ("AU29", 1.2)):
        opened = areas(rig.drawing(Expression({au: 1.0})))
        assert opened["interior"] > factor * rest["interior"], au
        assert opened["teeth"] > rest["teeth"], au


def test_asymmetric_expression_moves_one_side(rig, bank):
    d = rig.drawing(presets(bank)["contempt"])
    base = rig.drawing(Expression())
    corner = [k for k, s in enumerate(d.shapes) if _pattern_class(d, s) == "mouth_corner"]
    right, left = d.shapes[corner[0]].polylines[0], d.shapes[corner[-1]].polylines[-1]
    r0, l0 = base.shapes[corner[0]].polylines[0], base.shapes[corner[-1]].polylines[-1]
    assert np.abs(right - r0).max() > 5
    # The left strokes follow the lips (au_bank/coupling.toml), whose left end the right
    # smile drags a few units; their own lattice does not move.
    lips = [k for k, s in enumerate(d.shapes) if _pattern_class(d, s) == "interior"][0]
    m0, m1 = base.shapes[lips].polylines[0], d.shapes[lips].polylines[0]
    lips_left = np.hypot(*(m1 - m0)[m0[:, 0] > 585].T).max()
    assert np.hypot(*(left - l0).T).max() < lips_left + 1.0 < 0.2 * np.abs(right - r0).max()


def test_deformed_makeup_renders(rig, bank):
    d = rig.drawing(presets(bank)["surprise"].at(0.6))
    image = rasterize_makeup(d, 96, ss=2)
    assert image.shape == (120, 96, 4)
    assert "<g id=\"layer-" in makeup_svg(d)
    happy = express(rig.makeup, "happy", au_bank=bank, intensity=0.5)
    assert dict(happy.attrs)["data-makeup"] == "jiang_wei"
    # A warm express reuses the makeup's bound rig: the same layout comes back.
    assert express(rig.makeup, "sad", au_bank=bank).layout is happy.layout


def test_cli_aus(capsys, bank):
    assert main(["aus"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert len(lines) == 50
    name, side, facs_name, classes = lines[0].split("\t")
    assert (name, side, facs_name) == ("AU1R", "R", "Inner brow raiser")
    assert {"brow", "socket", "forehead"} <= set(classes.split(","))
    for line in lines:
        for cls in line.split("\t")[3].split(","):
            assert cls in bank.lattices


def test_cli_expressions(capsys):
    assert main(["expressions"]) == 0
    names = [line.split("\t")[0] for line in capsys.readouterr().out.splitlines()]
    assert names == ["neutral", "happy", "sad", "angry", "surprise", "fear", "disgust",
                     "contempt"]


@pytest.mark.parametrize("suffix", ["svg", "png"])
def test_cli_render_expression(tmp_path, capsys, suffix):
    out = tmp_path / f"out.{suffix}"
    assert main(["render", "--makeup", "guan_yu", "--expression", "angry", "--intensity",
                 "0.6", "--size", "64", "-o", str(out)]) == 0
    assert out.stat().st_size > 100
    out2 = tmp_path / f"list.{suffix}"
    assert main(["render", "--makeup", "guan_yu", "--expression", "AU12R=0.8,AU6=0.5",
                 "--size", "64", "-o", str(out2)]) == 0


def test_cli_render_bad_expression(tmp_path, capsys):
    assert main(["render", "--makeup", "guan_yu", "--expression", "AU12R=60",
                 "-o", str(tmp_path / "x.svg")]) == 2
    assert "AU12R: expected a number in [0, 1]" in capsys.readouterr().err


def test_cli_lattices_check(capsys):
    assert main(["au-bank", "lattices", "--check"]) == 0
    assert "0 problems" in capsys.readouterr().out
