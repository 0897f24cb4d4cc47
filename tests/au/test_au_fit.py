"""The actions fitted to the measured face: registration, fidelity report, presets, CLI."""

import importlib.util
import itertools
import re
import shutil

import numpy as np
import pytest

import lianpu
from lianpu.au.aubank import AUBank
from lianpu.au.expression import presets
from lianpu.au.fit import MOVED, TARGET_MEDIAN, TARGET_MIN, fit_table, load_fit, summary
from lianpu.cli.main import main
from lianpu.errors import AUBankError
from lianpu.rig.express import MakeupRig
from paths import ROOT

TOOL = ROOT / "au_bank" / "authoring" / "fit_facekit.py"
PRESETS = ["neutral", "happy", "sad", "angry", "surprise", "fear", "disgust", "contempt"]
# Known misses of the min-cosine target (moved > 2 units, cosine < 0.8): the eye-lid raise
# (AU5, eyeWide) is a band a few units high along the upper lid that the 4 x 3 socket lattice
# (and the brow and eye grounds) cannot follow, and the dimple and lip roll are as local on
# the whole-face field; neither rational weights on the socket's lattice nor 2 to 4 more
# degrees bring them to 0.8. (The brow's 8 x 5 lattice follows the lid raise's pull on the
# brows drawn down to the lid: 0.835, where its 6 x 4 one gave 0.747.) The test fails when
# another action joins them, and when one of them is fixed (so that the list stays true).
KNOWN_BELOW: set[tuple[str, str, str]] = set()


@pytest.fixture(scope="module")
def bank():
    return AUBank()


@pytest.fixture(scope="module")
def rows(bank):
    return fit_table(bank)


@pytest.fixture(scope="module")
def tool():
    if not TOOL.is_file():
        pytest.skip("the authoring tools are not in an installed package")
    spec = importlib.util.spec_from_file_location("fit_facekit", TOOL)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def registration(tool):
    front = tool.load_front()
    return front, tool.register(front, dict(lianpu.PatternBank().canvas.landmarks))


# -- registration -----------------------------------------------------------------------
def test_registration_residuals(registration, bank):
    front, reg = registration
    rms = lambda r: float(np.sqrt(np.mean(np.asarray(r) ** 2)))  # noqa: E731
    # A similarity leaves tens of units; the thin-plate warp follows every landmark closely.
    assert rms(reg["similarity"]) > 30
    assert rms(reg["tps"]) < 5 and max(reg["tps"]) < 10
    # ...without folding the face: the warp keeps orientation over every front vertex.
    assert reg["min_det"] > 0.2
    # The residuals the bank records are these.
    doc, _ = load_fit(bank.folder)
    stored = doc["registration"]
    for k, name in enumerate(reg["names"]):
        assert stored[name] == pytest.approx(
            [reg["similarity"][k], reg["tps"][k], reg["leave_one_out"][k]], abs=0.051)


def test_registration_is_symmetric_and_complete(registration):
    _, reg = registration
    names = reg["names"]
    for n in ("eye_outer", "eye_inner", "brow_outer", "brow_inner", "nostril_wing",
              "mouth_corner", "face_edge_eye"):
        r, l_ = names.index(f"{n}_r"), names.index(f"{n}_l")
        assert reg["tps"][r] == pytest.approx(reg["tps"][l_], abs=0.2)
    assert {"nose_tip", "chin", "upper_lip", "lower_lip", "subnasale"} <= set(names)


def test_warp_jacobian_is_its_derivative(registration):
    front, reg = registration
    warp = reg["warp"]
    p = front["neutral"][front["landmarks68"][[8, 19, 30, 48, 62]]] + 0.137
    h = 1e-5
    J = warp.jacobian(p)
    for axis in range(2):
        e = np.zeros(2)
        e[axis] = h
        numeric = (warp(p + e) - warp(p - e)) / (2 * h)
        np.testing.assert_allclose(J[:, :, axis], numeric, rtol=1e-5, atol=1e-4)


def test_measured_fields_are_the_registered_facekit(tool, registration, bank):
    # One stored field recomputed from front.npz: AU12R at the mouth-corner patterns.
    front, reg = registration
    _, arrays = load_fit(bank.folder)
    sampler = tool.Sampler(front, reg["warp"])
    q = arrays["points/mouth_corner/right"]
    F = sampler.canvas_field(tool.shape_field(front, tool.RECIPES["AU12R"][1]))
    m = sampler.sample(F, q)
    np.testing.assert_allclose(arrays["field/AU12R/mouth_corner/right"], m, atol=0.05, rtol=2e-3)
    # The smile pulls the right mouth corner up and outwards (the subject's right: -X).
    corner = np.argmin(np.hypot(*(q - (388, 1000)).T))
    assert m[corner, 0] < -5 and m[corner, 1] < -5


def test_au10_raises_the_upper_lip_and_the_nostril_wing(tool):
    front = tool.load_front()
    lm = front["landmarks68"]
    up = tool.shape_field(front, tool.RECIPES["AU10R"][1])
    shrug = tool.shape_field(front, {"mouthShrugUpper": 1.0})
    # FaceKit y is up: AU10's shape raises the upper lip on its side and the nostril wing.
    assert up[lm[50], 1] > 0.3 and up[lm[31], 1] > 0.3
    # mouthShrugUpper raises only the centre of the upper lip, not the corner or the wing.
    assert shrug[lm[51], 1] > 0.3 and abs(shrug[lm[48], 1]) < 0.05


# -- the report -------------------------------------------------------------------------
def test_report_numbers_recomputed(bank, rows):
    doc, arrays = load_fit(bank.folder)
    assert len(rows) == sum(k.startswith("field/") for k in arrays)
    for r in rows:
        spec = bank.lattices[r.class_]
        q = arrays[f"points/{r.class_}/{r.instance}"]
        R = spec.lattice(r.instance).weights_matrix(q)
        dP = bank.displacement(r.au, r.class_, r.instance) * np.array(spec.size)
        fitted = R @ dP.reshape(-1, 2)
        if spec.detail is not None:  # the detail lattice's share, zero outside its box
            Rd = spec.detail_lattice(r.instance).weights_matrix(q)
            dPd = bank.detail_stack(r.class_, r.instance, [r.au])[0] * np.array(spec.detail.size)
            fitted = fitted + Rd @ dPd.reshape(-1, 2)
        gain = doc["gains"][doc["fitted"][r.au]["region"]]
        target = gain * arrays[f"field/{r.au}/{r.class_}/{r.instance}"]
        a, b = fitted.ravel(), target.ravel()
        assert r.gain == gain
        assert r.cosine == pytest.approx(a @ b / np.linalg.norm(a) / np.linalg.norm(b), abs=1e-9)
        assert r.residual == pytest.approx(np.linalg.norm(a - b) / np.linalg.norm(b), abs=1e-9)
        assert r.peak == pytest.approx(np.hypot(*target.T).max())


def test_bundled_fit_md_is_the_report(bank, rows):
    text = (ROOT / "au_bank" / "FIT.md").read_text(encoding="utf-8")
    table = re.findall(r"^\| (AU\w+) \| (\w+) \| (\w+) \| ([\d.]+) \| ([\d.]+) \| ([\d.]+)"
                       r"(?: \*\*below\*\*)? \| ([\d.]+) \| (\d+) \|$", text, flags=re.M)
    assert len(table) == len(rows)
    for r, (au, cls, inst, _, peak, cos, res, n) in zip(rows, table, strict=True):
        assert (au, cls, inst, int(n)) == (r.au, r.class_, r.instance, r.points)
        assert float(cos) == pytest.approx(r.cosine, abs=5e-4)
        assert float(res) == pytest.approx(r.residual, abs=5e-4)
        assert float(peak) == pytest.approx(r.peak, abs=0.05)
    s = summary(rows)
    assert f"median cosine {s['median']:.3f}" in text


def test_targets(rows):
    s = summary(rows)
    assert s["median"] >= TARGET_MEDIAN
    below = {(r.au, r.class_, r.instance) for r in rows if r.moved and r.cosine < TARGET_MIN}
    assert below == KNOWN_BELOW
    # Every action stored by the fit reproduces the direction of what it moves.
    assert all(r.cosine > 0.5 for r in rows if r.peak > MOVED)


def test_fitted_and_hand_authored_aus_are_marked(bank):
    doc, arrays = load_fit(bank.folder)
    fitted, hand = set(doc["fitted"]), set(doc["hand"])
    stored = {a for a, au in bank.aus.items() if au.side in ("R", "C")}
    assert fitted | hand == stored and not fitted & hand
    assert {"AU13R", "AU23", "AU25", "AU38", "AU41R", "AU43"} <= hand
    for name in stored:
        text = (bank.folder / "actions" / f"{name}.toml").read_text(encoding="utf-8")
        assert text.startswith("# Hand-authored") == (name in hand), name
        assert ('note = "fitted: FaceKit' in text) == (name in fitted), name
    for key in arrays:
        if key.startswith("field/"):
            assert key.split("/")[1] in fitted


# -- presets ----------------------------------------------------------------------------
def _alphas(bank):
    p = presets(bank)
    yield from ((n, p[n].vector(bank.names)) for n in PRESETS)
    for a, b in itertools.combinations(PRESETS, 2):
        yield f"{a}+{b}", 0.5 * (p[a].vector(bank.names) + p[b].vector(bank.names))


def test_presets_and_half_pairs_fold_free_on_every_lattice(bank):
    for label, alpha in _alphas(bank):
        for cls, spec in bank.lattices.items():
            for inst in spec.instances:
                motion = bank.motion(cls, inst)
                assert motion.jacobian_det(motion.grid(), alpha).min() > 0, (label, cls, inst)


def test_presets_and_half_pairs_fold_free_on_every_makeup(bank):
    patterns = lianpu.PatternBank()
    alphas = list(_alphas(bank))
    for makeup in patterns.makeups():
        for layer in makeup.layers:
            for pattern in layer.painted:
                spec = bank.lattices.get(pattern.class_)
                if spec is None or (spec.side == "right" and pattern.side == "centre"):
                    continue
                inst = "centre" if spec.side == "centre" else (
                    "left" if pattern.side == "left" else "right")
                pts = np.concatenate(pattern.flatten(1.0))
                motion = bank.motion(pattern.class_, inst)
                for label, alpha in alphas:
                    det = motion.jacobian_det(pts, alpha)
                    assert det.min() > 0, (makeup.id, pattern.key, label)


def test_presets_read_as_their_facs_definitions(bank):
    p = {n: presets(bank)[n].intensities for n in PRESETS}
    fear = p["fear"]
    assert {"AU1R", "AU2R", "AU4R", "AU5R", "AU20R", "AU26"} <= set(fear)
    assert fear["AU1R"] > fear["AU4R"]
    assert {"AU9R", "AU10R"} <= set(p["disgust"])
    assert set(p["contempt"]) == {"AU12R", "AU14R"}  # unilateral
    assert {"AU6R", "AU6L", "AU12R", "AU12L"} <= set(p["happy"])


def test_fear_raises_the_inner_brows_and_happy_narrows_the_eyes(bank):
    makeup = lianpu.PatternBank().makeup("guan_yu")
    rig = MakeupRig(makeup, au_bank=bank)
    assert rig is not None
    spec = bank.lattices["brow"]
    lat = spec.lattice("right")
    inner = np.array([[470.0, 520.0]])  # the inner end of the right brow
    fear = presets(bank)["fear"].vector(bank.names)
    dP = np.tensordot(fear, bank.stack("brow", "right"), 1) * np.array(spec.size)
    assert (lat.deform(inner, dP) - inner)[0, 1] < -15  # up by more than 15 units
    # happy: the lower lid (the eye ground under the eye) rises
    spec = bank.lattices["eye_ground"]
    lat = spec.lattice("right")
    below_eye = np.array([[356.0, 660.0]])
    happy = presets(bank)["happy"].vector(bank.names)
    dP = np.tensordot(happy, bank.stack("eye_ground", "right"), 1) * np.array(spec.size)
    assert (lat.deform(below_eye, dP) - below_eye)[0, 1] < -5


# -- the command line -------------------------------------------------------------------
def test_cli_report_prints_and_writes(tmp_path, capsys, rows):
    assert main(["au-bank", "fit", "--report"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("# How well") and len(re.findall(r"^\| AU\d", out, re.M)) == len(rows)
    path = tmp_path / "FIT.md"
    assert main(["au-bank", "fit", "--report", "-o", str(path)]) == 0
    assert path.read_text(encoding="utf-8") == out
    assert "wrote" in capsys.readouterr().out


def test_cli_refusals(tmp_path, capsys):
    path = tmp_path / "FIT.md"
    path.write_text("mine")
    assert main(["au-bank", "fit", "--report", "-o", str(path)]) == 2
    err = capsys.readouterr().err
    assert "exists" in err and "--force" in err and "Traceback" not in err
    assert path.read_text() == "mine"
    assert main(["au-bank", "fit", "--report", "-o", str(path), "--force"]) == 0
    assert path.read_text().startswith("# How well")
    capsys.readouterr()
    assert main(["au-bank", "fit"]) == 2
    assert "--report" in capsys.readouterr().err
    # a bank without fit data, and one whose data is broken
    folder = tmp_path / "bank"
    shutil.copytree(AUBank().folder, folder, ignore=shutil.ignore_patterns("authoring"))
    (folder / "fit" / "measured.npz").write_bytes(b"not a zip")
    assert main(["au-bank", "fit", "--report", "--au-bank", str(folder)]) == 2
    err = capsys.readouterr().err
    assert "measured.npz" in err and "Traceback" not in err
    shutil.rmtree(folder / "fit")
    assert main(["au-bank", "fit", "--report", "--au-bank", str(folder)]) == 2
    err = capsys.readouterr().err
    assert "fit.toml: missing" in err and "Traceback" not in err
    with pytest.raises(AUBankError, match="no fit data"):
        fit_table(AUBank(folder))
