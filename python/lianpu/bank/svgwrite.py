"""Standalone, standards-valid SVG documents of patterns and makeups.

A makeup becomes one ``<svg>`` with the face canvas viewBox and one ``<g>`` per layer in
painting order, each with a unique ``id``, its pattern key, painting layer and colour role
as ``data-*`` attributes, a ``<title>`` ``"中文名 English name"`` and its fill colour; the
paths keep their cubic Béziers exactly (shortest round-trip floats) and their fill rules.
The face outline from ``canvas.toml`` goes underneath in the skin colour, the hair and the
head's dark contour on top (:mod:`lianpu.bank.face`).
"""

from __future__ import annotations

from xml.sax.saxutils import escape, quoteattr

from lianpu.bank.drawing import Drawing, Group
from lianpu.bank.pattern import Pattern, Shape
from lianpu.bank.schema import CANVAS
from lianpu.bank.svgpath import path_data, polyline_data

__all__ = ["drawing_groups", "drawing_root", "drawing_svg", "group_start", "path_element",
           "pattern_file_svg", "pattern_svg", "shape_path_data"]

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


def group_start(group: Group, fill: str | None) -> str:
    """The start tag of a group's ``<g>`` and its ``<title>`` (the caller closes it).

    Parameters
    ----------
    group : Group
        The group.
    fill : str or None
        ``#rrggbb`` on the group (its shapes' common fill), or None.

    Returns
    -------
    str
    """
    attrs = "".join(f" {k}={quoteattr(v)}" for k, v in group.attrs)
    paint = f' fill="{fill}"' if fill is not None else ""
    title = f"\n<title>{escape(group.title)}</title>" if group.title else ""
    return f"<g id={quoteattr(group.id)}{attrs}{paint}>{title}"


def drawing_groups(drawing: Drawing) -> list[tuple[str, list[int], str | None]]:
    """The groups of a drawing's document in painting order.

    Parameters
    ----------
    drawing : Drawing
        The drawing.

    Returns
    -------
    list of (str, list of int, str or None)
        Per group: its start tag (:func:`group_start`), the indices of its shapes, and the
        fill they share (None when they differ, each ``<path>`` then carries its own).
    """
    lay = drawing.layout
    members: list[list[int]] = [[] for _ in lay.groups]
    for k, g in enumerate(lay.shape_groups):
        members[g].append(k)
    out = []
    for group, shapes in zip(lay.groups, members, strict=True):
        fills = {lay.fills[k] for k in shapes}
        fill = fills.pop() if len(fills) == 1 else None
        out.append((group_start(group, fill), shapes, fill))
    return out


def path_element(drawing: Drawing, k: int, d: str, fill: str | None) -> str:
    """The ``<path>`` of shape ``k`` with path data ``d`` (its fill unless the group has it)."""
    lay = drawing.layout
    paint = f' fill="{lay.fills[k]}"' if fill is None else ""
    opacity = lay.opacities[k]
    alpha = f' fill-opacity="{_num(opacity)}"' if opacity < 1 else ""
    return f'<path d="{d}"{paint}{alpha} fill-rule="{lay.fill_rules[k]}"/>'


def shape_path_data(drawing: Drawing, k: int, precision: int | None = None) -> str:
    """The SVG path data of shape ``k``: ``C`` segments for cubics, ``L`` for polylines."""
    rings = drawing.rings(k)
    if drawing.cubic:
        return path_data(rings, precision=precision)
    return polyline_data(rings, precision=precision)


def drawing_root(drawing: Drawing, width: float | None = None) -> str:
    """The XML declaration, ``<svg>`` start tag and ``<title>`` of a drawing's document.

    Parameters
    ----------
    drawing : Drawing
        The drawing (its view, title and root attributes).
    width : float, optional
        ``width`` attribute in px (height follows the aspect ratio).

    Returns
    -------
    str
        Up to three lines, without a newline at the end.
    """
    x0, y0, x1, y1 = drawing.view
    extra = "".join(f" {k}={quoteattr(v)}" for k, v in drawing.attrs)
    lines = ['<?xml version="1.0" encoding="UTF-8"?>', _root((x0, y0, x1 - x0, y1 - y0), width,
                                                               extra)]
    if drawing.title:
        lines.append(f"<title>{escape(drawing.title)}</title>")
    return "\n".join(lines)


def drawing_svg(drawing: Drawing, *, width: float | None = None,
                precision: int | None = None) -> str:
    """A layered SVG document of a drawing.

    Parameters
    ----------
    drawing : Drawing
        The drawing: cubic shapes are written with ``C`` commands, polylines with ``L``.
    width : float, optional
        ``width`` attribute in px (height follows the aspect ratio); none by default, so
        the document scales to its container.
    precision : int, optional
        Decimal places of coordinates; exact round-trip floats by default.

    Returns
    -------
    str
        The document: ``<title>``, optional ``<desc>``, then one ``<g>`` per group.
    """
    out = [drawing_root(drawing, width)]
    if drawing.desc:
        out.append(f"<desc>{escape(drawing.desc)}</desc>")
    for head, shapes, fill in drawing_groups(drawing):
        out.append(head)
        out += [path_element(drawing, k, shape_path_data(drawing, k, precision), fill)
                for k in shapes]
        out.append("</g>")
    out.append("</svg>")
    return "\n".join(out) + "\n"


def pattern_file_svg(pattern: Pattern, precision: int | None = None) -> str:
    """A pattern as a bank file, ``patterns/<region>/<class>/<id>.svg`` (FORMAT.md).

    The root ``<svg>`` with the canvas viewBox and the ``data-*`` metadata, a ``<title>``
    "中文名 English name", and one ``<path>`` per shape with its fill rule: nothing else
    (no groups, transforms or styles), so that :func:`lianpu.bank.svgfile.read_pattern_svg`
    reads back the same pattern.

    Parameters
    ----------
    pattern : Pattern
        The pattern.
    precision : int, optional
        Decimal places of coordinates; exact round-trip floats by default.

    Returns
    -------
    str
        The document.
    """
    meta = [("data-id", pattern.id), ("data-class", pattern.class_),
            ("data-region", pattern.region), ("data-layer", pattern.layer),
            ("data-side", pattern.side), ("data-role", pattern.role),
            ("data-name-zh", pattern.name_zh), ("data-name-en", pattern.name_en)]
    if pattern.source:
        meta.append(("data-source", pattern.source))
    if pattern.motion != "lattice":  # the default is left unsaid, as the bank's files do
        meta.append(("data-motion", pattern.motion))
    attrs = "".join(f" {k}={quoteattr(v)}" for k, v in meta)
    out = [_root(CANVAS, None, attrs), f"  <title>{escape(pattern.title)}</title>"]
    out += ["  " + p for p in _paths(pattern.shapes, precision)]
    out.append("</svg>")
    return "\n".join(out) + "\n"
