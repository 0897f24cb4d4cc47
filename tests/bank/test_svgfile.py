"""Safe loading of pattern SVG files: good files load, bad ones give the promised errors."""


import numpy as np
import pytest

from lianpu.bank.svgfile import parse_pattern_svg, read_pattern_svg
from lianpu.errors import PatternError, SvgError
from paths import TESTS

DATA = TESTS / "data" / "bank"

ATTRS = {
    "viewBox": "0 0 1000 1250",
    "data-id": "test_brow",
    "data-class": "brow",
    "data-region": "brow",
    "data-layer": "brow",
    "data-side": "right",
    "data-role": "black",
    "data-name-zh": "直眉",
    "data-name-en": "Straight brow",
}
PATH = '<path d="M230 505 C280 470 380 460 455 470 C470 480 470 500 455 508 Z"/>'


def svg(attrs=None, body=None, drop=(), title="直眉 Straight brow", prolog=""):
    a = {**ATTRS, **(attrs or {})}
    for k in drop:
        a.pop(k)
    attr = " ".join(f'{k}="{v}"' for k, v in a.items())
    t = f"<title>{title}</title>" if title is not None else ""
    return (f'{prolog}<svg xmlns="http://www.w3.org/2000/svg" {attr}>{t}'
            f"{PATH if body is None else body}</svg>")


def write(tmp_path, text, name="test_brow.svg"):
    p = tmp_path / name
    p.write_bytes(text.encode("utf-8") if isinstance(text, str) else text)
    return p


def test_fixture_files_load():
    for path in sorted(DATA.rglob("*.svg")):
        p = read_pattern_svg(path, bank_layout=True)
        assert p.id == path.stem and p.file == path
        assert p.key == "/".join([*path.relative_to(DATA).parts[:2], path.stem])
        for sub in p.subpaths:
            assert (sub[-1, 3] == sub[0, 0]).all()


def test_metadata_is_read():
    p = read_pattern_svg(DATA / "field/field/test_field.svg")
    assert (p.id, p.class_, p.region, p.layer, p.side, p.role) == (
        "test_field", "field", "field", "field", "centre", "main")
    assert p.names == ("整脸", "Full face") and p.source == "lianpu test fixture"
    assert p.fill_rule == "nonzero"
    s = read_pattern_svg(DATA / "eye/socket/test_socket.svg")
    assert s.fill_rule == "evenodd" and len(s.subpaths) == 2
    e = read_pattern_svg(DATA / "forehead/forehead/test_emblem.svg")
    assert e.fill_rule is None and [sh.fill_rule for sh in e.shapes] == ["nonzero", "evenodd"]


def test_minimal_document_parses():
    p = parse_pattern_svg(svg(), stem="test_brow")
    assert p.shapes[0].subpaths[0].shape == (3, 4, 2)  # Z closes with a line
    assert p.source is None


def test_optional_prolog_attributes_and_descriptive_elements_are_fine():
    body = ('<desc>drawn for lianpu</desc><metadata><rdf xmlns="urn:x"><a><b/></a></rdf>'
            "</metadata>" + PATH.replace("/>", ' fill-rule="evenodd" id="p1"><title>t</title>'
                                         "</path>"))
    text = svg({"width": "100", "height": "125", "data-source": "x"}, body=body,
               prolog='<?xml version="1.0" encoding="UTF-8"?>\n<!-- a comment -->\n')
    p = parse_pattern_svg(text)
    assert p.fill_rule == "evenodd"


# -- the promised errors --------------------------------------------------------------------

def expect(tmp_path, text, *fragments, name="test_brow.svg", **kw):
    path = write(tmp_path, text, name)
    with pytest.raises(SvgError) as e:
        read_pattern_svg(path, **kw)
    msg = str(e.value)
    assert msg.startswith(str(path)), msg
    for f in fragments:
        assert f in msg, msg
    assert isinstance(e.value, PatternError) and isinstance(e.value, ValueError)
    return msg


def test_not_xml(tmp_path):
    expect(tmp_path, "<svg><path></svg>", "not well-formed XML", "line 1")
    expect(tmp_path, b"\x89PNG\r\n\x1a\n", "not well-formed XML")
    expect(tmp_path, "", "not well-formed XML")


BOMB = """<?xml version="1.0"?>
<!DOCTYPE lolz [
 <!ENTITY lol "lol">
 <!ENTITY lol2 "&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;&lol;">
 <!ENTITY lol3 "&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;&lol2;">
 <!ENTITY lol4 "&lol3;&lol3;&lol3;&lol3;&lol3;&lol3;&lol3;&lol3;&lol3;&lol3;">
 <!ENTITY lol9 "&lol4;&lol4;&lol4;&lol4;&lol4;&lol4;&lol4;&lol4;&lol4;&lol4;">
]>
"""


def test_entity_bomb_is_refused(tmp_path):
    text = svg(title="&lol9;", prolog=BOMB)
    expect(tmp_path, text, "DOCTYPE", "not allowed", "entity")


def test_external_entity_is_refused(tmp_path):
    prolog = ('<?xml version="1.0"?>\n<!DOCTYPE svg [<!ENTITY xxe SYSTEM '
              '"file:///etc/passwd">]>\n')
    expect(tmp_path, svg(title="&xxe;", prolog=prolog), "DOCTYPE", "not allowed")
    prolog = '<!DOCTYPE svg PUBLIC "-//W3C//DTD SVG 1.1//EN" "http://x.invalid/svg11.dtd">\n'
    expect(tmp_path, svg(prolog=prolog), "DOCTYPE")


def test_too_large(tmp_path):
    big = svg(body=PATH + "<desc>" + "x" * 3_000_000 + "</desc>")
    expect(tmp_path, big, "too large", "at most 2000000 bytes")
    expect(tmp_path, svg(), "too large", max_bytes=100)


def test_too_deep(tmp_path):
    deep = "<metadata>" + "<a>" * 200 + "</a>" * 200 + "</metadata>"
    expect(tmp_path, svg(body=PATH + deep), "too deep", "at most 32 levels")


def test_missing_attribute(tmp_path):
    for attr in ATTRS:
        msg = expect(tmp_path, svg(drop=[attr]), "<svg>", attr)
        assert "missing" in msg


def test_unknown_class(tmp_path):
    expect(tmp_path, svg({"data-class": "browz"}), "<svg>", "data-class", "'browz'",
           "expected one of")


@pytest.mark.parametrize(
    "attrs, fragments",
    [
        ({"data-region": "eye"}, ["data-region", "expected 'brow' for class 'brow'"]),
        ({"data-layer": "eye"}, ["data-layer", "expected 'brow'"]),
        ({"data-side": "centre"}, ["data-side", "expected 'right'"]),
        ({"data-role": "purple"}, ["data-role", "'purple'"]),
        ({"data-id": "TestBrow"}, ["data-id", "snake_case"]),
        ({"data-id": "other_brow"}, ["data-id", "file name", "'test_brow'"]),
        ({"viewBox": "0 0 100 125"}, ["viewBox", "0 0 1000 1250"]),
        ({"style": "fill:red"}, ["attribute 'style'", "no styling"]),
        ({"transform": "scale(2)"}, ["attribute 'transform'", "no transforms"]),
    ],
)
def test_bad_root_metadata(tmp_path, attrs, fragments):
    expect(tmp_path, svg(attrs), "<svg>", *fragments)


def test_unclosed_path(tmp_path):
    body = '<path d="M230 505 C280 470 380 460 455 470 C470 480 470 500 455 508"/>'
    expect(tmp_path, svg(body=body), "<path> #1", "d: character", "Z or z to close")


def test_bad_path_data(tmp_path):
    body = '<path d="M230 505 C280 470 380 460 455 Z"/>'
    expect(tmp_path, svg(body=body), "<path> #1", "character 30",
           "expected a number (y of C)", "got 'Z'")
    body = PATH + '<path id="second" d="M0 0 K"/>'
    expect(tmp_path, svg(body=body), '<path id="second">', "a command letter")
    expect(tmp_path, svg(body='<path d=" "/>'), "<path> #1", "d: missing or empty")
    expect(tmp_path, svg(body='<path d="M5 5 Z"/>'), "at least one sub-path")


@pytest.mark.parametrize(
    "body, fragments",
    [
        ('<circle cx="1" cy="1" r="1"/>', ["<circle>", "element not allowed"]),
        ('<g transform="scale(2)">' + PATH + "</g>", ["<g>", "element not allowed"]),
        ('<use href="#a"/>', ["<use>", "not allowed"]),
        (PATH.replace("/>", ' fill="red"/>'), ["attribute 'fill'", "no styling"]),
        (PATH.replace("/>", ' transform="scale(2)"/>'), ["attribute 'transform'"]),
        (PATH.replace("/>", ' fill-rule="winding"/>'), ["fill-rule", "'winding'"]),
        (PATH.replace("/>", "><rect/></path>"), ["<rect>", "inside <path>"]),
        ("<title>x</title>" + PATH, ["<title>", "second"]),
        ("<desc><b>x</b></desc>" + PATH, ["<desc>", "text only"]),
        ("", ["at least one <path>"]),
    ],
)
def test_bad_elements(tmp_path, body, fragments):
    expect(tmp_path, svg(body=body), *fragments)


def test_title_rules(tmp_path):
    expect(tmp_path, svg(title=None), "<title>", "missing")
    expect(tmp_path, svg(title="Straight brow"), "<title>", "直眉 Straight brow")


def test_wrong_namespace(tmp_path):
    text = svg().replace('xmlns="http://www.w3.org/2000/svg" ', "")
    expect(tmp_path, text, "root element", "without a namespace")
    expect(tmp_path, "<html/>", "root element", "<html>")


def test_geometry_placement(tmp_path):
    body = '<path d="M480 505 C520 470 560 470 600 505 Z"/>'
    expect(tmp_path, svg(body=body), "geometry", "subject's right", "X up to")
    body = '<path d="M-10 505 L100 470 L100 500 Z"/>'
    expect(tmp_path, svg(body=body), "geometry", "inside the canvas")


def test_bank_layout_checks_folders(tmp_path):
    folder = tmp_path / "eye" / "socket"
    folder.mkdir(parents=True)
    path = folder / "test_brow.svg"
    path.write_text(svg(), encoding="utf-8")
    read_pattern_svg(path)  # fine on its own
    with pytest.raises(SvgError, match="folder: expected brow/brow/"):
        read_pattern_svg(path, bank_layout=True)


def test_missing_file(tmp_path):
    with pytest.raises(SvgError, match="cannot be read"):
        read_pattern_svg(tmp_path / "nope.svg")


def test_arcs_in_files_become_cubics():
    p = read_pattern_svg(DATA / "eye/pupil/test_pupil.svg")
    pts = np.concatenate(p.flatten(0.01))
    r = np.hypot(pts[:, 0] - 356, pts[:, 1] - 622)
    assert np.abs(r - 20).max() <= 1e-3 + 0.01
