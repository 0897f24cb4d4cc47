"""Matplotlib figures of patterns and makeups, with the method's construction on top.

The fill is the reference raster (:mod:`lianpu.render.raster`), so what the figure shows is what
is measured; on top of it go, as asked, the Bézier curves and their control polygons, the
flattened points that the lattices move, and the lattice boxes of the pattern classes:
the three stages of Cai & Yu's Fig. 1/4/5 (outline, subdivided points, filled pattern).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from lianpu._util.optional import require
from lianpu._util.validate import is_int, is_number
from lianpu.bank.drawing import Drawing
from lianpu.bank.makeup import Makeup
from lianpu.bank.pattern import Pattern
from lianpu.bank.schema import CANVAS
from lianpu.errors import InputError
from lianpu.render.labels import cjk_font
from lianpu.render.raster import rasterize_makeup, rasterize_pattern

__all__ = ["plot", "plot_fit", "use_cjk_font"]


def use_cjk_font() -> str | None:
    """Let matplotlib draw Chinese: the CJK font of the contact sheets, first in sans-serif.

    :func:`plot` calls it; call it before your own figures with Chinese titles. Without a
    CJK font (:func:`lianpu.render.labels.cjk_font`; on Debian ``fonts-noto-cjk``) nothing
    changes and matplotlib draws empty boxes for the glyphs it lacks.

    Returns
    -------
    str or None
        The font family now first, or None when there is no CJK font.
    """
    path = cjk_font()
    if path is None:
        return None
    font_manager = require("matplotlib.font_manager", "lianpu.render.plot")
    rc = require("matplotlib", "lianpu.render.plot").rcParams
    font_manager.fontManager.addfont(str(path))
    family = font_manager.FontProperties(fname=str(path)).get_name()
    if rc["font.sans-serif"][:1] != [family]:
        rc["font.sans-serif"] = [family, *[f for f in rc["font.sans-serif"] if f != family]]
    return family


def _painted(obj) -> list[Pattern]:
    if isinstance(obj, Pattern):
        return [obj]
    if isinstance(obj, Drawing):
        return []  # no bank patterns: only its shapes (the fill, and ``points``)
    return [p for layer in obj.layers for p in layer.painted]


def plot(
    obj: Pattern | Makeup | Drawing,
    ax=None,
    *,
    fill: bool = True,
    size: int = 400,
    curves: bool = False,
    control: bool = False,
    points: float | None = None,
    boxes: Mapping[str, tuple[float, float, float, float]] | None = None,
    crop: bool = False,
    title: bool = True,
):
    """Draw a pattern or a makeup on matplotlib axes.

    Parameters
    ----------
    obj : Pattern, Makeup or Drawing
        What to draw (a drawing: a deformed makeup from :func:`lianpu.express`; its
        ``curves``, ``control`` and ``boxes`` are those of bank patterns, so not drawn).
    ax : matplotlib.axes.Axes, optional
        Where; a new figure when omitted.
    fill : bool, default True
        Show the filled reference raster.
    size : int, default 400
        Raster width, px.
    curves : bool, default False
        Draw the Bézier curves as thin lines.
    control : bool, default False
        Draw the control polygons and control points.
    points : float, optional
        Flatten with this tolerance (canvas units) and draw the polyline vertices.
    boxes : mapping of str to (x0, y0, x1, y1), optional
        Lattice boxes to draw, by class (e.g. ``{c: bank.class_box(c) for c in ...}``);
        boxes of mirrored classes are drawn mirrored too.
    crop : bool, default False
        Zoom to the drawn patterns instead of the whole canvas.
    title : bool, default True
        Set the axes title to the names, Chinese and English (:func:`use_cjk_font`; the
        English name only when no CJK font is installed).

    Returns
    -------
    matplotlib.axes.Axes
        The axes drawn on.
    """
    if not isinstance(obj, (Pattern, Makeup, Drawing)):
        raise InputError(f"obj: expected a Pattern, a Makeup or a Drawing, got "
                         f"{type(obj).__name__}")
    plt = require("matplotlib.pyplot", "lianpu.render.plot")
    cjk = use_cjk_font() is not None
    Rectangle = require("matplotlib.patches", "lianpu.render.plot").Rectangle

    if ax is None:
        _, ax = plt.subplots(figsize=(4, 5))
    x0, y0, w, h = CANVAS
    painted = _painted(obj)
    if fill:
        if isinstance(obj, Pattern):
            img = rasterize_pattern(obj, size)
        else:
            img = rasterize_makeup(obj, size)
        ax.imshow(img, extent=(x0, x0 + w, y0 + h, y0), interpolation="antialiased")
    t = np.linspace(0.0, 1.0, 24)[:, None]
    basis = np.hstack([(1 - t) ** 3, 3 * (1 - t) ** 2 * t, 3 * (1 - t) * t**2, t**3])
    for p in painted:
        for sub in p.subpaths:
            if curves:
                xy = np.einsum("tk,skd->std", basis, sub).reshape(-1, 2)
                ax.plot(xy[:, 0], xy[:, 1], color="#2c7fb8", lw=0.8)
            if control:
                ctrl = sub.reshape(-1, 2)
                ax.plot(ctrl[:, 0], ctrl[:, 1], color="#7f7f7f", lw=0.5, ls="--")
                ax.plot(sub[:, 0, 0], sub[:, 0, 1], "o", ms=2.5, color="#d95f02")
                ax.plot(sub[:, 1:3, 0].ravel(), sub[:, 1:3, 1].ravel(), "s", ms=1.8,
                        color="#7f7f7f")
        if points is not None:
            for poly in p.flatten(points):
                ax.plot(poly[:, 0], poly[:, 1], ".", ms=2.0, color="#1b9e77")
    if points is not None and isinstance(obj, Drawing):
        flat = obj.polylines(points)
        ax.plot(flat.points[:, 0], flat.points[:, 1], ".", ms=2.0, color="#1b9e77")
    if boxes:
        classes = {p.class_: p.side for p in painted}
        for cls, box in boxes.items():
            if cls not in classes:
                continue
            bx0, by0, bx1, by1 = box
            rects = [(bx0, bx1)]
            if classes[cls] in ("right", "left"):
                rects.append((1000.0 - bx1, 1000.0 - bx0))
            for a, b in rects:
                ax.add_patch(Rectangle((a, by0), b - a, by1 - by0, fill=False, ec="#c0392b",
                                       lw=1.0, ls="--"))
    if crop and painted:
        boxes_ = [q.bounds for q in painted]
        bx0, by0 = min(b[0] for b in boxes_), min(b[1] for b in boxes_)
        bx1, by1 = max(b[2] for b in boxes_), max(b[3] for b in boxes_)
        m = 0.08 * max(bx1 - bx0, by1 - by0, 1.0)
        ax.set_xlim(bx0 - m, bx1 + m)
        ax.set_ylim(by1 + m, by0 - m)
    else:
        ax.set_xlim(x0, x0 + w)
        ax.set_ylim(y0 + h, y0)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    if title:
        full = obj.title if isinstance(obj, (Pattern, Makeup, Drawing)) else ""
        name = obj.name_en if isinstance(obj, (Pattern, Makeup)) else full.split(" ", 1)[-1]
        ax.set_title(full if cjk else name, fontsize=9)
    return ax


def plot_fit(au: str, au_bank=None, *, ax=None, every: int = 4, scale: float = 1.0):
    """The fitted action of one AU beside the measured motion it was fitted to: quivers.

    At every ``every``-th pattern point that moves by more than half a canvas unit, of each
    class the AU moves (the left instances are the right ones mirrored, so only the fitted
    instances are drawn): the measured FaceKit motion times the opera gain as broad grey
    arrows, the fitted lattice action's motion as thin red ones on top, at true length
    (``scale`` 1), over the canvas outline. The title gives the cosine of the two fields
    over all their points (:func:`lianpu.au.fit.fit_table` gives it per class).

    Parameters
    ----------
    au : str
        A fitted AU, e.g. ``"AU12R"`` (``au_bank/fit/fit.toml`` lists them).
    au_bank : AUBank, optional
        The bank; the bundled one by default.
    ax : matplotlib Axes, optional
        Where to draw; a new figure by default.
    every : int, default 4
        Draw every n-th point.
    scale : float, default 1
        Arrow length per canvas unit of motion.

    Returns
    -------
    matplotlib Axes

    Raises
    ------
    InputError
        ``au`` is not fitted in the bank, or ``every`` or ``scale`` is not positive.
    """
    from lianpu._kernels import flatten_cubics
    from lianpu.au.fit import fit_fields
    from lianpu.bank.patternbank import PatternBank

    plt = require("matplotlib.pyplot", "lianpu.render.plot")
    if not is_int(every) or every < 1:
        raise InputError(f"every: expected a positive integer, got {every!r}")
    if not is_number(scale) or not scale > 0:
        raise InputError(f"scale: expected a positive number, got {scale!r}")
    fields = fit_fields(au_bank, au)
    if not fields:
        fitted = sorted({f.au for f in fit_fields(au_bank)})
        raise InputError(f"au: expected a fitted AU, one of {fitted}, got {au!r}")
    if ax is None:
        _, ax = plt.subplots(figsize=(4, 5))
    for sub in PatternBank().canvas.outline:
        line = flatten_cubics(sub, 1.0)[0]
        ax.plot(line[:, 0], line[:, 1], color="0.6", lw=0.8)
    p = np.vstack([f.points for f in fields])
    m = np.vstack([f.measured for f in fields])
    d = np.vstack([f.fitted for f in fields])
    # Points that move by less than half a unit would be dots: left out, then every n-th.
    keep = np.flatnonzero(np.maximum(np.hypot(*m.T), np.hypot(*d.T)) > 0.5)[::every]
    p, m, d = p[keep], m[keep] * scale, d[keep] * scale
    kw = dict(angles="xy", scale_units="xy", scale=1.0)
    # Measured: broad and grey underneath; fitted: thin and red on top, so both show.
    ax.quiver(p[:, 0], p[:, 1], m[:, 0], m[:, 1], color="0.55", width=0.009, alpha=0.8,
              label="measured", **kw)
    ax.quiver(p[:, 0], p[:, 1], d[:, 0], d[:, 1], color="#c0392b", width=0.003,
              label="fitted", **kw)
    all_m = np.vstack([f.measured for f in fields])
    all_d = np.vstack([f.fitted for f in fields])
    cos = float((all_m * all_d).sum() / (np.linalg.norm(all_m) * np.linalg.norm(all_d)))
    ax.set_title(f"{au}: cosine {cos:.2f}", fontsize=9)
    ax.set_xlim(0, CANVAS[2])
    ax.set_ylim(CANVAS[3], 0)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    return ax
