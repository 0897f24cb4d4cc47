"""Animation: keyframe interpolation, batched geometry, GIF/MP4/SVG/PNG export, safe files, CLI."""

import copy
import os
import re
import signal
import subprocess
import sys
import textwrap
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import cv2
import imageio_ffmpeg
import numpy as np
import pytest
from PIL import Image, ImageSequence

from lianpu import PatternBank
from lianpu.animate import (
    EASINGS,
    TRACK_FPS,
    Animation,
    Keyframe,
    gif_palette,
    keyframe_intensities,
    read_keyframes,
)
from lianpu.au.aubank import AUBank
from lianpu.au.channel_map import ExpressionTrack, to_expressions
from lianpu.au.expression import Expression, parse_expression, preset
from lianpu.au.tracks import read_openface, read_pyfeat
from lianpu.bank.palette import parse_hex
from lianpu.cli.main import main
from lianpu.data import keyframes_file
from lianpu.errors import AUBankError, InputError, LianpuWarning
from lianpu.render.raster import rasterize_makeup
from lianpu.rig.express import MakeupRig
from paths import TESTS

DATA = TESTS / "data"
OF1 = DATA / "au" / "openface1_excerpt.csv"
PF2 = DATA / "au" / "pyfeat_v2_excerpt.csv"
KEYS = DATA / "anim_keyframes.toml"
EXAMPLE = keyframes_file()
SVG_NS = "{http://www.w3.org/2000/svg}"
WHITE = "#ffffff"


@pytest.fixture(scope="module")
def au_bank():
    return AUBank()


@pytest.fixture(scope="module")
def rig(au_bank):
    return MakeupRig(PatternBank().makeup("guan_yu"), au_bank)


@pytest.fixture(scope="module")
def anim(rig):
    """11 frames at 10 fps, every frame different from the one before."""
    return Animation.from_keyframes(rig, [(0.0, "neutral"), (0.4, "happy"), (1.0, "angry")],
                                    fps=10, easing="smoothstep")


def _vec(rig, spec, intensity=1.0):
    return rig.alpha(parse_expression(spec, rig.au_bank, intensity))


# -- easing and keyframes ---------------------------------------------------------------------

@pytest.mark.parametrize("name", sorted(EASINGS))
def test_easing_endpoints_exact_range_and_monotone(name):
    u = np.linspace(0.0, 1.0, 10001)
    s = EASINGS[name](u)
    assert s[0] == 0.0 and s[-1] == 1.0
    assert s.min() >= 0.0 and s.max() <= 1.0
    assert np.all(np.diff(s) >= 0.0)


def test_easing_values():
    q = np.array([0.25, 0.5])
    assert EASINGS["smoothstep"](q).tolist() == [0.15625, 0.5]
    assert EASINGS["ease-in"](q).tolist() == [0.015625, 0.125]
    assert EASINGS["ease-out"](q).tolist() == [0.578125, 0.875]
    assert EASINGS["ease-in-out"](q).tolist() == [0.0625, 0.5]
    assert EASINGS["hold"](np.array([0.0, 0.999, 1.0])).tolist() == [0.0, 0.0, 1.0]


def test_intensities_at_keyframe_times_are_the_keyframes_exactly(rig):
    kf = [Keyframe(0.0, preset("neutral")),
          Keyframe(0.37, preset("happy").at(0.7), "ease-in"),
          Keyframe(1.2, parse_expression("angry, AU26=0.3", intensity=0.9), "hold"),
          Keyframe(2.05, preset("sad"))]
    times = [k.time for k in kf]
    alpha = keyframe_intensities(kf, times, rig.names, easing="smoothstep")
    for row, k in zip(alpha, kf, strict=True):
        assert np.array_equal(row, rig.alpha(k.expression))
    # The same through frames that land on the keyframes (fps 100: 0.37 s is frame 37).
    a = Animation.from_keyframes(rig, kf, fps=100, easing="smoothstep")
    for k in kf:
        assert np.array_equal(a.alpha[round(k.time * 100)], rig.alpha(k.expression))


def test_linear_midpoint_and_eased_quarter(rig):
    va, vb = _vec(rig, "happy"), _vec(rig, "sad")
    kf = [(0.0, "happy"), (2.0, "sad")]
    mid = keyframe_intensities(kf, [1.0], rig.names)[0]
    assert np.array_equal(mid, 0.5 * va + 0.5 * vb)
    np.testing.assert_allclose(mid, (va + vb) / 2, rtol=0, atol=1e-15)
    # smoothstep at u = 1/4 is 5/32.
    quarter = keyframe_intensities(kf, [0.5], rig.names, easing="smoothstep")[0]
    np.testing.assert_allclose(quarter, (27 / 32) * va + (5 / 32) * vb, rtol=0, atol=1e-15)


def test_intensities_hold_before_the_first_and_after_the_last_keyframe(rig):
    va, vb = _vec(rig, "happy"), _vec(rig, "sad")
    kf = [(0.5, "happy"), (1.5, "sad")]
    alpha = keyframe_intensities(kf, [0.0, 0.25, 0.5, 1.5, 1.7, 30.0], rig.names)
    for row in alpha[:3]:
        assert np.array_equal(row, va)
    for row in alpha[3:]:
        assert np.array_equal(row, vb)


def test_per_segment_easing_and_monotone_segments(rig):
    va, vb = _vec(rig, "happy"), _vec(rig, "angry")
    kf = [Keyframe(0.0, preset("happy"), "hold"), Keyframe(1.0, preset("angry"), "ease-in-out"),
          Keyframe(2.0, preset("happy"))]
    t = np.linspace(0.0, 2.0, 401)
    alpha = keyframe_intensities(kf, t, rig.names)
    held = (t > 0) & (t < 1.0)
    assert all(np.array_equal(row, va) for row in alpha[held])
    assert np.array_equal(alpha[200], vb)  # t = 1.0
    # From 1 s to 2 s every AU moves monotonically from angry towards happy.
    seg = alpha[200:]
    steps = np.diff(seg, axis=0) * np.sign(va - vb)
    assert steps.min() >= -1e-15
    assert np.abs(seg[1:-1] - seg[0]).max() > 0.1  # it did move


def test_frames_on_the_fps_grid_and_duration(rig):
    a = Animation.from_keyframes(rig, [(0.0, "neutral"), (1.0, "happy")], fps=10)
    assert len(a) == 11
    assert np.array_equal(a.times, np.arange(11) / 10)
    assert np.array_equal(a.alpha[10], _vec(rig, "happy"))
    assert a.duration == pytest.approx(1.1)
    longer = Animation.from_keyframes(rig, [(0.0, "neutral"), (1.0, "happy")], fps=10,
                                      duration=1.25)
    assert len(longer) == 13
    assert np.array_equal(longer.alpha[12], longer.alpha[10])
    with pytest.raises(InputError, match="duration: expected at least"):
        Animation.from_keyframes(rig, [(0.0, "neutral"), (1.0, "happy")], duration=0.5)


def test_keyframes_refused(rig):
    with pytest.raises(InputError, match=r"keyframes\[1\]\.time.*strictly increasing"):
        Animation.from_keyframes(rig, [(1.0, "happy"), (1.0, "sad")])
    with pytest.raises(InputError, match="easing: expected one of"):
        Animation.from_keyframes(rig, [(0.0, "happy")], easing="bouncy")
    with pytest.raises(InputError, match="fps: expected a number > 0"):
        Animation.from_keyframes(rig, [(0.0, "happy")], fps=-5)
    with pytest.raises(InputError, match="keyframe time: expected a number >= 0"):
        Keyframe(-1.0, preset("happy"))
    with pytest.raises(InputError, match="alpha: expected intensities in"):
        Animation(rig, np.full((2, len(rig.names)), 1.5), 10)


# -- batched geometry -------------------------------------------------------------------------

class _Counting:
    """Stands in for the compiled Rig, recording the shapes it is called with."""

    def __init__(self, rig):
        self.rig, self.calls = rig, []

    def evaluate(self, alpha):
        self.calls.append(np.shape(alpha))
        return self.rig.evaluate(alpha)


def test_geometry_is_one_batched_call_equal_to_per_frame_points(rig, anim):
    spy = copy.copy(rig)
    spy.rig = _Counting(rig.rig)
    a = Animation(spy, anim.alpha, anim.fps)
    points = a.points
    assert spy.rig.calls == [(len(anim), len(rig.names))]
    assert points.shape == (len(anim), rig.rig.size, 2)
    for k in range(len(a)):
        assert np.array_equal(points[k], rig.points(a.expression(k)))
    assert np.array_equal(points, rig.points([a.expression(k) for k in range(len(a))]))


def test_frame_raster_is_the_reference_rasteriser_bit_for_bit(anim):
    for k, bg in ((0, None), (6, WHITE)):
        ref = rasterize_makeup(anim.drawing(k), 64, ss=4, background=bg)
        assert np.array_equal(anim.frame(k, 64, background=bg, ss=4), ref)


# -- real AU data -----------------------------------------------------------------------------

def _track(times, values, aus=("AU12R", "AU6L")):
    values = np.asarray(values, dtype=float)
    exprs = [Expression(dict(zip(aus, row, strict=True))) for row in values]
    return ExpressionTrack(np.asarray(times, dtype=float), exprs, tuple(aus), values)


def test_track_frames_kept_when_evenly_spaced(rig):
    rng = np.random.default_rng(3)
    times = np.round(np.arange(20) * 0.04, 3)  # 25 fps, written to the ms as OpenFace does
    values = rng.uniform(0, 1, (20, 2))
    a = Animation.from_track(rig, _track(times, values))
    assert len(a) == 20 and a.fps == pytest.approx(25.0)
    assert np.array_equal(a.times, times)
    i12, i6 = rig.names.index("AU12R"), rig.names.index("AU6L")
    assert np.array_equal(a.alpha[:, [i12, i6]], values)
    assert np.count_nonzero(a.alpha) == np.count_nonzero(values)


def test_track_resampled_when_frames_are_missing(rig):
    rng = np.random.default_rng(4)
    times = np.delete(np.arange(20) * 0.04, [5, 6])  # two dropped frames
    values = rng.uniform(0, 1, (18, 2))
    a = Animation.from_track(rig, _track(times, values))
    assert a.fps == TRACK_FPS
    assert len(a) == int(np.floor(0.76 * TRACK_FPS + 1e-9)) + 1
    np.testing.assert_allclose(a.times, np.arange(len(a)) / TRACK_FPS)
    i12 = rig.names.index("AU12R")
    np.testing.assert_allclose(a.alpha[:, i12], np.interp(a.times, times, values[:, 0]))
    # Asking for the file's own rate resamples on its grid: the frames that exist come back.
    b = Animation.from_track(rig, _track(times, values), fps=25)
    assert len(b) == 20
    np.testing.assert_allclose(b.alpha[[0, 4, 7, 19], i12], values[[0, 4, 5, 17], 0],
                               atol=1e-12)


def test_track_of_a_real_openface_file(rig):
    track = to_expressions(read_openface(OF1))
    with pytest.warns(LianpuWarning, match=r"10 frames over 0.009 s become 1 frames at 30 "
                                           r"fps.*video_fps="):
        fast = Animation.from_track(rig, track)  # 1 kHz timestamps: resampled at 30 fps
    assert fast.fps == TRACK_FPS and len(fast) == 1
    a = Animation.from_track(rig, track, video_fps=10)
    assert len(a) == 10 and a.fps == 10
    np.testing.assert_allclose(a.times, np.arange(10) / 10)
    cols = [rig.names.index(n) for n in track.aus]
    assert np.array_equal(a.alpha[:, cols], track.values)


def test_track_timestamps_that_repeat_are_refused(rig):
    with pytest.raises(InputError, match="approx_time"):
        Animation.from_track(rig, to_expressions(read_pyfeat(PF2)))
    a = Animation.from_track(rig, to_expressions(read_pyfeat(PF2, fps=30)))
    assert len(a) == 3 and a.fps == pytest.approx(15.0)  # frames 0, 2, 4 of a 30 fps video
    with pytest.raises(AUBankError, match="AU99R"):
        Animation.from_track(rig, _track([0.0, 0.1], [[0.5], [0.2]], aus=("AU99R",)))


# -- GIF --------------------------------------------------------------------------------------

def test_gif_palette_keeps_the_flat_colours_exactly():
    flat = ["#ffffff", "#a52a22", "#1a1a1a", "#f1d9c4"]
    pal = gif_palette(flat)
    assert pal.shape[1] == 3 and 200 < len(pal) <= 256
    assert [tuple(int(v) for v in c) for c in pal[:4]] == [parse_hex(c) for c in flat]
    assert len({tuple(c) for c in pal}) == len(pal)
    assert (0xd2, 0x94, 0x90) in {tuple(int(v) for v in c) for c in pal}  # white/red at 1/2


def test_gif_round_trip(anim, tmp_path):
    path = anim.write(tmp_path / "a.gif", size=96)
    assert not [p for p in tmp_path.iterdir() if p.name != "a.gif"]
    with Image.open(path) as im:
        assert im.n_frames == len(anim) and im.size == (96, 120)
        assert im.info["loop"] == 0
        delays, frames = [], []
        for f in ImageSequence.Iterator(im):
            delays.append(f.info["duration"])
            frames.append(np.asarray(f.convert("RGB")).astype(int))
    assert delays == [100] * len(anim)
    exported = anim.frame(0, 96, background=WHITE)[..., :3].astype(int)
    packed = exported @ [65536, 256, 1]
    flat = np.isin(packed, [int(c[1:], 16) for c in anim.colours(WHITE)])
    assert flat.mean() > 0.85  # the head's contour is under a pixel wide at 96 px: all edge
    assert np.array_equal(frames[0][flat], exported[flat])  # flat colours exactly
    assert np.abs(frames[0] - exported).max() <= 24  # edges: nearest blend of the palette
    ref = rasterize_makeup(anim.drawing(0), 96, background=WHITE)[..., :3].astype(int)
    assert np.abs(frames[0] - ref).mean() < 2.0
    assert np.abs(frames[-1] - frames[0]).mean() > 1.0  # angry is not neutral


def test_gif_delays_keep_the_clip_length(rig, tmp_path):
    a = Animation.from_keyframes(rig, [(0.0, "neutral"), (0.2, "happy")], fps=30)
    with Image.open(a.write(tmp_path / "b.gif", size=32)) as im:
        delays = [f.info["duration"] for f in ImageSequence.Iterator(im)]
    assert delays == [30, 40, 30, 30, 40, 30, 30]
    assert sum(delays) == 10 * round(100 * len(a) / 30)


def test_gif_merges_identical_frames_keeping_the_timing(tmp_path):
    path = tmp_path / "k.gif"
    assert main(["animate", "--keyframes", str(KEYS), "-o", str(path), "--size", "48"]) == 0
    with Image.open(path) as im:
        delays = [f.info["duration"] for f in ImageSequence.Iterator(im)]
    # 9 frames at 8 fps; the last keyframe (frame 6) holds for frames 7 and 8.
    assert len(delays) == 7
    assert sum(delays) == 10 * round(100 * 9 / 8)


def test_gif_refuses_frame_rates_browsers_slow_down(rig, tmp_path):
    a = Animation.from_keyframes(rig, [(0.0, "neutral"), (0.1, "happy")], fps=60)
    with pytest.raises(InputError, match="fps <= 50"):
        a.write(tmp_path / "fast.gif", size=32)
    assert not list(tmp_path.iterdir())


# -- MP4 --------------------------------------------------------------------------------------

def _read_mp4(path):
    """Decode with imageio-ffmpeg's ffmpeg (its read_frames leaks pipes: warnings are errors)."""
    run = subprocess.run([imageio_ffmpeg.get_ffmpeg_exe(), "-hide_banner", "-i", str(path),
                          "-f", "rawvideo", "-pix_fmt", "rgb24", "pipe:1"],
                         capture_output=True, check=True)
    log = run.stderr.decode()
    stream = re.search(r"Video: (\w+) .*?, (yuv\w+(?:\([^)]*\))?), (\d+)x(\d+)", log)
    codec, pix_fmt, w, h = stream.group(1), stream.group(2), int(stream.group(3)), \
        int(stream.group(4))
    fps = float(re.search(r"([\d.]+) fps", log).group(1))
    frames = np.frombuffer(run.stdout, np.uint8).reshape(-1, h, w, 3).astype(int)
    return {"codec": codec, "pix_fmt": pix_fmt, "size": (w, h), "fps": fps}, list(frames)


def test_mp4_round_trip(anim, tmp_path):
    path = anim.write(tmp_path / "a.mp4", size=96)
    assert not [p for p in tmp_path.iterdir() if p.name != "a.mp4"]
    meta, frames = _read_mp4(path)
    assert meta["codec"] == "h264"
    assert meta["pix_fmt"].startswith("yuv420p") and "bt709" in meta["pix_fmt"]
    assert meta["size"] == (96, 120) and meta["fps"] == 10
    assert len(frames) == len(anim)
    ref = anim.frame(0, 96, background=WHITE)[..., :3].astype(int)
    psnr = 10 * np.log10(255.0**2 / np.mean((frames[0] - ref) ** 2))
    assert psnr > 30, psnr
    # the red of the face, within H.264 at 96 px (5 measured on the FaceKit head, 4 before)
    assert np.abs(frames[0][60, 48] - ref[60, 48]).max() <= 6
    data = path.read_bytes()
    assert data[4:8] == b"ftyp" and data.find(b"moov") < data.find(b"mdat")  # faststart


def test_mp4_odd_size_is_padded_with_background(anim, tmp_path):
    path = anim.write(tmp_path / "odd.mp4", size=75, background="#00ff00")
    meta, frames = _read_mp4(path)
    assert meta["size"] == (76, 94)  # 75 x 94 padded to even
    assert np.abs(frames[0][:, -1] - [0, 255, 0]).max() <= 12


# -- SVG --------------------------------------------------------------------------------------

def _structure(d):
    return re.sub(r"[-\d.]+", "n", d), len(re.findall(r"-?\d+(?:\.\d+)?", d))


def test_smil_svg(rig, tmp_path):
    # a smile on one side: the mouth and the field move, the brows and eyes stay still
    anim = Animation.from_keyframes(rig, [(0.0, "neutral"), (1.0, "AU12R=1")], fps=10)
    path = anim.write(tmp_path / "a.svg", size=200)
    root = ET.parse(path).getroot()
    assert root.tag == f"{SVG_NS}svg" and root.get("width") == "200"
    paths = list(root.iter(f"{SVG_NS}path"))
    # Independent count of the moving shapes: vertices that change between frames.
    shapes = []
    for k in range(len(anim)):
        # the face beneath (skin), the layers, the face on top (hair, contour)
        shapes.append([list(shape.polylines) for shape in anim.drawing(k).shapes])
    assert len(paths) == len(shapes[0])
    moving = [any(not np.array_equal(np.round(np.concatenate(shapes[k][i]), 1),
                                     np.round(np.concatenate(shapes[0][i]), 1))
                  for k in range(len(anim))) for i in range(len(shapes[0]))]
    assert 0 < sum(moving) < len(paths)
    for i, p in enumerate(paths):
        animates = p.findall(f"{SVG_NS}animate")
        n_vertices = sum(len(s) for s in shapes[0][i])
        assert len(animates) == (1 if moving[i] else 0)
        # Per sub-path: M at its first vertex, an L to each vertex after it and back to it.
        assert _structure(p.get("d"))[1] == 2 * (n_vertices + len(shapes[0][i]))
        if not animates:
            continue
        a = animates[0]
        assert a.get("attributeName") == "d" and a.get("repeatCount") == "indefinite"
        assert a.get("dur") == "1s"  # (11 - 1) frames at 10 fps
        values = a.get("values").split(";")
        key_times = [float(v) for v in a.get("keyTimes").split(";")]
        assert len(values) == len(key_times) == len(anim)
        assert key_times[0] == 0 and key_times[-1] == 1 and np.all(np.diff(key_times) > 0)
        assert values[0] == p.get("d")
        assert len({_structure(v) for v in values}) == 1  # same commands and vertex count
    thin = anim.svg(stride=4)
    values = re.search(r'values="([^"]*)"', thin).group(1).split(";")
    assert len(values) == 4  # frames 0, 4, 8 and the last, 10


@pytest.mark.skipif(not Path("/usr/bin/chromium").exists(), reason="needs Debian's chromium")
def test_smil_svg_animates_in_chromium(anim, tmp_path):
    playwright = pytest.importorskip("playwright.sync_api")
    path = anim.write(tmp_path / "a.svg", size=160, background=WHITE)
    shots = {}
    with playwright.sync_playwright() as p:
        browser = p.chromium.launch(executable_path="/usr/bin/chromium", args=["--no-sandbox"])
        try:
            page = browser.new_page(viewport={"width": 160, "height": 200})
            page.goto(path.as_uri())
            for t in (0.0, 0.4, 0.0):
                page.evaluate("t => { const s = document.documentElement; "
                              "s.pauseAnimations(); s.setCurrentTime(t); }", t)
                page.wait_for_timeout(50)
                shots.setdefault(t, []).append(
                    cv2.imdecode(np.frombuffer(page.screenshot(), np.uint8), cv2.IMREAD_COLOR))
        finally:
            browser.close()
    (start, again), (smile,) = shots[0.0], shots[0.4]
    assert np.array_equal(start, again)
    assert np.abs(start.astype(int) - smile).mean() > 0.3
    # What Chromium draws at 0.4 s is the happy frame 4 of the rasteriser, near enough.
    ref = cv2.cvtColor(anim.frame(4, 160, background=WHITE), cv2.COLOR_RGBA2BGR)
    assert np.abs(smile.astype(int) - ref).mean() < 3.0


# -- PNG sequence and file safety -------------------------------------------------------------

def test_png_sequence(anim, tmp_path):
    folder = anim.write(tmp_path / "frames", size=64)
    names = sorted(p.name for p in folder.iterdir())
    assert names == [f"frame_{k:05d}.png" for k in range(len(anim))]
    img = cv2.imread(str(folder / "frame_00003.png"), cv2.IMREAD_UNCHANGED)
    assert np.array_equal(cv2.cvtColor(img, cv2.COLOR_BGRA2RGBA), anim.frame(3, 64))
    assert [p.name for p in tmp_path.iterdir()] == ["frames"]
    assert anim.write(str(tmp_path / "slash") + "/", size=16).is_dir()


@pytest.mark.parametrize("name", ["x.gif", "x.mp4", "x.svg", "x_frames"])
def test_existing_output_is_never_replaced_without_overwrite(rig, tmp_path, name):
    a = Animation.from_keyframes(rig, [(0.0, "neutral"), (0.1, "happy")], fps=10)
    target = tmp_path / name
    if target.suffix:
        target.write_bytes(b"keep")
    else:
        target.mkdir()
        (target / "frame_00000.png").write_bytes(b"keep")
    with pytest.raises(InputError, match=re.escape(str(target)) + ": exists"):
        a.write(target, size=32, overwrite=False)
    kept = target if target.suffix else target / "frame_00000.png"
    assert kept.read_bytes() == b"keep"
    a.write(target, size=32)  # the Python default replaces it, as savefig does
    assert kept.exists() and kept.read_bytes() != b"keep"
    a.write(target, size=32, overwrite=True)
    if target.suffix:
        assert target.read_bytes() != b"keep" and target.stat().st_size > 100
    else:
        assert sorted(p.name for p in target.iterdir()) == ["frame_00000.png",
                                                            "frame_00001.png"]
    assert sorted(p.name for p in tmp_path.iterdir()) == [name]


def test_png_folder_with_other_files_is_not_replaced(anim, tmp_path):
    folder = tmp_path / "mine"
    folder.mkdir()
    (folder / "notes.txt").write_text("mine")
    with pytest.raises(InputError, match="not replacing a folder.*notes.txt"):
        anim.write(folder, size=16, overwrite=True)
    assert (folder / "notes.txt").read_text() == "mine"


def test_output_names_refused(anim, tmp_path):
    with pytest.raises(InputError, match="folder"):
        anim.write(tmp_path / "one.png")
    with pytest.raises(InputError, match=r"\.avi"):
        anim.write(tmp_path / "one.avi")
    with pytest.raises(InputError, match="SVG output only"):
        anim.write(tmp_path / "one.gif", stride=2)
    with pytest.raises(InputError, match="crf: expected an integer 0..51"):
        anim.write(tmp_path / "one.mp4", crf=70)
    with pytest.raises(InputError, match="background: expected a CSS colour name"):
        anim.write(tmp_path / "one.gif", background="no such colour")
    with pytest.raises(InputError, match="background: expected an opaque colour"):
        anim.write(tmp_path / "one.gif", background="#ff000080")
    with pytest.raises(InputError, match="size: expected a positive integer"):
        anim.write(tmp_path / "frames", size=0)
    with pytest.raises(InputError, match="ss: expected None .exact area. or an integer 1..32"):
        anim.write(tmp_path / "one.mp4", ss=0)
    assert not list(tmp_path.iterdir())


def _dead_pid():
    proc = subprocess.Popen([sys.executable, "-c", "pass"])
    proc.wait()
    return proc.pid


def test_temporaries_of_dead_exports_are_removed(anim, tmp_path):
    dead, alive = _dead_pid(), os.getppid()
    stale_file = tmp_path / f".x.mp4.{dead}-abcd1234.lianpu-tmp"
    stale_dir = tmp_path / f".x.mp4.{dead}-0f99e0.lianpu-tmp"
    running = tmp_path / f".x.mp4.{alive}-abcd1234.lianpu-tmp"
    other = tmp_path / f".x.mp4.5-x.{dead}-abcd1234.lianpu-tmp"  # another name's temporary
    stale_file.write_bytes(b"half")
    stale_dir.mkdir()
    (stale_dir / "frame_00000.png").write_bytes(b"half")
    running.write_bytes(b"in progress")
    other.write_bytes(b"not ours")
    anim.write(tmp_path / "x.mp4", size=16)
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(
        [running.name, other.name, "x.mp4"])


def test_a_folder_moved_aside_by_a_killed_swap_comes_back(anim, tmp_path):
    # Killed between "old folder aside" and "new folder in place": the next export to the
    # name finds no folder there and the old one aside, and puts it back before anything.
    aside = tmp_path / f".frames.{_dead_pid()}-00c0ffee.lianpu-old"
    aside.mkdir()
    (aside / "frame_00000.png").write_bytes(b"the previous export")
    with pytest.raises(InputError, match="exists"):
        anim.write(tmp_path / "frames", size=16, overwrite=False)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["frames"]
    assert (tmp_path / "frames" / "frame_00000.png").read_bytes() == b"the previous export"


_KILLED = textwrap.dedent("""
    import sys
    from lianpu import PatternBank
    from lianpu.animate import Animation
    from lianpu.rig.express import MakeupRig
    rig = MakeupRig(PatternBank().makeup("guan_yu"))
    a = Animation.from_keyframes(rig, [(0, "neutral"), (10, "angry"), (20, "happy")], fps=25)
    a.write(sys.argv[1], size=128)
""")


@pytest.mark.parametrize("name", ["long.mp4", "long_frames"])
def test_killed_export_leaves_no_file_under_the_final_name(tmp_path, name):
    target = tmp_path / name
    proc = subprocess.Popen([sys.executable, "-c", _KILLED, str(target)])
    try:
        deadline = time.monotonic() + 60
        while not list(tmp_path.glob(f".{name}.{proc.pid}-*.lianpu-tmp")):
            assert proc.poll() is None, "the export ended before it was killed"
            assert time.monotonic() < deadline, "no temporary appeared"
            time.sleep(0.05)
        time.sleep(0.5)  # well into the 501 frames
        assert proc.poll() is None, "the export ended before it was killed"
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait()
    assert not target.exists()
    # What is left is hidden and named for the dead process, nothing else.
    left = [p.name for p in tmp_path.iterdir()]
    assert left and all(re.fullmatch(rf"\.{name}\.{proc.pid}-\w+\.lianpu-tmp", n) for n in left)
    # A later export to the same name succeeds and clears them.
    short = Animation.from_keyframes(MakeupRig(PatternBank().makeup("guan_yu")),
                                     [(0.0, "neutral"), (0.1, "happy")], fps=10)
    short.write(target, size=32)
    assert [p.name for p in tmp_path.iterdir()] == [name]


# -- keyframe files ---------------------------------------------------------------------------

def test_example_keyframe_file(rig):
    spec = read_keyframes(EXAMPLE)
    assert spec.makeup == "guan_yu" and spec.fps == 25 and spec.easing == "smoothstep"
    assert [k.time for k in spec.keyframes] == [0.0, 1.0, 1.6, 2.4, 3.0, 4.0]
    a = spec.animation(rig)
    assert len(a) == 101
    assert np.array_equal(a.alpha[25], _vec(rig, "happy", 0.9))
    assert np.array_equal(a.alpha[60], _vec(rig, "angry"))
    assert np.array_equal(a.alpha[100], np.zeros(len(rig.names)))


def test_small_keyframe_file(rig):
    spec = read_keyframes(KEYS)
    assert (spec.fps, spec.easing, spec.duration) == (8, "ease-in-out", 1.0)
    assert [k.easing for k in spec.keyframes] == [None, "linear", None]
    a = spec.animation(rig)
    assert len(a) == 9
    assert np.array_equal(a.alpha[4], _vec(rig, "surprise", 0.8))
    assert np.array_equal(a.alpha[8], _vec(rig, "AU12=0.6, AU6=0.4"))
    assert len(spec.animation(rig, fps=16)) == 17


_HAPPY = '[[keyframe]]\ntime = 0.0\nexpression = "happy"\n'


@pytest.mark.parametrize("text,field,expected", [
    ("fps = 25\n", "keyframe", "missing field"),
    ('[[keyframe]]\nexpression = "happy"\n', "keyframe[0].time", "missing field"),
    ("[[keyframe]]\ntime = 0.0\n", "keyframe[0].expression", "missing field"),
    (_HAPPY + '[[keyframe]]\ntime = 2.0\nexpression = "sad"\n'
     '[[keyframe]]\ntime = 1.0\nexpression = "happy"\n', "keyframe[2].time",
     "1 s is not after keyframe[1].time 2 s"),
    (_HAPPY + '[[keyframe]]\ntime = 0.0\nexpression = "sad"\n', "keyframe[1].time",
     "strictly increasing"),
    ('[[keyframe]]\ntime = 0.0\nexpression = "joyful"\n', "keyframe[0].expression",
     "'joyful'"),
    ('[[keyframe]]\ntime = 0.0\nexpression = "AU12R=60"\n', "keyframe[0].expression",
     "expected a number in [0, 1]"),
    ("fps = -25\n" + _HAPPY, "fps", "expected a number > 0, got -25"),
    ('fps = "fast"\n' + _HAPPY, "fps", "expected a number, got 'fast'"),
    ("speed = 2\n" + _HAPPY, "speed", "unknown field"),
    (_HAPPY + "weight = 2\n", "keyframe[0].weight", "unknown field"),
    ('easing = "bouncy"\n' + _HAPPY, "easing", "expected one of linear"),
    (_HAPPY + 'easing = "bouncy"\n', "keyframe[0].easing", "expected one of linear"),
    (_HAPPY + "intensity = 1.5\n", "keyframe[0].intensity", "expected a number in [0, 1]"),
    ('[[keyframe]]\ntime = "1s"\nexpression = "happy"\n', "keyframe[0].time",
     "expected a number, got '1s'"),
    ('[[keyframe]]\ntime = -1.0\nexpression = "happy"\n', "keyframe[0].time",
     "expected a number >= 0"),
    ("duration = 0.5\n" + _HAPPY.replace("0.0", "1.0"), "duration",
     "at least the last keyframe's time 1 s"),
    ("keyframe = 3\n", "keyframe", "expected one or more [[keyframe]] tables"),
    ("makeup = 3\n" + _HAPPY, "makeup", "expected a non-empty string"),
    ("fps = 25\n[[keyframe\n", None, "not valid TOML"),
])
def test_bad_keyframe_files(au_bank, tmp_path, text, field, expected):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(InputError) as info:
        read_keyframes(path, au_bank)
    message = str(info.value)
    assert message.startswith(f"{path}: ")
    if field is not None:
        assert message.startswith(f"{path}: {field}: ")
    assert expected in message


# -- command line -----------------------------------------------------------------------------

def test_cli_keyframes(tmp_path, capsys):
    out = tmp_path / "k.mp4"
    assert main(["animate", "--keyframes", str(KEYS), "-o", str(out), "--size", "48",
                 "--fps", "4"]) == 0
    assert "wrote" in capsys.readouterr().out
    meta, frames = _read_mp4(out)
    assert len(frames) == 5 and meta["fps"] == 4 and meta["size"] == (48, 60)
    assert main(["animate", "--keyframes", str(KEYS), "-o", str(out), "--size", "48"]) == 2
    assert f"{out}: exists" in capsys.readouterr().err
    assert main(["animate", "--keyframes", str(KEYS), "-o", str(out), "--size", "48",
                 "--force", "--makeup", "zhang_fei", "--easing", "linear"]) == 0
    assert len(_read_mp4(out)[1]) == 9


def test_cli_openface(tmp_path, capsys):
    out = tmp_path / "of.gif"
    assert main(["animate", "--openface", str(OF1), "--makeup", "guan_yu", "-o", str(out),
                 "--size", "32"]) == 0
    assert "10 frames at 1000 fps resampled to 30 fps" in capsys.readouterr().out
    out2 = tmp_path / "of_frames"
    assert main(["animate", "--openface", str(OF1), "--makeup", "guan_yu", "-o", str(out2),
                 "--size", "32", "--video-fps", "10", "--mirror", "--smooth", "centred",
                 "--window", "3"]) == 0
    assert len(list(out2.iterdir())) == 10


def test_cli_pyfeat(tmp_path, capsys):
    out = tmp_path / "pf.svg"
    assert main(["animate", "--pyfeat", str(PF2), "--makeup", "guan_yu", "-o", str(out)]) == 2
    assert "--video-fps" in capsys.readouterr().err
    assert main(["animate", "--pyfeat", str(PF2), "--makeup", "guan_yu", "-o", str(out),
                 "--video-fps", "30", "--blendshapes"]) == 0
    values = re.search(r'values="([^"]*)"', out.read_text()).group(1).split(";")
    assert len(values) == 3


@pytest.mark.parametrize("args,expected", [
    (["--keyframes", str(KEYS), "--mirror"], "--mirror: applies to --openface"),
    (["--openface", str(OF1)], "--makeup: required with --openface"),
    (["--openface", str(OF1), "--makeup", "guan_yu", "--easing", "linear"],
     "--easing: applies to --keyframes"),
    (["--openface", str(OF1), "--makeup", "guan_yu", "--blendshapes"],
     "--blendshapes: applies to --pyfeat"),
    (["--openface", str(OF1), "--makeup", "guan_yu", "--window", "3"],
     "--window: applies with --smooth"),
    (["--openface", str(OF1), "--makeup", "nobody"], "nobody"),
])
def test_cli_errors(tmp_path, capsys, args, expected):
    assert main(["animate", *args, "-o", str(tmp_path / "x.gif"), "--size", "16"]) == 2
    assert expected in capsys.readouterr().err
    assert not list(tmp_path.iterdir())


def test_cli_bad_keyframe_file(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text('fps = 0\n[[keyframe]]\ntime = 0.0\nexpression = "happy"\n')
    assert main(["animate", "--keyframes", str(bad), "-o", str(tmp_path / "x.gif")]) == 2
    assert f"{bad}: fps: expected a number > 0" in capsys.readouterr().err
