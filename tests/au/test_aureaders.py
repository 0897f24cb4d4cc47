"""Readers of real AU files (OpenFace, Py-Feat), the channel map, mirroring and smoothing."""


import numpy as np
import pytest

from lianpu import Expression, LianpuError, MissingFileError
from lianpu.au.channel_map import load_channel_map, smooth, to_expressions
from lianpu.au.tracks import (
    BLENDSHAPES,
    AUDataError,
    read_au_file,
    read_openface,
    read_pyfeat,
)
from lianpu.errors import AUBankError, InputError
from paths import ROOT, TESTS

DATA = TESTS / "data" / "au"
OF1 = DATA / "openface1_excerpt.csv"
PF2 = DATA / "pyfeat_v2_excerpt.csv"

OF_R = ["AU01_r", "AU02_r", "AU04_r", "AU05_r", "AU06_r", "AU07_r", "AU09_r", "AU10_r",
        "AU12_r", "AU14_r", "AU15_r", "AU17_r", "AU20_r", "AU23_r", "AU25_r", "AU26_r",
        "AU45_r"]
OF_C = [c[:-1] + "c" for c in OF_R[:-1]] + ["AU28_c", "AU45_c"]


def openface_csv(tmp_path, rows, *, face_id=True, sep=", ", name="of.csv", r_cols=OF_R,
                 c_cols=OF_C):
    """A synthetic OpenFace CSV; rows are dicts (timestamp, success, face_id, AU...)."""
    head = ["frame"] + (["face_id"] if face_id else []) + ["timestamp", "confidence",
                                                          "success"]
    cols = head + ["pose_Tx"] + list(r_cols) + list(c_cols)
    lines = [sep.join(cols)]
    for i, r in enumerate(rows):
        base = {"frame": i + 1, "face_id": 0, "timestamp": f"{i * 0.04:.3f}",
                "confidence": 0.98, "success": 1, "pose_Tx": 12.5}
        base.update(r)
        lines.append(sep.join(str(base.get(c, "0.00")) for c in cols))
    p = tmp_path / name
    p.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return p


# -- the real samples ------------------------------------------------------------------------

def test_openface_1x_sample():
    t = read_openface(OF1)
    assert t.source == "openface1"
    assert t.values.shape == (10, 35)
    assert t.channels[:2] == ("AU01_r", "AU02_r") and t.channels[-1] == "AU45_c"
    np.testing.assert_allclose(t.timestamps, np.arange(10) * 0.001, atol=1e-12)
    assert t.values.min() >= 0 and t.values.max() <= 1
    # AU_r divided by 5: compare with the raw file
    header = [h.strip() for h in OF1.read_text().splitlines()[0].split(",")]
    raw = OF1.read_text().splitlines()[1].split(",")
    assert t.channel("AU01_r")[0] == pytest.approx(float(raw[header.index("AU01_r")]) / 5)
    assert read_au_file(OF1).source == "openface1"


def test_pyfeat_v2_sample():
    t = read_pyfeat(PF2)
    assert t.source == "pyfeat"
    assert t.channels[:2] == ("AU01", "AU02")
    assert set(BLENDSHAPES) <= set(t.channels) and len(t.channels) == 20 + 52
    assert t.channel("AU12")[0] == pytest.approx(0.9962433)
    np.testing.assert_array_equal(t.timestamps, [0, 0, 0])  # approx_time, whole seconds
    np.testing.assert_allclose(read_pyfeat(PF2, fps=30).timestamps, [0, 2 / 30, 4 / 30])
    assert read_au_file(PF2).source == "pyfeat"


def test_samples_to_expressions():
    e = to_expressions(read_openface(OF1))
    assert len(e) == 10 and all(isinstance(x, Expression) for x in e.expressions)
    assert "AU12R" in e.aus and "AU12L" in e.aus
    p = to_expressions(read_pyfeat(PF2))
    assert p.expressions[0].intensities["AU12R"] == pytest.approx(0.9962433)
    b = to_expressions(read_pyfeat(PF2), section="blendshapes")
    t = read_pyfeat(PF2)
    assert b.expressions[0].intensities["AU12R"] == pytest.approx(
        t.channel("mouthSmileRight")[0])
    assert b.expressions[0].intensities["AU12L"] == pytest.approx(
        t.channel("mouthSmileLeft")[0])


def test_shared_samples_when_present():
    shared = ROOT.parent / "shared" / "samples"
    if not shared.is_dir():
        pytest.skip("shared/samples not beside the repo")
    assert len(read_openface(shared / "openface_pyfeat_OpenFace_Test.csv")) == 100
    assert len(read_pyfeat(shared / "pyfeat_v2_news_sample_001.csv")) == 20


# -- layouts ----------------------------------------------------------------------------------

@pytest.mark.parametrize("face_id, source", [(True, "openface2"), (False, "openface1")])
@pytest.mark.parametrize("sep", [", ", ","])
def test_layouts(tmp_path, face_id, source, sep):
    p = openface_csv(tmp_path, [{"AU12_r": "2.50", "AU12_c": "1.0"}, {"AU12_r": "5.00"}],
                     face_id=face_id, sep=sep)
    t = read_openface(p)
    assert t.source == source
    np.testing.assert_allclose(t.channel("AU12_r"), [0.5, 1.0])
    np.testing.assert_allclose(t.channel("AU12_c"), [1.0, 0.0])
    np.testing.assert_allclose(t.timestamps, [0.0, 0.04])


def test_presence_precisions_and_clamp(tmp_path):
    p = openface_csv(tmp_path, [{"AU12_c": "1"}, {"AU12_c": "1.00"}, {"AU12_r": "5.3"},
                                {"AU12_r": "-0.1"}])
    t = read_openface(p)
    np.testing.assert_allclose(t.channel("AU12_c"), [1, 1, 0, 0])
    np.testing.assert_allclose(t.channel("AU12_r"), [0, 0, 1, 0])


def test_multi_face(tmp_path):
    p = openface_csv(tmp_path, [{"face_id": 0, "AU12_r": "1.0"}, {"face_id": 1, "AU12_r": "4.0"}])
    with pytest.raises(AUDataError, match="face_id"):
        read_openface(p)
    np.testing.assert_allclose(read_openface(p, face_id=1).channel("AU12_r"), [0.8])
    with pytest.raises(AUDataError, match="face_id 7"):
        read_openface(p, face_id=7)


# -- failed frames ----------------------------------------------------------------------------

def test_success_zero(tmp_path):
    rows = [{"success": 0}, {"AU12_r": "2.0"}, {"success": 0}, {"AU12_r": "4.0"}]
    p = openface_csv(tmp_path, rows)
    held = read_openface(p)
    np.testing.assert_allclose(held.channel("AU12_r"), [0, 0.4, 0.4, 0.8])
    np.testing.assert_array_equal(held.success, [False, True, False, True])
    skipped = read_openface(p, failed="skip")
    np.testing.assert_allclose(skipped.channel("AU12_r"), [0.4, 0.8])
    np.testing.assert_allclose(skipped.timestamps, [0.04, 0.12])
    np.testing.assert_allclose(read_openface(p, failed="keep").channel("AU12_r"),
                               [0, 0.4, 0, 0.8])
    with pytest.raises(AUDataError, match="failed"):
        read_openface(p, failed="drop")


def test_pyfeat_no_face_rows(tmp_path):
    p = tmp_path / "fex.csv"
    p.write_text("AU01,AU12,frame,approx_time\n0.1,0.5,0,00:00\n,,1,00:00\n0.2,0.7,2,01:05\n")
    t = read_pyfeat(p)
    np.testing.assert_allclose(t.channel("AU12"), [0.5, 0.5, 0.7])
    np.testing.assert_allclose(t.timestamps, [0, 0, 65])
    assert len(read_pyfeat(p, failed="skip")) == 2


# -- the mapping ------------------------------------------------------------------------------

def test_only_au12_maps_to_both_sides(tmp_path):
    p = openface_csv(tmp_path, [{"AU12_r": "3.00"}])
    e = to_expressions(read_openface(p)).expressions[0]
    assert e.intensities == pytest.approx({"AU12R": 0.6, "AU12L": 0.6})


def test_blendshapes_per_side_and_mirror(tmp_path):
    p = tmp_path / "bs.csv"
    p.write_text("mouthSmileRight,mouthSmileLeft,browInnerUp,jawOpen,frame\n"
                 "0.8,0.2,0.4,0.3,0\n")
    t = read_pyfeat(p, fps=25)
    e = to_expressions(t, section="blendshapes").expressions[0].intensities
    assert e == pytest.approx({"AU12R": 0.8, "AU12L": 0.2, "AU1R": 0.4, "AU1L": 0.4,
                               "AU26": 0.3})
    m = to_expressions(t, section="blendshapes", mirror=True).expressions[0].intensities
    assert m == pytest.approx({"AU12R": 0.2, "AU12L": 0.8, "AU1R": 0.4, "AU1L": 0.4,
                               "AU26": 0.3})


def test_mapped_sums_are_clamped(tmp_path):
    p = tmp_path / "bs.csv"
    p.write_text("mouthPressRight,mouthPressLeft,frame\n1.0,1.0,0\n")
    cmap = {"blendshapes": {"mouthPressRight": {"AU24": 1.0}, "mouthPressLeft": {"AU24": 1.0}}}
    e = to_expressions(read_pyfeat(p, fps=25), section="blendshapes", channel_map=cmap)
    assert e.expressions[0].intensities == {"AU24": 1.0}


def test_bundled_map_is_valid():
    m = load_channel_map()
    assert set(m) == {"openface", "pyfeat", "blendshapes"}
    assert m["openface"]["AU12_r"] == {"AU12R": 1.0, "AU12L": 1.0}
    assert m["blendshapes"]["mouthSmileLeft"] == {"AU12L": 1.0}
    assert set(m["blendshapes"]) <= set(BLENDSHAPES)


@pytest.mark.parametrize("body, match", [
    ("[openface]\nAU12_r = { AU99 = 1.0 }\n", "AU99"),
    ("[openface]\nAU12_r = { AU12 = -1.0 }\n", "weight"),
    ("[openface]\nAU12_r = 1.0\n", "inline table"),
    ("[webcam]\nx = { AU12 = 1.0 }\n", "unknown section"),
    ("[openface\n", "TOML"),
])
def test_bad_map(tmp_path, body, match):
    p = tmp_path / "map.toml"
    p.write_text(body)
    with pytest.raises(AUBankError, match=match):
        load_channel_map(p)


def test_map_without_matching_channels(tmp_path):
    p = openface_csv(tmp_path, [{}])
    with pytest.raises(InputError, match="none of the channels"):
        to_expressions(read_openface(p), section="blendshapes")


# -- smoothing --------------------------------------------------------------------------------

def test_centred_moving_average():
    x = np.array([[0.0], [0.0], [0.9], [0.0], [0.0]])
    np.testing.assert_allclose(smooth(x, np.arange(5), "centred", 3)[:, 0],
                               [0, 0.3, 0.3, 0.3, 0])
    np.testing.assert_allclose(smooth(x, np.arange(5), "centred", 1), x)
    with pytest.raises(InputError, match="odd"):
        smooth(x, np.arange(5), "centred", 4)


def test_ema():
    t = np.array([0.0, 0.1, 0.2])
    y = smooth(np.array([[0.0], [1.0], [1.0]]), t, "ema", 0.1)[:, 0]
    a = 1 - np.exp(-1.0)
    np.testing.assert_allclose(y, [0, a, a + a * (1 - a)])
    with pytest.raises(InputError, match="time constant"):
        smooth(np.zeros((2, 1)), t[:2], "ema", 0)
    with pytest.raises(InputError, match="smoothing"):
        smooth(np.zeros((2, 1)), t[:2], "gauss")


def test_smoothing_through_to_expressions(tmp_path):
    p = openface_csv(tmp_path, [{}, {"AU12_r": "4.5"}, {}])
    e = to_expressions(read_openface(p), smoothing="centred", window=3)
    np.testing.assert_allclose(e.values[:, e.aus.index("AU12R")], [0.45, 0.3, 0.45])


# -- files that are not what they claim -------------------------------------------------------

def test_missing_au_columns(tmp_path):
    p = openface_csv(tmp_path, [{}], r_cols=[], c_cols=["AU12_c"])
    with pytest.raises(AUDataError, match=r"of\.csv: missing AU columns"):
        read_openface(p)
    q = tmp_path / "fex.csv"
    q.write_text("FaceScore,frame,approx_time\n0.9,0,00:00\n")
    with pytest.raises(AUDataError, match="missing AU columns"):
        read_pyfeat(q)


def test_missing_timestamp(tmp_path):
    p = tmp_path / "of.csv"
    p.write_text("frame, success, AU12_r\n1, 1, 0.5\n")
    with pytest.raises(AUDataError, match="missing column 'timestamp'"):
        read_openface(p)
    q = tmp_path / "fex.csv"
    q.write_text("AU12\n0.5\n")
    with pytest.raises(AUDataError, match="approx_time"):
        read_pyfeat(q)


def test_non_numeric(tmp_path):
    p = openface_csv(tmp_path, [{}, {"AU12_r": "high"}])
    with pytest.raises(AUDataError, match=r"of\.csv: line 3, column 'AU12_r'.*'high'"):
        read_openface(p)
    q = tmp_path / "fex.csv"
    q.write_text("AU12,frame,approx_time\nx,0,00:00\n")
    with pytest.raises(AUDataError, match="line 2, column 'AU12'"):
        read_pyfeat(q)


def test_truncated_row(tmp_path):
    p = openface_csv(tmp_path, [{}, {}])
    text = p.read_text()
    p.write_text(text[: len(text) - 40])
    with pytest.raises(AUDataError, match="line 3: truncated"):
        read_openface(p)


@pytest.mark.parametrize("content", ["", "\n\n"])
def test_empty_file(tmp_path, content):
    p = tmp_path / "of.csv"
    p.write_text(content)
    with pytest.raises(AUDataError, match="empty file"):
        read_openface(p)
    with pytest.raises(AUDataError, match="empty file"):
        read_au_file(p)


def test_header_only(tmp_path):
    p = openface_csv(tmp_path, [])
    with pytest.raises(AUDataError, match="no data rows"):
        read_openface(p)


def test_wrong_encoding(tmp_path):
    p = tmp_path / "of.csv"
    p.write_bytes("frame, timestamp, success, AU12_r\n1, 0.0, 1, 0.5\n".encode("utf-16"))
    with pytest.raises(AUDataError, match="UTF-8"):
        read_openface(p)
    q = tmp_path / "latin.csv"
    q.write_bytes(b"frame, timestamp, success, AU12_r\n1, 0.0, 1, 0.5 \xe9\n")
    with pytest.raises(AUDataError, match="line 2: expected UTF-8"):
        read_openface(q)


def test_not_an_au_file(tmp_path):
    p = tmp_path / "x.csv"
    p.write_text("a,b\n1,2\n")
    with pytest.raises(AUDataError, match="not an OpenFace CSV"):
        read_au_file(p)
    with pytest.raises(AUDataError, match="missing.csv: cannot be read: no such file") as missing:
        read_openface(tmp_path / "missing.csv")
    assert isinstance(missing.value, FileNotFoundError)
    assert isinstance(missing.value, MissingFileError)


def test_errors_are_value_errors():
    assert issubclass(AUDataError, LianpuError) and issubclass(AUDataError, ValueError)
