"""The fused intensities-to-points path (lianpu.Rig) against the NumPy twin composed by hand:
accumulate each class's actions, then deform its points."""

import numpy as np
import pytest

import lianpu
from lianpu import _reference as ref


def make_classes(rng, count=3, aus=5):
    classes = []
    for k in range(count):
        degree = (int(rng.integers(1, 7)), int(rng.integers(1, 7)))
        box = (100.0 * k, 10.0, 100.0 * k + 80.0, 70.0)
        weights = rng.uniform(0.5, 2.0, (degree[0] + 1, degree[1] + 1)) if k % 2 else None
        n = int(rng.integers(1, 300))
        points = rng.uniform((100.0 * k - 5, 0), (100.0 * k + 85, 80), (n, 2))
        D = rng.normal(0, 0.05, (aus, degree[0] + 1, degree[1] + 1, 2))
        D[rng.integers(aus)] = 0.0  # an action that does not move this class
        classes.append((box, degree, weights, points, D))
    return classes


@pytest.mark.parametrize("frames", [None, 1, 7])
def test_rig_equals_accumulate_then_deform(frames):
    rng = np.random.default_rng(5)
    aus = 5
    classes = make_classes(rng, aus=aus)
    rig = lianpu.Rig(aus)
    offsets = [rig.add(lianpu.Lattice(b, d, w).bind(p), D) for b, d, w, p, D in classes]
    assert rig.size == sum(len(c[3]) for c in classes) and rig.classes == len(classes)
    assert offsets == list(np.cumsum([0] + [len(c[3]) for c in classes[:-1]]))
    alpha = rng.uniform(0, 1, aus if frames is None else (frames, aus))
    got = rig.evaluate(alpha, gain=0.7)
    for (box, degree, weights, points, D), start in zip(classes, offsets, strict=True):
        lattice = ref.Lattice(box, degree, weights)
        size = (box[2] - box[0], box[3] - box[1])
        expect = lattice.deform(points, ref.accumulate(D, alpha, size, 0.7))
        part = got[..., start:start + len(points), :]
        np.testing.assert_allclose(part, expect, rtol=0, atol=1e-12 * 200)


def test_rig_at_zero_intensity_is_the_identity():
    rng = np.random.default_rng(6)
    classes = make_classes(rng)
    rig = lianpu.Rig(5)
    for b, d, w, p, D in classes:
        rig.add(lianpu.Lattice(b, d, w).bind(p), D)
    rest = np.concatenate([c[3] for c in classes])
    np.testing.assert_array_equal(rig.evaluate(np.zeros(5)), rest)
    np.testing.assert_array_equal(rig.evaluate(np.ones(5), gain=0.0), rest)


@pytest.mark.parametrize("frames", [None, 4])
def test_rig_twin_equals_the_compiled_rig(frames):
    rng = np.random.default_rng(11)
    classes = make_classes(rng)
    rig, twin = lianpu.Rig(5), ref.Rig(5)
    for b, d, w, p, D in classes:
        assert rig.add(lianpu.Lattice(b, d, w).bind(p), D) == \
            twin.add(ref.Lattice(b, d, w).bind(p), D)
    assert (twin.size, twin.classes, twin.offsets) == (rig.size, rig.classes, rig.offsets)
    alpha = rng.uniform(0, 1, 5 if frames is None else (frames, 5))
    np.testing.assert_allclose(twin.evaluate(alpha, 0.4), rig.evaluate(alpha, 0.4),
                               rtol=0, atol=1e-9)
    assert twin.frozen and rig.frozen
    with pytest.raises(ValueError, match="frozen"):
        twin.add(ref.Lattice(*classes[0][:3]).bind(classes[0][3]), classes[0][4])
