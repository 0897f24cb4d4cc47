"""Reading the drawing to import: :func:`lianpu.read_svg`, where the reader is installed."""

from __future__ import annotations

from pathlib import Path

from lianpu.bank.drawing import Drawing
from lianpu.errors import InputError

__all__ = ["read_drawing"]


def read_drawing(path: Path) -> Drawing:
    """The drawing of an SVG file, by :func:`lianpu.read_svg`.

    Parameters
    ----------
    path : Path
        The file.

    Returns
    -------
    Drawing
        Cubic sub-paths in the file's viewBox units.
    """
    import lianpu

    read_svg = getattr(lianpu, "read_svg", None)
    if read_svg is None:
        raise InputError(f"{path}: reading SVG files needs lianpu.read_svg, which this "
                         "build does not have; pass a lianpu.Drawing instead")
    drawing = read_svg(path)
    if not isinstance(drawing, Drawing):
        raise InputError(f"{path}: read_svg gave a {type(drawing).__name__}, expected a "
                         "Drawing")
    return drawing
