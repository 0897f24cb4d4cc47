"""Safe reading and validation of pattern SVG files (``patterns/FORMAT.md``).

Pattern files may come from anyone, so they are read defensively: the file size is capped
before reading, an XML declaration may name only a few plain encodings (UTF-8, UTF-16 and
single-byte ones), the XML is parsed by ``defusedxml`` with every DOCTYPE refused (which
shuts out entity-expansion bombs and external entities alike), the element depth is capped
while parsing, and so is the number of cubic segments the path data makes. The document
must then be a pattern exactly as FORMAT.md describes: an SVG root with the face canvas
viewBox and the required ``data-*`` metadata, a ``<title>``, one or more ``<path>``
elements with closed sub-paths and an optional ``fill-rule``, and nothing else with
geometry or style. Every failure is a :class:`lianpu.errors.SvgError` whose
message names the file, the element and the reason.
"""

from __future__ import annotations

import dataclasses
import io
import os
import re
import xml.etree.ElementTree as ET
from pathlib import Path
from xml.etree.ElementTree import ParseError

import defusedxml
import defusedxml.ElementTree as SafeET

from lianpu._util.files import read_bounded
from lianpu.bank.pattern import Pattern, Shape
from lianpu.bank.schema import CANVAS, CLASSES, FILL_RULES, MIDLINE, MOTIONS, ROLES, is_snake_case
from lianpu.bank.svgpath import parse_path
from lianpu.errors import SvgError

__all__ = ["MAX_BYTES", "MAX_DEPTH", "MAX_SEGMENTS", "SVG_NS", "Element", "parse_pattern_svg",
           "parse_xml", "read_pattern_svg"]

#: Largest pattern file accepted, bytes.
MAX_BYTES = 2_000_000
#: Deepest element nesting accepted (the root is depth 1).
MAX_DEPTH = 32
#: Most cubic segments accepted in one file (the bank's largest pattern has 132; an arc of
#: huge radius makes thousands from a few bytes).
MAX_SEGMENTS = 100_000

SVG_NS = "http://www.w3.org/2000/svg"
_XML_NS = "http://www.w3.org/XML/1998/namespace"
_REQUIRED = ("data-id", "data-class", "data-region", "data-layer", "data-side", "data-role",
             "data-name-zh", "data-name-en")
_ROOT_ALLOWED = frozenset(_REQUIRED) | {
    "data-source", "data-motion", "viewBox", "version", "width", "height", "id", "lang",
    f"{{{_XML_NS}}}lang", "preserveAspectRatio",
}
_PATH_ALLOWED = frozenset({"d", "fill-rule", "id"})
_DESCRIPTIVE = ("title", "desc", "metadata")
_GEOMETRY_HINT = {
    "transform": "no transforms",
    "style": "no styling: colours come from the makeup",
    "class": "no styling: colours come from the makeup",
}
_NUMBER = re.compile(r"[+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?")
# The encodings expat decodes itself, and common single-byte ones. Any other name in the XML
# declaration is looked up in Python's codecs, which fail in a dozen ways (unknown,
# multi-byte, not a text codec, ...).
_ENCODINGS = frozenset({"utf-8", "utf-16", "utf-16be", "utf-16le", "iso-8859-1", "us-ascii",
                        "latin-1", "latin1", "iso8859-1", "ascii", "windows-1252", "cp1252"})
_DECLARED = re.compile(rb"\s*<\?xml\s[^>]*?\bencoding\s*=\s*([\"'])(.*?)\1", re.DOTALL)


def _local(tag: str) -> tuple[str | None, str]:
    if tag.startswith("{"):
        ns, _, name = tag[1:].partition("}")
        return ns, name
    return None, tag


def _describe(el, index: int | None = None) -> str:
    _, name = _local(el.tag) if isinstance(el.tag, str) else (None, "?")
    ident = el.get("id")
    if ident:
        return f'<{name} id="{ident}">'
    return f"<{name}> #{index}" if index is not None else f"<{name}>"


def read_pattern_svg(
    path: str | os.PathLike,
    *,
    max_bytes: int = MAX_BYTES,
    max_depth: int = MAX_DEPTH,
    arc_tol: float = 1e-3,
    bank_layout: bool = False,
) -> Pattern:
    """Read and validate one pattern file.

    Parameters
    ----------
    path : path-like
        The ``.svg`` file.
    max_bytes : int, default 2_000_000
        Largest accepted file size, bytes.
    max_depth : int, default 32
        Deepest accepted element nesting.
    arc_tol : float, default 1e-3
        Tolerance for converting elliptical arcs to cubics, canvas units.
    bank_layout : bool, default False
        Also require the bank's layout: the file lies in ``<region>/<class>/`` folders that
        match its ``data-region`` and ``data-class``.

    Returns
    -------
    Pattern
        The pattern, with :attr:`Pattern.file` set.

    Raises
    ------
    SvgError
        The file is missing, too large, not XML, declares an encoding other than UTF-8,
        UTF-16, ISO-8859-1, windows-1252 or US-ASCII, has a DOCTYPE or entities, is too
        deep, makes more than :data:`MAX_SEGMENTS` cubic segments, or is not a valid
        pattern; the message names the file, element and reason.
    """
    path = Path(path)
    data = read_bounded(path, max_bytes, SvgError)
    pattern = parse_pattern_svg(data, name=str(path), stem=path.stem, max_depth=max_depth,
                                arc_tol=arc_tol, max_bytes=max_bytes)
    if bank_layout and (path.parent.name, path.parent.parent.name) != (
        pattern.class_, pattern.region
    ):
        raise SvgError(
            f"{path}: <svg>: folder: expected {pattern.region}/{pattern.class_}/ for "
            f"data-region={pattern.region!r} data-class={pattern.class_!r}, got "
            f"{path.parent.parent.name}/{path.parent.name}/"
        )
    return dataclasses.replace(pattern, file=path)


def _check_encoding(data: bytes, name: str) -> None:
    # NUL bytes out, so that the declaration of a UTF-16 document reads as ASCII too.
    head = data[:400].removeprefix(b"\xef\xbb\xbf").replace(b"\x00", b"")
    m = _DECLARED.match(head.removeprefix(b"\xff\xfe").removeprefix(b"\xfe\xff"))
    if m is not None and m.group(2).decode("latin-1").lower() not in _ENCODINGS:
        raise SvgError(f"{name}: XML declaration: encoding {m.group(2).decode('latin-1')!r}: "
                       "expected UTF-8 (or UTF-16, ISO-8859-1, windows-1252, US-ASCII)")


class Element(ET.Element):
    """An XML element that knows the line of the file it starts on (``line``, from 1)."""

    line: int = 0


def parse_xml(data: bytes, name: str, max_depth: int) -> Element:
    """The root of a document read with the defences of the module notes.

    Parameters
    ----------
    data : bytes
        The document (its size already checked).
    name : str
        What error messages call it.
    max_depth : int
        Deepest accepted element nesting.

    Returns
    -------
    Element
        The root; every element carries its ``line``.

    Raises
    ------
    SvgError
        Not well-formed XML, a DOCTYPE or entity, an unknown encoding, or too deep.
    """
    return _parse_xml(data, name, max_depth)


def _parse_xml(data: bytes, name: str, max_depth: int):
    _check_encoding(data, name)
    depth = 0
    root = None
    expat: list = []

    def element(tag, attrs) -> Element:
        # Called inside expat's start handler, where the parser's line is the element's own:
        # the line error messages and warnings name.
        el = Element(tag, attrs)
        el.line = expat[0].CurrentLineNumber
        return el

    parser = SafeET.DefusedXMLParser(target=ET.TreeBuilder(element_factory=element),
                                     forbid_dtd=True, forbid_entities=True,
                                     forbid_external=True)
    expat.append(parser.parser)
    try:
        for event, el in SafeET.iterparse(io.BytesIO(data), events=("start", "end"),
                                          parser=parser):
            if event == "start":
                depth += 1
                if root is None:
                    root = el
                if depth > max_depth:
                    raise SvgError(f"{name}: {_describe(el)}: too deep: expected at most "
                                   f"{max_depth} levels of nested elements, got more")
            else:
                depth -= 1
    except defusedxml.DTDForbidden:
        raise SvgError(f"{name}: DOCTYPE: not allowed (DTDs and entity declarations are "
                       "refused: entity-expansion and external-entity attacks)") from None
    except defusedxml.EntitiesForbidden as e:
        raise SvgError(f"{name}: entity {e.name!r}: entity declarations are not "
                       "allowed") from None
    except defusedxml.ExternalReferenceForbidden:
        raise SvgError(f"{name}: external reference: not allowed") from None
    except ParseError as e:
        hint = ""
        if b"encoding" not in data[:400]:
            try:
                data.decode("utf-8")
            except UnicodeDecodeError as u:
                hint = (f" (byte {u.start} is not UTF-8: save the file as UTF-8, or declare "
                        "its encoding)")
        raise SvgError(f"{name}: not well-formed XML: {e}{hint}") from None
    if root is None:  # pragma: no cover - expat refuses documents without an element
        raise SvgError(f"{name}: not well-formed XML: no element")
    return root


def parse_pattern_svg(
    data: bytes | str,
    *,
    name: str = "<string>",
    stem: str | None = None,
    max_depth: int = MAX_DEPTH,
    max_bytes: int = MAX_BYTES,
    arc_tol: float = 1e-3,
) -> Pattern:
    """Validate pattern SVG text and return the :class:`Pattern` it describes.

    Parameters
    ----------
    data : bytes or str
        The document.
    name : str, default "<string>"
        What error messages call it (normally the file name).
    stem : str, optional
        The file name without ``.svg``; ``data-id`` must equal it when given.
    max_depth : int, default 32
        Deepest accepted element nesting.
    max_bytes : int, default 2_000_000
        Largest accepted document, bytes.
    arc_tol : float, default 1e-3
        Tolerance for converting elliptical arcs to cubics, canvas units.

    Returns
    -------
    Pattern
        The validated pattern (``file`` not set).

    Raises
    ------
    SvgError
        As :func:`read_pattern_svg`.
    """
    if isinstance(data, str):
        data = data.encode("utf-8")
    if not isinstance(data, (bytes, bytearray, memoryview)):
        raise SvgError(f"{name}: expected the document as bytes or str, got "
                       f"{type(data).__name__}")
    data = bytes(data)
    if len(data) > max_bytes:
        raise SvgError(f"{name}: too large: expected at most {max_bytes} bytes, "
                       f"got {len(data)}")
    root = _parse_xml(data, name, max_depth)
    ns, tag = _local(root.tag)
    if tag != "svg" or ns != SVG_NS:
        got = f"<{tag}>" + (f" in namespace {ns!r}" if ns else " without a namespace")
        raise SvgError(f"{name}: root element: expected <svg> in the SVG namespace "
                       f'(xmlns="{SVG_NS}"), got {got}')
    meta = _root_metadata(root, name, stem)
    spec = CLASSES[meta["class_"]]
    title = None
    shapes: list[Shape] = []
    n_paths = segments = 0
    for i, child in enumerate(root):
        if not isinstance(child.tag, str):  # pragma: no cover - comments are not kept
            continue
        cns, ctag = _local(child.tag)
        where = f"{name}: {_describe(child, i + 1)}"
        if cns != SVG_NS or ctag not in ("path", *_DESCRIPTIVE):
            raise SvgError(f"{where}: element not allowed: expected only <path>, <title>, "
                           "<desc> and <metadata> (no other geometry, groups or styling)")
        if ctag == "title":
            if title is not None:
                raise SvgError(f"{where}: expected one <title>, got a second")
            _text_only(child, where)
            title = " ".join((child.text or "").split())
        elif ctag == "desc":
            _text_only(child, where)
        elif ctag == "path":
            n_paths += 1
            shapes.append(_path_shape(child, f"{name}: {_describe(child, n_paths)}", arc_tol,
                                      MAX_SEGMENTS - segments))
            segments += sum(len(sub) for sub in shapes[-1].subpaths)
    if title is None:
        raise SvgError(f'{name}: <title>: missing: expected "{meta["name_zh"]} '
                       f'{meta["name_en"]}"')
    if meta["name_zh"] not in title or meta["name_en"] not in title:
        raise SvgError(f'{name}: <title>: expected "{meta["name_zh"]} {meta["name_en"]}" '
                       f"(data-name-zh and data-name-en), got {title!r}")
    if not shapes:
        raise SvgError(f"{name}: <svg>: expected at least one <path>, got none")
    pattern = Pattern(shapes=tuple(shapes), **meta)
    _check_placement(pattern, name, spec)
    return pattern


def _text_only(el, where: str) -> None:
    for sub in el:
        raise SvgError(f"{where}: expected text only, got a child {_describe(sub)}")


def _root_metadata(root, name: str, stem: str | None) -> dict:
    where = f"{name}: <svg>"
    for attr in root.attrib:
        if attr not in _ROOT_ALLOWED:
            hint = _GEOMETRY_HINT.get(attr, "not part of the pattern format")
            allowed = "viewBox, the data-* metadata, version, width, height, id, lang"
            raise SvgError(f"{where}: attribute {attr!r}: not allowed ({hint}); expected "
                           f"only {allowed}")
    for attr in _REQUIRED:
        value = root.get(attr)
        if value is None or not value.strip():
            raise SvgError(f"{where}: {attr}: missing: the pattern metadata requires it")
    vb = root.get("viewBox")
    if vb is None:
        raise SvgError(f'{where}: viewBox: missing: expected "0 0 1000 1250"')
    nums = [float(m) for m in _NUMBER.findall(vb)]
    if tuple(nums) != CANVAS or re.fullmatch(r"[\s,0-9.eE+-]*", vb) is None:
        raise SvgError(f'{where}: viewBox: expected "0 0 1000 1250" (the face canvas), '
                       f"got {vb!r}")
    ident = root.get("data-id")
    if not is_snake_case(ident):
        raise SvgError(f"{where}: data-id: expected ASCII snake_case, got {ident!r}")
    if stem is not None and ident != stem:
        raise SvgError(f"{where}: data-id: expected the file name without .svg, {stem!r}, "
                       f"got {ident!r}")
    cls = root.get("data-class")
    spec = CLASSES.get(cls)
    if spec is None:
        raise SvgError(f"{where}: data-class: expected one of {sorted(CLASSES)}, got {cls!r}")
    for attr, want in (("data-region", spec.region), ("data-layer", spec.layer)):
        if root.get(attr) != want:
            raise SvgError(f"{where}: {attr}: expected {want!r} for class {cls!r}, "
                           f"got {root.get(attr)!r}")
    side = root.get("data-side")
    sides = (*spec.sides, "left") if "right" in spec.sides else spec.sides
    if side not in sides:
        raise SvgError(f"{where}: data-side: expected {' or '.join(map(repr, sides))} "
                       f"for class {cls!r}, got {side!r}")
    role = root.get("data-role")
    if role not in ROLES:
        raise SvgError(f"{where}: data-role: expected one of {list(ROLES)}, got {role!r}")
    source = root.get("data-source")
    motion = root.get("data-motion", "lattice")
    if motion not in MOTIONS:
        raise SvgError(f"{where}: data-motion: expected one of {list(MOTIONS)}, got "
                       f"{motion!r}")
    return {
        "id": ident, "class_": cls, "region": spec.region, "layer": spec.layer,
        "side": side, "role": role, "name_zh": root.get("data-name-zh").strip(),
        "name_en": root.get("data-name-en").strip(),
        "source": source.strip() if source and source.strip() else None,
        "motion": motion,
    }


def _path_shape(el, where: str, arc_tol: float, budget: int) -> Shape:
    for attr in el.attrib:
        if attr not in _PATH_ALLOWED:
            hint = _GEOMETRY_HINT.get(attr, "no styling: colours come from the makeup")
            raise SvgError(f"{where}: attribute {attr!r}: not allowed ({hint}); expected "
                           "only d, fill-rule and id")
    for sub in el:
        sns, stag = _local(sub.tag)
        if sns != SVG_NS or stag not in ("title", "desc"):
            raise SvgError(f"{where}: child {_describe(sub)}: not allowed inside <path>")
    d = el.get("d")
    if d is None or not d.strip():
        raise SvgError(f"{where}: d: missing or empty: expected closed path data (M ... Z)")
    rule = el.get("fill-rule", "nonzero").strip()
    if rule not in FILL_RULES:
        raise SvgError(f"{where}: fill-rule: expected 'nonzero' or 'evenodd', got {rule!r}")
    subpaths = parse_path(d, arc_tol=arc_tol, require_closed=True, where=f"{where}: d",
                          max_segments=budget)
    if not subpaths:
        raise SvgError(f"{where}: d: expected at least one sub-path with area, got none")
    return Shape(tuple(subpaths), rule)


def _check_placement(pattern: Pattern, name: str, spec) -> None:
    x0, y0, x1, y1 = pattern.bounds
    cx0, cy0, cw, ch = CANVAS
    if x0 < cx0 or y0 < cy0 or x1 > cx0 + cw or y1 > cy0 + ch:
        raise SvgError(f"{name}: <path>: geometry: expected inside the canvas 0..1000 x "
                       f"0..1250, got the box ({x0:g}, {y0:g}, {x1:g}, {y1:g})")
    if pattern.side == "right" and x1 > MIDLINE + 1e-9:
        raise SvgError(f"{name}: <path>: geometry: a 'right' pattern lies on the subject's "
                       f"right (X <= 500, the viewer's left), got X up to {x1:g}")
    if pattern.side == "left" and x0 < MIDLINE - 1e-9:
        raise SvgError(f"{name}: <path>: geometry: a 'left' pattern lies on the subject's "
                       f"left (X >= 500, the viewer's right), got X down to {x0:g}")
