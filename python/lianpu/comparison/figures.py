"""Figures of a comparison sweep (:func:`lianpu.compare`), as PNG bytes."""

from __future__ import annotations

import io
import math
from collections.abc import Mapping

import numpy as np

from lianpu._util.optional import require

__all__ = ["crops_figure", "intensity_figure"]

_METRICS = (("psnr", "PSNR, dB"), ("ssim", "SSIM"), ("flip", "FLIP (0..1)"),
            ("contour_mean", "contour deviation, px"), ("edge_width", "edge width, px"),
            ("off_palette", "off-palette share"))


def _png(fig) -> bytes:
    plt = require("matplotlib.pyplot", "comparison figures")

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=100, metadata={"Software": None})
    plt.close(fig)
    return buf.getvalue()


def crops_figure(images: Mapping[str, tuple[np.ndarray, np.ndarray]], *, title: str = "",
                 makeup=None) -> bytes:
    """Side-by-side crops: per method the truth, the warp, their difference and ꟻLIP map.

    The ꟻLIP map (:func:`lianpu.comparison.metrics.flip_map`: 0 none, 1 the largest
    perceived difference) shares one colour bar across the rows.

    Parameters
    ----------
    images : mapping of str to (ndarray, ndarray)
        Method -> (truth, bitmap), uint8 RGB of one shape.
    title : str, optional
        Figure title (after the makeup's names, when ``makeup`` is given).
    makeup : Makeup, optional
        The makeup shown: the title begins with its Chinese and English names and its id,
        ``"关羽 Guan Yu (guan_yu)"``, drawn in the CJK font of the contact sheets
        (:func:`lianpu.render.plot.use_cjk_font`).

    Returns
    -------
    bytes
        PNG.
    """
    Figure = require("matplotlib.figure", "comparison figures").Figure

    if makeup is not None:
        from lianpu.render.plot import use_cjk_font

        use_cjk_font()
        title = f"{makeup.name_zh} {makeup.name_en} ({makeup.id})" + (f", {title}" if title
                                                                       else "")
    from lianpu.comparison.metrics import flip_map
    from lianpu.comparison.vector import is_vector_method

    n = len(images)
    fig = Figure(figsize=(10.0, 2.5 * n + 0.4), layout="constrained")
    axes = fig.subplots(n, 4, squeeze=False)
    shown = None
    for row, (method, (truth, test)) in zip(axes, images.items(), strict=True):
        diff = np.abs(truth.astype(np.int16) - test.astype(np.int16)).max(axis=2)
        # a vector shortcut is held to the exact curves of the class lattices it deforms by
        # (lianpu.comparison.sweep), the bitmap warps to the rig's vector result
        reference = "exact curves" if is_vector_method(method) else "vector (FFD)"
        for ax, img, name in ((row[0], truth, reference), (row[1], test, method),
                              (row[2], diff, "|difference|")):
            if img.ndim == 2:
                ax.imshow(img, cmap="magma", vmin=0, vmax=255, interpolation="nearest")
            else:
                ax.imshow(img, interpolation="nearest")
            ax.set_title(name, fontsize=9)
            ax.set_axis_off()
        shown = row[3].imshow(flip_map(truth, test), cmap="magma", vmin=0, vmax=1,
                              interpolation="nearest")
        row[3].set_title("FLIP", fontsize=9)
        row[3].set_axis_off()
    if shown is not None:
        fig.colorbar(shown, ax=axes[:, 3].tolist(), shrink=0.8, label="FLIP error (0..1)")
    if title:
        fig.suptitle(title, fontsize=10)
    return _png(fig)


def intensity_figure(rows: list[dict]) -> bytes:
    """Metrics against intensity, one line per method and resolution (whole images).

    Parameters
    ----------
    rows : list of dict
        The sweep table; rows with ``zoom == 1`` are averaged over makeups and expressions
        (infinite PSNR of exact results left out of the mean).

    Returns
    -------
    bytes
        PNG.
    """
    Figure = require("matplotlib.figure", "comparison figures").Figure
    # 20 distinct colours: the default cycle's 10 repeat within the 15 default methods
    colours = require("matplotlib", "comparison figures").colormaps["tab20"]

    rows = [r for r in rows if r["zoom"] == 1]
    methods = list(dict.fromkeys(r["method"] for r in rows))
    resolutions = sorted({r["resolution"] for r in rows})
    fig = Figure(figsize=(4.0 * len(_METRICS), 3.4), layout="constrained")
    axes = fig.subplots(1, len(_METRICS), squeeze=False)[0]
    styles = ["-", "--", ":", "-."]
    for ax, (key, label) in zip(axes, _METRICS, strict=True):
        for mi, method in enumerate(methods):
            for ri, res in enumerate(resolutions):
                sel = [r for r in rows if r["method"] == method and r["resolution"] == res]
                xs = sorted({r["intensity"] for r in sel})
                ys = []
                for x in xs:
                    v = [r[key] for r in sel if r["intensity"] == x and math.isfinite(r[key])]
                    ys.append(float(np.mean(v)) if v else math.nan)
                ax.plot(xs, ys, styles[ri % len(styles)], marker="o", color=colours(mi % 20),
                        label=f"{method} {res}px" if len(resolutions) > 1 else method)
        ax.set_xlabel("intensity")
        ax.set_title(label, fontsize=10)
    # beside the panels, not over the PSNR lines
    fig.legend(*axes[0].get_legend_handles_labels(), loc="outside right upper", fontsize=7)
    return _png(fig)
