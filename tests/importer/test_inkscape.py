"""Importing the makeups Inkscape wrote (tests/data/inkscape/): checked, rendered, deformed."""

import contextlib
import io

import numpy as np
import pytest

import lianpu
from lianpu.bank.drawing import Drawing, FilledShape
from lianpu.cli.main import main
from lianpu.errors import InputError
from lianpu.importer import build_import, import_drawing
from paths import ROOT

DATA = ROOT / "tests" / "data" / "inkscape"
SLOW_FILES = ("clones", "strokes")  # about 4 s each here: their lattices grow
FILES = [pytest.param(p, marks=pytest.mark.slow) if p.stem in SLOW_FILES else p
         for p in sorted(DATA.glob("*.svg")) if p.stem != "transforms"]


def _cli(args):
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        status = main(args)
    return status, out.getvalue(), err.getvalue()


def _placed(drawing, result) -> Drawing:
    """The drawing's imported shapes as they lie on the canvas, in the drawing's order."""
    keep = {k for piece in result.pieces for k in piece.shapes}
    shapes = [FilledShape(s.id, s.label, s.group, s.fill, 1.0, s.fill_rule,
                          subpaths=tuple(result.placement.apply(sub) for sub in s.subpaths))
              for k, s in enumerate(drawing.shapes) if k in keep]
    return Drawing.from_shapes(shapes)


@pytest.mark.parametrize("path", FILES, ids=lambda p: getattr(p, "stem", None))
def test_each_file_imports_checks_and_paints_what_was_drawn(path, tmp_path):
    result = import_drawing(path, tmp_path / "bank")
    folder = lianpu.PatternBank(tmp_path / "bank")
    report = folder.check()
    assert report.ok, report.errors
    makeup = folder.makeup(result.id)
    # The patterns paint what the drawing's shapes paint there (colours to the palette's
    # within ΔE 6: compared in the drawing's own colours, so the fills are the matched ones).
    drawing = lianpu.read_svg(path)
    fills = {m.fill: makeup.palette[m.name].hex for m in result.colours.values()}
    placed = _placed(drawing, result)
    placed = Drawing.from_shapes([FilledShape(s.id, s.label, s.group, fills[s.fill], 1.0,
                                              s.fill_rule, subpaths=s.subpaths)
                                  for s in placed.shapes])
    a = lianpu.rasterize_makeup(placed, 200).astype(int)
    b = lianpu.rasterize_makeup(makeup, 200, face=False).astype(int)
    close = np.all(np.abs(a - b) <= 16, axis=2).mean()
    assert close >= 0.99, close


def test_layers_css_table(tmp_path):
    result = import_drawing(DATA / "layers_css.svg", tmp_path / "bank", id="css_face")
    by_id = {a.id: a for a in result.assignments}
    assert by_id["face"].class_ is None and by_id["face"].how == "face outline"
    for stem, cls in (("socket", "socket"), ("eye", "pupil"), ("brow", "brow")):
        assert by_id[f"{stem}_r"].class_ == by_id[f"{stem}_l"].class_ == cls
    assert (by_id["nose"].class_, by_id["mouth"].class_, by_id["emblem"].class_) == (
        "nose", "interior", "forehead")
    pairs = [p for p in result.pieces if p.mirror]
    assert len(pairs) == 3 and all(p.distance < 0.05 for p in pairs)
    assert "rect6" not in by_id  # the hidden sketch layer is not drawn, so not imported
    assert result.makeup.skin == "#f3d9c4"  # the face's own colour (no palette colour near)
    text = result.table()
    assert "css_face_brow_1" in text and "label 'pupil'" in text


@pytest.mark.slow
def test_a_shape_off_the_canvas_is_named_and_can_be_skipped(tmp_path):
    path = DATA / "transforms.svg"
    with pytest.raises(InputError, match=r"shape 'cheek_r'.*off the face canvas"):
        import_drawing(path, tmp_path / "bank")
    assert not (tmp_path / "bank").exists()
    result = import_drawing(path, tmp_path / "bank", mapping={"classes": {"cheek_r": "skip"}})
    row = next(a for a in result.assignments if a.id == "cheek_r")
    assert row.class_ is None and "map.toml" in row.how
    assert lianpu.PatternBank(tmp_path / "bank").check().ok


def test_reader_warnings_reach_the_table(tmp_path):
    result = import_drawing(DATA / "unsupported.svg", tmp_path / "bank")
    assert any("linearGradient" in n for n in result.notes)
    assert "note: " in result.table()


def test_landmarks_in_map_toml_place_the_drawing(tmp_path):
    drawing = lianpu.read_svg(DATA / "layers_css.svg")
    canvas = lianpu.PatternBank().canvas
    # Three drawing points put exactly where a known similarity sends the landmarks.
    names = ("eye_centre_r", "eye_centre_l", "mouth_centre")
    s, t = 0.8, np.array([40.0, -25.0])
    points = {n: tuple((np.array(canvas.landmarks[n]) - t) / s) for n in names}
    lines = [f"{n} = [{float(x)!r}, {float(y)!r}]" for n, (x, y) in points.items()]
    (tmp_path / "map.toml").write_text("[landmarks]\n" + "\n".join(lines) + "\n",
                                       encoding="utf-8")
    result = build_import(drawing, "by_landmarks", tmp_path / "map.toml")
    np.testing.assert_allclose(result.placement.matrix, s * np.eye(2), atol=1e-12)
    np.testing.assert_allclose(result.placement.offset, t, atol=1e-9)
    assert result.placement.residual < 1e-9 and "3 landmarks" in result.placement.how


@pytest.mark.slow
def test_the_command_line_imports_refuses_to_replace_and_renders(tmp_path):
    out = tmp_path / "bank"
    status, text, err = _cli(["import", str(DATA / "layers_css.svg"), "--out", str(out),
                              "--id", "css_face"])
    assert status == 0, err
    assert "css_face_socket_1" in text and "wrote" in text
    status, _, err = _cli(["import", str(DATA / "layers_css.svg"), "--out", str(out),
                           "--id", "css_face"])
    assert status == 2 and "exists" in err and "Traceback" not in err
    status, _, err = _cli(["import", str(DATA / "clones.svg"), "--out", str(out),
                           "--id", "css_face", "--force"])
    assert status == 0, err
    status, _, err = _cli(["bank", "check", str(out), "--sheet", "-"])
    assert status == 0, err
    png = tmp_path / "x.png"
    status, _, err = _cli(["render", "--bank", str(out), "--makeup", "css_face",
                           "--expression", "angry", "--size", "64", "-o", str(png)])
    assert status == 0, err
    assert png.stat().st_size > 0


def test_bad_arguments_get_clear_errors(tmp_path):
    status, _, err = _cli(["import", str(DATA / "layers_css.svg"), "--out", str(tmp_path / "b"),
                           "--id", "Not-Snake"])
    assert status == 2 and "id: expected ASCII snake_case" in err
    status, _, err = _cli(["import", str(DATA / "layers_css.svg"), "--out", str(tmp_path / "b"),
                           "--id", "guan_yu"])
    assert status == 2 and "'guan_yu' is a makeup of the bank already" in err
    (tmp_path / "map.toml").write_text('[classes]\nface = "nostril"\n', encoding="utf-8")
    status, _, err = _cli(["import", str(DATA / "layers_css.svg"), "--out", str(tmp_path / "b"),
                           "--map", str(tmp_path / "map.toml")])
    assert status == 2 and "classes.face: expected a class" in err
    status, _, err = _cli(["import", str(tmp_path / "missing.svg"), "--out",
                           str(tmp_path / "b")])
    assert status in (1, 2) and "missing.svg" in err and "Traceback" not in err
    assert not (tmp_path / "b").exists()
