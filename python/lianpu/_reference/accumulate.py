"""Twin of ``accumulate``: an expression's control-point displacements (eq. 3)."""

import numpy as np

__all__ = ["accumulate"]


def accumulate(D, alpha, box_size, gain=1.0):
    """Control-point displacements of an expression from action-unit intensities.

    ``dP = gain * sum_a alpha_a * D_a * (W, H)``.

    Parameters
    ----------
    D : array_like, shape (A, l+1, m+1, 2)
        Per action unit, displacements relative to the box size (dimensionless).
    alpha : array_like, shape (A,) or (F, A)
        Intensities, 0..1, for one or ``F`` frames.
    box_size : (float, float)
        ``(W, H)`` of the lattice box, user units.
    gain : float, optional
        Global intensity (the paper's 0-100 % slider as 0..1).

    Returns
    -------
    ndarray, shape (l+1, m+1, 2) or (F, l+1, m+1, 2), float64
        Absolute displacements, user units.
    """
    D = np.asarray(D, dtype=np.float64)
    alpha = np.asarray(alpha, dtype=np.float64)
    size = np.asarray(box_size, dtype=np.float64)
    if D.ndim != 4 or D.shape[-1] != 2:
        raise ValueError(f"D must have shape (A, l+1, m+1, 2), got {D.shape}")
    if alpha.ndim not in (1, 2) or alpha.shape[-1] != D.shape[0]:
        raise ValueError(f"alpha must have shape ({D.shape[0]},) or (F, {D.shape[0]}), "
                         f"got {alpha.shape}")
    if size.shape != (2,):
        raise ValueError(f"box_size must be (W, H), got shape {size.shape}")
    return float(gain) * np.tensordot(alpha, D, axes=([-1], [0])) * size
