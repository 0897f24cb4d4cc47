"""Deformed outlines as cubic Béziers, within one tolerance of the exactly deformed curves.

FFD does not map a cubic to a cubic, so the rig draws polylines: every vertex lies on the
exactly deformed curve ``F(B(t))`` and every edge within the rig's tolerance of it, for
every expression (:mod:`lianpu.rig.express`). Static SVG is written as cubics instead
(:func:`lianpu._kernels.fit_cubics` re-fits each ring), a few times smaller and smooth at
any print size. The cubics' distance from the exact curve is at most the rig's tolerance
plus the fit's (the triangle inequality of the Hausdorff distance), so a tolerance ``tol``
is split: :data:`RIG_SHARE` of it to the rig (its polylines within ``tol / 4`` of the exact
curve), the rest to the fit (the cubics within ``3 tol / 4`` of the polylines).

The animated SVG keeps polylines (:mod:`lianpu.animate.export.svg`): SMIL interpolates a
path's ``d`` only between frames of the same commands, and the rig's polylines have the
same vertices in every frame, where cubics re-fitted frame by frame would not.
"""

from __future__ import annotations

from lianpu.au.aubank import AUBank
from lianpu.au.expression import Expression
from lianpu.bank.drawing import Drawing
from lianpu.errors import InputError
from lianpu.rig.express import DEFAULT_TOL, express

__all__ = ["CURVES", "RIG_SHARE", "check_curves", "express_curves", "with_curves"]

#: What static SVG output can write a deformed outline as.
CURVES = ("cubic", "polyline")
#: The share of a cubic output's tolerance given to the rig's polylines; the fit has the
#: rest. A quarter: halving the rig's tolerance costs about 1.4 times the points (a
#: polyline's count grows as tol^-1/2), while the fit's segments grow only as tol^-1/4.
RIG_SHARE = 0.25


def check_curves(curves: str) -> str:
    """``curves`` if it is one of :data:`CURVES`, else an :class:`InputError` naming it."""
    if curves not in CURVES:
        raise InputError(f"curves: expected one of {', '.join(map(repr, CURVES))}, got "
                         f"{curves!r}")
    return curves


def with_curves(drawing: Drawing, curves: str = "cubic", tol: float = DEFAULT_TOL) -> Drawing:
    """A drawing as cubics or as polylines, re-fitted or flattened within ``tol`` if needed.

    Parameters
    ----------
    drawing : Drawing
        Cubic bank art or a polyline drawing (a deformed makeup).
    curves : {"cubic", "polyline"}, default "cubic"
        What to give back.
    tol : float, default 0.1
        Canvas units: the largest distance of the fitted cubics from the drawing's
        polylines (:meth:`~lianpu.bank.drawing.Drawing.cubics`), or of the polylines from
        its cubics (:meth:`~lianpu.bank.drawing.Drawing.polylines`). A drawing that already
        is what ``curves`` asks for comes back as it is.

    Returns
    -------
    Drawing
    """
    check_curves(curves)
    if curves == "cubic":
        return drawing.cubics(tol)
    return drawing.polylines(tol)


def express_curves(makeup, expression: Expression | str, *, curves: str = "cubic",
                   tol: float = DEFAULT_TOL, au_bank: AUBank | None = None,
                   intensity: float | None = None) -> Drawing:
    """A makeup under an expression, within ``tol`` of the exactly deformed curves.

    Parameters
    ----------
    makeup : Makeup
        The neutral makeup.
    expression : Expression or str
        As :func:`lianpu.express`.
    curves : {"cubic", "polyline"}, default "cubic"
        Cubics: the rig's polylines at ``RIG_SHARE * tol`` re-fitted within the rest of
        ``tol``. Polylines: the rig's at ``tol``, as :func:`lianpu.express` gives them.
    tol : float, default 0.1
        Largest distance of the outlines from the exactly deformed curves ``F(B(t))``,
        canvas units.
    au_bank : AUBank, optional
        The bundled bank by default.
    intensity : float, optional
        Global intensity 0..1 replacing the expression's.

    Returns
    -------
    Drawing
        Cubic or polyline, canvas units.

    Examples
    --------
    >>> angry = express_curves(PatternBank().makeup("guan_yu"), "angry")
    >>> angry.cubic
    True
    """
    check_curves(curves)
    if isinstance(tol, bool) or not (isinstance(tol, (int, float)) and 0 < tol < float("inf")):
        raise InputError(f"tol: expected a positive number (canvas units), got {tol!r}")
    if curves == "polyline":
        return express(makeup, expression, au_bank=au_bank, intensity=intensity, tol=tol)
    polylines = express(makeup, expression, au_bank=au_bank, intensity=intensity,
                        tol=RIG_SHARE * tol)
    return polylines.cubics((1.0 - RIG_SHARE) * tol)
