"""lianpu.read_svg: SVG from vector editors, held to cairosvg and to exact geometry."""

import math
import xml.etree.ElementTree as ET

import cairosvg
import cv2
import numpy as np
import pytest

import lianpu
from lianpu import read_svg
from lianpu.bank import svgread
from lianpu.bank.svgread import MAX_INSTANCES, parse_svg
from lianpu.bank.svgshapes import parse_transform
from lianpu.errors import SvgError
from lianpu.render.raster import rasterize_makeup
from paths import TESTS

DATA = TESTS / "data" / "inkscape"
NS = 'xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink"'
INKSCAPE_NS = 'xmlns:inkscape="http://www.inkscape.org/namespaces/inkscape"'


def doc(body, attrs='viewBox="0 0 100 100"'):
    return f'<svg {NS} {INKSCAPE_NS} {attrs}>{body}</svg>'


def read(body, **kwargs):
    return parse_svg(doc(body, **kwargs), name="test.svg")


def shape(body, k=0, **kwargs):
    return read(body, **kwargs).shapes[k]


def points(s):
    return np.concatenate([sub.reshape(-1, 2) for sub in s.subpaths])


def bezier(seg, t):
    t = np.asarray(t, float)[:, None]
    u = 1 - t
    return u**3 * seg[0] + 3 * u * u * t * seg[1] + 3 * u * t * t * seg[2] + t**3 * seg[3]


def curve(s, samples=50):
    t = np.linspace(0, 1, samples)
    return np.concatenate([bezier(seg, t) for sub in s.subpaths for seg in sub])


# -- agreement with cairosvg ---------------------------------------------------------------

def _without_unsupported(path, drawing):
    """The file with what read_svg reports removed, as read_svg draws it: for cairosvg."""
    ET.register_namespace("", "http://www.w3.org/2000/svg")
    tree = ET.parse(path)
    fills = {s.id: s.fill for s in drawing.shapes}
    for parent in tree.iter():
        for el in list(parent):
            if el.tag.endswith("}text"):
                parent.remove(el)
                continue
            for attr in ("clip-path", "filter", "mask"):
                el.attrib.pop(attr, None)
            if el.get("fill", "").startswith("url("):
                el.set("fill", fills[el.get("id")])
    return ET.tostring(tree.getroot())


def _agreement(path):
    drawing = read_svg(path)
    source = _without_unsupported(path, drawing) if drawing.warnings else None
    png = cairosvg.svg2png(url=str(path)) if source is None else cairosvg.svg2png(
        bytestring=source)
    img = cv2.cvtColor(cv2.imdecode(np.frombuffer(png, np.uint8), cv2.IMREAD_UNCHANGED),
                       cv2.COLOR_BGRA2RGBA).astype(float)
    alpha = img[..., 3:] / 255.0
    want = img[..., :3] * alpha + 255.0 * (1 - alpha)  # on white
    x0, y0, x1, y1 = drawing.view
    got = rasterize_makeup(drawing, img.shape[1], background="white",
                           view=(x0, y0, x1 - x0, y1 - y0))
    assert got.shape[:2] == img.shape[:2]
    diff = np.abs(got[..., :3].astype(float) - want).max(axis=2)
    return drawing, float((diff <= 16).mean())


FILES = sorted(p.name for p in DATA.glob("*.svg"))
#: The files that use what read_svg reports, compared with it removed.
REPORTED = {"unsupported.svg"}


def test_the_files_are_inkscape_output():
    assert len(FILES) >= 5
    for name in FILES:
        text = (DATA / name).read_text(encoding="utf-8")
        assert "sodipodi:namedview" in text and "inkscape:" in text
        assert len(text) < 8000


@pytest.mark.parametrize("name", FILES)
def test_agrees_with_cairosvg(name):
    drawing, share = _agreement(DATA / name)
    assert share >= 0.99, f"{name}: {share:.4%} of the pixels within 16 levels"
    assert bool(drawing.warnings) == (name in REPORTED), drawing.warnings


def test_reported_features_of_the_unsupported_file():
    d = read_svg(DATA / "unsupported.svg")
    text = "\n".join(d.warnings)
    for what in ('<path id="face">: fill url(#skin_gradient): a linearGradient',
                 '<circle id="emblem">: clip-path url(#upper_half): clip path not honoured',
                 '<path id="nose">: filter url(#blur): filter not honoured',
                 '<text id="caption">: text: not honoured'):
        assert what in text
    assert all(w.startswith(f"{DATA / 'unsupported.svg'}: line ") for w in d.warnings)
    # The gradient is painted in the mean of its stops, #f3d9c4 and #e0b090.
    face = next(s for s in d.shapes if s.id == "face")
    assert face.fill == "#eac4aa"


def test_layers_labels_css_and_hidden_layer():
    d = read_svg(DATA / "layers_css.svg")
    by_id = {s.id: s for s in d.shapes}
    assert d.view == (0.0, 0.0, 1000.0, 1250.0)
    assert list(by_id) == ["face", "socket_r", "socket_l", "eye_r", "eye_l", "brow_r",
                           "brow_l", "nose", "mouth", "emblem"]  # painting order; no sketch
    assert by_id["eye_r"].label == "eyes/pupils" and by_id["brow_l"].label == "brows/brow"
    assert by_id["face"].fill == "#f3d9c4" and by_id["socket_r"].fill == "#ffffff"
    assert by_id["eye_l"].fill == "#2a1a10"  # currentColor
    assert by_id["mouth"].fill == "#8b0000"  # the id rule over the attribute
    assert by_id["nose"].fill == "#dc143c" and by_id["nose"].fill_rule == "evenodd"
    assert by_id["socket_r"].fill_rule == "nonzero"  # the rule is for paths only
    assert [g.id for g in d.layout.groups] == ["layer_face", "layer_eyes", "layer_brows",
                                               "layer_centre"]
    # The mirrored brow: matrix(-1 0 0 1 1000 0).
    r, l_ = points(by_id["brow_r"]), points(by_id["brow_l"])
    assert np.array_equal(l_, np.column_stack([1000 - r[:, 0], r[:, 1]]))
    # Inkscape's arcs for the ellipses give the same sockets within the tolerance.
    p = read_svg(DATA / "layers_css_paths.svg").shapes
    socket = next(s for s in p if s.id == "socket_r")
    xy = curve(socket)
    assert np.abs(np.hypot((xy[:, 0] - 340) / 95, (xy[:, 1] - 560) / 55) - 1).max() < 1e-4


def test_clones_and_symbols():
    d = read_svg(DATA / "clones.svg")
    ids = [s.id for s in d.shapes]
    assert "eye_r/ellipse2" in ids and "eye_l/circle4-2" not in ids
    assert "use22/brow_r" in ids  # Inkscape's mirrored clone
    brow, clone = (points(next(s for s in d.shapes if s.id == k)) for k in ("brow_r",
                                                                            "use22/brow_r"))
    assert np.allclose(clone, np.column_stack([999.99999 - brow[:, 0], brow[:, 1]]))
    # The symbol's viewBox (-100 -60 200 120) fills the use's 200 x 120 at (240, 500).
    pupil = points(next(s for s in d.shapes if s.id == "eye_r/circle4"))
    assert np.allclose(pupil.mean(axis=0), (340, 560), atol=1e-6)
    mouth = next(s for s in d.shapes if s.id == "mouth/nose")
    assert mouth.fill == "#aa0000"  # the group's own fill beats the one the use passes down


# -- transforms --------------------------------------------------------------------------

def _rotation(deg, cx=0.0, cy=0.0):
    t = math.radians(deg)
    r = np.array([[math.cos(t), -math.sin(t), 0], [math.sin(t), math.cos(t), 0], [0, 0, 1]])
    move = np.array([[1, 0, cx], [0, 1, cy], [0, 0, 1.0]])
    back = np.array([[1, 0, -cx], [0, 1, -cy], [0, 0, 1.0]])
    return move @ r @ back


@pytest.mark.parametrize("text, matrix", [
    ("matrix(1 2 3 4 5 6)", [[1, 3, 5], [2, 4, 6], [0, 0, 1]]),
    ("translate(7)", [[1, 0, 7], [0, 1, 0], [0, 0, 1]]),
    ("translate(7,-3)", [[1, 0, 7], [0, 1, -3], [0, 0, 1]]),
    ("scale(2)", [[2, 0, 0], [0, 2, 0], [0, 0, 1]]),
    ("scale(2 -0.5)", [[2, 0, 0], [0, -0.5, 0], [0, 0, 1]]),
    ("rotate(30)", _rotation(30)),
    ("rotate(30 10 20)", _rotation(30, 10, 20)),
    ("skewX(20)", [[1, math.tan(math.radians(20)), 0], [0, 1, 0], [0, 0, 1]]),
    ("skewY(-15)", [[1, 0, 0], [math.tan(math.radians(-15)), 1, 0], [0, 0, 1]]),
    ("translate(5 5) scale(2),rotate(90)", np.array([[1, 0, 5], [0, 1, 5], [0, 0, 1.0]])
     @ np.diag([2.0, 2.0, 1.0]) @ _rotation(90)),
])
def test_each_transform_against_its_matrix(text, matrix):
    assert np.allclose(parse_transform(text, "t"), matrix, atol=1e-15)
    # And as read: a unit square's corners map by the matrix.
    s = shape(f'<path d="M0 0H1V1H0Z" transform="{text}"/>')
    corners = np.array([[0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1.0]])
    want = (corners @ np.asarray(matrix, float).T)[:, :2]
    assert np.allclose(s.subpaths[0][:, 0], want, atol=1e-12)


def test_transforms_compose_through_groups_and_nested_svg():
    s = shape('<g transform="translate(10 0)"><g transform="scale(2)">'
              '<svg x="5" y="5" width="20" height="10" viewBox="0 0 4 2">'
              '<path d="M0 0H4V2H0Z"/></svg></g></g>')
    # viewBox 4 x 2 onto 20 x 10 at (5, 5): scale 5, then scale 2, then translate 10.
    assert np.allclose(s.subpaths[0][:, 0], [[20, 10], [60, 10], [60, 30], [20, 30]])


@pytest.mark.parametrize("aspect, corner", [
    ("xMidYMid meet", (10 + 25, 0)), ("xMinYMin meet", (10, 0)), ("xMaxYMax", (10 + 50, 0)),
    ("xMidYMid slice", (10, -25)), ("none", (10, 0)),
])
def test_preserve_aspect_ratio(aspect, corner):
    # A square viewBox onto a 100 x 50 viewport at (10, 0).
    s = shape(f'<svg x="10" width="100" height="50" viewBox="0 0 1 1" '
              f'preserveAspectRatio="{aspect}"><path d="M0 0H1V1H0Z"/></svg>')
    assert np.allclose(s.subpaths[0][0, 0], corner)


# -- shapes -----------------------------------------------------------------------------

def test_rect_with_rx_ry():
    tol = 1e-4
    s = parse_svg(doc('<rect x="10" y="20" width="60" height="40" rx="15" ry="8"/>'),
                  tol=tol).shapes[0]
    xy = curve(s, 200)
    assert np.allclose([xy[:, 0].min(), xy[:, 0].max(), xy[:, 1].min(), xy[:, 1].max()],
                       [10, 70, 20, 60])
    # In the top-left corner every point lies on the ellipse about (25, 28), radii 15 and 8.
    corner = xy[(xy[:, 0] < 25) & (xy[:, 1] < 28)]
    assert len(corner) > 50
    assert np.abs(np.hypot((corner[:, 0] - 25) / 15, (corner[:, 1] - 28) / 8) - 1).max() <= (
        tol / 8)
    # ry alone sets rx; radii beyond half the side are clamped.
    a = points(shape('<rect width="60" height="40" ry="8"/>'))
    b = points(shape('<rect width="60" height="40" rx="8" ry="8"/>'))
    assert np.array_equal(a, b)
    c = curve(shape('<rect width="60" height="40" rx="100" ry="100"/>'), 200)
    assert np.abs(np.hypot((c[:, 0] - 30) / 30, (c[:, 1] - 20) / 20) - 1).max() < 1e-3


C30 = math.cos(math.radians(30))


@pytest.mark.parametrize("body, centre, radii, angle", [
    ('<circle cx="50" cy="40" r="30"/>', (50, 40), (30, 30), 0),
    ('<ellipse cx="50" cy="40" rx="30" ry="12"/>', (50, 40), (30, 12), 0),
    ('<path d="M20 40A30 12 0 1 1 80 40A30 12 0 1 1 20 40Z"/>', (50, 40), (30, 12), 0),
    # Rotated 30 degrees, from one end of the major axis to the other and back.
    (f'<path d="M{50 - 30 * C30} {40 - 15}a30 12 30 1 0 {60 * C30} 30a30 12 30 1 0 '
     f'{-60 * C30} -30z"/>', (50, 40), (30, 12), 30),
])
def test_arcs_lie_on_the_exact_ellipse(body, centre, radii, angle):
    tol = 1e-5
    s = parse_svg(doc(body), tol=tol).shapes[0]
    xy = curve(s, 100)
    t = math.radians(angle)
    d = xy - centre
    u = d[:, 0] * math.cos(t) + d[:, 1] * math.sin(t)
    v = -d[:, 0] * math.sin(t) + d[:, 1] * math.cos(t)
    err = np.abs(np.hypot(u / radii[0], v / radii[1]) - 1) * min(radii)
    assert err.max() <= tol


def test_lines_polylines_polygons():
    d = read('<line x1="0" y1="0" x2="10" y2="0" stroke="black" stroke-width="2"/>'
             '<polyline points="0,0 10,0 10,10" fill="red"/>'
             '<polygon points="0 0, 10 0, 10 10" fill="blue"/>')
    assert [s.id for s in d.shapes] == ["line1-stroke", "polyline1", "polygon1"]
    # A line strokes to a 10 x 2 rectangle; an open polyline fills as if closed.
    assert np.allclose(np.unique(d.shapes[0].subpaths[0][:, 0], axis=0),
                       [[0, -1], [0, 1], [10, -1], [10, 1]])
    assert np.array_equal(points(d.shapes[1]), points(d.shapes[2]))
    with pytest.raises(SvgError, match=r'test.svg: line 1: <polygon>: points: expected pairs'):
        read('<polygon points="0 0 10"/>')


def test_units_without_a_viewbox():
    d = parse_svg(doc('<rect width="10" height="10"/>', attrs='width="2in" height="25.4mm"'))
    assert d.view == (0.0, 0.0, 192.0, 96.0)


# -- style -----------------------------------------------------------------------------

@pytest.mark.parametrize("css, attrs, fill", [
    ("rect { fill: red } .c { fill: lime } #r { fill: blue }", 'class="c"', "#0000ff"),
    ("#r { fill: blue } .c { fill: lime }", 'class="c"', "#0000ff"),   # id over class
    (".c { fill: lime } rect { fill: red }", 'class="c"', "#00ff00"),  # class over type
    ("rect { fill: red }", 'fill="blue"', "#ff0000"),  # presentation attribute under CSS
    ("#r { fill: blue }", 'style="fill: #123"', "#112233"),  # style attribute over sheet
    ("#r { fill: blue !important }", 'style="fill: #123"', "#0000ff"),
    ("g rect { fill: teal } g > rect.c { fill: navy }", 'class="c"', "#000080"),
    ("", 'fill="rgb(10%, 20%, 100%)"', "#1a33ff"),
])
def test_css_specificity(css, attrs, fill):
    s = shape(f'<style>{css}</style><g><rect id="r" width="5" height="5" {attrs}/></g>')
    assert s.fill == fill


def test_inherit_current_colour_and_opacity():
    d = read('<g fill="green" color="#abcdef" opacity="0.5" fill-opacity="0.8">'
             '<rect id="a" width="5" height="5" fill="inherit"/>'
             '<rect id="b" width="5" height="5" fill="currentColor" opacity="0.5"/>'
             '<rect id="c" width="5" height="5" fill="rgba(0,0,0,0.5)"/></g>')
    a, b, c = d.shapes
    assert (a.fill, b.fill, c.fill) == ("#008000", "#abcdef", "#000000")
    assert (a.opacity, b.opacity, c.opacity) == pytest.approx((0.4, 0.2, 0.2))
    assert any("opacity 0.5: applied to each of its 3 shapes" in w for w in d.warnings)


def test_display_and_visibility():
    d = read('<g display="none"><rect id="hidden" width="5" height="5"/></g>'
             '<g visibility="hidden"><rect id="invisible" width="5" height="5"/>'
             '<rect id="visible" width="5" height="5" visibility="visible"/></g>'
             '<rect id="styled" width="5" height="5" style="display:none"/>')
    assert [s.id for s in d.shapes] == ["visible"]


def test_strokes_as_outlines():
    d = read('<path id="p" d="M10 10H90" stroke="#f00" stroke-width="4" '
             'stroke-opacity="0.5" stroke-linecap="square" fill="none"/>')
    (s,) = d.shapes
    assert (s.id, s.fill, s.opacity, s.fill_rule) == ("p-stroke", "#ff0000", 0.5, "nonzero")
    xy = points(s)
    assert np.allclose([xy[:, 0].min(), xy[:, 0].max(), xy[:, 1].min(), xy[:, 1].max()],
                       [8, 92, 8, 12])
    # Outlined in the element's units, then transformed: a non-uniform scale widens it.
    t = shape('<path d="M10 10H90" stroke="red" stroke-width="4" transform="scale(1 3)"/>')
    assert np.ptp(points(t)[:, 1]) == pytest.approx(12)
    with pytest.raises(SvgError, match="vector-effect: non-scaling-stroke is not supported"):
        read('<path d="M0 0H9" stroke="red" vector-effect="non-scaling-stroke"/>')


def test_paint_order():
    d = read('<path id="p" d="M0 0H9V9Z" stroke="red" paint-order="stroke"/>')
    assert [s.id for s in d.shapes] == ["p-stroke", "p"]


def test_warnings_name_the_element_and_line():
    d = parse_svg(doc('\n<path id="p" d="M0 0H5" stroke="red" marker-end="url(#m)" '
                      'mask="url(#m)"/>\n<image id="i"/>'), name="face.svg")
    assert d.warnings == (
        'face.svg: line 2: <path id="p">: mask url(#m): mask not honoured, drawn without it',
        'face.svg: line 2: <path id="p">: marker-end: markers not honoured, left out',
        'face.svg: line 3: <image id="i">: an image: not honoured, left out')


def test_use_cycles_and_missing_references_are_reported():
    d = read('<g id="a"><use href="#a"/><rect width="1" height="1"/></g>'
             '<use href="#nothing"/><use href="other.svg#x"/>')
    assert len(d.shapes) == 1
    assert len(d.warnings) == 3 and "a cycle" in d.warnings[0]
    assert "no element with that id" in d.warnings[1]
    assert "only references within the file" in d.warnings[2]


def test_exported():
    assert lianpu.read_svg is read_svg and "read_svg" in lianpu.__all__


# -- defences and malformed input --------------------------------------------------------

def test_defences(tmp_path):
    def refused(text, match, **kwargs):
        path = tmp_path / "bad.svg"
        path.write_text(text, encoding="utf-8")
        with pytest.raises(SvgError, match=match):
            read_svg(path, **kwargs)

    where = str(tmp_path / "bad.svg")
    refused(f'<!DOCTYPE svg><svg {NS}/>', f"{where}: DOCTYPE: not allowed")
    laughs = ('<?xml version="1.0"?><!DOCTYPE lolz [<!ENTITY lol "lol">'
              '<!ENTITY lol2 "&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;">]>'
              f'<svg {NS}><title>&lol2;</title></svg>')
    refused(laughs, f"{where}: DOCTYPE: not allowed")
    refused(doc("<g>" * 40 + "</g>" * 40), f"{where}: <g>: too deep")
    refused(doc('<path d="' + "M0 0L1 1" * 200 + '"/>'), f"{where}: line 1: <path>: d: .*"
            "at most 100 cubic segments", max_segments=100)
    refused(doc('<circle r="5" stroke="red"/>'), "too many cubic segments", max_segments=30)
    refused(doc("<rect/>"), f"{where}: too large", max_bytes=10)


def test_use_bomb_is_refused(monkeypatch):
    # Each level uses the one below ten times: 10^6 groups from a few hundred bytes.
    monkeypatch.setattr(svgread, "MAX_INSTANCES", 2000)  # the same check, sooner
    body = '<defs><g id="l0"/>'
    for k in range(1, 7):
        body += f'<g id="l{k}">' + f'<use href="#l{k - 1}"/>' * 10 + "</g>"
    with pytest.raises(SvgError, match="<g id=\"l.\">: too many elements: expected at most "
                                       "2000 drawn in all"):
        read(body + '</defs><use href="#l6"/>')
    assert MAX_INSTANCES == 100_000


@pytest.mark.parametrize("body, message", [
    ('<rect width="ten" height="5"/>', r'<rect>: width: expected a length'),
    ('<rect id="r" width="5" height="5" transform="spin(3)"/>',
     r'<rect id="r">: transform: expected a transform list'),
    ('<rect width="5" height="5" transform="rotate(1 2)"/>',
     r"<rect>: transform: rotate: expected 1 or 3 numbers, got 2"),
    ('<rect width="5" height="5" fill="reddish"/>', r"<rect>: fill: expected a colour"),
    ('<path d="M0 0 L5"/>', r"<path>: d: character 7: expected a number \(y of L\), got the end"),
    ('<rect width="5" height="5" opacity="half"/>', r"<rect>: opacity: expected a number"),
    ('<path d="M0 0H5V5Z" fill-rule="odd"/>', r"<path>: fill-rule: expected 'nonzero'"),
    ('<path d="M0 0H5" stroke="red" stroke-linejoin="pointy"/>',
     r"<path>: stroke-linejoin: expected one of miter, round, bevel"),
    ('<svg viewBox="0 0 -1 1"><rect/></svg>', r"<svg>: viewBox: expected 4 numbers"),
])
def test_malformed_input_names_element_and_attribute(body, message):
    with pytest.raises(SvgError, match=f"test.svg: line 1: .*{message}"):
        read(body)


def test_root_needs_a_size():
    with pytest.raises(SvgError, match="viewBox: missing, and width is missing"):
        parse_svg(f"<svg {NS}/>")
    with pytest.raises(SvgError, match="root element: expected <svg> in the SVG namespace"):
        parse_svg("<svg/>")


def test_stroke_outlines_count_against_the_segment_budget():
    # One cubic of huge extent, stroked at the default tolerance: refused before flattening.
    with pytest.raises(SvgError, match=r"<path>: too many cubic segments: stroke: the "
                                       r"outline needs \d+ cubic segments or more"):
        parse_svg(doc('<path d="M0 0C1e7 1e7 -1e7 1e7 0 0" stroke="red" fill="none"/>'),
                  name="test.svg", max_segments=5000)


def test_nested_viewports_clip_is_reported():
    d = read('<svg x="10" y="10" width="20" height="20" viewBox="0 0 10 10">'
             '<circle cx="10" cy="5" r="4"/></svg>'
             '<svg width="20" height="20" viewBox="0 0 10 10" overflow="visible">'
             '<circle cx="10" cy="5" r="4"/></svg>'
             '<svg width="20" height="20" viewBox="0 0 10 10"><circle cx="5" cy="5" r="4"/>'
             '</svg><svg width="0" height="20"><circle r="4"/></svg>')
    assert len(d.shapes) == 3  # the viewport of zero width draws nothing
    assert d.warnings == ("test.svg: line 1: <svg>: clipping to the viewport not honoured: "
                          "shapes reach outside it",)


def test_gradient_stops_from_css_and_attributes():
    d = read('<style>#b { stop-color: #0000ff }</style><linearGradient id="g">'
             '<stop stop-color="#ff0000"/><stop id="b" stop-color="#00ff00"/>'
             '<stop style="stop-color: #ffffff; stop-opacity: 0.5"/></linearGradient>'
             '<linearGradient id="h" href="#g"/>'
             '<rect width="5" height="5" fill="url(#h)"/>'
             '<rect width="5" height="5" fill="url(#missing) #123456"/>')
    a, b = d.shapes
    # Mean of red, blue (CSS over the attribute) and white: (255+0+255)/3, 255/3, 510/3.
    assert (a.fill, a.opacity) == ("#aa55aa", pytest.approx(2.5 / 3))
    assert b.fill == "#123456"
    assert "painted in its fallback colour #123456" in d.warnings[1]


def test_switch_draws_the_first_child_it_can():
    # As Illustrator writes it: foreign content for itself first, then the art.
    d = read('<switch><foreignObject requiredExtensions="http://ns.adobe.com/AdobeIllustrator'
             '/10.0/"><x/></foreignObject><g id="art"><rect id="a" width="5" height="5"/>'
             '</g><rect id="b" width="5" height="5"/></switch>')
    assert [s.id for s in d.shapes] == ["a"] and d.warnings == ()


def test_dashes():
    # 100 long, "10 5" from 3 into the pattern: dashes of 7, then 10 every 15, the last cut.
    d = read('<path d="M0 50H100" stroke="red" stroke-width="2" stroke-dasharray="10,5" '
             'stroke-dashoffset="3" fill="none"/>')
    (s,) = d.shapes
    spans = [(r[:, 0, 0].min(), r[:, 0, 0].max()) for r in s.subpaths]
    assert np.allclose(spans, [(0, 7), (12, 22), (27, 37), (42, 52), (57, 67), (72, 82),
                               (87, 97)])
    assert d.warnings == ()
    # An odd list repeats; all zeros is solid; a negative length is an error.
    odd = read('<path d="M0 50H100" stroke="red" stroke-dasharray="10" fill="none"/>')
    assert len(odd.shapes[0].subpaths) == 5
    solid = read('<path d="M0 50H100" stroke="red" stroke-dasharray="0 0" fill="none"/>')
    assert len(solid.shapes[0].subpaths) == 1
    with pytest.raises(SvgError, match="<path>: stroke-dasharray: expected lengths >= 0"):
        read('<path d="M0 50H100" stroke="red" stroke-dasharray="3 -1"/>')


def test_dashed_curves_agree_with_cairosvg(tmp_path):
    path = tmp_path / "dashes.svg"
    path.write_text(doc('<path d="M10 20C40 -10 60 60 90 20" stroke="#204060" '
                        'stroke-width="4" stroke-dasharray="12 4 1 4" stroke-linecap="round" '
                        'fill="none"/><rect x="10" y="50" width="80" height="40" rx="8" '
                        'fill="#fc8" stroke="#000" stroke-width="3" stroke-dasharray="9 3" '
                        'stroke-linejoin="round"/>', 'viewBox="0 0 100 100" width="200" '
                        'height="200"'), encoding="utf-8")
    _, share = _agreement(path)
    assert share >= 0.99


def test_a_circle_lost_beside_a_huge_centre_is_no_shape():
    # Found by the fuzz test: r = 1 at cx = 1e308 leaves no segment (1e308 + 1 == 1e308);
    # it has no area to fill, as a zero radius has none, and the rest is read.
    d = parse_svg('<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 100">'
                  '<rect width="10" height="10" fill="red"/>'
                  '<circle cx="1e308" cy="0" r="1" fill="blue"/></svg>')
    assert [s.fill for s in d.shapes] == ["#ff0000"]
