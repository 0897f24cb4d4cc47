"""Readable NumPy twin of the compiled kernels in ``lianpu._core``.

This package is the *executable specification* of the kernels' contract
(``docs/reference/kernels.md``). Every public name here has the same signature, shapes,
dtypes and semantics as its C++ counterpart, and one test suite
(``tests/kernels/test_kernels.py``, plus the property tests in
``tests/kernels/test_properties.py``) runs against both, checking the C++ against this code.

One module per kernel family (:mod:`~lianpu._reference.flatten`,
:mod:`~lianpu._reference.cubic_fit`, :mod:`~lianpu._reference.lattice`,
:mod:`~lianpu._reference.accumulate`, :mod:`~lianpu._reference.rig`,
:mod:`~lianpu._reference.nearest`). It is written to be read: each kernel is the formula of
the spec, vectorised over points but with no attempt at the compiled core's speed. Where
the core may approximate, this package is exact (:meth:`Lattice.inverse_map` solves every
pixel by Newton and ignores ``tol``). Input validation is basic; the compiled core does the
thorough checking.

Coordinates are face-canvas user units (SVG, y down). Points are ``(N, 2)`` float64 rows
``(x, y)``; batches add a leading axis.
"""

from lianpu._reference.accumulate import accumulate
from lianpu._reference.common import FOLD, INSIDE, NONE, OUTSIDE, OVERLAP
from lianpu._reference.cubic_fit import fit_cubics
from lianpu._reference.flatten import flatten_cubics
from lianpu._reference.lattice import BoundPoints, Lattice
from lianpu._reference.nearest import SegmentGrid
from lianpu._reference.rig import Rig

__all__ = [
    "FOLD",
    "INSIDE",
    "NONE",
    "OUTSIDE",
    "OVERLAP",
    "BoundPoints",
    "Lattice",
    "Rig",
    "SegmentGrid",
    "accumulate",
    "fit_cubics",
    "flatten_cubics",
]
