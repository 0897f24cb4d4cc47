"""Drawings as antialiased RGBA images: the ground truth every comparison is measured against.

Every picture lianpu makes goes through here: PNG renders, animation frames, the editor's
PNG, the bank sheet, and the ground truth and neutral raster of every comparison.

1. Cubic shapes are flattened by :func:`lianpu.flatten_cubics` within ``tol`` canvas units
   (by default a hundredth of a pixel: chords lie inside convex arcs, so a coarse tolerance
   visibly thins 4-px strokes); the rig's deformed polylines are drawn as they are.
2. Each pixel's coverage is the **exact area** of it inside each layer, under the layer's
   fill rules (``nonzero``, ``evenodd``), computed in the compiled core
   (:func:`lianpu._kernels.rasterize`): sparse scanline accumulation of signed area, work in
   proportion to the edge length plus the covered area, and the exact winding of every
   pixel where sub-paths overlap or cross inside it. All layers are composited there, in
   painting order, with the "over" operator in sRGB as SVG renderers do, in one call that
   releases the GIL (so frames render on several threads).
3. ``ss=`` an integer selects the NumPy twin instead (:mod:`lianpu._reference.raster`):
   ``ss x ss`` point samples per pixel, the winding number exact at each, composited in
   Python: the reference the compiled kernel is tested against.

Pixel ``(r, c)`` covers the canvas square ``[c/s, (c+1)/s) x [r/s, (r+1)/s)``, with
``s = size / 1000``; the image is ``round(1250 s)`` rows by ``size`` columns.
"""

from __future__ import annotations

import math
import weakref
from collections.abc import Iterable, Iterator, Sequence

import cv2
import numpy as np

from lianpu._kernels import rasterize
from lianpu._reference.raster import sampled_coverage
from lianpu._util.budget import MAX_LAYERS, MAX_PIXELS, check, check_layers, limit
from lianpu._util.validate import is_int
from lianpu.bank.colour import opaque_hex
from lianpu.bank.drawing import Drawing, Layout
from lianpu.bank.makeup import Makeup, as_drawing
from lianpu.bank.palette import parse_hex
from lianpu.bank.pattern import Pattern
from lianpu.bank.schema import CANVAS
from lianpu.errors import InputError

__all__ = [
    "MAX_SIZE",
    "check_raster_budget",
    "drawing_coverages",
    "kernel_layers",
    "composite",
    "encode_png",
    "image_shape",
    "layer_coverages",
    "rasterize_makeup",
    "rasterize_pattern",
    "shape_coverage",
]

#: Widest raster accepted, px (as :meth:`lianpu.Lattice.inverse_map`).
MAX_SIZE = 32768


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


def _kernel(points, rings, fills, rules, layers, colours, size: int, view, *,
            background=None, coverage: bool = False):
    """One call of the compiled rasteriser over ``view`` at ``size`` px wide."""
    rows, cols = image_shape(size, view)
    vx, vy, vw, _ = _view(view)
    scale = size / vw
    return rasterize(points, rings, fills, rules, layers, colours, scale,
                     (-vx * scale, -vy * scale), cols, rows, background=background,
                     coverage=coverage)


def _coverages(layers: Sequence[Sequence[tuple[Sequence[np.ndarray], str]]], size: int,
               view) -> np.ndarray:
    """Exact-area coverage ``(L, rows, cols)`` of layers, each a list of (rings, rule)."""
    points, rings, fills, rules, offsets = [], [0], [0], [], [0]
    count = 0
    for layer in layers:
        for polylines, rule in layer:
            for poly in polylines:
                poly = np.asarray(poly, dtype=np.float64).reshape(-1, 2)
                points.append(poly)
                count += len(poly)
                rings.append(count)
            fills.append(len(rings) - 1)
            rules.append(rule)
        offsets.append(len(fills) - 1)
    pts = np.concatenate(points) if points else np.zeros((0, 2))
    colours = np.ones((len(layers), 4))
    _, cov = _kernel(pts, rings, fills, rules, offsets, colours, size, view, coverage=True)
    return cov


def kernel_layers(drawing: Drawing) -> tuple[list[tuple[str, str, float]], np.ndarray]:
    """How a polyline drawing is painted by the compiled rasteriser: its layers.

    A group whose shapes share fill and opacity (a makeup layer, its mirror image included)
    is one layer, the union of its shapes; a group of differently painted shapes (an imported
    one) gives one layer per shape.

    Parameters
    ----------
    drawing : Drawing
        A polyline drawing.

    Returns
    -------
    layers : list of (str, str, float)
        ``(group id, "#rrggbb", opacity)`` per layer, painting order.
    layer_offsets : ndarray of shape (L + 1,), int64
        Shapes (the kernel's fills) ``layer_offsets[i]:layer_offsets[i + 1]`` of layer ``i``.
    """
    layers, offsets, _ = _paint(drawing.layout)
    return list(layers), offsets


# What the frames of one layout are painted with: (layers, layer offsets, straight RGBA
# colours), worked out once per layout rather than per frame (every frame of an animation
# shares its layout, and a layout never changes). Keyed by the layout object itself
# (layouts compare and hash by identity), and dropped with it.
_Paint = tuple[tuple[tuple[str, str, float], ...], np.ndarray, np.ndarray]
_PAINT: weakref.WeakKeyDictionary[Layout, _Paint] = weakref.WeakKeyDictionary()


def _paint(lay: Layout) -> _Paint:
    cached = _PAINT.get(lay)
    if cached is not None:
        return cached
    layers: list[tuple[str, str, float]] = []
    starts: list[int] = []
    for k in range(len(lay)):
        g = int(lay.shape_groups[k])
        key = (lay.groups[g].id, lay.fills[k], float(lay.opacities[k]))
        if not layers or layers[-1] != key or int(lay.shape_groups[k - 1]) != g:
            layers.append(key)
            starts.append(k)
    offsets = np.array([*starts, len(lay)], np.int64)
    colours = np.array([[*(np.array(parse_hex(c)) / 255.0), a] for _, c, a in layers]
                       ).reshape(-1, 4)
    for a in (offsets, colours):
        a.setflags(write=False)
    paint = _PAINT[lay] = (tuple(layers), offsets, colours)
    return paint


def _render(drawing: Drawing, size: int, view, tol, background=None, coverage=False):
    flat = drawing.polylines(_tol(size, tol) * _view(view)[2] / CANVAS[2])
    layers, offsets, colours = _paint(flat.layout)
    bg = None
    if background is not None:
        bg = np.array([*(np.array(parse_hex(opaque_hex(background, "background"))) / 255.0),
                       1.0])
    lay = flat.layout
    image, cov = _kernel(flat.points, lay.ring_starts, lay.shape_rings, list(lay.fill_rules),
                         offsets, colours, size, view, background=bg, coverage=coverage)
    return layers, image, cov


def shape_coverage(
    shapes: Iterable[tuple[Sequence[np.ndarray], str]],
    size: int,
    *,
    ss: int | None = None,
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
    ss : int, optional
        None: the exact area of each pixel inside (the compiled rasteriser); an integer 1..32:
        the fraction of ``ss x ss`` point samples inside (the NumPy twin,
        :func:`lianpu._reference.raster.sampled_coverage`).
    view : tuple of 4 floats, optional
        Canvas rectangle ``(x0, y0, width, height)`` the image shows; the whole canvas by
        default.

    Returns
    -------
    ndarray of shape (rows, size), float32
        Coverage of each pixel, 0..1.
    """
    rows, cols = image_shape(size, view)
    vx, vy, vw, _ = _view(view)
    if ss is not None and (not is_int(ss) or not 1 <= ss <= 32):
        raise InputError(f"ss: expected an integer 1..32 or None (exact area), got {ss!r}")
    shapes = list(shapes)
    for polylines, rule in shapes:
        if rule not in ("nonzero", "evenodd"):
            raise InputError(f"fill rule: expected 'nonzero' or 'evenodd', got {rule!r}")
        for poly in polylines:
            p = np.asarray(poly, dtype=np.float64)
            if p.ndim != 2 or p.shape[1] != 2:
                raise InputError(f"shapes: expected polylines of shape (P, 2), got {p.shape}")
            bad = np.flatnonzero(~np.isfinite(p).all(axis=1))
            if bad.size:
                raise InputError(f"shapes: polyline point {bad[0]}: expected finite canvas "
                                 f"coordinates, got {p[bad[0]].tolist()}")
    if ss is not None:
        try:
            return sampled_coverage(shapes, rows, cols, vx, vy, size / vw, ss)
        except ValueError as e:
            raise InputError(f"shapes: {e}") from None
    return _coverages([shapes], size, view)[0]


def _tol(size: int, tol: float | None) -> float:
    return 0.01 * CANVAS[2] / _size(size) if tol is None else float(tol)


def _pattern_fills(patterns: Iterable[Pattern], tol: float):
    return [(shape.flatten(tol), shape.fill_rule) for p in patterns for shape in p.shapes]


def drawing_coverages(
    drawing: Drawing, size: int, *, tol: float | None = None, ss: int | None = None,
    view: tuple[float, float, float, float] | None = None,
) -> Iterator[tuple[str, str, float, np.ndarray]]:
    """The coverage of every layer of a drawing, before compositing.

    A group whose shapes share fill and opacity (a makeup layer, its mirror image included)
    is one coverage, the union of its shapes; a group of differently painted shapes (an
    imported one) gives one coverage per shape (:func:`kernel_layers`).

    Parameters
    ----------
    drawing : Drawing
        Cubic shapes are flattened within ``tol``; polylines are drawn as they are.
    size : int
        Image width, px.
    tol : float, optional
        Flattening tolerance, canvas units; a hundredth of a pixel by default.
    ss : int, optional
        None: exact area (the compiled rasteriser, all layers in one call); an integer:
        ``ss x ss`` samples per pixel (the NumPy twin).
    view : tuple of 4 floats, optional
        Canvas rectangle ``(x0, y0, width, height)`` the image shows; the canvas by default.

    Yields
    ------
    tuple of (str, str, float, ndarray)
        ``(group id, "#rrggbb", opacity, coverage (rows, columns) float32)``.
    """
    if ss is None:
        layers, _, cov = _render(drawing, size, view, tol, coverage=True)
        for (gid, fill, opacity), c in zip(layers, cov, strict=True):
            yield gid, fill, opacity, c
        return
    flat = drawing.polylines(_tol(size, tol) * _view(view)[2] / CANVAS[2])
    layers, offsets = kernel_layers(flat)
    for (gid, fill, opacity), a, b in zip(layers, offsets[:-1], offsets[1:], strict=True):
        fills = [(flat.rings(k), flat.layout.fill_rules[k]) for k in range(a, b)]
        yield gid, fill, opacity, shape_coverage(fills, size, ss=ss, view=view)


def layer_coverages(
    art: Makeup | Drawing, size: int, *, face: bool = True, tol: float | None = None,
    ss: int | None = None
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
    ss : int, optional
        None: exact area (compiled); an integer: ``ss x ss`` samples (the NumPy twin).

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
    background: str | None = None, tol: float | None = None, ss: int | None = None,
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
    ss : int, optional
        None (default): every pixel's exact covered area, all layers composited in one call
        of the compiled rasteriser (:func:`lianpu._kernels.rasterize`, the GIL released); an
        integer 1..32: ``ss x ss`` point samples per pixel, composited in Python (the NumPy
        twin, :mod:`lianpu._reference.raster`).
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
    if ss is None:
        return _render(drawing, size, view, tol, background=background)[1]
    # The twin composites as the groups come: one coverage at a time in memory.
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
    background: str | None = None, tol: float | None = None, ss: int | None = None,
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
