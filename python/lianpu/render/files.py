"""Rendering, in one place: SVG documents, rasters, figures and contact sheets.

The work is done in :mod:`lianpu.bank.svgwrite` (layered SVG), :mod:`lianpu.render.raster` (the
exact-area rasteriser, ground truth for comparisons) and :mod:`lianpu.render.plot` (matplotlib);
this module re-exports them and adds :func:`contact_sheet` (every pattern and every makeup
of a bank on one image) and :func:`write_render` (a makeup to an ``.svg`` or ``.png``
file, never overwriting silently).
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path

import cv2
import numpy as np

from lianpu._util.budget import MAX_LAYERS, MAX_PIXELS, check, limit
from lianpu._util.files import write_atomic
from lianpu._util.progress import bar
from lianpu.bank.drawing import Drawing
from lianpu.bank.makeup import Makeup
from lianpu.bank.pattern import Pattern
from lianpu.bank.svgwrite import pattern_svg
from lianpu.errors import InputError
from lianpu.render.curves import check_curves
from lianpu.render.labels import draw_label, draw_lines, label_height, text_width
from lianpu.render.plot import plot
from lianpu.render.raster import (
    composite,
    encode_png,
    image_shape,
    layer_coverages,
    rasterize_makeup,
    rasterize_pattern,
    shape_coverage,
)
from lianpu.render.svg import makeup_svg
from lianpu.rig.express import DEFAULT_TOL

__all__ = [
    "composite",
    "contact_sheet",
    "encode_png",
    "image_shape",
    "layer_coverages",
    "makeup_svg",
    "pattern_svg",
    "plot",
    "rasterize_makeup",
    "rasterize_pattern",
    "shape_coverage",
    "SHEET_BACKGROUND",
    "write_render",
]

#: Behind every tile of a contact sheet (the gallery, the expression sheets, the bank
#: check): a mid-tone warm grey, so that white faces (曹操, 司马懿) and black ones (包拯,
#: 张飞) both stand off it.
SHEET_BACKGROUND = "#8d8a84"
_GRID = (112, 109, 104)  # tile borders, a shade darker than the ground


def _pattern_tile(p: Pattern, cell: int) -> np.ndarray:
    x0, y0, x1, y1 = p.bounds
    cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
    half = 0.55 * max(x1 - x0, (y1 - y0) / 1.25, 20.0)
    view = (cx - half, cy - 1.25 * half, 2 * half, 2.5 * half)
    img = rasterize_pattern(p, cell, view=view, background=SHEET_BACKGROUND)
    return np.ascontiguousarray(img[..., :3])


def contact_sheet(
    patterns: Sequence[Pattern], makeups: Sequence[Makeup | Drawing] = (), *, cell: int = 128,
    columns: int = 8, max_pixels: int = MAX_PIXELS, progress: bool | None = None,
    column_labels: Sequence[str] | None = None, row_labels: Sequence[str] | None = None,
    view: tuple[float, float, float, float] | None = None,
) -> np.ndarray:
    """One RGB image with every pattern (zoomed to its box) and every makeup, labelled.

    Parameters
    ----------
    patterns : sequence of Pattern
        Drawn first, each zoomed to its bounding box, labelled with its Chinese name and id.
    makeups : sequence of Makeup or Drawing, default ()
        Makeups, or drawings of them (deformed ones from :func:`lianpu.express`), drawn
        after, whole canvas, labelled with their Chinese and English names. Without a
        CJK font (:func:`lianpu.render.labels.cjk_font`) labels are the ASCII ids.
    cell : int, default 128
        Tile width, px (tiles are 1.25 as tall).
    columns : int, default 8
        Tiles per row.
    max_pixels : int, default :data:`lianpu._util.budget.MAX_PIXELS`
        Budget: a larger sheet is refused before any tile is drawn.
    progress : bool, optional
        A progress bar of the tiles drawn: by default on a terminal or in Jupyter when
        tqdm (``lianpu[progress]``) is installed, never into a file or pipe.
    column_labels : sequence of str, optional
        A heading over each column (Chinese allowed, as the tile labels), on a band above
        the first row; at most ``columns`` of them.
    row_labels : sequence of str, optional
        A heading left of each row, drawn as the column headings; a newline breaks a
        heading into lines, centred on a band as wide as the widest line; at most one per
        row.
    view : tuple of 4 floats, optional
        The canvas rectangle ``(x0, y0, width, height)`` every makeup tile shows (canvas
        units; the whole canvas by default); tiles are ``cell * height / width`` px tall.
        Only for sheets of makeups (pattern tiles are zoomed to each pattern).

    Returns
    -------
    ndarray of shape (rows, width, 3), uint8
        The sheet: ``columns * cell`` px wide, plus the row headings' band when
        ``row_labels`` is given; its first rows the column headings' band when
        ``column_labels`` is given.

    Raises
    ------
    InputError
        A bad cell size, too many headings, or a sheet over the budget.
    """
    if column_labels is not None and len(column_labels) > columns:
        raise InputError(f"column_labels: expected at most {columns} (columns), got "
                         f"{len(column_labels)}")
    tiles_n = max(1, len(patterns) + len(makeups))
    if row_labels is not None and len(row_labels) > -(-tiles_n // columns):
        raise InputError(f"row_labels: expected at most {-(-tiles_n // columns)} (rows of "
                         f"{tiles_n} tiles in {columns} columns), got {len(row_labels)}")
    if view is not None and len(patterns):
        raise InputError("view: applies to makeup tiles only; expected no patterns with it, "
                         f"got {len(patterns)}")
    rows_px, _ = image_shape(cell, view)
    sheet_px = -(-tiles_n // columns) * rows_px * columns * cell
    check(f"cell {cell} ({tiles_n} tiles of {cell} x {rows_px} px)", sheet_px,
          limit(max_pixels, "max_pixels"), "max_pixels", "pixels")
    tiles = []
    with bar(len(patterns) + len(makeups), "contact sheet", progress, unit="tile") as counter:
        for p in patterns:
            t = _pattern_tile(p, cell)
            draw_label(t, f"{p.name_zh} {p.id}", p.id)
            tiles.append(t)
            counter.update()
        for m in makeups:
            t = rasterize_makeup(m, cell, view=view, background=SHEET_BACKGROUND)[..., :3]
            t = np.ascontiguousarray(t)
            ascii_id = m.id if isinstance(m, Makeup) else dict(m.attrs).get("data-makeup", "")
            draw_label(t, m.title, ascii_id)
            tiles.append(t)
            counter.update()
    n = max(1, len(tiles))
    grid_rows = -(-n // columns)
    sheet = np.full((grid_rows * rows_px, columns * cell, 3), _GRID, np.uint8)
    for k, t in enumerate(tiles):
        r, c = divmod(k, columns)
        sheet[r * rows_px:(r + 1) * rows_px, c * cell:(c + 1) * cell] = t
        cv2.rectangle(sheet, (c * cell, r * rows_px), ((c + 1) * cell - 1, (r + 1) * rows_px - 1),
                      _GRID, 1)
    px = label_height(cell) - 6  # the tile labels' size, for every heading
    if row_labels is not None:
        lines = [str(text).split("\n") for text in row_labels]
        width = max([2 * label_height(cell)]
                    + [text_width(s, px) + 16 for ls in lines for s in ls])
        band = np.full((sheet.shape[0], width, 3), _GRID, np.uint8)
        for r, ls in enumerate(lines):
            box = np.ascontiguousarray(band[r * rows_px:(r + 1) * rows_px])
            draw_lines(box, ls, px)
            band[r * rows_px:(r + 1) * rows_px] = box
        sheet = np.concatenate([band, sheet], axis=1)
    if column_labels is not None:
        left = sheet.shape[1] - columns * cell  # the row headings' band, if any
        heading = np.full((label_height(cell), sheet.shape[1], 3), _GRID, np.uint8)
        for c, text in enumerate(column_labels):
            x = left + c * cell
            box = np.ascontiguousarray(heading[:, x:x + cell])  # OpenCV draws in
            draw_label(box, str(text))                          # contiguous arrays
            heading[:, x:x + cell] = box
        sheet = np.concatenate([heading, sheet])
    return sheet


def write_render(makeup: Makeup | Drawing, path: str | os.PathLike, *, size: int = 512,
                 overwrite: bool = True, max_pixels: int = MAX_PIXELS,
                 max_layers: int = MAX_LAYERS, curves: str = "cubic",
                 tol: float = DEFAULT_TOL) -> Path:
    """Write a makeup as ``.svg`` (layered vector) or ``.png`` (reference raster).

    Parameters
    ----------
    makeup : Makeup or Drawing
        The makeup, or a drawing (a deformed makeup from :func:`lianpu.express`).
    path : path-like
        Destination; the suffix chooses the format.
    size : int, default 512
        Width in px (1 to :data:`lianpu.render.raster.MAX_SIZE`): the PNG's size, or the SVG's
        ``width`` attribute.
    overwrite : bool, default True
        Replace an existing file, atomically (a reader sees the old file or the new one,
        never a torn one); False refuses an existing file.
    max_pixels, max_layers : int
        Budgets of a PNG (:func:`lianpu.render.raster.rasterize_makeup`), checked before any work.
    curves : {"cubic", "polyline"}, default "cubic"
        What an SVG's paths are written as (:func:`lianpu.render.svg.makeup_svg`): a
        deformed makeup's polylines re-fitted as cubics within ``tol``, or polylines.
    tol : float, default 0.1
        Canvas units, for the re-fit (or the flattening of cubic art into polylines).

    Returns
    -------
    Path
        The file written (atomically, by :func:`lianpu._util.files.write_atomic`).

    Raises
    ------
    InputError
        A suffix other than ``.svg``/``.png``, a bad size or ``curves``, an existing file
        without ``overwrite``, or a PNG over the budgets.
    WriteError
        The file cannot be written.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    image_shape(size)  # a positive integer up to raster.MAX_SIZE, for the SVG too
    check_curves(curves)
    if suffix == ".svg":
        data: bytes | str = makeup_svg(makeup, width=size, curves=curves, tol=tol)
    elif suffix == ".png":
        data = encode_png(rasterize_makeup(makeup, size, max_pixels=max_pixels,
                                           max_layers=max_layers))
    else:
        raise InputError(f"{path}: expected a .svg or .png file name, got suffix {suffix!r}")
    return write_atomic(path, data, overwrite=overwrite)
