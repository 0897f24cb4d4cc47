"""Exact curve helpers shared by the flattening tests: evaluation, sub-paths, distances."""

import numpy as np


def bezier(ctrl, t):
    """Cubic Bezier ``ctrl (4, 2)`` at parameters ``t (n,)``, Bernstein form."""
    t = np.asarray(t, dtype=np.float64)[:, None]
    return ((1 - t) ** 3 * ctrl[0] + 3 * (1 - t) ** 2 * t * ctrl[1]
            + 3 * (1 - t) * t**2 * ctrl[2] + t**3 * ctrl[3])


def subpaths(ctrl):
    """``[(first, last, closed)]`` by the spec's exact-equality rules."""
    out, first = [], 0
    for s in range(1, len(ctrl) + 1):
        if s == len(ctrl) or not np.array_equal(ctrl[s, 0], ctrl[s - 1, 3]):
            out.append((first, s - 1, bool(np.array_equal(ctrl[s - 1, 3], ctrl[first, 0]))))
            first = s
    return out


def distance_to_polyline(samples, vertices, closed):
    """Distance from each sample to the nearest edge of a polyline (chunked)."""
    a = vertices if closed else vertices[:-1]
    b = np.roll(vertices, -1, axis=0) if closed else vertices[1:]
    ab = b - a
    length2 = np.maximum((ab**2).sum(axis=1), np.finfo(float).tiny)
    out = np.empty(len(samples))
    for start in range(0, len(samples), 256):
        p = samples[start:start + 256, None, :]
        u = np.clip(((p - a) * ab).sum(axis=2) / length2, 0.0, 1.0)
        out[start:start + 256] = np.hypot(*(p - a - u[..., None] * ab).transpose(2, 0, 1)).min(1)
    return out
