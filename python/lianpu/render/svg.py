"""SVG documents of makeups and drawings: the front-end of :mod:`lianpu.bank.svgwrite`."""

from __future__ import annotations

from lianpu.bank.drawing import Drawing
from lianpu.bank.makeup import Makeup, as_drawing
from lianpu.bank.svgwrite import drawing_svg, pattern_svg

__all__ = ["makeup_svg", "pattern_svg"]


def makeup_svg(art: Makeup | Drawing, *, width: float | None = None, face: bool = True,
               precision: int | None = None) -> str:
    """A layered SVG document of a makeup or a drawing (a deformed makeup).

    Parameters
    ----------
    art : Makeup or Drawing
        What to draw: a makeup's cubic bank art is written with ``C`` commands, a deformed
        drawing's polylines with ``L``.
    width : float, optional
        ``width`` attribute in px (height follows the aspect ratio); none by default, so
        the document scales to its container.
    face : bool, default True
        Paint the face (group ``face`` in the skin colour first, ``hair`` and ``contour``
        last).
    precision : int, optional
        Decimal places of coordinates; exact round-trip floats by default.

    Returns
    -------
    str
        The document: ``<title>``, optional ``<desc>`` with the credits, then one ``<g>``
        per group, each with its ``id``, ``data-*`` attributes, ``<title>`` and fill.

    Examples
    --------
    >>> guan_yu = PatternBank().makeup("guan_yu")
    >>> doc = makeup_svg(guan_yu, width=256)
    >>> doc.count("<g ") == len(guan_yu.layers) + 3, 'data-makeup="guan_yu"' in doc
    (True, True)
    """
    return drawing_svg(as_drawing(art, face=face), width=width, precision=precision)
