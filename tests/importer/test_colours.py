"""Fills to palette names: CIELAB against published values, ΔE*ab, custom colours."""

import numpy as np
import pytest

import lianpu
from lianpu.bank.palette import Colour
from lianpu.importer.colours import delta_e, lab, match_colours

# sRGB (D65) -> CIELAB, from Lindbloom's calculator (brucelindbloom.com), 4 decimals.
KNOWN = {
    "#ff0000": (53.2408, 80.0925, 67.2032),
    "#00ff00": (87.7347, -86.1827, 83.1793),
    "#0000ff": (32.2970, 79.1875, -107.8602),
    "#808080": (53.5850, 0.0, 0.0),
    "#000000": (0.0, 0.0, 0.0),
}


@pytest.mark.parametrize("hex_colour", KNOWN)
def test_lab_matches_published_values(hex_colour):
    np.testing.assert_allclose(lab(hex_colour), KNOWN[hex_colour], atol=2e-3)


def test_delta_e_is_the_euclidean_lab_distance():
    assert delta_e("#ff0000", "#ff0000") == 0.0
    expected = np.linalg.norm(np.subtract(KNOWN["#ff0000"], KNOWN["#0000ff"]))
    assert abs(delta_e("#ff0000", "#0000ff") - expected) < 5e-3
    assert delta_e("#102030", "#a0b0c0") == delta_e("#a0b0c0", "#102030")


def test_every_palette_colour_matches_itself_and_near_ones_match_it():
    palette = lianpu.PatternBank().palette
    matches = match_colours([c.hex for c in palette.values()], palette)
    for c in palette.values():
        m = matches[c.hex]
        assert m.distance == 0 and palette[m.name].hex == c.hex and m.custom is None
    # One step off in blue is within ΔE 6 of the same colour.
    zhu = palette["zhu_hong"].hex
    near = zhu[:5] + f"{int(zhu[5:], 16) + 1:02x}"
    m = match_colours([near], palette)[near]
    assert m.name == "zhu_hong" and 0 < m.distance < 1


def test_far_colours_become_custom_entries():
    pal = {"mo_hei": Colour("mo_hei", "#171515", "墨黑", "ink black")}
    m = match_colours(["#3366FF", "#3366ff"], pal)
    assert list(m) == ["#3366ff"]
    c = m["#3366ff"].custom
    assert c is not None and c.name == "custom_3366ff" and c.hex == "#3366ff" and c.zh
    assert match_colours(["#3366ff"], pal, max_distance=1000)["#3366ff"].name == "mo_hei"
