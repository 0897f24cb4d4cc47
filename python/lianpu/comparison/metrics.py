"""Image metrics of a bitmap warp against the vector ground truth.

All images are ``(rows, columns, 3)`` uint8 RGB of the same shape; lengths are in pixels.

- :func:`psnr`, :func:`ssim`: scikit-image's ``peak_signal_noise_ratio`` and
  ``structural_similarity`` (data range 255; PSNR of identical images is ``inf``, SSIM 1;
  SSIM with its defaults: 7 x 7 uniform window, sample covariance, the 3 px border
  cropped, the mean over channels), the definitions a paper cites. :func:`measure`, which
  a sweep calls thousands of times, computes the same two numbers in float64 from exact
  window sums, three times faster, equal to scikit-image's to rounding (tested to 1e-12
  and 1e-9).
- :func:`flip`, :func:`flip_map`: NVIDIA's perceptual difference LDR-ꟻLIP (Andersson et al.,
  "FLIP: A Difference Evaluator for Alternating Images", HPG 2020), sRGB input, at its
  default viewing condition (67 pixels per degree: a 0.7 m wide 4K screen seen from 0.7 m):
  a map 0..1 per pixel, 0 where the images agree; :func:`flip` is its mean. Computed with
  separable filters (:mod:`lianpu.comparison.ldr_flip`, the truth's part once per
  :class:`Reference`); it agrees with NVIDIA's ``flip-evaluator`` package within 2e-3 per
  pixel and 2e-4 of the mean (tested).
- **Colour regions.** A makeup is painted in a few flat colours (its palette). The
  membership of a pixel in the region of palette colour ``c`` is
  ``clip(1 - |p - c| / d_c, 0, 1)`` with ``d_c`` the distance from ``c`` to the nearest
  other palette colour: a blend ``t c + (1 - t) n`` with that neighbour has membership
  ``t``, so the 0.5 level of the membership is the pattern outline, to sub-pixel accuracy.
  Regions stand for layers: layers of one colour that touch are one region, as they are to
  the eye, and so are colours within 40 units of each other (an off-white face on a white
  ground, two blacks; :func:`palette_members`): such a region's membership is measured
  from its nearest colour or blend of its colours, and ``d_c`` from its colours to the
  nearest colour of another region, so the merged colours' pixels belong to it wholly. A
  colour that is itself nearly a blend of two others (a dark red between black and red)
  has no outline recoverable from colour and is left out of the outline metrics
  (:func:`ambiguous_colours`).
- :func:`edge_width`: boundary sharpness, the 10-90 % transition width across an outline,
  measured as the number of pixels with membership in (0.1, 0.9) per pixel of outline
  length (a linear ramp ``w`` px wide gives ``0.8 w``; a box-filtered step about 0.8; a
  Gaussian blur of ``sigma`` 2.56 ``sigma``).
- :func:`contour_deviation`: the 0.5 level lines of the truth and the test membership
  (marching squares, :mod:`lianpu.comparison.marching`: the segments of scikit-image's
  ``find_contours``, not joined), each resampled every 0.25 px; the mean and the largest
  (Hausdorff) distance from every point of one to the other line itself (the exact
  distance to its nearest segment, :class:`lianpu._kernels.SegmentGrid`), both directions
  pooled. Identical lines are 0 apart; the sampling of the measured line leaves the
  Hausdorff distance at most 0.125 px short (distances are 1-Lipschitz along a line).
  Outline lengths (here and in :func:`edge_width`) are the summed segment lengths.
- :func:`off_palette`: palette fidelity, the share of pixels whose colour is neither a
  palette colour nor a blend of two colours that neighbour each other in the truth (within
  ``tol`` in 0..255 RGB units).
"""

from __future__ import annotations

import math

import numpy as np

from lianpu._kernels import SegmentGrid
from lianpu.bank.palette import parse_hex
from lianpu.comparison.ldr_flip import FlipImage, ldr_flip_map
from lianpu.comparison.marching import LevelLine, cell_segments, level_segments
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
    "palette_members",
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


#: SSIM's window side, px, and its constants ``(K1 L)^2``, ``(K2 L)^2`` for ``L = 255``
#: (Wang et al., "Image quality assessment: from error visibility to structural
#: similarity", IEEE TIP 2004, with K1 = 0.01, K2 = 0.03).
_SSIM_WIN = 7
_SSIM_C1 = (0.01 * 255.0) ** 2
_SSIM_C2 = (0.03 * 255.0) ** 2


def psnr(truth, image) -> float:
    """Peak signal-to-noise ratio, dB (``inf`` for identical images), by scikit-image.

    Parameters
    ----------
    truth, image : array-like of shape (rows, columns[, 3])
        uint8 images (data range 255).

    Returns
    -------
    float
        ``10 log10(255^2 / MSE)`` (``peak_signal_noise_ratio`` with ``data_range=255``).

    Examples
    --------
    >>> psnr(np.zeros((4, 4), np.uint8), np.zeros((4, 4), np.uint8))
    inf
    """
    a, b = _pair(truth, image)
    if np.array_equal(a, b):
        return math.inf  # scikit-image would divide by zero, with a warning
    from skimage.metrics import peak_signal_noise_ratio

    return float(peak_signal_noise_ratio(a, b, data_range=255))


def ssim(truth, image) -> float:
    """Structural similarity by scikit-image (7 x 7 uniform window, data range 255).

    Parameters
    ----------
    truth, image : array-like of shape (rows, columns[, 3])
        uint8 images, at least 7 px on a side.

    Returns
    -------
    float
        Mean SSIM (``structural_similarity``, the channel mean), 1 for identical images.
    """
    from skimage.metrics import structural_similarity

    a, b = _pair(truth, image)
    _check_ssim_size(a)
    return float(structural_similarity(a, b, data_range=255,
                                       channel_axis=2 if a.ndim == 3 else None))


def _check_ssim_size(a: np.ndarray) -> None:
    if min(a.shape[:2]) < _SSIM_WIN:
        raise InputError(f"image: expected at least 7 x 7 px for SSIM, got {a.shape[:2]}")


def _psnr_fast(a: np.ndarray, b: np.ndarray) -> float:
    """:func:`psnr` in NumPy: the MSE in float64, equal to scikit-image's to rounding."""
    diff = a.astype(np.float64) - b.astype(np.float64)
    mse = float(np.mean(diff * diff))
    if mse == 0.0:
        return math.inf
    return 10.0 * math.log10(255.0 * 255.0 / mse)


def _ssim_fast(a: np.ndarray, b: np.ndarray) -> float:
    """:func:`ssim` from exact window sums, equal to scikit-image's to rounding.

    Every 7 x 7 window lying wholly inside the image gives the SSIM of its means,
    sample variances and covariance (divided by 48, not 49); the result is the mean over
    those windows (scikit-image's ``structural_similarity`` crops the 3 px border whose
    windows reach outside), averaged over the channels. The window sums of the
    whole-number pixel values (and their products) are exact in float64. ``a`` and ``b``
    are checked images of one shape, at least 7 px on a side.
    """
    if a.ndim == 2:
        a, b = a[..., None], b[..., None]
    x, y = a.astype(np.float64), b.astype(np.float64)
    n = float(_SSIM_WIN * _SSIM_WIN)
    sx, sy = _window_sums(x), _window_sums(y)
    # Only sum x^2 + y^2 is needed of the squares (the variances appear as vx + vy).
    sq, sxy = _window_sums(x * x + y * y), _window_sums(x * y)
    p, q = sx * sy, sx * sx + sy * sy
    # With means u = s / n and sample (co)variances v = (sum ab - s_a s_b / n) / (n - 1):
    # SSIM = (2 ux uy + C1)(2 vxy + C2) / ((ux^2 + uy^2 + C1)(vx + vy + C2)).
    num = (p * (2.0 / (n * n)) + _SSIM_C1) * ((sxy - p / n) * (2.0 / (n - 1)) + _SSIM_C2)
    den = (q * (1.0 / (n * n)) + _SSIM_C1) * ((sq - q / n) * (1.0 / (n - 1)) + _SSIM_C2)
    return float(np.mean((num / den).mean(axis=(0, 1), dtype=np.float64)))


def _window_sums(values: np.ndarray) -> np.ndarray:
    """Sums over every 7 x 7 window inside ``(rows, columns, channels)`` float64 values.

    OpenCV's box filter keeps running sums; of whole numbers below 2^53 they are exact, so
    the windows inside the image (the border mode never reaches them) are exact too.
    """
    import cv2

    h = _SSIM_WIN // 2
    out = cv2.boxFilter(values, -1, (_SSIM_WIN, _SSIM_WIN), normalize=False,
                        borderType=cv2.BORDER_REFLECT)
    return out.reshape(values.shape)[h:-h, h:-h]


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
    _check_rgb8(a, b)
    return _flip_map(a, b)


def _check_rgb8(truth: np.ndarray, image: np.ndarray) -> None:
    for n, x in (("truth", truth), ("image", image)):
        if x.ndim != 3 or x.shape[2] != 3 or x.dtype != np.uint8:
            raise InputError(f"{n}: expected a (rows, columns, 3) uint8 image, got shape "
                             f"{x.shape} {x.dtype}")


def _flip_map(truth, image) -> np.ndarray:
    """:func:`flip_map` of checked images; ``truth`` may be its :class:`FlipImage`."""
    return ldr_flip_map(truth, image).astype(np.float32, copy=False)


def _flip(truth, image) -> float:
    return float(_flip_map(truth, image).mean(dtype=np.float64))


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


def _groups(colours, merge: float) -> list[list[tuple[int, int, int]]]:
    """The colours in order, each joining the first earlier group within ``merge``."""
    groups: list[list[tuple[int, int, int]]] = []
    for c in colours:
        rgb = parse_hex(c)
        home = next((g for g in groups if math.dist(rgb, g[0]) <= merge), None)
        if home is None:
            groups.append([rgb])
        elif rgb not in home:
            home.append(rgb)
    return groups


def palette_members(colours, *, merge: float = 40.0) -> list[np.ndarray]:
    """Every colour of each :func:`palette_rgb` entry's region, ``(k, 3)`` float64 each.

    A colour merged into an earlier one is part of that region: its pixels, and blends of
    it with the region's other colours, have membership 1 in the region (not the partial
    membership their distance from the region's first colour would give), and they are
    palette colours, not off-palette ones.

    Parameters
    ----------
    colours : iterable of str
        ``"#rrggbb"`` colours, repeats allowed.
    merge : float, default 40
        As :func:`palette_rgb`.

    Returns
    -------
    list of ndarray
        One ``(k, 3)`` array per palette entry, its first row the entry itself.

    Examples
    --------
    >>> [len(m) for m in palette_members(["#000000", "#0a0a0a", "#ffffff"])]
    [2, 1]
    """
    return [np.asarray(g, dtype=np.float64) for g in _groups(colours, merge)]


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
    out = [g[0] for g in _groups(colours, merge)]
    if len(out) < 2:
        raise InputError(f"colours: expected at least two distinct colours, got {out}")
    return np.asarray(out, dtype=np.float64)


def memberships(image, palette, members=None) -> np.ndarray:
    """Soft membership of every pixel in every palette colour's region (module notes).

    Parameters
    ----------
    image : array-like of shape (rows, columns, 3)
        RGB 0..255.
    palette : ndarray of shape (C, 3)
        Distinct colours.
    members : list of ndarray, optional
        Every colour of each entry's region (:func:`palette_members`); each entry alone
        by default.

    Returns
    -------
    ndarray of shape (C, rows, columns), float64
        0..1.
    """
    img = np.asarray(image)
    return _memberships(img.shape[:2], *_unique_colours(img),
                        _members(np.asarray(palette, np.float64), members))


def _members(pal: np.ndarray, members) -> list[np.ndarray]:
    if members is None:
        return [c[None] for c in pal]
    if len(members) != len(pal):
        raise InputError(f"members: expected one array per palette colour ({len(pal)}), "
                         f"got {len(members)}")
    groups = [np.asarray(m, dtype=np.float64).reshape(-1, 3) for m in members]
    for k, (c, g) in enumerate(zip(pal, groups, strict=True)):
        if len(g) == 0 or not np.array_equal(g[0], c):
            # palette and members are two views of one grouping (palette_members)
            raise InputError(f"members[{k}]: expected its first colour to be palette[{k}] "
                             f"{c.tolist()}, got {g[:1].tolist()}")
    return groups


def _distance_to_group(colours: np.ndarray, group: np.ndarray) -> np.ndarray:
    """Distance of each colour ``(U, 3)`` to a region's colours and the blends among them."""
    dist = np.linalg.norm(colours[:, None] - group[None], axis=2).min(axis=1)
    for i in range(len(group)):
        for j in range(i + 1, len(group)):
            a, ab = group[i], group[j] - group[i]
            t = np.clip((colours - a) @ ab / float(ab @ ab), 0.0, 1.0)
            dist = np.minimum(dist, np.linalg.norm(colours - (a + t[:, None] * ab), axis=1))
    return dist


def _membership_table(colours: np.ndarray, groups: list[np.ndarray]) -> np.ndarray:
    """Membership ``(C, U)`` of each distinct colour ``(U, 3)`` in each region."""
    # d_c: from the region's colours to the nearest colour of another region
    d = [min(float(np.linalg.norm(g[:, None] - h[None], axis=2).min())
             for h in groups if h is not g) for g in groups]
    return np.stack([np.clip(1.0 - _distance_to_group(colours, g) / dc, 0.0, 1.0)
                     for g, dc in zip(groups, d, strict=True)])


def _memberships(shape, colours: np.ndarray, inverse: np.ndarray, groups: list[np.ndarray]
                 ) -> np.ndarray:
    """:func:`memberships` of an image of ``shape`` given as its distinct colours."""
    m = _membership_table(colours, groups)
    return m[:, inverse].reshape((len(groups),) + tuple(shape))


def _bands(table: np.ndarray, inverse: np.ndarray) -> np.ndarray:
    """Pixels of membership in (0.1, 0.9) per region ``(C,)``, from the colours' table."""
    pixels = np.bincount(inverse, minlength=table.shape[1])
    return (((table > 0.1) & (table < 0.9)) * pixels).sum(axis=1)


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


def _outline(m: np.ndarray) -> tuple[LevelLine, np.ndarray]:
    """The 0.5 outline of ``m`` and its points every <= 0.25 px."""
    line = level_segments(m)
    return line, line.points(_STEP)


class _Cells:
    """The cells of an image (2 x 2 pixels) whose pixels are not all one colour.

    A membership is a function of the colour, so only these cells can hold a region's
    outline: each region's level line is computed there alone, from its memberships of the
    distinct colours (:func:`lianpu.comparison.marching.cell_segments`), without a
    membership image.
    """

    def __init__(self, inverse: np.ndarray, shape):
        idx = inverse.reshape(shape)
        a, b, c, d = idx[:-1, :-1], idx[:-1, 1:], idx[1:, :-1], idx[1:, 1:]
        self.r, self.c = np.nonzero((a != b) | (a != c) | (a != d))
        self.corners = np.stack([a[self.r, self.c], b[self.r, self.c], c[self.r, self.c],
                                 d[self.r, self.c]], axis=1)
        self.shape = tuple(shape)

    def outline(self, membership: np.ndarray) -> tuple[LevelLine, np.ndarray]:
        """:func:`_outline` of the image whose colours have ``membership`` ``(U,)``."""
        line = cell_segments(self.r, self.c, membership[self.corners], self.shape)
        return line, line.points(_STEP)


def _deviation(pa: np.ndarray, a: LevelLine | SegmentGrid, pb: np.ndarray,
               b: LevelLine | SegmentGrid) -> tuple[float, float]:
    """Mean and largest exact distance of the points of each line to the other, pooled, px."""
    grids = [x if isinstance(x, SegmentGrid) else SegmentGrid(x.starts, x.ends) for x in (a, b)]
    d = np.concatenate([grids[0].distances(pb), grids[1].distances(pa)])
    return float(d.mean()), float(d.max())


def _edge_width(band: float, length: float) -> float:
    """:func:`edge_width` of a region of ``band`` transition pixels and known outline length."""
    if length == 0.0:
        return math.nan
    return float(band / length)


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
    return _edge_width(float(np.count_nonzero((m > 0.1) & (m < 0.9))), level_segments(m).length)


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
    a, b = _pair(truth, image)
    (la, pa), (lb, pb) = _outline(a.astype(np.float64)), _outline(b.astype(np.float64))
    if len(la.starts) == 0 and len(lb.starts) == 0:
        return 0.0, 0.0
    if len(la.starts) == 0 or len(lb.starts) == 0:
        return math.nan, math.inf
    return _deviation(pa, la, pb, lb)


def _neighbour_pairs(truth: np.ndarray, palette: np.ndarray, unique=None
                     ) -> set[tuple[int, int]]:
    colours, inverse = _unique_colours(truth) if unique is None else unique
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
    return _off_colours(*_unique_colours(np.asarray(image)), pal, pairs, tol)


def _off_colours(img: np.ndarray, inverse: np.ndarray, pal: np.ndarray, pairs, tol: float
                 ) -> float:
    """:func:`off_palette` of an image given as its distinct colours and their indices."""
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
    members : list of ndarray, optional
        Every colour of each palette entry's region (:func:`palette_members`): merged
        colours count as their region's in the memberships, and as palette colours in the
        palette fidelity. Each entry alone by default.

    Attributes
    ----------
    flip_image : FlipImage
        The truth's part of ꟻLIP, computed on first use (a sweep that measures no ꟻLIP
        never pays for it).
    """

    def __init__(self, truth, palette, members=None):
        self.truth = np.asarray(truth)
        if self.truth.ndim != 3 or self.truth.shape[2] != 3:
            raise InputError(f"truth: expected a (rows, columns, 3) image, got shape "
                             f"{self.truth.shape}")
        self.palette = np.asarray(palette, dtype=np.float64)
        self.members = _members(self.palette, members)
        # Palette fidelity over every colour drawn, merged ones included.
        self.colours = np.concatenate(self.members)
        unique = _unique_colours(self.truth)
        self.pairs = _neighbour_pairs(self.truth, self.colours, unique)
        self.off_palette = _off_colours(*unique, self.colours, self.pairs, 8.0)
        self.ambiguous = ambiguous_colours(self.palette)
        self.regions = []
        table = _membership_table(unique[0], self.members)
        bands = _bands(table, unique[1])
        cells = _Cells(unique[1], self.truth.shape[:2])
        for k in range(len(self.members)):
            if k in self.ambiguous:
                continue
            line, pts = cells.outline(table[k])
            if len(line.starts):
                length = line.length
                self.regions.append((k, pts, SegmentGrid(line.starts, line.ends), length,
                                     _edge_width(bands[k], length)))
        self._flip_image: FlipImage | None = None

    @property
    def flip_image(self) -> FlipImage:
        """The truth's part of ꟻLIP (:class:`~lianpu.comparison.ldr_flip.FlipImage`)."""
        if self._flip_image is None:
            self._flip_image = FlipImage(self.truth)
        return self._flip_image


def measure(truth, image, palette, reference: Reference | None = None, *, flip: bool = True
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
    flip : bool, default True
        Measure ꟻLIP; when False its ``"flip"`` is NaN and the truth's ꟻLIP part
        (:attr:`Reference.flip_image`) is not built.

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
    a, b = _pair(truth, image)
    _check_ssim_size(a)
    if flip:
        _check_rgb8(a, b)
    ref = reference if reference is not None else Reference(a, palette)
    unique = _unique_colours(b)  # shared by the memberships and the palette fidelity
    table = _membership_table(unique[0], ref.members)
    bands = _bands(table, unique[1])
    cells = _Cells(unique[1], b.shape[:2])
    regions = []
    for k, pa, grid, length, width_truth in ref.regions:
        line, pb = cells.outline(table[k])
        if len(line.starts) == 0:
            mean, haus, width = math.nan, math.inf, math.nan
        else:
            mean, haus = _deviation(pa, grid, pb, line)
            width = _edge_width(bands[k], line.length)
        regions.append({"colour": k, "length": length, "edge_width": width,
                        "edge_width_truth": width_truth, "contour_mean": mean,
                        "contour_hausdorff": haus})

    def weighted(key):
        vals = [(r[key], r["length"]) for r in regions if math.isfinite(r[key])]
        w = sum(v[1] for v in vals)
        return sum(v * n for v, n in vals) / w if w else math.nan

    overall = {
        "psnr": _psnr_fast(a, b),
        "ssim": _ssim_fast(a, b),
        "flip": _flip(ref.flip_image, b) if flip else math.nan,
        "off_palette": _off_colours(*unique, ref.colours, ref.pairs, 8.0),
        "off_palette_truth": ref.off_palette,
        "edge_width": weighted("edge_width"),
        "edge_width_truth": weighted("edge_width_truth"),
        "contour_mean": weighted("contour_mean"),
        "contour_hausdorff": max((r["contour_hausdorff"] for r in regions), default=0.0),
    }
    return overall, regions
