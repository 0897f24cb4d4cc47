"""Placing a drawing on the face canvas: by the face outline, or by landmarks."""

import numpy as np
import pytest

import lianpu
from editor_drawing import SCALE, SHIFT, editor_drawing
from lianpu.errors import InputError
from lianpu.importer.place import (
    GRID,
    GRID_DECIMALS,
    Placement,
    face_placement,
    face_shape,
    landmark_placement,
)

BANK = lianpu.PatternBank()
CANVAS = BANK.canvas


def test_the_bank_drawing_is_placed_by_its_face_with_the_identity():
    d = BANK.makeup("cao_cao").drawing()
    k, labelled = face_shape(d)
    assert labelled and d.shapes[k].group == "face"
    p = face_placement(d, CANVAS)
    np.testing.assert_array_equal(p.matrix, np.eye(2))
    np.testing.assert_allclose(p.offset, [0.0, 0.0], rtol=0, atol=1e-12)


def test_a_moved_and_scaled_drawing_is_put_back():
    d = editor_drawing(BANK.makeup("cao_cao"))
    p = face_placement(d, CANVAS)
    pts = np.array([[0.0, 0.0], [500.0, 625.0], [1000.0, 1250.0]])
    np.testing.assert_allclose(p.apply(pts * SCALE + SHIFT), pts, atol=1e-9)


def test_without_a_face_label_the_largest_shape_places():
    d = editor_drawing(BANK.makeup("guan_yu"))
    shapes = [lianpu.FilledShape(s.id, "", "g" if s.group == "face" else s.group, s.fill,
                                 1.0, s.fill_rule, subpaths=s.subpaths)
              for s in d.shapes if s.group not in ("hair", "contour")]
    k, labelled = face_shape(lianpu.Drawing.from_shapes(shapes))
    assert not labelled and shapes[k].id == "face.0"  # the head is the largest


@pytest.mark.parametrize("angle", [0.0, 0.3, -1.1])
def test_landmarks_recover_a_similarity(angle):
    names = ["eye_centre_r", "eye_centre_l", "chin", "nose_tip"]
    c, s = np.cos(angle), np.sin(angle)
    A = 1.7 * np.array([[c, -s], [s, c]])
    t = np.array([-30.0, 12.5])
    dst = np.array([CANVAS.landmarks[n] for n in names])
    src = (dst - t) @ np.linalg.inv(A).T
    p = landmark_placement(dict(zip(names, map(tuple, src), strict=True)), CANVAS)
    np.testing.assert_allclose(p.matrix, A, atol=1e-10)
    np.testing.assert_allclose(p.offset, t, atol=1e-8)
    assert p.residual < 1e-8 and abs(p.scale - 1.7) < 1e-12


def test_landmark_residual_is_the_rms_misfit():
    names = ["eye_centre_r", "eye_centre_l", "chin"]
    src = {n: CANVAS.landmarks[n] for n in names}
    src["chin"] = (src["chin"][0] + 30.0, src["chin"][1])  # one point off by 30 units
    p = landmark_placement(src, CANVAS)
    fitted = np.array(list(src.values())) @ p.matrix.T + p.offset  # off the grid
    dst = np.array([CANVAS.landmarks[n] for n in names])
    rms = np.sqrt(np.mean(np.sum((fitted - dst) ** 2, axis=1)))
    assert abs(p.residual - rms) < 1e-12 and 0 < p.residual < 30


def test_placed_points_lie_on_the_grid_and_bank_decimals_come_back_exactly():
    # A bank coordinate (one decimal) sent to page units and placed back is the same float.
    bank = np.array([[503.3, 196.0], [507.7, 215.9], [0.1, 1249.9]])
    scale, shift = 0.37, np.array([120.0, -40.0])
    page = bank * scale + shift
    p = Placement(np.eye(2) / scale, -shift / scale, "test")
    exact = page @ p.matrix.T + p.offset
    assert np.abs(exact - bank).max() > 0  # the transform alone leaves ulps behind
    np.testing.assert_array_equal(p.apply(page), bank)
    rng = np.random.default_rng(3)
    x = rng.uniform(-2000, 2000, (1000, 2))
    placed = p.apply(x)
    assert np.abs(placed - (x @ p.matrix.T + p.offset)).max() <= GRID / 2 * (1 + 1e-6)
    np.testing.assert_array_equal(np.round(placed, GRID_DECIMALS), placed)


def test_bad_landmarks_are_refused():
    with pytest.raises(InputError, match="landmarks.eye: not a canvas landmark"):
        landmark_placement({"eye": (0, 0), "chin": (1, 1)}, CANVAS)
    with pytest.raises(InputError, match="at least two landmarks"):
        landmark_placement({"chin": (1, 1)}, CANVAS)
    with pytest.raises(InputError, match="distinct points"):
        landmark_placement({"chin": (1, 1), "nose_tip": (1, 1)}, CANVAS)
