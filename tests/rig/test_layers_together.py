"""Layers that move together: coupled classes, rigid emblems, and the slivers they prevent."""

import shutil

import numpy as np
import pytest

import lianpu
from lianpu.au.aubank import AUBank
from lianpu.au.coupling import coupling_order, load_coupling
from lianpu.bank.svgfile import read_pattern_svg
from lianpu.errors import AUBankError, SvgError
from lianpu.rig.couple import fold_free_mixes, inside_rings, similarity_fit
from lianpu.rig.express import MakeupRig
from paths import ROOT
from slivers import sliver_fraction

#: The slivers' ceiling: a share of the face's pixels at 512 px.
MAX_SLIVERS = 0.0005
RIGID = {"lu_zhishen": "she_li_zhu", "jiang_wei": "tai_ji", "dian_wei": "shuang_ji",
         "bao_zheng": "yue_ya"}


@pytest.fixture(scope="module")
def bank():
    return AUBank()


@pytest.fixture(scope="module")
def patterns():
    return lianpu.PatternBank()


@pytest.fixture(scope="module")
def uncoupled(tmp_path_factory):
    """The bundled bank without its coupling.toml."""
    folder = tmp_path_factory.mktemp("uncoupled") / "bank"
    shutil.copytree(AUBank().folder, folder, ignore=shutil.ignore_patterns("authoring", "fit"))
    (folder / "coupling.toml").unlink()
    return AUBank(folder)


def _distortion(p0, p1):
    """RMS distance of ``p1`` from the best-fit similarity image of ``p0``, canvas units."""
    fit = p0 + similarity_fit(p0, (p1 - p0)[None])[0]
    return float(np.sqrt(np.mean(np.sum((p1 - fit) ** 2, axis=1))))


def _group_points(rig, drawing, pattern_id):
    lay = drawing.layout
    return np.concatenate([r for k, g in enumerate(lay.shape_groups)
                           if lay.groups[int(g)].id.endswith(pattern_id)
                           for r in drawing.rings(k)])


# -- the declaration ----------------------------------------------------------------------
def test_bundled_coupling(bank):
    c = bank.coupling
    assert {"field", "mouth_corner", "eyeball", "forehead"} <= set(c)
    assert "interior" in c["mouth_corner"] and "brow_ground" in c["field"]
    order = list(c)
    assert order.index("mouth_corner") < order.index("field")  # leaders first


@pytest.mark.parametrize("text, match", [
    ("[nope]\nleaders = { brow = 10 }", "unknown class"),
    ("[field]\nleaders = { nope = 10 }", "unknown class"),
    ("[field]\nleaders = { field = 10 }", "cannot follow itself"),
    ("[field]\nleaders = { brow = -1 }", "positive reach"),
    ("[field]\nleaders = {}", "expected a table"),
    ("[field]\nleaders = { brow = 10 }\nextra = 1", "extra"),
    ("[field]\nleaders = { brow = 10 }\n[brow]\nleaders = { field = 5 }", "cycle"),
    ('[pupil]\nleaders = { eyeball = 10 }\nkeep_own = "AU61"',
     r"keep_own: expected a list of distinct AU names"),
    ('[pupil]\nleaders = { eyeball = 10 }\nkeep_own = ["AU61", "AU61"]', "keep_own: .*distinct"),
    ('[pupil]\nleaders = { eyeball = 10 }\nkeep_own = ["AU99"]', "keep_own: 'AU99' is not an AU"),
])
def test_broken_coupling_is_refused(tmp_path, bank, text, match):
    path = tmp_path / "coupling.toml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(AUBankError, match=match) as info:
        load_coupling(path, bank.lattices, bank.aus)
    assert "coupling.toml" in str(info.value)


def test_a_bank_without_coupling_moves_layers_on_their_own(uncoupled, patterns):
    assert dict(uncoupled.coupling) == {}
    rig = MakeupRig(patterns.makeup("huang_gai"), uncoupled)
    assert rig.coupling_report == {}


def test_coupling_order_refuses_cycles():
    assert coupling_order({"a": {"b": 1}, "b": {"c": 1}}) == ["b", "a"]
    with pytest.raises(AUBankError, match="a -> b -> a"):
        coupling_order({"a": {"b": 1}, "b": {"a": 1}})


def test_inside_rings():
    ring = np.array([[0.0, 0.0], [10, 0], [10, 10], [0, 10]])
    hole = ring * 0.4 + 3
    pts = np.array([[1.0, 1.0], [5.0, 5.0], [11.0, 5.0], [5.0, -1.0]])
    assert inside_rings(pts, [ring]).tolist() == [True, True, False, False]
    assert inside_rings(pts, [ring, hole]).tolist() == [True, False, False, False]


# -- coupled followers --------------------------------------------------------------------
@pytest.mark.parametrize("preset", ["happy", "surprise", "contempt"])
def test_mouth_corner_strokes_follow_the_lips(bank, patterns, uncoupled, preset):
    """黄盖: where the hooks meet the mouth they move as the mouth does."""
    makeup = patterns.makeup("huang_gai")
    rig = MakeupRig(makeup, bank)
    assert ("mouth_corner", "right") in rig.coupling_report
    still = rig.drawing(bank.preset("neutral"))
    moved = rig.drawing(bank.preset(preset))
    hooks0 = _group_points(rig, still, "chui_zui")
    hooks1 = _group_points(rig, moved, "chui_zui")
    mouth0 = _group_points(rig, still, "kou_qiang")
    mouth1 = _group_points(rig, moved, "kou_qiang")
    # the hook points within 3 units of the mouth's outline, and the mouth points beside them
    d = np.hypot(*(hooks0[:, None] - mouth0[None]).transpose(2, 0, 1))
    near = d.min(axis=1) < 3
    assert near.sum() >= 4
    k = d.argmin(axis=1)[near]
    gap = np.hypot(*((hooks1[near] - hooks0[near]) - (mouth1[k] - mouth0[k])).T)
    # without the coupling the hooks' own lattice leaves them many units apart (its rig has
    # fewer points, the coupled pieces being refined for their own motion: the nearest)
    own = MakeupRig(makeup, uncoupled)
    lone0 = _group_points(own, own.drawing(bank.preset("neutral")), "chui_zui")
    lone1 = _group_points(own, own.drawing(bank.preset(preset)), "chui_zui")
    j = np.hypot(*(hooks0[near][:, None] - lone0[None]).transpose(2, 0, 1)).argmin(axis=1)
    lone_gap = np.hypot(*((lone1[j] - lone0[j]) - (mouth1[k] - mouth0[k])).T)
    # measured, units at most and RMS, coupled against on their own: happy 3.5 and 1.8
    # against 3.8 and 2.1, surprise 4.7 and 3.1 against 15.7 and 7.7, contempt 2.5 and 0.8
    # against 9.0 and 5.7
    assert gap.max() < lone_gap.max()
    assert np.sqrt(np.mean(gap**2)) < 0.9 * np.sqrt(np.mean(lone_gap**2))


def _fold_free(rig, bank):
    mixes = fold_free_mixes(bank)
    offsets = [*rig.rig.offsets, rig.rig.size]
    rest = rig.points(bank.preset("neutral"))
    for s, ((lattice, D), key) in enumerate(zip(rig.set_lattices, rig.sets, strict=True)):
        if key is None:
            continue
        pts = rest[offsets[s]:offsets[s + 1]]
        size = np.array([lattice.box[2] - lattice.box[0], lattice.box[3] - lattice.box[1]])
        for alpha in mixes:
            det = lattice.jacobian_det(pts, np.tensordot(alpha, D, 1) * size)
            assert det.min() > 0, (rig.makeup.id, key, s)


FAST_MAKEUPS = ["jiang_wei", "huang_gai", "sun_wukong"]


@pytest.mark.parametrize("makeup_id", FAST_MAKEUPS)
def test_coupled_rig_fold_free(bank, patterns, makeup_id):
    _fold_free(MakeupRig(patterns.makeup(makeup_id), bank), bank)


@pytest.mark.slow
def test_coupled_rig_fold_free_on_every_makeup(bank, patterns):
    for makeup in patterns.makeups():
        _fold_free(MakeupRig(makeup, bank), bank)


# -- rigid emblems ------------------------------------------------------------------------
def test_rigid_marks_are_read(patterns):
    for pattern_id in RIGID.values():
        assert patterns.pattern(f"forehead/forehead/{pattern_id}").motion == "rigid"
    assert patterns.pattern("brow/brow/zhi_mei").motion == "lattice"


def test_a_bad_motion_is_refused(tmp_path):
    src = (ROOT / "patterns/forehead/forehead/she_li_zhu.svg").read_text(encoding="utf-8")
    path = tmp_path / "she_li_zhu.svg"
    path.write_text(src.replace('data-motion="rigid"', 'data-motion="wobbly"'),
                    encoding="utf-8")
    with pytest.raises(SvgError, match="data-motion"):
        read_pattern_svg(path)


@pytest.mark.parametrize("makeup_id", sorted(RIGID))
def test_rigid_emblems_keep_their_shape(bank, patterns, makeup_id):
    rig = MakeupRig(patterns.makeup(makeup_id), bank)
    spec = bank.lattices["forehead"]
    lattice, stack = spec.lattice("centre"), bank.stack("forehead") * np.array(spec.size)
    pid = RIGID[makeup_id]
    p0 = _group_points(rig, rig.drawing(bank.preset("neutral")), pid)
    rng = np.random.default_rng(15)
    mixes = [bank.preset(n) for n in ("fear", "angry", "surprise", "sad")]
    worst_lattice = 0.0
    for e in mixes:
        p1 = _group_points(rig, rig.drawing(e), pid)
        assert _distortion(p0, p1) < 1e-6  # a similarity, exactly
        dP = np.tensordot(rig.alpha(e), stack, 1)  # the class's lattice alone
        worst_lattice = max(worst_lattice, _distortion(p0, lattice.deform(p0, dP)))
    # any mix too: the fit is linear in the motion, a sum of similarities is one
    alpha = rng.uniform(0, 1, len(bank.names))
    p1 = rig.points(lianpu.Expression(dict(zip(bank.names, alpha, strict=True))))
    d = rig.drawing_at(p1)
    assert _distortion(p0, _group_points(rig, d, pid)) < 1e-6
    # ...where the lattice alone squashes it by a visible amount
    assert worst_lattice > 0.3


# -- the slivers --------------------------------------------------------------------------
def _slivers(bank, patterns, makeup_id, presets):
    rig = MakeupRig(patterns.makeup(makeup_id), bank)
    return {p: sliver_fraction(rig, bank.preset(p)) for p in presets}


@pytest.mark.parametrize("makeup_id, preset", [("jiang_wei", "angry"),
                                               ("cheng_yaojin", "surprise")])
def test_no_slivers_at_the_temples(bank, patterns, makeup_id, preset):
    got = _slivers(bank, patterns, makeup_id, [preset])[preset]
    assert got <= MAX_SLIVERS, (makeup_id, preset, got)


# Known misses of the ceiling: none. 程咬金's brow grounds under sad measured 0.065 to 0.111 %
# over the bank's revisions while the measure took a drawn edge of the face up to 30 units
# off for the field's motion (tests/slivers.py, _carried_outline); at 15 units, 0.003 %.
# The test fails when a case joins, or when one grows past what it is now.
KNOWN_SLIVERS: dict[tuple[str, str], float] = {}


def test_slivers_open_without_the_coupling(patterns, uncoupled):
    # The measure can fail: without coupling.toml the field stays behind its grounds.
    # Measured: 0.100 % under 姜维's angry, 0.091 % under 程咬金's surprise.
    for makeup_id, preset in [("jiang_wei", "angry"), ("cheng_yaojin", "surprise")]:
        got = _slivers(uncoupled, patterns, makeup_id, [preset])[preset]
        assert got > 1.5 * MAX_SLIVERS, (makeup_id, preset, got)


@pytest.mark.slow
def test_no_slivers_under_any_preset(bank, patterns):
    bad = {}
    presets = [p for p in bank.presets() if p != "neutral"]
    for makeup in patterns.makeups():
        for p, f in _slivers(bank, patterns, makeup.id, presets).items():
            if f > MAX_SLIVERS:
                bad[(makeup.id, p)] = f
    assert set(bad) == set(KNOWN_SLIVERS), bad
    assert all(f <= KNOWN_SLIVERS[k] for k, f in bad.items()), bad


# -- the flattening tolerance under the coupled motion --------------------------------------
def _bezier_at(ctrl, seg, t):
    c = ctrl[seg]
    u, t = (1.0 - t)[:, None], t[:, None]
    return u**3 * c[:, 0] + 3 * u * u * t * c[:, 1] + 3 * u * t * t * c[:, 2] + t**3 * c[:, 3]


def _chord_distance(q, a, b):
    """Distance of each point of ``q`` (M, K, 2) to its own chord from ``a`` to ``b`` (M, 2)."""
    ab = (b - a)[:, None]
    s = np.einsum("mkc,mkc->mk", q - a[:, None], ab) / np.maximum(
        np.einsum("mkc,mkc->mk", ab, ab), 1e-300)
    return np.linalg.norm(q - (a[:, None] + np.clip(s, 0, 1)[..., None] * ab), axis=2)


def _chord_errors(rig, expression):
    """Per ring, the largest distance of the exactly deformed curve from the deformed polyline.

    Every edge whose two points are bound to the same Rig set (a class lattice, a follower's
    piece, a rigid pattern) is sampled densely on its curve; the samples are deformed by that
    set's own lattice and displacements, and measured against the edge's own deformed chord
    (a bound on the distance to the deformed polyline).
    """
    alpha = rig.alpha(expression)
    moved = rig.points(expression)
    offsets = np.append(rig.rig.offsets, rig.rig.size)  # where each Rig set starts
    set_of = np.repeat(np.arange(len(offsets) - 1), np.diff(offsets))
    dPs = []
    for lattice, D in rig.set_lattices:
        box = lattice.box
        dPs.append(np.tensordot(alpha, D, 1) * np.array([box[2] - box[0], box[3] - box[1]]))
    starts = rig.layout.ring_starts
    rest = rig.drawing(lianpu.Expression()).points
    errors = []
    for r, (ctrl, seg, t) in enumerate(rig.curves):
        lo, hi = int(starts[r]), int(starts[r + 1])
        sets = set_of[lo:hi]
        # the rig's points are its sets' deformations of the neutral points
        for s in np.unique(sets):
            lattice = rig.set_lattices[s][0]
            here = lo + np.flatnonzero(sets == s)
            np.testing.assert_allclose(lattice.deform(rest[here], dPs[s]), moved[here],
                                       atol=1e-9)
        nxt = np.roll(np.arange(hi - lo), -1)
        same = np.flatnonzero(sets == sets[nxt])
        t_end = np.where(seg[nxt] == seg, t[nxt], 1.0)
        u = np.linspace(0.0, 1.0, 10)[1:-1]
        worst = 0.0
        for s in np.unique(sets[same]):
            edges = same[sets[same] == s]
            ts = t[edges, None] + u[None] * (t_end[edges] - t[edges])[:, None]
            q = _bezier_at(ctrl, np.repeat(seg[edges], len(u)), ts.ravel())
            exact = rig.set_lattices[s][0].deform(q, dPs[s]).reshape(len(edges), len(u), 2)
            ring = moved[lo:hi]
            gap = _chord_distance(exact, ring[edges], ring[nxt[edges]])
            worst = max(worst, float(gap.max()))
        errors.append(worst)
    return np.array(errors)


@pytest.mark.parametrize("makeup_id", ["jiang_wei", "cheng_yaojin", "sun_wukong"])
def test_coupled_rings_stay_within_the_flattening_tolerance(bank, patterns, makeup_id):
    rig = MakeupRig(patterns.makeup(makeup_id), bank)
    assert rig.coupling_report  # the makeup has coupled pieces
    for name, e in bank.presets().items():
        worst = _chord_errors(rig, e).max()
        assert worst <= rig.tol + 1e-9, (name, worst)


@pytest.mark.slow
def test_every_makeup_stays_within_the_flattening_tolerance(bank, patterns):
    for m in patterns.makeups():
        rig = MakeupRig(m, bank)
        for name, e in bank.presets().items():
            worst = _chord_errors(rig, e).max()
            assert worst <= rig.tol + 1e-9, (m.id, name, worst)


def test_displacement_gradients_give_the_lattice_jacobian():
    """det(I + G) is the compiled lattice's Jacobian determinant, AU by AU and mixed."""
    from lianpu.rig.couple import displacement_gradients

    rng = np.random.default_rng(7)
    lattice = lianpu.Lattice((10.0, 20.0, 110.0, 70.0), (3, 2))
    pts = rng.uniform((10, 20), (110, 70), (60, 2))
    D = rng.normal(0.0, 8.0, (5, 4, 3, 2))
    G = displacement_gradients(lattice, pts, D)
    for alpha in [*np.eye(5), *rng.uniform(0, 1, (4, 5))]:
        j = np.tensordot(alpha, G, 1)
        det = (1 + j[:, 0, 0]) * (1 + j[:, 1, 1]) - j[:, 0, 1] * j[:, 1, 0]
        np.testing.assert_allclose(det, lattice.jacobian_det(pts, np.tensordot(alpha, D, 1)),
                                   atol=1e-12)


# -- the pupils ---------------------------------------------------------------------------
def _rings_of(drawing, pattern_id):
    lay = drawing.layout
    return [r for k, g in enumerate(lay.shape_groups)
            if lay.groups[int(g)].id.endswith(pattern_id) for r in drawing.rings(k)]


def _pupil_outside(rig, expression, size=256):
    """The share of the pupils' coverage outside their eye whites' (coverage < 1/2)."""
    from lianpu.render.raster import layer_coverages

    makeup = rig.makeup
    of = {c: {makeup.layer_id(i) for i, layer in enumerate(makeup.layers)
              if layer.pattern.class_ == c} for c in ("eyeball", "pupil")}
    white = pupil = 0.0
    for gid, _, cov in layer_coverages(rig.drawing(expression), size):
        if gid in of["eyeball"]:
            white = np.maximum(white, cov.astype(np.float64))
        if gid in of["pupil"]:
            pupil = np.maximum(pupil, cov.astype(np.float64))
    return float((pupil * (white < 0.5)).sum() / pupil.sum())


@pytest.mark.parametrize("makeup_id", ["guan_yu", "cheng_yaojin", "zhang_fei"])
def test_pupils_stay_in_their_eye_white(bank, patterns, makeup_id):
    # 关羽's pupils lay 0.99 outside his narrowed eye whites under angry, on the lower lid
    # line, before they followed the whites; now 0.28 (0.37 under happy, whose eyes narrow
    # most; 0.16 at neutral: the dot is wider than the slit), and 0.00 for the round eyes
    # of 程咬金 and 张飞 (0.22 and 0.19 under surprise before).
    rig = MakeupRig(patterns.makeup(makeup_id), bank)
    neutral = _pupil_outside(rig, bank.preset("neutral"))
    for name in ("angry", "surprise", "fear", "happy"):
        assert _pupil_outside(rig, bank.preset(name)) <= neutral + 0.25, name


def test_pupils_keep_round_and_keep_their_gaze_and_blink(bank, patterns):
    rig = MakeupRig(patterns.makeup("guan_yu"), bank)
    pid = next(layer.pattern.id for layer in rig.makeup.layers
               if layer.pattern.class_ == "pupil")
    rest = _rings_of(rig.drawing(lianpu.Expression()), pid)
    assert len(rest) == 2
    for name in ("angry", "surprise", "fear"):  # carried by the white, round
        for p0, p1 in zip(rest, _rings_of(rig.drawing(bank.preset(name)), pid), strict=True):
            assert _distortion(p0, p1) < 1e-6, name
    # the gaze moves them by their own action, 14 units, in a white that does not move
    gaze = _rings_of(rig.drawing(lianpu.Expression({"AU61": 1.0})), pid)
    for p0, p1 in zip(rest, gaze, strict=True):
        np.testing.assert_allclose((p1 - p0).mean(axis=0), (14.0, 0.0), atol=0.01)
    # the blink squashes them with the eye (an affine map, not a similarity)
    blink = _rings_of(rig.drawing(lianpu.Expression({"AU45R": 1.0, "AU45L": 1.0})), pid)
    for p0, p1 in zip(rest, blink, strict=True):
        h0, h1 = np.ptp(p0[:, 1]), np.ptp(p1[:, 1])
        assert h1 < 0.3 * h0 and np.ptp(p1[:, 0]) > 0.9 * np.ptp(p0[:, 0])
