"""Truths for the compiled rasteriser (``lianpu._core.rasterize``), in float64 NumPy.

- :func:`clipped_coverage`: each pixel's covered area, by clipping the polygon to the
  pixel. Sutherland-Hodgman clipping of a ring against a pixel's four sides keeps the parts
  inside and replaces every excursion outside by a path along the side it crossed. Once the
  ring is cut at every grid line, each piece lies within one cell of the grid, so the
  clipped ring is the ring with every point clamped into the pixel (a piece beyond a side
  lands straight on it), and its area is the shoelace integral ``∮ x dy`` of the clamped
  pieces; pieces above or below the pixel land on a horizontal side and add nothing. Exact
  for rings that do not overlap themselves or each other inside a pixel.
- :func:`sampled_coverage`: ``n x n`` point samples per pixel with the exact winding number
  at each, for the pixels where sub-paths overlap.

Coordinates are pixels: pixel ``(r, c)`` is ``[c, c+1) x [r, r+1)``.
"""

from __future__ import annotations

import numpy as np


def _cut_at_grid(ring: np.ndarray) -> np.ndarray:
    """The closed ring's edges cut at every integer x and y: pieces ``(K, 4)`` x0 y0 x1 y1."""
    a = ring
    b = np.roll(ring, -1, axis=0)
    d = b - a
    ts = [np.zeros(len(a)), np.ones(len(a))]
    owners = [np.arange(len(a))] * 2
    for axis in (0, 1):
        lo = np.minimum(a[:, axis], b[:, axis])
        hi = np.maximum(a[:, axis], b[:, axis])
        first = np.floor(lo) + 1
        count = np.maximum(0, np.ceil(hi) - first).astype(np.int64)
        edge = np.repeat(np.arange(len(a)), count)
        k = np.arange(edge.size) - np.repeat(np.cumsum(count) - count, count)
        lines = first[edge] + k
        ts.append((lines - a[edge, axis]) / d[edge, axis])
        owners.append(edge)
    t = np.concatenate(ts)
    owner = np.concatenate(owners)
    order = np.lexsort((t, owner))
    t, owner = t[order], owner[order]
    same = owner[1:] == owner[:-1]
    t0, t1, e = t[:-1][same], t[1:][same], owner[:-1][same]
    keep = t1 > t0
    t0, t1, e = t0[keep], t1[keep], e[keep]
    p0 = a[e] + t0[:, None] * d[e]
    p1 = a[e] + t1[:, None] * d[e]
    return np.concatenate([p0, p1], axis=1)


def _ring_area(pieces: np.ndarray, width: int, height: int) -> tuple[np.ndarray, np.ndarray]:
    """Signed clipped area of one ring in every pixel ``(height, width)``, and its cells."""
    area = np.zeros((height, width))
    touched = np.zeros((height, width), bool)
    x0, y0, x1, y1 = pieces.T
    row = np.floor(0.5 * (y0 + y1)).astype(np.int64)
    col = np.floor(0.5 * (x0 + x1)).astype(np.int64)
    inside = (row >= 0) & (row < height)
    x0, y0, x1, y1, row, col = (v[inside] for v in (x0, y0, x1, y1, row, col))
    on = (col >= 0) & (col < width)
    touched[row[on], col[on]] = True
    dy = y1 - y0
    keep = dy != 0
    x0, x1, dy, row, col = x0[keep], x1[keep], dy[keep], row[keep], col[keep]
    # A pixel (r, c) gets, from a piece of its row in column k: the piece clamped to
    # [c, c+1] in x, whose ∮ x dy is dy * c for k < c, dy * (c + 1) for k > c, and the
    # trapezoid dy * mean(x) for k == c. Every ring's dy over one row sums to 0, so the
    # constant c drops out: dy for k > c, dy * (mean(x) - c) for k == c.
    mid = 0.5 * (x0 + x1)
    for r in np.unique(row):
        sel = row == r
        cols, d, m = col[sel], dy[sel], mid[sel]
        # Pieces of column k at index k + 1 (left and right of the image at the ends);
        # the sum over columns > c is the total minus those <= c.
        right = np.zeros(width + 2)
        np.add.at(right, np.clip(cols, -1, width) + 1, d)
        right_sum = d.sum() - np.cumsum(right)[1:width + 1]
        own = np.zeros(width)
        on_row = (cols >= 0) & (cols < width)
        np.add.at(own, cols[on_row], d[on_row] * (m[on_row] - cols[on_row]))
        area[r] = right_sum + own
    return area, touched


def _depth(ring: np.ndarray, rings: list[np.ndarray]) -> int:
    """How many other rings contain the ring's first vertex (even-odd crossing test)."""
    x, y = ring[0]
    depth = 0
    for other in rings:
        if other is ring:
            continue
        a, b = other, np.roll(other, -1, axis=0)
        cross = (a[:, 1] <= y) != (b[:, 1] <= y)
        xs = a[cross, 0] + (y - a[cross, 1]) * (b[cross, 0] - a[cross, 0]) / (
            b[cross, 1] - a[cross, 1])
        depth += int(np.count_nonzero(xs < x) % 2)
    return depth


def clipped_coverage(fills, width: int, height: int) -> tuple[np.ndarray, np.ndarray]:
    """Exact coverage of the union of fills whose rings do not overlap inside a pixel.

    Parameters
    ----------
    fills : list of (list of ndarray (P, 2), str)
        Rings in pixels and their fill rule, ``"nonzero"`` or ``"evenodd"``.
    width, height : int
        Image size, px.

    Returns
    -------
    coverage : ndarray (height, width), float64
        Covered area of each pixel, 0..1.
    rings : ndarray (height, width), int
        How many rings cross each pixel: where it exceeds 1, rings may overlap inside the
        pixel and the coverage is exact only if they do not.
    """
    total = np.zeros((height, width))
    crossing = np.zeros((height, width), np.int64)
    for rings, rule in fills:
        rings = [np.asarray(r, np.float64) for r in rings if len(r) >= 2]
        signed = np.zeros((height, width))
        for ring in rings:
            area, touched = _ring_area(_cut_at_grid(ring), width, height)
            crossing += touched
            if rule == "evenodd":
                # Nested rings alternate inside and outside: orient each by its depth.
                orientation = np.sign(np.sum(ring[:, 0] * np.roll(ring[:, 1], -1)
                                             - np.roll(ring[:, 0], -1) * ring[:, 1]))
                want = 1.0 if _depth(ring, rings) % 2 == 0 else -1.0
                area = area * (want * orientation if orientation else 1.0)
            signed += area
        total += np.minimum(1.0, np.abs(signed))
    return np.minimum(1.0, total), crossing


def sampled_coverage(fills, pixels: np.ndarray, n: int = 64) -> np.ndarray:
    """Coverage of the union of fills at some pixels, by ``n x n`` winding-exact samples.

    Parameters
    ----------
    fills : list of (list of ndarray (P, 2), str)
        As :func:`clipped_coverage`.
    pixels : ndarray (K, 2) of int
        ``(row, column)`` of each pixel.
    n : int, default 64
        Samples per pixel along each axis, at ``(c + (i + 1/2) / n, r + (j + 1/2) / n)``.

    Returns
    -------
    ndarray (K,)
        Fraction of each pixel's samples inside.
    """
    out = np.zeros(len(pixels))
    offsets = (np.arange(n) + 0.5) / n
    for k, (r, c) in enumerate(pixels):
        ys = r + offsets
        xs = c + offsets
        inside = np.zeros((n, n), bool)
        for rings, rule in fills:
            wind = np.zeros((n, n), np.int64)
            for ring in rings:
                ring = np.asarray(ring, np.float64)
                a, b = ring, np.roll(ring, -1, axis=0)
                near = (np.maximum(a[:, 1], b[:, 1]) >= r) & (np.minimum(a[:, 1], b[:, 1]) <= r + 1)
                a, b = a[near], b[near]
                cross = (a[:, 1][None] <= ys[:, None]) != (b[:, 1][None] <= ys[:, None])
                with np.errstate(divide="ignore", invalid="ignore"):
                    xc = a[:, 0] + (ys[:, None] - a[:, 1]) * (b[:, 0] - a[:, 0]) / (
                        b[:, 1] - a[:, 1])
                direction = np.where(b[:, 1] > a[:, 1], 1, -1)
                # Winding at (x, y): the directions of the crossings left of x.
                left = cross[:, :, None] & (xc[:, :, None] < xs[None, None, :])
                wind += np.einsum("yex,e->yx", left.astype(np.int64), direction)
            inside |= (wind != 0) if rule == "nonzero" else (wind % 2 == 1)
        out[k] = inside.mean()
    return out


def crossings(rings: list[np.ndarray]) -> np.ndarray:
    """Points ``(K, 2)`` where closed rings cross themselves or each other.

    Edges that share a vertex (neighbours along one ring) do not count.
    """
    rings = [np.asarray(r, np.float64) for r in rings if len(r) >= 2]
    if not rings:
        return np.zeros((0, 2))
    a = np.concatenate(rings)
    b = np.concatenate([np.roll(r, -1, axis=0) for r in rings])
    ring = np.repeat(np.arange(len(rings)), [len(r) for r in rings])
    index = np.concatenate([np.arange(len(r)) for r in rings])
    size = np.array([len(r) for r in rings])[ring]
    i, j = np.triu_indices(len(a), 1)
    same = ring[i] == ring[j]
    gap = np.abs(index[i] - index[j])
    neighbours = same & ((gap == 1) | (gap == size[i] - 1))
    i, j = i[~neighbours], j[~neighbours]
    p, r = a[i], b[i] - a[i]
    q, t_ = a[j], b[j] - a[j]
    denom = r[:, 0] * t_[:, 1] - r[:, 1] * t_[:, 0]
    qp = q - p
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (qp[:, 0] * t_[:, 1] - qp[:, 1] * t_[:, 0]) / denom
        u = (qp[:, 0] * r[:, 1] - qp[:, 1] * r[:, 0]) / denom
    hit = (denom != 0) & (t >= 0) & (t <= 1) & (u >= 0) & (u <= 1)
    return p[hit] + t[hit, None] * r[hit]


def overlap_pixels(fills, width: int, height: int, crossing: np.ndarray,
                   margin: int = 2) -> tuple[np.ndarray, bool]:
    """Where :func:`clipped_coverage` may not be exact.

    Returns
    -------
    mask : ndarray (height, width) of bool
        Pixels crossed by more than one ring, and those within ``margin`` pixels of a
        point where rings cross.
    crossed : bool
        Whether any rings of the fills cross at all: then regions they enclose together
        (the lens of two crossing rings, a loop) may be wrong in the truth far from any
        crossing too.
    """
    mask = crossing > 1
    pts = crossings([r for rings, _ in fills for r in rings])
    if len(pts):
        r = np.floor(pts[:, 1]).astype(np.int64)
        c = np.floor(pts[:, 0]).astype(np.int64)
        for dr in range(-margin, margin + 1):
            for dc in range(-margin, margin + 1):
                rr, cc = r + dr, c + dc
                ok = (rr >= 0) & (rr < height) & (cc >= 0) & (cc < width)
                mask[rr[ok], cc[ok]] = True
    return mask, bool(len(pts))


def clip_to_box(ring: np.ndarray, x0: float, y0: float, x1: float, y1: float) -> np.ndarray:
    """The ring clipped to a box by Sutherland-Hodgman (same area inside the box)."""
    poly = [tuple(p) for p in np.asarray(ring, np.float64)]
    for axis, bound, keep_above in ((0, x0, True), (0, x1, False), (1, y0, True),
                                    (1, y1, False)):
        out = []
        for k, a in enumerate(poly):
            b = poly[(k + 1) % len(poly)]
            ia = (a[axis] >= bound) if keep_above else (a[axis] <= bound)
            ib = (b[axis] >= bound) if keep_above else (b[axis] <= bound)
            if ia:
                out.append(a)
            if ia != ib:
                t = (bound - a[axis]) / (b[axis] - a[axis])
                out.append(tuple(a[q] + t * (b[q] - a[q]) for q in range(2)))
        poly = out
    return np.array(poly).reshape(-1, 2)
