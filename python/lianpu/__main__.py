"""The ``lianpu`` command line."""

from __future__ import annotations

import argparse
import sys

from lianpu.errors import LianpuError

__all__ = ["main"]


def _bank(folder: str | None):
    from lianpu.bank import PatternBank, bundled_path

    if folder:
        return PatternBank(folder, bundled=bundled_path() is not None)
    return PatternBank()


def _cmd_makeups(args) -> int:
    bank = _bank(args.bank)
    for m in bank.makeups():
        print(f"{m.id}\t{m.name_zh}\t{m.name_en}\t{m.face_type}")
    return 0


def _cmd_render(args) -> int:
    from lianpu.render import write_render

    bank = _bank(args.bank)
    path = write_render(bank.makeup(args.makeup), args.out, size=args.size,
                        overwrite=args.force)
    print(f"wrote {path}")
    return 0


def _cmd_bank_check(args) -> int:
    bank = _bank(args.dir)
    report = bank.check()
    print(report)
    if args.sheet != "-":
        from pathlib import Path

        from lianpu._files import write_atomic
        from lianpu.render import contact_sheet, encode_png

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
            sheet = contact_sheet(patterns, makeups, cell=args.cell)
            path = write_atomic(args.sheet, encode_png(sheet), overwrite=args.force)
            print(f"wrote {path} ({len(patterns)} patterns, {len(makeups)} makeups)")
    return 0 if report.ok else 1


def main(argv: list[str] | None = None) -> int:
    """Run the ``lianpu`` command; returns the exit status."""
    parser = argparse.ArgumentParser(prog="lianpu", description=__doc__)
    commands = parser.add_subparsers(dest="command", required=True)
    demo = commands.add_parser("demo", help="flatten, deform and write demo.svg / demo.png")
    demo.add_argument("--out", default="out/demo", help="output folder (default out/demo)")
    demo.add_argument("--tol", type=float, default=0.25, help="flattening tolerance, units")
    demo.add_argument("--force", action="store_true", help="replace existing files")

    makeups = commands.add_parser("makeups", help="list the bank's makeups")
    makeups.add_argument("--bank", metavar="DIR", help="a user folder besides the bundled bank")
    makeups.set_defaults(run=_cmd_makeups)

    render = commands.add_parser("render", help="render a makeup to .svg or .png")
    render.add_argument("--makeup", required=True, help="makeup id (see `lianpu makeups`)")
    render.add_argument("-o", "--out", required=True, help="output file, .svg or .png")
    render.add_argument("--size", type=int, default=512, help="width in px (default 512)")
    render.add_argument("--force", action="store_true", help="replace an existing file")
    render.add_argument("--bank", metavar="DIR", help="a user folder besides the bundled bank")
    render.set_defaults(run=_cmd_render)

    bank = commands.add_parser("bank", help="the pattern bank")
    bank_cmds = bank.add_subparsers(dest="bank_command", required=True)
    check = bank_cmds.add_parser("check", help="validate the bank or a user folder")
    check.add_argument("dir", nargs="?", help="a user folder (checked with the bundled bank)")
    check.add_argument("--sheet", metavar="PNG", default="bank-sheet.png",
                       help="contact sheet of every pattern and makeup (default "
                            "bank-sheet.png; '-' for none)")
    check.add_argument("--cell", type=int, default=128, help="sheet tile width, px")
    check.add_argument("--force", action="store_true", help="replace an existing sheet")
    check.set_defaults(run=_cmd_bank_check)

    args = parser.parse_args(argv)
    try:
        if args.command == "demo":
            from lianpu.demo import render_demo

            result = render_demo(args.out, tol=args.tol, overwrite=args.force)
            counts = ", ".join(f"{k} {v} vertices" for k, v in result["vertices"].items())
            print(f"wrote {result['svg']} and {result['png']} ({counts}), "
                  f"{result['gallery']} and {result['makeups']} makeup SVGs")
            return 0
        return args.run(args)
    except LianpuError as e:
        print(f"lianpu: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
