"""Layers that move together: coupled classes and rigid emblems, solved when a makeup binds.

Coupled classes (:mod:`lianpu.au.coupling`). Every class instance has its own lattice, so
where two layers meet in the art (the colour field under a white ground, the mouth-corner
strokes at the lips) they move apart under an expression unless one follows the other.
For a follower instance and every AU ``a``, the motion wanted at each of its points ``p``
in *this makeup* is

    u_a(p) = (1 - W(p)) own_a(p) + W(p) lead_a(p),

``own_a`` the follower's own action, ``lead_a`` the leaders' motion there (their lattice
evaluated at ``p`` inside their box, the motion of their nearest outline point outside it;
where several reach, a soft maximum of their weights, ``w^8``), ``W = max_L w_L``,
``w_L = 1`` inside leader ``L``'s shapes and ``smoothstep(1 - d / reach)`` at distance
``d`` from its outline. One class lattice cannot follow a leader's edge closely (a
degree-8 field lattice fitted to it misses by 12 units), so the follower's points that a
leader reaches are cut into short pieces (at most 48 points, 60 units of arc), each bound
to a small degree-3 lattice around it, whose displacements for every AU are fitted by
least squares to ``u_a`` at the piece's points and, more loosely, on a grid of its box;
then blended back towards the fit of the own action, ``base + beta (fit - base)``, by the
largest ``beta`` that keeps every single AU, every preset and every pair of presets at
half intensity fold-free at the piece's points (all those checks at once: the Jacobian is
linear in the displacements, :func:`displacement_gradients`). Every other point keeps its
class lattice. Pieces are just more Rig sets: the compiled Rig and its one-call evaluation
do not change, and the expression stays linear in the intensities. A piece moves its points
otherwise than the class lattice they were flattened for, so the rig certifies the pieces'
chords again under their own motion and fits the pieces once more at the refined points
(:class:`lianpu.MakeupRig`): the flattening tolerance holds on coupled rings too.

Rigid emblems (``data-motion="rigid"``). A rigid pattern moves by the best-fit similarity
``x -> x + A (x - c) + t``, ``A = [[a, -b], [b, a]]``, of its (coupled) lattice motion at its
points. The least-squares fit of ``(a, b, t)`` is a linear map of the motion, so the fit of
each AU's motion, stored as the displacements of a degree-1 lattice around the pattern
(bilinear interpolation reproduces an affine map exactly), sums under any mix of AUs to the
best-fit similarity of the mixed motion, and a sum of such maps is a similarity again: the
emblem keeps its shape exactly under every expression (up to rounding), not only under one AU.
A rigid follower's motion is the coupled one at its points, not fitted into pieces (the
similarity is what moves it); one that sits inside a leader's shape (the pupil in its eye
white) is carried by the shape: its coupled motion is the arc-length-weighted mean of that
outline's motion, a translation, rather than the stretch of the leader's lattice across it.
Under the AUs a follower class keeps as its own (``keep_own``), its rigid patterns take the
best-fit *affine* map of their action instead, also exact on a degree-1 lattice: the pupil
stays round wherever it follows the eye white, and still squashes when the eye blinks.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING

import numpy as np
from scipy.spatial import cKDTree

from lianpu._kernels import Lattice

if TYPE_CHECKING:
    from lianpu.au.aubank import AUBank
    from lianpu.au.lattices import InstanceMotion

__all__ = ["couple_rings", "displacement_gradients", "fold_free_mixes", "inside_rings",
           "rigid_stack", "similarity_fit"]
#: Smallest Jacobian determinant accepted at a follower's points (1: area kept).
MIN_DET = 0.05
#: Exponent of the leaders' weights where several reach a point (a soft maximum).
_SHARP = 8
_BETAS = (1.0, 0.85, 0.7, 0.55, 0.4, 0.25, 0.1, 0.0)


def inside_rings(points: np.ndarray, rings: Sequence[np.ndarray]) -> np.ndarray:
    """Which points lie inside closed polylines, by the even-odd rule ``(N,)`` bool.

    Parameters
    ----------
    points : ndarray of shape (N, 2)
        Canvas units.
    rings : sequence of ndarray of shape (P, 2)
        Closed polylines (the closing edge implicit).

    Returns
    -------
    ndarray of shape (N,), bool
        True inside an odd number of rings.

    Examples
    --------
    >>> square = np.array([[0.0, 0.0], [2, 0], [2, 2], [0, 2]])
    >>> inside_rings(np.array([[1.0, 1.0], [3.0, 1.0]]), [square]).tolist()
    [True, False]
    """
    odd = np.zeros(len(points), bool)
    for ring in rings:
        # Only points inside the ring's bounding box can be inside it: most of a follower's
        # points are far from most of a leader's rings, and the count below is N x P.
        lo, hi = ring.min(axis=0), ring.max(axis=0)
        near = np.flatnonzero(np.all((points >= lo) & (points <= hi), axis=1))
        if not len(near):
            continue
        x, y = points[near, 0:1], points[near, 1:2]
        a, b = ring, np.roll(ring, -1, axis=0)
        count = np.zeros(len(near), np.int64)
        for k in range(0, len(a), 512):  # bounded memory: N x 512 at a time
            ax, ay = a[k:k + 512, 0], a[k:k + 512, 1]
            bx, by = b[k:k + 512, 0], b[k:k + 512, 1]
            crosses = (ay > y) != (by > y)
            with np.errstate(divide="ignore", invalid="ignore"):
                xc = ax + (y - ay) * (bx - ax) / (by - ay)
            count += np.count_nonzero(crosses & (x < xc), axis=1)
        odd[near] ^= (count % 2).astype(bool)
    return odd




def _smoothstep(x: np.ndarray) -> np.ndarray:
    x = np.clip(x, 0.0, 1.0)
    return x * x * (3.0 - 2.0 * x)


def _inside_box(points: np.ndarray, box) -> np.ndarray:
    x0, y0, x1, y1 = box
    return ((points[:, 0] >= x0) & (points[:, 0] <= x1) & (points[:, 1] >= y0)
            & (points[:, 1] <= y1))


def _motion(lattice: Lattice | InstanceMotion, points: np.ndarray,
            dP: np.ndarray) -> np.ndarray:
    """Every AU's displacement of ``points`` ``(A, N, 2)``; ``dP`` absolute ``(A, l+1, m+1, 2)``."""
    return lattice.weights_matrix(points) @ dP.reshape(len(dP), -1, 2)


def fold_free_mixes(au_bank: AUBank) -> np.ndarray:
    """The intensity vectors a coupled stack must keep fold-free ``(M, A)``.

    Every preset at full intensity and every pair of presets at half each, in
    :attr:`lianpu.AUBank.names` order (:func:`couple_rings` adds every single AU).

    Parameters
    ----------
    au_bank : AUBank
        The bank whose presets are mixed.

    Returns
    -------
    ndarray of shape (M, A)
        Intensities 0..1, ``M = P + P (P - 1) / 2`` for ``P`` presets.

    Examples
    --------
    >>> from lianpu import AUBank
    >>> bank = AUBank.bundled()
    >>> p = len(bank.presets())
    >>> fold_free_mixes(bank).shape == (p + p * (p - 1) // 2, len(bank.names))
    True
    """
    vectors = [e.vector(au_bank.names) for e in au_bank.presets().values()]
    pairs = [0.5 * (a + b) for k, a in enumerate(vectors) for b in vectors[k + 1:]]
    return np.array(vectors + pairs)


def _combinations(alphas: np.ndarray) -> np.ndarray:
    """Every single AU at full, and the given mixes."""
    return np.concatenate([np.eye(alphas.shape[1]), alphas])


class _Leaders:
    """The motion of a follower's leaders, in one makeup, at any points."""

    def __init__(self, leaders, lattices, dPs, rings, motions, coupled):
        self.items = []
        for keys, reach in leaders:
            outline = [r for key in keys for r in rings[key]]
            moved = np.concatenate([m for key in keys for m in motions[key]], axis=1)
            boxes = [(lattices[key], dPs[key]) for key in keys if key not in coupled]
            self.items.append((cKDTree(np.concatenate(outline)), outline, moved, boxes, reach))

    def _reach(self, points: np.ndarray):
        """Per leader: its weight ``w`` at the points and the index of the nearest outline point."""
        for tree, outline, moved, boxes, reach in self.items:
            d, k = tree.query(points)
            w = np.where(inside_rings(points, outline), 1.0, _smoothstep(1.0 - d / reach))
            yield w, k, moved, boxes

    def carrier(self, points: np.ndarray) -> np.ndarray | None:
        """The motion ``(A, 2)`` of the smallest leader ring around the points, or None.

        The ring encloses the points' centroid; its motion is the arc-length-weighted mean of
        its outline's motion (linear in it).
        """
        c = points.mean(axis=0)[None]
        best, area = None, np.inf
        for _, outline, moved, _, _ in self.items:
            at = 0
            for ring in outline:
                n = len(ring)
                if inside_rings(c, [ring])[0]:
                    x, y = ring[:, 0], ring[:, 1]
                    a = 0.5 * abs(float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1))))
                    if a < area:
                        edge = np.hypot(*(np.roll(ring, -1, axis=0) - ring).T)
                        w = 0.5 * (edge + np.roll(edge, 1))
                        best, area = np.tensordot(moved[:, at:at + n], w, (1, 0)) / w.sum(), a
                at += n
        return best

    def weight(self, points: np.ndarray) -> np.ndarray:
        """``W (N,)``: how strongly the leaders hold each point (0..1), without their motion."""
        best = np.zeros(len(points))
        for w, _, _, _ in self._reach(points):
            best = np.maximum(best, w)
        return best

    def __call__(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(W (N,), lead (A, N, 2))``: the leaders' weight and blended motion."""
        total = np.zeros(len(points))
        best = np.zeros(len(points))
        lead = 0.0
        for w, k, moved, boxes in self._reach(points):
            m = moved[:, k]  # the nearest outline point's motion
            for lattice, dP in boxes:  # inside an uncoupled leader's box: its lattice
                sel = _inside_box(points, lattice.box) & (w > 0)
                if sel.any():
                    m[:, sel] = _motion(lattice, points[sel], dP)
            # nearly the nearest leader's motion where several reach: a soft maximum
            lead = lead + (w ** _SHARP)[None, :, None] * m
            total += w ** _SHARP
            best = np.maximum(best, w)
        return best, lead / np.where(total > 0, total, 1.0)[None, :, None]


def displacement_gradients(lattice: Lattice, points: np.ndarray, dP: np.ndarray) -> np.ndarray:
    """The gradient of every AU's displacement field at ``points`` ``(A, N, 2, 2)``.

    ``G[a, n, c, d]`` is the derivative of displacement component ``c`` along axis ``d`` at
    point ``n`` under AU ``a``, exact: a Bernstein polynomial's derivative is a polynomial of
    one degree less in the differences of its coefficients, so it is evaluated with the
    weights of the same box at degree ``l - 1`` (along x) and ``m - 1`` (along y).

    Parameters
    ----------
    lattice : Lattice
        Degree at least 1 in both directions.
    points : ndarray of shape (N, 2)
        Canvas units, inside the lattice's box.
    dP : ndarray of shape (A, l + 1, m + 1, 2)
        Absolute displacements per AU, canvas units.

    Returns
    -------
    ndarray of shape (A, N, 2, 2)
        Unitless (canvas units per canvas unit): the deformation's Jacobian is ``I + G``.
    """
    (l, m), (x0, y0, x1, y1) = lattice.degree, lattice.box
    a = len(dP)
    along_x = Lattice(lattice.box, (l - 1, m)).weights_matrix(points)
    along_y = Lattice(lattice.box, (l, m - 1)).weights_matrix(points)
    dx = (dP[:, 1:] - dP[:, :-1]).reshape(a, -1, 2) * (l / (x1 - x0))
    dy = (dP[:, :, 1:] - dP[:, :, :-1]).reshape(a, -1, 2) * (m / (y1 - y0))
    return np.stack([along_x @ dx, along_y @ dy], axis=-1)


def _least_det(alphas: np.ndarray, gradients: np.ndarray) -> float:
    """The smallest Jacobian determinant over mixes ``(C, A)`` and points."""
    # Only the AUs that move these points matter, and only the mixes that use them.
    active = np.flatnonzero(np.any(gradients != 0.0, axis=(1, 2, 3)))
    alphas = alphas[:, active]
    alphas = alphas[np.any(alphas != 0.0, axis=1)]
    if not len(alphas):
        return 1.0
    j = (alphas @ gradients[active].reshape(len(active), -1)).reshape(len(alphas), -1, 2, 2)
    det = (1.0 + j[..., 0, 0]) * (1.0 + j[..., 1, 1]) - j[..., 0, 1] * j[..., 1, 0]
    return float(det.min())


def _runs(mask: np.ndarray, points: np.ndarray, size: int, length: float):
    """``(start, stop)`` pieces of the True runs of ``mask``, each short and small."""
    out = []
    k, n = 0, len(mask)
    while k < n:
        if not mask[k]:
            k += 1
            continue
        start = k
        arc = 0.0
        while k + 1 < n and mask[k + 1] and k + 1 - start < size and arc < length:
            arc += float(np.hypot(*(points[k + 1] - points[k])))
            k += 1
        out.append((start, k + 1))
        k += 1
    return out


#: Most points, and longest arc (canvas units), of one locally fitted piece of a follower.
PIECE_POINTS, PIECE_LENGTH = 48, 60.0
#: Degree of the local lattice of a piece.
PIECE_DEGREE = (3, 3)


def _fit_piece(pts, target_at, checks):
    """A small lattice around ``pts`` whose motion is the coupled one, or None."""
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    pad = np.maximum(4.0, 0.25 * (hi - lo).max())
    lo, hi = lo - pad, hi + pad
    lattice = Lattice((lo[0], lo[1], hi[0], hi[1]), PIECE_DEGREE)
    g = np.stack(np.meshgrid(np.linspace(lo[0], hi[0], 6), np.linspace(lo[1], hi[1], 6)),
                 -1).reshape(-1, 2)
    X = np.concatenate([pts, g])
    W, u, own = target_at(X)
    weight = np.concatenate([np.ones(len(pts)), np.full(len(g), 0.3)])[:, None]
    R = lattice.weights_matrix(X) * weight
    K = R.shape[1]
    M = R.T @ R
    M[np.diag_indices(K)] += 1e-6 * np.trace(M) / K
    A = len(u)

    def solve(t):  # (A, N, 2) -> (A, l+1, m+1, 2) absolute
        rhs = R.T @ (t * weight[None]).transpose(1, 0, 2).reshape(len(R), -1)
        return np.linalg.solve(M, rhs).reshape(K, A, 2).transpose(1, 0, 2).reshape(
            (A, *lattice.shape, 2))

    fit, base = solve(u), solve(own)
    # The Jacobian is linear in the displacements: every check of every beta is one product.
    g_base = displacement_gradients(lattice, pts, base)
    g_step = displacement_gradients(lattice, pts, fit) - g_base
    for beta in _BETAS:
        trial = base + beta * (fit - base)
        if _least_det(checks, g_base + beta * g_step) > MIN_DET:
            n = len(pts)
            miss = (lattice.weights_matrix(pts) @ trial.reshape(A, K, 2) - u[:, :n])
            near = W[:n] >= 0.99
            worst = float(np.linalg.norm(miss[:, near], axis=2).max()) if near.any() else 0.0
            return lattice, trial, beta, worst
    return None


def couple_rings(rings: Mapping[tuple[str, str], list[np.ndarray]],
                 lattices: Mapping[tuple[str, str], Lattice | InstanceMotion],
                 dPs: Mapping[tuple[str, str], np.ndarray],
                 coupling: Mapping[str, Mapping[str, float]],
                 mixes: np.ndarray,
                 kept: Mapping[str, np.ndarray] | None = None,
                 rigid: Mapping[tuple[str, str], set[int]] | None = None
                 ) -> tuple[dict, dict, dict]:
    """Where a makeup's followers move with their leaders: local lattices along their rings.

    Parameters
    ----------
    rings : mapping of (class, instance) to list of ndarray (P, 2)
        The makeup's neutral polylines on each class instance, in painting order.
    lattices : mapping of (class, instance) to Lattice or InstanceMotion
        Each instance's lattice (anything with ``box`` and ``weights_matrix``, such as its
        :class:`~lianpu.au.lattices.InstanceMotion` with a detail lattice).
    dPs : mapping of (class, instance) to ndarray of shape (A, K, 2) or (A, l+1, m+1, 2)
        Each instance's own displacements per AU, canvas units, in the order of the
        columns of ``weights_matrix``.
    coupling : mapping of str to mapping of str to float
        :attr:`lianpu.AUBank.coupling` (followers leaders first).
    mixes : ndarray of shape (M, A)
        Intensity vectors that must stay fold-free (the presets and their half pairs);
        every single AU at full intensity is checked too.
    kept : mapping of str to ndarray of shape (A,), bool, optional
        Per follower class, the AUs under which it keeps its own action wherever the
        leaders reach (:attr:`lianpu.AUBank.kept_actions`).
    rigid : mapping of (class, instance) to set of int, optional
        Per follower instance, the rings of rigid patterns: their motion is the coupled
        one at their points, unfitted (the rig takes its best-fit similarity).

    Returns
    -------
    pieces : dict of (class, instance) to list of list of (int, int, Lattice, ndarray)
        Per follower instance, per ring: ``(start, stop, lattice, D)``, the points
        ``start:stop`` of the ring bound to a small lattice with relative displacements
        ``D``; every other point keeps the instance's lattice and action.
    motions : dict of (class, instance) to list of ndarray (A, P, 2)
        Every ring's motion per AU at full intensity, canvas units, coupled.
    report : dict of (class, instance) to dict
        Per follower instance: ``points`` (how many a leader reaches), ``pieces``, the least
        ``beta`` kept and the largest ``miss`` (canvas units) between the fitted motion and
        the leaders' where the weight is 1, over single AUs at full intensity.
    """
    checks = _combinations(np.asarray(mixes, dtype=np.float64))
    rigid = rigid or {}
    motions = {key: [_motion(lattices[key], r, dPs[key]) for r in rs]
               for key, rs in rings.items()}
    pieces: dict[tuple[str, str], list] = {}
    report: dict[tuple[str, str], dict] = {}
    for follower, reach in coupling.items():
        for key in [k for k in rings if k[0] == follower]:
            leaders = [([k for k in rings if k[0] == cls], r) for cls, r in reach.items()]
            leaders = [(keys, r) for keys, r in leaders if keys]
            if not leaders:
                continue
            lead_at = _Leaders(leaders, lattices, dPs, rings, motions, pieces)

            follows = ~np.asarray((kept or {}).get(follower, False), bool)  # per AU

            def target_at(X, key=key, lead_at=lead_at, follows=follows):
                W, lead = lead_at(X)
                own = _motion(lattices[key], X, dPs[key])
                Wa = W[None, :, None] * np.broadcast_to(follows, (len(own),))[:, None, None]
                return W, own + Wa * (lead - own), own

            per_ring, betas, misses, count = [], [], [0.0], 0
            for k, ring in enumerate(rings[key]):
                W = lead_at.weight(ring)
                out: list[tuple[int, int, Lattice, np.ndarray]] = []
                if k in rigid.get(key, ()) and W.any():
                    # A rigid pattern takes the similarity of the coupled motion itself
                    # (rigid_stack): no piece to fit, nothing that could fold. Inside a
                    # leader's shape (the pupil in its eye white) it is carried by the shape
                    # (the mean motion of its outline), not stretched by its motion there.
                    carried = lead_at.carrier(ring)
                    if carried is None:
                        motions[key][k] = target_at(ring)[1]
                    else:
                        own = _motion(lattices[key], ring, dPs[key])
                        motions[key][k] = np.where(np.reshape(follows, (-1, 1, 1)),
                                                   carried[:, None], own)
                    betas.append(1.0)
                    count += int(np.count_nonzero(W))
                    per_ring.append(out)
                    continue
                for a, b in _runs(W > 0, ring, PIECE_POINTS, PIECE_LENGTH):
                    fit = _fit_piece(ring[a:b], target_at, checks)
                    if fit is None:
                        continue
                    lattice, dP, beta, miss = fit
                    box = lattice.box
                    out.append((a, b, lattice, dP / np.array([box[2] - box[0],
                                                              box[3] - box[1]])))
                    motions[key][k][:, a:b] = _motion(lattice, ring[a:b], dP)
                    betas.append(beta)
                    misses.append(miss)
                    count += b - a
                per_ring.append(out)
            if count:
                pieces[key] = per_ring
                report[key] = {"points": count, "pieces": sum(map(len, per_ring)),
                               "beta": min(betas), "miss": max(misses)}
    return pieces, motions, report


def _similarity(points: np.ndarray, motion: np.ndarray):
    """``(c, a, b, t)`` of the best-fit similarity ``A (x - c) + t`` of each motion."""
    c = points.mean(axis=0)
    x = points - c
    jx = np.stack([-x[:, 1], x[:, 0]], axis=1)
    t = motion.mean(axis=1)
    v = motion - t[:, None]
    n2 = np.einsum("nc,nc->", x, x)
    return (c, np.einsum("nc,anc->a", x, v) / n2, np.einsum("nc,anc->a", jx, v) / n2, t)


def similarity_fit(points: np.ndarray, motion: np.ndarray) -> np.ndarray:
    """The best-fit similarity of motions, as its displacement at ``points`` ``(A, N, 2)``.

    Parameters
    ----------
    points : ndarray of shape (N, 2)
        Neutral points, canvas units.
    motion : ndarray of shape (A, N, 2)
        Displacements of the points, canvas units.

    Returns
    -------
    ndarray of shape (A, N, 2)
        ``A (x - c) + t`` with ``A = [[a, -b], [b, a]]``, ``c`` the centroid, fitted by least
        squares to each motion (a linear map of the motion).

    Examples
    --------
    >>> p = np.array([[0.0, 0.0], [2.0, 0.0], [0.0, 1.0]])
    >>> np.allclose(similarity_fit(p, (p * 0.5)[None]), p * 0.5)
    True
    """
    c, a, b, t = _similarity(points, motion)
    x = points - c
    jx = np.stack([-x[:, 1], x[:, 0]], axis=1)
    return a[:, None, None] * x + b[:, None, None] * jx + t[:, None]


def rigid_stack(points: np.ndarray, motion: np.ndarray, pad: float = 1.0,
                affine: np.ndarray | None = None) -> tuple[Lattice, np.ndarray]:
    """A degree-1 lattice around ``points`` that moves them by the best-fit similarity.

    Parameters
    ----------
    points : ndarray of shape (N, 2)
        The rigid pattern's neutral points, canvas units.
    motion : ndarray of shape (A, N, 2)
        Each AU's displacement of the points at full intensity (its class's, coupled),
        canvas units.
    pad : float, default 1.0
        Padding of the new lattice's box, canvas units.
    affine : ndarray of shape (A,), bool, optional
        AUs fitted by the best-fit *affine* map instead (the AUs a follower keeps as its own,
        ``keep_own``: the blink squashes the pupil as it squashes the eye).

    Returns
    -------
    lattice : Lattice
        Box around the points, degree ``(1, 1)``.
    D : ndarray of shape (A, 2, 2, 2)
        Relative displacements: each AU's similarity at the corners (bilinear interpolation
        of an affine map is the map itself).
    """
    lo, hi = points.min(axis=0) - pad, points.max(axis=0) + pad
    rigid = Lattice((lo[0], lo[1], hi[0], hi[1]), (1, 1))
    corners = np.array([[lo[0], lo[1]], [lo[0], hi[1]], [hi[0], lo[1]], [hi[0], hi[1]]])
    c, a, b, t = _similarity(points, motion)
    xc = corners - c
    jc = np.stack([-xc[:, 1], xc[:, 0]], axis=1)
    at = a[:, None, None] * xc + b[:, None, None] * jc + t[:, None]  # (A, 4, 2)
    if affine is not None and np.any(affine):
        x = points - c
        v = motion[affine] - t[affine][:, None]
        M = np.linalg.solve(x.T @ x, np.einsum("nc,and->acd", x, v))  # (a, 2, 2): v = x M
        at[affine] = xc @ M + t[affine][:, None]
    return rigid, at.reshape(len(motion), 2, 2, 2) / (hi - lo)
