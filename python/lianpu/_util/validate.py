"""The checks every stage makes of user values, written once.

``bool`` is an ``int`` in Python, but ``True`` is never a size, a count or an intensity, so
every numeric check refuses it; NumPy scalars count as the numbers they hold.
"""

from __future__ import annotations

import math
from typing import TypeGuard

import numpy as np

from lianpu.errors import InputError

__all__ = ["check_unit", "is_int", "is_number"]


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


def check_unit(value, what: str) -> float:
    """``value`` as a float in [0, 1] (an intensity), or an error naming ``what``.

    Values outside are refused, not clamped: a 1.2 is a mistake to report, not to hide.

    Examples
    --------
    >>> check_unit(0.25, "AU12R")
    0.25
    """
    if not is_number(value):
        raise InputError(f"{what}: expected a number in [0, 1], got {value!r}")
    v = float(value)
    if not math.isfinite(v) or not 0.0 <= v <= 1.0:
        raise InputError(f"{what}: expected a number in [0, 1] (intensities are refused, not "
                         f"clamped, outside it), got {value!r}")
    return v
