"""Metrics on synthetic images with known answers."""

import math

import numpy as np
import pytest
from scipy.ndimage import gaussian_filter

from lianpu.comparison.metrics import (
    Reference,
    contour_deviation,
    edge_width,
    flip,
    flip_map,
    measure,
    memberships,
    off_palette,
    palette_rgb,
    psnr,
    ssim,
)
from lianpu.errors import InputError

RED, WHITE, BLACK = "#c00000", "#ffffff", "#000000"


def disc(n=96, r=25.0, cx=48.3, cy=47.6, ss=8):
    """Area-sampled disc coverage."""
    k = (np.arange(n * ss) + 0.5) / ss
    x, y = np.meshgrid(k, k)
    inside = (x - cx) ** 2 + (y - cy) ** 2 < r * r
    return inside.reshape(n, ss, n, ss).mean(axis=(1, 3))


def paint(cov, fg=(192, 0, 0), bg=(255, 255, 255)):
    img = cov[..., None] * np.array(fg) + (1 - cov[..., None]) * np.array(bg)
    return np.rint(img).astype(np.uint8)


def test_psnr_ssim_identical():
    img = paint(disc())
    assert psnr(img, img) == math.inf
    assert ssim(img, img) == 1.0


def test_psnr_known_value():
    a = np.zeros((10, 10), np.uint8)
    b = a.copy()
    b[0, 0] = 255  # MSE = 255^2 / 100 -> PSNR = 20 dB
    assert psnr(a, b) == pytest.approx(20.0)


def test_shape_mismatch_is_named():
    with pytest.raises(InputError, match="image: expected the shape of truth"):
        psnr(np.zeros((4, 4)), np.zeros((4, 5)))
    with pytest.raises(InputError, match="7 x 7"):
        ssim(np.zeros((5, 5), np.uint8), np.zeros((5, 5), np.uint8))


def test_edge_width_linear_ramp_and_gaussian():
    ramp = np.tile(np.clip((np.arange(60) - 20.5) / 10, 0, 1), (400, 1))
    assert edge_width(ramp) == pytest.approx(8.0, abs=0.05)
    step = np.zeros((400, 80))
    step[:, 40:] = 1
    # The 10-90 width of a Gaussian edge is 2.563 sigma (whole pixels on an axis edge).
    assert edge_width(gaussian_filter(step, 3.0)) == pytest.approx(2.563 * 3, abs=1.0)
    assert math.isnan(edge_width(np.zeros((10, 10))))


def test_edge_width_sharp_disc_under_one_pixel():
    assert edge_width(disc()) < 1.0
    assert edge_width(gaussian_filter(disc(), 2.0)) > 4.0


def test_contour_deviation_one_pixel_shift():
    a = disc()
    b = np.zeros_like(a)
    b[:, 1:] = a[:, :-1]
    mean, haus = contour_deviation(a, b)
    assert haus == pytest.approx(1.0, abs=0.05)
    assert 0.5 < mean < 1.0  # a shifted circle: |cos| on average (2/pi)
    assert contour_deviation(a, a) == (0.0, 0.0)
    assert contour_deviation(np.zeros((8, 8)), np.zeros((8, 8))) == (0.0, 0.0)
    m, h = contour_deviation(a, np.zeros_like(a))
    assert math.isnan(m) and h == math.inf


def test_memberships_of_blends():
    pal = palette_rgb([WHITE, RED])
    img = paint(np.array([[0.0, 0.25, 0.5, 1.0]]))
    m = memberships(img, pal)
    assert m.shape == (2, 1, 4)
    assert m[1, 0] == pytest.approx([0.0, 0.25, 0.5, 1.0], abs=0.01)


def test_palette_merges_near_colours():
    assert len(palette_rgb(["#000000", "#0a0a0a", "#ffffff"])) == 2
    with pytest.raises(InputError, match="colours"):
        palette_rgb(["#000000"])


def test_off_palette():
    pal = palette_rgb([WHITE, RED, BLACK])
    clean = paint(disc())
    assert off_palette(clean, pal, clean) == 0.0
    odd = clean.copy()
    odd[:10, :10] = (0, 200, 0)  # green: no palette colour, no blend
    assert off_palette(odd, pal, clean) == pytest.approx(100 / clean[..., 0].size)
    # Red-black blends are fine when red and black touch, not when only white surrounds them.
    dark_red = np.full((20, 20, 3), (96, 0, 0), np.uint8)
    assert off_palette(dark_red, pal) == 0.0
    halves = np.full((20, 20, 3), 255, np.uint8)
    halves[:, 10:] = (192, 0, 0)  # only white and red touch
    assert off_palette(dark_red, pal, halves) == 1.0


def test_measure_identical_and_blurred():
    pal = palette_rgb([WHITE, RED])
    truth = paint(disc())
    ref = Reference(truth, pal)
    same, regions = measure(truth, truth, pal, ref)
    assert same["psnr"] == math.inf and same["ssim"] == 1.0
    assert same["contour_mean"] == 0.0 and same["contour_hausdorff"] == 0.0
    assert same["edge_width"] == same["edge_width_truth"]
    assert {r["colour"] for r in regions} == {0, 1}
    blurred = paint(gaussian_filter(disc(), 2.0))
    got, _ = measure(truth, blurred, pal)
    assert got["edge_width"] > 3 * got["edge_width_truth"]
    assert got["psnr"] < 40 and got["ssim"] < 1.0
    assert got["contour_mean"] < 0.5  # a symmetric blur keeps the outline in place


def test_ambiguous_colours():
    from lianpu.comparison.metrics import ambiguous_colours

    pal = palette_rgb(["#000000", "#c00000", "#600000", "#ffffff"])
    assert ambiguous_colours(pal) == {2}
    truth = np.zeros((40, 40, 3), np.uint8)
    truth[:, 20:] = (192, 0, 0)
    ref = Reference(truth, pal)
    assert 2 not in {k for k, *_ in ref.regions}


def test_flip_is_zero_for_the_same_image_and_grows_with_a_blur():
    rgb = np.stack([disc(), 1 - disc(r=15), disc(cx=40)], axis=2)
    image = np.rint(rgb * 255).astype(np.uint8)
    assert flip(image, image) == 0.0
    means = [flip(image, np.rint(gaussian_filter(image.astype(float), (s, s, 0)))
                  .astype(np.uint8)) for s in (0.7, 1.5, 3.0)]
    assert 0 < means[0] < means[1] < means[2] < 1
    # The map shows where the images differ: a patch changed in one corner.
    changed = image.copy()
    changed[4:12, 4:12] = 255 - changed[4:12, 4:12]
    error = flip_map(image, changed)
    assert error.shape == image.shape[:2] and error.dtype == np.float32
    assert 0 <= error.min() and error.max() <= 1
    assert error[4:12, 4:12].min() > 0.1 and error[40:, 40:].max() == 0.0
    assert float(error.mean(dtype=np.float64)) == flip(image, changed)


def test_flip_names_bad_images():
    with pytest.raises(InputError, match="image: expected the shape"):
        flip(np.zeros((8, 8, 3), np.uint8), np.zeros((8, 9, 3), np.uint8))
    with pytest.raises(InputError, match="uint8"):
        flip_map(np.zeros((8, 8, 3)), np.zeros((8, 8, 3)))
