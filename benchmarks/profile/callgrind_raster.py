"""Instructions per call of the compiled rasteriser, counted by callgrind, and an image hash.

Usage::

    python benchmarks/profile/callgrind_raster.py [--size 256 1024] [--repeat N]

Callgrind counts instructions, not time, so its counts repeat exactly from run to run even
on a loaded machine (where the wall clock swings by a third within a minute): the number to
compare when changing the kernel. The script writes the raster benchmark's drawing (guan_yu
under "angry", flattened as :mod:`lianpu.render.raster` does) at each size, compiles
``raster_driver.cpp`` with ``cpp/src/rasterize.cpp`` and the build's flags (g++; the
loader picks one of the kernel's target clones, under valgrind by the CPU it reports), and
runs the driver under ``valgrind --tool=callgrind``, counting only inside
``lianpu::rasterize``, on warm buffers. Each row also gives a hash of the image: a change
meant to keep the bytes must keep it. With ``--repeat N`` it also times N plain calls (best
of N). Needs g++, the GLM headers and valgrind.

Instructions are not time where a loop waits on its own last store: keeping the
compositing's merged colour in a register, not reading it back just stored, left the
count as it was and took 4 % of the time at 1024 px; scattering the sorts' four quarters
side by side, 5 %. Time the driver too (``--repeat``), and see where the time goes with a
sampling profiler (``perf record -e cpu-clock`` needs no hardware counters).
"""

import argparse
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
from callgrind import ROOT, build_driver, count

sys.path.insert(0, str(ROOT / "tests"))

import lianpu  # noqa: E402
from makeup_drawing import makeup_drawing  # noqa: E402


def _write(d, path):
    """The drawing's kernel arguments in the driver's layout (raster_driver.cpp)."""
    with open(path, "wb") as f:
        np.array([len(d.points), len(d.ring_offsets) - 1, len(d.fill_offsets) - 1,
                  len(d.layer_offsets) - 1, d.width, d.height], "<i8").tofile(f)
        np.array([d.scale], "<f8").tofile(f)
        np.asarray(d.points, "<f8").tofile(f)
        for offsets in (d.ring_offsets, d.fill_offsets):
            np.asarray(offsets, "<i8").tofile(f)
        np.array([rule == "evenodd" for rule in d.fill_rules], "u1").tofile(f)
        np.asarray(d.layer_offsets, "<i8").tofile(f)
        np.asarray(d.colours, "<f8").tofile(f)


def _instructions(driver, data, folder):
    """(instructions inside lianpu::rasterize of one call on warm buffers, image hash): two
    calls less one, as the first call also grows the thread's buffers, which later calls
    reuse."""
    one, stdout = count([str(driver), str(data), "1"], "lianpu::rasterize*", folder)
    two, _ = count([str(driver), str(data), "2"], "lianpu::rasterize*", folder)
    return two - one, stdout.split()[0]


def main(argv=None):
    """Compile the driver, run it under callgrind per size, print a table."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    parser.add_argument("--size", type=int, nargs="+", default=[256, 512, 1024, 2048],
                        help="image widths, px")
    parser.add_argument("--repeat", type=int, default=0,
                        help="also time this many plain calls (best of them)")
    args = parser.parse_args(argv)
    drawing = lianpu.MakeupRig(lianpu.PatternBank().makeup("guan_yu")).drawing(
        lianpu.preset("angry"))
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        driver = build_driver("raster_driver.cpp", "rasterize.cpp", folder / "raster_driver")
        for size in args.size:
            data = folder / f"guan_yu_{size}.bin"
            d = makeup_drawing(drawing, size)
            _write(d, data)
            ir, digest = _instructions(driver, data, folder)
            line = f"{d.width:>5} x {d.height:<5} px {ir / 1e6:8.2f} M instructions  image {digest}"
            if args.repeat:
                run = subprocess.run([str(driver), str(data), str(args.repeat)],
                                     capture_output=True, text=True, check=True)
                line += f"  {float(run.stdout.split()[1]):7.3f} ms"
            print(line, flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
