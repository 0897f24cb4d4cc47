"""Standalone, standards-valid SVG documents of patterns and makeups.

A makeup becomes one ``<svg>`` with the face canvas viewBox and one ``<g>`` per layer in
painting order, each with a unique ``id``, its pattern key, painting layer and colour role
as ``data-*`` attributes, a ``<title>`` ``"中文名 English name"`` and its fill colour; the
paths keep their cubic Béziers exactly (shortest round-trip floats) and their fill rules.
The face outline from ``canvas.toml`` goes underneath in the skin colour, the hair and the
head's dark contour on top (:mod:`lianpu.face`).
"""

from __future__ import annotations

from xml.sax.saxutils import escape, quoteattr

from lianpu.face import DEFAULT_SKIN, over, under
from lianpu.makeup import Makeup
from lianpu.pattern import Pattern, Shape
from lianpu.schema import CANVAS
from lianpu.svgpath import path_data

__all__ = ["DEFAULT_SKIN", "makeup_groups", "makeup_root", "makeup_svg", "pattern_svg"]

_NS = "http://www.w3.org/2000/svg"


def _num(v: float) -> str:
    return f"{v:.6g}"


def _paths(shapes: tuple[Shape, ...], precision: int | None) -> list[str]:
    return [
        f'<path d="{path_data(s.subpaths, precision=precision)}" fill-rule="{s.fill_rule}"/>'
        for s in shapes
    ]


def _root(view_box, width: float | None, extra: str = "") -> str:
    x0, y0, w, h = view_box
    size = ""
    if width is not None:
        size = f' width="{_num(width)}" height="{_num(width * h / w)}"'
    return (f'<svg xmlns="{_NS}" version="1.1" viewBox="{_num(x0)} {_num(y0)} {_num(w)} '
            f'{_num(h)}"{size}{extra}>')


def pattern_svg(pattern: Pattern, *, colour: str = "#1a1a1a", mirror: bool = False,
                crop: bool = False, width: float | None = None,
                precision: int | None = None) -> str:
    """An SVG document showing one pattern.

    Parameters
    ----------
    pattern : Pattern
        The pattern.
    colour : str, default "#1a1a1a"
        Fill colour.
    mirror : bool, default False
        Add its mirror image.
    crop : bool, default False
        View only the pattern's box (with a 5 % margin) instead of the whole canvas.
    width : float, optional
        ``width`` attribute in px (height follows the aspect ratio).
    precision : int, optional
        Decimal places of coordinates; exact round-trip floats by default.

    Returns
    -------
    str
        The document.
    """
    painted = [pattern, pattern.mirrored()] if mirror else [pattern]
    if crop:
        boxes = [p.bounds for p in painted]
        x0, y0 = min(b[0] for b in boxes), min(b[1] for b in boxes)
        x1, y1 = max(b[2] for b in boxes), max(b[3] for b in boxes)
        m = 0.05 * max(x1 - x0, y1 - y0, 1.0)
        view = (x0 - m, y0 - m, x1 - x0 + 2 * m, y1 - y0 + 2 * m)
    else:
        view = CANVAS
    out = [_root(view, width, f" data-pattern={quoteattr(pattern.key)}"),
           f"<title>{escape(pattern.title)}</title>",
           f'<g id="{pattern.id}" fill="{colour}">']
    for p in painted:
        out += _paths(p.shapes, precision)
    out += ["</g>", "</svg>"]
    return "\n".join(out) + "\n"


def makeup_svg(makeup: Makeup, *, width: float | None = None, face: bool = True,
               precision: int | None = None) -> str:
    """A layered SVG document of a makeup.

    Parameters
    ----------
    makeup : Makeup
        The makeup.
    width : float, optional
        ``width`` attribute in px (height follows the aspect ratio); none by default, so
        the document scales to its container.
    face : bool, default True
        Paint the canvas' face outline first (group id ``face``), in the makeup's ``skin``
        colour or :data:`DEFAULT_SKIN`. Needs ``makeup.canvas``.
    precision : int, optional
        Decimal places of coordinates; exact round-trip floats by default.

    Returns
    -------
    str
        The document: ``<title>``, optional ``<desc>`` with the credits, then one ``<g>``
        per layer.
    """
    out = [makeup_root(makeup, width)]
    if makeup.credits:
        out.append(f"<desc>{escape(makeup.credits)}</desc>")
    for head, shapes in makeup_groups(makeup, face=face):
        out += [head, *_paths(shapes, precision), "</g>"]
    out.append("</svg>")
    return "\n".join(out) + "\n"


def makeup_root(makeup: Makeup, width: float | None = None) -> str:
    """The XML declaration, ``<svg>`` start tag and ``<title>`` of a makeup's document.

    Parameters
    ----------
    makeup : Makeup
        The makeup.
    width : float, optional
        ``width`` attribute in px (height follows the aspect ratio).

    Returns
    -------
    str
        Three lines, without a newline at the end.
    """
    return "\n".join(['<?xml version="1.0" encoding="UTF-8"?>',
                      _root(CANVAS, width, f" data-makeup={quoteattr(makeup.id)}"),
                      f"<title>{escape(makeup.title)}</title>"])


def makeup_groups(makeup: Makeup, *, face: bool = True) -> list[tuple[str, tuple[Shape, ...]]]:
    """The groups of a makeup's document in painting order, each with the shapes it draws.

    Parameters
    ----------
    makeup : Makeup
        The makeup.
    face : bool, default True
        Start with the face outline (group id ``face``), as :func:`makeup_svg`.

    Returns
    -------
    list of (str, tuple of Shape)
        The group's start tag (its id, ``data-*`` attributes and fill) with its ``<title>``,
        and the shapes to draw in it; the caller writes the paths and the ``</g>``.
    """
    out: list[tuple[str, tuple[Shape, ...]]] = []

    def face_groups(groups):
        return [(f'<g id="{gid}" data-layer="{gid}" fill="{colour}">\n<title>{title}</title>',
                 shapes) for gid, title, colour, shapes in groups]

    if face:
        out += face_groups(under(makeup))
    for i, layer in enumerate(makeup.layers):
        p = layer.pattern
        head = (f'<g id="{makeup.layer_id(i)}" data-pattern={quoteattr(p.key)} '
                f'data-layer="{p.layer}" data-role="{layer.role}" '
                f'data-mirror="{str(layer.mirror).lower()}" fill="{makeup.layer_colour(i)}">'
                f"\n<title>{escape(p.title)}</title>")
        out.append((head, tuple(shape for painted in layer.painted for shape in painted.shapes)))
    if face:
        out += face_groups(over(makeup))
    return out
