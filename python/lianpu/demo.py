"""The demo: flatten two Bézier patterns, deform them with a lattice, write SVG and PNG.

A straight brow (直眉) and a square-cornered eye socket (方角直眼窝), drawn with cubic
Béziers on the face canvas (y down), share one 4 x 3 lattice; the "angry" action of
Cai & Yu's Fig. 9(d) (inner brow end pressed down, outer end raised) moves its control
points. The figure shows the neutral and the deformed patterns side by side with the
lattice drawn over them.
"""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from lianpu._core import Lattice, flatten_cubics
from lianpu._files import write_atomic

__all__ = ["ANGRY_BROW", "BROW", "EYE_SOCKET", "render_demo"]

# Closed outlines as cubic segments (S, 4, 2), canvas units, the subject's right side.
BROW = np.array(
    [
        [[300, 420], [340, 392], [420, 380], [470, 384]],
        [[470, 384], [478, 392], [478, 404], [470, 410]],
        [[470, 410], [420, 408], [350, 418], [306, 440]],
        [[306, 440], [296, 436], [294, 426], [300, 420]],
    ],
    dtype=float,
)
EYE_SOCKET = np.array(
    [
        [[296, 462], [340, 440], [420, 432], [476, 440]],
        [[476, 440], [484, 470], [470, 508], [440, 520]],
        [[440, 520], [390, 528], [330, 518], [300, 500]],
        [[300, 500], [288, 490], [288, 472], [296, 462]],
    ],
    dtype=float,
)
BOX = (280.0, 370.0, 500.0, 540.0)
DEGREE = (3, 2)  # 4 x 3 = 12 control points, as the paper's eye-socket lattice

# Relative displacements (dx / W, dy / H), paper eq. 3: the outer (right, i = 0) end rises,
# the inner end (i = 3, near the nose) is pressed down and in.
ANGRY_BROW = np.zeros((4, 3, 2))
ANGRY_BROW[0, 0] = (0.0, -0.10)
ANGRY_BROW[0, 1] = (0.0, -0.06)
ANGRY_BROW[1, 0] = (0.0, -0.04)
ANGRY_BROW[2, 0] = (0.02, 0.08)
ANGRY_BROW[3, 0] = (0.04, 0.16)
ANGRY_BROW[3, 1] = (0.03, 0.10)
ANGRY_BROW[2, 1] = (0.01, 0.04)

COLOURS = {"brow": "#111111", "socket": "#1a1a1a", "ground": "#f4efe6", "lattice": "#c0392b"}


def _svg_path(points: np.ndarray, dx: float) -> str:
    xy = " ".join(f"{x + dx:.2f},{y:.2f}" for x, y in points)
    return f"M {xy} Z"


def _lattice_svg(grid: np.ndarray, dx: float) -> list[str]:
    out = []
    for line in [*grid, *grid.transpose(1, 0, 2)]:
        pts = " ".join(f"{x + dx:.2f},{y:.2f}" for x, y in line)
        out.append(
            f'<polyline points="{pts}" fill="none" stroke="{COLOURS["lattice"]}" '
            'stroke-width="1.2" stroke-dasharray="4 3"/>'
        )
    for x, y in grid.reshape(-1, 2):
        out.append(f'<circle cx="{x + dx:.2f}" cy="{y:.2f}" r="3" fill="{COLOURS["lattice"]}"/>')
    return out


def render_demo(out_dir: str | Path, *, tol: float = 0.25, overwrite: bool = False) -> dict:
    """Flatten, deform and write ``demo.svg`` and ``demo.png`` into ``out_dir``.

    Parameters
    ----------
    out_dir : path-like
        Folder for the two files (created when missing).
    tol : float, default 0.25
        Flattening tolerance, canvas units.
    overwrite : bool, default False
        Replace existing files.

    Returns
    -------
    dict
        Paths written and the vertex counts of the flattened patterns.
    """
    out_dir = Path(out_dir)
    lattice = Lattice(BOX, DEGREE)
    x0, y0, x1, y1 = BOX
    dP = ANGRY_BROW * (x1 - x0, y1 - y0)
    shapes = {"brow": flatten_cubics(BROW, tol)[0], "socket": flatten_cubics(EYE_SOCKET, tol)[0]}
    deformed = {name: lattice.deform(pts, dP) for name, pts in shapes.items()}
    rest = lattice.rest_points
    moved = rest + dP

    # Two panels, 260 units wide each, cropped around the box.
    left, top, width, height, gap = 260.0, 340.0, 520.0, 230.0, 260.0
    svg = [
        f'<svg xmlns="http://www.w3.org/2000/svg" viewBox="{left} {top} {width} {height}" '
        f'width="{2 * width:.0f}" height="{2 * height:.0f}">',
        f'<rect x="{left}" y="{top}" width="{width}" height="{height}" '
        f'fill="{COLOURS["ground"]}"/>',
    ]
    for panel, (geometry, grid) in enumerate([(shapes, rest), (deformed, moved)]):
        dx = panel * gap
        for name, pts in geometry.items():
            svg.append(f'<path d="{_svg_path(pts, dx)}" fill="{COLOURS[name]}"/>')
        svg.extend(_lattice_svg(grid, dx))
    svg.append("</svg>")
    svg_path = write_atomic(out_dir / "demo.svg", "\n".join(svg) + "\n", overwrite=overwrite)

    # The same figure rasterised with OpenCV's antialiased polygon fill at 2 px per unit.
    scale, shift = 2.0, 4  # 4 fractional bits of sub-pixel precision
    image = np.empty((int(2 * height), int(2 * width), 3), np.uint8)
    image[:] = _bgr(COLOURS["ground"])

    def to_px(p: np.ndarray, dx: float) -> np.ndarray:
        q = (p + (dx - left, -top)) * scale * (1 << shift)
        return np.round(q).astype(np.int32)

    for panel, (geometry, grid) in enumerate([(shapes, rest), (deformed, moved)]):
        dx = panel * gap
        for name, pts in geometry.items():
            cv2.fillPoly(image, [to_px(pts, dx)], _bgr(COLOURS[name]), cv2.LINE_AA, shift)
        for line in [*grid, *grid.transpose(1, 0, 2)]:
            cv2.polylines(image, [to_px(line, dx)], False, _bgr(COLOURS["lattice"]), 2,
                          cv2.LINE_AA, shift)
        for p in grid.reshape(-1, 2):
            c = to_px(p[None], dx)[0]
            cv2.circle(image, tuple(int(v) for v in c), 5 << shift, _bgr(COLOURS["lattice"]),
                       -1, cv2.LINE_AA, shift)
    ok, png = cv2.imencode(".png", image)
    if not ok:  # pragma: no cover - OpenCV always encodes uint8 BGR
        raise RuntimeError("OpenCV could not encode the demo PNG")
    png_path = write_atomic(out_dir / "demo.png", png.tobytes(), overwrite=overwrite)
    return {
        "svg": svg_path,
        "png": png_path,
        "vertices": {name: len(pts) for name, pts in shapes.items()},
    }


def _bgr(hex_colour: str) -> tuple[int, int, int]:
    r, g, b = (int(hex_colour[k : k + 2], 16) for k in (1, 3, 5))
    return (b, g, r)
