"""The expression editor, headless: the model's state and SVG, and the widget driving it."""

import dataclasses
import doctest
import subprocess
import sys
import types
import xml.etree.ElementTree as ET

import cv2
import ipywidgets
import numpy as np
import pytest

import lianpu.editor.model
from lianpu.au.aubank import AUBank
from lianpu.au.expression import preset
from lianpu.bank.patternbank import PatternBank
from lianpu.bank.svgpath import parse_path
from lianpu.editor.model import GROUPS, EditorModel, au_groups, free_path
from lianpu.editor.widget import ExpressionEditor
from lianpu.errors import AUBankError, InputError, PatternError

NS = "{http://www.w3.org/2000/svg}"


@pytest.fixture(scope="module")
def banks():
    return {"pattern_bank": PatternBank(), "au_bank": AUBank()}


@pytest.fixture
def model(banks):
    return EditorModel("guan_yu", **banks)


@pytest.fixture
def editor(banks, tmp_path):
    return ExpressionEditor("guan_yu", folder=tmp_path, png_size=48, **banks)


def groups_by_id(svg: str) -> dict[str, ET.Element]:
    root = ET.fromstring(svg.encode("utf-8"))
    return {g.get("id"): g for g in root.iter(f"{NS}g") if g.get("id")}


def layer_ids(makeup, class_: str) -> list[str]:
    return [makeup.layer_id(i) for i, layer in enumerate(makeup.layers)
            if layer.pattern.class_ == class_]


def counting(monkeypatch, model) -> list[int]:
    """Count the model's SVG renders from now on."""
    calls = []
    original = model.svg

    def svg(**kw):
        calls.append(1)
        return original(**kw)

    monkeypatch.setattr(model, "svg", svg)
    return calls


def test_docstring_examples():
    result = doctest.testmod(lianpu.editor.model, optionflags=doctest.NORMALIZE_WHITESPACE)
    assert result.attempted >= 6 and result.failed == 0


def test_the_model_needs_no_browser():
    """EditorModel works without ipywidgets: its module never imports it."""
    code = ("import sys; import lianpu.editor.model as m; m.EditorModel('guan_yu').svg(); "
            "sys.exit('ipywidgets' in sys.modules)")
    assert subprocess.run([sys.executable, "-c", code]).returncode == 0


# -- slider groups --------------------------------------------------------------------------

def test_groups_come_from_the_bank_regions(banks):
    bank = banks["au_bank"]
    groups = au_groups(bank)
    assert list(groups) == [g for g in GROUPS if g in groups]
    assert sorted(n for names in groups.values() for n in names) == sorted(bank.names)
    assert groups["brows"][:2] == ["AU1R", "AU1L"]
    assert "AU6R" in groups["cheeks"] and "AU26" in groups["jaw"] and "AU9R" in groups["nose"]
    assert "AU12R" in groups["mouth"] and "AU5R" in groups["eyes"]
    # Companion AUs go together whatever their region (AU45 blink is an "eye" AU).
    assert set(groups["companion"]) == {n for n, a in bank.aus.items() if a.companion}
    assert "AU45R" not in groups["eyes"]


def test_a_region_outside_the_table_gets_its_own_group(banks):
    aus = dict(banks["au_bank"].aus)
    aus["AU1R"] = dataclasses.replace(aus["AU1R"], region="forehead")
    groups = au_groups(types.SimpleNamespace(aus=aus))
    assert list(groups)[-1] == "forehead" and groups["forehead"] == ["AU1R"]


def test_free_path_counts_up(tmp_path):
    target = tmp_path / "guan_yu-angry.svg"
    assert free_path(target) == target
    target.write_text("x")
    assert free_path(target) == tmp_path / "guan_yu-angry-1.svg"
    (tmp_path / "guan_yu-angry-1.svg").write_text("x")
    assert free_path(target) == tmp_path / "guan_yu-angry-2.svg"


# -- the model's state ----------------------------------------------------------------------

def test_the_lock_moves_both_sides(model):
    assert model.lock
    assert model.set_au("AU12R", 0.4) == ("AU12R", "AU12L")
    assert model.intensities["AU12L"] == 0.4
    assert model.set_au("AU12L", 0.7) == ("AU12L", "AU12R")
    assert model.intensities["AU12R"] == 0.7
    assert model.set_au("AU26", 0.5) == ("AU26",)  # a midline AU has no other side
    model.lock = False
    assert model.set_au("AU12R", 0.1) == ("AU12R",)
    assert (model.intensities["AU12R"], model.intensities["AU12L"]) == (0.1, 0.7)


def test_a_preset_sets_the_sliders_and_keeps_the_global_intensity(model):
    model.set_intensity(0.6)
    model.choose_preset("angry")
    angry = preset("angry", model.au_bank)
    assert {k: v for k, v in model.intensities.items() if v} == angry.intensities
    assert model.preset == "angry" and model.intensity == 0.6
    assert model.expression() == angry.at(0.6)
    model.set_au("AU12R", 0.3)
    assert model.preset is None  # the sliders no longer hold a preset
    model.choose_preset("neutral")
    assert not any(model.intensities.values()) and model.preset == "neutral"


def test_reset_goes_back_to_neutral_at_full_intensity(model):
    model.choose_preset("sad")
    model.set_intensity(0.3)
    model.show_lattice = True
    model.lock = False
    model.reset()
    assert not any(model.intensities.values()) and model.intensity == 1.0
    assert model.expression().effective == {}
    assert model.show_lattice and not model.lock  # view choices are kept


def test_makeup_rigs_are_bound_once_per_makeup(model, banks):
    first = model.rig()
    model.set_au("AU4R", 0.5)
    model.choose_makeup("zhang_fei")
    assert model.makeup_id == "zhang_fei" and model.rig() is not first
    assert model.intensities["AU4R"] == 0.5  # the expression is kept
    model.choose_makeup("guan_yu")
    assert model.rig() is first
    assert 'fill="#2f6fb8"' not in model.svg()
    blue = banks["pattern_bank"].makeup("guan_yu").with_colours(main="lan")
    model.choose_makeup(blue)  # another object of the same id: bound anew
    assert model.rig() is not first and model.makeup is blue
    assert 'fill="#2f6fb8"' in model.svg()
    model.choose_makeup("zhang_fei")
    model.choose_makeup("guan_yu")  # the given makeup stays this editor's guan_yu
    assert model.makeup is blue


def test_a_given_makeup_joins_the_choices(banks):
    custom = dataclasses.replace(banks["pattern_bank"].makeup("guan_yu"), id="my_guan_yu")
    model = EditorModel(custom, **banks)
    assert model.makeup_id == "my_guan_yu" and "my_guan_yu" in model.makeup_ids
    assert set(banks["pattern_bank"].makeup_ids()) < set(model.makeup_ids)


@pytest.mark.parametrize("call, error, words", [
    (lambda m: m.set_au("AU99R", 0.5), AUBankError, ["name", "AU99R"]),
    (lambda m: m.set_au("AU12R", 1.5), InputError, ["AU12R", "[0, 1]", "1.5"]),
    (lambda m: m.set_au("AU12R", -0.1), InputError, ["AU12R", "[0, 1]"]),
    (lambda m: m.set_au("AU12R", float("nan")), InputError, ["AU12R"]),
    (lambda m: m.set_au("AU12R", "0.5"), InputError, ["AU12R", "number"]),
    (lambda m: m.set_intensity(1.01), InputError, ["intensity", "[0, 1]"]),
    (lambda m: m.choose_preset("furious"), AUBankError, ["preset", "furious", "angry"]),
    (lambda m: m.choose_makeup("nobody"), PatternError, ["makeup", "nobody", "guan_yu"]),
    (lambda m: m.choose_makeup(42), InputError, ["makeup", "int"]),
    (lambda m: setattr(m, "lock", "yes"), InputError, ["lock", "True or False"]),
    (lambda m: setattr(m, "show_lattice", 1), InputError, ["show_lattice"]),
    (lambda m: m.export("face.jpg"), InputError, ["path", ".svg or .png", "face.jpg"]),
])
def test_bad_input_names_the_argument(model, call, error, words):
    with pytest.raises(error) as info:
        call(model)
    for word in words:
        assert word in str(info.value)


def test_bad_constructor_arguments(banks):
    with pytest.raises(PatternError, match="nobody"):
        EditorModel("nobody", **banks)
    with pytest.raises(AUBankError, match="preset"):
        EditorModel("guan_yu", preset="furious", **banks)
    with pytest.raises(InputError, match="tol"):
        EditorModel("guan_yu", tol=0, **banks)
    with pytest.raises(InputError, match="intensity"):
        EditorModel("guan_yu", intensity=2, **banks)


# -- the SVG --------------------------------------------------------------------------------

def test_a_brow_au_moves_the_brow_and_not_the_mouth(model):
    model.lock = False
    before = groups_by_id(model.svg())
    model.set_au("AU4R", 1.0)
    after = groups_by_id(model.svg())
    assert set(before) == set(after) and "lattice" not in after
    (brow,) = layer_ids(model.makeup, "brow")
    right, left = (p.get("d") for p in after[brow].iter(f"{NS}path"))
    right0, left0 = (p.get("d") for p in before[brow].iter(f"{NS}path"))
    assert right != right0  # the subject's right brow moved ...
    assert left == left0  # ... and, with the lock off, the left one did not
    still = [i for c in ("mouth_corner", "teeth", "interior") for i in layer_ids(model.makeup, c)]
    assert len(still) == 3
    for layer in still:
        assert ET.tostring(after[layer]) == ET.tostring(before[layer]), layer


def test_reset_gives_back_the_neutral_svg_bit_for_bit(model):
    neutral = model.svg()
    live = model.svg(precision=2, width=360, tol=0.5)
    model.choose_preset("surprise")
    model.set_intensity(0.4)
    assert model.svg() != neutral
    model.reset()
    assert model.svg() == neutral
    assert model.svg(precision=2, width=360, tol=0.5) == live


def test_show_lattice_adds_the_lattice_group_on_top(model):
    plain = model.svg()
    model.show_lattice = True
    shown = model.svg()
    head = plain[:plain.rindex("</svg>")]
    assert shown.startswith(head) and shown.endswith("</svg>\n")  # the face is unchanged
    root = ET.fromstring(shown.encode("utf-8"))
    assert root[-1].get("id") == "lattice"  # drawn last: on top
    groups = {g.get("id"): g for g in root[-1].findall(f"{NS}g")}
    rig = model.rig()
    assert list(groups) == [f"lattice-{c}-{i}" for c, i in rig.instances]
    for (cls, _), grid in model.lattice_points().items():
        spec = model.au_bank.lattices[cls]
        assert grid.shape == spec.shape + (2,)
    socket = groups["lattice-socket-right"]
    circles = socket.findall(f"{NS}circle")
    assert len(circles) == 12  # the paper's 4 x 3 eye-socket lattice
    rest = model.au_bank.lattices["socket"].lattice("right").rest_points.reshape(-1, 2)
    got = np.array([[float(c.get("cx")), float(c.get("cy"))] for c in circles])
    np.testing.assert_array_equal(got, rest)  # neutral: the rest lattice, exactly


def test_the_lattice_follows_the_expression(model):
    model.show_lattice = True
    model.lock = False
    rest = model.lattice_points()
    model.set_au("AU4R", 1.0)
    moved = model.lattice_points()
    assert not np.array_equal(moved[("brow", "right")], rest[("brow", "right")])
    assert np.array_equal(moved[("brow", "left")], rest[("brow", "left")])
    assert np.array_equal(moved[("mouth_corner", "right")], rest[("mouth_corner", "right")])
    model.set_intensity(0.5)
    half = model.lattice_points()[("brow", "right")]
    np.testing.assert_allclose(half - rest[("brow", "right")],
                               0.5 * (moved[("brow", "right")] - rest[("brow", "right")]),
                               atol=1e-12)  # linear in the global intensity


# -- export ---------------------------------------------------------------------------------

def test_svg_export_round_trips(model, tmp_path):
    model.choose_preset("angry")
    model.set_intensity(0.7)
    path = model.export(tmp_path / "angry.svg")
    text = path.read_text(encoding="utf-8")
    assert text == model.svg()
    groups = groups_by_id(text)
    deformed = model.deformed()
    for group in deformed.layout.groups:
        paths = groups[group.id].findall(f"{NS}path")
        shapes = [s for s in deformed.shapes if s.group == group.id]
        assert len(paths) == len(shapes)
        for el, shape in zip(paths, shapes, strict=True):
            back = parse_path(el.get("d"))
            for a, b in zip(back, shape.polylines, strict=True):
                assert np.array_equal(a[:, 0], b)  # the deformed geometry, bit for bit


def test_export_replaces_unless_told_not_to(model, tmp_path):
    path = model.export(tmp_path / "face.svg")
    first = path.read_bytes()
    model.choose_preset("happy")
    with pytest.raises(InputError, match="exists"):
        model.export(path, overwrite=False)
    assert path.read_bytes() == first
    model.export(path)
    assert path.read_text(encoding="utf-8") == model.svg()


def test_png_export_decodes_at_its_size(model, tmp_path):
    plain = model.export(tmp_path / "plain.png", size=40)
    model.show_lattice = True
    lattice = model.export(tmp_path / "lattice.png", size=40)
    a = cv2.imdecode(np.fromfile(plain, np.uint8), cv2.IMREAD_UNCHANGED)
    b = cv2.imdecode(np.fromfile(lattice, np.uint8), cv2.IMREAD_UNCHANGED)
    assert a.shape == b.shape == (50, 40, 4)
    assert a[25, 20, 3] == 255 and a[0, 0, 3] == 0  # the face, transparent around it
    assert (a != b).any()  # the lattice is drawn on the PNG too


# -- the widget -----------------------------------------------------------------------------

def test_the_editor_is_a_widget_panel(editor):
    assert isinstance(editor, ipywidgets.VBox)
    assert "application/vnd.jupyter.widget-view+json" in editor._repr_mimebundle_()
    assert repr(editor).startswith("<ExpressionEditor over <EditorModel guan_yu")
    assert editor.au_accordion.titles == tuple(editor.model.groups)
    assert editor.au_accordion.selected_index == 0
    assert set(editor.au_sliders) == set(editor.model.names)
    assert editor.view.value.startswith("<svg") and 'data-makeup="guan_yu"' in editor.view.value
    declaration, document = editor.model.svg(precision=2, width=360, tol=0.5).split("\n", 1)
    assert declaration.startswith("<?xml") and editor.view.value == document


def test_a_locked_slider_moves_its_pair_with_one_redraw(editor, monkeypatch):
    renders = counting(monkeypatch, editor.model)
    before = editor.view.value
    editor.au_sliders["AU12R"].value = 0.4
    assert editor.model.intensities["AU12L"] == 0.4
    assert editor.au_sliders["AU12L"].value == 0.4
    assert len(renders) == 1  # the partner slider's echo is suppressed
    assert editor.view.value != before
    editor.lock_toggle.value = False
    assert not editor.model.lock and len(renders) == 1  # the lock alone redraws nothing
    editor.au_sliders["AU12R"].value = 0.9
    assert editor.model.intensities["AU12L"] == 0.4 and editor.au_sliders["AU12L"].value == 0.4
    assert len(renders) == 2


def test_the_preset_dropdown_sets_the_sliders(editor, monkeypatch):
    renders = counting(monkeypatch, editor.model)
    editor.preset_dropdown.value = "sad"
    sad = preset("sad", editor.model.au_bank).intensities
    assert {n: s.value for n, s in editor.au_sliders.items() if s.value} == sad
    assert len(renders) == 1
    editor.au_sliders["AU26"].value = 0.5
    assert editor.preset_dropdown.value == "" and editor.preset_dropdown.label == "(custom)"
    editor.preset_dropdown.value = ""  # choosing "(custom)" by hand changes nothing
    assert editor.model.intensities["AU26"] == 0.5


def test_intensity_lattice_makeup_and_reset_controls(editor):
    neutral = editor.view.value
    editor.preset_dropdown.value = "happy"
    editor.intensity_slider.value = 50
    assert editor.model.intensity == 0.5
    editor.lattice_checkbox.value = True
    assert editor.model.show_lattice and '<g id="lattice"' in editor.view.value
    editor.lattice_checkbox.value = False
    editor.makeup_dropdown.value = "zhang_fei"
    assert editor.model.makeup_id == "zhang_fei" and 'data-makeup="zhang_fei"' in \
        editor.view.value
    editor.makeup_dropdown.value = "guan_yu"
    editor.reset_button.click()
    assert editor.intensity_slider.value == 100 and editor.preset_dropdown.value == "neutral"
    assert not any(s.value for s in editor.au_sliders.values())
    assert editor.view.value == neutral


def test_export_buttons_pick_free_names(editor, tmp_path):
    editor.preset_dropdown.value = "angry"
    editor.export_svg_button.click()
    first = tmp_path / "guan_yu-angry.svg"
    assert first.read_text(encoding="utf-8") == editor.model.svg()
    editor.intensity_slider.value = 60
    editor.export_svg_button.click()
    editor.export_svg_button.click()
    assert (tmp_path / "guan_yu-angry-60pct.svg").is_file()
    second = tmp_path / "guan_yu-angry-60pct-1.svg"
    assert second.read_text(encoding="utf-8") == editor.model.svg()
    assert "guan_yu-angry-60pct-1.svg" in editor.status.value
    assert first.read_text(encoding="utf-8") != second.read_text(encoding="utf-8")
    editor.export_png_button.click()
    png = cv2.imread(str(tmp_path / "guan_yu-angry-60pct.png"), cv2.IMREAD_UNCHANGED)
    assert png.shape == (60, 48, 4)


def test_an_export_button_steps_past_a_name_taken_meanwhile(editor, tmp_path, monkeypatch):
    original = editor.model.export
    calls = []

    def someone_else_first(path, **kw):
        calls.append(path.name)
        if len(calls) == 1:
            path.write_text("another process's file")  # appears while the face is drawn
        return original(path, **kw)

    monkeypatch.setattr(editor.model, "export", someone_else_first)
    written = editor.export_svg()
    assert written == tmp_path / "guan_yu-neutral-1.svg"
    assert calls == ["guan_yu-neutral.svg", "guan_yu-neutral-1.svg"]
    assert (tmp_path / "guan_yu-neutral.svg").read_text() == "another process's file"


def test_a_failed_export_shows_why(banks, tmp_path):
    blocker = tmp_path / "not_a_folder"
    blocker.write_text("x")
    editor = ExpressionEditor("guan_yu", folder=blocker, **banks)
    assert editor.export_svg() is None
    assert "export failed" in editor.status.value


@pytest.mark.parametrize("option, value", [
    ("width", 0), ("live_tol", -1.0), ("png_size", 51.5), ("png_size", True),
    ("precision", -1), ("precision", 2.5),
])
def test_bad_editor_options_name_the_option(banks, option, value):
    with pytest.raises(InputError, match=option):
        ExpressionEditor("guan_yu", **{option: value}, **banks)


def test_the_editor_takes_a_makeup_object(banks):
    zhang_fei = banks["pattern_bank"].makeup("zhang_fei")
    editor = ExpressionEditor(zhang_fei, preset="surprise", **banks)
    assert editor.model.makeup is zhang_fei
    assert editor.makeup_dropdown.value == "zhang_fei"
    assert editor.preset_dropdown.value == "surprise"
    assert editor.au_sliders["AU26"].value == 1.0
