"""Twin of ``Rig``: points bound per class instance, evaluated under intensity vectors."""

import numpy as np

from lianpu._reference.accumulate import accumulate
from lianpu._reference.lattice import BoundPoints

__all__ = ["Rig"]


class Rig:
    """Bound point sets with their AU displacement stacks, deformed in one call.

    The same contract as the compiled ``Rig``: :meth:`add` appends a bound set (its offset
    in the output is returned), the first :meth:`evaluate` freezes the rig, and evaluation
    is ``points + R_k @ accumulate(D_k, alpha, (W_k, H_k))`` per set, concatenated.

    Parameters
    ----------
    aus : int
        Length ``A`` of the intensity vectors.
    """

    def __init__(self, aus):
        if isinstance(aus, bool) or not isinstance(aus, int) or aus < 0:
            raise ValueError(f"aus must be a non-negative integer, got {aus!r}")
        self._aus = aus
        self._sets = []
        self._frozen = False

    @property
    def aus(self):
        """int: the length of the intensity vectors."""
        return self._aus

    @property
    def size(self):
        """int: every bound point, all sets."""
        return sum(len(b.points) for b, _ in self._sets)

    @property
    def classes(self):
        """int: the bound sets (class instances)."""
        return len(self._sets)

    @property
    def frozen(self):
        """bool: evaluated once, so no more sets can be added."""
        return self._frozen

    @property
    def offsets(self):
        """Where each set starts in the output (list of int)."""
        out, start = [], 0
        for b, _ in self._sets:
            out.append(start)
            start += len(b.points)
        return out

    def add(self, bound, D):
        """Append a bound set and its stack ``D (A, l+1, m+1, 2)``; its offset.

        Parameters
        ----------
        bound : BoundPoints
            Points bound to their lattice (the twin's :class:`BoundPoints`).
        D : array_like, shape (A, l+1, m+1, 2)
            Relative displacements of every AU on that lattice.

        Returns
        -------
        int
            The index of the set's first point in :meth:`evaluate`'s output.
        """
        if self._frozen:
            raise ValueError("the rig is frozen: it was evaluated, so no set can be added")
        if not isinstance(bound, BoundPoints):
            raise TypeError("bound must be a _reference.BoundPoints")
        D = np.asarray(D, dtype=np.float64)
        lat = bound.lattice
        want = (self._aus, lat.degree[0] + 1, lat.degree[1] + 1, 2)
        if D.shape != want:
            raise ValueError(f"D must have shape {want}, got {D.shape}")
        offset = self.size
        self._sets.append((bound, D))
        return offset

    def evaluate(self, alpha, gain=1.0):
        """Every bound point under ``alpha (A,)`` or ``(F, A)``: ``(N, 2)`` or ``(F, N, 2)``."""
        alpha = np.asarray(alpha, dtype=np.float64)
        if alpha.ndim not in (1, 2) or alpha.shape[-1] != self._aus:
            raise ValueError(f"alpha must have shape ({self._aus},) or (F, {self._aus}), "
                             f"got {alpha.shape}")
        self._frozen = True
        parts = []
        for bound, D in self._sets:
            x0, y0, x1, y1 = bound.lattice.box
            parts.append(bound.apply(accumulate(D, alpha, (x1 - x0, y1 - y0), gain)))
        if not parts:
            return np.zeros((*alpha.shape[:-1], 0, 2))
        return np.concatenate(parts, axis=-2)
