"""The checks every stage makes of user values, written once.

``bool`` is an ``int`` in Python, but ``True`` is never a size, a count or an intensity, so
every numeric check refuses it; NumPy scalars count as the numbers they hold.
"""

from __future__ import annotations

from typing import TypeGuard

import numpy as np

__all__ = ["is_int", "is_number"]


def is_int(value) -> TypeGuard[int]:
    """``value`` is an integer (Python or NumPy), not a bool.

    Examples
    --------
    >>> is_int(3), is_int(np.int64(3)), is_int(True), is_int(3.0)
    (True, True, False, False)
    """
    return isinstance(value, (int, np.integer)) and not isinstance(value, (bool, np.bool_))


def is_number(value) -> TypeGuard[float]:
    """``value`` is a real number (Python or NumPy integer or float), not a bool.

    Examples
    --------
    >>> is_number(0.5), is_number(np.float32(2)), is_number(False), is_number("1")
    (True, True, False, False)
    """
    return (isinstance(value, (int, float, np.integer, np.floating))
            and not isinstance(value, (bool, np.bool_)))
