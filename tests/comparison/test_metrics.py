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
    palette_members,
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
    # The same line: every point lies on it (to rounding of the resampling).
    assert contour_deviation(a, a)[1] < 1e-12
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


def test_a_merged_colour_belongs_wholly_to_its_region():
    # An off-white face (#f3eee4, 34 units from white) on a white ground merges with it;
    # a red disc sits on the face; an eye white (#eee6d2, 54 from white) is a region of its
    # own. The face's pixels are the white region's, wholly, and palette colours: only the
    # disc's rim is a transition.
    colours = [WHITE, "#f3eee4", "#eee6d2", RED]
    pal, members = palette_rgb(colours), palette_members(colours)
    assert len(pal) == 3 and [len(m) for m in members] == [2, 1, 1]
    face = np.zeros((96, 96))
    face[8:88, 8:88] = 1.0
    img = paint(face, fg=(243, 238, 228))
    red = disc()
    img = np.rint(red[..., None] * np.array([192, 0, 0])
                  + (1 - red[..., None]) * img).astype(np.uint8)
    m = memberships(img, pal, members)
    assert m[0][20, 20] == 1.0 and m[0][2, 2] == 1.0  # face and ground alike
    ref = Reference(img, pal, members)
    assert ref.off_palette == 0.0
    # the disc's rim alone: the edge width of an area-sampled step (below 1 px)
    assert edge_width(m[2]) < 1.0
    # each colour alone, the face's pixels (34 units from white, 20 from the eye white)
    # would be a transition of both regions: 1 - 34/54 and 1 - 20/54
    alone = memberships(img, pal)
    assert alone[0][20, 20] == pytest.approx(0.371, abs=1e-3)
    assert alone[1][20, 20] == pytest.approx(0.625, abs=1e-3)
    with pytest.raises(InputError, match="members: expected one array per palette colour"):
        memberships(img, pal, members[:1])
    with pytest.raises(InputError, match=r"members\[0\]: expected its first colour"):
        memberships(img, pal, [members[1], members[0], members[2]])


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
    assert same["contour_hausdorff"] < 1e-12  # every point on the same line, to rounding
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


def random_pairs():
    rng = np.random.default_rng(18)
    for shape in ((7, 7), (9, 12, 3), (64, 47, 3), (33, 40)):
        a = rng.integers(0, 256, shape, dtype=np.uint8)
        noise = rng.integers(-60, 61, shape)
        yield a, np.clip(a + noise, 0, 255).astype(np.uint8)


@pytest.fixture(scope="module")
def makeup_pair():
    """guan_yu neutral and angry at 128 px: real images with flat regions and rims."""
    import lianpu
    from lianpu.au.expression import Expression, presets
    from lianpu.render.raster import rasterize_makeup

    ab = lianpu.AUBank()
    rig = lianpu.MakeupRig(lianpu.PatternBank().makeup("guan_yu"), ab)
    images = [rasterize_makeup(rig.drawing(e), 128, background=WHITE)[..., :3]
              for e in (Expression(), presets(ab)["angry"])]
    palette = palette_rgb(list(dict.fromkeys([WHITE, *rig.layout.fills])))
    return images[0], images[1], palette


def test_psnr_ssim_equal_scikit_image(makeup_pair):
    from skimage.metrics import peak_signal_noise_ratio, structural_similarity

    for a, b in [*random_pairs(), makeup_pair[:2]]:
        axis = 2 if a.ndim == 3 else None
        assert psnr(a, b) == pytest.approx(peak_signal_noise_ratio(a, b, data_range=255),
                                           rel=0, abs=1e-12)
        assert ssim(a, b) == pytest.approx(
            structural_similarity(a, b, data_range=255, channel_axis=axis), rel=0, abs=1e-9)
        assert psnr(a, a) == math.inf and ssim(b, b) == 1.0


def test_measure_without_flip(makeup_pair):
    truth, image, pal = makeup_pair
    ref = Reference(truth, pal)
    full, regions = measure(truth, image, pal, ref)
    quick, regions_quick = measure(truth, image, pal, ref, flip=False)
    assert math.isnan(quick["flip"]) and 0 < full["flip"] < 1
    assert {k: v for k, v in full.items() if k != "flip"} == \
        {k: v for k, v in quick.items() if k != "flip"}
    assert regions == regions_quick


def test_outline_metrics_match_find_contours(makeup_pair):
    """The level line's points, lengths and distances against find_contours' contours.

    The points are find_contours' joined contours resampled every 0.25 px (without the
    repeated first vertex of a closed contour), and each is measured against the other
    image's contours themselves, by brute force (the NumPy twin of SegmentGrid). Measured
    against the other's points instead (the former metric, a k-d tree of samples), every
    distance is the same or longer, by at most half the 0.25 px spacing.
    """
    from scipy.spatial import cKDTree
    from skimage.measure import find_contours

    from lianpu._reference import SegmentGrid

    def contours(m):
        pts, starts, ends, total = [], [], [], 0.0
        for c in find_contours(m, 0.5):
            seg = np.diff(c, axis=0)
            length = np.hypot(seg[:, 0], seg[:, 1])
            total += float(length.sum())
            n = np.maximum(1, np.ceil(length / 0.25).astype(np.int64))
            k = np.repeat(np.arange(len(seg)), n)
            t = (np.arange(k.size) - np.repeat(np.cumsum(n) - n, n)) / n[k]
            pts.append(c[k] + t[:, None] * seg[k])
            if not np.array_equal(c[0], c[-1]):
                pts.append(c[-1:])
            starts.append(c[:-1])
            ends.append(c[1:])
        return np.concatenate(pts), SegmentGrid(np.concatenate(starts), np.concatenate(ends)), total

    truth, image, pal = makeup_pair
    ref = Reference(truth, pal)
    _, regions = measure(truth, image, pal, ref)
    mt, mi = memberships(truth, pal), memberships(image, pal)
    for r in regions:
        k = r["colour"]
        pa, ga, la = contours(mt[k])
        pb, gb, lb = contours(mi[k])
        assert r["length"] == pytest.approx(la, rel=1e-12)
        band = np.count_nonzero((mi[k] > 0.1) & (mi[k] < 0.9))
        assert r["edge_width"] == pytest.approx(band / lb, rel=1e-12)
        d = np.concatenate([ga.distances(pb), gb.distances(pa)])
        assert r["contour_mean"] == pytest.approx(d.mean(), rel=1e-9)
        assert r["contour_hausdorff"] == pytest.approx(d.max(), abs=1e-9)
        samples = np.concatenate([cKDTree(pa).query(pb)[0], cKDTree(pb).query(pa)[0]])
        assert np.all(samples >= d - 1e-9) and np.all(samples <= d + 0.125 + 1e-9)
