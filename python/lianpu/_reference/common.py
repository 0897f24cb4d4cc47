"""What the NumPy twins share: point checks, Bernstein bases and the inverse statuses."""

import math

import numpy as np

from lianpu._kernels import InverseStatus

__all__ = ["FOLD", "INSIDE", "NONE", "OUTSIDE", "OVERLAP"]

#: :meth:`~lianpu._reference.Lattice.invert` statuses: the compiled core's
#: :class:`lianpu.InverseStatus` codes, so that the twin and the core are compared on one
#: set of numbers.
#: Pre-image in the box with positive Jacobian determinant.
INSIDE = int(InverseStatus.INSIDE)
#: Target outside the box and no pre-image inside: the source is the target itself.
OUTSIDE = int(InverseStatus.OUTSIDE)
#: Target outside the box but also a pre-image inside: the source is the inside pre-image.
OVERLAP = int(InverseStatus.OVERLAP)
#: Pre-image in the box with Jacobian determinant <= 0 (the lattice folds there).
FOLD = int(InverseStatus.FOLD)
#: Target inside the box without any pre-image: the source is NaN.
NONE = int(InverseStatus.NONE)


def _as_points(points, name):
    """Return ``points`` as an ``(N, 2)`` float64 array or raise ``ValueError``."""
    array = np.asarray(points, dtype=np.float64)
    if array.ndim != 2 or array.shape[1] != 2:
        raise ValueError(f"{name} must have shape (N, 2), got {array.shape}")
    if len(array) == 0:
        raise ValueError(f"{name} must hold at least one point, got none")
    return array


def _bernstein(n, s):
    """Bernstein basis ``B_i^n(s) = C(n, i) s^i (1-s)^(n-i)``, shape ``(len(s), n+1)``.

    Valid for any real ``s`` (the polynomial extends beyond ``[0, 1]``).
    """
    s = np.asarray(s, dtype=np.float64)[:, None]
    i = np.arange(n + 1)
    binomial = np.array([math.comb(n, k) for k in range(n + 1)], dtype=np.float64)
    return binomial * s**i * (1.0 - s) ** (n - i)


def _bernstein_derivative(n, s):
    """``d/ds B_i^n(s) = n (B_{i-1}^{n-1}(s) - B_i^{n-1}(s))``, shape ``(len(s), n+1)``."""
    lower = _bernstein(n - 1, s)
    zero = np.zeros((lower.shape[0], 1))
    return n * (np.hstack([zero, lower]) - np.hstack([lower, zero]))
