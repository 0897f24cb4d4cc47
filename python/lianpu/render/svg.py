"""SVG documents of makeups and drawings: the front-end of :mod:`lianpu.bank.svgwrite`."""

from __future__ import annotations

from lianpu.bank.drawing import Drawing
from lianpu.bank.makeup import Makeup, as_drawing
from lianpu.bank.svgwrite import drawing_svg, pattern_svg
from lianpu.render.curves import with_curves
from lianpu.rig.express import DEFAULT_TOL

__all__ = ["makeup_svg", "pattern_svg"]


def makeup_svg(art: Makeup | Drawing, *, width: float | None = None, face: bool = True,
               precision: int | None = None, curves: str = "cubic",
               tol: float = DEFAULT_TOL) -> str:
    """A layered SVG document of a makeup or a drawing (a deformed makeup).

    Parameters
    ----------
    art : Makeup or Drawing
        What to draw: a makeup's cubic bank art, or a drawing (cubic, or the polylines of
        a deformed makeup).
    width : float, optional
        ``width`` attribute in px (height follows the aspect ratio); none by default, so
        the document scales to its container.
    face : bool, default True
        Paint the face (group ``face`` in the skin colour first, ``hair`` and ``contour``
        last).
    precision : int, optional
        Decimal places of coordinates; exact round-trip floats by default.
    curves : {"cubic", "polyline"}, default "cubic"
        Write ``C`` commands (a polyline drawing re-fitted as cubics within ``tol`` of its
        polylines) or ``L`` commands (cubic art flattened within ``tol``).
        :func:`lianpu.render.curves.express_curves` makes a deformed makeup whose cubics
        are within a tolerance of the exactly deformed curves.
    tol : float, default 0.1
        Canvas units, for the re-fit or the flattening; unused when ``art`` already is
        what ``curves`` asks for.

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
    drawing = with_curves(as_drawing(art, face=face), curves, tol)
    return drawing_svg(drawing, width=width, precision=precision)
