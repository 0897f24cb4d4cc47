"""The face canvas of the bundled bank: a real head (ICT FaceKit), its hairline and ears,
and the head's contour drawn by every renderer."""

import xml.etree.ElementTree as ET

import cv2
import numpy as np
import pytest

import lianpu
from lianpu import flatten_cubics
from lianpu.bank.face import CONTOUR_WIDTH, DEFAULT_CONTOUR, DEFAULT_HAIR, contour, over, under
from lianpu.bank.palette import parse_hex
from lianpu.render.raster import rasterize_makeup
from lianpu.render.svg import makeup_svg

NS = "{http://www.w3.org/2000/svg}"


@pytest.fixture(scope="module")
def bank():
    return lianpu.PatternBank()


@pytest.fixture(scope="module")
def canvas(bank):
    return bank.canvas


def polygon(subpaths, tol=0.25):
    return np.concatenate([flatten_cubics(np.ascontiguousarray(s), tol)[0] for s in subpaths])


def inside(poly, pts):
    """Signed distance of each point from the polygon, positive inside."""
    p = poly.astype(np.float32)
    return np.array([cv2.pointPolygonTest(p, (float(x), float(y)), True) for x, y in pts])


def half_width(poly, y):
    """The outline's half-width (500 - leftmost X) on the row Y = y."""
    xs = []
    for a, b in zip(poly, np.roll(poly, -1, axis=0), strict=True):
        if (a[1] - y) * (b[1] - y) <= 0 and a[1] != b[1]:
            xs.append(a[0] + (y - a[1]) / (b[1] - a[1]) * (b[0] - a[0]))
    return 500 - min(xs)


def test_outline_is_symmetric_about_the_midline(canvas):
    (sub,) = canvas.outline
    pts = sub.reshape(-1, 2)
    mirrored = np.c_[1000 - pts[:, 0], pts[:, 1]]
    # every control point has its mirror image among the control points
    d = np.hypot(*(mirrored[:, None, :] - pts[None, :, :]).transpose(2, 0, 1)).min(axis=1)
    assert d.max() < 0.06
    poly = polygon(canvas.outline)
    assert np.abs(inside(poly, np.c_[1000 - poly[:, 0], poly[:, 1]][::7])).max() < 0.5


def test_every_landmark_is_on_or_inside_the_outline(canvas):
    poly = polygon(canvas.outline)
    d = inside(poly, list(canvas.landmarks.values()))
    bad = [k for k, v in zip(canvas.landmarks, d, strict=True) if v < -1.0]
    assert not bad, bad


def test_the_eye_line_and_chin_frame_is_kept(canvas):
    lm = canvas.landmarks
    assert lm["eye_centre_r"][1] == 625 and lm["chin"] == (500.0, 1242.0)
    poly = polygon(canvas.outline)
    assert poly[:, 1].max() == pytest.approx(1242, abs=1)  # the chin is the lowest point
    assert poly[:, 1].min() == pytest.approx(lm["crown_top"][1], abs=1)
    assert 0 <= poly[:, 0].min() and poly[:, 0].max() <= 1000


def test_ears_stick_out_at_brow_to_nose_height(canvas):
    lm = canvas.landmarks
    poly = polygon(canvas.outline)
    top, outer, bottom = lm["ear_top_r"], lm["ear_outer_r"], lm["ear_bottom_r"]
    # from the natural brow (Y 512, level with the ear top) down to the nose
    assert abs(top[1] - lm["brow_inner_r"][1]) < 40
    assert lm["eye_centre_r"][1] < bottom[1] < lm["subnasale"][1]
    assert top[1] < outer[1] < bottom[1]
    # the ear is wider than the head just above and just below it
    ear = half_width(poly, outer[1])
    assert ear > half_width(poly, top[1] - 20) + 40
    assert ear > half_width(poly, bottom[1] + 20) + 60


def test_the_jaw_narrows_to_the_chin(canvas):
    lm = canvas.landmarks
    poly = polygon(canvas.outline)
    rows = np.linspace(lm["ear_bottom_r"][1] + 15, 1238, 40)
    widths = [half_width(poly, y) for y in rows]
    assert all(a >= b - 0.5 for a, b in zip(widths, widths[1:], strict=False))
    assert widths[-1] < 0.2 * widths[0]
    # and the head is widest across the temples and ears, not at the crown (the old egg)
    assert half_width(poly, 150) < half_width(poly, 450)


def test_the_hair_ends_at_a_hairline_across_the_forehead(canvas):
    lm = canvas.landmarks
    assert canvas.hair
    head, hair = polygon(canvas.outline), polygon(canvas.hair)
    assert inside(head, hair[::5]).min() > -2.0  # the hair is on the head
    centre = hair[np.abs(hair[:, 0] - 500) < 1]
    assert centre[:, 1].max() == pytest.approx(lm["hairline"][1], abs=1.5)
    assert 100 <= lm["hairline"][1] <= 320
    # the hairline runs across the forehead, above the painted brows, to the temples
    assert hair[:, 1].max() < lm["brow_tip_painted_r"][1]
    t = lm["hairline_temple_r"]
    assert t[0] < lm["brow_outer_r"][0] and t[1] > lm["hairline"][1] + 100
    # the forehead (印堂 and just below the hairline) is not hair
    assert inside(hair, [lm["yin_tang"], (500, lm["hairline"][1] + 10)]).max() < 0


def test_fields_stay_inside_the_painted_face(bank):
    face = polygon(bank.pattern("field/field/zheng_lian").shapes[0].subpaths)
    head = polygon(bank.canvas.outline)
    assert inside(head, face[::3]).min() > -1.5  # two fits of one silhouette
    for p in bank.patterns(class_="field"):
        pts = polygon([s for sh in p.shapes for s in sh.subpaths])
        # at most under the inner half of the head's contour, which covers the edge
        assert inside(face, pts[::3]).min() > -CONTOUR_WIDTH / 2 - 0.5, p.key


def test_contour_is_a_ring_on_the_outline(canvas):
    ring = contour(tuple(canvas.outline))
    assert ring.fill_rule == "evenodd" and len(ring.subpaths) == 2
    poly = polygon(canvas.outline)
    outer, inner = (polygon([s]) for s in ring.subpaths)
    assert inside(poly, outer[::11]).max() < 0 < inside(poly, inner[::11]).min()
    assert np.abs(inside(poly, outer[::11]) + CONTOUR_WIDTH / 2).max() < 0.6


def test_contour_and_hair_in_svg_and_raster(bank):
    m = bank.makeup("cao_cao")  # a white face
    root = ET.fromstring(makeup_svg(m).encode("utf-8"))
    ids = [g.get("id") for g in root.findall(f"{NS}g")]
    assert ids[0] == "face" and ids[-2:] == ["hair", "contour"]
    g = root.findall(f"{NS}g")[-1]
    assert g.get("fill") == DEFAULT_CONTOUR and g.find(f"{NS}path").get("fill-rule") == "evenodd"
    assert [x[0] for x in under(m.canvas, m.skin)] == ["face"]
    assert [x[0] for x in over(m.canvas)] == ["hair", "contour"]
    img = rasterize_makeup(m, 500, background="#ffffff")[..., :3].astype(int)  # 0.5 px/unit
    dark = np.array(parse_hex(DEFAULT_CONTOUR))
    assert np.abs(img[620, 250] - dark).max() < 40      # the chin's contour, (500, 1240)
    assert img[600, 250].min() > 200                     # white face just inside
    assert img[624, 250].min() > 200                     # white paper just outside
    hair = np.array(parse_hex(DEFAULT_HAIR))
    assert np.abs(img[20, 250] - hair).max() < 3        # the crown is hair
    assert img[150, 250].min() > 200                    # the forehead is painted white
