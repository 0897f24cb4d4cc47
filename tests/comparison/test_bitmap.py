"""Bitmap baselines: the identity warp is exact, small warps stay close, bad input is named."""

import cv2
import numpy as np
import pytest

import lianpu
from lianpu.au.expression import Expression, presets
from lianpu.comparison.bitmap import LANDMARK_METHODS, METHODS, RESAMPLE_METHODS, Scene, warp
from lianpu.comparison.metrics import psnr
from lianpu.render.raster import rasterize_makeup

SIZE = 96


@pytest.fixture(scope="module")
def au_bank():
    return lianpu.AUBank()


@pytest.fixture(scope="module")
def scene(au_bank):
    return Scene(lianpu.PatternBank().makeup("guan_yu"), SIZE, au_bank=au_bank)


def test_scene_shape(scene):
    assert scene.image.shape == (120, SIZE, 3) and scene.image.dtype == np.uint8
    assert len(scene.pieces) >= 2
    assert all(c.shape == scene.shape for _, c in scene.pieces)


def test_identity_map_is_the_pixel_grid(scene):
    mx, my = scene.backward_map(Expression())
    rows, cols = scene.shape
    assert np.array_equal(mx, np.tile(np.arange(cols, dtype=np.float32), (rows, 1)))
    assert np.array_equal(my, np.tile(np.arange(rows, dtype=np.float32)[:, None], (1, cols)))


@pytest.mark.parametrize("method", METHODS)
def test_identity_expression_reproduces_the_raster(scene, method):
    out = warp(scene, Expression(), method)
    if method == "field_remap":
        # The spline field is the identity to rounding; bilinear remap of it is near exact.
        assert psnr(scene.image, out) > 45
    else:
        assert np.array_equal(out, scene.image)


def test_neutral_raster_is_the_neutral_truth(scene):
    truth = rasterize_makeup(scene.rig.drawing(Expression()), SIZE, background="#ffffff")
    assert np.array_equal(truth[..., :3], scene.image)


def test_bilinear_remap_of_identity_map_is_exact_enough(scene):
    mx, my = scene.backward_map(Expression())
    out = cv2.remap(scene.image, mx + np.float32(1e-3), my, cv2.INTER_LINEAR)
    assert np.abs(out.astype(int) - scene.image).max() <= 1


def test_backward_map_inverts_each_lattice(scene, au_bank):
    """Where a deformed pattern shows, the map sends the pixel to its lattice's pre-image."""
    e = presets(au_bank)["angry"].at(0.5)
    mx, my = scene.backward_map(e)
    s = SIZE / 1000
    src = np.stack([(mx + 0.5) / s, (my + 0.5) / s], -1).reshape(-1, 2).astype(np.float64)
    moved = scene.move_points(src, e)
    rows, cols = scene.shape
    grid = np.stack(np.meshgrid(np.arange(cols), np.arange(rows)), -1).reshape(-1, 2)
    target = (grid + 0.5) / s
    err = np.linalg.norm(moved - target, axis=1) * s  # px
    # Most pixels (all where source and target lie on the same pattern) map back exactly.
    assert np.median(err) < 0.01
    assert np.mean(err < 0.05) > 0.9


def test_small_deformation_is_close_to_truth(scene, au_bank):
    e = presets(au_bank)["happy"].at(0.1)
    truth = rasterize_makeup(scene.rig.drawing(e), SIZE, background="#ffffff")[..., :3]
    for method in RESAMPLE_METHODS:
        assert psnr(truth, warp(scene, e, method)) > 22, method


def test_landmarks_move_with_the_expression(scene, au_bank):
    pts = scene.landmarks()
    assert len(pts) > 30
    assert np.array_equal(scene.move_points(pts, Expression()), pts)
    moved = scene.move_points(pts, presets(au_bank)["surprise"])
    assert np.abs(moved - pts).max() > 1.0
    # No two points coincide (a thin-plate spline through them would be singular).
    d = np.linalg.norm(pts[:, None] - pts[None], axis=2) + np.eye(len(pts)) * 1e9
    assert d.min() > 2.0


@pytest.mark.parametrize("method", LANDMARK_METHODS)
def test_landmark_warps_aim_at_the_expression(scene, au_bank, method):
    e = presets(au_bank)["angry"]
    truth = rasterize_makeup(scene.rig.drawing(e), SIZE, background="#ffffff")[..., :3]
    out = warp(scene, e, method)
    assert out.shape == scene.image.shape
    assert psnr(truth, out) > 14


def test_bad_method_is_named(scene):
    with pytest.raises(lianpu.InputError, match="method: expected one of"):
        warp(scene, Expression(), "bilateral")


def test_bad_size_is_named():
    with pytest.raises(lianpu.InputError, match="size"):
        Scene(lianpu.PatternBank().makeup("guan_yu"), 0)


def test_backward_map_is_kept_for_the_same_displacements(scene, au_bank):
    angry, happy = presets(au_bank)["angry"], presets(au_bank)["happy"]
    mx, my = scene.backward_map(angry)
    fresh = Scene(lianpu.PatternBank().makeup("guan_yu"), SIZE, au_bank=au_bank)
    fx, fy = fresh._build_backward_map(fresh._displacements(angry))
    assert np.array_equal(mx, fx) and np.array_equal(my, fy)
    mx[:] = -1.0  # the caller's arrays are its own
    again = scene.backward_map(presets(au_bank)["angry"])
    assert np.array_equal(again[0], fx) and np.array_equal(again[1], fy)
    other = scene.backward_map(happy)
    assert not np.array_equal(other[0], fx)
    assert np.array_equal(scene.backward_map(angry)[1], fy)
