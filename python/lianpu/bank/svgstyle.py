"""The CSS cascade of an SVG document and its colours, for :func:`lianpu.read_svg`.

Each element's style comes, lowest priority first, from its presentation attributes
(``fill="red"``), the rules of the document's ``<style>`` sheets that match it (type, class,
id and any other CSS 3 selector, ordered by specificity then order), its ``style``
attribute, and ``!important`` declarations above all (SVG 2, section 6.2; CSS Cascading
Level 4). :class:`Cascade` gives the declared values per element; :func:`computed_style`
resolves inheritance (``inherit``, ``initial``, ``unset``, inherited and non-inherited
properties) along the path an element is drawn by, which for a ``<use>`` instance is the
``<use>`` element's, not the original's. Colours are parsed by :func:`parse_svg_colour`:
named colours, ``#rgb``, ``#rrggbb`` (and with alpha), ``rgb()``/``rgba()`` with numbers or
percentages, ``currentColor``, ``transparent``.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Iterable

import cssselect2
import tinycss2

from lianpu.bank.colour import CSS_COLOURS
from lianpu.errors import SvgError

__all__ = ["INHERITED", "INITIAL", "Cascade", "computed_style", "parse_svg_colour"]

#: The properties the reader looks at, with their initial values (SVG 2, CSS masking).
INITIAL: dict[str, str] = {
    "fill": "black", "fill-opacity": "1", "fill-rule": "nonzero",
    "stroke": "none", "stroke-width": "1", "stroke-opacity": "1",
    "stroke-linejoin": "miter", "stroke-linecap": "butt", "stroke-miterlimit": "4",
    "stroke-dasharray": "none", "stroke-dashoffset": "0", "color": "black", "visibility": "visible",
    "paint-order": "normal", "marker-start": "none", "marker-mid": "none",
    "marker-end": "none", "opacity": "1", "display": "inline", "clip-path": "none",
    "mask": "none", "filter": "none", "vector-effect": "none", "transform": "none",
    "overflow": "visible",
}
#: Those of :data:`INITIAL` that children inherit when they do not declare them.
INHERITED = frozenset({
    "fill", "fill-opacity", "fill-rule", "stroke", "stroke-width", "stroke-opacity",
    "stroke-linejoin", "stroke-linecap", "stroke-miterlimit", "stroke-dasharray",
    "stroke-dashoffset", "color",
    "visibility", "paint-order", "marker-start", "marker-mid", "marker-end",
})

_NUMBER = r"[+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?"
_HEX = re.compile(r"#([0-9a-f]{3}|[0-9a-f]{4}|[0-9a-f]{6}|[0-9a-f]{8})")
_RGB = re.compile(rf"rgba?\(\s*({_NUMBER}%?)\s*[,\s]\s*({_NUMBER}%?)\s*[,\s]\s*({_NUMBER}%?)"
                  rf"\s*(?:[,/]\s*({_NUMBER}%?)\s*)?\)")


def parse_svg_colour(text: str, current: str = "#000000", where: str = "colour"
                     ) -> tuple[str, float]:
    """An SVG/CSS colour as ``("#rrggbb", alpha)``.

    Parameters
    ----------
    text : str
        A CSS colour name (case-insensitive), ``transparent``, ``currentColor``, ``#rgb``,
        ``#rgba``, ``#rrggbb``, ``#rrggbbaa``, ``rgb(r, g, b)`` or ``rgba(r, g, b, a)`` with
        0-255 numbers or percentages (commas or spaces, ``/`` before the alpha).
    current : str, default "#000000"
        What ``currentColor`` stands for (the element's ``color``).
    where : str, default "colour"
        The file, element and attribute, for the error message.

    Returns
    -------
    tuple of (str, float)
        The colour and its alpha, 0..1.

    Raises
    ------
    SvgError
        Anything else; the message names ``where``.

    Examples
    --------
    >>> parse_svg_colour("rgb(100%, 50%, 0)"), parse_svg_colour("#F80")
    (('#ff8000', 1.0), ('#ff8800', 1.0))
    """
    value = text.strip().lower()
    if value == "currentcolor":
        return current, 1.0
    if value == "transparent":
        return "#000000", 0.0
    value = CSS_COLOURS.get(value, value)
    m = _HEX.fullmatch(value)
    if m is not None:
        digits = m.group(1)
        if len(digits) <= 4:
            digits = "".join(c + c for c in digits)
        alpha = int(digits[6:8], 16) / 255.0 if len(digits) == 8 else 1.0
        return "#" + digits[:6], alpha
    m = _RGB.fullmatch(value)
    if m is not None:
        channels = []
        for part in m.groups()[:3]:
            v = float(part[:-1]) * 255.0 / 100.0 if part.endswith("%") else float(part)
            channels.append(min(max(math.floor(v + 0.5), 0), 255))  # halves up, as CSS
        alpha = 1.0
        if m.group(4) is not None:
            a = m.group(4)
            alpha = min(max(float(a[:-1]) / 100.0 if a.endswith("%") else float(a), 0.0), 1.0)
        return "#" + "".join(f"{c:02x}" for c in channels), alpha
    raise SvgError(f"{where}: expected a colour (a CSS name, #rgb, #rrggbb, rgb(r, g, b), "
                   f"currentColor), got {text.strip()[:80]!r}")


def _declarations(tokens) -> list[tuple[str, str, bool]]:
    out = []
    for d in tinycss2.parse_blocks_contents(tokens, skip_comments=True,
                                            skip_whitespace=True):
        if d.type == "declaration":
            out.append((d.lower_name, tinycss2.serialize(d.value).strip(), d.important))
    return out


class Cascade:
    """The declared style of every element of one document.

    Parameters
    ----------
    root : Element
        The document's root element.
    name : str
        What warnings call the document (the file name).
    warn : callable
        ``warn(element, message)``: called for each style sheet or rule that is not
        honoured (an ``@media`` block, a selector cssselect2 cannot parse).
    """

    def __init__(self, root, name: str, warn: Callable[[object, str], None]):
        self._matcher = cssselect2.Matcher()
        self._rules = 0
        self._warn = warn
        for el in root.iter():
            if isinstance(el.tag, str) and el.tag.rpartition("}")[2] == "style":
                self._add_sheet(el)
        self._sheet: dict[int, list[tuple[str, str, bool]]] = {}
        if self._rules:
            for wrapper in cssselect2.ElementWrapper.from_xml_root(root).iter_subtree():
                matched = self._matcher.match(wrapper)
                if matched:
                    # Lowest specificity first, then source order: later ones win.
                    self._sheet[id(wrapper.etree_element)] = [
                        d for *_, payload in matched for d in payload]

    def _add_sheet(self, el) -> None:
        kind = (el.get("type") or "text/css").strip().lower()
        if kind != "text/css":
            self._warn(el, f"style sheet of type {kind!r} not honoured (only text/css)")
            return
        text = "".join(el.itertext())
        for rule in tinycss2.parse_stylesheet(text, skip_comments=True, skip_whitespace=True):
            if rule.type == "at-rule":
                self._warn(el, f"@{rule.lower_at_keyword} rule not honoured")
            elif rule.type == "error":
                self._warn(el, f"style sheet: {rule.message}: rule not honoured")
            elif rule.type == "qualified-rule":
                try:
                    selectors = cssselect2.compile_selector_list(rule.prelude)
                except cssselect2.SelectorError as e:
                    prelude = tinycss2.serialize(rule.prelude).strip()
                    self._warn(el, f"selector {prelude[:60]!r} not honoured ({e})")
                    continue
                decls = _declarations(rule.content)
                for selector in selectors:
                    if selector.pseudo_element is None:
                        self._matcher.add_selector(selector, decls)
                        self._rules += 1

    def declared(self, el) -> dict[str, str]:
        """The declared value of each property of ``el`` after the cascade.

        Parameters
        ----------
        el : Element
            An element of the document.

        Returns
        -------
        dict of str to str
            Property name to its winning value text (``"inherit"`` is returned as it is).
        """
        out: dict[str, str] = {}
        important: set[str] = set()
        for prop in INITIAL:
            value = el.get(prop)
            if value is not None and prop != "transform":
                out[prop] = value.strip()
        style = el.get("style")
        layers: Iterable[tuple[str, str, bool]] = self._sheet.get(id(el), [])
        if style:
            layers = [*layers, *_declarations(style)]
        for prop, value, imp in layers:
            if prop in important and not imp:
                continue
            if imp:
                important.add(prop)
            out[prop] = value
        return out


def computed_style(declared: dict[str, str], parent: dict[str, str] | None) -> dict[str, str]:
    """Every property of :data:`INITIAL` of an element, inheritance resolved.

    Parameters
    ----------
    declared : dict of str to str
        The element's own declared values (:meth:`Cascade.declared`).
    parent : dict of str to str or None
        The computed style of the element it is drawn inside (None for the root).

    Returns
    -------
    dict of str to str
        A value per property (``currentColor`` is resolved where the colour is used).
    """
    out = {}
    for prop, initial in INITIAL.items():
        value = declared.get(prop)
        if value is not None:
            value = value.strip()
            key = value.lower()
            if key == "inherit" or (key == "unset" and prop in INHERITED):
                value = parent[prop] if parent is not None else initial
            elif key in ("initial", "unset"):
                value = initial
        elif prop in INHERITED and parent is not None:
            value = parent[prop]
        else:
            value = initial
        out[prop] = value
    return out
