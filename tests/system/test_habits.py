"""What researchers re-running notebook cells rely on: colours in any usual form, missing
files named as such, optional extras named when missing, the shipped example data,
warnings where a result may surprise, short representations, and progress bars."""

import io
import re
import sys

import numpy as np
import pytest

import lianpu
from lianpu._util import progress as _progress
from lianpu._util.optional import EXTRAS, require
from lianpu.bank.colour import CSS_COLOURS, opaque_hex, parse_colour
from lianpu.errors import InputError, LianpuError, MissingExtraError, MissingFileError
from lianpu.render.files import rasterize_makeup

# -- colours --------------------------------------------------------------------------------

@pytest.mark.parametrize("value, rgba", [
    ("white", (1.0, 1.0, 1.0, 1.0)),
    ("RebeccaPurple", (0x66 / 255, 0x33 / 255, 0x99 / 255, 1.0)),
    ("#f80", (1.0, 0x88 / 255, 0.0, 1.0)),
    ("#f808", (1.0, 0x88 / 255, 0.0, 0x88 / 255)),
    ("#FF8000", (1.0, 128 / 255, 0.0, 1.0)),
    ("#ff800080", (1.0, 128 / 255, 0.0, 128 / 255)),
    ("transparent", (0.0, 0.0, 0.0, 0.0)),
    ((255, 128, 0), (1.0, 128 / 255, 0.0, 1.0)),
    ((255, 128, 0, 128), (1.0, 128 / 255, 0.0, 128 / 255)),
    ((255, 128, 0, 0.5), (1.0, 128 / 255, 0.0, 0.5)),
    ((1.0, 0.5, 0.0), (1.0, 0.5, 0.0, 1.0)),
    ([1, 0.5, 0, 0.25], (1.0, 0.5, 0.0, 0.25)),  # mixed: floats 0..1
    (np.array([0.0, 1.0, 0.0]), (0.0, 1.0, 0.0, 1.0)),
])
def test_colour_forms(value, rgba):
    assert parse_colour(value) == pytest.approx(rgba)


@pytest.mark.parametrize("value", ["", "#ff80000", "#12345", "ff8000", "no such colour", "#gg0000",
                                   (1, 2), (1, 2, 3, 4, 5), (256, 0, 0), (1.5, 0, 0),
                                   (-0.1, 0, 0), (True, 0, 0), None, 3, ("a", "b", "c")])
def test_bad_colours_name_the_argument(value):
    with pytest.raises(InputError, match="^background: "):
        parse_colour(value, "background")


def test_css_names_are_the_148_of_css_color_4():
    assert len(CSS_COLOURS) == 148 and CSS_COLOURS["rebeccapurple"] == "#663399"
    assert all(opaque_hex(v) == v for v in CSS_COLOURS.values())


def test_every_form_of_a_background_renders_the_same():
    makeup = lianpu.PatternBank().makeup("bao_zheng")
    want = rasterize_makeup(makeup, 24, background="#ffffff")
    for form in ("white", "#fff", "#FFFFFFFF", (255, 255, 255), (1.0, 1.0, 1.0)):
        assert np.array_equal(rasterize_makeup(makeup, 24, background=form), want), form
    with pytest.raises(InputError, match="background: expected an opaque colour"):
        rasterize_makeup(makeup, 24, background="#ffffff80")


# -- missing files and extras ---------------------------------------------------------------

@pytest.mark.parametrize("read, kind", [
    (lambda p: lianpu.read_au_file(p / "nope.csv"), lianpu.AUDataError),
    (lambda p: lianpu.read_keyframes(p / "nope.toml"), InputError),
    (lambda p: lianpu.load_channel_map(p / "nope.toml"), lianpu.AUBankError),
    (lambda p: lianpu.AUBank(p / "nope"), lianpu.AUBankError),
    (lambda p: lianpu.PatternBank(p / "nope", bundled=False), lianpu.PatternError),
])
def test_a_missing_file_is_a_file_not_found_error(tmp_path, read, kind):
    with pytest.raises(FileNotFoundError, match="nope") as caught:
        read(tmp_path)
    assert isinstance(caught.value, MissingFileError) and isinstance(caught.value, kind)
    assert isinstance(caught.value, LianpuError)


@pytest.mark.parametrize("module", sorted(EXTRAS))
def test_a_missing_extra_names_its_pip_line(monkeypatch, module):
    monkeypatch.setitem(sys.modules, module, None)  # as if it were not installed
    extra, package = EXTRAS[module]
    line = f'{package}, which is not installed: pip install "lianpu[{extra}]"'
    with pytest.raises(MissingExtraError, match=re.escape(line)):
        require(module, "this feature")


def test_the_plot_and_the_video_export_name_their_extras(monkeypatch, tmp_path):
    import lianpu.render.plot

    makeup = lianpu.PatternBank().makeup("guan_yu")
    for name in ("matplotlib", "matplotlib.pyplot", "imageio_ffmpeg"):
        monkeypatch.setitem(sys.modules, name, None)
    with pytest.raises(ImportError, match=r'lianpu\[plot\]'):
        lianpu.render.plot.plot(makeup)
    rig = lianpu.MakeupRig(makeup, lianpu.AUBank())
    anim = lianpu.Animation.from_keyframes(rig, [(0, "neutral"), (0.1, "happy")], fps=10)
    with pytest.raises(MissingExtraError, match=r'lianpu\[video\]'):
        anim.write(tmp_path / "x.mp4", size=16)
    assert not list(tmp_path.iterdir())


# -- shipped data ---------------------------------------------------------------------------

def test_the_example_data_ships_with_the_package(tmp_path, capsys):
    from lianpu.cli.main import main

    track = lianpu.read_au_file(lianpu.data.sample_track_file())
    assert track.source == "openface1" and len(track) == 100
    assert lianpu.read_keyframes(lianpu.data.keyframes_file()).makeup == "guan_yu"
    assert main(["data", "sample-track", "-o", str(tmp_path / "clip.csv")]) == 0
    assert (tmp_path / "clip.csv").read_bytes() == lianpu.data.sample_track_file().read_bytes()
    assert main(["data", "sample-track", "-o", str(tmp_path / "clip.csv")]) == 2  # no --force
    assert "exists" in capsys.readouterr().err
    assert main(["data", "keyframes"]) == 0
    assert capsys.readouterr().out.strip() == str(lianpu.data.keyframes_file())
    with pytest.raises(InputError, match="name: expected one of"):
        lianpu.data.path("nope")


def test_version_is_single_sourced(capsys):
    from lianpu.cli.main import main

    root = lianpu.data.HERE.parents[2]
    with pytest.raises(SystemExit) as done:
        main(["--version"])
    assert done.value.code == 0
    assert capsys.readouterr().out.strip() == f"lianpu {lianpu.__version__}"
    citation = (root / "CITATION.cff").read_text(encoding="utf-8")
    assert f"version: {lianpu.__version__}\n" in citation
    assert f"## {lianpu.__version__}" in (root / "CHANGELOG.md").read_text(encoding="utf-8")


# -- warnings and representations -----------------------------------------------------------

@pytest.fixture(scope="module")
def rig():
    return lianpu.MakeupRig(lianpu.PatternBank().makeup("guan_yu"), lianpu.AUBank())


def test_a_track_that_collapses_warns(rig):
    frames = lianpu.to_expressions(lianpu.read_au_file(lianpu.data.sample_track_file()))
    with pytest.warns(lianpu.LianpuWarning, match="100 frames over 0.099 s become 3 frames"):
        assert len(lianpu.Animation.from_track(rig, frames)) == 3
    assert len(lianpu.Animation.from_track(rig, frames, video_fps=25)) == 100  # no warning


def test_representations_are_short(rig):
    track = lianpu.read_au_file(lianpu.data.sample_track_file())
    frames = lianpu.to_expressions(track)
    for obj, start in ((track, "<AUTrack openface1: 100 frames"),
                       (frames, "<ExpressionTrack: 100 frames")):
        assert repr(obj).startswith(start) and len(repr(obj)) < 200, repr(obj)
    html = lianpu.preset("happy").at(0.5)._repr_html_()
    assert "<table>" in html and "AU12R" in html and "50%" in html
    assert "neutral" in lianpu.Expression()._repr_html_()
    anim = lianpu.Animation.from_keyframes(rig, [(0, "neutral"), (8, "angry")], fps=25)
    player = anim._repr_html_()
    assert player.count("<svg") == 1 and "<animate" in player
    # At most REPR_FRAMES kept frames: one value per kept frame in each animated path.
    values = player.split('values="', 1)[1].split('"', 1)[0]
    assert values.count(";") + 1 <= 51


def test_tracks_convert_to_pandas():
    pd = pytest.importorskip("pandas")
    track = lianpu.read_au_file(lianpu.data.sample_track_file())
    frame = track.to_pandas()
    assert list(frame.columns) == [*track.channels, "success"]
    assert frame.index.name == "time" and np.array_equal(frame.index, track.timestamps)
    assert np.array_equal(frame[list(track.channels)].to_numpy(), track.values)
    frames = lianpu.to_expressions(track)
    table = frames.to_pandas()
    assert isinstance(table, pd.DataFrame) and list(table.columns) == list(frames.aus)
    assert np.array_equal(table.to_numpy(), frames.values)


# -- progress -------------------------------------------------------------------------------

def test_progress_automatic_only_where_someone_watches(monkeypatch):
    monkeypatch.setattr(sys, "stderr", io.StringIO())  # a file or a pipe: no bar
    assert _progress.wanted(None) is False
    assert isinstance(_progress.bar(3, "x"), _progress._Silent)

    class Terminal(io.StringIO):
        def isatty(self):
            return True

    monkeypatch.setattr(sys, "stderr", Terminal())
    assert _progress.wanted(None) is True
    assert _progress.wanted(False) is False
    with _progress.bar(3, "frames", unit="frame") as bar:
        for _ in range(3):
            bar.update()
    assert "3/3" in sys.stderr.getvalue()
    with pytest.raises(InputError, match="progress: expected None"):
        _progress.wanted("yes")


def test_progress_true_without_tqdm_names_the_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "tqdm", None)
    with pytest.raises(MissingExtraError, match=r'lianpu\[progress\]'):
        _progress.wanted(True)


def test_long_work_shows_its_progress_when_asked(rig, tmp_path, capsys):
    anim = lianpu.Animation.from_keyframes(rig, [(0, "neutral"), (0.5, "happy")], fps=10)
    anim.write(tmp_path / "x.gif", size=16, progress=True)
    err = capsys.readouterr().err
    assert "x.gif: 100%" in err and "6/6" in err
    anim.write(tmp_path / "frames", size=16, progress=False)
    assert capsys.readouterr().err == ""
    rows = lianpu.compare("guan_yu", "angry", [0.5, 1.0], "nearest", 32, zooms=(1,),
                          progress=True)
    err = capsys.readouterr().err
    assert "compare: 100%" in err and "2/2" in err and len(rows) == 2
    with pytest.raises(InputError, match="progress: expected None"):
        lianpu.compare("guan_yu", "angry", 1.0, "nearest", 32, zooms=(1,), progress=1)


def test_the_command_line_takes_progress_options(tmp_path, capsys):
    from lianpu.cli.main import main

    keys = str(lianpu.data.keyframes_file())
    assert main(["animate", "--keyframes", keys, "-o", str(tmp_path / "k.gif"), "--size", "16",
                 "--progress"]) == 0
    assert "k.gif: 100%" in capsys.readouterr().err
    assert main(["animate", "--keyframes", keys, "-o", str(tmp_path / "k2.gif"), "--size", "16",
                 "--no-progress"]) == 0
    assert "%" not in capsys.readouterr().err


def test_recolouring_takes_palette_names_and_any_colour_form():
    m = lianpu.PatternBank().makeup("bao_zheng")
    assert m.with_colours(main="zhu_hong").colours["main"] == "zhu_hong"
    for form in ("crimson", "#dc143c", (220, 20, 60), (220 / 255, 20 / 255, 60 / 255)):
        recoloured = m.with_colours(main=form)
        assert recoloured.colours["main"] == "#dc143c"
        assert "#dc143c" in {recoloured.layer_colour(i) for i in range(len(m.layers))}
    with pytest.raises(InputError, match="with_colours: main: expected a CSS colour.*zhu_hong"):
        m.with_colours(main="nope")


@pytest.mark.parametrize("font", ["found", "missing"])
def test_sheets_take_column_headings(monkeypatch, font):
    from lianpu.render import labels as _labels
    from lianpu.render.files import contact_sheet

    if font == "missing":
        monkeypatch.setattr(_labels, "cjk_font", lambda: None)  # the ASCII fallback
    elif _labels.cjk_font() is None:
        pytest.skip("no CJK font on this machine")
    makeups = [lianpu.PatternBank().makeup("bao_zheng")] * 2
    plain = contact_sheet((), makeups, cell=64, columns=3)
    headed = contact_sheet((), makeups, cell=64, columns=3, column_labels=["喜 happy", "怒"])
    band = _labels.label_height(64)
    assert headed.shape == (plain.shape[0] + band, plain.shape[1], 3)
    assert np.array_equal(headed[band:], plain)  # the tiles are untouched
    heading = headed[:band].astype(int)
    for c in (0, 1):  # text drawn in the labelled columns, not in the third
        assert np.ptp(heading[:, c * 64:(c + 1) * 64]) > 100
    assert np.ptp(heading[:, 128:]) < 100
    with pytest.raises(InputError, match="column_labels: expected at most 3"):
        contact_sheet((), makeups, cell=64, columns=3, column_labels=["a"] * 4)
