"""``Lattice.inverse_map`` over a 1024 x 1024 image: time, accuracy, and the warp's cost.

A 4x4 lattice (degree (3, 3)) over a box; the image covers exactly the box
(``rect=box``). The four inner control points move by 8 % of the box width in random
directions, the boundary stays fixed; the map is checked fold-free (Jacobian > 0 on a
dense grid). Accuracy: ``map_x, map_y`` against the exact ``Lattice.invert`` of every 7th
pixel centre in each direction, converted to pixels as in docs/reference/kernels.md
(``(xs - rx0)/sx - 0.5``). Baselines: ``Lattice.invert`` of every pixel (the exact
route), and ``cv2.remap`` of a 1024 x 1024 RGB uint8 image with the maps (the warp).
"""

from functools import partial

import cv2
import numpy as np

import lianpu
from fixtures import rng
from report import Row

BOX = (40.0, 60.0, 360.0, 380.0)
SHAPE = (1024, 1024)
STEP = 7
TIME_TARGET = 5.0  # ms
ERROR_TARGET = 0.02  # px


def _pixel_centres(rows, cols):
    """Canvas points ``(len(rows) * len(cols), 2)`` of pixel centres, row-major."""
    x0, y0, x1, y1 = BOX
    sx, sy = (x1 - x0) / SHAPE[1], (y1 - y0) / SHAPE[0]
    gx, gy = np.meshgrid(x0 + (cols + 0.5) * sx, y0 + (rows + 0.5) * sy)
    return np.column_stack([gx.ravel(), gy.ravel()]), (sx, sy)


def fold_free_dP(lattice, gen):
    """Inner control points moved by 8 % of the box width; raise if the map folds."""
    x0, y0, x1, _ = BOX
    dP = np.zeros(lattice.shape + (2,))
    angle = gen.uniform(0.0, 2.0 * np.pi, (2, 2))
    dP[1:3, 1:3] = 0.08 * (x1 - x0) * np.stack([np.cos(angle), np.sin(angle)], axis=-1)
    grid, _ = _pixel_centres(np.arange(0, SHAPE[0], 4), np.arange(0, SHAPE[1], 4))
    if not lattice.jacobian_det(grid, dP).min() > 0.0:
        raise AssertionError("inverse_map benchmark: the chosen dP folds the lattice")
    return dP


def inverse_map(timer, quick):
    """Rows of inverse_map time against the exact route and the warp, and its error."""
    del quick  # the exact route is timed once either way
    cv2.setNumThreads(1)
    gen = rng("inverse_map")
    lattice = lianpu.Lattice(BOX, (3, 3))
    dP = fold_free_dP(lattice, gen)
    make_map = partial(lattice.inverse_map, SHAPE, dP, rect=BOX)
    map_x, map_y = make_map()
    t_map = timer.best(make_map)

    rows_, cols_ = np.arange(0, SHAPE[0], STEP), np.arange(0, SHAPE[1], STEP)
    targets, (sx, sy) = _pixel_centres(rows_, cols_)
    sources, _ = lattice.invert(targets, dP)
    exact_x = (sources[:, 0] - BOX[0]) / sx - 0.5
    exact_y = (sources[:, 1] - BOX[1]) / sy - 0.5
    got_x, got_y = map_x[np.ix_(rows_, cols_)].ravel(), map_y[np.ix_(rows_, cols_)].ravel()
    error = float(np.nanmax(np.hypot(got_x - exact_x, got_y - exact_y)))

    everything, _ = _pixel_centres(np.arange(SHAPE[0]), np.arange(SHAPE[1]))
    t_exact = timer.best(partial(lattice.invert, everything, dP))
    image = gen.integers(0, 256, SHAPE + (3,), dtype=np.uint8)
    t_remap = timer.best(partial(cv2.remap, image, map_x, map_y, cv2.INTER_LINEAR))

    case = "4x4 1024x1024 tol=0.01"
    return [
        Row("inverse_map", case, t_map * 1e3, "ms", "Lattice.invert every pixel",
            t_exact / t_map, ("<=", TIME_TARGET)),
        Row("inverse_map", case, t_map * 1e3, "ms", "cv2.remap RGB u8 (the warp)",
            t_remap / t_map),
        Row("inverse_map_error", f"{case} every {STEP}th px ({len(targets)} px)", error, "px",
            "Lattice.invert", None, ("<=", ERROR_TARGET)),
        Row("invert", "4x4 every pixel (1048576)", t_exact * 1e3, "ms"),
        Row("remap", "1024x1024 RGB uint8 INTER_LINEAR", t_remap * 1e3, "ms"),
    ]
