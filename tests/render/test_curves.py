"""Cubic output of deformed makeups: the SVG round trip, the keywords, the command line."""

import xml.etree.ElementTree as ET

import numpy as np
import pytest

import lianpu
from lianpu.au.aubank import AUBank
from lianpu.au.expression import presets
from lianpu.bank.svgpath import parse_path
from lianpu.cli.main import main
from lianpu.errors import InputError
from lianpu.render.curves import express_curves, with_curves
from lianpu.render.files import write_render
from lianpu.render.svg import makeup_svg
from lianpu.rig.express import MakeupRig

_NS = "{http://www.w3.org/2000/svg}"


@pytest.fixture(scope="module")
def bank():
    return AUBank.bundled()


@pytest.fixture(scope="module")
def makeup():
    return lianpu.PatternBank().makeup("guan_yu")


@pytest.fixture(scope="module")
def angry(makeup, bank):
    return express_curves(makeup, presets(bank)["angry"], au_bank=bank)


def path_commands(doc):
    """The command letters of every ``<path>`` of a document."""
    root = ET.fromstring(doc.encode("utf-8"))
    return {c for p in root.iter(f"{_NS}path") for c in p.get("d") if c.isalpha()}


def read_paths(doc):
    """Every ``<path>`` of a document, parsed by the bank's path parser, in order."""
    root = ET.fromstring(doc.encode("utf-8"))
    return [parse_path(p.get("d")) for p in root.iter(f"{_NS}path")]


@pytest.mark.parametrize("precision, atol", [(None, 0.0), (2, 0.005 * np.sqrt(2))])
def test_svg_round_trip_gives_the_cubics_back(angry, precision, atol):
    paths = read_paths(makeup_svg(angry, precision=precision))
    assert len(paths) == len(angry)
    for k, subpaths in enumerate(paths):
        rings = angry.rings(k)
        assert len(subpaths) == len(rings)
        for got, want in zip(subpaths, rings, strict=True):
            assert got.shape == want.shape
            np.testing.assert_allclose(got, want, rtol=0, atol=atol)


def test_cubic_drawing_keeps_the_layout_but_its_points(makeup, bank, angry):
    polylines = MakeupRig(makeup, bank, tol=0.025).drawing(presets(bank)["angry"])
    assert angry.cubic and not polylines.cubic
    lay, poly = angry.layout, polylines.layout
    assert (lay.ids, lay.fills, lay.fill_rules, lay.groups) == (poly.ids, poly.fills,
                                                                poly.fill_rules, poly.groups)
    np.testing.assert_array_equal(lay.shape_rings, poly.shape_rings)
    assert angry.cubics(0.1) is angry  # already cubic
    # Each ring's chain starts and ends at a vertex of its polyline.
    for r in range(len(lay.ring_starts) - 1):
        ring = angry.points[lay.ring_starts[r]:lay.ring_starts[r + 1]].reshape(-1, 4, 2)
        np.testing.assert_array_equal(ring[-1, 3], ring[0, 0])
        assert (polylines.points[poly.ring_starts[r]:poly.ring_starts[r + 1]]
                == ring[0, 0]).all(axis=1).any()


def test_static_svg_writes_cubics_by_default_and_polylines_on_request(makeup, bank):
    drawing = MakeupRig(makeup, bank).drawing(presets(bank)["happy"])
    cubic, poly = makeup_svg(drawing), makeup_svg(drawing, curves="polyline")
    assert "C" in path_commands(cubic) and path_commands(poly) == {"M", "L", "Z"}
    assert len(poly) > 3 * len(cubic)
    # Bank art: cubic as it is, or flattened.
    assert makeup_svg(makeup) == makeup_svg(makeup, curves="cubic")
    flat = read_paths(makeup_svg(makeup, curves="polyline", tol=0.5))
    art = read_paths(makeup_svg(makeup))
    assert sum(len(s) for p in flat for s in p) > sum(len(s) for p in art for s in p)


def test_with_curves_and_the_keywords_refuse_bad_values(makeup, bank):
    drawing = makeup.drawing()
    assert with_curves(drawing, "cubic") is drawing
    with pytest.raises(InputError, match=r"^curves: expected one of 'cubic', 'polyline'"):
        with_curves(drawing, "bezier")
    with pytest.raises(InputError, match=r"^curves: "):
        makeup_svg(makeup, curves="lines")
    with pytest.raises(InputError, match=r"^tol: "):
        express_curves(makeup, "angry", au_bank=bank, tol=0)
    with pytest.raises(InputError, match=r"^tol: "):
        MakeupRig(makeup, bank).drawing(presets(bank)["angry"]).cubics(-1.0)


def test_write_render_svg_curves(tmp_path, angry):
    cubic = write_render(angry, tmp_path / "a.svg")
    poly = write_render(angry, tmp_path / "b.svg", curves="polyline", tol=0.1)
    assert poly.stat().st_size > cubic.stat().st_size
    with pytest.raises(InputError, match=r"^curves: "):
        write_render(angry, tmp_path / "c.svg", curves="spline")
    assert not (tmp_path / "c.svg").exists()


def test_cli_render_curves(tmp_path, capsys):
    out = tmp_path / "a.svg"
    args = ["render", "--makeup", "guan_yu", "--expression", "angry", "-o"]
    assert main([*args, str(out)]) == 0
    assert main([*args, str(tmp_path / "b.svg"), "--curves", "polyline"]) == 0
    cubic, poly = out.read_text(), (tmp_path / "b.svg").read_text()
    assert "C" in path_commands(cubic) and path_commands(poly) == {"M", "L", "Z"}
    assert len(poly) > 3 * len(cubic)
    capsys.readouterr()
    assert main([*args, str(tmp_path / "c.png"), "--curves", "cubic"]) == 2
    err = capsys.readouterr().err
    assert "--curves: applies to .svg output only" in err and "Traceback" not in err
    assert main([*args, str(out)]) == 2  # refuses to replace without --force
    assert main([*args, str(out), "--force", "--curves", "polyline"]) == 0
    assert out.read_text() == poly
