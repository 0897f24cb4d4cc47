"""The demo: bank patterns flattened and deformed by one lattice, and the classic makeups.

``render_demo`` writes, into one folder:

- ``demo.svg`` / ``demo.png``: a straight brow (直眉) and a square-cornered eye socket
  (方角直眼窝) from the bank, flattened and bound to one 4 x 3 lattice over both, neutral and
  under the "angry" action of Cai & Yu's Fig. 9(d) (inner brow end pressed down, outer end
  raised), with the lattice drawn over them;
- ``gallery.png``: every classic makeup of the bank, rendered by the reference rasteriser;
- ``expressions.png``: three makeups under the presets neutral, happy, sad, angry and
  surprise (rows: makeups; columns: presets);
- ``presets/<preset>.png``: the gallery of every classic makeup under every preset;
- ``compare/``: the FFD-versus-bitmap report (``compare.csv``, ``regions.csv`` and figures)
  for 关羽 angry at 50 % and 100 %, every bitmap method, 256 px, zoom 1 and 4;
- ``makeups/<id>.svg``: each makeup as a layered SVG.
"""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from lianpu._kernels import Lattice, flatten_cubics
from lianpu._util.files import write_atomic
from lianpu.errors import InputError

__all__ = ["ANGRY_BROW", "DEGREE", "render_demo"]

DEGREE = (3, 2)  # 4 x 3 = 12 control points, as the paper's eye-socket lattice
DEMO_PATTERNS = ("zhi_mei", "fang_jiao_zhi_yan_wo")
EXPRESSION_MAKEUPS = ("jiang_wei", "guan_yu", "zhang_fei")
PRESETS = ("neutral", "happy", "sad", "angry", "surprise")
# The column headings of expressions.png: the presets' names in Chinese (平静 calm, 喜 joy,
# 哀 sorrow, 怒 anger, 惊 surprise: the emotions' usual one-character names).
PRESET_NAMES_ZH = {"neutral": "平静", "happy": "喜", "sad": "哀", "angry": "怒",
                   "surprise": "惊"}
COMPARE_MAKEUP, COMPARE_EXPRESSION, COMPARE_INTENSITIES = "guan_yu", "angry", (0.5, 1.0)

# Relative displacements (dx / W, dy / H), paper eq. 3. On the subject's right side the
# outer brow end is at the left (i = 0); the inner end (i = 3) is next to the nose: it is
# pressed down and in, the outer end rises.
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


def render_demo(out_dir: str | Path, *, tol: float = 0.25, overwrite: bool = True) -> dict:
    """Write the demo figures, the preset galleries and the comparison report into ``out_dir``.

    Parameters
    ----------
    out_dir : path-like
        Folder for the two files (created when missing).
    tol : float, default 0.25
        Flattening tolerance, canvas units.
    overwrite : bool, default True
        Replace existing files; False refuses them (checked before anything is written).

    Returns
    -------
    dict
        Paths written, the number of makeups and the vertex counts of the two patterns.
    """
    from lianpu.au.expression import presets
    from lianpu.bank.patternbank import PatternBank
    from lianpu.comparison.sweep import compare
    from lianpu.render.files import contact_sheet, encode_png, makeup_svg
    from lianpu.rig.express import express

    out_dir = Path(out_dir)
    bank = PatternBank()
    if not overwrite:
        # Every target before any work, so a refused run writes nothing at all (the
        # comparison report checks its own figures too, but only once it is reached).
        targets = [out_dir / n for n in ("demo.svg", "demo.png", "gallery.png",
                                         "expressions.png", "compare/compare.csv",
                                         "compare/regions.csv")]
        targets += [out_dir / "presets" / f"{n}.png" for n in presets()]
        targets += [out_dir / "makeups" / f"{m}.svg" for m in bank.makeup_ids()]
        existing = [t for t in targets if t.exists()]
        if existing:
            raise InputError(f"{existing[0]}: exists ({len(existing)} of the demo's files do); "
                             "pass overwrite=True (or --force) to replace them")
    brow, socket = (bank.pattern(k) for k in DEMO_PATTERNS)
    shapes = {"brow": flatten_cubics(brow.subpaths[0], tol)[0],
              "socket": flatten_cubics(socket.subpaths[0], tol)[0]}
    everything = np.concatenate(list(shapes.values()))
    x0, y0 = everything.min(axis=0) - 10.0
    x1, y1 = everything.max(axis=0) + 10.0
    lattice = Lattice((x0, y0, x1, y1), DEGREE)
    dP = ANGRY_BROW * (x1 - x0, y1 - y0)
    deformed = {name: lattice.deform(pts, dP) for name, pts in shapes.items()}
    rest = lattice.rest_points
    moved = rest + dP

    # Two panels side by side, cropped around the box.
    gap = float(x1 - x0) + 40.0
    left, top = float(x0) - 20.0, float(y0) - 40.0
    width, height = 2.0 * gap, float(y1 - y0) + 80.0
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
    makeups = bank.makeups()
    gallery = contact_sheet((), makeups, cell=200, columns=5)
    gallery_path = write_atomic(out_dir / "gallery.png", encode_png(gallery), overwrite=overwrite)
    expressed = [express(bank.makeup(m), p) for m in EXPRESSION_MAKEUPS for p in PRESETS]
    sheet = contact_sheet((), expressed, cell=200, columns=len(PRESETS),
                          column_labels=[f"{PRESET_NAMES_ZH[p]} {p}" for p in PRESETS])
    write_atomic(out_dir / "expressions.png", encode_png(sheet), overwrite=overwrite)
    for name in presets():
        sheet = contact_sheet((), [express(m, name) for m in makeups], cell=160, columns=5)
        write_atomic(out_dir / "presets" / f"{name}.png", encode_png(sheet), overwrite=overwrite)
    table = compare(COMPARE_MAKEUP, COMPARE_EXPRESSION, COMPARE_INTENSITIES,
                    resolutions=(256,), zooms=(1, 4), out=out_dir / "compare", overwrite=overwrite)
    for m in makeups:
        write_atomic(out_dir / "makeups" / f"{m.id}.svg", makeup_svg(m), overwrite=overwrite)
    return {
        "svg": svg_path,
        "png": png_path,
        "gallery": gallery_path,
        "makeups": len(makeups),
        "compare": out_dir / "compare",
        "compare_rows": len(table),
        "vertices": {name: len(pts) for name, pts in shapes.items()},
    }


def _bgr(hex_colour: str) -> tuple[int, int, int]:
    r, g, b = (int(hex_colour[k : k + 2], 16) for k in (1, 3, 5))
    return (b, g, r)
