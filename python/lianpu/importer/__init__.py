"""Importing makeups drawn in a vector editor (Inkscape, Illustrator, Figma) into the bank.

A stage after ``bank`` and ``au``: :func:`import_drawing` places a drawing on the face
canvas (:mod:`~lianpu.importer.place`), gives each shape a class
(:mod:`~lianpu.importer.classify`), pairs mirrored shapes (:mod:`~lianpu.importer.pair`),
names its colours (:mod:`~lianpu.importer.colours`), grows the class lattices its patterns
need (:mod:`~lianpu.importer.lattices`), and writes a bank folder
(:mod:`~lianpu.importer.write`); :mod:`~lianpu.importer.build` holds the steps without
files, :mod:`~lianpu.importer.mapping` the ``map.toml`` they read.
"""

from lianpu.importer.build import ImportResult, build_import
from lianpu.importer.write import import_drawing, write_import

__all__ = ["ImportResult", "build_import", "import_drawing", "write_import"]
