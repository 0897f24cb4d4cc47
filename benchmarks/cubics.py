"""Cubic Bezier test sets and the yardsticks of a flattening.

- :func:`random_cubics` and :func:`adversarial_cubics`: the fixed inputs.
- :func:`curvature_integral`: ``I = ∫ √κ ds = ∫ sqrt(|B'×B''| / |B'|) dt`` by composite
  Gauss-Legendre quadrature (128 panels of 16 nodes); a tolerance ``tol`` then needs about
  ``I / √(8 tol)`` chords (a chord of length L on curvature κ deviates by about κL²/8).
- :func:`wang_pieces`: uniform subdivision by Wang's bound,
  ``n = ceil(sqrt(3·2/8 · max|P_{i+2} - 2P_{i+1} + P_i| / tol))``.
- :func:`pieces` and :func:`piece_errors`: the chords of a flattening and, by dense
  sampling of each piece, the largest distance from the curve to its chord.
"""

import numpy as np

_PANELS, _ORDER = 128, 16
_CHUNK = 256  # segments (or 64 x pieces) per vectorised block, to bound memory


def random_cubics(gen, count):
    """``count`` segments with control points uniform in a 100 x 100 box."""
    return gen.uniform(0.0, 100.0, (count, 4, 2))


def _placed(gen, unit, scale):
    """Unit-size shapes ``(k, 4, 2)``, randomly rotated, scaled and offset."""
    angle = gen.uniform(0.0, 2.0 * np.pi, len(unit))
    c, s = np.cos(angle)[:, None], np.sin(angle)[:, None]
    x, y = unit[..., 0], unit[..., 1]
    rotated = np.stack([c * x - s * y, s * x + c * y], axis=-1)
    return rotated * scale + gen.uniform(0.0, 100.0, (len(unit), 1, 2))


def adversarial_cubics(gen):
    """Hard segments, shuffled: near and exact cusps, loops, collinear doubling back,
    closed single-segment loops, degenerate, tiny (1e-4 units) and huge (1e5 units) ones.
    """
    cusp = np.array([[0.0, 0.0], [1.0, 1.0], [0.0, 1.0], [1.0, 0.0]])
    near_cusp = cusp + np.concatenate(
        [np.zeros((100, 1, 2)),
         10.0 ** gen.uniform(-7, -1, (100, 2, 1)) * gen.normal(size=(100, 2, 2)),
         np.zeros((100, 1, 2))], axis=1)
    loop = np.array([[0.0, 0.0], [1.5, 1.0], [-0.5, 1.0], [1.0, 0.0]])
    loops = loop + gen.normal(0.0, 0.1, (100, 4, 2))
    along = np.array([0.0, 1.5, -0.5, 1.0]) + gen.normal(0.0, 0.2, (100, 4))
    collinear = np.stack([along, np.zeros_like(along)], axis=-1)
    closed = np.array([[0.0, 0.0], [1.0, 1.0], [-1.0, 1.0], [0.0, 0.0]]) + np.zeros((20, 4, 2))
    line = np.array([[0.0, 0.0], [0.0, 0.0], [1.0, 0.0], [1.0, 0.0]]) + np.zeros((10, 4, 2))
    sets = [
        _placed(gen, np.repeat(cusp[None], 10, axis=0), 100.0),
        _placed(gen, near_cusp, gen.uniform(10.0, 100.0, (100, 1, 1))),
        _placed(gen, loops, gen.uniform(10.0, 100.0, (100, 1, 1))),
        _placed(gen, collinear, gen.uniform(10.0, 100.0, (100, 1, 1))),
        _placed(gen, closed, 50.0),
        _placed(gen, line, 50.0),
        np.repeat(gen.uniform(0.0, 100.0, (10, 1, 2)), 4, axis=1),  # four equal points
        gen.uniform(0.0, 1e-4, (100, 4, 2)) + gen.uniform(0.0, 100.0, (100, 1, 2)),
        gen.uniform(0.0, 1e5, (20, 4, 2)),
    ]
    closed_rows = np.arange(sum(map(len, sets[:4])), sum(map(len, sets[:5])))
    ctrl = np.concatenate(sets)
    ctrl[closed_rows, 3] = ctrl[closed_rows, 0]  # exactly closed, despite rounding
    return ctrl[gen.permutation(len(ctrl))]


def bezier(ctrl, t):
    """Points ``(..., K, 2)`` of segments ``ctrl (..., 4, 2)`` at parameters ``t (..., K)``."""
    u = 1.0 - t
    basis = np.stack([u**3, 3.0 * u * u * t, 3.0 * u * t * t, t**3], axis=-1)
    return np.einsum("...kc,...cd->...kd", basis, ctrl)


def curvature_integral(ctrl):
    """``∫ √κ ds`` of every segment, ``(S,)``, canvas units to the power 1/2."""
    nodes, weights = np.polynomial.legendre.leggauss(_ORDER)
    h = 1.0 / _PANELS
    t = (np.arange(_PANELS)[:, None] * h + (nodes + 1.0) * h / 2.0).ravel()
    w = np.tile(weights * h / 2.0, _PANELS)
    u = 1.0 - t
    out = np.empty(len(ctrl))
    for start in range(0, len(ctrl), _CHUNK):
        d = np.diff(ctrl[start:start + _CHUNK], axis=1)[:, :, None, :]  # (s, 3, 1, 2)
        first = 3.0 * (u[:, None] ** 2 * d[:, 0] + 2.0 * (u * t)[:, None] * d[:, 1]
                       + t[:, None] ** 2 * d[:, 2])
        second = 6.0 * (u[:, None] * (d[:, 1] - d[:, 0]) + t[:, None] * (d[:, 2] - d[:, 1]))
        cross = np.abs(first[..., 0] * second[..., 1] - first[..., 1] * second[..., 0])
        speed = np.hypot(first[..., 0], first[..., 1])
        ratio = np.divide(cross, speed, out=np.zeros_like(cross), where=speed > 0.0)
        out[start:start + _CHUNK] = np.sqrt(ratio) @ w
    return out


def wang_pieces(ctrl, tol):
    """Pieces per segment of uniform subdivision by Wang's bound, ``(S,)`` int."""
    second = ctrl[:, 2:] - 2.0 * ctrl[:, 1:3] + ctrl[:, :2]
    m = np.hypot(second[..., 0], second[..., 1]).max(axis=1)
    return np.maximum(1, np.ceil(np.sqrt(3.0 * 2.0 / 8.0 * m / tol))).astype(np.int64)


def pieces(segment, t):
    """``(segment, t_start, t_end)`` of every chord of a ``flatten_cubics`` result.

    A vertex with ``t < 1`` starts a chord, which ends at the next vertex of the same
    segment, else at the segment's own ``t = 1`` (the next segment's ``t = 0``, or the
    closing point of a closed sub-path).
    """
    same = np.append(segment[1:] == segment[:-1], False)
    t_end = np.where(same, np.append(t[1:], 1.0), 1.0)
    starts = t < 1.0
    return segment[starts], t[starts], t_end[starts]


def _chord_distances(ctrl, segment, t0, t1, ts):
    """Distances ``(p, K)`` from curve points at ``ts (p, K)`` to the chords t0 -> t1."""
    ends = bezier(ctrl[segment], np.column_stack([t0, t1]))
    q = bezier(ctrl[segment], ts)
    a, ab = ends[:, :1], ends[:, 1:] - ends[:, :1]
    length2 = np.sum(ab * ab, axis=-1)
    along = np.divide(np.sum((q - a) * ab, axis=-1), length2,
                      out=np.zeros(q.shape[:2]), where=length2 > 0.0)
    gap = q - a - np.clip(along, 0.0, 1.0)[..., None] * ab
    return np.hypot(gap[..., 0], gap[..., 1])


def piece_errors(ctrl, segment, t0, t1, samples=65):
    """Largest distance from each piece of curve to its chord, by dense sampling.

    ``samples`` evenly spaced parameters per piece, then as many again between the
    neighbours of the largest one: a resolution of ``1 / samples**2`` of the piece.
    """
    out = np.empty(len(segment))
    s = np.linspace(0.0, 1.0, samples)
    block = 64 * _CHUNK
    for start in range(0, len(segment), block):
        sl = slice(start, start + block)
        seg, a, b = segment[sl], t0[sl, None], t1[sl, None]
        coarse = _chord_distances(ctrl, seg, a[:, 0], b[:, 0], a + (b - a) * s)
        peak = s[np.argmax(coarse, axis=1)][:, None]
        h = 1.0 / (samples - 1)
        local = np.clip(peak - h + 2.0 * h * s, 0.0, 1.0)
        fine = _chord_distances(ctrl, seg, a[:, 0], b[:, 0], a + (b - a) * local)
        out[sl] = np.maximum(coarse.max(axis=1), fine.max(axis=1))
    return out
