"""LDR-ꟻLIP with separable filters against NVIDIA's flip-evaluator package."""

import numpy as np
import pytest
from scipy.ndimage import gaussian_filter

from lianpu.comparison.ldr_flip import FlipImage, ldr_flip_map
from lianpu.errors import InputError

flip_evaluator = pytest.importorskip("flip_evaluator")


def nvidia(reference, test):
    """flip-evaluator's LDR map (float32 in, sRGB)."""
    ref, tst = (np.ascontiguousarray(x, dtype=np.float32) / np.float32(255)
                for x in (reference, test))
    error, _, _ = flip_evaluator.evaluate(ref, tst, "LDR", inputsRGB=True, applyMagma=False,
                                          computeMeanError=False)
    return np.asarray(error, dtype=np.float64).reshape(reference.shape[:2])


def pairs():
    rng = np.random.default_rng(2020)
    for shape in ((3, 4, 3), (9, 8, 3), (48, 61, 3)):
        a = rng.integers(0, 256, shape, dtype=np.uint8)
        yield a, np.clip(a + rng.integers(-70, 71, shape), 0, 255).astype(np.uint8)
    # Flat colours with sharp and blurred rims, like the comparison's images.
    yy, xx = np.mgrid[:80, :70]
    disc = ((xx - 33.3) ** 2 + (yy - 41.7) ** 2 < 20 ** 2).astype(float)
    rgb = np.stack([disc, 1 - disc * 0.8, np.roll(disc, 9, axis=1) * 0.5], axis=2)
    a = np.rint(rgb * 255).astype(np.uint8)
    for sigma in (0.6, 2.0):
        b = np.rint(gaussian_filter(rgb, (sigma, sigma, 0)) * 255).astype(np.uint8)
        yield a, b
    yield a, np.roll(a, 2, axis=0)


@pytest.mark.parametrize("pair", list(pairs()), ids=lambda p: "x".join(map(str, p[0].shape)))
def test_agrees_with_flip_evaluator(pair):
    reference, test = pair
    ours, theirs = ldr_flip_map(reference, test), nvidia(reference, test)
    assert ours.shape == reference.shape[:2]
    assert np.abs(ours - theirs).max() < 2e-3
    # flip-evaluator works in float32: the means differ by under 2e-4 of the value.
    assert abs(ours.mean() - theirs.mean()) < 2e-4 * theirs.mean() + 1e-7
    assert 0.0 <= ours.min() and ours.max() <= 1.0


def test_same_image_is_zero_and_reference_reuse_is_identical():
    a = next(pairs())[0]
    assert ldr_flip_map(a, a).max() == 0.0
    ref = FlipImage(a)
    for _, b in pairs():
        if b.shape == a.shape:
            assert np.array_equal(ldr_flip_map(ref, b), ldr_flip_map(a, b))


def test_a_flip_image_carries_its_viewing_condition():
    a, b = next(pairs())
    near = FlipImage(a, ppd=30.0)
    # the test image is prepared at the reference's ppd, not the default one
    assert np.array_equal(ldr_flip_map(near, b), ldr_flip_map(a, b, ppd=30.0))
    assert not np.array_equal(ldr_flip_map(near, b), ldr_flip_map(a, b))
    with pytest.raises(InputError, match="ppd: expected one viewing condition"):
        ldr_flip_map(near, b, ppd=67.0)
    with pytest.raises(InputError, match="ppd"):
        ldr_flip_map(near, FlipImage(b))
