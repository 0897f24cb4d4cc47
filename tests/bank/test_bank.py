"""The pattern bank: loading, listing, validation, mirroring, makeups, canvas and palette."""

import shutil

import numpy as np
import pytest

import lianpu
from lianpu.bank.canvas import face_to_canvas, load_canvas
from lianpu.bank.makeup import Makeup
from lianpu.bank.palette import load_palette
from lianpu.bank.pattern import Pattern, Shape, cubic_bounds
from lianpu.bank.patternbank import PatternBank, bundled_path
from lianpu.bank.schema import LAYERS
from lianpu.cli.main import main
from lianpu.errors import InputError, PatternError, SvgError
from lianpu.render.raster import shape_coverage
from paths import ROOT, TESTS

DATA = TESTS / "data" / "bank"
REPO_PATTERNS = ROOT / "patterns"


@pytest.fixture(scope="module")
def bank():
    return PatternBank(DATA, bundled=False)


@pytest.fixture(scope="module")
def real():
    return PatternBank()


@pytest.fixture
def copy(tmp_path):
    dst = tmp_path / "bank"
    shutil.copytree(DATA, dst)
    return dst


# -- the fixture bank -----------------------------------------------------------------------

def test_fixture_bank_checks_clean(bank):
    report = bank.check()
    assert report.ok, str(report)
    assert (report.patterns, report.makeups) == (6, 1)


def test_listing(bank):
    assert bank.keys()[0] == "field/field/test_field"  # painting order
    assert [p.id for p in bank.patterns(class_="brow")] == ["test_brow"]
    assert {p.id for p in bank.patterns(region="eye")} == {"test_socket", "test_pupil"}
    assert [p.id for p in bank.patterns(layer="ground")] == ["test_brow_ground"]
    assert {p.id for p in bank.patterns(side="centre")} == {"test_field", "test_emblem"}
    layers = list(bank.by_layer())
    assert layers == sorted(layers, key=LAYERS.get)
    assert bank.classes()["socket"] == ["eye/socket/test_socket"]
    assert len(bank) == 6 and "test_brow" in bank and "nope" not in bank


def test_lookup(bank):
    assert bank.pattern("test_brow") is bank.pattern("brow/brow/test_brow")  # cached
    with pytest.raises(PatternError, match="'nope': not in the bank"):
        bank.pattern("nope")


def test_ambiguous_id(copy):
    dst = copy / "eye" / "socket" / "test_brow.svg"
    text = (copy / "eye/socket/test_socket.svg").read_text(encoding="utf-8")
    dst.write_text(text.replace('data-id="test_socket"', 'data-id="test_brow"'),
                   encoding="utf-8")
    b = PatternBank(copy, bundled=False)
    with pytest.raises(PatternError, match="ambiguous"):
        b.pattern("test_brow")
    assert b.pattern("eye/socket/test_brow").class_ == "socket"
    assert any("test_brow" in n for n in b.check().notes)


def test_class_box(bank):
    box = bank.class_box("socket")
    assert box == cubic_bounds(bank.pattern("test_socket").cubics)
    with pytest.raises(PatternError, match="no patterns"):
        bank.class_box("teeth")


def test_cubic_bounds_are_tight():
    ctrl = np.array([[[0, 0], [10, 30], [20, -30], [30, 0]]], float)
    x0, y0, x1, y1 = cubic_bounds(ctrl)
    t = np.linspace(0, 1, 100_001)[:, None]
    pts = ((1 - t) ** 3 * ctrl[0, 0] + 3 * (1 - t) ** 2 * t * ctrl[0, 1]
           + 3 * (1 - t) * t**2 * ctrl[0, 2] + t**3 * ctrl[0, 3])
    assert abs(y0 - pts[:, 1].min()) < 1e-6 and abs(y1 - pts[:, 1].max()) < 1e-6
    assert (x0, x1) == (0, 30)


# -- mirroring --------------------------------------------------------------------------------

def test_mirroring_is_exact(bank):
    for p in bank.patterns():
        m = p.mirrored()
        for a, b in zip(p.subpaths, m.subpaths, strict=True):
            assert (b[..., 0] == 1000.0 - a[..., 0]).all()
            assert (b[..., 1] == a[..., 1]).all()
        assert m.side == {"right": "left", "centre": "centre"}[p.side]
        assert m.key == p.key and m.role == p.role
        back = m.mirrored()
        for a, b in zip(p.subpaths, back.subpaths, strict=True):
            if (a == np.round(a * 2) / 2).all():  # halves and integers: exactly back
                assert (a == b).all()
            else:  # arcs' coordinates: within one rounding of 1000 - X
                assert np.abs(a - b).max() <= np.spacing(1000.0)


def test_mirroring_twice_is_within_one_rounding():
    sub = np.array([[[0.1, 0.2], [123.456, 7.0], [499.999, 3.0], [0.1, 0.2]]])
    p = Pattern("x", "brow", "brow", "brow", "right", "black", "眉", "brow",
                (Shape((sub,), "nonzero"),))
    back = p.mirrored().mirrored().subpaths[0]
    assert np.abs(back - sub).max() <= np.spacing(1000.0)


def test_mirrored_raster_is_the_flipped_raster(bank):
    for p in bank.patterns(side="right"):
        fills = [(p.flatten(0.05), s.fill_rule) for s in p.shapes][:1]
        mfills = [(p.mirrored().flatten(0.05), s.fill_rule) for s in p.shapes][:1]
        a = shape_coverage(fills, 256, ss=4)
        b = shape_coverage(mfills, 256, ss=4)
        assert np.abs(np.fliplr(a) - b).sum() <= 0.02 * a.sum()


def test_arrays_are_read_only(bank):
    p = bank.pattern("test_brow")
    with pytest.raises(ValueError):
        p.subpaths[0][0, 0, 0] = 1.0


def test_flatten_uses_the_core(bank):
    p = bank.pattern("test_socket")
    polys = p.flatten(0.1)
    assert len(polys) == len(p.subpaths) == 2
    for poly, sub in zip(polys, p.subpaths, strict=True):
        expect = lianpu.flatten_cubics(sub, 0.1)[0]
        np.testing.assert_array_equal(poly, expect)


def test_pattern_validation():
    sub = np.zeros((1, 4, 2))
    with pytest.raises(PatternError, match="class"):
        Pattern("x", "nope", "r", "l", "right", "black", "a", "b", (Shape((sub,)),))
    with pytest.raises(PatternError, match="role"):
        Pattern("x", "brow", "brow", "brow", "right", "gold", "a", "b", (Shape((sub,)),))
    with pytest.raises(PatternError, match="at least one sub-path"):
        Pattern("x", "brow", "brow", "brow", "right", "black", "a", "b", ())


# -- canvas and palette ------------------------------------------------------------------------

def test_canvas(bank):
    c = bank.canvas
    assert c.landmarks["eye_inner_r"] == face_to_canvas(-0.17, 0.0)
    assert c.landmarks["eye_inner_l"] == (1000 - 432.0, 625.0)
    assert "nose_tip" in c.landmarks and "nose_tip_l" not in c.landmarks
    assert c.outline and (c.outline[0][-1, 3] == c.outline[0][0, 0]).all()
    assert c.size == (1000.0, 1250.0)


@pytest.mark.parametrize(
    "text, fragment",
    [
        ('outline = "M0 0 H10 V10 Z"\n[landmarks]\neye_l = [1, 2]\n', "give eye_r instead"),
        ('outline = "M0 0 H10 V10 Z"\n[landmarks]\neye_r = [600, 2]\n', "X <= 500"),
        ('outline = "M0 0 H10 V10 Z"\n[landmarks]\neye_r = [1]\n', "two finite numbers"),
        ('outline = "M0 0 H10 V10 Z"\n[landmarks]\neye_r = [1, 2000]\n', "inside the canvas"),
        ('outline = "M0 0 H10 V10"\n[landmarks]\nchin = [1, 2]\n', "Z or z to close"),
        ("[landmarks]\nchin = [1, 2]\n", "outline: expected SVG path data"),
        ('outline = "M0 0 H10 V10 Z"\n', "[landmarks]: expected a table"),
        ('viewbox = [0, 0, 10, 10]\noutline = "M0 0 H10 V10 Z"\n[landmarks]\nc = [1, 2]\n',
         "viewbox"),
        ("landmarks = [", "not valid TOML"),
    ],
)
def test_canvas_errors(tmp_path, text, fragment):
    path = tmp_path / "canvas.toml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(PatternError) as e:
        load_canvas(path)
    assert str(e.value).startswith(str(path)) and fragment in str(e.value)


def test_outline_inside_the_landmarks_table(tmp_path):
    path = tmp_path / "canvas.toml"
    path.write_text('[landmarks]\nchin = [500, 1240]\noutline = "M0 0 H10 V10 Z"\n',
                    encoding="utf-8")
    c = load_canvas(path)
    assert "outline" not in c.landmarks and len(c.outline) == 1


@pytest.mark.parametrize(
    "text, fragment",
    [
        ('a = { hex = "#12345", zh = "x", en = "y" }', "hex"),
        ('a = { hex = "#123456", zh = "", en = "y" }', "zh"),
        ('Bad = { hex = "#123456", zh = "x", en = "y" }', "snake_case"),
        ('a = { hex = "#123456", zh = "x", en = "y", rgb = 1 }', "unknown field"),
        ('a = "#123456"', "expected a table"),
        ("", "at least one colour"),
    ],
)
def test_palette_errors(tmp_path, text, fragment):
    path = tmp_path / "palette.toml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(PatternError, match=fragment):
        load_palette(path)


# -- makeups ---------------------------------------------------------------------------------

def test_makeup_from_toml(bank):
    m = bank.makeup("test_face")
    assert m.title == "测试 Test face" and m.face_type == "整脸"
    assert [layer.pattern.id for layer in m.layers][:2] == ["test_field", "test_brow_ground"]
    mirror = {layer.pattern.id: layer.mirror for layer in m.layers}
    assert mirror == {"test_field": False, "test_brow_ground": True, "test_brow": True,
                      "test_socket": True, "test_emblem": False, "test_pupil": True}
    emblem = m.layers[4]
    assert emblem.role == "black" and m.layer_colour(4) == "#161616"
    assert m.layer_colour(5) == "#101010"  # hex colour in [colours]
    assert len(m.layers[2].painted) == 2 and m.layers[2].painted[1].side == "left"
    assert bank.makeup_ids() == ["test_face"] and bank.makeups()[0] is m


def test_makeup_editing(bank):
    m = bank.makeup("test_face")
    swapped = m.swap("brow", bank.pattern("test_brow"))
    assert swapped is not m and swapped.layers[2].pattern is m.layers[2].pattern
    with pytest.raises(PatternError, match="class 'brow'"):
        m.swap("brow", "test_socket")
    red = m.recolour("socket", "zhu_hong")
    assert red.layer_colour(3) == "#c8102e" and m.layer_colour(3) == "#161616"
    assert m.recolour(0, "#00ff00").layer_colour(0) == "#00ff00"
    with pytest.raises(PatternError, match="palette name"):
        m.recolour(0, "nope")
    with pytest.raises(PatternError, match="layer 'cheek'"):
        m.recolour("cheek", "mo_hei")
    blue = m.with_colours(main="tai_lan")
    assert blue.layer_colour(0) == "#1f4e9c"


def test_makeup_built_programmatically(bank):
    m = bank.new_makeup("mine", "我的", "Mine", {"main": "tai_lan", "black": "mo_hei"})
    m = m.add("test_field").add("brow/brow/test_brow").add("test_socket", mirror=False)
    assert [layer.mirror for layer in m.layers] == [False, True, False]
    assert m.layer_colour(0) == "#1f4e9c"
    with pytest.raises(PatternError, match="role 'white' has no colour"):
        m.add("test_brow_ground")
    with pytest.raises(PatternError, match="no bank"):
        Makeup("x", "x", "x", {}).add("test_brow")


@pytest.mark.parametrize(
    "edit, fragment",
    [
        (lambda s: s.replace('id = "test_face"', 'id = "other"'), "id: expected the file name"),
        (lambda s: s.replace("[colours]", 'colour = "x"\n[colours]'), "colour: unknown field"),
        (lambda s: s.replace('accent = "jin_huang"', 'accent = "gold"'), "colours.accent"),
        (lambda s: s.replace('white = "fen_bai"\n', ""), "role 'white'"),
        (lambda s: s.replace('pupil = "#101010"', 'eyes = "#101010"'), "colours.eyes"),
        (lambda s: s.replace("brow/brow/test_brow", "brow/brow/nope"), "not in the bank"),
        (lambda s: s.replace("brow/brow/test_brow", "test_brow"), "'region/class/id'"),
        (lambda s: s.replace("brow/brow/test_brow", "eye/brow/test_brow"), "region/class"),
        (lambda s: s.replace('role = "black"', 'role = "gold"'), "layers[4].role"),
        (lambda s: s.replace('role = "black"', "mirror = 1"), "layers[4].mirror"),
        (lambda s: s.replace('role = "black"', "scale = 2"), "layers[4].scale"),
        (lambda s: s.replace('name_zh = "测试"', "name_zh = 3"), "name_zh"),
    ],
)
def test_makeup_errors(copy, edit, fragment):
    path = copy / "makeups" / "test_face.toml"
    path.write_text(edit(path.read_text(encoding="utf-8")), encoding="utf-8")
    b = PatternBank(copy, bundled=False)
    with pytest.raises(PatternError) as e:
        b.makeup("test_face")
    assert str(e.value).startswith(str(path)) and fragment in str(e.value), str(e.value)
    report = b.check()
    assert not report.ok and report.makeups == 0


def test_check_collects_every_problem(copy):
    (copy / "brow/brow/test_brow.svg").write_text("<svg", encoding="utf-8")
    (copy / "brow/brow/broken.svg").write_text("<svg/>", encoding="utf-8")
    (copy / "brow/stray.svg").write_text("<svg/>", encoding="utf-8")
    report = PatternBank(copy, bundled=False).check()
    assert not report.ok and report.patterns == 5
    text = str(report)
    assert "not well-formed XML" in text and "root element" in text
    assert "stray.svg: expected patterns/<region>/<class>/<id>.svg" in text
    assert "test_face" in text  # its makeup names the broken brow


def test_bank_folders(tmp_path):
    with pytest.raises(PatternError, match="expected a folder"):
        PatternBank(tmp_path / "nope", bundled=False)
    with pytest.raises(PatternError, match="got none"):
        PatternBank(bundled=False)
    empty = PatternBank(tmp_path, bundled=False)
    assert len(empty) == 0
    with pytest.raises(PatternError, match="canvas.toml: not found"):
        _ = empty.canvas


def test_duplicate_keys_across_folders(copy):
    with pytest.raises(PatternError, match="one folder only"):
        PatternBank(DATA, copy, bundled=False)


def test_user_folder_on_top_of_another(tmp_path):
    user = tmp_path / "user"
    (user / "brow" / "brow").mkdir(parents=True)
    src = (DATA / "brow/brow/test_brow.svg").read_text(encoding="utf-8")
    (user / "brow/brow/my_brow.svg").write_text(src.replace('"test_brow"', '"my_brow"'),
                                                 encoding="utf-8")
    (user / "palette.toml").write_text('mo_hei = { hex = "#000000", zh = "黑", en = "black" }',
                                       encoding="utf-8")
    b = PatternBank(DATA, user, bundled=False)
    assert "my_brow" in b and b.palette["mo_hei"].hex == "#000000"
    assert b.makeup("test_face").swap("brow", "my_brow").layer_colour(2) == "#000000"
    assert b.check().ok and b.overrides


# -- the real bank (patterns/): whatever is there must load and validate ------------------------

def test_bundled_bank_is_found():
    assert bundled_path() == REPO_PATTERNS


def test_real_bank_loads_and_validates(real):
    report = real.check()
    assert report.ok, str(report)
    assert report.patterns >= 45
    assert report.makeups >= 10


# Issue 3's breadth: at least this many patterns per class.
BREADTH = {"field": 6, "brow": 8, "socket": 8, "forehead": 6, "nose": 4, "mouth_corner": 4,
           "cheek": 3, "eyeball": 1, "pupil": 1, "lid": 1, "teeth": 1, "interior": 1}


def test_real_bank_breadth(real):
    counts = {cls: len(keys) for cls, keys in real.classes().items()}
    for cls, least in BREADTH.items():
        assert counts.get(cls, 0) >= least, (cls, counts.get(cls, 0))


def test_real_bank_has_the_classic_makeups(real):
    ids = set(real.makeup_ids())
    for character in ["guan_yu", "bao_zheng", "cao_cao", "zhang_fei", "dou_er_dun", "dian_wei",
                      "jiang_wei", "huang_gai", "xiang_yu", "sun_wukong"]:
        assert character in ids


# -- the command line --------------------------------------------------------------------------

def test_cli_makeups(capsys):
    assert main(["makeups"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert len(out) >= 1 and all(len(line.split("\t")) == 4 for line in out)


def test_cli_render_never_overwrites_silently(tmp_path, capsys):
    svg = tmp_path / "face.svg"
    png = tmp_path / "face.png"
    args = ["render", "--bank", str(DATA), "--makeup", "test_face"]
    assert main([*args, "-o", str(svg)]) == 0
    assert main([*args, "-o", str(png), "--size", "64"]) == 0
    # the face, the fixture's 6 layers, then the hair and the head's contour
    assert svg.read_text(encoding="utf-8").count("<g ") == 9
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    before = png.read_bytes()
    assert main([*args, "-o", str(png), "--size", "32"]) == 2
    assert "exists" in capsys.readouterr().err and png.read_bytes() == before
    assert main([*args, "-o", str(png), "--size", "32", "--force"]) == 0
    assert main([*args, "-o", str(tmp_path / "face.jpg")]) == 2
    assert main(["render", "--makeup", "no_such_makeup", "-o", str(svg), "--force"]) == 2


def test_cli_bank_check(tmp_path, capsys, copy, monkeypatch):
    monkeypatch.chdir(tmp_path)
    sheet = tmp_path / "sheet.png"
    assert main(["bank", "check", str(DATA), "--sheet", str(sheet), "--cell", "48"]) == 0
    out = capsys.readouterr().out
    assert "0 errors" in out and sheet.read_bytes()[:4] == b"\x89PNG"
    # By default the sheet goes to bank-sheet.png, and is never replaced without --force.
    assert main(["bank", "check", str(DATA), "--cell", "48"]) == 0
    first = (tmp_path / "bank-sheet.png").read_bytes()
    assert first[:4] == b"\x89PNG"
    (tmp_path / "bank-sheet.png").write_bytes(b"mine")
    assert main(["bank", "check", str(DATA), "--cell", "48"]) == 0
    assert "not writing the contact sheet" in capsys.readouterr().out
    assert (tmp_path / "bank-sheet.png").read_bytes() == b"mine"
    assert main(["bank", "check", str(DATA), "--cell", "48", "--force"]) == 0
    assert (tmp_path / "bank-sheet.png").read_bytes() == first
    (copy / "brow/brow/test_brow.svg").write_text("<svg", encoding="utf-8")
    (copy / "makeups/test_face.toml").unlink()
    assert main(["bank", "check", str(copy), "--sheet", "-"]) == 1
    assert "not well-formed XML" in capsys.readouterr().out


def test_errors_are_value_errors():
    assert issubclass(SvgError, PatternError) and issubclass(PatternError, ValueError)
    assert issubclass(InputError, ValueError)
