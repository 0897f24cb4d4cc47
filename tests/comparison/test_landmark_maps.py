"""Thin-plate spline and piecewise-affine maps: exact properties and scikit-image's warps."""

import cv2
import numpy as np
import pytest

import lianpu
from lianpu.au.expression import presets
from lianpu.comparison.bitmap import Scene, _landmark_pixels, warp
from lianpu.comparison.landmark_maps import ThinPlateSpline, piecewise_affine_map
from lianpu.comparison.mls import pixel_centres
from lianpu.errors import InputError

SIZE = 96


def tps_direct(p, q, v):
    """The spline by its definition, point by point: U(r) = r^2 log r^2 (float64 solve)."""
    k = len(p)
    U = lambda r2: 0.0 if r2 == 0 else r2 * np.log(r2)  # noqa: E731
    L = np.zeros((k + 3, k + 3))
    for i in range(k):
        for j in range(k):
            L[i, j] = U(np.sum((p[i] - p[j]) ** 2))
    L[:k, k], L[:k, k + 1:] = 1.0, p
    L[k:, :k] = L[:k, k:].T
    c = np.linalg.solve(L, np.vstack([q, np.zeros((3, 2))]))
    out = []
    for x in v:
        u = np.array([U(np.sum((x - pi) ** 2)) for pi in p])
        out.append(u @ c[:k] + c[k] + x @ c[k + 1:])
    return np.array(out)


@pytest.fixture(scope="module")
def scene():
    return Scene(lianpu.PatternBank().makeup("guan_yu"), SIZE)


def test_spline_interpolates_and_matches_its_definition():
    rng = np.random.default_rng(5)
    p = rng.uniform(0, 100, (12, 2))
    q = p + rng.normal(0, 4, p.shape)
    tps = ThinPlateSpline(p, q)
    assert np.abs(tps(p) - q).max() < 1e-9
    v = rng.uniform(-10, 110, (50, 2))
    assert np.abs(tps(v) - tps_direct(p, q, v)).max() < 1e-9
    # Affine data give the affine map itself (the bending part vanishes).
    A = np.array([[1.1, 0.2], [-0.3, 0.9]])
    assert np.abs(ThinPlateSpline(p, p @ A + (3, -2))(v) - (v @ A + (3, -2))).max() < 1e-9


def test_spline_agrees_with_scikit_image_where_its_float32_system_is_harmless():
    from skimage.transform import ThinPlateSplineTransform

    rng = np.random.default_rng(6)
    p = rng.uniform(0, 5, (10, 2))  # kernel values ~ 10: float32 rounding near 1e-6
    q = p + rng.normal(0, 0.3, p.shape)
    v = rng.uniform(0, 5, (200, 2))
    ours = ThinPlateSpline(p, q)(v)
    theirs = ThinPlateSplineTransform.from_estimate(p, q)(v)
    assert np.abs(ours - theirs).max() < 1e-4


def test_spline_bad_input_is_named():
    with pytest.raises(InputError, match="target: expected one point per source"):
        ThinPlateSpline(np.zeros((4, 2)), np.zeros((3, 2)))
    with pytest.raises(InputError, match="on one line"):
        ThinPlateSpline([(0, 0), (1, 1), (2, 2)], [(0, 0), (1, 1), (2, 2)])
    with pytest.raises(InputError, match="at least 3"):
        ThinPlateSpline([(0, 0), (1, 1)], [(0, 0), (1, 1)])


def test_piecewise_affine_equals_scikit_image(scene):
    from skimage.transform import PiecewiseAffineTransform

    src, dst = _landmark_pixels(scene, presets(scene.au_bank)["angry"])
    mx, my = piecewise_affine_map(scene.shape, dst, src)
    theirs = PiecewiseAffineTransform.from_estimate(dst, src)(pixel_centres(scene.shape))
    assert np.abs(mx.ravel() - theirs[:, 0]).max() < 1e-9
    assert np.abs(my.ravel() - theirs[:, 1]).max() < 1e-9
    # Each triangle's map is affine: it reproduces an affine motion of the landmarks.
    A = np.array([[0.9, 0.1], [0.05, 1.05]])
    ax, ay = piecewise_affine_map(scene.shape, src @ A.T + (2, 1), src)
    v = pixel_centres(scene.shape)
    inside = ax.ravel() != -1
    expect = np.linalg.solve(A, (v - (2, 1)).T).T
    assert np.abs(np.column_stack([ax.ravel(), ay.ravel()])[inside] - expect[inside]).max() \
        < 1e-9


def close_images(a, b):
    """Max |a - b| over pixels and channels, and the share of pixels off by more than 1."""
    d = np.abs(a.astype(int) - b.astype(int)).max(axis=2)
    return int(d.max()), float(np.mean(d > 1))


@pytest.mark.parametrize("expression", ["angry", "surprise"])
def test_warps_equal_scikit_image_sampling(scene, expression):
    """The tps and piecewise_affine warps against skimage.transform.warp of the same maps.

    scikit-image samples in float64 (order=1, mode="edge"); cv2.remap quantises the map
    to 1/32 px and the weights to 15 bits: the images agree within 1 grey level on all
    but 0.1 % of the pixels, and within 3 everywhere. The piecewise-affine map is
    scikit-image's own transform; the spline is ours (scikit-image's float32 system
    misses its own landmarks by up to half a pixel at this image's coordinates).
    """
    from skimage.transform import PiecewiseAffineTransform
    from skimage.transform import warp as sk_warp

    e = presets(scene.au_bank)[expression]
    src, dst = _landmark_pixels(scene, e)
    for method, tform in (("tps", ThinPlateSpline(dst, src)),
                          ("piecewise_affine", PiecewiseAffineTransform.from_estimate(dst, src))):
        ref = sk_warp(scene.image, tform, order=1, mode="edge", preserve_range=True)
        ref = np.clip(np.rint(ref), 0, 255).astype(np.uint8)
        worst, share = close_images(warp(scene, e, method), ref)
        assert worst <= 3 and share <= 1e-3, (method, worst, share)


def test_edge_mode_repeats_the_border(scene):
    """Sampling outside the image repeats the edge pixels, as mode="edge" does."""
    rows, cols = scene.shape
    mx, my = np.meshgrid(np.arange(cols, dtype=np.float32) - 5.3,
                         np.arange(rows, dtype=np.float32) + 7.6)
    out = cv2.remap(scene.image, mx, my, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
    from skimage.transform import warp as sk_warp

    ref = np.stack([sk_warp(scene.image[..., k], np.stack([my, mx]), order=1, mode="edge",
                            preserve_range=True) for k in range(3)], axis=2)
    assert close_images(out, np.clip(np.rint(ref), 0, 255).astype(np.uint8))[0] <= 3
