"""The comparison report: ``report.html`` and its figures from one sweep.

:func:`report` runs the sweep a paper needs (every makeup x every preset x intensities 0.5
and 1 x every method, 512 px, the whole image and the 4x zoom test, on Dask by default) and
writes, into one folder that appears whole (:func:`lianpu.comparison.sweep.compare`):

- ``compare.csv``, ``regions.csv``: the tables (:data:`lianpu.comparison.sweep.COLUMNS`);
- ``report.html``: what was swept and on which machine, versions, wall time and the CPU time
  per stage; per zoom a headline table of the medians over makeups with 95 % bootstrap
  intervals; the distributions over makeups as box plots; the Fig. 2 panels; captions
  that say how to read them;
- ``figures/``: the report's PNGs (``report-<metric>.png``, ``report-fig2.png``) and the
  sweep's ``metrics-vs-intensity.png``.

Statistics. A makeup is the unit of the distributions: each (method, zoom) gives one value
per makeup, the mean of its rows over the sweep's expressions and intensities (finite values
only: an exact result's PSNR is infinite). The headline value is the median over makeups;
its interval is the 2.5 and 97.5 percentiles of the medians of :data:`BOOTSTRAP` resamples
of the makeups with replacement (a percentile bootstrap, seeded, so a report is
reproducible).
"""

from __future__ import annotations

import html
import math
import os
import platform
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import NamedTuple

import numpy as np

__all__ = ["BOOTSTRAP", "METRICS", "QUICK", "TRUTH", "QuickSweep", "Sweep", "bootstrap_median",
           "per_makeup", "report", "summarize", "write_report"]

#: Resamples of the percentile bootstrap.
BOOTSTRAP = 2000
#: The metrics reported: column, name, unit (for axes and tables), whether higher is better.
METRICS = (("psnr", "PSNR", "dB", True), ("ssim", "SSIM", "", True),
           ("flip", "ꟻLIP", "0..1", False), ("contour_mean", "contour deviation", "px", False),
           ("edge_width", "edge width", "px", False),
           ("off_palette", "off-palette share", "%", False))
#: The headline row of the ground truth's own values (of the metrics it has).
TRUTH = "vector FFD (truth)"
_TRUTH_METRICS = ("edge_width", "off_palette")
#: The report sweep's defaults: 512 px, the whole image and the 4x zoom test.
RESOLUTION = 512
ZOOMS = (1, 4)


class QuickSweep(NamedTuple):
    """The small sweep of ``--quick``: the report's shape in a few minutes on 2 cores."""

    makeups: tuple[str, ...] = ("guan_yu", "bao_zheng", "sun_wukong", "dou_er_dun")
    expressions: tuple[str, ...] = ("angry", "happy", "surprise")
    intensities: tuple[float, ...] = (1.0,)
    resolution: int = 256


QUICK = QuickSweep()
#: The makeups of the Fig. 2 panels, when the sweep has them (else its first ones).
PANEL_MAKEUPS = ("guan_yu", "bao_zheng", "sun_wukong", "dou_er_dun")
_PANEL_EXPRESSIONS = ("angry", "surprise", "happy")
_VERSIONS = ("numpy", "scipy", "scikit-image", "opencv-python-headless", "opencv-python",
             "matplotlib", "dask", "distributed")


@dataclass
class Sweep:
    """What a report sweep ran and how long it took (:func:`write_report`'s context).

    Attributes
    ----------
    makeups, expressions, methods : list of str
    intensities : list of float
    resolutions, zooms : list of int
    flip : str
        Which rows measured ꟻLIP (:data:`lianpu.comparison.sweep.FLIP_ROWS`).
    backend : str
        What ran the jobs, in words.
    started : float
        Start, seconds since the epoch.
    wall_seconds : float
        Wall time of the jobs, s.
    bank, au_bank : str or None
        The banks' folders (None: bundled).
    """

    makeups: Sequence[str]
    expressions: Sequence[str]
    intensities: Sequence[float]
    methods: Sequence[str]
    resolutions: Sequence[int]
    zooms: Sequence[int]
    flip: str = "all"
    backend: str = ""
    started: float = field(default_factory=time.time)
    wall_seconds: float = math.nan
    bank: str | None = None
    au_bank: str | None = None


def bootstrap_median(values, *, resamples: int = BOOTSTRAP, level: float = 0.95,
                     seed: int = 0) -> tuple[float, float, float]:
    """The median of ``values`` and its percentile-bootstrap interval.

    Parameters
    ----------
    values : array-like of float
        One value per unit (a makeup); NaNs are left out.
    resamples : int, default :data:`BOOTSTRAP`
        Resamples with replacement.
    level : float, default 0.95
        Coverage of the interval.
    seed : int, default 0
        Of the resampling (a report is reproducible).

    Returns
    -------
    median, low, high : float
        NaN for no values; a single value is its own interval.

    Examples
    --------
    >>> bootstrap_median([1.0, 2.0, 3.0, 4.0, 100.0])[0]
    3.0
    """
    v = np.asarray(values, dtype=np.float64).ravel()
    v = v[~np.isnan(v)]
    if v.size == 0:
        return math.nan, math.nan, math.nan
    median = float(np.median(v))
    if v.size == 1:
        return median, median, median
    rng = np.random.default_rng(seed)
    medians = np.median(v[rng.integers(0, v.size, (resamples, v.size))], axis=1)
    tail = 50.0 * (1.0 - level)
    low, high = np.percentile(medians, [tail, 100.0 - tail])
    return median, float(low), float(high)


def per_makeup(rows: list[dict], key: str) -> dict[tuple[str, int], dict[str, float]]:
    """Each makeup's mean of ``key`` per (method, zoom), over expressions and intensities.

    Parameters
    ----------
    rows : list of dict
        The sweep table (:data:`lianpu.comparison.sweep.COLUMNS`).
    key : str
        A metric column.

    Returns
    -------
    dict
        ``(method, zoom) -> {makeup: mean}``, in table order; a makeup with no finite value
        of ``key`` is left out.
    """
    sums: dict[tuple[str, int], dict[str, list[float]]] = {}
    for r in rows:
        group = sums.setdefault((r["method"], int(r["zoom"])), {})
        values = group.setdefault(r["makeup"], [])
        if math.isfinite(r[key]):
            values.append(float(r[key]))
    return {k: {m: float(np.mean(v)) for m, v in g.items() if v} for k, g in sums.items()}


def summarize(rows: list[dict]) -> list[dict]:
    """The headline statistics: per method, zoom and metric, the median over makeups.

    Parameters
    ----------
    rows : list of dict
        The sweep table.

    Returns
    -------
    list of dict
        ``method, zoom, metric, makeups`` (how many had a finite value), ``median``,
        ``low``, ``high`` (:func:`bootstrap_median` of :func:`per_makeup`); the method
        :data:`TRUTH` holds the ground truth's own edge width and off-palette share.
    """
    # The truth's own edge width and off-palette share (antialiasing alone) are the floor a
    # method is read against: a row of their own, from the bitmap rows' truth columns.
    bitmap = set(_bitmap_methods(list(dict.fromkeys(r["method"] for r in rows))))
    truth = [{"method": TRUTH, "zoom": r["zoom"], "makeup": r["makeup"],
              **{k: r[f"{k}_truth"] for k in _TRUTH_METRICS}}
             for r in rows if r["method"] in bitmap]
    out = []
    for key, *_ in METRICS:
        for table in (truth, rows):
            if table is truth and key not in _TRUTH_METRICS:
                continue
            for (method, zoom), values in per_makeup(table, key).items():
                median, low, high = bootstrap_median(list(values.values()))
                out.append({"method": method, "zoom": zoom, "metric": key,
                            "makeups": len(values), "median": median, "low": low,
                            "high": high})
    return out


def report(out, *, quick: bool = False, makeups=None, expressions=None, intensities=None,
           methods=None, resolution: int | None = None, zooms=None, dask=True,
           jobs: int | None = None, flip: str = "whole", overwrite: bool = True, bank=None,
           au_bank=None, progress=None, announce=None, max_pixels: int | None = None,
           max_cases: int | None = None) -> list[dict]:
    """Run the report sweep and write ``report.html`` with its tables and figures.

    Parameters
    ----------
    out : path-like
        The report folder (written whole, as :func:`lianpu.comparison.sweep.compare`).
    quick : bool, default False
        The small sweep of :data:`QUICK` (4 makeups x 3 presets x intensity 1 at 256 px)
        instead of the full one, for a look in a few minutes; the options below still
        override it.
    makeups, expressions, methods : sequence of str, optional
        Every makeup, preset and method by default.
    intensities : sequence of float, optional
        ``(0.5, 1.0)`` by default.
    resolution : int, optional
        Image width, px; :data:`RESOLUTION` (512) by default.
    zooms : sequence of int, optional
        :data:`ZOOMS` (whole image and 4x) by default.
    dask : bool, str or distributed.Client, default True
        A Dask ``LocalCluster`` of ``jobs`` workers, a scheduler address or a client; False
        runs local processes instead (also the fallback when Dask is not installed).
    jobs : int, optional
        Local workers; one per CPU by default. One runs the sweep in this process (no
        cluster), unless ``dask`` is an address or a client.
    flip : {"all", "whole", "none"}, default "whole"
        Rows that measure ꟻLIP (:data:`lianpu.comparison.sweep.FLIP_ROWS`): by default the
        whole images, the viewing condition ꟻLIP models (67 pixels per degree); "all" adds
        the zoomed crops, a crop enlarged 4x being another viewing condition (about 8 % more
        time; the full sweep takes 23 minutes on 2 cores without them).
    overwrite : bool, default True
        Replace an earlier report in ``out``; False refuses a non-empty folder.
    bank, au_bank : str, optional
        Pattern and AU bank folders; the bundled ones by default.
    progress : bool, optional
        A progress bar of the jobs (see :func:`lianpu.comparison.sweep.compare`).
    announce : callable, optional
        Called with a line saying what will run, before it starts.
    max_pixels, max_cases : int, optional
        The sweep's budgets (:func:`lianpu.comparison.sweep.compare`); its defaults when
        None.

    Returns
    -------
    list of dict
        The sweep table.
    """
    from lianpu._util.budget import MAX_CASES, MAX_PIXELS
    from lianpu._util.optional import available
    from lianpu.comparison.sweep import compare

    if quick:
        makeups = QUICK.makeups if makeups is None else makeups
        expressions = QUICK.expressions if expressions is None else expressions
        intensities = QUICK.intensities if intensities is None else intensities
        resolution = QUICK.resolution if resolution is None else resolution
    jobs = jobs or os.cpu_count() or 1
    if dask is True and (jobs == 1 or not available("distributed")):
        dask = None  # one worker, or lianpu[dask] not installed: local, as the report says
    return compare(makeups, expressions, intensities, methods,
                   [RESOLUTION if resolution is None else resolution],
                   zooms=ZOOMS if zooms is None else zooms, out=out, overwrite=overwrite,
                   jobs=jobs, dask=dask or None, bank=bank,
                   au_bank=au_bank, progress=progress, flip=flip, report=True,
                   announce=announce,
                   max_pixels=MAX_PIXELS if max_pixels is None else max_pixels,
                   max_cases=MAX_CASES if max_cases is None else max_cases)


# -- writing ---------------------------------------------------------------------------------

def write_report(folder, rows: list[dict], sweep: Sweep) -> None:
    """Write ``report.html`` and ``figures/report-*.png`` of a finished sweep into ``folder``.

    Parameters
    ----------
    folder : path-like
        The (staged) report folder; ``compare.csv`` sits beside the HTML.
    rows : list of dict
        The sweep table.
    sweep : Sweep
        What ran.
    """
    from lianpu._util.files import write_atomic
    from lianpu.comparison.figures import box_figure, panels_figure

    folder = Path(folder)
    stats = summarize(rows)
    figures: list[tuple[str, str]] = []
    for key, name, unit, higher in METRICS:
        if not any(math.isfinite(r[key]) for r in rows):
            continue  # not measured (ꟻLIP with flip="none")
        png = f"figures/report-{key}.png"
        # "FLIP" in figures: the CJK font the panels use has no reversed F
        write_atomic(folder / png, box_figure(rows, key, _label(name.replace("ꟻ", "F"), unit),
                                              higher=higher, percent=unit == "%"))
        figures.append((png, _box_caption(name, unit, higher, sweep)))
    panels = _panels(rows, sweep)
    if panels is not None:
        write_atomic(folder / "figures" / "report-fig2.png",
                     panels_figure(panels["cases"], panels["crop"], panels["zoom"],
                                   panels["title"]))
    write_atomic(folder / "report.html", _html(rows, stats, sweep, figures, panels))


def _label(name: str, unit: str) -> str:
    return f"{name}, {unit}" if unit and unit != "0..1" else (f"{name} (0..1)" if unit
                                                                else name)


def _bitmap_methods(methods: Sequence[str]) -> list[str]:
    from lianpu.comparison.vector import is_vector_method

    return [m for m in methods if not is_vector_method(m)]


def _panels(rows: list[dict], sweep: Sweep) -> dict | None:
    """The Fig. 2 images of up to four makeups (None without a bitmap method).

    Per makeup: the neutral image, the vector truth and the best and worst bitmap method (by
    median PSNR over makeups at the panel zoom), as crops at that zoom.
    """
    from lianpu.comparison.sweep import _crop_box, _scene, run_job

    bitmap = _bitmap_methods(sweep.methods)
    if not bitmap:
        return None
    zoom = max(sweep.zooms)
    means = per_makeup(rows, "psnr")
    psnr = {m: bootstrap_median(list(means.get((m, zoom), {}).values()))[0] for m in bitmap}
    ranked = sorted(bitmap, key=lambda m: -psnr[m] if math.isfinite(psnr[m]) else math.inf)
    shown = list(dict.fromkeys([ranked[0], ranked[-1]]))
    makeups = [m for m in PANEL_MAKEUPS if m in sweep.makeups]
    makeups += [m for m in sweep.makeups if m not in makeups]
    expression = next((e for e in _PANEL_EXPRESSIONS if e in sweep.expressions),
                      sweep.expressions[0])
    intensity, resolution = max(sweep.intensities), sweep.resolutions[0]
    cases = []
    for makeup in makeups[:4]:
        res = run_job(makeup, expression, intensity, resolution, tuple(shown), (zoom,),
                      sweep.bank, sweep.au_bank, figure=True, flip="none")
        scene = _scene(makeup, resolution, sweep.bank, sweep.au_bank)
        cases.append({"makeup": scene.makeup, "neutral": scene.image,
                      "truth": res["images"][shown[0]][0],
                      "tests": {m: res["images"][m][1] for m in shown}})
    r0, r1, c0, c1 = _crop_box(resolution)
    return {"cases": cases, "crop": (r0, r1, c0, c1) if zoom > 1 else None, "zoom": zoom,
            "title": f"{expression} at {intensity:g}, {resolution} px"
                     + (f", the eye crop enlarged {zoom}x" if zoom > 1 else ""),
            "psnr": {m: psnr[m] for m in shown}}


def _box_caption(name: str, unit: str, higher: bool, sweep: Sweep) -> str:
    better = "higher is better" if higher else "lower is better"
    zooms = ", ".join("the whole image" if z == 1 else f"the {z}x eye crop" for z in sweep.zooms)
    return (f"{name}{f' ({unit})' if unit and unit != '0..1' else ''}, {better}. One box per "
            f"method and zoom ({zooms}): each makeup contributes its mean over the sweep's "
            f"{len(sweep.expressions)} expressions and {len(sweep.intensities)} intensities, so "
            f"a box shows the spread over {len(sweep.makeups)} makeups (line: median; box: "
            "quartiles; whiskers: 1.5 interquartile ranges; dots: makeups beyond). Bitmap "
            "methods are measured against the vector FFD, the vector shortcuts against the "
            "exactly deformed curves of the motion they approximate.")


# -- HTML ------------------------------------------------------------------------------------

_CSS = """
body { font: 15px/1.5 system-ui, sans-serif; max-width: 72rem; margin: 2rem auto;
       padding: 0 1rem; color: #222; }
table { border-collapse: collapse; margin: 1rem 0; font-size: 13px; }
th, td { padding: 0.2rem 0.6rem; border-bottom: 1px solid #ddd; text-align: right; }
th:first-child, td:first-child { text-align: left; }
td.best { font-weight: 600; }
figure { margin: 1.5rem 0; } figure img { max-width: 100%; }
figcaption { font-size: 13px; color: #444; max-width: 48rem; }
.small { font-size: 13px; color: #555; }
"""


def _fmt(v: float, unit: str) -> str:
    if not math.isfinite(v):
        return "–" if math.isnan(v) else ("∞" if v > 0 else "−∞")
    if unit == "%":
        return f"{100 * v:.2f}"
    return f"{v:.2f}" if unit in ("dB", "px") else f"{v:.3f}"


def _headline(stats: list[dict], zoom: int, methods: Sequence[str]) -> str:
    from lianpu.comparison.vector import is_vector_method

    by = {(s["method"], s["metric"]): s for s in stats if s["zoom"] == zoom}
    shown = [m for m in METRICS if any(math.isfinite(by[(x, m[0])]["median"])
                                       for x in methods if (x, m[0]) in by)]
    best = {}
    for key, _, _, higher in shown:
        vals = [by[(x, key)]["median"] for x in _bitmap_methods(methods) if (x, key) in by]
        vals = [v for v in vals if math.isfinite(v)]
        if vals:
            best[key] = max(vals) if higher else min(vals)
    head = "".join(f"<th>{html.escape(_label(n, u))}</th>" for _, n, u, _ in shown)
    body = []
    for x in [TRUTH, *methods]:
        cells = []
        for key, _, unit, _ in shown:
            s = by.get((x, key))
            if s is None:
                cells.append("<td>–</td>")
                continue
            mark = (' class="best"' if best.get(key) == s["median"]
                    and not is_vector_method(x) else "")
            interval = ("" if not math.isfinite(s["low"]) or s["low"] == s["high"] else
                        f' <span class="small">[{_fmt(s["low"], unit)}, '
                        f'{_fmt(s["high"], unit)}]</span>')
            cells.append(f"<td{mark}>{_fmt(s['median'], unit)}{interval}</td>")
        body.append(f"<tr><td>{html.escape(x)}</td>{''.join(cells)}</tr>")
    where = "the whole image" if zoom == 1 else f"the eye crop enlarged {zoom}x"
    return (f"<h3>{where.capitalize()}</h3><table><tr><th>method</th>{head}</tr>"
            f"{''.join(body)}</table>")


def _stages(rows: list[dict]) -> dict[str, float]:
    """CPU seconds per stage over the sweep (module :mod:`lianpu.comparison.sweep` notes)."""
    from lianpu.comparison.vector import is_vector_method

    jobs, warps = {}, {}
    metrics = 0.0
    for r in rows:
        job = (r["makeup"], r["expression"], r["intensity"], r["resolution"])
        jobs[job] = r["render_seconds"]
        warps[(job, r["method"])] = (is_vector_method(r["method"]), r["seconds"])
        metrics += r["metrics_seconds"]
    return {"render (ground truth, every zoom)": sum(jobs.values()),
            "bitmap warps": sum(s for v, s in warps.values() if not v),
            "vector shortcuts": sum(s for v, s in warps.values() if v),
            "metrics": metrics}


def _versions() -> list[tuple[str, str]]:
    from importlib.metadata import PackageNotFoundError, version

    import lianpu

    found = [("lianpu", lianpu.__version__), ("python", platform.python_version())]
    for name in _VERSIONS:
        try:
            found.append((name, version(name)))
        except PackageNotFoundError:
            continue
    return found


def _cpu() -> str:
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def _table(pairs) -> str:
    return "<table>" + "".join(f"<tr><td>{html.escape(str(a))}</td><td>{html.escape(str(b))}"
                               f"</td></tr>" for a, b in pairs) + "</table>"


def _html(rows: list[dict], stats: list[dict], sweep: Sweep, figures: list[tuple[str, str]],
          panels: dict | None) -> str:
    jobs = len({(r["makeup"], r["expression"], r["intensity"], r["resolution"]) for r in rows})
    stages = _stages(rows)
    cpu = sum(stages.values())
    when = time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime(sweep.started))
    flip_rows = {"all": "every row", "whole": "the whole images only",
                 "none": "not measured"}[sweep.flip]
    what = [("makeups", f"{len(sweep.makeups)}: {', '.join(sweep.makeups)}"),
            ("expressions", ", ".join(sweep.expressions)),
            ("intensities", ", ".join(f"{i:g}" for i in sweep.intensities)),
            ("methods", f"{len(sweep.methods)}: {', '.join(sweep.methods)}"),
            ("resolution", ", ".join(f"{r} px wide" for r in sweep.resolutions)),
            ("zooms", ", ".join("whole image" if z == 1 else f"{z}x eye crop"
                                for z in sweep.zooms)),
            ("ꟻLIP measured on", flip_rows),
            ("jobs, rows", f"{jobs} jobs, {len(rows)} rows"),
            ("ran on", sweep.backend),
            ("started", when),
            ("wall time", f"{sweep.wall_seconds / 60:.1f} min ({sweep.wall_seconds:.0f} s)")]
    stage_rows = [(k, f"{v:.0f} s ({100 * v / cpu:.0f} %)" if cpu else f"{v:.0f} s")
                  for k, v in stages.items()]
    machine = [("platform", platform.platform()), ("CPU", _cpu()),
               ("logical CPUs", os.cpu_count())]
    parts = [f"<!doctype html><html lang=en><head><meta charset=utf-8>"
             f"<title>lianpu comparison report</title><style>{_CSS}</style></head><body>",
             "<h1>FFD against bitmap warps</h1>",
             f"<p class=small>lianpu comparison report, {html.escape(when)}. The tables are "
             "<a href='compare.csv'>compare.csv</a> (one row per case, method and zoom) and "
             "<a href='regions.csv'>regions.csv</a> (per colour region).</p>",
             "<h2>The sweep</h2>", _table(what),
             "<h3>CPU time per stage</h3>", _table(stage_rows),
             "<h2>Headline: medians over makeups</h2>",
             "<p>Each cell is the median over makeups of the makeup's mean over expressions "
             f"and intensities, with its 95 % percentile-bootstrap interval ({BOOTSTRAP} "
             "resamples of the makeups). Bold: the best bitmap method. The first row is the "
             "ground truth's own edge width and off-palette share (antialiasing alone), the "
             "floor to read the others against. Off-palette share in "
             "%; contour deviation and edge width in pixels of the image measured (at a zoom, "
             "pixels of the enlarged crop).</p>"]
    parts += [_headline(stats, z, sweep.methods) for z in sweep.zooms]
    parts.append("<h2>Distributions over makeups</h2>")
    for png, caption in figures:
        parts.append(f"<figure><img src='{png}' alt='{html.escape(caption[:60])}'>"
                     f"<figcaption>{html.escape(caption)}</figcaption></figure>")
    if panels is not None:
        names = " and ".join(f"{m} ({v:.1f} dB median PSNR)" for m, v in panels["psnr"].items())
        parts += ["<h2>Fig. 2: what the numbers look like</h2>",
                  "<figure><img src='figures/report-fig2.png' alt='Fig. 2 panels'>"
                  f"<figcaption>{html.escape(_fig2_caption(panels, names))}</figcaption>"
                  "</figure>"]
    parts += ["<h2>Against intensity</h2>",
              "<figure><img src='figures/metrics-vs-intensity.png' alt='metrics against "
              "intensity'><figcaption>Each metric of the whole image against the global "
              "intensity, averaged over makeups and expressions (the sweep's intensities): the "
              "bitmap error grows with the motion."
              "</figcaption></figure>",
              "<h2>How to read it</h2>", _reading(),
              "<h2>Machine and versions</h2>", _table(machine), _table(_versions()),
              "</body></html>\n"]
    return "\n".join(parts)


def _fig2_caption(panels: dict, names: str) -> str:
    from lianpu.comparison.figures import GHOSTING

    crop = ("The first column is the neutral makeup with the crop's place on the face "
            "outlined; the others are that crop enlarged "
            f"{panels['zoom']}x: the vector FFD redrawn at the zoom, and the bitmap warps "
            "upscaled bicubically as a viewer zooms. " if panels["crop"] is not None else "")
    return (f"{panels['title']}. {crop}The bitmap methods shown are the best and the worst by "
            f"median PSNR over makeups at this zoom: {names}. The |difference| columns are the "
            "largest of the three channel differences from the vector FFD, in grey levels "
            f"(colour bar). {GHOSTING} Its edges stay one antialiased pixel wide at any "
            "zoom, where the upscaled bitmap's blur grows with the zoom.")


def _reading() -> str:
    items = [
        "<b>Methods.</b> nearest, bilinear, bicubic and lanczos resample the neutral raster "
        "through the expression's own FFD inverted exactly (only resampling differs from the "
        "vector result); tps, piecewise_affine, field_remap, mls_* and arap are landmark "
        "warps, as morphing and puppet tools do, driven by the landmarks the FFD moves; "
        "vector_points@TOL (flatten within TOL canvas units, then deform the points) and "
        "vector_controls (deform the Bézier control points) are the vector shortcuts.",
        "<b>PSNR, SSIM</b> (scikit-image's definitions, 7 x 7 window) of the RGB image "
        "against the truth.",
        "<b>ꟻLIP</b> (NVIDIA's LDR-ꟻLIP at 67 pixels per degree, computed by "
        "lianpu.comparison.ldr_flip): the mean perceived "
        "difference, 0 none, 1 the largest.",
        "<b>Contour deviation</b>: the mean distance between the 0.5 outlines of each colour "
        "region in the truth and in the image, both directions pooled, weighted by outline "
        "length; <b>edge width</b>: the 10-90 % transition width across those outlines "
        "(about 0.8 px for an exact antialiased edge; blur and upscaling widen it).",
        "<b>Off-palette share</b>: pixels whose colour is neither a palette colour nor a "
        "blend of two colours that touch in the truth (new colours the warp invented).",
    ]
    return "<ul>" + "".join(f"<li>{i}</li>" for i in items) + "</ul>"
