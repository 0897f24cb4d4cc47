"""SVG export: one SMIL-animated document over the drawings' shared layout.

``.svg``: SMIL animation, one ``<path>`` per pattern shape (and the face outline) with
``<animate attributeName="d" values="..." keyTimes="..." dur="..." calcMode="linear"
repeatCount="indefinite">``; every frame's path data has the same commands and vertex
count (the rig's polylines have a fixed vertex count per piece), so browsers interpolate
between the stored frames. Shapes that do not move get no ``<animate>``. Coordinates are
written with ``precision`` decimals (default 1: a tenth of a canvas unit) and every
``stride``-th frame (the last always), which bounds the file size; the loop lasts
``(F - 1) / fps`` seconds.
"""

from __future__ import annotations

import typing

from lianpu._util import budget as _budget
from lianpu._util.budget import MAX_PIXELS
from lianpu._util.validate import is_int
from lianpu.animate.outputs import DEFAULT_SIZE, check_background
from lianpu.bank.schema import CANVAS
from lianpu.bank.svgpath import number
from lianpu.bank.svgwrite import drawing_groups, drawing_root, path_element, shape_path_data
from lianpu.errors import InputError

if typing.TYPE_CHECKING:
    from lianpu.animate.clip import Animation


def animation_svg(anim: Animation, *, size: int | None = DEFAULT_SIZE,
                  background: str | None = None, stride: int = 1, precision: int = 1,
                  max_pixels: int = MAX_PIXELS) -> str:
    """The body of :meth:`Animation.svg` (its documentation)."""
    if not is_int(stride) or stride < 1:
        raise InputError(f"stride: expected an integer >= 1, got {stride!r}")
    if not is_int(precision) \
            or not 0 <= precision <= 6:
        raise InputError(f"precision: expected an integer 0..6 (decimal places), got "
                         f"{precision!r}")
    if size is not None and (not is_int(size)
                             or size < 1):
        raise InputError(f"size: expected a positive integer (px) or None, got {size!r}")
    background = check_background(background)
    keep = list(range(0, len(anim), stride))
    if keep[-1] != len(anim) - 1:
        keep.append(len(anim) - 1)
    _budget.check(f"{len(keep)} stored frames of {anim.rig.rig.size} vertices (raise "
                  "stride to store fewer)", len(keep) * anim.rig.rig.size,
                  _budget.limit(max_pixels, "max_pixels"), "max_pixels", "vertices")
    # Every kept frame is the same layout with other points, so each <path> keeps its
    # commands and SMIL interpolates them (the same ids and titles as a still document).
    drawings = [anim.drawing(k) for k in keep]
    span = keep[-1] - keep[0]
    key_times = ";".join(number(k / span if span else 0.0, 6) for k in keep)
    dur = number(span / anim.fps, 6)
    x0, y0, w, h = CANVAS
    out = [drawing_root(drawings[0], size),
           f"<desc>lianpu animation: {len(anim)} frames at {anim.fps:g} fps, "
           f"{len(keep)} stored</desc>"]
    if background is not None:
        out.append(f'<rect x="{x0:g}" y="{y0:g}" width="{w:g}" height="{h:g}" '
                   f'fill="{background.lower()}"/>')
    for head, shapes, fill in drawing_groups(drawings[0]):
        out.append(head)
        for k in shapes:
            ds = [shape_path_data(d, k, precision) for d in drawings]
            path = path_element(drawings[0], k, ds[0], fill)
            if len(set(ds)) > 1:
                path = (path[:-2] + f'><animate attributeName="d" dur="{dur}s" '
                        f'repeatCount="indefinite" calcMode="linear" '
                        f'keyTimes="{key_times}" values="{";".join(ds)}"/></path>')
            out.append(path)
        out.append("</g>")
    out.append("</svg>")
    return "\n".join(out) + "\n"
