"""The ``lianpu`` command line."""

from __future__ import annotations

import argparse
import sys

from lianpu.errors import LianpuError

__all__ = ["main"]


def main(argv: list[str] | None = None) -> int:
    """Run the ``lianpu`` command; returns the exit status."""
    parser = argparse.ArgumentParser(prog="lianpu", description=__doc__)
    commands = parser.add_subparsers(dest="command", required=True)
    demo = commands.add_parser("demo", help="flatten, deform and write demo.svg / demo.png")
    demo.add_argument("--out", default="out/demo", help="output folder (default out/demo)")
    demo.add_argument("--tol", type=float, default=0.25, help="flattening tolerance, units")
    demo.add_argument("--force", action="store_true", help="replace existing files")
    args = parser.parse_args(argv)
    try:
        if args.command == "demo":
            from lianpu.demo import render_demo

            result = render_demo(args.out, tol=args.tol, overwrite=args.force)
            counts = ", ".join(f"{k} {v} vertices" for k, v in result["vertices"].items())
            print(f"wrote {result['svg']} and {result['png']} ({counts})")
    except LianpuError as e:
        print(f"lianpu: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
