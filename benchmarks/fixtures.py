"""Inputs shared by the FFD benchmarks: seeds, lattice grids, boxes, points, displacements.

Every benchmark draws from its own generator seeded by its name, so a row's inputs do not
depend on which other benchmarks ran before it (``--only``).
"""

import math
import zlib

import numpy as np

import lianpu
from lianpu import _reference

#: Control-point grids (l+1, m+1), i.e. degrees (1,1), (3,2), (3,3), (5,5), (7,7).
GRIDS = ((2, 2), (4, 3), (4, 4), (6, 6), (8, 8))
#: The lattice box (x0, y0, x1, y1), canvas units.
BOX = (10.0, 20.0, 110.0, 100.0)


def rng(name):
    """A generator seeded by ``name``."""
    return np.random.default_rng(zlib.crc32(name.encode()))


def grid_name(grid):
    """'4x3' for the grid (4, 3)."""
    return f"{grid[0]}x{grid[1]}"


def count_name(n):
    """'1e6' for 1000000, else the number."""
    e = round(math.log10(n))
    return f"1e{e}" if 10**e == n else str(n)


def lattices(grid, gen, weighted=False):
    """(compiled Lattice, reference Lattice, dP) on :data:`BOX` for a control-point grid.

    Weights, if any, are uniform in [0.5, 2]; dP is normal with sigma 5 % of the box width.
    """
    degree = (grid[0] - 1, grid[1] - 1)
    weights = gen.uniform(0.5, 2.0, grid) if weighted else None
    dP = gen.normal(0.0, 0.05 * (BOX[2] - BOX[0]), grid + (2,))
    return lianpu.Lattice(BOX, degree, weights), _reference.Lattice(BOX, degree, weights), dP


def points(n, gen):
    """``n`` points uniform in :data:`BOX` grown by 5 % on every side (most inside)."""
    x0, y0, x1, y1 = BOX
    mx, my = 0.05 * (x1 - x0), 0.05 * (y1 - y0)
    return gen.uniform((x0 - mx, y0 - my), (x1 + mx, y1 + my), (n, 2))


def check_close(actual, expected, what, rtol=1e-9):
    """Raise ``AssertionError`` unless the compiled result matches its baseline."""
    scale = max(1.0, float(np.max(np.abs(expected))))
    err = float(np.max(np.abs(actual - expected))) if expected.size else 0.0
    if not err <= rtol * scale:
        raise AssertionError(f"{what}: max |compiled - baseline| = {err:.3g}")
