"""The ``lianpu`` command line."""

from __future__ import annotations

import argparse
import errno
import os
import sys
import warnings

from lianpu._util.files import excerpt
from lianpu._version import __version__
from lianpu.errors import InputError, LianpuError, LianpuWarning

__all__ = ["build_parser", "main"]


def _bank(folder: str | None):
    from lianpu.bank.patternbank import PatternBank, bundled_path

    if folder:
        return PatternBank(folder, bundled=bundled_path() is not None)
    return PatternBank()


def _cmd_data(args) -> int:
    from lianpu import data
    from lianpu._util.files import write_atomic

    source = data.path(args.name)
    if args.out is None:
        print(source)
        return 0
    write_atomic(args.out, source.read_bytes(), overwrite=args.force)
    print(f"wrote {args.out} ({args.name})")
    return 0


def _cmd_makeups(args) -> int:
    bank = _bank(args.bank)
    for m in bank.makeups():
        print(f"{m.id}\t{m.name_zh}\t{m.name_en}\t{m.face_type}")
    return 0


def _au_bank(folder: str | None, bank: str | None = None):
    from lianpu.au.aubank import AUBank, bank_au_folder

    # Without --au-bank, a --bank folder's own au_bank/ (lianpu import grew its lattices).
    return AUBank(folder if folder is not None else bank_au_folder(bank))


def _cmd_import(args) -> int:
    from lianpu.importer.write import import_drawing

    result = import_drawing(args.drawing, args.out, id=args.id, mapping=args.map,
                            overwrite=args.force)
    print(result.table())
    extra = " and au_bank/" if result.lattices.grown else ""
    print(f"wrote {args.out}{extra}: makeup {result.id}, {len(result.patterns)} patterns "
          f"(check it with `lianpu bank check {args.out}`)")
    return 0


def _cmd_render(args) -> int:
    from lianpu.render.files import write_render

    bank = _bank(args.bank)
    makeup = bank.makeup(args.makeup)
    svg = args.out.lower().endswith(".svg")
    if args.curves is not None and not svg:
        raise InputError(f"--curves: applies to .svg output only, got {args.out}")
    curves = args.curves or "cubic"
    if args.out.lower().endswith(".png"):
        from lianpu.render.raster import check_raster_budget

        # Before the expression binds every layer: a makeup over the budget costs nothing.
        check_raster_budget(makeup, args.size, args.max_pixels, args.max_layers)
    if args.au_bank is not None and args.expression is None and args.intensity is None:
        _au_bank(args.au_bank, args.bank)  # read and checked, so a broken folder is never ignored
    if args.expression is not None or args.intensity is not None:
        from lianpu.au.expression import parse_expression
        from lianpu.rig.express import express

        au_bank = _au_bank(args.au_bank, args.bank)
        # Only an absent --expression means neutral: '' is refused as the typo it is.
        spec = "neutral" if args.expression is None else args.expression
        expression = parse_expression(spec, au_bank,
                                      1.0 if args.intensity is None else args.intensity)
        if svg:  # within the default tolerance of the exactly deformed curves
            from lianpu.render.curves import express_curves

            makeup = express_curves(makeup, expression, curves=curves, au_bank=au_bank)
        else:
            makeup = express(makeup, expression, au_bank=au_bank)
    path = write_render(makeup, args.out, size=args.size, overwrite=args.force,
                        max_pixels=args.max_pixels, max_layers=args.max_layers, curves=curves)
    print(f"wrote {path}")
    return 0


def _cmd_aus(args) -> int:
    au_bank = _au_bank(args.au_bank)
    for name, au in au_bank.aus.items():
        print(f"{name}\t{au.side}\t{au.facs_name}\t{','.join(au_bank.classes_moved(name))}")
    return 0


def _cmd_expressions(args) -> int:
    from lianpu.au.expression import preset_descriptions, presets

    au_bank = _au_bank(args.au_bank)
    descriptions = preset_descriptions(au_bank)
    for name, e in presets(au_bank).items():
        aus = ",".join(f"{k}={v:g}" for k, v in e.intensities.items()) or "-"
        print(f"{name}\t{aus}\t{descriptions[name]}")
    return 0


def _cmd_au_lattices(args) -> int:
    from pathlib import Path

    from lianpu._util.files import write_atomic
    from lianpu.au.aubank import au_bank_path
    from lianpu.au.lattices import (
        check_lattices,
        compute_lattices,
        format_lattices,
        load_lattices,
    )

    bank = _bank(args.bank)
    folder = Path(args.au_bank) if args.au_bank else au_bank_path()
    if folder is None:
        raise LianpuError("au_bank: not found; pass --au-bank DIR")
    path = folder / "lattices.toml"
    previous = load_lattices(path) if path.is_file() else {}
    if args.check:
        problems = check_lattices(previous, bank)
        for p in problems:
            print(p)
        print(f"{path}: {len(previous)} lattices, {len(problems)} problems")
        return 1 if problems else 0
    specs = compute_lattices(bank, previous)
    text = format_lattices(specs)
    if path.is_file() and path.read_text(encoding="utf-8") == text:
        print(f"{path}: unchanged ({len(specs)} lattices)")
        return 0
    if path.is_file() and not args.force:
        raise LianpuError(f"{path}: the recomputed boxes differ from the stored ones; pass "
                          "--force to replace the file (or --check to list the problems)")
    write_atomic(path, text, overwrite=True)
    for cls, s in specs.items():
        print(f"{cls}\t{s.side}\tdegree {s.degree[0]}x{s.degree[1]}\tbox "
              f"{', '.join(f'{v:g}' for v in s.box)}")
    print(f"wrote {path}")
    return 0


def _cmd_au_fit(args) -> int:
    if not args.report:
        raise LianpuError("au-bank fit: the fit itself is au_bank/authoring/fit_facekit.py "
                          "(it needs the ICT FaceKit); pass --report for the fidelity table")
    from pathlib import Path

    from lianpu._util.files import write_atomic
    from lianpu.au.fit import fit_table, format_fit_table, load_fit, summary

    au_bank = _au_bank(args.au_bank)
    if args.out is not None and Path(args.out).exists() and not args.force:
        raise LianpuError(f"{args.out}: exists; pass --force to replace it")
    rows = fit_table(au_bank)
    text = format_fit_table(rows, load_fit(au_bank.folder)[0])
    if args.out is None:
        print(text, end="")
        return 0
    write_atomic(args.out, text, overwrite=args.force)
    s = summary(rows)
    print(f"wrote {args.out}: {s['rows']} actions, median cosine {s['median']:.3f}, least "
          f"{s['min']:.3f}, {s['below']} moved actions below 0.8")
    return 0


def _cmd_bank_check(args) -> int:
    if args.sheet != "-" and not args.sheet.lower().endswith(".png"):
        # The sheet is always PNG: PNG bytes under another suffix would mislead every viewer.
        raise LianpuError(f"--sheet: expected a .png file name (or '-' for none), got "
                          f"{excerpt(args.sheet)}")
    bank = _bank(args.dir)
    report = bank.check()
    print(report)
    if args.sheet != "-":
        from pathlib import Path

        from lianpu._util.files import write_atomic
        from lianpu.render.files import contact_sheet, encode_png

        patterns, makeups = [], []
        for key in bank.keys():
            try:
                patterns.append(bank.pattern(key))
            except LianpuError:
                pass  # reported above
        for name in bank.makeup_ids():
            try:
                makeups.append(bank.makeup(name))
            except LianpuError:
                pass
        if Path(args.sheet).exists() and not args.force:
            # The check itself stands; only the picture is not replaced without being told.
            print(f"not writing the contact sheet: {args.sheet} exists "
                  "(pass --force to replace it, or --sheet PATH)")
        else:
            sheet = contact_sheet(patterns, makeups, cell=args.cell, max_pixels=args.max_pixels,
                                  progress=args.progress)
            path = write_atomic(args.sheet, encode_png(sheet), overwrite=args.force)
            print(f"wrote {path} ({len(patterns)} patterns, {len(makeups)} makeups)")
    return 0 if report.ok else 1


def _progress_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--progress", action=argparse.BooleanOptionalAction, default=None,
                        help="a progress bar with a count and an ETA on standard error "
                             "(default: when it is a terminal and tqdm is installed)")


def _listed(values, convert=str):
    """Repeatable options that also take comma lists: ``--x a --x b,c`` -> [a, b, c]."""
    if not values:
        return None
    out = []
    for v in values:
        for item in v.split(","):
            item = item.strip()
            if item:
                try:
                    out.append(convert(item))
                except ValueError:
                    raise LianpuError(f"expected {convert.__name__} values, got {item!r}"
                                      ) from None
    return out


def _cmd_compare(args) -> int:
    from lianpu.comparison.sweep import compare

    dask = None
    if args.dask is not None:
        dask = True if args.dask == "local" else args.dask
    common = dict(out=args.out, overwrite=args.force, jobs=args.jobs, bank=args.bank,
                  au_bank=args.au_bank, progress=args.progress,
                  flip=args.flip or ("whole" if args.report else "all"),
                  max_pixels=args.max_pixels, max_cases=args.max_cases,
                  announce=lambda line: print(line, flush=True))
    if args.report:
        from lianpu.comparison.report import report

        if args.no_figures:
            raise InputError("--no-figures: the report is its figures; drop one of "
                              "--report and --no-figures")
        resolutions = _listed(args.resolution, int)
        if resolutions and len(resolutions) > 1:
            raise InputError(f"--resolution: the report is made at one size, got "
                              f"{len(resolutions)} ({', '.join(map(str, resolutions))})")
        rows = report(quick=args.quick, makeups=_listed(args.makeup),
                      expressions=args.expression or None,
                      intensities=_listed(args.intensity, float), methods=_listed(args.method),
                      resolution=resolutions[0] if resolutions else None,
                      zooms=_listed(args.zoom, int), dask=True if dask is None else dask,
                      **common)
        print(f"{len(rows)} rows; wrote {args.out}/report.html, compare.csv, regions.csv "
              "and figures/")
        return 0
    if args.quick:
        raise InputError("--quick: a small report sweep; it needs --report")
    rows = compare(_listed(args.makeup), args.expression or None,
                   _listed(args.intensity, float), _listed(args.method),
                   _listed(args.resolution, int),
                   zooms=_listed(args.zoom, int) or (1, 4, 8), dask=dask,
                   figures=False if args.no_figures else None, **common)
    extra = " and figures/" if os.path.isdir(os.path.join(args.out, "figures")) else ""
    print(f"{len(rows)} rows; wrote {args.out}/compare.csv, regions.csv{extra}")
    return 0


def _cmd_animate(args) -> int:
    from lianpu.animate import Animation, read_keyframes
    from lianpu.rig.express import MakeupRig

    au_bank = _au_bank(args.au_bank, args.bank)
    if args.keyframes:
        for flag, value in (("--mirror", args.mirror), ("--smooth", args.smooth),
                            ("--window", args.window), ("--video-fps", args.video_fps),
                            ("--blendshapes", args.blendshapes),
                            ("--channel-map", args.channel_map)):
            if value:
                raise LianpuError(f"{flag}: applies to --openface and --pyfeat input only")
        spec = read_keyframes(args.keyframes, au_bank, max_keyframes=args.max_keyframes)
        name = args.makeup or spec.makeup
        if name is None:
            raise LianpuError(f"{args.keyframes}: makeup: missing field: expected a makeup "
                              "id in the file, or pass --makeup")
        rig = MakeupRig(_bank(args.bank).makeup(name), au_bank, max_layers=args.max_layers)
        animation = spec.animation(rig, fps=args.fps, easing=args.easing,
                                   max_frames=args.max_frames)
    else:
        from lianpu.au.channel_map import to_expressions
        from lianpu.au.tracks import read_openface, read_pyfeat

        source = args.openface or args.pyfeat
        flag = "--openface" if args.openface else "--pyfeat"
        if args.makeup is None:
            raise LianpuError(f"--makeup: required with {flag} (see `lianpu makeups`)")
        if args.window is not None and args.smooth is None:
            raise LianpuError("--window: applies with --smooth only")
        if args.easing is not None:
            raise LianpuError("--easing: applies to --keyframes input only")
        if args.blendshapes and args.openface:
            raise LianpuError("--blendshapes: applies to --pyfeat input only")
        window = args.window
        if args.smooth == "centred" and window is not None and float(window).is_integer():
            window = int(window)  # a window of frames
        if args.openface:
            track = read_openface(source, max_bytes=args.max_bytes)
            retime = args.video_fps  # OpenFace rows are consecutive frames (failed ones held)
        else:
            # Py-Feat's frame column numbers the video's frames, so it times them exactly.
            track = read_pyfeat(source, fps=args.video_fps, max_bytes=args.max_bytes)
            retime = None
        expressions = to_expressions(track, section="blendshapes" if args.blendshapes else None,
                                     channel_map=args.channel_map, mirror=args.mirror,
                                     smoothing=args.smooth, window=window)
        rig = MakeupRig(_bank(args.bank).makeup(args.makeup), au_bank,
                        max_layers=args.max_layers)
        with warnings.catch_warnings():  # the resampling is reported just below
            warnings.simplefilter("ignore", LianpuWarning)
            animation = Animation.from_track(rig, expressions, fps=args.fps, video_fps=retime,
                                             max_frames=args.max_frames)
        if len(animation) != len(expressions):  # so at least 2 increasing timestamps
            ts = expressions.timestamps
            rate = retime or (len(ts) - 1) / (ts[-1] - ts[0])
            print(f"{source}: {len(expressions)} frames at {rate:g} fps resampled to "
                  f"{animation.fps:g} fps (see --fps and --video-fps)")
    path = animation.write(args.out, size=args.size, background=args.background,
                           overwrite=args.force, stride=args.stride, precision=args.precision,
                           max_pixels=args.max_pixels, progress=args.progress)
    frames = f"{len(animation)} frame{'s' if len(animation) != 1 else ''}"
    print(f"wrote {path}: {frames} at {animation.fps:g} fps "
          f"({animation.duration:.2f} s), {args.size} px wide")
    return 0


_BUDGETS = {  # keyword -> what it bounds
    "max_pixels": "pixels of one image (GIF: of all frames, over 32; SVG: stored vertices)",
    "max_layers": "layers of the makeup",
    "max_frames": "frames of the animation",
    "max_keyframes": "keyframes of the file",
    "max_cases": "jobs of the sweep",
    "max_bytes": "size of the --openface / --pyfeat file, bytes",
}


def _budgets(parser, *names: str) -> None:
    """The options that raise (or lower) the budgets of :mod:`lianpu._util.budget`."""
    from lianpu._util import budget as _budget
    from lianpu.au import tracks as aureaders

    for name in names:
        default = getattr(aureaders if name == "max_bytes" else _budget, name.upper())
        parser.add_argument(f"--{name.replace('_', '-')}", type=int, default=default,
                            metavar="N", help=f"budget: {_BUDGETS[name]} (default {default:,}"
                                              ")")


def build_parser() -> argparse.ArgumentParser:
    """The parser of the ``lianpu`` command, with every subcommand.

    Returns
    -------
    argparse.ArgumentParser
        What :func:`main` parses its arguments with (the documentation renders it too).
    """
    parser = argparse.ArgumentParser(prog="lianpu", description=__doc__)
    parser.add_argument("--version", action="version", version=f"lianpu {__version__}")
    commands = parser.add_subparsers(dest="command", required=True)
    demo = commands.add_parser("demo", help="flatten, deform and write demo.svg / demo.png")
    demo.add_argument("--out", default="out/demo", help="output folder (default out/demo)")
    demo.add_argument("--tol", type=float, default=0.25, help="flattening tolerance, units")
    demo.add_argument("--force", action="store_true", help="replace existing files")

    makeups = commands.add_parser("makeups", help="list the bank's makeups")
    makeups.add_argument("--bank", metavar="DIR", help="a user folder besides the bundled bank")
    makeups.set_defaults(run=_cmd_makeups)

    from lianpu.data import FILES

    data = commands.add_parser("data", help="the example files shipped with lianpu: print "
                                            "the path, or copy one out with -o")
    data.add_argument("name", choices=sorted(FILES),
                      help="sample-track: 100 frames of real OpenFace AUs (CSV); keyframes: "
                           "the example keyframe file (TOML)")
    data.add_argument("-o", "--out", metavar="FILE", help="copy it here")
    data.add_argument("--force", action="store_true", help="replace an existing file")
    data.set_defaults(run=_cmd_data)

    render = commands.add_parser("render", help="render a makeup to .svg or .png")
    render.add_argument("--makeup", required=True, help="makeup id (see `lianpu makeups`)")
    render.add_argument("-o", "--out", required=True, help="output file, .svg or .png")
    render.add_argument("--size", type=int, default=512, help="width in px (default 512)")
    render.add_argument("--force", action="store_true", help="replace an existing file")
    render.add_argument("--bank", metavar="DIR", help="a user folder besides the bundled bank")
    render.add_argument("--expression", metavar="SPEC",
                        help="a preset (see `lianpu expressions`) or AU=value items; the "
                             "items of a spec add up, e.g. 'sad, AU26=0.3' or "
                             "'AU12R=0.8,AU6=0.5' (AU12 = both sides); each AU's sum at most 1")
    render.add_argument("--intensity", type=float, metavar="G",
                        help="global intensity 0..1 (default 1)")
    render.add_argument("--au-bank", metavar="DIR", help="an AU bank folder (default: bundled)")
    render.add_argument("--curves", choices=("cubic", "polyline"),
                        help="what an .svg's outlines are written as: cubic Béziers within "
                             "0.1 units of the exactly deformed curves (default), or the "
                             "rig's polylines")
    _budgets(render, "max_pixels", "max_layers")
    render.set_defaults(run=_cmd_render)

    aus = commands.add_parser("aus", help="list the action units: name, side, FACS name, "
                                          "classes moved")
    aus.add_argument("--au-bank", metavar="DIR", help="an AU bank folder (default: bundled)")
    aus.set_defaults(run=_cmd_aus)

    expressions = commands.add_parser("expressions", help="list the preset expressions")
    expressions.add_argument("--au-bank", metavar="DIR",
                             help="an AU bank folder (default: bundled)")
    expressions.set_defaults(run=_cmd_expressions)

    au = commands.add_parser("au-bank", help="the action-unit bank")
    au_cmds = au.add_subparsers(dest="au_command", required=True)
    lat = au_cmds.add_parser("lattices", help="recompute the class lattice boxes from the "
                                              "pattern bank into au_bank/lattices.toml")
    lat.add_argument("--check", action="store_true",
                     help="only check that every pattern lies in its class's box")
    lat.add_argument("--au-bank", metavar="DIR", help="an AU bank folder (default: bundled)")
    lat.add_argument("--bank", metavar="DIR", help="a user folder besides the bundled bank")
    lat.add_argument("--force", action="store_true",
                     help="replace lattices.toml when the recomputed boxes differ")
    lat.set_defaults(run=_cmd_au_lattices)
    fit = au_cmds.add_parser("fit", help="the fit of the actions to the measured face: "
                                         "--report prints the fidelity table (au_bank/FIT.md)")
    fit.add_argument("--report", action="store_true",
                     help="per (AU, class instance): cosine and relative residual of the "
                          "fitted lattice motion against the measured field")
    fit.add_argument("--au-bank", metavar="DIR", help="an AU bank folder (default: bundled)")
    fit.add_argument("-o", "--out", metavar="FILE", help="write the table here (Markdown)")
    fit.add_argument("--force", action="store_true", help="replace an existing file")
    fit.set_defaults(run=_cmd_au_fit)

    bank = commands.add_parser("bank", help="the pattern bank")
    bank_cmds = bank.add_subparsers(dest="bank_command", required=True)
    check = bank_cmds.add_parser("check", help="validate the bank or a user folder")
    check.add_argument("dir", nargs="?", help="a user folder (checked with the bundled bank)")
    check.add_argument("--sheet", metavar="PNG", default="bank-sheet.png",
                       help="contact sheet of every pattern and makeup (default "
                            "bank-sheet.png; '-' for none)")
    check.add_argument("--cell", type=int, default=128, help="sheet tile width, px")
    check.add_argument("--force", action="store_true", help="replace an existing sheet")
    _progress_option(check)
    _budgets(check, "max_pixels")
    check.set_defaults(run=_cmd_bank_check)

    cmp = commands.add_parser("compare", help="FFD against bitmap warps: sweep, measure, "
                                              "write a CSV table and figures")
    cmp.add_argument("--makeup", action="append", metavar="ID",
                     help="makeup id(s), repeatable or comma list (default: all)")
    cmp.add_argument("--expression", action="append", metavar="SPEC",
                     help="a preset or AU spec; the items of one spec add up ('sad, "
                          "AU26=0.3'), and each repetition of the option is its own case "
                          "(default: every preset)")
    cmp.add_argument("--intensity", action="append", metavar="G",
                     help="global intensity 0..1, repeatable or comma list (default 0.5,1)")
    cmp.add_argument("--method", action="append", metavar="NAME",
                     help="nearest, bilinear, bicubic, lanczos, tps, piecewise_affine, "
                          "field_remap, mls_affine, mls_similarity, mls_rigid, arap; "
                          "vector_points@TOL (flatten within TOL canvas units, "
                          "then deform the points), vector_controls (deform the Bezier "
                          "control points) (default: all, vector_points at 1, 0.3, 0.1)")
    cmp.add_argument("--resolution", action="append", metavar="PX",
                     help="image width(s), px (default 256; 512 with --report)")
    cmp.add_argument("--zoom", action="append", metavar="Z",
                     help="zoom factors; 1 is the whole image (default 1,4,8; 1,4 with "
                          "--report)")
    cmp.add_argument("--out", required=True, metavar="DIR",
                     help="folder for compare.csv, regions.csv, figures/ (and report.html)")
    cmp.add_argument("--report", action="store_true",
                     help="also write report.html: the full sweep (every makeup, preset, "
                          "intensity 0.5 and 1, method, at 512 px, zoom 1 and 4) on a Dask "
                          "LocalCluster, with distributions over makeups, bootstrap "
                          "intervals and the Fig. 2 panels; the options above narrow it")
    cmp.add_argument("--quick", action="store_true",
                     help="with --report: a small sweep (4 makeups x angry, happy, surprise "
                          "x intensity 1 at 256 px), a few minutes")
    cmp.add_argument("--flip", choices=("all", "whole", "none"),
                     help="rows that measure FLIP, the costliest metric: all, whole images "
                          "(zoom 1) only, or none (default all; whole with --report)")
    cmp.add_argument("--force", action="store_true", help="replace existing files")
    _progress_option(cmp)
    cmp.add_argument("--jobs", type=int, default=os.cpu_count() or 1,
                     help="local worker processes (default: one per CPU)")
    cmp.add_argument("--dask", nargs="?", const="local", metavar="ADDRESS",
                     help="run on Dask: a LocalCluster, or the scheduler at ADDRESS")
    cmp.add_argument("--no-figures", action="store_true", help="only the tables")
    cmp.add_argument("--bank", metavar="DIR", help="a user folder besides the bundled bank")
    cmp.add_argument("--au-bank", metavar="DIR", help="an AU bank folder (default: bundled)")
    _budgets(cmp, "max_pixels", "max_cases")
    cmp.set_defaults(run=_cmd_compare)

    anim = commands.add_parser(
        "animate", help="an expression animation to .mp4, .gif, .svg or a folder of PNGs",
        description="Animate a makeup from a keyframe file or from real AU data. The output "
                    "format follows the name: .mp4 (H.264), .gif, .svg (SMIL), or a folder "
                    "name without a suffix (or ending in /) for frame_00000.png, ...")
    source = anim.add_mutually_exclusive_group(required=True)
    source.add_argument("--keyframes", metavar="TOML",
                        help="a keyframe file (format: "
                             "`python -m pydoc lianpu.animate.keyframe_file`)")
    source.add_argument("--openface", metavar="CSV", help="an OpenFace FeatureExtraction CSV")
    source.add_argument("--pyfeat", metavar="CSV", help="a Py-Feat Fex CSV")
    anim.add_argument("-o", "--out", required=True,
                      help="output: .mp4, .gif, .svg, or a folder for a PNG sequence")
    anim.add_argument("--makeup", metavar="ID",
                      help="makeup id (required with --openface/--pyfeat; replaces the "
                           "keyframe file's)")
    anim.add_argument("--size", type=int, default=256, help="frame width in px (default 256)")
    anim.add_argument("--fps", type=float,
                      help="frames per second: replaces the keyframe file's; for AU files the "
                           "output rate (default: the file's own if even and <= 60, else 30)")
    anim.add_argument("--video-fps", type=float, metavar="FPS",
                      help="the frame rate of the video the tracker read: Py-Feat frames are "
                           "timed frame/FPS; OpenFace rows are taken as consecutive frames at "
                           "FPS instead of the file's timestamps")
    anim.add_argument("--easing", help="default easing of the keyframe segments: linear, "
                                       "smoothstep, ease-in, ease-out, ease-in-out, hold")
    anim.add_argument("--mirror", action="store_true",
                      help="swap left and right (webcam footage shown mirrored)")
    anim.add_argument("--smooth", choices=("ema", "centred"),
                      help="temporal smoothing of the AU tracks")
    anim.add_argument("--window", type=float,
                      help="smoothing window: seconds for ema (default 0.1), an odd number "
                           "of frames for centred (default 5)")
    anim.add_argument("--blendshapes", action="store_true",
                      help="drive a Py-Feat file by its MediaPipe blendshapes (per side)")
    anim.add_argument("--channel-map", metavar="TOML",
                      help="a channel-to-AU map (default: au_bank/channel_map.toml)")
    anim.add_argument("--background", metavar="COLOUR",
                      help="opaque background (default: white for .mp4/.gif, transparent "
                           "for .svg and PNGs)")
    anim.add_argument("--stride", type=int, help=".svg: keep every N-th frame (default 1)")
    anim.add_argument("--precision", type=int,
                      help=".svg: decimal places of coordinates (default 1)")
    anim.add_argument("--force", action="store_true", help="replace an existing output")
    _progress_option(anim)
    anim.add_argument("--bank", metavar="DIR", help="a user folder besides the bundled bank")
    anim.add_argument("--au-bank", metavar="DIR", help="an AU bank folder (default: bundled)")
    _budgets(anim, "max_frames", "max_keyframes", "max_pixels", "max_bytes", "max_layers")
    anim.set_defaults(run=_cmd_animate)

    imp = commands.add_parser("import", help="import a makeup drawn in a vector editor (SVG) "
                                             "as a bank folder")
    imp.add_argument("drawing", help="the SVG file (Inkscape, Illustrator, Figma, ...)")
    imp.add_argument("--out", required=True, metavar="DIR",
                     help="the bank folder to write (use it with --bank DIR)")
    imp.add_argument("--id", help="makeup id, ASCII snake_case (default: from the file name)")
    imp.add_argument("--map", metavar="TOML",
                     help="map.toml: landmarks to place by, class overrides, names, "
                          "tolerances (`python -m pydoc lianpu.importer.mapping`)")
    imp.add_argument("--force", action="store_true", help="replace an existing folder DIR")
    imp.set_defaults(run=_cmd_import)

    parser.add_argument("--debug", action="store_true",
                        help="show the traceback of an unexpected error (also LIANPU_DEBUG=1)")
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run the ``lianpu`` command; returns the exit status."""
    args = build_parser().parse_args(argv)
    debug = args.debug or os.environ.get("LIANPU_DEBUG") == "1"
    try:
        status = _run(args)
        sys.stdout.flush()  # a full disk or closed pipe under stdout fails here, not at exit
        return status
    except LianpuError as e:
        print(f"lianpu: {e}", file=sys.stderr)
        return 2
    except BrokenPipeError:
        # `lianpu aus | head -1`: the reader has what it wanted; quiet, as cat would be.
        _drop_stdout()
        return 141
    except KeyboardInterrupt:
        return _fail(debug, "interrupted", 130)
    except MemoryError:
        return _fail(debug, "out of memory: ask for less (a smaller --size, fewer frames or "
                            "cases), or lower the --max-* budgets", 1)
    except OSError as e:
        if _is_stdout(e):
            _drop_stdout()
            return _fail(debug, f"standard output: cannot be written: {e.strerror or e}", 1)
        where = f"{e.filename}: " if getattr(e, "filename", None) else ""
        return _fail(debug, f"{where}{e.strerror or e}", 1)


def _fail(debug: bool, message: str, status: int) -> int:
    """One line on stderr (the traceback too with --debug), and the exit status."""
    if debug:
        import traceback

        traceback.print_exc()
    else:
        message += " (run with --debug or LIANPU_DEBUG=1 for the traceback)"
    print(f"lianpu: {message}", file=sys.stderr)
    return status


def _is_stdout(e: OSError) -> bool:
    # Writes to stdout raise OSError without a file name (ENOSPC of `> /dev/full`).
    return getattr(e, "filename", None) is None and e.errno in (errno.ENOSPC, errno.EIO,
                                                                errno.EDQUOT)


def _drop_stdout() -> None:
    """Point stdout at /dev/null, so the interpreter's final flush fails no more."""
    try:
        fd = sys.stdout.fileno()
    except (AttributeError, ValueError, OSError):  # not a real file (captured in tests)
        return
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, fd)
    os.close(devnull)


def _run(args) -> int:
    """Run the command that ``args`` names; returns the exit status."""
    if args.command == "demo":
        from lianpu.cli.demo import render_demo

        result = render_demo(args.out, tol=args.tol, overwrite=args.force)
        counts = ", ".join(f"{k} {v} vertices" for k, v in result["vertices"].items())
        print(f"wrote {result['svg']} and {result['png']} ({counts}), "
              f"{result['gallery']}, expressions.png, presets/, {result['makeups']} makeup "
              f"SVGs and the comparison report {result['compare']} "
              f"({result['compare_rows']} rows)")
        return 0
    return args.run(args)


if __name__ == "__main__":
    sys.exit(main())
