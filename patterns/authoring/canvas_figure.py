"""Draw ``patterns/canvas.png``: the head, its hair, the landmarks and the class boxes.

Run ``python patterns/authoring/canvas_figure.py`` (needs matplotlib) after
``canvas_from_facekit.py`` or after moving patterns.
"""

from __future__ import annotations

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import PathPatch, Rectangle  # noqa: E402
from matplotlib.path import Path as MPath  # noqa: E402

import lianpu  # noqa: E402
from lianpu.bank.face import DEFAULT_CONTOUR, DEFAULT_HAIR, DEFAULT_SKIN  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
COLOURS = ["#8e44ad", "#c0392b", "#7f8c8d", "#2c3e50", "#2980b9", "#16a085", "#d35400",
           "#27ae60", "#2c3e50", "#8e44ad", "#c0392b", "#16a085", "#d35400"]


def _patch(subpaths, **kw):
    verts, codes = [], []
    for sub in subpaths:
        verts.append(sub[0, 0])
        codes.append(MPath.MOVETO)
        for seg in sub:
            verts += [seg[1], seg[2], seg[3]]
            codes += [MPath.CURVE4] * 3
        verts.append(sub[0, 0])
        codes.append(MPath.CLOSEPOLY)
    return PathPatch(MPath(np.array(verts), codes), **kw)


def main(out: Path = ROOT / "canvas.png") -> int:
    bank = lianpu.PatternBank()
    c = bank.canvas
    fig = plt.figure(figsize=(6.4, 8.0), dpi=100)
    ax = fig.add_axes((0, 0, 1, 1))
    ax.set_xlim(0, 1000)
    ax.set_ylim(1250, 0)
    ax.set_aspect("equal")
    ax.axis("off")
    fig.patch.set_facecolor("#faf7f0")
    ax.add_patch(_patch(c.outline, facecolor=DEFAULT_SKIN, edgecolor="none"))
    ax.add_patch(_patch(c.hair, facecolor=DEFAULT_HAIR, edgecolor="none", alpha=0.85))
    ax.add_patch(_patch(c.outline, facecolor="none", edgecolor=DEFAULT_CONTOUR, lw=1.6))
    face = bank.pattern("field/field/zheng_lian").shapes[0].subpaths
    ax.add_patch(_patch(face, facecolor="none", edgecolor="#7a5230", lw=0.8, ls=":"))
    for y, name in ((625 - 625 * 0.5, "y=+0.5"), (625, "eye line y=0"),
                    (625 + 625 * 0.6, "mouth y=-0.6")):
        ax.axhline(y, color="#bbbbbb", lw=0.8, ls="--", zorder=0)
        ax.text(995, y - 6, name, ha="right", fontsize=8, color="#999999")
    for k, cls in enumerate(sorted(c for c in bank.classes() if c != "field")):
        x0, y0, x1, y1 = bank.class_box(cls)
        col = COLOURS[k % len(COLOURS)]
        ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, fill=False, ec=col, ls="--", lw=1.2))
        ax.text(x1 - 4, y0 + 16, cls, ha="right", fontsize=8, color=col)
    for name, (x, y) in c.landmarks.items():
        if name.endswith("_l"):
            ax.plot(x, y, "o", mfc="none", mec="#c0392b", ms=4)
        else:
            ax.plot(x, y, "o", color="#c0392b", ms=4)
            ax.text(x + 8, y - 6, name, fontsize=7, color="#333333")
    ax.text(12, 1238, "X = 500 + 400x, Y = 625 - 625y. Dots: subject's right; rings: mirror. "
            "Dotted: the painted face (the field zheng_lian).", fontsize=7, color="#555555")
    fig.savefig(out, dpi=100, facecolor=fig.get_facecolor())
    print(out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
