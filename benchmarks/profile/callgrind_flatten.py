"""Instructions per output point of ``flatten_cubics``, counted by callgrind.

Usage::

    python benchmarks/profile/callgrind_flatten.py [--tol 1 0.25 0.05] [--repeat N]

Callgrind counts instructions, not time, so its counts repeat exactly from run to run even
on a loaded machine: the number to compare when changing the kernel. The script writes the
flatten benchmark's cubics (``bench_flatten``: the same seeds), compiles
``flatten_driver.cpp`` with ``cpp/src/flatten.cpp`` and the build's flags (g++; the
x86-64-v3 clone runs where the CPU has it), and runs the driver under
``valgrind --tool=callgrind``, counting only inside ``flatten_cubics``. With ``--repeat N``
it also times N plain calls (best of N). Needs g++, the GLM headers and valgrind.
"""

import argparse
import subprocess
import sys
import tempfile
from pathlib import Path

from callgrind import HERE, build_driver, count

sys.path.insert(0, str(HERE.parent))

import cubics  # noqa: E402
from fixtures import rng  # noqa: E402


def _sets(folder):
    """The benchmark's cubic sets, written to files: ``{name: path}``."""
    gen = rng("flatten")  # drawn in bench_flatten's order
    sets = {"random": cubics.random_cubics(gen, 2000),
            "adversarial": cubics.adversarial_cubics(gen)}
    paths = {}
    for name, ctrl in sets.items():
        paths[name] = folder / f"{name}.bin"
        ctrl.astype("<f8").tofile(paths[name])
    return paths


def _instructions(driver, data, tol, folder):
    """(instructions inside flatten_cubics, output points) of one call."""
    ir, stdout = count([str(driver), str(data), str(tol)], "*flatten_cubics*", folder)
    return ir, int(stdout.split()[0])


def main(argv=None):
    """Compile the driver, run it under callgrind per set and tolerance, print a table."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    parser.add_argument("--tol", type=float, nargs="+", default=[1.0, 0.25, 0.05])
    parser.add_argument("--repeat", type=int, default=0,
                        help="also time this many plain calls (best of them)")
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        driver = build_driver("flatten_driver.cpp", "flatten.cpp", folder / "flatten_driver")
        for name, data in _sets(folder).items():
            for tol in args.tol:
                ir, points = _instructions(driver, data, tol, folder)
                line = f"{name:<12} tol={tol:<5g} {points:>7} points {ir / points:7.1f} instr/point"
                if args.repeat:
                    run = subprocess.run([str(driver), str(data), str(tol), str(args.repeat)],
                                         capture_output=True, text=True, check=True)
                    us = float(run.stdout.split()[2])
                    line += f"  {us:8.1f} us  {points / us:6.1f} M points/s"
                print(line, flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
