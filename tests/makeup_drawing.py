"""A drawing as the compiled rasteriser's arguments, flattened as lianpu.render.raster does.

The layers are those of :func:`lianpu.render.raster.kernel_layers`, in painting order: each
group of the drawing whose shapes share their paint is one layer, the union of its shapes;
each shape is one fill, each of its rings one ring.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

import lianpu
from lianpu.bank.palette import parse_hex
from lianpu.bank.schema import CANVAS
from lianpu.render.raster import image_shape, kernel_layers


@dataclass
class KernelInput:
    """The arguments of ``lianpu._core.rasterize`` for one drawing at one size."""

    points: np.ndarray
    ring_offsets: np.ndarray
    fill_offsets: np.ndarray
    fill_rules: list[str]
    layer_offsets: np.ndarray
    colours: np.ndarray
    hex_colours: list[str]
    scale: float  # px per canvas unit
    width: int
    height: int
    #: Per layer, its fills as (rings in pixels, rule), for the Python truths.
    layer_fills: list[list[tuple[list[np.ndarray], str]]]

    def arguments(self) -> tuple:
        """Positional arguments for ``rasterize``, up to ``height``."""
        return (self.points, self.ring_offsets, self.fill_offsets, self.fill_rules,
                self.layer_offsets, self.colours, self.scale, (0.0, 0.0), self.width,
                self.height)


def makeup_drawing(art: lianpu.Makeup | lianpu.Drawing, size: int,
                   tol: float | None = None) -> KernelInput:
    """The kernel's input for a makeup or a (deformed) drawing at ``size`` px wide.

    Parameters
    ----------
    art : Makeup or Drawing
        A makeup, or a drawing (:meth:`lianpu.MakeupRig.drawing`).
    size : int
        Image width, px.
    tol : float, optional
        Flattening tolerance of cubic shapes, canvas units; a hundredth of a pixel by
        default, as :mod:`lianpu.render.raster`.

    Returns
    -------
    KernelInput
    """
    scale = size / CANVAS[2]
    tol = 0.01 / scale if tol is None else tol
    drawing = art.drawing() if isinstance(art, lianpu.Makeup) else art
    flat = drawing.polylines(tol)
    layers, offsets = kernel_layers(flat)
    lay = flat.layout
    rows, cols = image_shape(size)
    layer_fills = [[([r * scale for r in flat.rings(k)], lay.fill_rules[k])
                    for k in range(a, b)] for a, b in zip(offsets[:-1], offsets[1:], strict=True)]
    colours = np.array([[*(np.array(parse_hex(c)) / 255.0), a] for _, c, a in layers])
    return KernelInput(flat.points, lay.ring_starts, lay.shape_rings, list(lay.fill_rules),
                       offsets, colours, [c for _, c, _ in layers], scale, cols, rows,
                       layer_fills)
