"""The compiled kernels, the one place the package imports :mod:`lianpu._core` from.

Every stage takes its kernels from here, so that what the package needs of the core is read
in one file, and the NumPy twins of :mod:`lianpu._reference` stand beside the same names.
"""

from lianpu._core import (
    BoundPoints,
    InverseStatus,
    Lattice,
    Rig,
    SegmentGrid,
    accumulate,
    fit_cubics,
    flatten_cubics,
    rasterize,
)

__all__ = ["BoundPoints", "InverseStatus", "Lattice", "Rig", "SegmentGrid", "accumulate",
           "fit_cubics", "flatten_cubics", "rasterize"]
