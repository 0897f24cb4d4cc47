"""Rendering: layered SVG, the reference rasteriser (checked against cairosvg), figures."""

import copy
import dataclasses
import io
import re
import xml.etree.ElementTree as ET

import cairosvg
import cv2
import matplotlib
import numpy as np
import pytest

import lianpu
from lianpu.bank.face import over, under
from lianpu.bank.pattern import Pattern, Shape
from lianpu.bank.patternbank import PatternBank
from lianpu.bank.svgpath import parse_path
from lianpu.errors import InputError
from lianpu.render.files import (
    composite,
    contact_sheet,
    encode_png,
    image_shape,
    layer_coverages,
    makeup_svg,
    pattern_svg,
    plot,
    rasterize_makeup,
    rasterize_pattern,
    shape_coverage,
    write_render,
)
from lianpu.render.labels import cjk_font

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from paths import TESTS

DATA = TESTS / "data" / "bank"
NS = "{http://www.w3.org/2000/svg}"
NCNAME = re.compile(r"[A-Za-z_][A-Za-z0-9_.-]*")


@pytest.fixture(scope="module")
def bank():
    return PatternBank(DATA, bundled=False)


@pytest.fixture(scope="module")
def real():
    return PatternBank()


def all_makeups(bank, real):
    return bank.makeups() + real.makeups()


# -- SVG output --------------------------------------------------------------------------------

def test_makeup_svg_structure(bank):
    m = bank.makeup("test_face")
    root = ET.fromstring(makeup_svg(m, width=300).encode("utf-8"))
    assert root.tag == f"{NS}svg" and root.get("viewBox") == "0 0 1000 1250"
    assert root.get("width") == "300" and root.get("height") == "375"
    assert root.find(f"{NS}title").text == m.title
    groups = root.findall(f"{NS}g")
    assert [g.get("id") for g in groups] == ["face"] + [m.layer_id(i) for i in
                                                        range(len(m.layers))] + ["contour"]
    ids = [g.get("id") for g in groups]
    assert len(set(ids)) == len(ids) and all(NCNAME.fullmatch(i) for i in ids)
    for i, g in enumerate(groups[1:-1]):
        layer = m.layers[i]
        assert g[0].tag == f"{NS}title" and g[0].text == layer.pattern.title
        assert g.get("fill") == m.layer_colour(i)
        assert g.get("data-pattern") == layer.pattern.key
        paths = g.findall(f"{NS}path")
        assert len(paths) == len(layer.pattern.shapes) * (2 if layer.mirror else 1)
        # the geometry round-trips bit for bit
        for path, shape in zip(paths, [s for p in layer.painted for s in p.shapes],
                               strict=True):
            assert path.get("fill-rule") == shape.fill_rule
            for a, b in zip(parse_path(path.get("d")), shape.subpaths, strict=True):
                np.testing.assert_array_equal(a, b)


def test_svg_output_of_every_makeup_is_well_formed(bank, real):
    for m in all_makeups(bank, real):
        root = ET.fromstring(makeup_svg(m).encode("utf-8"))
        face = (len(under(m.canvas)) + len(over(m.canvas))) if m.canvas is not None else 0
        assert len(root.findall(f"{NS}g")) == len(m.layers) + face
        assert m._repr_svg_().lstrip().startswith("<?xml")


def test_pattern_svg(bank):
    p = bank.pattern("test_socket")
    root = ET.fromstring(pattern_svg(p, crop=True, mirror=True).encode("utf-8"))
    assert len(root.iter(f"{NS}path").__next__().get("d")) > 10
    assert root.find(f"{NS}title").text == "腰子眼窝 Kidney eye socket"
    x0, y0, w, h = map(float, root.get("viewBox").split())
    assert x0 < 250 and x0 + w > 750  # both sides in view
    assert "<svg" in p._repr_svg_()


# -- the reference rasteriser --------------------------------------------------------------------

def square(x0, y0, x1, y1, ccw=False):
    pts = np.array([(x0, y0), (x1, y0), (x1, y1), (x0, y1)], float)
    return pts[::-1] if ccw else pts


def test_image_shape():
    assert image_shape(512) == (640, 512) and image_shape(1) == (1, 1)
    with pytest.raises(ValueError):
        image_shape(0)


def test_pixel_aligned_square_is_exact():
    # size 100: 10 units per px; [100, 300] x [200, 400] is px columns 10..29, rows 20..39
    cov = shape_coverage([([square(100, 200, 300, 400)], "nonzero")], 100)
    want = np.zeros(image_shape(100), np.float32)
    want[20:40, 10:30] = 1
    np.testing.assert_array_equal(cov, want)


def test_half_pixel_edges_are_half_covered():
    cov = shape_coverage([([square(105, 200, 305, 400)], "nonzero")], 100)
    assert cov[25, 10] == 0.5 and cov[25, 30] == 0.5 and cov[25, 15] == 1.0


def test_circle_area():
    t = np.linspace(0, 2 * np.pi, 2000, endpoint=False)
    circle = np.stack([500 + 200 * np.cos(t), 600 + 200 * np.sin(t)], axis=1)
    cov = shape_coverage([([circle], "nonzero")], 200)
    area_px = cov.sum() * (1000 / 200) ** 2
    assert abs(area_px - np.pi * 200**2) / (np.pi * 200**2) < 2e-3


def test_fill_rules():
    outer, inner = square(100, 100, 500, 500), square(200, 200, 400, 400)
    inner_opposite = square(200, 200, 400, 400, ccw=True)
    at = image_shape(100)
    centre, ring = (30, 30), (15, 15)  # px of the inner square and of the ring

    def cov(polys, rule):
        c = shape_coverage([(polys, rule)], 100)
        assert c.shape == at
        return c[centre], c[ring]

    assert cov([outer, inner], "nonzero") == (1, 1)  # same winding: 2 -> inside
    assert cov([outer, inner], "evenodd") == (0, 1)
    assert cov([outer, inner_opposite], "nonzero") == (0, 1)  # opposite: 0 -> hole
    assert cov([outer, inner_opposite], "evenodd") == (0, 1)
    # a self-intersecting pentagram: winding 2 in the centre
    k = np.arange(5)
    star = np.stack([500 + 300 * np.sin(4 * np.pi * k / 5),
                     600 - 300 * np.cos(4 * np.pi * k / 5)], axis=1)
    nz = shape_coverage([([star], "nonzero")], 100)
    eo = shape_coverage([([star], "evenodd")], 100)
    assert nz[60, 50] == 1 and eo[60, 50] == 0
    # OpenCV's fillPoly disagrees (it is even-odd), which is why we do not use it
    img = np.zeros(at, np.uint8)
    cv2.fillPoly(img, [np.round(star / 10).astype(np.int32)], 1)
    assert img[60, 50] == 0


def test_union_of_paths():
    a = ([square(100, 100, 300, 300)], "evenodd")
    b = ([square(200, 200, 400, 400)], "evenodd")
    c = shape_coverage([a, b], 100)
    assert c[25, 25] == 1  # overlap of two paths is covered (union, not parity)


def test_deterministic(bank):
    m = bank.makeup("test_face")
    a = rasterize_makeup(m, 160)
    b = rasterize_makeup(m, 160)
    np.testing.assert_array_equal(a, b)


def test_composite_over():
    cov = np.full((2, 2), 0.5, np.float32)
    img = composite([("#ff0000", cov), ("#0000ff", cov)], (2, 2))
    # alpha 0.75; premultiplied red 0.25, blue 0.5 -> straight (1/3, 0, 2/3)
    np.testing.assert_array_equal(img[0, 0], [85, 0, 170, 191])
    opaque = composite([("#0000ff", cov)], (2, 2), background="#ffffff")
    np.testing.assert_array_equal(opaque[0, 0], [128, 128, 255, 255])


def test_rasterize_pattern_view(bank):
    p = bank.pattern("test_pupil")
    x0, y0, x1, y1 = p.bounds
    img = rasterize_pattern(p, 64, view=(x0, y0, x1 - x0, y1 - y0))
    assert img.shape == (64, 64, 4)
    assert img[32, 32, 3] == 255 and img[0, 0, 3] < 128


def test_every_makeup_renders(bank, real, tmp_path):
    for m in all_makeups(bank, real):
        img = rasterize_makeup(m, 96)
        assert img.shape == (120, 96, 4) and img[..., 3].max() == 255
        write_render(m, tmp_path / f"{m.id}.png", size=64)
        write_render(m, tmp_path / f"{m.id}.svg")


# -- an independent renderer agrees with ours ----------------------------------------------

def cairo_coverage(root, layer_id, size, box=None, oversample=4):
    """Coverage of one layer of our SVG by cairo (cairosvg), in the pixels ``box``.

    The document keeps only that group, filled opaque black, and its viewBox is cut to the
    pixel box ``(r0, r1, c0, c1)`` (the whole image by default). It is rendered
    ``oversample`` times larger and area-averaged: at 1x, cairo's own 0.1-px flattening
    tolerance costs it about 1.2 % IoU on the bank's 4-px strokes against a 32x32-sampled
    truth (rsvg-convert, also cairo, is identical); at 4x its error is below 0.5 %, so what
    is measured is our raster, not cairo's.
    """
    rows, cols = image_shape(size)
    r0, r1, c0, c1 = box or (0, rows, 0, cols)
    doc = copy.deepcopy(root)
    for g in doc.findall(f"{NS}g"):
        if g.get("id") != layer_id:
            doc.remove(g)
        else:
            g.set("fill", "#000000")
    unit = 1000 / size
    doc.set("viewBox", f"{c0 * unit} {r0 * unit} {(c1 - c0) * unit} {(r1 - r0) * unit}")
    for attr in ("width", "height"):
        doc.attrib.pop(attr, None)
    k = oversample
    png = cairosvg.svg2png(bytestring=ET.tostring(doc), output_width=(c1 - c0) * k,
                           output_height=(r1 - r0) * k)
    img = cv2.imdecode(np.frombuffer(png, np.uint8), cv2.IMREAD_UNCHANGED)
    alpha = img[..., 3].astype(np.float64) / 255.0
    return alpha.reshape(r1 - r0, k, c1 - c0, k).mean(axis=(1, 3))


def pixel_box(patterns, size, pad=2):
    """Pixel box ``(r0, r1, c0, c1)`` around the exact bounds of patterns."""
    rows, cols = image_shape(size)
    b = [p.bounds for p in patterns]
    s = size / 1000
    c0 = max(0, int(min(x[0] for x in b) * s) - pad)
    r0 = max(0, int(min(x[1] for x in b) * s) - pad)
    c1 = min(cols, int(max(x[2] for x in b) * s) + pad + 1)
    r1 = min(rows, int(max(x[3] for x in b) * s) + pad + 1)
    return r0, r1, c0, c1


def iou(a, b):
    return np.minimum(a, b).sum() / np.maximum(a, b).sum()


@pytest.mark.parametrize("which", ["fixture", "bank"])
def test_cairosvg_matches_our_raster_layer_by_layer(bank, real, which):
    size = 512
    makeups = bank.makeups() if which == "fixture" else real.makeups()
    results = []
    for m in makeups:
        root = ET.fromstring(makeup_svg(m).encode("utf-8"))
        covs = layer_coverages(m, size)
        face = [g[0] for g in under(m.canvas)], [g[0] for g in over(m.canvas)]
        assert [c[0] for c in covs] == face[0] + [m.layer_id(i) for i in
                                                  range(len(m.layers))] + face[1]
        for k, (layer_id, _, ours) in enumerate(covs):
            if layer_id in face[0] or layer_id in face[1]:
                box = None
            else:
                box = pixel_box(m.layers[k - 1].painted, size)
            r0, r1, c0, c1 = box or (0, ours.shape[0], 0, ours.shape[1])
            part = ours[r0:r1, c0:c1]
            outside = ours.copy()
            outside[r0:r1, c0:c1] = 0
            assert not outside.any()  # nothing of ours outside the exact bounds
            theirs = cairo_coverage(root, layer_id, size, box)
            results.append((iou(part, theirs), f"{m.id}/{layer_id}"))
    assert len(results) >= 2
    bad = [r for r in results if r[0] < 0.99]
    assert not bad, f"IoU < 0.99: {sorted(bad)[:10]}"


def test_raster_is_close_to_a_much_finer_one(real):
    m = real.makeups()[0]
    fine = {i: c for i, _, c in layer_coverages(m, 512, ss=32, tol=0.002)}
    for layer_id, _, cov in layer_coverages(m, 512):
        if fine[layer_id].sum() > 0:
            assert iou(cov, fine[layer_id]) >= 0.99, layer_id


def test_cairosvg_matches_the_composite(bank):
    m = bank.makeup("test_face")
    ours = rasterize_makeup(m, 256, background="#ffffff")[..., :3].astype(float)
    png = cairosvg.svg2png(bytestring=makeup_svg(m).encode("utf-8"), output_width=256,
                           output_height=320, background_color="#ffffff")
    theirs = cv2.cvtColor(cv2.imdecode(np.frombuffer(png, np.uint8), cv2.IMREAD_COLOR),
                          cv2.COLOR_BGR2RGB).astype(float)
    assert np.abs(ours - theirs).mean() < 1.0


# -- golden images ----------------------------------------------------------------------------

def test_golden_fixture_makeup(bank, golden):
    golden("fixture_test_face_200", rasterize_makeup(bank.makeup("test_face"), 200))


def test_golden_fixture_patterns(bank, golden, monkeypatch):
    # ASCII labels, so the image does not depend on the fonts of the machine
    monkeypatch.setattr("lianpu.render.labels.cjk_font", lambda: None)
    sheet = contact_sheet(bank.patterns(), cell=64, columns=4)
    assert sheet.shape == (2 * 80, 256, 3)
    golden("fixture_sheet_64", sheet)


def test_sheet_labels_in_chinese_with_an_ascii_fallback(monkeypatch):
    from lianpu.render.labels import cjk_font, draw_label

    def label(text, fallback):
        tile = np.full((200, 160, 3), 141, np.uint8)
        draw_label(tile, text, fallback)
        return tile

    if cjk_font() is None:
        pytest.skip("no CJK font (Debian: fonts-noto-cjk)")
    zh = label("关羽 Guan Yu", "guan_yu")
    monkeypatch.setattr("lianpu.render.labels.cjk_font", lambda: None)
    ascii_ = label("关羽 Guan Yu", "guan_yu")
    for t in (zh, ascii_):
        assert (t[:181] == 141).all()              # only the band at the foot changes
        assert t[181:].max() > 200 and t[181:].min() < 90  # light text on a dark band
    assert np.abs(zh.astype(int) - ascii_).sum() > 1000  # different glyphs
    # the two Chinese characters: ink in the first ~28 px of the band
    assert (zh[183:197, 3:30] > 200).sum() > 20


# -- figures and the sheet -----------------------------------------------------------------------

def test_plot(bank):
    m = bank.makeup("test_face")
    boxes = {c: bank.class_box(c) for c in bank.classes()}
    ax = plot(m, curves=True, control=True, points=0.5, boxes=boxes, size=100)
    # Chinese and English with a CJK font (fonts-noto-cjk, installed for the tests).
    assert ax.get_title() == ("测试 Test face" if cjk_font() else "Test face")
    assert len(ax.patches) == sum(1 + (bank.patterns(class_=c)[0].side == "right")
                                  for c in boxes)
    plt.close(ax.figure)
    fig, axs = plt.subplots(1, 2)
    plot(bank.pattern("test_brow"), axs[0], crop=True, fill=False, curves=True)
    plot(bank.pattern("test_brow"), axs[1], crop=True, points=0.25)
    assert axs[0].get_xlim()[0] < 230 < axs[0].get_xlim()[1] < 500
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    plt.close(fig)
    assert buf.getvalue()[:4] == b"\x89PNG"


def test_contact_sheet(bank, real):
    sheet = contact_sheet(bank.patterns()[:3], bank.makeups(), cell=32, columns=2)
    assert sheet.shape == (2 * 40, 64, 3) and sheet.dtype == np.uint8
    assert encode_png(sheet)[:4] == b"\x89PNG"


@pytest.mark.parametrize("font", ["found", "missing"])
def test_contact_sheet_row_headings(monkeypatch, bank, font):
    from lianpu.render import labels

    if font == "missing":
        monkeypatch.setattr(labels, "cjk_font", lambda: None)  # the ASCII fallback
    elif labels.cjk_font() is None:
        pytest.skip("no CJK font on this machine")
    makeups = bank.makeups() * 3  # 3 tiles, 2 columns: 2 rows, the second half empty
    plain = contact_sheet((), makeups, cell=64, columns=2)
    rows = contact_sheet((), makeups, cell=64, columns=2, row_labels=["关羽\nGuan Yu", "二"])
    band = rows.shape[1] - plain.shape[1]
    assert band >= 2 * labels.label_height(64) and rows.shape[0] == plain.shape[0]
    assert np.array_equal(rows[:, band:], plain)  # the tiles are untouched
    for r in (0, 1):  # each row's heading is drawn on the band beside it
        assert np.ptp(rows[r * 80:(r + 1) * 80, :band].astype(int)) > 100
    both = contact_sheet((), makeups, cell=64, columns=2, row_labels=["关羽\nGuan Yu", "二"],
                         column_labels=["喜 happy", "怒 angry"])
    head = labels.label_height(64)
    assert both.shape == (rows.shape[0] + head, rows.shape[1], 3)
    assert np.ptp(both[:head, :band].astype(int)) < 60  # the corner stays blank
    assert np.ptp(both[:head, band:band + 64].astype(int)) > 100  # the heading over column 0
    with pytest.raises(InputError, match="row_labels: expected at most 2"):
        contact_sheet((), makeups, cell=64, columns=2, row_labels=["a"] * 3)


def test_contact_sheet_view_crops_makeup_tiles(bank):
    m = bank.makeups()[:1]
    sheet = contact_sheet((), m, cell=50, columns=1, view=(100.0, 300.0, 400.0, 200.0))
    assert sheet.shape == (25, 50, 3)
    with pytest.raises(InputError, match="view: applies to makeup tiles only"):
        contact_sheet(bank.patterns()[:1], m, cell=50, view=(0.0, 0.0, 100.0, 100.0))


def test_encode_png_refuses_bad_images():
    with pytest.raises(ValueError, match="uint8"):
        encode_png(np.zeros((4, 4), np.float64))


def test_pattern_with_two_rules_renders():
    sub = parse_path("M100 100 H300 V300 H100 Z M150 150 H250 V250 H150 Z")
    p = Pattern("sq", "forehead", "forehead", "forehead", "centre", "accent", "方", "Square",
                (Shape(tuple(sub), "evenodd"),))
    img = rasterize_pattern(p, 100)
    assert img[20, 20, 3] == 0 and img[12, 12, 3] == 255


@pytest.mark.parametrize("makeup", ["guan_yu", "bao_zheng", "zhang_fei", "sun_wukong"])
def test_golden_classic_makeups(makeup, golden):
    # The bundled bank's makeups as they looked when the bank was accepted (regenerate with
    # LIANPU_REGENERATE_GOLDEN=1 after a deliberate change to the art).
    golden(f"makeup_{makeup}_160", rasterize_makeup(lianpu.PatternBank().makeup(makeup), 160))


def _composite_everywhere(layers, shape, background):
    # "over" on every pixel, the plain formula that composite() restricts to each layer's box.
    from lianpu.bank.palette import parse_hex

    rgb, alpha = np.zeros((*shape, 3)), np.zeros(shape)
    if background is not None:
        rgb[:], alpha[:] = np.array(parse_hex(background)) / 255.0, 1.0
    for colour, cov in layers:
        a = cov.astype(np.float64)
        rgb = np.array(parse_hex(colour)) / 255.0 * a[..., None] + rgb * (1.0 - a[..., None])
        alpha = a + alpha * (1.0 - a)
    with np.errstate(invalid="ignore", divide="ignore"):
        straight = np.where(alpha[..., None] > 0, rgb / alpha[..., None], 0.0)
    return np.dstack([np.clip(np.rint(straight * 255.0), 0, 255),
                      np.clip(np.rint(alpha * 255.0), 0, 255)]).astype(np.uint8)


@pytest.mark.parametrize("background", [None, "#f4efe6"])
def test_composite_over_layer_boxes_is_composite_everywhere_bit_for_bit(background):
    from lianpu.render.raster import composite

    rng = np.random.default_rng(3)
    shape = (40, 32)
    layers = []
    for colour in ("#a12b1f", "#111111", "#ffffff", "#2a5caa", "#000000"):
        cov = np.zeros(shape, np.float32)
        r0, c0 = rng.integers(0, 30, 2)
        cov[r0:r0 + 9, c0:c0 + 7] = rng.random((9, 7))[: shape[0] - r0, : shape[1] - c0]
        cov[cov < 0.3] = 0  # holes and soft edges inside the box
        layers.append((colour, cov))
    layers.append(("#00ff00", np.zeros(shape, np.float32)))  # an empty layer
    assert np.array_equal(composite(layers, shape, background),
                          _composite_everywhere(layers, shape, background))


def test_plot_fit_draws_the_measured_and_the_fitted_field():
    from matplotlib.collections import Collection

    from lianpu.au.fit import fit_fields
    from lianpu.render.plot import plot_fit

    fig, ax = plt.subplots()
    plot_fit("AU12R", ax=ax, every=1)
    quivers = [c for c in ax.collections if isinstance(c, Collection)]
    assert len(quivers) == 2  # measured, fitted
    measured, fitted = quivers
    n = sum(int((np.maximum(np.hypot(*f.measured.T), np.hypot(*f.fitted.T)) > 0.5).sum())
            for f in fit_fields() if f.au == "AU12R")
    assert len(measured.U) == len(fitted.U) == n > 0
    assert ax.get_title().startswith("AU12R: cosine 0.9")
    plt.close(fig)
    with pytest.raises(InputError, match=r"au: expected a fitted AU.*'AU43'"):
        plot_fit("AU43")
    with pytest.raises(InputError, match="every: expected a positive integer"):
        plot_fit("AU12R", every=0)


def test_kernel_layers_are_worked_out_once_per_layout():
    """Frames over one layout share its layers (one dictionary entry, the same read-only
    arrays), a caller's change to the returned list reaches no other caller, and the entry
    goes with the layout."""
    import gc

    from lianpu.render import raster

    rig = lianpu.MakeupRig(PatternBank().makeup("guan_yu"))
    neutral, angry = rig.drawing(lianpu.preset("neutral")), rig.drawing(lianpu.preset("angry"))
    assert neutral.layout is angry.layout
    layers, offsets = raster.kernel_layers(neutral)
    layers.append(("extra", "#000000", 1.0))
    again, offsets_again = raster.kernel_layers(angry)
    assert again == layers[:-1] and offsets_again is offsets
    with pytest.raises(ValueError, match="read-only"):
        offsets[0] = 1
    # A layout of its own (the rig's lives in the rig cache), dropped after use.
    own = dataclasses.replace(angry, layout=copy.copy(angry.layout))
    raster.kernel_layers(own)
    held = len(raster._PAINT)
    del own
    gc.collect()
    assert len(raster._PAINT) == held - 1
