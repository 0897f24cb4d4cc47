"""The reference rasteriser: patterns and makeups as antialiased numpy RGBA images.

This is the ground truth later comparisons (bitmap warps against vector deformation) are
measured against, so it is simple, exact about fill rules and deterministic:

1. Every sub-path is flattened by :func:`lianpu.flatten_cubics` within ``tol`` canvas units
   (by default a hundredth of a pixel: chords lie inside convex arcs, so a coarse tolerance
   visibly thins 4-px strokes).
2. The image is sampled on a regular ``ss x ss`` grid of points per pixel (sample centres at
   ``((c + (k + 1/2)/ss) / s, (r + (j + 1/2)/ss) / s)`` in canvas units, ``s`` px per unit).
   At every sample the **winding number** of each ``<path>``'s sub-paths is computed
   exactly, by scanline: each non-horizontal polyline edge adds its direction (+1 down,
   -1 up) where it crosses a sample row (half-open in y), and a running sum along the row
   gives the winding number. A sample is inside under ``nonzero`` when the winding number
   is not 0, under ``evenodd`` when it is odd; a pattern covers the union of its paths.
   (OpenCV's ``fillPoly`` cannot be used for this: it fills overlapping contours even-odd.)
3. A pixel's coverage is the fraction of its samples inside (area averaging), so edges are
   antialiased with ``ss**2`` levels (257 by default, ``ss = 16``); layers are composited
   with the "over" operator in sRGB, as SVG renderers do.

Accuracy: against a 32 x 32-sampled, 0.002-unit-tolerance rendering, the coverage IoU of the
thinnest bank layers (4 px strokes at 512 px) is >= 0.995 with the defaults; cairo at the
same size reaches about 0.988 (its 0.1 px flattening tolerance), which is why the tests
compare with cairo rendered at 4x and area-averaged.

Pixel ``(r, c)`` covers the canvas square ``[c/s, (c+1)/s) x [r/s, (r+1)/s)``, with
``s = size / 1000``; the image is ``round(1250 s)`` rows by ``size`` columns.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Iterator, Sequence

import cv2
import numpy as np

from lianpu._kernels import flatten_cubics
from lianpu._util.budget import MAX_LAYERS, MAX_PIXELS, check, check_layers, limit
from lianpu._util.validate import is_int
from lianpu.bank.colour import opaque_hex
from lianpu.bank.drawing import Drawing
from lianpu.bank.makeup import Makeup, as_drawing
from lianpu.bank.palette import parse_hex
from lianpu.bank.pattern import Pattern, Shape
from lianpu.bank.schema import CANVAS
from lianpu.errors import InputError

__all__ = [
    "MAX_SIZE",
    "check_raster_budget",
    "drawing_coverages",
    "composite",
    "encode_png",
    "image_shape",
    "layer_coverages",
    "rasterize_makeup",
    "rasterize_pattern",
    "shape_coverage",
]

_BAND_SAMPLES = 1 << 23  # samples per band of rows: bounds the memory of one pass
#: Widest raster accepted, px (as :meth:`lianpu.Lattice.inverse_map`).
MAX_SIZE = 32768
# Farthest a polyline point may lie from the view, in samples: beyond, row and column
# indices no longer fit the integer arithmetic of the scanline.
_MAX_OFFSET = 1e15


def image_shape(size: int, view: tuple[float, float, float, float] | None = None
                ) -> tuple[int, int]:
    """``(rows, columns)`` of a raster ``size`` px wide.

    Parameters
    ----------
    size : int
        Width, px, 1 to :data:`MAX_SIZE`.
    view : tuple of 4 floats, optional
        The canvas rectangle ``(x0, y0, width, height)`` the image shows; the whole canvas
        by default.

    Returns
    -------
    tuple of 2 ints
        ``(round(height * size / width), size)``: 1.25 ``size`` rows for the canvas.

    Raises
    ------
    InputError
        A size that is not an integer 1 to :data:`MAX_SIZE`, or a bad view.

    Examples
    --------
    >>> image_shape(512)
    (640, 512)
    """
    _size(size)
    _, _, w, h = _view(view)
    return (max(1, round(h * size / w)), int(size))


def _size(size) -> int:
    if not is_int(size) or not (
            1 <= size <= MAX_SIZE):
        raise InputError(f"size: expected a positive integer (px) up to {MAX_SIZE}, got "
                         f"{size!r}")
    return int(size)


def _view(view) -> tuple[float, float, float, float]:
    if view is None:
        return CANVAS
    v = tuple(float(x) for x in view)
    if len(v) != 4 or not all(math.isfinite(x) for x in v) or v[2] <= 0 or v[3] <= 0:
        raise InputError(f"view: expected (x0, y0, width, height) with width, height > 0, "
                         f"got {view!r}")
    return v


def _polylines(shape: Shape, tol: float) -> list[np.ndarray]:
    return [flatten_cubics(s, tol)[0] for s in shape.subpaths]


def shape_coverage(
    shapes: Iterable[tuple[Sequence[np.ndarray], str]],
    size: int,
    *,
    ss: int = 16,
    view: tuple[float, float, float, float] | None = None,
) -> np.ndarray:
    """Coverage of the union of filled polygon sets.

    Parameters
    ----------
    shapes : iterable of (list of ndarray of shape (P, 2), str)
        Each item is one fill: closed polylines in canvas units (the closing edge is
        implicit) and its fill rule, ``"nonzero"`` or ``"evenodd"``.
    size : int
        Image width, px.
    ss : int, default 16
        Samples per pixel along each axis.
    view : tuple of 4 floats, optional
        Canvas rectangle ``(x0, y0, width, height)`` the image shows; the whole canvas by
        default.

    Returns
    -------
    ndarray of shape (rows, size), float32
        Fraction of each pixel's samples inside, 0..1.
    """
    rows, cols = image_shape(size, view)
    vx, vy, vw, _ = _view(view)
    if not isinstance(ss, int) or not 1 <= ss <= 32:
        raise InputError(f"ss: expected an integer 1..32, got {ss!r}")
    out = np.zeros((rows, cols), np.float32)
    scale = size / vw * ss  # samples per canvas unit
    fills = []
    for polylines, rule in shapes:
        if rule not in ("nonzero", "evenodd"):
            raise InputError(f"fill rule: expected 'nonzero' or 'evenodd', got {rule!r}")
        edges = []
        for poly in polylines:
            p = (np.asarray(poly, dtype=np.float64) - (vx, vy)) * scale
            if p.ndim != 2 or p.shape[1] != 2:
                raise InputError(f"shapes: expected polylines of shape (P, 2), got "
                                 f"{p.shape}")
            bad = np.flatnonzero(~(np.abs(p) <= _MAX_OFFSET).all(axis=1))  # NaN, inf too
            if bad.size:
                got = np.asarray(poly, dtype=np.float64)[bad[0]].tolist()
                raise InputError(f"shapes: polyline point {bad[0]}: expected finite canvas "
                                 f"coordinates within {_MAX_OFFSET / scale:g} units of the "
                                 f"view, got {got}")
            if len(p) >= 2:
                edges.append(np.concatenate([p, np.roll(p, -1, axis=0)], axis=1))
        if edges:
            fills.append((np.concatenate(edges), rule == "evenodd"))
    if not fills:
        return out
    allpts = np.concatenate([e[:, [0, 1]] for e, _ in fills] + [e[:, [2, 3]] for e, _ in fills])
    # Pixel box touched (whole pixels, so bands align with the ss x ss blocks).
    c0 = max(0, math.floor(allpts[:, 0].min() / ss))
    c1 = min(cols, math.ceil(allpts[:, 0].max() / ss) + 1)
    r0 = max(0, math.floor(allpts[:, 1].min() / ss))
    r1 = min(rows, math.ceil(allpts[:, 1].max() / ss) + 1)
    if c0 >= c1 or r0 >= r1:
        return out
    width = (c1 - c0) * ss
    band_px = max(1, _BAND_SAMPLES // (width * ss * ss))
    prepared = []
    for e, evenodd in fills:
        x0, y0, x1, y1 = (e[:, 0] - c0 * ss, e[:, 1], e[:, 2] - c0 * ss, e[:, 3])
        keep = y0 != y1
        x0, y0, x1, y1 = x0[keep], y0[keep], x1[keep], y1[keep]
        ylo, yhi = np.minimum(y0, y1), np.maximum(y0, y1)
        # Sample rows k (centre k + 1/2) crossed: ylo <= k + 1/2 < yhi.
        lo = np.ceil(ylo - 0.5).astype(np.int64)
        hi = np.ceil(yhi - 0.5).astype(np.int64)
        direction = np.where(y1 > y0, 1, -1).astype(np.int16)
        slope = (x1 - x0) / (y1 - y0)
        prepared.append((x0, y0, lo, hi, direction, slope, evenodd))
    for pr in range(r0, r1, band_px):
        pr_end = min(r1, pr + band_px)
        s0, s1 = pr * ss, pr_end * ss
        inside = np.zeros((s1 - s0, width), bool)
        for x0, y0, lo, hi, direction, slope, evenodd in prepared:
            a = np.maximum(lo, s0)
            b = np.minimum(hi, s1)
            n = b - a
            sel = np.flatnonzero(n > 0)
            if sel.size == 0:
                continue
            counts = n[sel]
            idx = np.repeat(sel, counts)
            starts = np.cumsum(counts) - counts
            k = a[idx] + (np.arange(idx.size) - np.repeat(starts, counts))
            x = x0[idx] + (k + 0.5 - y0[idx]) * slope[idx]
            # Samples j with centre j + 1/2 > x lie right of the crossing.
            j = np.clip(np.ceil(x - 0.5), 0, width).astype(np.int64)
            diff = np.zeros((s1 - s0, width + 1), np.int16)
            np.add.at(diff, (k - s0, j), direction[idx])
            wind = np.cumsum(diff[:, :width], axis=1, dtype=np.int16)
            inside |= (wind & 1).astype(bool) if evenodd else wind != 0
        blocks = inside.reshape(pr_end - pr, ss, c1 - c0, ss).sum(axis=(1, 3), dtype=np.int32)
        out[pr:pr_end, c0:c1] = blocks / np.float32(ss * ss)
    return out


def _tol(size: int, tol: float | None) -> float:
    return 0.01 * CANVAS[2] / _size(size) if tol is None else float(tol)


def _pattern_fills(patterns: Iterable[Pattern], tol: float):
    return [(_polylines(shape, tol), shape.fill_rule) for p in patterns for shape in p.shapes]


def drawing_coverages(
    drawing: Drawing, size: int, *, tol: float | None = None, ss: int = 16,
    view: tuple[float, float, float, float] | None = None,
) -> Iterator[tuple[str, str, float, np.ndarray]]:
    """The coverage of every group of a drawing, before compositing, one at a time.

    A group whose shapes share fill and opacity (a makeup layer, its mirror image included)
    is one coverage, the union of its shapes; a group of differently painted shapes (an
    imported one) gives one coverage per shape.

    Parameters
    ----------
    drawing : Drawing
        Cubic shapes are flattened within ``tol``; polylines are drawn as they are.
    size : int
        Image width, px.
    tol : float, optional
        Flattening tolerance, canvas units; a hundredth of a pixel by default.
    ss : int, default 16
        Samples per pixel along each axis.
    view : tuple of 4 floats, optional
        Canvas rectangle ``(x0, y0, width, height)`` the image shows; the canvas by default.

    Yields
    ------
    tuple of (str, str, float, ndarray)
        ``(group id, "#rrggbb", opacity, coverage (rows, columns) float32)``.
    """
    t = _tol(size, tol) * _view(view)[2] / CANVAS[2]
    flat = drawing.polylines(t)
    lay = flat.layout
    members: dict[int, list[int]] = {}
    for k, g in enumerate(lay.shape_groups):
        members.setdefault(int(g), []).append(k)
    for g, shapes in members.items():
        gid = lay.groups[g].id
        paints = {(lay.fills[k], float(lay.opacities[k])) for k in shapes}
        batches = [shapes] if len(paints) == 1 else [[k] for k in shapes]
        for batch in batches:
            fills = [(flat.rings(k), lay.fill_rules[k]) for k in batch]
            k = batch[0]
            yield (gid, lay.fills[k], float(lay.opacities[k]),
                   shape_coverage(fills, size, ss=ss, view=view))


def layer_coverages(
    art: Makeup | Drawing, size: int, *, face: bool = True, tol: float | None = None,
    ss: int = 16
) -> list[tuple[str, str, np.ndarray]]:
    """The coverage of every layer of a makeup or drawing, before compositing.

    Parameters
    ----------
    art : Makeup or Drawing
        What to draw (:func:`as_drawing`).
    size : int
        Image width, px.
    face : bool, default True
        Include the face's groups (the skin first, hair and contour last).
    tol : float, optional
        Flattening tolerance, canvas units; a hundredth of a pixel by default.
    ss : int, default 16
        Samples per pixel along each axis.

    Returns
    -------
    list of (str, str, ndarray)
        ``(group id, "#rrggbb", coverage (rows, size) float32)`` in painting order, the
        opacity folded into the coverage; the ids are those of the SVG groups.
    """
    return [(gid, fill, cov if opacity == 1 else cov * np.float32(opacity))
            for gid, fill, opacity, cov in drawing_coverages(as_drawing(art, face=face), size,
                                                            tol=tol, ss=ss)]


def composite(
    layers: Iterable[tuple[str, np.ndarray]], shape: tuple[int, int],
    background: str | None = None,
) -> np.ndarray:
    """Paint coverages in colours, one over the other, into an RGBA image.

    Parameters
    ----------
    layers : iterable of (str, ndarray)
        ``("#rrggbb", coverage)`` pairs, bottom first.
    shape : tuple of 2 ints
        ``(rows, columns)``.
    background : str or tuple, optional
        An opaque colour under everything, in any form of :func:`lianpu.bank.colour.parse_colour`
        (``"white"``, ``"#fff"``, ``(255, 255, 255)``); transparent by default.

    Returns
    -------
    ndarray of shape (rows, columns, 4), uint8
        Straight (not premultiplied) RGBA.
    """
    rgb = np.zeros((*shape, 3))  # premultiplied
    alpha = np.zeros(shape)
    if background is not None:
        rgb[:] = np.array(parse_hex(opaque_hex(background, "background"))) / 255.0
        alpha[:] = 1.0
    for colour, cov in layers:
        # Only the layer's box: outside it the coverage is 0, where "over" leaves a pixel
        # exactly as it is (c * 0 + x * 1 == x), so skipping those pixels changes no bit.
        rows = np.flatnonzero(cov.any(axis=1))
        if rows.size == 0:
            continue
        cols = np.flatnonzero(cov.any(axis=0))
        box = (slice(rows[0], rows[-1] + 1), slice(cols[0], cols[-1] + 1))
        a = cov[box].astype(np.float64)
        c = np.array(parse_hex(colour)) / 255.0
        rgb[box] = c * a[..., None] + rgb[box] * (1.0 - a[..., None])
        alpha[box] = a + alpha[box] * (1.0 - a)
    if background is not None:
        straight = rgb  # alpha is exactly 1 everywhere: rgb / 1 == rgb
    else:
        with np.errstate(invalid="ignore", divide="ignore"):
            straight = np.where(alpha[..., None] > 0, rgb / alpha[..., None], 0.0)
    out = np.empty((*shape, 4), np.uint8)
    out[..., :3] = np.clip(np.rint(straight * 255.0), 0, 255)
    out[..., 3] = np.clip(np.rint(alpha * 255.0), 0, 255)
    return out


def rasterize_makeup(
    art: Makeup | Drawing, size: int = 512, *, face: bool = True,
    background: str | None = None, tol: float | None = None, ss: int = 16,
    view: tuple[float, float, float, float] | None = None, max_pixels: int = MAX_PIXELS,
    max_layers: int = MAX_LAYERS,
) -> np.ndarray:
    """A makeup, or any drawing, as an antialiased RGBA image.

    Parameters
    ----------
    art : Makeup or Drawing
        The neutral makeup, or a drawing (a deformed makeup from :func:`lianpu.express`).
    size : int, default 512
        Width, px (height ``round(1.25 size)`` for the canvas).
    face : bool, default True
        Paint the face (skin under the layers, hair and contour over them).
    background : str, optional
        Opaque ``#rrggbb`` behind the face; transparent by default.
    tol : float, optional
        Flattening tolerance of cubic shapes, canvas units; a hundredth of a pixel by default.
    ss : int, default 16
        Samples per pixel along each axis.
    view : tuple of 4 floats, optional
        Canvas rectangle ``(x0, y0, width, height)`` shown; the canvas by default.
    max_pixels : int, default :data:`lianpu._util.budget.MAX_PIXELS`
        Budget: a larger image is refused before any work.
    max_layers : int, default :data:`lianpu._util.budget.MAX_LAYERS`
        Budget: a drawing of more groups is refused before any work.

    Returns
    -------
    ndarray of shape (rows, size, 4), uint8
        Straight RGBA.

    Raises
    ------
    InputError
        A bad size, or an image or makeup over the budgets.
    """
    shape = image_shape(size, view)
    check(f"size {size} ({shape[1]} x {shape[0]} px)", shape[0] * shape[1],
          limit(max_pixels, "max_pixels"), "max_pixels", "pixels")
    check_layers(art, max_layers)  # a makeup's layers, or a drawing's groups
    drawing = as_drawing(art, face=face)
    # Composited as the groups come: one coverage at a time in memory, not one per group.
    covs = drawing_coverages(drawing, size, tol=tol, ss=ss, view=view)
    return composite(((fill, cov if opacity == 1 else cov * np.float32(opacity))
                      for _, fill, opacity, cov in covs), shape, background)


def check_raster_budget(makeup: Makeup | None, size: int, max_pixels: int = MAX_PIXELS,
                        max_layers: int = MAX_LAYERS) -> tuple[int, int]:
    """Refuse a raster of ``size`` px, or of a makeup, over the budgets; its shape.

    Parameters
    ----------
    makeup : Makeup or None
        The makeup to draw (its layers are counted), or None for pixels only.
    size : int
        Width, px.
    max_pixels, max_layers : int
        The budgets (:mod:`lianpu._util.budget`).

    Returns
    -------
    tuple of 2 ints
        ``(rows, columns)``.
    """
    rows, cols = image_shape(size)
    check(f"size {size} ({cols} x {rows} px)", rows * cols, limit(max_pixels, "max_pixels"),
          "max_pixels", "pixels")
    if makeup is not None:
        check_layers(makeup, max_layers)
    return rows, cols


def rasterize_pattern(
    pattern: Pattern, size: int = 512, *, colour: str = "#1a1a1a", mirror: bool = False,
    background: str | None = None, tol: float | None = None, ss: int = 16,
    view: tuple[float, float, float, float] | None = None,
) -> np.ndarray:
    """One pattern (and optionally its mirror image) as an RGBA image of the canvas.

    Parameters
    ----------
    pattern : Pattern
        The pattern.
    size : int, default 512
        Width, px.
    colour : str, default "#1a1a1a"
        Fill colour.
    mirror : bool, default False
        Add its mirror image.
    background : str, optional
        Opaque ``#rrggbb`` background; transparent by default.
    tol : float, optional
        Flattening tolerance, canvas units; a hundredth of a pixel by default.
    ss : int, default 16
        Samples per pixel along each axis.
    view : tuple of 4 floats, optional
        Canvas rectangle ``(x0, y0, width, height)`` the image shows; the whole canvas by
        default.

    Returns
    -------
    ndarray of shape (rows, size, 4), uint8
        Straight RGBA.
    """
    painted = [pattern, pattern.mirrored()] if mirror else [pattern]
    t = _tol(size, tol) * _view(view)[2] / CANVAS[2]
    cov = shape_coverage(_pattern_fills(painted, t), size, ss=ss, view=view)
    return composite([(colour, cov)], image_shape(size, view), background)


def encode_png(image: np.ndarray) -> bytes:
    """PNG bytes of an RGBA (or RGB) uint8 image.

    Parameters
    ----------
    image : ndarray of shape (rows, columns, 4 or 3), uint8
        The image, RGB(A) channel order.

    Returns
    -------
    bytes
        The PNG file.
    """
    image = np.asarray(image)
    if image.dtype != np.uint8 or image.ndim != 3 or image.shape[2] not in (3, 4):
        raise InputError(f"image: expected (rows, columns, 3 or 4) uint8, got {image.shape} "
                         f"{image.dtype}")
    code = cv2.COLOR_RGBA2BGRA if image.shape[2] == 4 else cv2.COLOR_RGB2BGR
    ok, png = cv2.imencode(".png", cv2.cvtColor(image, code))
    if not ok:  # pragma: no cover - OpenCV always encodes uint8
        raise RuntimeError("OpenCV could not encode the PNG")
    return png.tobytes()
