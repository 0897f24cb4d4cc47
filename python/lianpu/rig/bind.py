"""Which lattice a pattern binds to: the one rule the rig, the baselines and the editor use."""

from __future__ import annotations

from collections.abc import Mapping

from lianpu.bank.pattern import Pattern

__all__ = ["FACE_CLASS", "bound_instance"]

#: The class whose lattice moves the face itself (skin, hair, contour): the colour field's.
FACE_CLASS = "field"


def bound_instance(pattern: Pattern | None, lattices: Mapping) -> tuple[str, str] | None:
    """The class instance ``(class, side)`` a painted pattern is bound to, or None.

    Parameters
    ----------
    pattern : Pattern or None
        A painted pattern (a mirror image has ``side == "left"``); None for the face's own
        groups, which follow the :data:`FACE_CLASS` lattice.
    lattices : mapping of str to LatticeSpec
        The AU bank's lattices by class (:attr:`lianpu.AUBank.lattices`).

    Returns
    -------
    tuple of (str, str) or None
        ``(class, "left" | "right" | "centre")``; None when no lattice moves it: its class
        has none, or it is a midline pattern in a bilateral class.

    Examples
    --------
    >>> bank = AUBank()
    >>> bound_instance(None, bank.lattices)
    ('field', 'centre')
    """
    if pattern is None:
        return (FACE_CLASS, "centre") if FACE_CLASS in lattices else None
    spec = lattices.get(pattern.class_)
    if spec is None:
        return None
    if spec.side == "centre":
        return (pattern.class_, "centre")
    if pattern.side == "centre":
        return None  # a midline pattern in a bilateral class is not moved
    return (pattern.class_, "left" if pattern.side == "left" else "right")
