"""A makeup as the compiled rasteriser's arrays, flattened as :mod:`lianpu.raster` does.

The layers are those of :func:`lianpu.raster.layer_coverages`, in its painting order: the
face groups under the makeup, the makeup's layers (each the union of its patterns'
shapes), the face groups over it. Each shape is one fill, each of its sub-paths one ring.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

import lianpu
from lianpu.face import over, under
from lianpu.palette import parse_hex
from lianpu.raster import image_shape
from lianpu.schema import CANVAS


@dataclass
class Drawing:
    """The arguments of ``lianpu._core.rasterize`` for one makeup at one size."""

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


def _layers(makeup: lianpu.Makeup):
    """``("#rrggbb", shapes)`` per layer, painting order."""
    for _, _, colour, shapes in under(makeup):
        yield colour, shapes
    for i, layer in enumerate(makeup.layers):
        yield makeup.layer_colour(i), [s for p in layer.painted for s in p.shapes]
    for _, _, colour, shapes in over(makeup):
        yield colour, shapes


def makeup_drawing(makeup: lianpu.Makeup, size: int, tol: float | None = None) -> Drawing:
    """The drawing of a (deformed) makeup at ``size`` px wide.

    Parameters
    ----------
    makeup : Makeup
        The makeup, as :meth:`lianpu.MakeupRig.deform` gives it.
    size : int
        Image width, px.
    tol : float, optional
        Flattening tolerance, canvas units; a hundredth of a pixel by default, as
        :mod:`lianpu.raster`.

    Returns
    -------
    Drawing
    """
    scale = size / CANVAS[2]
    tol = 0.01 / scale if tol is None else tol
    rows, cols = image_shape(size)
    points, rings, fills, rules, layers, colours, hexes, layer_fills = \
        [], [0], [0], [], [0], [], [], []
    count = 0
    for colour, shapes in _layers(makeup):
        this = []
        for shape in shapes:
            px = []
            for sub in shape.subpaths:
                ring = lianpu.flatten_cubics(sub, tol)[0]
                points.append(ring)
                count += len(ring)
                rings.append(count)
                px.append(ring * scale)
            fills.append(len(rings) - 1)
            rules.append(shape.fill_rule)
            this.append((px, shape.fill_rule))
        layers.append(len(fills) - 1)
        colours.append([*(np.array(parse_hex(colour)) / 255.0), 1.0])
        hexes.append(colour)
        layer_fills.append(this)
    return Drawing(np.concatenate(points), np.array(rings), np.array(fills), rules,
                   np.array(layers), np.array(colours), hexes, scale, cols, rows, layer_fills)
