"""Any SVG a vector editor writes, as a :class:`~lianpu.Drawing` of filled cubic shapes.

:func:`read_svg` reads drawings made in Inkscape, Illustrator or Figma with the defences of
the bank reader (:mod:`lianpu.bank.svgfile`: bounded size, defusedxml with every DOCTYPE
refused, bounded depth and cubic segment count, and a bound on the elements ``<use>``
instantiates). It walks the document in painting order: ``g``, nested ``svg`` (its viewBox
and ``preserveAspectRatio``), ``use`` of any element or ``symbol``, ``a`` and ``switch``
(its first child whose conditions hold) as groups; ``path``, ``rect``, ``circle``,
``ellipse``, ``line``, ``polyline`` and ``polygon`` as shapes (:mod:`lianpu.bank.svgshapes`);
every ``transform`` applied; the CSS cascade of :mod:`lianpu.bank.svgstyle`. A shape's fill
becomes a :class:`~lianpu.FilledShape`, and so does its stroke, cut into its dashes and outlined
(:mod:`lianpu.bank.stroke`).

What it cannot honour is reported in :attr:`Drawing.warnings`, one line per element and
feature (file, line, element, what was done instead): gradients and patterns (painted in a
flat colour), filters, masks, clip paths, the clipping of nested viewports, markers, text,
images, external references, and group opacity over overlapping shapes (applied per shape).
"""

from __future__ import annotations

import dataclasses
import math
import os
import re
from pathlib import Path

import numpy as np

from lianpu._util.files import read_bounded
from lianpu.bank.drawing import Drawing, FilledShape, Group
from lianpu.bank.stroke import CAPS, JOINS, dash, stroke_outline
from lianpu.bank.svgfile import (
    MAX_BYTES,
    MAX_DEPTH,
    MAX_SEGMENTS,
    SVG_NS,
    _describe,
    _local,
    parse_xml,
)
from lianpu.bank.svgpath import parse_path
from lianpu.bank.svgshapes import (
    apply,
    parse_length,
    parse_numbers,
    parse_transform,
    shape_geometry,
    viewbox_transform,
)
from lianpu.bank.svgstyle import Cascade, computed_style, parse_svg_colour
from lianpu.errors import InputError, SvgError

__all__ = ["MAX_INSTANCES", "parse_svg", "read_svg"]

#: Most elements drawn in all, ``<use>`` instances counted: a few bytes of nested ``<use>``
#: can otherwise ask for billions (the "billion laughs" of SVG).
MAX_INSTANCES = 100_000

_INKSCAPE = "http://www.inkscape.org/namespaces/inkscape"
_XLINK = "http://www.w3.org/1999/xlink"
_SHAPES = frozenset({"path", "rect", "circle", "ellipse", "line", "polyline", "polygon"})
_CONTAINERS = frozenset({"g", "a", "svg", "switch"})
# Not drawn where they stand: they are referenced (or are only metadata).
_SILENT = frozenset({"defs", "symbol", "title", "desc", "metadata", "style", "linearGradient",
                     "radialGradient", "pattern", "clipPath", "mask", "filter", "marker",
                     "script", "font", "font-face", "cursor", "view", "animate", "set",
                     "animateMotion", "animateTransform", "solidcolor", "meshgradient"})
_UNSUPPORTED = {"text": "text", "image": "an image", "foreignObject": "foreign content",
                "video": "a video", "audio": "audio", "canvas": "a canvas",
                "iframe": "an iframe", "mesh": "a mesh"}
_URL = re.compile(r"url\(\s*['\"]?#([^'\")]+)['\"]?\s*\)\s*(.*)", re.DOTALL)


@dataclasses.dataclass(frozen=True)
class _Context:
    """What an element is drawn inside: the map to the root, the style, the labels."""

    matrix: np.ndarray
    style: dict[str, str] | None
    opacity: float
    labels: tuple[str, ...]
    viewport: tuple[float, float]
    group: str | None
    id_prefix: str
    depth: int
    using: frozenset[int]


class _Reader:
    """One document's walk: the shapes, groups and warnings so far, and the budgets."""

    def __init__(self, root, name: str, tol: float, max_segments: int, max_depth: int):
        self.name = name
        self.tol = tol
        self.max_segments = max_segments
        self.max_depth = max_depth
        self.segments = 0
        self.instances = 0
        self.warnings: list[str] = []
        self.shapes: list[FilledShape] = []
        self.groups: list[Group] = []
        self.ids: set[str] = set()  # of shapes
        self.group_ids: set[str] = set()
        self._next: dict[str, int] = {}  # the next suffix to try for a taken id
        self.counts: dict[str, int] = {}  # shape elements drawn so far, by tag
        self.parent = {id(child): el for el in root.iter() for child in el}
        self.by_id = {el.get("id"): el for el in root.iter() if el.get("id")}
        self.cascade = Cascade(root, name, self.warn)
        self._declared: dict[int, dict[str, str]] = {}

    # -- messages ---------------------------------------------------------------------------
    def where(self, el) -> str:
        return f"{self.name}: line {getattr(el, 'line', 0)}: {_describe(el)}"

    def warn(self, el, message: str) -> None:
        self.warnings.append(f"{self.where(el)}: {message}")

    def declared(self, el) -> dict[str, str]:
        key = id(el)
        if key not in self._declared:
            self._declared[key] = self.cascade.declared(el)
        return self._declared[key]

    # -- numbers ----------------------------------------------------------------------------
    def length(self, el, attr: str, axis: str, ctx: _Context, default: str = "0") -> float:
        w, h = ctx.viewport
        reference = {"x": w, "y": h, "xy": math.hypot(w, h) / math.sqrt(2.0)}[axis]
        return parse_length(el.get(attr, default), f"{self.where(el)}: {attr}", reference)

    def number(self, value: str, el, prop: str, low: float | None = None) -> float:
        try:
            v = float(value)
        except ValueError:
            raise SvgError(f"{self.where(el)}: {prop}: expected a number, got "
                           f"{value[:80]!r}") from None
        if not math.isfinite(v) or (low is not None and v < low):
            bound = f" >= {low:g}" if low is not None else ""
            raise SvgError(f"{self.where(el)}: {prop}: expected a finite number{bound}, got "
                           f"{value[:80]!r}")
        return v

    def opacity(self, value: str, el, prop: str) -> float:
        text = value.strip()
        v = (self.number(text[:-1], el, prop) / 100.0 if text.endswith("%")
             else self.number(text, el, prop))
        return min(max(v, 0.0), 1.0)

    def paint(self, value: str, el, prop: str, style: dict[str, str]
              ) -> tuple[str, float] | None:
        """A fill or stroke as ``(colour, alpha)``, None for ``none``."""
        text = value.strip()
        if text.lower() == "none":
            return None
        colour = style["color"]
        current = ("#000000", 1.0) if colour.lower() == "currentcolor" else parse_svg_colour(
            colour, where=f"{self.where(el)}: color")
        m = _URL.fullmatch(text)
        if m is None:
            return parse_svg_colour(text, current[0], f"{self.where(el)}: {prop}")
        ref, fallback = m.group(1), m.group(2).strip()
        server = self.by_id.get(ref)
        if fallback and fallback.lower() != "none":
            paint = parse_svg_colour(fallback, current[0], f"{self.where(el)}: {prop}")
            self.warn(el, f"{prop} url(#{ref}): not honoured, painted in its fallback colour "
                          f"{paint[0]}")
            return paint
        stops = self.stops(server) if server is not None else []
        if not stops:
            kind = _local(server.tag)[1] if server is not None else "a missing element"
            self.warn(el, f"{prop} url(#{ref}) ({kind}): not honoured, not painted")
            return None
        assert server is not None
        mean = np.mean([[int(c[k:k + 2], 16) for k in (1, 3, 5)] for c, _ in stops], axis=0)
        colour_hex = "#" + "".join(f"{round(v):02x}" for v in mean)
        alpha = float(np.mean([a for _, a in stops]))
        self.warn(el, f"{prop} url(#{ref}): a {_local(server.tag)[1]}, not honoured: painted "
                      f"in the mean colour of its stops, {colour_hex}")
        return colour_hex, alpha

    def stops(self, server, seen: int = 0) -> list[tuple[str, float]]:
        """The (colour, alpha) of a gradient's stops, following ``href`` to a template."""
        out = []
        for stop in server:
            if _local(stop.tag)[1] == "stop":
                # The cascade's CSS (sheet and style attribute) over the attributes.
                declared = self.declared(stop)
                colour = declared.get("stop-color", stop.get("stop-color", "black"))
                alpha = declared.get("stop-opacity", stop.get("stop-opacity", "1"))
                c, a = parse_svg_colour(colour, where=f"{self.where(stop)}: stop-color")
                out.append((c, a * self.opacity(alpha, stop, "stop-opacity")))
        href = server.get("href") or server.get(f"{{{_XLINK}}}href")
        if not out and href and href.startswith("#") and seen < 8:
            template = self.by_id.get(href[1:])
            if template is not None:
                return self.stops(template, seen + 1)
        return out

    # -- the walk ---------------------------------------------------------------------------
    def child_context(self, el, ctx: _Context, style: dict[str, str], extra=None) -> _Context:
        matrix = ctx.matrix
        text = el.get("transform")
        if text is not None and text.strip():
            matrix = matrix @ parse_transform(text, f"{self.where(el)}: transform")
        if extra is not None:
            matrix = matrix @ extra
        if self.declared(el).get("transform", "none").strip().lower() != "none":
            self.warn(el, "transform in CSS: not honoured (only the transform attribute)")
        label = el.get(f"{{{_INKSCAPE}}}label")
        labels = (*ctx.labels, label.strip()) if label and label.strip() else ctx.labels
        opacity = ctx.opacity * self.opacity(style["opacity"], el, "opacity")
        return dataclasses.replace(ctx, matrix=matrix, style=style, opacity=opacity,
                                   labels=labels, depth=ctx.depth + 1)

    def unhonoured(self, el, style: dict[str, str]) -> None:
        for prop, what in (("clip-path", "clip path"), ("mask", "mask"), ("filter", "filter")):
            if style[prop].strip().lower() != "none":
                self.warn(el, f"{prop} {style[prop].strip()[:60]}: {what} not honoured, drawn "
                              "without it")

    def walk(self, el, ctx: _Context) -> None:
        ns, tag = _local(el.tag)
        if ns != SVG_NS:
            return  # Inkscape's namedview, RDF metadata, comments: not drawing.
        self.instances += 1
        if self.instances > MAX_INSTANCES:
            raise SvgError(f"{self.where(el)}: too many elements: expected at most "
                           f"{MAX_INSTANCES} drawn in all (<use> instances counted), got more")
        if ctx.depth > self.max_depth:
            raise SvgError(f"{self.where(el)}: too deep: expected at most {self.max_depth} "
                           "levels of nested elements (<use> instances counted), got more")
        if tag in _SILENT:
            return
        if tag in _UNSUPPORTED:
            self.warn(el, f"{_UNSUPPORTED[tag]}: not honoured, left out")
            return
        if tag not in _SHAPES and tag not in _CONTAINERS and tag != "use":
            self.warn(el, f"unknown element <{tag}>: left out")
            return
        style = computed_style(self.declared(el), ctx.style)
        if style["display"].strip().lower() == "none":
            return
        if ctx.group is None:  # a child of the root: its own group
            gid = self.unique(el.get("id") or f"{tag}{len(self.groups) + 1}", self.group_ids)
            label = el.get(f"{{{_INKSCAPE}}}label") or ""
            self.groups.append(Group(gid, label.strip()))
            ctx = dataclasses.replace(ctx, group=gid)
        self.unhonoured(el, style)
        first = len(self.shapes)
        if tag in _SHAPES:
            self.shape(el, tag, ctx, style)
        elif tag == "use":
            self.use(el, ctx, style)
        else:
            fit = self.nested_svg(el, ctx) if tag == "svg" else None
            if tag == "svg" and fit is None:
                return
            inner = self.child_context(el, ctx, style, fit)
            if tag == "svg":
                inner = dataclasses.replace(inner, viewport=self.viewport_size(el, ctx))
            children = [c for c in el if _local(c.tag)[0] == SVG_NS]
            if tag == "switch":
                children = self.switch_choice(el, children)
            for child in children:
                self.walk(child, inner)
            if tag == "svg" and fit is not None:
                # The viewport lies in the parent's units after the svg's own transform.
                outer = dataclasses.replace(ctx, matrix=inner.matrix @ np.linalg.inv(fit))
                self.check_clip(el, outer, style, first, self.viewport_rect(el, ctx))
        translucent = self.opacity(style["opacity"], el, "opacity") < 1.0
        if translucent and len(self.shapes) - first > 1:
            self.warn(el, f"opacity {style['opacity']}: applied to each of its "
                          f"{len(self.shapes) - first} shapes (where they overlap they are "
                          "darker than the group drawn as one)")

    def switch_choice(self, el, children: list) -> list:
        """The child a ``switch`` draws: the first whose conditions hold (SVG 2, 5.8.2).

        No extension is supported (``requiredExtensions`` fails, as does foreign content,
        which is what Illustrator puts first), ``requiredFeatures`` holds (SVG 2 dropped
        it) and ``systemLanguage`` holds with a warning (no language is known here).
        """
        for child in children:
            if child.get("requiredExtensions") is not None or _local(child.tag)[1] in (
                    "foreignObject",):
                continue
            if child.get("systemLanguage") is not None:
                self.warn(el, f"switch: systemLanguage {child.get('systemLanguage')[:30]!r} "
                              "not evaluated, its first such child drawn")
            return [child]
        return []

    def unique(self, ident: str, taken: set[str] | None = None) -> str:
        taken = self.ids if taken is None else taken
        base = ident
        k = self._next.get(base, 2)
        while ident in taken:
            ident, k = f"{base}-{k}", k + 1
        self._next[base] = k
        taken.add(ident)
        return ident

    def viewport_size(self, el, ctx: _Context) -> tuple[float, float]:
        vb = el.get("viewBox")
        if vb is not None:
            v = parse_numbers(vb, f"{self.where(el)}: viewBox")
            if len(v) == 4 and v[2] > 0 and v[3] > 0:
                return (v[2], v[3])
        return (self.length(el, "width", "x", ctx, "100%"),
                self.length(el, "height", "y", ctx, "100%"))

    def nested_svg(self, el, ctx: _Context, width=None, height=None) -> np.ndarray | None:
        """The map of a nested ``svg`` or a ``symbol`` into its parent; None: not drawn."""
        x, y = self.length(el, "x", "x", ctx), self.length(el, "y", "y", ctx)
        w = width if width is not None else self.length(el, "width", "x", ctx, "100%")
        h = height if height is not None else self.length(el, "height", "y", ctx, "100%")
        if w <= 0 or h <= 0:
            return None  # a viewport of no size draws nothing
        vb = el.get("viewBox")
        if vb is None:
            return np.array([[1.0, 0, x], [0, 1.0, y], [0, 0, 1]])
        v = parse_numbers(vb, f"{self.where(el)}: viewBox")
        if len(v) != 4 or v[2] <= 0 or v[3] <= 0:
            raise SvgError(f"{self.where(el)}: viewBox: expected 4 numbers 'x y width "
                           f"height' with width and height > 0, got {vb[:80]!r}")
        return viewbox_transform((v[0], v[1], v[2], v[3]), (x, y, w, h),
                                 el.get("preserveAspectRatio"), self.where(el))

    def viewport_rect(self, el, ctx: _Context) -> tuple[float, float, float, float]:
        return (self.length(el, "x", "x", ctx), self.length(el, "y", "y", ctx),
                self.length(el, "width", "x", ctx, "100%"),
                self.length(el, "height", "y", ctx, "100%"))

    def check_clip(self, el, ctx: _Context, style, first: int, rect) -> None:
        """Warn when shapes drawn in a nested viewport reach outside it (SVG clips there)."""
        # Nested viewports clip unless told not to (the user-agent style sheet of SVG 2
        # gives them overflow: hidden).
        if self.declared(el).get("overflow", "hidden").strip().lower() in ("visible", "auto"):
            return
        drawn = [p for s in self.shapes[first:] for p in (s.subpaths or ())]
        if not drawn:
            return
        # Back into the viewport's own units: the parent's user units.
        inverse = np.linalg.inv(ctx.matrix) if abs(np.linalg.det(ctx.matrix)) > 0 else None
        if inverse is None:
            return
        pts = apply(inverse, np.concatenate([p.reshape(-1, 2) for p in drawn]))
        x, y, w, h = rect
        slack = 1e-6 * max(w, h)
        if (pts.min(axis=0) < (x - slack, y - slack)).any() or (
                pts.max(axis=0) > (x + w + slack, y + h + slack)).any():
            self.warn(el, "clipping to the viewport not honoured: shapes reach outside it")

    def use(self, el, ctx: _Context, style: dict[str, str]) -> None:
        href = el.get("href") or el.get(f"{{{_XLINK}}}href") or ""
        if not href.strip().startswith("#"):
            self.warn(el, f"href {href[:60]!r}: only references within the file are "
                          "honoured, left out")
            return
        target = self.by_id.get(href.strip()[1:])
        if target is None:
            self.warn(el, f"href {href[:60]!r}: no element with that id, left out")
            return
        ancestor = el
        while ancestor is not None and ancestor is not target:
            ancestor = self.parent.get(id(ancestor))
        if ancestor is not None or id(target) in ctx.using:
            self.warn(el, f"href {href[:60]!r}: refers to an element it is inside (a cycle), "
                          "left out")
            return
        shift = np.array([[1.0, 0, self.length(el, "x", "x", ctx)],
                          [0, 1.0, self.length(el, "y", "y", ctx)], [0, 0, 1]])
        inner = self.child_context(el, ctx, style, shift)
        prefix = f"{ctx.id_prefix}{el.get('id') or 'use'}/"
        inner = dataclasses.replace(inner, id_prefix=prefix,
                                    using=ctx.using | {id(target), id(el)})
        if _local(target.tag)[1] == "symbol":
            tstyle = computed_style(self.declared(target), style)
            if tstyle["display"].strip().lower() == "none":
                return
            w = self.length(el, "width", "x", ctx, "100%")
            h = self.length(el, "height", "y", ctx, "100%")
            fit = self.nested_svg(target, ctx, w, h)
            if fit is None:
                return
            first = len(self.shapes)
            outer = inner
            inner = self.child_context(target, inner, tstyle, fit)
            inner = dataclasses.replace(inner, viewport=self.viewport_size(target, ctx))
            for child in target:
                self.walk(child, inner)
            x, y = self.length(target, "x", "x", ctx), self.length(target, "y", "y", ctx)
            self.check_clip(target, outer, tstyle, first, (x, y, w, h))
        else:
            self.walk(target, inner)

    def shape(self, el, tag: str, ctx: _Context, style: dict[str, str]) -> None:
        where = self.where(el)
        inner = self.child_context(el, ctx, style)
        # A tolerance in the element's units that is tol in viewBox units (the largest
        # stretch of its map, which is the spectral norm of the linear part).
        local_tol = self.tol / max(float(np.linalg.norm(inner.matrix[:2, :2], 2)), 1e-300)
        if tag == "path":
            closed: list[bool] = []
            subs = parse_path(el.get("d", ""), arc_tol=local_tol, require_closed=False,
                              where=f"{where}: d", max_segments=self.budget(el),
                              closed=closed)
            geometry = list(zip(subs, closed, strict=True))
        else:
            geometry = shape_geometry(tag, el.get, lambda a, axis: self.length(el, a, axis, ctx),
                                      local_tol, where)
        if not geometry or style["visibility"].strip().lower() in ("hidden", "collapse"):
            return
        for prop in ("marker-start", "marker-mid", "marker-end"):
            if style[prop].strip().lower() != "none":
                self.warn(el, f"{prop}: markers not honoured, left out")
        self.counts[tag] = self.counts.get(tag, 0) + 1
        ident = ctx.id_prefix + (el.get("id") or f"{tag}{self.counts[tag]}")
        label = "/".join(inner.labels)
        given = [w for w in style["paint-order"].lower().split() if w != "normal"]
        order = given + [w for w in ("fill", "stroke", "markers") if w not in given]
        stroke_first = order.index("stroke") < order.index("fill")
        fill = None if tag == "line" else self.fill_shape(el, geometry, inner, style, ident,
                                                          label)
        stroke = self.stroke_shape(el, geometry, inner, style, ident, label, local_tol)
        for s in ((stroke, fill) if stroke_first else (fill, stroke)):
            if s is not None:
                self.add(el, s)

    def budget(self, el) -> int:
        left = self.max_segments - self.segments
        if left <= 0:
            raise SvgError(f"{self.where(el)}: too many cubic segments: expected at most "
                           f"{self.max_segments} in the file, got more")
        return left

    def add(self, el, shape: FilledShape) -> None:
        if not all(np.isfinite(s).all() for s in shape.subpaths or ()):
            raise SvgError(f"{self.where(el)}: coordinates that stay finite: the geometry, "
                           "its stroke or its transforms go past 1.8e308")
        self.segments += sum(len(s) for s in shape.subpaths or ())
        if self.segments > self.max_segments:
            raise SvgError(f"{self.where(el)}: too many cubic segments: expected at most "
                           f"{self.max_segments} in the file (stroke outlines counted), got "
                           "more")
        self.shapes.append(dataclasses.replace(shape, id=self.unique(shape.id)))

    def fill_shape(self, el, geometry, ctx: _Context, style, ident, label):
        paint = self.paint(style["fill"], el, "fill", style)
        if paint is None:
            return None
        rule = style["fill-rule"].strip().lower()
        if rule not in ("nonzero", "evenodd"):
            raise SvgError(f"{self.where(el)}: fill-rule: expected 'nonzero' or 'evenodd', "
                           f"got {style['fill-rule'][:80]!r}")
        rings = []
        for sub, _ in geometry:
            if _flat(sub):
                continue  # no area to fill: a straight open stroke, say
            if (sub[-1, 3] != sub[0, 0]).any():  # filled as if closed (SVG 2, 13.1)
                d = sub[0, 0] - sub[-1, 3]
                sub = np.concatenate([sub, [[sub[-1, 3], sub[-1, 3] + d / 3.0,
                                             sub[0, 0] - d / 3.0, sub[0, 0]]]])
            rings.append(np.ascontiguousarray(apply(ctx.matrix, sub)))
        if not rings:
            return None
        opacity = paint[1] * self.opacity(style["fill-opacity"], el, "fill-opacity")
        return FilledShape(ident, label, ctx.group or "", paint[0], opacity * ctx.opacity, rule,
                           subpaths=tuple(rings))

    def dashes(self, el, style, ctx: _Context) -> tuple[list[float] | None, float]:
        """``stroke-dasharray`` as lengths in user units (None: solid), and the offset."""
        text = style["stroke-dasharray"].strip()
        if text.lower() == "none":
            return None, 0.0
        w, h = ctx.viewport
        diagonal = math.hypot(w, h) / math.sqrt(2.0)
        where = f"{self.where(el)}: stroke-dasharray"
        parts = [p for p in re.split(r"[\s,]+", text) if p]
        pattern = [parse_length(p, where, diagonal) for p in parts]
        if any(v < 0 for v in pattern):
            raise SvgError(f"{where}: expected lengths >= 0, got {text[:80]!r}")
        if sum(pattern) == 0:
            return None, 0.0  # all zero: solid, as SVG says
        offset = parse_length(style["stroke-dashoffset"], f"{self.where(el)}: "
                              "stroke-dashoffset", diagonal)
        return pattern, offset

    def stroke_shape(self, el, geometry, ctx: _Context, style, ident, label, tol):
        paint = self.paint(style["stroke"], el, "stroke", style)
        if paint is None:
            return None
        w, h = ctx.viewport
        width = parse_length(style["stroke-width"], f"{self.where(el)}: stroke-width",
                             math.hypot(w, h) / math.sqrt(2.0))
        if width < 0:
            raise SvgError(f"{self.where(el)}: stroke-width: expected a length >= 0, got "
                           f"{style['stroke-width'][:80]!r}")
        if width == 0:
            return None
        if style["vector-effect"].strip().lower() == "non-scaling-stroke":
            raise SvgError(f"{self.where(el)}: vector-effect: non-scaling-stroke is not "
                           "supported (its width depends on the output size, not the "
                           "drawing): remove it, or convert the stroke to a path in the "
                           "editor (Inkscape: Path > Stroke to Path)")
        join = style["stroke-linejoin"].strip().lower()
        if join in ("miter-clip", "arcs"):
            self.warn(el, f"stroke-linejoin {join}: not honoured, drawn as miter")
            join = "miter"
        cap = style["stroke-linecap"].strip().lower()
        if join not in JOINS:
            raise SvgError(f"{self.where(el)}: stroke-linejoin: expected one of "
                           f"{', '.join(JOINS)}, got {join!r}")
        if cap not in CAPS:
            raise SvgError(f"{self.where(el)}: stroke-linecap: expected one of "
                           f"{', '.join(CAPS)}, got {cap!r}")
        limit = self.number(style["stroke-miterlimit"], el, "stroke-miterlimit", 1.0)
        pattern, offset = self.dashes(el, style, ctx)
        if pattern is not None:
            try:
                geometry = [(d, False) for sub, _ in geometry
                            for d in dash(sub, pattern, offset, tol)]
            except InputError as e:
                raise SvgError(f"{self.where(el)}: stroke-dasharray: {e}") from None
        rings: list[np.ndarray] = []
        for sub, closed in geometry:
            left = self.max_segments - self.segments - sum(len(r) for r in rings)
            try:
                outline = stroke_outline(sub, closed, width, join=join, cap=cap,
                                         miter_limit=limit, tol=tol, max_segments=left)
            except InputError as e:
                raise SvgError(f"{self.where(el)}: too many cubic segments: {e} (the "
                               "file's budget, max_segments)") from None
            rings.extend(np.ascontiguousarray(apply(ctx.matrix, r)) for r in outline)
        if not rings:
            return None
        opacity = paint[1] * self.opacity(style["stroke-opacity"], el, "stroke-opacity")
        own = self.opacity(style["opacity"], el, "opacity")
        if style["fill"].strip().lower() != "none" and own < 1.0:
            self.warn(el, "opacity with both fill and stroke: applied to each (where the "
                          "stroke overlaps the fill it is darker than the element drawn as "
                          "one)")
        return FilledShape(f"{ident}-stroke", label, ctx.group or "", paint[0],
                           opacity * ctx.opacity, "nonzero", subpaths=tuple(rings))


def _flat(sub: np.ndarray) -> bool:
    """All control points of a sub-path on one straight line (it encloses no area)."""
    p = sub.reshape(-1, 2)
    if not len(p):  # a shape that vanished (a radius lost beside a 1e308 centre, say)
        return True
    d = p - p[0]
    far = d[np.argmax(np.abs(d).sum(axis=1))]
    scale = float(np.abs(d).max(initial=0.0))
    return scale == 0.0 or bool(np.all(np.abs(d[:, 0] * far[1] - d[:, 1] * far[0])
                                       <= 1e-12 * scale * scale))


def _view(root, name: str) -> tuple[tuple[float, float, float, float], tuple[float, float]]:
    where = f"{name}: line {getattr(root, 'line', 0)}: <svg>"
    vb = root.get("viewBox")
    if vb is not None:
        v = parse_numbers(vb, f"{where}: viewBox")
        if len(v) != 4 or v[2] <= 0 or v[3] <= 0:
            raise SvgError(f"{where}: viewBox: expected 4 numbers 'x y width height' with "
                           f"width and height > 0, got {vb[:80]!r}")
        return (v[0], v[1], v[0] + v[2], v[1] + v[3]), (v[2], v[3])
    sizes = []
    for attr in ("width", "height"):
        text = root.get(attr)
        if text is None or text.strip().endswith("%"):
            raise SvgError(f"{where}: viewBox: missing, and {attr} is "
                           f"{'missing' if text is None else 'a percentage'}: expected a "
                           "viewBox, or a width and height in absolute units")
        value = parse_length(text, f"{where}: {attr}")
        if value <= 0:
            raise SvgError(f"{where}: {attr}: expected a length > 0, got {text[:80]!r}")
        sizes.append(value)
    return (0.0, 0.0, sizes[0], sizes[1]), (sizes[0], sizes[1])


# Huge coordinates and transforms may overflow on the way; _Reader.add refuses what is not
# finite with an SvgError, rather than NumPy warning and a NaN reaching the drawing.
@np.errstate(over="ignore", invalid="ignore", divide="ignore")
def parse_svg(data: bytes | str, *, name: str = "<string>", tol: float = 0.01,
              max_bytes: int = MAX_BYTES, max_depth: int = MAX_DEPTH,
              max_segments: int = MAX_SEGMENTS) -> Drawing:
    """An SVG document as a drawing: :func:`read_svg` for text in memory.

    Parameters
    ----------
    data : bytes or str
        The document.
    name : str, default "<string>"
        What errors and warnings call it.
    tol, max_bytes, max_depth, max_segments
        As :func:`read_svg`.

    Returns
    -------
    Drawing
        As :func:`read_svg`.
    """
    if isinstance(data, str):
        data = data.encode("utf-8")
    if len(data) > max_bytes:
        raise SvgError(f"{name}: too large: expected at most {max_bytes} bytes, got "
                       f"{len(data)}")
    if not (isinstance(tol, (int, float)) and math.isfinite(tol) and tol > 0):
        raise InputError(f"tol: expected a finite number > 0 (viewBox units), got {tol!r}")
    root = parse_xml(bytes(data), name, max_depth)
    ns, tag = _local(root.tag)
    if tag != "svg" or ns != SVG_NS:
        got = f"<{tag}>" + (f" in namespace {ns!r}" if ns else " without a namespace")
        raise SvgError(f'{name}: root element: expected <svg> in the SVG namespace (xmlns="'
                       f'{SVG_NS}"), got {got}')
    view, size = _view(root, name)
    reader = _Reader(root, name, float(tol), max_segments, max_depth)
    ctx = _Context(np.eye(3), None, 1.0, (), size, None, "", 1, frozenset())
    style = computed_style(reader.declared(root), None)
    reader.unhonoured(root, style)
    if style["display"].strip().lower() != "none":
        inner = reader.child_context(root, ctx, style)
        for child in root:
            reader.walk(child, inner)
    titles = [c for c in root if _local(c.tag) == (SVG_NS, "title")]
    title = " ".join("".join(titles[0].itertext()).split()) if titles else ""
    used = {s.group for s in reader.shapes}
    drawing = Drawing.from_shapes(reader.shapes,
                                  groups=[g for g in reader.groups if g.id in used],
                                  view=view, title=title)
    # An element drawn through several <use> is reported once.
    return dataclasses.replace(drawing, warnings=tuple(dict.fromkeys(reader.warnings)))


def read_svg(path: str | os.PathLike, *, tol: float = 0.01, max_bytes: int = MAX_BYTES,
             max_depth: int = MAX_DEPTH, max_segments: int = MAX_SEGMENTS) -> Drawing:
    """Read an SVG drawing from a vector editor as filled cubic shapes.

    Parameters
    ----------
    path : path-like
        The ``.svg`` file (Inkscape, Illustrator, Figma, any SVG 1.1 or 2 document).
    tol : float, default 0.01
        Largest distance of arcs and stroke outlines from the exact curves, viewBox units.
    max_bytes : int, default 2_000_000
        Largest accepted file, bytes.
    max_depth : int, default 32
        Deepest accepted nesting of elements (``<use>`` instances counted).
    max_segments : int, default 100_000
        Most cubic segments accepted in all (stroke outlines counted).

    Returns
    -------
    Drawing
        A cubic drawing: ``view`` is the root viewBox ``(x0, y0, x1, y1)`` (or
        ``(0, 0, width, height)`` in px at 96 per inch); each shape, in painting order, has
        its ``fill`` (``"#rrggbb"``), ``opacity`` (fill or stroke opacity times the opacity
        of the element and its ancestors, 0..1), ``fill_rule``, ``subpaths`` (closed
        ``(S, 4, 2)`` cubics in viewBox units, every transform applied), ``id`` (the
        element's id, ``-stroke`` added for its stroke outline, ``<use id>/`` before the ids
        of instances) and ``label`` (the Inkscape labels of the layers, groups and the
        element itself, joined by ``/``). Each child of the root is a group. ``warnings``
        lists what was not honoured.

    Raises
    ------
    SvgError
        The file is missing, too large, not XML, has a DOCTYPE or entities, is too deep,
        makes too many segments or elements, or has a malformed attribute or property (the
        message names the file, line, element and attribute); a stroke with
        ``vector-effect: non-scaling-stroke``.

    Examples
    --------
    >>> d = parse_svg('<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 50">'
    ...               '<circle id="c" cx="50" cy="25" r="20" fill="red"/></svg>')
    >>> d.view, d.shapes[0].id, d.shapes[0].fill, d.warnings
    ((0.0, 0.0, 100.0, 50.0), 'c', '#ff0000', ())
    """
    path = Path(path)
    data = read_bounded(path, max_bytes, SvgError)
    return parse_svg(data, name=str(path), tol=tol, max_bytes=max_bytes, max_depth=max_depth,
                     max_segments=max_segments)
