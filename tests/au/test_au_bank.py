"""The AU bank: catalogue, lattices, actions, mirroring, fold-freeness and broken files."""

import shutil
from pathlib import Path

import numpy as np
import pytest

import lianpu
from lianpu.au.aubank import AUBank, au_bank_path, mirror_displacement
from lianpu.au.expression import presets
from lianpu.au.lattices import check_lattices, compute_lattices, format_lattices, load_lattices
from lianpu.errors import AUBankError


@pytest.fixture(scope="module")
def patterns():
    return lianpu.PatternBank()


@pytest.fixture(scope="module")
def bank(patterns):
    return AUBank(pattern_bank=patterns)


def test_catalogue_counts(bank):
    expression = [a for a in bank.aus.values() if not a.companion]
    companions = [a for a in bank.aus.values() if a.companion]
    assert len(expression) == 40 and len(companions) == 10
    pairs = {a.facs for a in expression if a.side == "R"}
    assert len(pairs) == 15 and {a.facs for a in expression if a.side == "L"} == pairs
    assert sum(a.side == "C" for a in expression) == 10
    for a in bank.aus.values():
        assert a.name == f"AU{a.facs}{'' if a.side == 'C' else a.side}"
        assert a.description and a.source


def test_at_least_152_expression_actions(bank):
    actions = [(a, c) for a, c in bank.actions() if not bank.aus[a].companion]
    assert len(actions) >= 152
    for name in bank.names:
        assert bank.classes_moved(name), name


def test_paper_fig8_au1_classes(bank):
    # AU1R moves the right brow, right eye socket, forehead and right eye ground (Fig. 8).
    assert {"brow", "socket", "forehead", "eye_ground"} <= set(bank.classes_moved("AU1R"))
    assert not np.any(bank.displacement("AU1R", "brow", "left"))
    assert np.any(bank.displacement("AU1L", "brow", "left"))


def test_lattices_hold_every_pattern(bank, patterns):
    assert check_lattices(bank.lattices, patterns) == []
    assert bank.lattices["socket"].degree == (3, 2)  # 4 x 3 control points, as the paper
    for spec in bank.lattices.values():
        if spec.side == "centre":
            assert spec.box[0] + spec.box[2] == 1000.0


def test_lattices_recompute_to_the_stored_file(bank, patterns):
    again = compute_lattices(patterns, bank.lattices)
    assert format_lattices(again) == (bank.folder / "lattices.toml").read_text()


def _min_det(bank, cls, instance, alpha):
    """Over the class box, and the detail box where the class has one."""
    motion = bank.motion(cls, instance)
    return motion.jacobian_det(motion.grid(), alpha).min()


def test_every_au_at_full_intensity_is_fold_free(bank):
    for k, name in enumerate(bank.names):
        alpha = np.zeros(len(bank.names))
        alpha[k] = 1.0
        for cls in bank.classes_moved(name):
            for instance in bank.lattices[cls].instances:
                assert _min_det(bank, cls, instance, alpha) > 0, (name, cls, instance)


@pytest.mark.parametrize("name", ["neutral", "happy", "sad", "angry", "surprise", "fear",
                                  "disgust", "contempt"])
def test_every_preset_at_full_intensity_is_fold_free(bank, name):
    alpha = presets(bank)[name].vector(bank.names)
    for cls, spec in bank.lattices.items():
        for instance in spec.instances:
            assert _min_det(bank, cls, instance, alpha) > 0, (name, cls, instance)


def test_left_aus_are_exact_mirrors(bank):
    for name, au in bank.aus.items():
        if au.side != "L" or (bank.folder / "actions" / f"{name}.toml").exists():
            continue
        assert bank.classes_moved(name) == bank.classes_moved(au.partner)
        for cls in bank.classes_moved(name):
            spec = bank.lattices[cls]
            right, left = (("right", "left") if spec.side == "right"
                           else ("centre", "centre"))
            D = bank.displacement(au.partner, cls, right)
            assert np.array_equal(bank.displacement(name, cls, left), mirror_displacement(D))


def test_mirrored_action_moves_mirrored_points_to_mirrored_places(bank, patterns):
    for cls in ("brow", "socket", "forehead", "interior"):
        spec = bank.lattices[cls]
        r, l_ = ("right", "left") if spec.side == "right" else ("centre", "centre")
        pts = np.concatenate([p.flatten(0.5)[0] for p in patterns.patterns(class_=cls)])
        mirror = pts * (-1, 1) + (1000, 0)
        size = np.array(spec.size)
        for name in ("AU1R", "AU4R", "AU12R", "AU9R"):
            if cls not in bank.classes_moved(name):
                continue
            partner = bank.aus[name].partner
            a = spec.lattice(r).deform(pts, bank.displacement(name, cls, r) * size)
            b = spec.lattice(l_).deform(mirror, bank.displacement(partner, cls, l_) * size)
            np.testing.assert_allclose(b, a * (-1, 1) + (1000, 0), atol=1e-9)


def test_midline_aus_are_symmetric_on_midline_classes(bank):
    for name, au in bank.aus.items():
        if au.side != "C":
            continue
        for cls in bank.classes_moved(name):
            spec = bank.lattices[cls]
            if spec.side == "centre":
                D = bank.displacement(name, cls)
                np.testing.assert_allclose(D, mirror_displacement(D), atol=1e-12)


def test_gaze_moves_both_pupils_the_same_way(bank):
    for name, sign in (("AU61", 1), ("AU62", -1)):
        for instance in ("right", "left"):
            dx = bank.displacement(name, "pupil", instance)[..., 0]
            assert np.all(np.sign(dx) == sign), (name, instance)


def test_mirror_displacement_is_exact():
    D = np.random.default_rng(0).normal(size=(4, 3, 2))
    M = mirror_displacement(D)
    assert np.array_equal(M[0, 1], D[3, 1] * (-1, 1))
    assert np.array_equal(mirror_displacement(M), D)


# -- broken banks ---------------------------------------------------------------------------
@pytest.fixture
def copy(tmp_path):
    folder = tmp_path / "au_bank"
    shutil.copytree(au_bank_path(), folder, ignore=shutil.ignore_patterns("authoring"))
    return folder


def _edit(path: Path, old: str, new: str, count: int = 1):
    text = path.read_text()
    assert old in text, old
    path.write_text(text.replace(old, new, count))


def test_broken_unknown_class(copy):
    _edit(copy / "actions" / "AU1R.toml", 'class = "brow"', 'class = "eyebrow"')
    with pytest.raises(AUBankError, match=r"AU1R\.toml: action\[\d+\]\.class: unknown class"):
        AUBank(copy)


def test_broken_wrong_number_of_control_points(copy):
    path = copy / "actions" / "AU1R.toml"
    text = path.read_text()
    start = text.index('class = "socket"')
    row = text.index("\n  [", start)
    path.write_text(text[:row] + text[text.index("\n", row + 1):])  # drop one row of dx
    with pytest.raises(AUBankError, match=r"AU1R\.toml.*\(socket\)\.dx: expected 4 rows .*12 "
                                          r"control points"):
        AUBank(copy)


def test_broken_missing_field(copy):
    _edit(copy / "action_units.toml", 'facs_name = "Lip corner puller"\n', "")
    with pytest.raises(AUBankError, match=r"action_units\.toml: AU12R\.facs_name: missing"):
        AUBank(copy)


def test_broken_missing_action_field(copy):
    path = copy / "actions" / "AU26.toml"
    text = path.read_text()
    i = text.index("dy = [")
    j = text.index("]\n\n", i) + 2
    path.write_text(text[:i] + text[j:])
    with pytest.raises(AUBankError, match=r"AU26\.toml: action\[0\]\.dy: missing field"):
        AUBank(copy)


def test_broken_nan(copy):
    path = copy / "actions" / "AU4R.toml"
    text = path.read_text()
    i = text.index("dx = [\n  [") + len("dx = [\n  [")
    path.write_text(text[:i] + "nan, " + text[text.index(",", i) + 2:])
    with pytest.raises(AUBankError, match=r"AU4R\.toml.*dx: expected finite numbers, got nan"):
        AUBank(copy)


def test_broken_missing_actions_file_and_stray_file(copy):
    (copy / "actions" / "AU15R.toml").rename(copy / "actions" / "AU99R.toml")
    with pytest.raises(AUBankError, match=r"AU99R\.toml: no AU 'AU99R'"):
        AUBank(copy)
    (copy / "actions" / "AU99R.toml").unlink()
    with pytest.raises(AUBankError, match=r"AU15R\.toml: missing"):
        AUBank(copy)


def test_broken_lattice_file(copy):
    _edit(copy / "lattices.toml", "[pupil]", "[iris]")
    with pytest.raises(AUBankError, match=r"lattices\.toml: \[iris\]: unknown class"):
        AUBank(copy)


def test_lattice_box_too_small_is_reported(copy, patterns):
    text = (copy / "lattices.toml").read_text()
    i = text.index("[brow]")
    j = text.index("box = [", i)
    k = text.index("]", j)
    (copy / "lattices.toml").write_text(text[:j] + "box = [200, 322, 499, 609" + text[k:])
    with pytest.raises(AUBankError, match=r"brow/brow/.*outside the brow lattice box"):
        AUBank(copy, pattern_bank=patterns)
    assert check_lattices(load_lattices(copy / "lattices.toml"), patterns)


def test_left_override_file_replaces_the_mirror(copy):
    (copy / "actions" / "AU2L.toml").write_text(
        'au = "AU2L"\n[[action]]\nclass = "socket"\n'
        "dx = [[0, 0, 0], [0, 0, 0], [0, 0, 0], [0, 0, 0]]\n"
        "dy = [[0, 0, 0], [0, 0, 0], [0, 0, 0], [0, 0, -0.1]]\n")
    bank = AUBank(copy)
    assert bank.displacement("AU2L", "socket", "left")[3, 2, 1] == -0.1
    mirrored = mirror_displacement(bank.displacement("AU2R", "brow", "right"))
    assert np.array_equal(bank.displacement("AU2L", "brow", "left"), mirrored)
