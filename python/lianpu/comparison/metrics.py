"""Image metrics of a bitmap warp against the vector ground truth.

All images are ``(rows, columns, 3)`` uint8 RGB of the same shape; lengths are in pixels.

- :func:`psnr`, :func:`ssim`: scikit-image, data range 255 (PSNR of identical images is
  ``inf``, SSIM 1).
- :func:`flip`, :func:`flip_map`: NVIDIA's perceptual difference LDR-ꟻLIP (Andersson et al.,
  "FLIP: A Difference Evaluator for Alternating Images", HPG 2020), through the
  ``flip-evaluator`` package, sRGB input, at its default viewing condition (67 pixels per
  degree: a 0.7 m wide 4K screen seen from 0.7 m): a map 0..1 per pixel, 0 where the images
  agree; :func:`flip` is its mean.
- **Colour regions.** A makeup is painted in a few flat colours (its palette). The
  membership of a pixel in the region of palette colour ``c`` is
  ``clip(1 - |p - c| / d_c, 0, 1)`` with ``d_c`` the distance from ``c`` to the nearest
  other palette colour: a blend ``t c + (1 - t) n`` with that neighbour has membership
  ``t``, so the 0.5 level of the membership is the pattern outline, to sub-pixel accuracy.
  Regions stand for layers: layers of one colour that touch are one region, as they are to
  the eye. A colour that is itself nearly a blend of two others (a dark red between black
  and red) has no outline recoverable from colour and is left out of the outline metrics
  (:func:`ambiguous_colours`).
- :func:`edge_width`: boundary sharpness, the 10-90 % transition width across an outline,
  measured as the number of pixels with membership in (0.1, 0.9) per pixel of outline
  length (a linear ramp ``w`` px wide gives ``0.8 w``; a box-filtered step about 0.8; a
  Gaussian blur of ``sigma`` 2.56 ``sigma``).
- :func:`contour_deviation`: ``find_contours`` at level 0.5 of the truth and the test
  membership, each resampled every 0.25 px; the mean and the largest (Hausdorff) distance
  from every point of one to the other, both directions pooled.
- :func:`off_palette`: palette fidelity, the share of pixels whose colour is neither a
  palette colour nor a blend of two colours that neighbour each other in the truth (within
  ``tol`` in 0..255 RGB units).
"""

from __future__ import annotations

import math

import numpy as np

from lianpu.bank.palette import parse_hex
from lianpu.errors import InputError

__all__ = [
    "contour_deviation",
    "edge_width",
    "flip",
    "flip_map",
    "Reference",
    "ambiguous_colours",
    "measure",
    "memberships",
    "off_palette",
    "palette_rgb",
    "psnr",
    "ssim",
]

_STEP = 0.25  # px between resampled contour points


def _pair(a, b, name_a="truth", name_b="image") -> tuple[np.ndarray, np.ndarray]:
    a, b = np.asarray(a), np.asarray(b)
    for n, x in ((name_a, a), (name_b, b)):
        if x.ndim not in (2, 3):
            raise InputError(f"{n}: expected a (rows, columns[, 3]) image, got shape {x.shape}")
    if a.shape != b.shape:
        raise InputError(f"{name_b}: expected the shape of {name_a} {a.shape}, got {b.shape}")
    return a, b


def psnr(truth, image) -> float:
    """Peak signal-to-noise ratio, dB (``inf`` for identical images).

    Parameters
    ----------
    truth, image : array-like of shape (rows, columns[, 3])
        uint8 images (data range 255).

    Returns
    -------
    float
        ``10 log10(255^2 / MSE)``.

    Examples
    --------
    >>> psnr(np.zeros((4, 4), np.uint8), np.zeros((4, 4), np.uint8))
    inf
    """
    a, b = _pair(truth, image)
    mse = float(np.mean((a.astype(np.float64) - b.astype(np.float64)) ** 2))
    if mse == 0.0:
        return math.inf
    from skimage.metrics import peak_signal_noise_ratio

    return float(peak_signal_noise_ratio(a, b, data_range=255))


def ssim(truth, image) -> float:
    """Structural similarity (scikit-image, 7 x 7 window, data range 255).

    Parameters
    ----------
    truth, image : array-like of shape (rows, columns[, 3])
        uint8 images, at least 7 px on a side.

    Returns
    -------
    float
        Mean SSIM, 1 for identical images.
    """
    from skimage.metrics import structural_similarity

    a, b = _pair(truth, image)
    if min(a.shape[:2]) < 7:
        raise InputError(f"image: expected at least 7 x 7 px for SSIM, got {a.shape[:2]}")
    return float(structural_similarity(a, b, data_range=255,
                                       channel_axis=2 if a.ndim == 3 else None))


def flip_map(truth, image) -> np.ndarray:
    """The ꟻLIP error map of an image against the truth (LDR, sRGB; module notes).

    Parameters
    ----------
    truth, image : array-like of shape (rows, columns, 3)
        uint8 RGB.

    Returns
    -------
    ndarray of shape (rows, columns), float32
        Perceived difference per pixel, 0 (none) .. 1.

    Examples
    --------
    >>> flip_map(np.zeros((8, 8, 3), np.uint8), np.zeros((8, 8, 3), np.uint8)).max()
    np.float32(0.0)
    """
    a, b = _pair(truth, image)
    for n, x in (("truth", a), ("image", b)):
        if x.ndim != 3 or x.shape[2] != 3 or x.dtype != np.uint8:
            raise InputError(f"{n}: expected a (rows, columns, 3) uint8 image, got shape "
                             f"{x.shape} {x.dtype}")
    from flip_evaluator import evaluate

    ref = np.ascontiguousarray(a, dtype=np.float32) / np.float32(255)
    test = np.ascontiguousarray(b, dtype=np.float32) / np.float32(255)
    error, _, _ = evaluate(ref, test, "LDR", inputsRGB=True, applyMagma=False,
                           computeMeanError=False)
    return np.ascontiguousarray(np.asarray(error, dtype=np.float32).reshape(a.shape[:2]))


def flip(truth, image) -> float:
    """Mean ꟻLIP of an image against the truth (:func:`flip_map`), 0 for identical images.

    Parameters
    ----------
    truth, image : array-like of shape (rows, columns, 3)
        uint8 RGB.

    Returns
    -------
    float
        0..1 (the mean in float64 of the float32 map).
    """
    return float(flip_map(truth, image).mean(dtype=np.float64))


def palette_rgb(colours, *, merge: float = 40.0) -> np.ndarray:
    """Distinct palette colours ``(C, 3)`` float64 from ``"#rrggbb"`` strings, in order given.

    Parameters
    ----------
    colours : iterable of str
        Colours, repeats allowed.
    merge : float, default 40
        A colour within this distance (0..255 RGB units) of an earlier one joins it: two
        blacks a few units apart are one region to the eye, and a membership measured
        across a gap of a few units would only measure noise.

    Returns
    -------
    ndarray of shape (C, 3)
        RGB 0..255.
    """
    out: list[tuple[int, int, int]] = []
    for c in colours:
        rgb = parse_hex(c)
        if all(math.dist(rgb, o) > merge for o in out):
            out.append(rgb)
    if len(out) < 2:
        raise InputError(f"colours: expected at least two distinct colours, got {out}")
    return np.asarray(out, dtype=np.float64)


def memberships(image, palette) -> np.ndarray:
    """Soft membership of every pixel in every palette colour's region (module notes).

    Parameters
    ----------
    image : array-like of shape (rows, columns, 3)
        RGB 0..255.
    palette : ndarray of shape (C, 3)
        Distinct colours.

    Returns
    -------
    ndarray of shape (C, rows, columns), float64
        0..1.
    """
    img = np.asarray(image)
    pal = np.asarray(palette, dtype=np.float64)
    gaps = np.linalg.norm(pal[:, None] - pal[None], axis=2)
    np.fill_diagonal(gaps, np.inf)
    d = gaps.min(axis=1)
    colours, inverse = _unique_colours(img)
    dist = np.linalg.norm(colours[None] - pal[:, None], axis=2)  # (C, U)
    m = np.clip(1.0 - dist / d[:, None], 0.0, 1.0)
    return m[:, inverse].reshape((len(pal),) + img.shape[:2])


def _unique_colours(image: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Distinct colours ``(U, 3)`` float64 of an RGB image and each pixel's index."""
    img = np.asarray(image)
    if img.dtype == np.uint8:
        flat = img.reshape(-1, 3).astype(np.int32)
        key = (flat[:, 0] << 16) | (flat[:, 1] << 8) | flat[:, 2]
        uniq, inverse = np.unique(key, return_inverse=True)
        colours = np.stack([uniq >> 16, (uniq >> 8) & 255, uniq & 255], axis=1)
        return colours.astype(np.float64), inverse.ravel()
    colours, inverse = np.unique(img.reshape(-1, 3).astype(np.float64), axis=0,
                                 return_inverse=True)
    return colours, inverse.ravel()


def ambiguous_colours(palette, *, tol: float = 12.0) -> set[int]:
    """Palette colours that are (nearly) a blend of two others, by index.

    The outline of such a colour's region cannot be told from colour alone (every
    antialiased rim between the other two passes through it), so :func:`measure` leaves
    these regions out of the outline metrics; their pixels still count in PSNR and SSIM.

    Parameters
    ----------
    palette : ndarray of shape (C, 3)
        Distinct colours.
    tol : float, default 12
        Largest distance from the blend segment, 0..255 RGB units.

    Returns
    -------
    set of int
        Indices into ``palette``.
    """
    pal = np.asarray(palette, dtype=np.float64)
    out = set()
    for k, c in enumerate(pal):
        for i in range(len(pal)):
            for j in range(i + 1, len(pal)):
                if k in (i, j):
                    continue
                ab = pal[j] - pal[i]
                t = float(np.clip((c - pal[i]) @ ab / (ab @ ab), 0.0, 1.0))
                if 0.0 < t < 1.0 and np.linalg.norm(c - pal[i] - t * ab) <= tol:
                    out.add(k)
    return out


def _contour_points(m: np.ndarray) -> tuple[np.ndarray, float]:
    """Points every <= 0.25 px along the 0.5 outlines of ``m``, and their length, px."""
    from skimage.measure import find_contours

    pts, total = [], 0.0
    for c in find_contours(m, 0.5):
        seg = np.diff(c, axis=0)
        length = np.hypot(seg[:, 0], seg[:, 1])
        total += float(length.sum())
        n = np.maximum(1, np.ceil(length / _STEP).astype(np.int64))
        k = np.repeat(np.arange(len(seg)), n)
        t = (np.arange(k.size) - np.repeat(np.cumsum(n) - n, n)) / n[k]
        pts.append(c[k] + t[:, None] * seg[k])
        pts.append(c[-1:])
    return (np.concatenate(pts) if pts else np.zeros((0, 2))), total


def _length(m: np.ndarray) -> float:
    from skimage.measure import find_contours

    return float(sum(np.hypot(*np.diff(c, axis=0).T).sum() for c in find_contours(m, 0.5)))


def edge_width(membership) -> float:
    """10-90 % transition width across the outlines of one region, px (module notes).

    Parameters
    ----------
    membership : array-like of shape (rows, columns)
        0..1 membership (or coverage) of one region.

    Returns
    -------
    float
        Pixels in the transition band per pixel of outline length; NaN without outline.

    Examples
    --------
    >>> ramp = np.tile(np.clip((np.arange(40) - 15.5) / 10, 0, 1), (200, 1))
    >>> round(edge_width(ramp), 1)
    8.0
    """
    m = np.asarray(membership, dtype=np.float64)
    length = _length(m)
    if length == 0.0:
        return math.nan
    return float(((m > 0.1) & (m < 0.9)).sum() / length)


def contour_deviation(truth, image) -> tuple[float, float]:
    """Mean and Hausdorff distance between the 0.5 outlines of two memberships, px.

    Parameters
    ----------
    truth, image : array-like of shape (rows, columns)
        Memberships (or coverages) 0..1.

    Returns
    -------
    mean, hausdorff : float
        Both directions pooled; ``(0, 0)`` when neither has an outline, ``(nan, inf)`` when
        only one has.
    """
    from scipy.spatial import cKDTree

    a, b = _pair(truth, image)
    pa, pb = _contour_points(a.astype(np.float64))[0], _contour_points(b.astype(np.float64))[0]
    if len(pa) == 0 and len(pb) == 0:
        return 0.0, 0.0
    if len(pa) == 0 or len(pb) == 0:
        return math.nan, math.inf
    d = np.concatenate([cKDTree(pa).query(pb)[0], cKDTree(pb).query(pa)[0]])
    return float(d.mean()), float(d.max())


def _neighbour_pairs(truth: np.ndarray, palette: np.ndarray) -> set[tuple[int, int]]:
    colours, inverse = _unique_colours(truth)
    nearest = np.linalg.norm(colours[None] - palette[:, None], axis=2).argmin(axis=0)
    label = nearest[inverse].reshape(truth.shape[:2])
    C = len(palette)
    seen = np.zeros(C * C, bool)
    for a, b in ((label[:, :-1], label[:, 1:]), (label[:-1], label[1:]),
                 (label[:-1, :-1], label[1:, 1:]), (label[:-1, 1:], label[1:, :-1])):
        seen[np.unique(np.minimum(a, b) * C + np.maximum(a, b))] = True
    pairs = {(i, i) for i in range(C)}
    pairs.update((int(k) // C, int(k) % C) for k in np.flatnonzero(seen))
    return pairs


def off_palette(image, palette, truth=None, *, tol: float = 8.0) -> float:
    """Share of pixels neither a palette colour nor a blend of two neighbouring ones.

    Parameters
    ----------
    image : array-like of shape (rows, columns, 3)
        RGB 0..255.
    palette : ndarray of shape (C, 3)
        Distinct colours.
    truth : array-like of shape (rows, columns, 3), optional
        Where two colours neighbour each other (pixels of nearest colours ``a`` and ``b``
        touching, diagonals included); any two colours when omitted.
    tol : float, default 8
        Largest distance from a colour or a blend segment, 0..255 RGB units.

    Returns
    -------
    float
        0..1.
    """
    pal = np.asarray(palette, dtype=np.float64)
    if truth is None:
        pairs = {(i, j) for i in range(len(pal)) for j in range(i, len(pal))}
    else:
        pairs = _neighbour_pairs(np.asarray(truth), pal)
    return _off(image, pal, pairs, tol)


def _off(image, pal: np.ndarray, pairs, tol: float) -> float:
    img, inverse = _unique_colours(np.asarray(image))
    best = np.full(len(img), np.inf)
    for i, j in pairs:
        a, ab = pal[i], pal[j] - pal[i]
        den = float(ab @ ab)
        t = np.zeros(len(img)) if den == 0 else np.clip((img - a) @ ab / den, 0.0, 1.0)
        best = np.minimum(best, np.linalg.norm(img - (a + t[:, None] * ab), axis=1))
    return float((best > tol)[inverse].mean())


class Reference:
    """What :func:`measure` needs of the truth, computed once for many images.

    Parameters
    ----------
    truth : array-like of shape (rows, columns, 3)
        uint8 RGB ground truth.
    palette : ndarray of shape (C, 3)
        The makeup's distinct colours (background included).
    """

    def __init__(self, truth, palette):
        from scipy.spatial import cKDTree

        self.truth = np.asarray(truth)
        if self.truth.ndim != 3 or self.truth.shape[2] != 3:
            raise InputError(f"truth: expected a (rows, columns, 3) image, got shape "
                             f"{self.truth.shape}")
        self.palette = np.asarray(palette, dtype=np.float64)
        self.pairs = _neighbour_pairs(self.truth, self.palette)
        self.off_palette = _off(self.truth, self.palette, self.pairs, 8.0)
        self.ambiguous = ambiguous_colours(self.palette)
        self.regions = []
        for k, m in enumerate(memberships(self.truth, self.palette)):
            if k in self.ambiguous:
                continue
            pts, length = _contour_points(m)
            if length > 0:
                self.regions.append((k, pts, cKDTree(pts), length, edge_width(m)))


def measure(truth, image, palette, reference: Reference | None = None
            ) -> tuple[dict[str, float], list[dict[str, float]]]:
    """Every metric of one image against the truth: overall and per colour region.

    Parameters
    ----------
    truth, image : array-like of shape (rows, columns, 3)
        uint8 RGB.
    palette : ndarray of shape (C, 3)
        The makeup's distinct colours (background included).
    reference : Reference, optional
        The truth's part, precomputed (the same truth and palette).

    Returns
    -------
    overall : dict
        ``psnr, ssim, flip, off_palette, off_palette_truth, edge_width, edge_width_truth,
        contour_mean, contour_hausdorff`` (edge width and contour mean weighted by outline
        length over the regions, Hausdorff the largest).
    regions : list of dict
        Per palette colour outlined in the truth: ``colour`` index, ``length`` (px),
        ``edge_width``, ``edge_width_truth``, ``contour_mean``, ``contour_hausdorff``.
    """
    from scipy.spatial import cKDTree

    a, b = _pair(truth, image)
    ref = reference if reference is not None else Reference(a, palette)
    mb = memberships(b, ref.palette)
    regions = []
    for k, pa, tree, length, width_truth in ref.regions:
        pb, _ = _contour_points(mb[k])
        if len(pb) == 0:
            mean, haus = math.nan, math.inf
        else:
            d = np.concatenate([tree.query(pb)[0], cKDTree(pb).query(pa)[0]])
            mean, haus = float(d.mean()), float(d.max())
        regions.append({"colour": k, "length": length, "edge_width": edge_width(mb[k]),
                        "edge_width_truth": width_truth, "contour_mean": mean,
                        "contour_hausdorff": haus})

    def weighted(key):
        vals = [(r[key], r["length"]) for r in regions if math.isfinite(r[key])]
        w = sum(v[1] for v in vals)
        return sum(v * n for v, n in vals) / w if w else math.nan

    overall = {
        "psnr": psnr(a, b),
        "ssim": ssim(a, b),
        "flip": flip(a, b),
        "off_palette": _off(b, ref.palette, ref.pairs, 8.0),
        "off_palette_truth": ref.off_palette,
        "edge_width": weighted("edge_width"),
        "edge_width_truth": weighted("edge_width_truth"),
        "contour_mean": weighted("contour_mean"),
        "contour_hausdorff": max((r["contour_hausdorff"] for r in regions), default=0.0),
    }
    return overall, regions
