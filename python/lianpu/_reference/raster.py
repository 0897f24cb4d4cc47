"""Twin of ``rasterize``: coverage by ``ss x ss`` point samples per pixel, winding exact.

The reference the compiled exact-area rasteriser (:func:`lianpu._kernels.rasterize`) is held
to, and what :func:`lianpu.rasterize_makeup` uses when it is given ``ss``. At every sample
centre ``((c + (k + 1/2)/ss), (r + (j + 1/2)/ss))`` px the **winding number** of a fill's
rings is computed exactly, by scanline: each non-horizontal polyline edge adds its direction
(+1 down, -1 up) where it crosses a sample row (half-open in y), and a running sum along the
row gives the winding number. A sample is inside under ``nonzero`` when the winding number is
not 0, under ``evenodd`` when it is odd; a layer covers the union of its fills. A pixel's
coverage is the fraction of its samples inside (``ss**2 + 1`` levels).
"""

import math

import numpy as np

__all__ = ["sampled_coverage"]

_BAND_SAMPLES = 1 << 23  # samples per band of rows: bounds the memory of one pass
# Farthest a polyline point may lie from the view, in samples: beyond, row and column
# indices no longer fit the integer arithmetic of the scanline.
_MAX_OFFSET = 1e15


def sampled_coverage(shapes, rows, cols, vx, vy, px_per_unit, ss):
    """Coverage ``(rows, cols)`` float32 of the union of fills, by point sampling.

    Parameters
    ----------
    shapes : iterable of (list of ndarray of shape (P, 2), str)
        Each fill: closed polylines in canvas units and its rule.
    rows, cols : int
        Image size, px.
    vx, vy : float
        Canvas point at the image's top-left corner.
    px_per_unit : float
        Pixels per canvas unit.
    ss : int
        Samples per pixel along each axis.

    Returns
    -------
    ndarray of shape (rows, cols), float32
        Fraction of each pixel's samples inside, 0..1.
    """
    out = np.zeros((rows, cols), np.float32)
    scale = px_per_unit * ss  # samples per canvas unit
    fills = []
    for polylines, rule in shapes:
        if rule not in ("nonzero", "evenodd"):
            raise ValueError(f"fill rule: expected 'nonzero' or 'evenodd', got {rule!r}")
        edges = []
        for poly in polylines:
            p = (np.asarray(poly, dtype=np.float64) - (vx, vy)) * scale
            if p.ndim != 2 or p.shape[1] != 2:
                raise ValueError(f"shapes: expected polylines of shape (P, 2), got "
                                 f"{p.shape}")
            bad = np.flatnonzero(~(np.abs(p) <= _MAX_OFFSET).all(axis=1))  # NaN, inf too
            if bad.size:
                got = np.asarray(poly, dtype=np.float64)[bad[0]].tolist()
                raise ValueError(f"shapes: polyline point {bad[0]}: expected finite canvas "
                                 f"coordinates within {_MAX_OFFSET / scale:g} units of the "
                                 f"view, got {got}")
            if len(p) >= 2:
                edges.append(np.concatenate([p, np.roll(p, -1, axis=0)], axis=1))
        if edges:
            fills.append((np.concatenate(edges), rule == "evenodd"))
    if not fills:
        return out
    allpts = np.concatenate([e[:, [0, 1]] for e, _ in fills] + [e[:, [2, 3]] for e, _ in fills])
    # Pixel box touched (whole pixels, so bands align with the ss x ss blocks).
    c0 = max(0, math.floor(allpts[:, 0].min() / ss))
    c1 = min(cols, math.ceil(allpts[:, 0].max() / ss) + 1)
    r0 = max(0, math.floor(allpts[:, 1].min() / ss))
    r1 = min(rows, math.ceil(allpts[:, 1].max() / ss) + 1)
    if c0 >= c1 or r0 >= r1:
        return out
    width = (c1 - c0) * ss
    band_px = max(1, _BAND_SAMPLES // (width * ss * ss))
    prepared = []
    for e, evenodd in fills:
        x0, y0, x1, y1 = (e[:, 0] - c0 * ss, e[:, 1], e[:, 2] - c0 * ss, e[:, 3])
        keep = y0 != y1
        x0, y0, x1, y1 = x0[keep], y0[keep], x1[keep], y1[keep]
        ylo, yhi = np.minimum(y0, y1), np.maximum(y0, y1)
        # Sample rows k (centre k + 1/2) crossed: ylo <= k + 1/2 < yhi.
        lo = np.ceil(ylo - 0.5).astype(np.int64)
        hi = np.ceil(yhi - 0.5).astype(np.int64)
        direction = np.where(y1 > y0, 1, -1).astype(np.int16)
        slope = (x1 - x0) / (y1 - y0)
        prepared.append((x0, y0, lo, hi, direction, slope, evenodd))
    for pr in range(r0, r1, band_px):
        pr_end = min(r1, pr + band_px)
        s0, s1 = pr * ss, pr_end * ss
        inside = np.zeros((s1 - s0, width), bool)
        for x0, y0, lo, hi, direction, slope, evenodd in prepared:
            a = np.maximum(lo, s0)
            b = np.minimum(hi, s1)
            n = b - a
            sel = np.flatnonzero(n > 0)
            if sel.size == 0:
                continue
            counts = n[sel]
            idx = np.repeat(sel, counts)
            starts = np.cumsum(counts) - counts
            k = a[idx] + (np.arange(idx.size) - np.repeat(starts, counts))
            x = x0[idx] + (k + 0.5 - y0[idx]) * slope[idx]
            # Samples j with centre j + 1/2 > x lie right of the crossing.
            j = np.clip(np.ceil(x - 0.5), 0, width).astype(np.int64)
            diff = np.zeros((s1 - s0, width + 1), np.int16)
            np.add.at(diff, (k - s0, j), direction[idx])
            wind = np.cumsum(diff[:, :width], axis=1, dtype=np.int16)
            inside |= (wind & 1).astype(bool) if evenodd else wind != 0
        blocks = inside.reshape(pr_end - pr, ss, c1 - c0, ss).sum(axis=(1, 3), dtype=np.int32)
        out[pr:pr_end, c0:c1] = blocks / np.float32(ss * ss)
    return out


