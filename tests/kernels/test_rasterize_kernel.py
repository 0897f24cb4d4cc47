"""The compiled rasteriser ``lianpu._core.rasterize`` held to exact-area truths.

Coverage is compared as float32 before any 8-bit rounding. Where no sub-paths overlap
inside a pixel, the truth is each pixel's area inside, by clipping the polygon to the
pixel in float64 (:func:`exact_area.clipped_coverage`); over "edge pixels" (covered
partly, by the kernel or the truth) the mean absolute error must stay within 0.5/255 and
the largest within 2/255. Where sub-paths overlap (two rings in a pixel, a ring crossing
itself) the truth is 64 x 64 winding-exact samples per pixel, and the kernel must be no
worse there than :func:`lianpu.render.raster.shape_coverage` at its 16 x 16 samples.
"""

import math
import os

import numpy as np
import pytest

import lianpu
from exact_area import clip_to_box, clipped_coverage, overlap_pixels, sampled_coverage
from lianpu._core import rasterize
from lianpu.render.raster import rasterize_makeup, shape_coverage
from makeup_drawing import makeup_drawing

MEAN = 0.5 / 255
WORST = 2.0 / 255
BANK = lianpu.PatternBank()
PRESETS = sorted(lianpu.presets())


def _coverage(fills, width, height, scale=1.0, offset=(0.0, 0.0)):
    """The kernel's coverage of one layer of fills ``[(rings, rule), ...]``, pixel units."""
    rings = [np.asarray(r, np.float64).reshape(-1, 2) for f, _ in fills for r in f]
    points = np.concatenate(rings) if rings else np.zeros((0, 2))
    ring_offsets = np.concatenate([[0], np.cumsum([len(r) for r in rings])])
    fill_offsets = np.concatenate([[0], np.cumsum([len(f) for f, _ in fills])])
    _, cov = rasterize(points, ring_offsets, fill_offsets, [rule for _, rule in fills],
                       [0, len(fills)], [[1, 1, 1, 1]], scale, offset, width, height,
                       coverage=True)
    return cov[0]


def _check_exact(cov, fills, width, height, skip=None):
    """Edge pixels (outside ``skip``) within the thresholds of the clipped-area truth."""
    truth, crossing = clipped_coverage(fills, width, height)
    edge = ((truth > 0) & (truth < 1)) | ((cov > 0) & (cov < 1))
    if skip is not None:
        edge &= ~skip
    # Away from edges the coverage is exactly 0 or 1 in both.
    away = ~edge if skip is None else ~edge & ~skip
    np.testing.assert_array_equal(cov[away], truth[away])
    if edge.any():
        err = np.abs(cov[edge] - truth[edge])
        assert err.mean() <= MEAN and err.max() <= WORST, (
            f"{edge.sum()} edge pixels: mean error {err.mean() * 255:.3f}/255, max "
            f"{err.max() * 255:.3f}/255 at {np.argwhere(edge)[err.argmax()]}")
    return crossing


def _check_overlaps(cov, fills, pixels, reference16):
    """At overlap pixels, no worse against 64 x 64 samples than the 16 x 16 reference."""
    if not len(pixels):
        return
    truth = sampled_coverage(fills, pixels, 64)
    ours = np.abs(cov[tuple(pixels.T)] - truth)
    theirs = np.abs(reference16[tuple(pixels.T)] - truth)
    # The 64 x 64 truth is itself off by up to about 1/64 of an edge crossing a pixel.
    slack = 1.0 / 64
    assert ours.mean() <= theirs.mean() + slack / 4 and ours.max() <= max(theirs.max(), slack), (
        f"{len(pixels)} overlap pixels: ours mean {ours.mean():.4f} max {ours.max():.4f}, "
        f"16x16 mean {theirs.mean():.4f} max {theirs.max():.4f}")


def _check_makeup(makeup_id, preset, size):
    """Every layer against its truths.

    Where a layer's rings cross (themselves or each other) the clipped-area truth may be
    wrong inside the regions they enclose together, far from the crossings, so the pixels
    where the kernel departs from it beyond the bound join the overlap pixels, which are
    held to the 64 x 64 samples instead.
    """
    makeup = lianpu.MakeupRig(BANK.makeup(makeup_id)).drawing(lianpu.preset(preset))
    d = makeup_drawing(makeup, size)
    _, cov = rasterize(*d.arguments(), coverage=True)
    assert cov.shape == (len(d.hex_colours), d.height, d.width)
    for layer, fills in enumerate(d.layer_fills):
        truth, crossing = clipped_coverage(fills, d.width, d.height)
        overlap, crossed = overlap_pixels(fills, d.width, d.height, crossing)
        if crossed:
            overlap |= np.abs(cov[layer] - truth) > WORST
        _check_exact(cov[layer], fills, d.width, d.height, skip=overlap)
        pixels = np.argwhere(overlap & ((cov[layer] > 0) | (truth > 0)))
        if len(pixels):
            canvas = [([r / d.scale for r in rings], rule) for rings, rule in fills]
            ref16 = shape_coverage(canvas, size, ss=16)
            _check_overlaps(cov[layer], fills, pixels, ref16)


# Every makeup once, the presets taken in turn, so that all of them and every makeup's
# patterns are held to the truths within a minute (the clipped-area truth is pure Python),
# and again at 1024 px with other presets (slow); ma_wu neutral once broke the slab method
# at a vertex in the cell to the left. LIANPU_KERNEL_SWEEP=full: every makeup under every
# preset at both sizes (280 cases, about ten minutes on 2 cores).
FULL = os.environ.get("LIANPU_KERNEL_SWEEP") == "full"
GRID = [(m, p) for m in BANK.makeup_ids() for p in PRESETS]
CASES = GRID if FULL else [(m, PRESETS[k % len(PRESETS)]) for k, m in enumerate(BANK.makeup_ids())]
CASES += [("ma_wu", "neutral")] if ("ma_wu", "neutral") not in CASES else []
CASES_1024 = GRID if FULL else [(m, PRESETS[(k + 3) % len(PRESETS)])
                                for k, m in enumerate(BANK.makeup_ids())]


@pytest.mark.parametrize(("makeup_id", "preset"), CASES)
def test_bank_makeups_at_256_px(makeup_id, preset):
    _check_makeup(makeup_id, preset, 256)


@pytest.mark.slow
@pytest.mark.parametrize(("makeup_id", "preset"), CASES_1024)
def test_bank_makeups_at_1024_px(makeup_id, preset):
    _check_makeup(makeup_id, preset, 1024)


def test_composite_matches_the_python_rasteriser():
    """Whole RGBA against :func:`lianpu.render.raster.rasterize_makeup` (16 x 16 samples), 256 px.

    Compared premultiplied (what a pixel shows over black): the two differ by the 16 x 16
    sampling error of edge pixels only, at most 1/32 of coverage for an edge straight across
    a pixel and a little more at corners; elsewhere by float32 rounding (1 in 255).
    """
    makeup = lianpu.MakeupRig(BANK.makeup("guan_yu")).drawing(lianpu.preset("angry"))
    d = makeup_drawing(makeup, 256)
    for background in (None, "#ffffff"):
        ours, _ = rasterize(*d.arguments(), background=None if background is None else
                            [1.0, 1.0, 1.0, 1.0])
        theirs = rasterize_makeup(makeup, 256, background=background, ss=16)
        assert ours.shape == theirs.shape == (320, 256, 4)

        def shown(img):
            img = img.astype(np.float64)
            return img[..., :3] * img[..., 3:] / 255.0

        diff = np.abs(shown(ours) - shown(theirs))
        alpha = np.abs(ours[..., 3].astype(int) - theirs[..., 3])
        assert diff.max() <= 24 and alpha.max() <= 24, (diff.max(), alpha.max())
        assert diff.mean() <= 0.25 and alpha.mean() <= 0.25, (diff.mean(), alpha.mean())
        # Away from every edge (the 16 x 16 coverage is exactly 0 or 1 there) they agree
        # to rounding.
        assert np.percentile(diff, 95) <= 1.0


def _layers(layers):
    """The kernel's arguments for layers ``[(colour, [ring, ...]), ...]``, one nonzero fill
    per ring, pixel units."""
    rings = [np.asarray(r, np.float64) for _, rs in layers for r in rs]
    counts = [len(rs) for _, rs in layers]
    return (np.concatenate(rings), np.concatenate([[0], np.cumsum([len(r) for r in rings])]),
            np.arange(len(rings) + 1), ["nonzero"] * len(rings),
            np.concatenate([[0], np.cumsum(counts)]), np.array([c for c, _ in layers]))


def test_composite_is_over_of_the_coverage_in_float32():
    """The image is "over" of the layers' own coverage, premultiplied in float32, exactly as
    the docstring says, to the last bit of rounding: on layers whose rows hold several
    shapes (gaps over many runs beneath), opaque and translucent, whole and partial
    pixels, shapes reaching past the image's sides, over a background and over none."""
    rng = np.random.default_rng(7)
    width, height = 61, 47
    layers = []
    for k in range(9):
        alpha = 1.0 if k % 3 == 0 else float(rng.uniform(0.2, 0.9))
        colour = [*rng.uniform(0, 1, 3), alpha]
        rings = []
        for _ in range(int(rng.integers(1, 5))):
            x0, y0 = rng.uniform(-10, width), rng.uniform(-5, height)
            w, h = rng.uniform(0.3, 30), rng.uniform(0.3, 25)
            if rng.uniform() < 0.5:  # an axis-aligned box, often on whole pixels
                x0, y0, w, h = np.round([x0, y0, w, h]) + [0, 0, 1, 1]
                rings.append([[x0, y0], [x0 + w, y0], [x0 + w, y0 + h], [x0, y0 + h]])
            else:
                rings.append(_star(x0 + w / 2, y0 + h / 2, min(w, h) / 2, 9, 1))
        layers.append((colour, rings))
    args = _layers(layers)
    f32 = np.float32
    for background in (None, [0.9, 0.8, 0.7, 1.0], [0.2, 0.4, 0.6, 0.5]):
        image, cov = rasterize(*args, 1.0, (0.0, 0.0), width, height, background=background,
                               premultiplied=True, coverage=True)
        bg = [0.0] * 4 if background is None else background
        acc = np.empty((height, width, 4), f32)
        acc[:] = [f32(bg[0] * bg[3]), f32(bg[1] * bg[3]), f32(bg[2] * bg[3]), f32(bg[3])]
        for (c, _), layer_cov in zip(layers, cov, strict=True):
            paint = np.array([c[0] * c[3], c[1] * c[3], c[2] * c[3], c[3]]).astype(f32)
            keep = f32(1) - layer_cov * paint[3]
            acc = paint * layer_cov[..., None] + acc * keep[..., None]
        expected = np.clip(acc * f32(255) + f32(0.5), 0, 255).astype(np.uint8)
        assert np.array_equal(image, expected), np.abs(image.astype(int) - expected).max()


def _star(cx, cy, radius, points, step, turn=0.1):
    k = np.arange(points)
    a = turn + 2 * np.pi * k * step / points
    return np.stack([cx + radius * np.cos(a), cy + radius * np.sin(a)], axis=1)


def test_slivers_and_shapes_smaller_than_a_pixel():
    sliver = [[0.2, 1.0], [15.9, 9.3], [15.9, 9.37], [0.2, 1.05]]
    speck = [[5.3, 12.2], [5.6, 12.25], [5.4, 12.6]]
    dot = (_star(10.5, 13.5, 0.3, 7, 1))
    for rings in ([sliver], [speck], [dot], [sliver, speck, dot]):
        fills = [(rings, "nonzero")]
        _check_exact(_coverage(fills, 16, 16), fills, 16, 16)
    total = _coverage([([speck], "evenodd")], 16, 16).sum()
    assert total == pytest.approx(0.5 * abs(0.3 * 0.4 - 0.05 * 0.1), rel=1e-5)


@pytest.mark.parametrize("rule", ["nonzero", "evenodd"])
@pytest.mark.parametrize("shape", [(5, 2), (7, 3), (9, 4)])
def test_self_intersecting_stars(rule, shape):
    fills = [([_star(12.2, 11.7, 10.3, *shape)], rule)]
    cov = _coverage(fills, 24, 24)
    pixels = np.argwhere((cov > 0) & (cov < 1))
    canvas = [([r for r in rings], f) for rings, f in fills]
    _check_overlaps(cov, fills, pixels, shape_coverage(canvas, 24, ss=16, view=(0, 0, 24, 24)))
    # Tighter than the 16 x 16 bound: the crossings are computed, not sampled.
    truth = sampled_coverage(fills, pixels, 64)
    assert np.abs(cov[tuple(pixels.T)] - truth).max() <= 1.0 / 64


def test_coincident_collinear_edges_and_holes():
    outer = [[1.5, 1.5], [14.5, 1.5], [14.5, 14.5], [1.5, 14.5]]
    hole = [[4.25, 4.25], [4.25, 11.75], [11.75, 11.75], [11.75, 4.25]]
    # Collinear: the outer ring with extra vertices along its edges, one doubling back.
    collinear = [[1.5, 1.5], [6.0, 1.5], [4.0, 1.5], [14.5, 1.5], [14.5, 14.5], [1.5, 14.5]]
    fills = [([outer, hole], "nonzero")]
    _check_exact(_coverage(fills, 16, 16), fills, 16, 16)
    cov = _coverage([([collinear], "nonzero")], 16, 16)
    np.testing.assert_allclose(cov, _coverage([([outer], "nonzero")], 16, 16), atol=1e-6)
    # The same ring twice, reversed: winding 0 everywhere; the same way: covered once.
    assert np.abs(_coverage([([outer, outer[::-1]], "nonzero")], 16, 16)).max() <= 1e-6
    twice = _coverage([([outer, outer], "nonzero")], 16, 16)
    np.testing.assert_allclose(twice, _coverage([([outer], "nonzero")], 16, 16), atol=1e-6)
    # Evenodd, twice the same way: a hole.
    assert _coverage([([outer, outer], "evenodd")], 16, 16).max() <= 1e-6
    # Two fills of one layer sharing an edge: the union, seamless.
    left = [[2.3, 2.0], [8.0, 2.0], [8.0, 9.7], [2.3, 9.7]]
    right = [[8.0, 2.0], [13.1, 2.0], [13.1, 9.7], [8.0, 9.7]]
    both = _coverage([([left], "nonzero"), ([right[::-1]], "evenodd")], 16, 16)
    whole = [([[[2.3, 2.0], [13.1, 2.0], [13.1, 9.7], [2.3, 9.7]]], "nonzero")]
    np.testing.assert_allclose(both, _coverage(whole, 16, 16), atol=1e-6)


def test_vertices_on_pixel_corners():
    diamond = [[8, 0], [16, 8], [8, 16], [0, 8]]
    grid = [[2, 2], [7, 2], [7, 5], [11, 5], [11, 13], [2, 13]]
    for ring in (diamond, grid):
        fills = [([ring], "nonzero")]
        cov = _coverage(fills, 16, 16)
        _check_exact(cov, fills, 16, 16)
    assert set(np.unique(_coverage([([grid], "nonzero")], 16, 16))) <= {0.0, 1.0}


def test_coordinates_far_outside_the_image():
    # One edge 2e12 px long crosses the image (y from 2.3 to 12.3 across it), the others never.
    huge = [[-1e12, 2.3], [1e12, 12.3], [-1e12, 1e12]]
    fills = [([huge], "nonzero")]
    cov = _coverage(fills, 16, 16)
    # The truth of the triangle clipped to a box around the image first (the grid cuts
    # of the whole would number 1e12).
    truth, _ = clipped_coverage([([clip_to_box(np.array(huge), -1, -1, 17, 17)], "nonzero")],
                                16, 16)
    assert np.abs(cov - truth).max() <= 1e-3  # 1e12 - 1e12 keeps about 4 digits of a pixel
    assert cov[0, 0] == 0.0 and cov[15, 15] == 1.0 and 0 < cov[7, 8] < 1
    # Beyond 1e15 px the core refuses rather than lose whole pixels.
    with pytest.raises(lianpu.InputError, match="points: point 1"):
        _coverage([([[0, 0], [1e16, 0], [0, 1]], "nonzero")], 4, 4)


def test_a_million_vertices():
    k = np.arange(1_000_000)
    a = 2 * np.pi * k / k.size
    radius = 100 + 20 * np.sin(37 * a)
    ring = np.stack([128 + radius * np.cos(a), 128 + radius * np.sin(a)], axis=1)
    fills = [([ring], "nonzero")]
    cov = _coverage(fills, 256, 256)
    _check_exact(cov, fills, 256, 256)


def test_empty_and_degenerate_input():
    img, cov = rasterize(np.zeros((0, 2)), [0], [0], [], [0], np.zeros((0, 4)), 1.0, (0, 0),
                         3, 2, coverage=True)
    assert img.shape == (2, 3, 4) and not img.any() and cov.shape == (0, 2, 3)
    # Empty layers, rings of 0, 1 and 2 points (no area): nothing painted.
    img, cov = rasterize([[1, 1], [2, 2], [3, 1]], [0, 0, 1, 3], [0, 3, 3], ["nonzero"] * 2,
                         [0, 0, 2], [[1, 0, 0, 1], [0, 1, 0, 1]], 1.0, (0, 0), 4, 4,
                         background=[0, 0, 1, 1], coverage=True)
    assert not cov.any() and (img == [0, 0, 255, 255]).all()


def test_colours_alpha_and_premultiplied_output():
    square = [[0, 0], [4, 0], [4, 4], [0, 4]]
    args = (square, [0, 4], [0, 1], ["nonzero"], [0, 1], [[1.0, 0.5, 0.0, 0.5]], 1.0,
            (0.5, 0.0), 5, 4)
    straight, _ = rasterize(*args)
    premultiplied, _ = rasterize(*args, premultiplied=True)
    assert straight[0, 1].tolist() == [255, 128, 0, 128]
    assert premultiplied[0, 1].tolist() == [128, 64, 0, 128]
    # Half a pixel of a half-transparent colour: a quarter of alpha, colour unchanged.
    assert straight[0, 0].tolist() == [255, 128, 0, 64]
    over_white, _ = rasterize(*args, background=[1, 1, 1, 1])
    assert over_white[0, 1].tolist() == [255, 191, 128, 255]


@pytest.mark.parametrize(("change", "message"), [
    ({"points": [[0, 0], [1, math.nan], [1, 1]]}, "points: point 1"),
    ({"points": [[0, 0], [1, math.inf], [1, 1]]}, "points: point 1"),
    ({"fill_rules": ["winding"]}, "fill_rules: item 0"),
    ({"fill_rules": "nonzero"}, "fill_rules: expected a sequence"),
    ({"ring_offsets": [0, 2]}, "ring_offsets: expected the last offset"),
    ({"ring_offsets": [1, 3]}, "ring_offsets: expected 0 first"),
    ({"fill_offsets": [0, 1, 1]}, "fill_offsets: expected shape"),
    ({"layer_offsets": [0.5, 1]}, "layer_offsets: expected whole numbers"),
    ({"colours": [[1, 0, 0, 2]]}, r"colours\[0\]: expected straight RGBA"),
    ({"colours": [[1, 0, 0]]}, "colours: expected shape"),
    ({"scale": 0.0}, "scale: expected a positive"),
    ({"scale": "1"}, "scale: expected a real number"),
    ({"offset": [0, math.nan]}, "offset: expected finite"),
    ({"width": 0}, "width: expected 1..65536"),
    ({"height": 1.5}, "height: expected a whole number"),
    ({"background": [0, 0, 0, -1]}, "background: expected straight RGBA"),
])
def test_bad_input_is_refused_by_name(change, message):
    args = {"points": [[0, 0], [1, 0], [1, 1]], "ring_offsets": [0, 3], "fill_offsets": [0, 1],
            "fill_rules": ["nonzero"], "layer_offsets": [0, 1], "colours": [[1, 0, 0, 1]],
            "scale": 1.0, "offset": [0, 0], "width": 2, "height": 2, "background": None}
    args.update(change)
    with pytest.raises(lianpu.InputError, match=message):
        rasterize(**args)
