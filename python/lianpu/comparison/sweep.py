"""FFD versus bitmap deformation, measured: sweeps, the tidy table and its figures.

A sweep is makeups x expressions x intensities x resolutions (one *job* each, run serially,
in local processes or on Dask) x methods x zooms (one *row* each). A job renders the
neutral makeup once (:class:`lianpu.comparison.bitmap.Scene`), deforms the vector makeup and
renders the ground truth with the exact-area rasteriser, then warps the neutral raster by
every method and measures it (:mod:`lianpu.comparison.metrics`):

- ``zoom = 1``: the whole image.
- ``zoom = z > 1``: a crop around the right eye and brow (:data:`CROP`, canvas units,
  snapped to whole pixels): the vector makeup re-rendered at ``z`` times the resolution over
  that window, against the bitmap's crop upscaled ``z`` times (bicubic, as a viewer zooms).

Vector methods (:mod:`lianpu.comparison.vector`: ``vector_points@TOL``, ``vector_controls``)
are rows of the same table: their deformed drawing is rasterised like the truth, at zoom
``z`` re-rendered over the crop (a vector image is drawn again, not upscaled), and measured
by the same metrics against the exactly deformed curves of the motion they approximate, the
class lattices alone (:meth:`~lianpu.comparison.vector.VectorMakeup.exact_drawing`: their
question is the flattening, so the coupled layers and rigid emblems of the rig, which no
shortcut has, are left out of both sides); ``deviation_max`` and ``deviation_mean`` give
how far their curves lie from the exactly deformed ones, px at the job's resolution (the
same on every zoom row of a method; NaN for bitmap methods).

Columns of the table (:data:`COLUMNS`): the case, the metrics, and the time of each stage,
seconds: ``seconds`` (this row's warp: map building and resampling, the neutral raster
excluded; for a vector method its deformation and rasterisation at zoom 1),
``deform_seconds`` (a vector method's deformation of its points alone, one frame; NaN for
bitmap methods), ``vector_seconds`` (deforming the vector makeup and rendering it at zoom 1),
``render_seconds`` (all of the job's ground truth: the deformation, the whole image and every
zoom view; the same on each row of a job) and ``metrics_seconds`` (this row's measurement,
with its equal share of the truth's reference features at its zoom and, for a vector
method, of its deviation from the exact curves). The render stage's share
of a job is ``render_seconds`` over itself plus the job's warps and measurements. Every value
but the timings is deterministic, whatever the backend.
"""

from __future__ import annotations

import contextlib
import csv
import functools
import io
import math
import os
import time
from collections.abc import Iterable, Iterator, Sequence
from pathlib import Path

import numpy as np

from lianpu._util import budget as _budget
from lianpu._util.budget import MAX_CASES, MAX_PIXELS
from lianpu._util.files import excerpt
from lianpu._util.optional import available, require
from lianpu._util.progress import bar
from lianpu._util.validate import is_int, is_number
from lianpu.errors import InputError

__all__ = ["COLUMNS", "CROP", "FLIP_ROWS", "REGION_COLUMNS", "WORKER_ENV", "compare",
           "equal_tables", "local_cluster", "read_csv", "run_job"]

#: The table's columns, in order (module notes).
COLUMNS = ("makeup", "expression", "intensity", "method", "resolution", "zoom", "psnr",
           "ssim", "flip", "off_palette", "off_palette_truth", "edge_width", "edge_width_truth",
           "contour_mean", "contour_hausdorff", "deviation_max", "deviation_mean", "seconds",
           "deform_seconds", "vector_seconds", "render_seconds", "metrics_seconds")
#: The per-region table's columns, in order (``colour`` is the region's ``"#rrggbb"``).
REGION_COLUMNS = ("makeup", "expression", "intensity", "method", "resolution", "zoom",
                  "colour", "length", "edge_width", "edge_width_truth", "contour_mean",
                  "contour_hausdorff")
#: Zoom-test window ``(x0, y0, width, height)``, canvas units: the right brow and eye.
CROP = (200.0, 450.0, 250.0, 250.0)
DEFAULT_INTENSITIES = (0.5, 1.0)
DEFAULT_RESOLUTIONS = (256,)
DEFAULT_ZOOMS = (1, 4, 8)
_TIMING = ("seconds", "deform_seconds", "vector_seconds", "render_seconds", "metrics_seconds")
#: The choices of which rows measure ꟻLIP: every row, the whole images (zoom 1), none.
FLIP_ROWS = ("all", "whole", "none")
#: The environment a LocalCluster's worker processes start with (:func:`local_cluster`).
#: Dask sets ``MALLOC_TRIM_THRESHOLD_`` to 64 KiB, which also fixes glibc's mmap threshold at
#: 128 KiB: every image-sized temporary of a job is then mapped and unmapped afresh, and page
#: faults took 22 to 28 % of the CPU of the full report sweep (sys 982 s of 3555 s).
#: Thresholds above the images' sizes let a worker reuse its memory: one 512-px job of ma_wu
#: took 18.7 s user and 0.1 s sys with them, 22.5 and 6.3 s with Dask's. glibc reads them
#: when a process starts, so the workers must be spawned with them (a Nanny's ``env`` is
#: applied inside the running worker, too late).
WORKER_ENV = {"MALLOC_TRIM_THRESHOLD_": str(2**30), "MALLOC_MMAP_THRESHOLD_": str(2**25)}
#: Seconds to wait for a Dask scheduler to answer before the address is refused.
DASK_CONNECT_TIMEOUT = 5.0


@functools.lru_cache(maxsize=4)
def _banks(bank: str | None, au_bank: str | None):
    from lianpu.au.aubank import AUBank, bank_au_folder
    from lianpu.bank.patternbank import PatternBank

    # Without an AU bank, the --bank folder's own au_bank/ when it has one (lianpu import).
    return ((PatternBank(bank) if bank else PatternBank()),
            AUBank(au_bank if au_bank is not None else bank_au_folder(bank)))


@functools.lru_cache(maxsize=8)
def _scene(makeup: str, resolution: int, bank: str | None, au_bank: str | None):
    from lianpu.comparison.bitmap import Scene

    pb, ab = _banks(bank, au_bank)
    return Scene(pb.makeup(makeup), resolution, au_bank=ab)


@functools.lru_cache(maxsize=8)
def _vector(makeup: str, bank: str | None, au_bank: str | None):
    from lianpu.comparison.vector import VectorMakeup
    from lianpu.rig.express import MakeupRig

    pb, ab = _banks(bank, au_bank)
    return VectorMakeup(MakeupRig(pb.makeup(makeup), ab))


def _render_view(drawing, size: int, view, background: str) -> np.ndarray:
    from lianpu.render.raster import rasterize_makeup

    return rasterize_makeup(drawing, size, view=view, tol=0.01 * view[2] / size,
                            background=background)[..., :3]


def _crop_box(resolution: int) -> tuple[int, int, int, int]:
    s = resolution / 1000.0
    x0, y0, w, h = CROP
    c0, r0 = round(x0 * s), round(y0 * s)
    return r0, r0 + max(4, round(h * s)), c0, c0 + max(4, round(w * s))


def run_job(makeup: str, expression: str, intensity: float, resolution: int,
            methods: Sequence[str], zooms: Sequence[int], bank: str | None = None,
            au_bank: str | None = None, figure: bool = False, flip: str = "all") -> dict:
    """One job of a sweep: every method and zoom of one makeup, expression, intensity, size.

    Parameters
    ----------
    makeup : str
        Makeup id.
    expression : str
        A preset name or AU spec (:func:`lianpu.au.expression.parse_expression`).
    intensity : float
        Global intensity 0..1.
    resolution : int
        Image width, px.
    methods : sequence of str
        Bitmap methods (:data:`lianpu.comparison.bitmap.METHODS`) and vector methods
        (:func:`lianpu.comparison.vector.parse_vector_method`).
    zooms : sequence of int
        1 for the whole image, larger for the zoom test.
    bank, au_bank : str, optional
        Folders; the bundled banks by default.
    figure : bool, default False
        Also return the images of the side-by-side figure.
    flip : {"all", "whole", "none"}, default "all"
        Rows that measure ꟻLIP: every row, the whole-image rows (zoom 1) only, or none
        (NaN). It is the costliest metric (:data:`FLIP_ROWS`).

    Returns
    -------
    dict
        ``rows`` and ``regions`` (lists of dicts, :data:`COLUMNS`, :data:`REGION_COLUMNS`;
        a region is named by its palette colour, ``"#rrggbb"``)
        and, with ``figure``, ``images``: method -> (truth crop, bitmap crop) at the first
        zoom above 1 (or the whole image), ``neutral`` (the whole neutral image) and
        ``crop`` (the crop's rows and columns ``(r0, r1, c0, c1)`` in it, None without a
        zoom).
    """
    import cv2

    from lianpu.au.expression import parse_expression
    from lianpu.comparison.bitmap import warp
    from lianpu.comparison.metrics import Reference, measure, palette_members, palette_rgb
    from lianpu.comparison.vector import is_vector_method
    from lianpu.render.raster import rasterize_makeup

    _check_flip(flip)
    _, ab = _banks(bank, au_bank)
    scene = _scene(makeup, resolution, bank, au_bank)
    expr = parse_expression(expression, ab, intensity)
    t0 = time.perf_counter()
    deformed = scene.rig.drawing(expr)
    truth = rasterize_makeup(deformed, resolution, background=scene.background)[..., :3]
    vector_seconds = time.perf_counter() - t0
    colours = [scene.background, *scene.rig.layout.fills]
    palette = palette_rgb(list(dict.fromkeys(colours)))
    members = palette_members(list(dict.fromkeys(colours)))
    r0, r1, c0, c1 = _crop_box(resolution)
    s = resolution / 1000.0
    view = (c0 / s, r0 / s, (c1 - c0) / s, (r1 - r0) / s)
    truths = {1: truth}
    for z in zooms:
        if z != 1:
            truths[z] = _render_view(deformed, (c1 - c0) * z, view, scene.background)
    render_seconds = time.perf_counter() - t0
    refs, ref_seconds = {}, {}
    for z, t in truths.items():
        t1 = time.perf_counter()
        refs[z] = Reference(t, palette, members)
        ref_seconds[z] = (time.perf_counter() - t1) / max(1, len(methods))
    fig_zoom = next((z for z in zooms if z != 1), 1)
    rows: list[dict] = []
    regions: list[dict] = []
    images: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    case: dict[str, object] = {"makeup": makeup, "expression": expression,
                               "intensity": float(intensity), "resolution": int(resolution)}
    # The vector shortcuts deform by the class lattices alone (their question is the
    # flattening, not the coupling of layers or the rigid emblems the rig adds): their
    # rows are measured against the exactly deformed curves of that motion, drawn once.
    vector_truth: dict[int, np.ndarray] = {}
    vector_refs: dict[int, Reference] = {}
    vector_share = 0.0
    vector_methods = sum(map(is_vector_method, methods))
    if vector_methods:
        t1 = time.perf_counter()
        exact = _vector(makeup, bank, au_bank).exact_drawing(expr, resolution)
        vector_truth[1] = rasterize_makeup(exact, resolution,
                                           background=scene.background)[..., :3]
        for z in zooms:
            if z != 1:
                vector_truth[z] = _render_view(exact, (c1 - c0) * z, view, scene.background)
        vector_refs = {z: Reference(t, palette, members) for z, t in vector_truth.items()}
        vector_share = (time.perf_counter() - t1) / len(zooms) / vector_methods
    for method in methods:
        vector = is_vector_method(method)
        extra: dict[str, float] = {"deviation_max": math.nan, "deviation_mean": math.nan,
                                   "deform_seconds": math.nan}
        if vector:
            _vector(makeup, bank, au_bank).prepare(method)  # binding is not a frame's work
        t0 = time.perf_counter()
        if vector:
            drawing, extra["deform_seconds"] = _vector(makeup, bank, au_bank).drawing(method,
                                                                                     expr)
            image = rasterize_makeup(drawing, resolution, background=scene.background)[..., :3]
        else:
            image = warp(scene, expr, method)
        seconds = time.perf_counter() - t0
        share = 0.0
        if vector:
            t1 = time.perf_counter()
            dev = _vector(makeup, bank, au_bank).deviation(method, expr, resolution, drawing)
            extra.update(deviation_max=dev["deviation_max"],
                         deviation_mean=dev["deviation_mean"])
            share = (time.perf_counter() - t1) / len(zooms)
        for z in zooms:
            if z == 1:
                test = image
            elif vector:  # a vector image is drawn again at the zoom, as the truth is
                test = _render_view(drawing, (c1 - c0) * z, view, scene.background)
            else:
                test = cv2.resize(image[r0:r1, c0:c1], truths[z].shape[1::-1],
                                  interpolation=cv2.INTER_CUBIC)
            t1 = time.perf_counter()
            if vector:
                overall, per = measure(vector_truth[z], test, palette, vector_refs[z],
                                       flip=_flips(flip, z))
                share_z = share + vector_share
            else:
                overall, per = measure(truths[z], test, palette, refs[z],
                                       flip=_flips(flip, z))
                share_z = ref_seconds[z]
            metrics_seconds = time.perf_counter() - t1 + share_z
            key = dict(case, method=method, zoom=int(z))
            rows.append({**key, **overall, **extra, "seconds": seconds,
                         "vector_seconds": vector_seconds, "render_seconds": render_seconds,
                         "metrics_seconds": metrics_seconds})
            regions.extend({**key, **r, "colour": _hex(palette[int(r["colour"])])} for r in per)
            if figure and z == fig_zoom:
                images[method] = (vector_truth[z] if vector else truths[z], test)
    out: dict[str, object] = {"rows": rows, "regions": regions}
    if figure:
        out["images"] = images
        out["neutral"] = scene.image
        out["crop"] = (r0, r1, c0, c1) if fig_zoom != 1 else None
    return out


def _check_flip(flip) -> None:
    if flip not in FLIP_ROWS:
        raise InputError(f"flip: expected one of {list(FLIP_ROWS)}, got {excerpt(flip)}")


def _flips(flip: str, zoom: int) -> bool:
    """Whether a row at ``zoom`` measures ꟻLIP under the sweep's ``flip`` choice."""
    return flip == "all" or (flip == "whole" and zoom == 1)


def _hex(rgb) -> str:
    return "#" + "".join(f"{int(v):02x}" for v in rgb)


def _names(kind: str, given, allowed: Iterable[str]) -> list[str]:
    allowed = list(allowed)
    if given is None:
        return allowed
    given = [given] if isinstance(given, str) else list(given)
    if not given:
        raise InputError(f"{kind}: expected at least one value, got none")
    return given


def _check_in(kind: str, values: Sequence[str], allowed: Sequence[str]) -> None:
    for v in values:
        if v not in allowed:
            raise InputError(f"{kind}: expected one of {list(allowed)}, got {v!r}")


def _numbers(kind: str, given, default, kind_type):
    if given is None:
        return list(default)
    vals = [given] if isinstance(given, (int, float)) else list(given)
    if not vals:
        raise InputError(f"{kind}: expected at least one value, got none")
    out = []
    for v in vals:
        ok = is_number(v)
        if kind_type is int:
            ok = ok and float(v).is_integer() and v >= 1
            if ok:
                v = int(v)
        else:
            ok = ok and math.isfinite(v) and 0 <= v <= 1
            if ok:
                v = float(v)
        if not ok:
            what = "a positive integer" if kind_type is int else "a number 0..1"
            raise InputError(f"{kind}: expected {what}, got {v!r}")
        out.append(v)
    return out


def _format(v) -> str:
    if isinstance(v, float):
        return repr(v) if math.isfinite(v) else ("inf" if v > 0 else "-inf" if v < 0 else "nan")
    return str(v)


def _csv(rows: list[dict], columns: Sequence[str]) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(columns)
    for r in rows:
        w.writerow([_format(r[c]) for c in columns])
    return buf.getvalue()


def read_csv(path) -> list[dict]:
    """A table written by :func:`compare`, numbers parsed.

    Parameters
    ----------
    path : path-like
        ``compare.csv`` or ``regions.csv``.

    Returns
    -------
    list of dict
        One dict per row.
    """
    with open(path, newline="", encoding="utf-8") as f:
        rows = list(csv.DictReader(f))
    text = {"makeup", "expression", "method", "colour"}
    for r in rows:
        for k, v in r.items():
            if k not in text:
                r[k] = int(v) if k in ("resolution", "zoom") else float(v)
    return rows


def compare(makeups=None, expressions=None, intensities=None, methods=None,
            resolutions=None, *, zooms=DEFAULT_ZOOMS, out=None, overwrite: bool = True,
            jobs: int = 1, dask=None, bank=None, au_bank=None, figures: bool | None = None,
            max_pixels: int = MAX_PIXELS, max_cases: int = MAX_CASES, progress=None,
            flip: str = "all", report: bool = False, announce=None) -> list[dict]:
    """Run a sweep of bitmap warps against the vector deformation and tabulate it.

    Parameters
    ----------
    makeups : str or sequence of str, optional
        Makeup ids; every makeup of the bank by default.
    expressions : str or sequence of str, optional
        Presets or AU specs; every preset by default.
    intensities : float or sequence of float, optional
        Global intensities 0..1; ``(0.5, 1.0)`` by default.
    methods : str or sequence of str, optional
        Bitmap methods (:data:`lianpu.comparison.bitmap.METHODS`) and vector methods
        (``vector_points@TOL``, ``vector_controls``:
        :func:`lianpu.comparison.vector.parse_vector_method`); by default every bitmap
        method and :data:`lianpu.comparison.vector.VECTOR_METHODS`.
    resolutions : int or sequence of int, optional
        Widths, px; ``(256,)`` by default.
    zooms : sequence of int, default (1, 4, 8)
        1 for the whole image, larger for the zoom test.
    out : path-like, optional
        Folder for ``compare.csv``, ``regions.csv`` and ``figures/``; nothing written when
        None. It is written whole: the report goes to a hidden folder beside it that takes
        its name when complete, so a failed or killed sweep leaves the previous folder (or
        none).
    overwrite : bool, default True
        Replace an existing report in ``out`` (a folder holding only ``compare.csv``,
        ``regions.csv``, ``report.html`` and ``figures/*.png``) as a whole; False refuses a
        non-empty ``out``, before anything is computed.
    jobs : int, default 1
        Local worker processes (``concurrent.futures``); ignored with ``dask``.
    dask : bool, str or distributed.Client, optional
        Run the jobs on Dask: True for a ``LocalCluster`` (of ``jobs`` workers, one per CPU
        when ``jobs`` is 1), a scheduler address
        (``"tcp://host:8786"``) for a real cluster, or a ``Client``.
    bank, au_bank : str, optional
        Pattern and AU bank folders; the bundled ones by default (the AU bank: the pattern
        folder's own ``au_bank/`` when it has one).
    figures : bool, optional
        Write the figures (with ``out``); by default when matplotlib (``lianpu[plot]``) is
        installed. True without it raises :class:`~lianpu.errors.MissingExtraError` before
        any work; the tables never need it.
    max_pixels : int, default :data:`lianpu._util.budget.MAX_PIXELS`
        Budget of one image: a resolution, or a zoom of the crop, that makes a larger one is
        refused before any work.
    max_cases : int, default :data:`lianpu._util.budget.MAX_CASES`
        Budget of jobs (makeups x expressions x intensities x resolutions).
    progress : bool, optional
        A progress bar of the jobs with a count and an ETA: by default on a terminal or in
        Jupyter when tqdm (``lianpu[progress]``) is installed, never into a file or pipe.
    flip : {"all", "whole", "none"}, default "all"
        Rows that measure ꟻLIP (:data:`FLIP_ROWS`): every row, only the whole images
        (zoom 1), or none; the others hold NaN. ꟻLIP costs more than every other metric
        together.
    report : bool, default False
        Also write ``report.html`` into ``out`` with its figures
        (:mod:`lianpu.comparison.report`: distributions over makeups, bootstrap intervals,
        the Fig. 2 panels, the machine, versions and wall time); needs ``out`` and
        matplotlib. The per-job crops figures are left out (the report has its panels).
    announce : callable, optional
        Called once with a line saying what will run (jobs, rows, sizes, backend) before
        the first job starts.

    Returns
    -------
    list of dict
        The table, one dict per row in sweep order (keys :data:`COLUMNS`).

    Examples
    --------
    >>> rows = compare("guan_yu", "angry", 1.0, "bilinear", 128, zooms=(1,))  # doctest: +SKIP
    """
    from lianpu.au.expression import presets
    from lianpu.comparison.bitmap import METHODS
    from lianpu.comparison.vector import VECTOR_METHODS, is_vector_method, parse_vector_method

    bank = None if bank is None else str(bank)
    au_bank = None if au_bank is None else str(au_bank)
    pb, ab = _banks(bank, au_bank)
    makeups = _names("makeups", makeups, pb.makeup_ids())
    _check_in("makeups", makeups, pb.makeup_ids())
    expressions = _names("expressions", expressions, presets(ab))
    from lianpu.au.expression import parse_expression

    for e in expressions:
        parse_expression(e, ab)  # a bad spec fails here, named, before any work
    methods = _names("methods", methods, METHODS + VECTOR_METHODS)
    for m in methods:
        if isinstance(m, str) and m.startswith("vector_"):
            parse_vector_method(m)  # a bad tolerance is named as such
    _check_in("methods", [m for m in methods if not is_vector_method(m)],
              METHODS + ("vector_points[@TOL]", "vector_controls"))
    intensities = _numbers("intensities", intensities, DEFAULT_INTENSITIES, float)
    resolutions = _numbers("resolutions", resolutions, DEFAULT_RESOLUTIONS, int)
    zooms = _numbers("zooms", zooms, DEFAULT_ZOOMS, int)
    if not is_int(jobs) or jobs < 1:
        raise InputError(f"jobs: expected a positive integer, got {jobs!r}")
    _check_flip(flip)
    if report and out is None:
        raise InputError("report: needs out, the folder to write report.html into")
    _check_budget(len(makeups) * len(expressions) * len(intensities) * len(resolutions),
                  resolutions, zooms, max_pixels, max_cases)
    if report:
        require("matplotlib", "the comparison report")
        figures = True
    elif figures is None:
        figures = available("matplotlib")
    elif figures:
        require("matplotlib", "comparison figures")
    top = max(intensities)
    cases = [(m, e, i, r) for m in makeups for e in expressions for i in intensities
             for r in resolutions]
    kwargs = [dict(makeup=m, expression=e, intensity=i, resolution=r, methods=tuple(methods),
                   zooms=tuple(zooms), bank=bank, au_bank=au_bank, flip=flip,
                   figure=bool(out is not None and figures and not report and i == top
                               and r == resolutions[0]))
              for m, e, i, r in cases]
    for kind, values in (("makeups", makeups), ("expressions", expressions),
                         ("methods", methods), ("intensities", intensities),
                         ("resolutions", resolutions), ("zooms", zooms)):
        _refuse_repeats(kind, values)
    crops = [_crops_name(kw) for kw in kwargs if kw["figure"]]
    _refuse_repeats("expressions (as figure names)", crops)
    if out is not None:
        out = Path(out)
        _check_out(out, overwrite)  # before any work: a sweep is refused whole or written whole
    backend = _backend(jobs if len(kwargs) > 1 else 1, dask)
    if announce is not None:
        announce(f"compare: {len(kwargs)} jobs x {len(methods)} methods x {len(zooms)} zooms "
                 f"= {len(kwargs) * len(methods) * len(zooms)} rows at "
                 f"{', '.join(f'{r} px' for r in resolutions)}, on {backend}")
    started = time.time()
    t0 = time.perf_counter()
    results = _run(kwargs, jobs, dask, progress)
    wall = time.perf_counter() - t0
    rows = [row for res in results for row in res["rows"]]
    if out is not None:
        sweep = None
        if report:
            from lianpu.comparison.report import Sweep

            sweep = Sweep(makeups=makeups, expressions=expressions, intensities=intensities,
                          methods=methods, resolutions=resolutions, zooms=zooms, flip=flip,
                          backend=backend, started=started, wall_seconds=wall, bank=bank,
                          au_bank=au_bank)
        _publish(out, kwargs, results, rows, figures, sweep)
    return rows


def _backend(jobs: int, dask) -> str:
    """What runs the jobs, in words (for the announcement and the report)."""
    if dask is None or dask is False:
        return "1 process" if jobs == 1 else f"{jobs} local processes"
    if dask is True:
        workers = _cluster_workers(jobs)
        return f"a Dask LocalCluster of {workers} worker{'s' * (workers > 1)} x 1 thread"
    return f"the Dask scheduler at {dask}" if isinstance(dask, str) else "a Dask client"


def _check_budget(cases: int, resolutions, zooms, max_pixels: int, max_cases: int) -> None:
    """Refuse a sweep over its budgets before any job starts."""
    from lianpu.render.raster import image_shape

    _budget.check(f"{cases} jobs (makeups x expressions x intensities x resolutions)", cases,
                  _budget.limit(max_cases, "max_cases"), "max_cases", "jobs")
    max_pixels = _budget.limit(max_pixels, "max_pixels")
    for r in resolutions:
        rows, cols = image_shape(r)
        _budget.check(f"resolutions: {r} ({cols} x {rows} px)", rows * cols, max_pixels,
                      "max_pixels", "pixels")
        r0, r1, c0, c1 = _crop_box(r)
        for z in zooms:
            # The zoom test renders the crop z times larger.
            w, h = (c1 - c0) * z, (r1 - r0) * z
            _budget.check(f"zooms: {z} at resolution {r} (a crop of {w} x {h} px)", w * h,
                          max_pixels, "max_pixels", "pixels")


def _refuse_repeats(kind: str, values: Sequence) -> None:
    seen = set()
    for v in values:
        if v in seen:
            # A case twice is a typo: it would cost a job and, with figures, take one name.
            raise InputError(f"{kind}: {excerpt(v)} given twice: expected each once")
        seen.add(v)


#: What a comparison folder holds: the tables and the figures folder.
_OURS = ("compare.csv", "regions.csv", "report.html", "figures")


def _check_out(out: Path, overwrite: bool) -> None:
    """Refuse an ``out`` that a sweep may not replace as a whole."""
    if not os.path.lexists(out):
        return
    if not out.is_dir():
        raise InputError(f"{out}: exists and is not a folder: expected a folder for "
                         "compare.csv, regions.csv, report.html and figures/")
    held = sorted(e.name for e in out.iterdir())
    if not held:
        return  # an empty folder: nothing to replace
    if not overwrite:
        figures = out / "figures"
        ours = [out / n for n in _OURS[:3] if n in held]
        ours += sorted(figures.iterdir()) if figures.is_dir() else []
        shown = ours[0] if ours else out  # the file that would be replaced, if any
        raise InputError(f"{shown}: exists; pass overwrite=True (or --force) to replace it")
    other = [n for n in held if n not in _OURS]
    other += [f"figures/{e.name}" for e in ((out / "figures").iterdir()
                                            if (out / "figures").is_dir() else ())
              if not e.name.endswith(".png")]
    if other:
        # The folder is replaced as a whole: never one holding what a sweep did not make.
        raise InputError(f"{out}: not replacing a folder that holds more than compare.csv, "
                         f"regions.csv, report.html and figures/*.png (it has "
                         f"{other[0]!r})")


def _publish(out: Path, kwargs: list[dict], results: list[dict], rows: list[dict],
             figures: bool, sweep=None) -> None:
    """Write the tables and figures into a hidden folder, then give it ``out``'s name.

    A failure or a kill leaves the previous folder (or none) and a hidden temporary that
    the next sweep to ``out`` removes, never half a report.
    """
    from lianpu._util.files import staged_folder, write_atomic

    regions = [r for res in results for r in res["regions"]]
    with staged_folder(out, overwrite=True) as tmp:
        write_atomic(tmp / "compare.csv", _csv(rows, COLUMNS))
        write_atomic(tmp / "regions.csv", _csv(regions, REGION_COLUMNS))
        if figures:
            from lianpu.bank.patternbank import PatternBank
            from lianpu.comparison.figures import crops_figure, intensity_figure

            for kw, res in zip(kwargs, results, strict=True):
                if "images" in res:
                    makeup = (PatternBank(kw["bank"]) if kw["bank"] else PatternBank()
                              ).makeup(kw["makeup"])  # for its names in the title
                    write_atomic(tmp / "figures" / _crops_name(kw),
                                 crops_figure(res["images"], makeup=makeup,
                                              neutral=res["neutral"], crop=res["crop"],
                                              title=f"{kw['expression']} at "
                                                    f"{kw['intensity']:g}, "
                                                    f"{kw['resolution']} px"))
            write_atomic(tmp / "figures" / "metrics-vs-intensity.png", intensity_figure(rows))
        if sweep is not None:
            from lianpu.comparison.report import write_report

            write_report(tmp, rows, sweep)


def _slug(s: str) -> str:
    return "".join(ch if ch.isalnum() or ch in "-_" else "_" for ch in s)


def _crops_name(kw: dict) -> str:
    return f"crops-{kw['makeup']}-{_slug(kw['expression'])}.png"


def _call(kw: dict) -> dict:
    return run_job(**kw)


def _run(kwargs: list[dict], jobs: int, dask, progress=None) -> list[dict]:
    """Every job's result, in order; a progress bar counts them as they finish."""
    with bar(len(kwargs), "compare", progress, unit="job") as counter:
        if dask is not None and dask is not False:
            return _run_dask(kwargs, jobs, dask, counter)
        if jobs == 1 or len(kwargs) <= 1:
            return list(_counted(map(_call, kwargs), counter))
        import multiprocessing
        from concurrent.futures import ProcessPoolExecutor

        ctx = multiprocessing.get_context("spawn")
        with ProcessPoolExecutor(max_workers=jobs, mp_context=ctx) as pool:
            return list(_counted(pool.map(_call, kwargs), counter))


def _counted(results: Iterable[dict], counter) -> Iterator[dict]:
    """The results as they come, each counted on the progress bar."""
    for result in results:
        yield result
        counter.update()


def _run_dask(kwargs: list[dict], jobs: int, dask, counter) -> list[dict]:
    distributed = require("distributed", "compare(dask=...)")
    Client = distributed.Client

    def gather(client) -> list[dict]:
        futures = client.map(_call, kwargs, pure=False)
        for _ in distributed.as_completed(futures):
            counter.update()
        return client.gather(futures)

    if isinstance(dask, Client):
        return gather(dask)
    if dask is True:
        with local_cluster(_cluster_workers(jobs)) as cluster, Client(cluster) as client:
            return gather(client)
    if isinstance(dask, str):
        with _connect(Client, dask) as client:
            return gather(client)
    raise InputError(f"dask: expected True, a scheduler address or a Client, got {dask!r}")


def _cluster_workers(jobs: int) -> int:
    """The workers of a LocalCluster for ``jobs``: that many, or one per CPU for 1."""
    return jobs if jobs > 1 else os.cpu_count() or 1


@contextlib.contextmanager
def local_cluster(workers: int | None) -> Iterator:
    """A Dask ``LocalCluster`` of worker processes, one thread each, started with WORKER_ENV.

    Parameters
    ----------
    workers : int or None
        Worker processes; None lets Dask choose (one per CPU).

    Yields
    ------
    distributed.LocalCluster
        Running; closed on exit. This process's environment is as it was.
    """
    distributed = require("distributed", "compare(dask=True)")
    # Worker processes inherit this process's environment when they are spawned, and Dask's
    # pre-spawn settings take a variable from it where it is set: so it holds WORKER_ENV
    # while the cluster starts (a Nanny also writes a PYTHONHASHSEED into it), and is then
    # put back as it was.
    saved = {k: os.environ.get(k) for k in [*WORKER_ENV, "PYTHONHASHSEED"]}
    os.environ.update(WORKER_ENV)
    try:
        cluster = distributed.LocalCluster(n_workers=workers, threads_per_worker=1,
                                           processes=True, dashboard_address=None)
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v
    with cluster:
        yield cluster


def _connect(client_class, address: str):
    """A client of the scheduler at ``address``, or an error naming it (not a traceback)."""
    try:
        # A short connect timeout: Dask's own (30 s) keeps a mistyped address silent.
        return client_class(address, timeout=DASK_CONNECT_TIMEOUT)
    except ValueError as e:  # no scheme or port
        raise InputError(f"dask: expected a scheduler address like tcp://host:8786, got "
                         f"{excerpt(address)} ({e})") from None
    except OSError as e:  # refused, unreachable, timed out
        raise InputError(f"dask: cannot connect to the scheduler at {excerpt(address)} within "
                         f"{DASK_CONNECT_TIMEOUT:g} s: {e}") from None


def equal_tables(a: list[dict], b: list[dict]) -> bool:
    """Whether two tables agree in every column but the timings (NaN equals NaN)."""
    if len(a) != len(b):
        return False
    for ra, rb in zip(a, b, strict=True):
        for k in COLUMNS:
            if k in _TIMING:
                continue
            x, y = ra[k], rb[k]
            if isinstance(x, float) and isinstance(y, float) and math.isnan(x) and math.isnan(y):
                continue
            if x != y:
                return False
    return True
