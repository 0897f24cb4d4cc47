"""The demo: bank patterns flattened and deformed by one lattice, and the classic makeups.

``render_demo`` writes, into one folder:

- ``demo.svg`` / ``demo.png``: a straight brow (直眉) and a square-cornered eye socket
  (方角直眼窝) from the bank, flattened and bound to one 4 x 3 lattice over both, neutral and
  under the "angry" action of Cai & Yu's Fig. 9(d) (inner brow end pressed down, outer end
  raised), with the lattice drawn over them;
- ``gallery.png``: every makeup of the bank, rendered by the exact-area rasteriser, one row
  per family of face types (谱式; the row headings), each tile labelled with the
  character's Chinese and English names;
- ``expressions.png``: five makeups under the presets neutral, happy, sad, angry and
  surprise (rows: makeups; columns: presets; both headed);
- ``fig9.png``: Cai & Yu's Fig. 9, one action on two pattern sets: a straight brow with a
  square-cornered socket and a club brow with a pointed one (rows), at rest, inner brow
  pressed down (AU4R), outer brow raised (AU2R) and both (columns), cropped to the eye;
- ``fig11.png``: Cai & Yu's Fig. 11, a red and a yellow makeup (姜维, 典韦) under the same
  presets, and anger at 0, 30, 60 and 100 % on the red one;
- ``presets/<preset>.png``: the gallery under every preset;
- ``compare/``: the FFD-versus-bitmap report (``compare.csv``, ``regions.csv`` and figures)
  for 关羽 angry at 50 % and 100 %, every bitmap and vector method, 256 px, zoom 1 and 4;
- ``makeups/<id>.svg``: each makeup as a layered SVG.
"""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from lianpu._kernels import Lattice, flatten_cubics
from lianpu._util.files import write_atomic
from lianpu.errors import InputError

__all__ = ["ANGRY_BROW", "DEGREE", "fig9_sheet", "fig11_sheet", "gallery_order", "render_demo"]

DEGREE = (3, 2)  # 4 x 3 = 12 control points, as the paper's eye-socket lattice
DEMO_PATTERNS = ("zhi_mei", "fang_jiao_zhi_yan_wo")
# Rows of expressions.png: red, date-red, black, white and the asymmetric face.
EXPRESSION_MAKEUPS = ("jiang_wei", "guan_yu", "zhang_fei", "cao_cao", "zheng_ziming")
PRESETS = ("neutral", "happy", "sad", "angry", "surprise")
# The headings of the sheets: the presets' names in Chinese (平静 calm, 喜 joy, 哀 sorrow,
# 怒 anger, 惊 surprise, 恐 fear, 厌 disgust, 蔑 contempt: the emotions' usual
# one-character names).
PRESET_NAMES_ZH = {"neutral": "平静", "happy": "喜", "sad": "哀", "angry": "怒",
                   "surprise": "惊", "fear": "恐", "disgust": "厌", "contempt": "蔑"}
# The gallery's rows: families of face types (谱式, after 翁偶虹's terms), five makeups each.
GALLERY_ROWS = (
    ("整脸 太监脸\nwhole faces", ("guan_yu", "bao_zheng", "cao_cao", "sima_yi", "liu_jin")),
    ("三块瓦 老脸\nthree-tile faces", ("jiang_wei", "dou_er_dun", "dian_wei", "cheng_yaojin",
                                   "lian_po")),
    ("十字门 六分 僧道 丑\ncross, six-tenths,\nmonk, clown", ("zhang_fei", "xiang_yu",
                                                        "huang_gai", "lu_zhishen",
                                                        "jiang_gan")),
    ("碎脸 歪脸 象形 神仙\nbroken, slanting,\nbeast, god", ("ma_wu", "zheng_ziming",
                                                       "sun_wukong", "jin_qian_bao",
                                                       "yang_jian")),
)
# Fig. 9: the two brow/socket pairs (rows) and the four settings (columns) of the paper.
FIG9_PAIRS = (("zhi_mei", "fang_jiao_zhi_yan_wo", "直眉 方角直眼窝\nstraight brow,\nsquare socket"),
              ("bang_chui_mei", "jian_jiao_zhi_yan_wo",
               "棒槌眉 尖角直眼窝\nclub brow,\npointed socket"))
FIG9_SETTINGS: tuple[tuple[str, dict[str, float]], ...] = (
    ("(a) 原状 rest", {}),
    ("(b) 眉头下压 AU4R", {"AU4R": 1.0}),
    ("(c) 眉梢上扬 AU2R", {"AU2R": 1.0}),
    ("(d) 怒 AU4R+AU2R", {"AU4R": 1.0, "AU2R": 1.0}),
)
FIG9_VIEW = (100.0, 280.0, 424.0, 530.0)  # the subject's right brow and eye, canvas units
# Fig. 11: a red and a yellow makeup under the same presets; the ramp on the red one.
FIG11_MAKEUPS = ("jiang_wei", "dian_wei")
FIG11_PRESETS = ("neutral", "happy", "sad", "angry")
FIG11_RAMP = (0.0, 0.3, 0.6, 1.0)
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
                                         "expressions.png", "fig9.png", "fig11.png",
                                         "compare/compare.csv", "compare/regions.csv")]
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
    ordered = gallery_order(bank)
    row_labels = [label for label, _ in GALLERY_ROWS]
    gallery = contact_sheet((), ordered, cell=200, columns=5, row_labels=row_labels)
    gallery_path = write_atomic(out_dir / "gallery.png", encode_png(gallery), overwrite=overwrite)
    expressed = [_titled(express(bank.makeup(m), p),
                         f"{bank.makeup(m).name_zh} {PRESET_NAMES_ZH[p]} {p}")
                 for m in EXPRESSION_MAKEUPS for p in PRESETS]
    sheet = contact_sheet((), expressed, cell=200, columns=len(PRESETS),
                          column_labels=[_preset_label(p) for p in PRESETS],
                          row_labels=[_name_label(bank.makeup(m)) for m in EXPRESSION_MAKEUPS])
    write_atomic(out_dir / "expressions.png", encode_png(sheet), overwrite=overwrite)
    write_atomic(out_dir / "fig9.png", encode_png(fig9_sheet(bank)), overwrite=overwrite)
    write_atomic(out_dir / "fig11.png", encode_png(fig11_sheet(bank)), overwrite=overwrite)
    for name in presets():
        sheet = contact_sheet((), [express(m, name) for m in ordered], cell=160, columns=5,
                              row_labels=[f"{_preset_label(name)}\n\n{label}"
                                          for label in row_labels])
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


def gallery_order(bank) -> list:
    """The bank's makeups in the gallery's order.

    Returns
    -------
    list of Makeup
        The rows of :data:`GALLERY_ROWS`, then any makeup of the bank they do not name.
    """
    named = [m for _, ids in GALLERY_ROWS for m in ids]
    rest = [m for m in bank.makeup_ids() if m not in named]
    return [bank.makeup(m) for m in named if m in bank.makeup_ids()] + [
        bank.makeup(m) for m in rest]


def _preset_label(name: str) -> str:
    return f"{PRESET_NAMES_ZH.get(name, '')} {name}".strip()


def _name_label(makeup) -> str:
    return f"{makeup.name_zh}\n{makeup.name_en}"


def _titled(drawing, title: str):
    import dataclasses

    return dataclasses.replace(drawing, title=title)


def fig9_sheet(bank, au_bank=None, *, cell: int = 200) -> np.ndarray:
    """Cai & Yu's Fig. 9 as a labelled sheet: one action on two pattern sets.

    Each row is a red face with one brow and socket pair of :data:`FIG9_PAIRS` (and the
    common eye), each column one setting of :data:`FIG9_SETTINGS`; tiles are cropped to
    :data:`FIG9_VIEW`.

    Parameters
    ----------
    bank : PatternBank
        Where the patterns come from.
    au_bank : AUBank, optional
        The bundled AU bank by default.
    cell : int, default 200
        Tile width, px.

    Returns
    -------
    ndarray of shape (rows, columns, 3), uint8
        The sheet, row and column headings included.
    """
    from lianpu.au.aubank import AUBank
    from lianpu.au.expression import Expression
    from lianpu.render.files import contact_sheet
    from lianpu.rig.express import MakeupRig

    aus = au_bank if au_bank is not None else AUBank.bundled()
    colours = {"main": "zhu_hong", "white": "fen_bai", "black": "mo_hei",
               "eye_white": "yan_bai", "pupil": "tong_ren", "skin": "rou_se"}
    tiles = []
    for brow, socket, _ in FIG9_PAIRS:
        m = (bank.new_makeup("fig9", "图9", "Fig. 9", colours)
             .add("field/field/zheng_lian", role="main").add(f"eye/socket/{socket}")
             .add(f"brow/brow/{brow}").add("eye/eyeball/yan_qiu").add("eye/pupil/tong_kong")
             .add("eye/lid/shang_jian"))
        rig = MakeupRig(m, aus)
        for title, weights in FIG9_SETTINGS:
            tiles.append(_titled(rig.drawing(Expression(weights)), f"{title.split()[0]} {brow}"))
    return contact_sheet((), tiles, cell=cell, columns=len(FIG9_SETTINGS), view=FIG9_VIEW,
                         column_labels=[title for title, _ in FIG9_SETTINGS],
                         row_labels=[label for *_, label in FIG9_PAIRS])


def fig11_sheet(bank, au_bank=None, *, cell: int = 200) -> np.ndarray:
    """Cai & Yu's Fig. 11 as a labelled sheet: the same settings on a red and a yellow face.

    Rows one and two: :data:`FIG11_MAKEUPS` under :data:`FIG11_PRESETS`; row three: the
    first of them angry at the global intensities :data:`FIG11_RAMP` (the paper's slider),
    headed by its own column labels.

    Parameters
    ----------
    bank : PatternBank
        Where the makeups come from.
    au_bank : AUBank, optional
        The bundled AU bank by default.
    cell : int, default 200
        Tile width, px.

    Returns
    -------
    ndarray of shape (rows, columns, 3), uint8
        The two sheets one above the other, their tiles aligned.
    """
    from lianpu.au.aubank import AUBank
    from lianpu.render.files import contact_sheet
    from lianpu.rig.express import MakeupRig

    aus = au_bank if au_bank is not None else AUBank.bundled()
    table = aus.presets()
    rigs = [MakeupRig(bank.makeup(m), aus) for m in FIG11_MAKEUPS]
    top = contact_sheet(
        (), [_titled(r.drawing(table[p]), f"{r.makeup.name_zh} {_preset_label(p)}")
             for r in rigs for p in FIG11_PRESETS],
        cell=cell, columns=len(FIG11_PRESETS),
        column_labels=[_preset_label(p) for p in FIG11_PRESETS],
        row_labels=[_name_label(r.makeup) for r in rigs])
    red = rigs[0]
    frames = red.frames([table["angry"].at(g) for g in FIG11_RAMP])
    ramp = [_titled(frames[k], f"{red.makeup.name_zh} 怒 {100 * g:.0f} %")
            for k, g in enumerate(FIG11_RAMP)]
    bottom = contact_sheet((), ramp, cell=cell, columns=len(FIG11_RAMP),
                           column_labels=[f"怒 angry {100 * g:.0f} %" for g in FIG11_RAMP],
                           row_labels=[f"{red.makeup.name_zh} {red.makeup.name_en}\n"
                                       "怒 anger ramp"])
    width = max(top.shape[1], bottom.shape[1])

    def pad(sheet):  # widen the row headings' band on its left, so the tiles align
        band = np.empty((sheet.shape[0], width - sheet.shape[1], 3), np.uint8)
        band[:] = sheet[0, 0]
        return np.concatenate([band, sheet], axis=1)

    return np.ascontiguousarray(np.concatenate([pad(top), pad(bottom)]))


def _bgr(hex_colour: str) -> tuple[int, int, int]:
    r, g, b = (int(hex_colour[k : k + 2], 16) for k in (1, 3, 5))
    return (b, g, r)
