"""Figures of a comparison sweep (:func:`lianpu.compare`), as PNG bytes."""

from __future__ import annotations

import io
import math
from collections.abc import Mapping

import numpy as np

from lianpu._util.optional import require

__all__ = ["GHOSTING", "box_figure", "crops_figure", "intensity_figure", "panels_figure"]

#: What the crops show and a bitmap warp cannot avoid, for captions (figures and report).
GHOSTING = ("Ghosting: where a pattern moves off another (the pupil inside the eye white, the "
            "lids, an opening mouth) a bitmap warp has only the neutral raster's pixels, so the "
            "lower pattern's source shows the upper pattern and the warp paints a faded second "
            "copy of it. Revealed regions (the mouth interior) were never in the neutral raster "
            "and are only stretched from the sliver it showed. The vector makeup is drawn again "
            "and has neither.")

#: The outline of the crop's place on the neutral face: a green no makeup paints.
_CROP_EDGE = "#39ff14"
_METRICS = (("psnr", "PSNR, dB"), ("ssim", "SSIM"), ("flip", "FLIP (0..1)"),
            ("contour_mean", "contour deviation, px"), ("edge_width", "edge width, px"),
            ("off_palette", "off-palette share (0..1)"))


def _difference(truth: np.ndarray, test: np.ndarray) -> np.ndarray:
    """The largest per-channel difference of two uint8 RGB images, grey levels."""
    return np.abs(truth.astype(np.int16) - test.astype(np.int16)).max(axis=2)


def _outline_crop(ax, crop, linewidth: float) -> None:
    """Outline the crop ``(r0, r1, c0, c1)`` (px) on the image shown in ``ax``."""
    Rectangle = require("matplotlib.patches", "comparison figures").Rectangle
    r0, r1, c0, c1 = crop
    ax.add_patch(Rectangle((c0 - 0.5, r0 - 0.5), c1 - c0, r1 - r0, fill=False,
                           edgecolor=_CROP_EDGE, linewidth=linewidth))


def _png(fig, dpi: int = 100) -> bytes:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi, metadata={"Software": None})
    return buf.getvalue()


def crops_figure(images: Mapping[str, tuple[np.ndarray, np.ndarray]], *, title: str = "",
                 makeup=None, neutral: np.ndarray | None = None, crop=None) -> bytes:
    """Side-by-side crops: the truths once, then per method its image, difference and ꟻLIP.

    The first row shows the neutral image (with the crop's place outlined, when given) and
    each reference once: the vector FFD for the bitmap warps, the exact curves for the vector
    shortcuts. Then, two methods to a row, each method's image, its largest per-channel
    difference from its reference (grey levels) and its ꟻLIP map
    (:func:`lianpu.comparison.metrics.flip_map`: 0 none, 1 the largest perceived
    difference); each map kind shares one colour bar. A caption says what ghosting is.

    Parameters
    ----------
    images : mapping of str to (ndarray, ndarray)
        Method -> (truth, image), uint8 RGB of one shape.
    title : str, optional
        Figure title (after the makeup's names, when ``makeup`` is given).
    makeup : Makeup, optional
        The makeup shown: the title begins with its Chinese and English names and its id,
        ``"关羽 Guan Yu (guan_yu)"``, drawn in the CJK font of the contact sheets
        (:func:`lianpu.render.plot.use_cjk_font`).
    neutral : ndarray, optional
        The whole neutral image, uint8 RGB, shown first.
    crop : (r0, r1, c0, c1), optional
        Where the crops come from in ``neutral``, px (outlined on it).

    Returns
    -------
    bytes
        PNG.
    """
    import textwrap

    Figure = require("matplotlib.figure", "comparison figures").Figure

    if makeup is not None:
        from lianpu.render.plot import use_cjk_font

        use_cjk_font()
        title = f"{makeup.name_zh} {makeup.name_en} ({makeup.id})" + (f", {title}" if title
                                                                       else "")
    from lianpu.comparison.metrics import flip_map
    from lianpu.comparison.vector import is_vector_method

    # a vector shortcut is held to the exact curves of the class lattices it deforms by
    # (lianpu.comparison.sweep), the bitmap warps to the rig's vector result
    references: dict[str, np.ndarray] = {}
    for method, (truth, _) in images.items():
        references.setdefault("exact curves" if is_vector_method(method) else "vector (FFD)",
                              truth)
    per_row = 2 if len(images) > 1 else 1
    rows = 1 + -(-len(images) // per_row)
    # Rows as tall as the crops at the column width (and their titles), so that no band of
    # white opens between them; the colour bars and the caption below the grid.
    width = 1.65 * 3 * per_row
    crop_rows, crop_cols = next(iter(images.values()))[0].shape[:2]
    row_height = width / (3 * per_row) * crop_rows / crop_cols + 0.3
    fig = Figure(figsize=(width, row_height * rows + 1.6), layout="constrained")
    axes = fig.subplots(rows, 3 * per_row, squeeze=False)
    for ax in axes.ravel():
        ax.set_axis_off()
    head = ([("neutral", neutral)] if neutral is not None else []) + list(references.items())
    for ax, (name, img) in zip(axes[0], head, strict=False):
        ax.imshow(img, interpolation="nearest")
        ax.set_title(name, fontsize=9)
    if neutral is not None and crop is not None:
        _outline_crop(axes[0, 0], crop, 1.5)
    differences = flips = None
    for k, (method, (truth, test)) in enumerate(images.items()):
        row = axes[1 + k // per_row, 3 * (k % per_row):3 * (k % per_row) + 3]
        row[0].imshow(test, interpolation="nearest")
        row[0].set_title(method, fontsize=9)
        diff = _difference(truth, test)
        differences = row[1].imshow(diff, cmap="magma", vmin=0, vmax=255,
                                    interpolation="nearest")
        row[1].set_title("|difference|", fontsize=9)
        flips = row[2].imshow(flip_map(truth, test), cmap="magma", vmin=0, vmax=1,
                              interpolation="nearest")
        row[2].set_title("FLIP", fontsize=9)
    # both bars under the whole grid: a bar between columns would split the method pairs,
    # and bars beside it would take a column's width from every image
    for shown, label in ((differences, "|difference|, grey levels (largest channel)"),
                         (flips, "FLIP error (0..1)")):
        if shown is not None:
            fig.colorbar(shown, ax=axes.ravel().tolist(), location="bottom", shrink=0.5,
                         aspect=40, pad=0.01, label=label)
    if title:
        fig.suptitle(title, fontsize=10)
    fig.supxlabel(textwrap.fill(GHOSTING, 130), fontsize=8)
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


#: Colours of the method families in the report's figures.
_FAMILIES = (("resampling through the exact inverse", "#4c72b0"),
             ("landmark warps", "#dd8452"), ("vector shortcuts", "#55a868"))


def _family(method: str) -> int:
    from lianpu.comparison.bitmap import RESAMPLE_METHODS
    from lianpu.comparison.vector import is_vector_method

    return 0 if method in RESAMPLE_METHODS else 2 if is_vector_method(method) else 1


def box_figure(rows: list[dict], key: str, label: str, *, higher: bool = True,
               percent: bool = False) -> bytes:
    """Box plots of one metric over makeups, per method and zoom, at column width.

    Each makeup contributes one value per (method, zoom): its mean over the sweep's
    expressions and intensities (:func:`lianpu.comparison.report.per_makeup`).

    Parameters
    ----------
    rows : list of dict
        The sweep table.
    key : str
        The metric column.
    label : str
        Axis label with its unit.
    higher : bool, default True
        Whether higher is better (said on the axis).
    percent : bool, default False
        Show a 0..1 share in %.

    Returns
    -------
    bytes
        PNG, 3.4 in wide at 200 dpi.
    """
    Figure = require("matplotlib.figure", "comparison figures").Figure
    Patch = require("matplotlib.patches", "comparison figures").Patch
    from lianpu.comparison.report import per_makeup

    means = per_makeup(rows, key)
    methods = list(dict.fromkeys(m for m, _ in means))
    # A zoom the metric was not measured at (ꟻLIP on the crops, flip="whole") gets no panel.
    zooms = sorted({z for (_, z), vals in means.items()
                    if any(math.isfinite(v) for v in vals.values())})
    scale = 100.0 if percent else 1.0
    # One panel per zoom, methods shared down the side: a 4x crop's blur is several times
    # the whole image's, and one axis would flatten the whole image's boxes to lines.
    fig = Figure(figsize=(3.4, 1.0 + 0.2 * len(methods)), layout="constrained")
    axes = fig.subplots(1, len(zooms), sharey=True, squeeze=False)[0]
    thin = {"linewidth": 0.6}
    for ax, z in zip(axes, zooms, strict=True):
        data = [[v * scale for v in means.get((m, z), {}).values()] or [math.nan]
                for m in methods]
        boxes = ax.boxplot(data, positions=range(len(methods) - 1, -1, -1), widths=0.6,
                           orientation="horizontal", patch_artist=True, manage_ticks=False,
                           flierprops={"markersize": 2}, whiskerprops=thin, capprops=thin,
                           medianprops={"color": "#000000", "linewidth": 0.9})
        for patch, m in zip(boxes["boxes"], methods, strict=True):
            patch.set_facecolor(_FAMILIES[_family(m)][1])
            patch.set_linewidth(0.5)
        ax.set_title("whole image" if z == 1 else f"{z}x eye crop", fontsize=7)
        ax.tick_params(axis="x", labelsize=6)
        ax.grid(axis="x", linewidth=0.3)
    axes[0].set_yticks(range(len(methods)), methods[::-1], fontsize=6)
    better = "higher is better" if higher else "lower is better"
    fig.suptitle(f"{label} ({better})", fontsize=7)
    handles = [Patch(facecolor=_FAMILIES[i][1], label=_FAMILIES[i][0])
               for i in sorted({_family(m) for m in methods})]
    fig.legend(handles=handles, loc="outside lower center", ncol=3, fontsize=5,
               frameon=False)
    return _png(fig, dpi=200)


def panels_figure(cases: list[dict], crop, zoom: int, title: str) -> bytes:
    """The Fig. 2 panels: per makeup the neutral face, the vector FFD and bitmap warps.

    Parameters
    ----------
    cases : list of dict
        Per makeup: ``makeup`` (for its names), ``neutral`` (the whole neutral image),
        ``truth`` (the vector FFD at the panel's zoom) and ``tests`` (method -> image of
        the truth's shape), uint8 RGB.
    crop : (r0, r1, c0, c1) or None
        The crop's rows and columns in the neutral image, outlined on it (None: the
        panels are whole images).
    zoom : int
        The crop's enlargement.
    title : str
        Figure title.

    Returns
    -------
    bytes
        PNG, 7 in wide (a two-column figure) at 150 dpi.
    """
    Figure = require("matplotlib.figure", "comparison figures").Figure
    from lianpu.render.plot import use_cjk_font

    use_cjk_font()
    methods = list(cases[0]["tests"])
    columns = 2 + 2 * len(methods)
    fig = Figure(figsize=(7.0, 7.0 / columns * len(cases) * 1.12 + 0.5), layout="constrained")
    axes = fig.subplots(len(cases), columns, squeeze=False)
    shown = None
    for row, case in zip(axes, cases, strict=True):
        truth = case["truth"]
        panels = [(case["neutral"], f"{case['makeup'].name_zh} neutral"),
                  (truth, "vector FFD")]
        panels += [(case["tests"][m], m) for m in methods]
        panels += [(_difference(truth, case["tests"][m]), f"|{m} − FFD|") for m in methods]
        for ax, (img, name) in zip(row, panels, strict=True):
            if img.ndim == 2:
                shown = ax.imshow(img, cmap="magma", vmin=0, vmax=255, interpolation="nearest")
            else:
                ax.imshow(img, interpolation="nearest")
            ax.set_title(name, fontsize=6)
            ax.set_axis_off()
        if crop is not None:
            _outline_crop(row[0], crop, 1.2)
    if shown is not None:
        bar = fig.colorbar(shown, ax=axes[:, -len(methods):].ravel().tolist(), shrink=0.7,
                           aspect=30)
        bar.set_label("|difference|, grey levels", fontsize=7)
        bar.ax.tick_params(labelsize=6)
    fig.suptitle(title, fontsize=8)
    return _png(fig, dpi=150)
