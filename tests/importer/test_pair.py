"""Pairing mirrored shapes: the Hausdorff distance and the closest-first matching."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import lianpu
from lianpu.bank.svgpath import parse_path
from lianpu.importer.pair import DEFAULT_PAIR_TOL, hausdorff, mirror_pairs

BROW = lianpu.PatternBank().pattern("wo_can_mei")


def _mirror(subs, shift=(0.0, 0.0)):
    out = []
    for s in subs:
        m = np.array(s)
        m[..., 0] = 1000.0 - m[..., 0]
        out.append(m + shift)
    return out


@settings(max_examples=25, deadline=None)
@given(st.floats(0, 20), st.floats(0, 20), st.floats(5, 50), st.floats(5, 50))
def test_hausdorff_of_nested_axis_squares(dx, dy, w, h):
    # Two rectangles sharing a corner: the far corners are hypot(dx, dy) apart, the
    # largest distance of a point of either outline from the other (within 0.3).
    a = parse_path(f"M0 0 H{w} V{h} H0 Z")
    b = parse_path(f"M0 0 H{w + dx} V{h + dy} H0 Z")
    assert abs(hausdorff(a, b) - np.hypot(dx, dy)) <= 0.3


def test_a_mirror_image_pairs_at_zero_and_a_shifted_one_at_its_shift():
    right = [list(BROW.subpaths)]
    assert mirror_pairs(right, [_mirror(BROW.subpaths)])[0][:2] == (0, 0)
    assert mirror_pairs(right, [_mirror(BROW.subpaths)])[0][2] < 1e-3  # float32 in OpenCV
    (_, _, d), = mirror_pairs(right, [_mirror(BROW.subpaths, (0.0, 3.0))])
    assert abs(d - 3.0) < 0.3
    assert mirror_pairs(right, [_mirror(BROW.subpaths, (0.0, DEFAULT_PAIR_TOL + 1))]) == []
    assert mirror_pairs(right, [_mirror(BROW.subpaths, (0.0, 6.0))], tol=7.0)


def test_closest_pairs_are_taken_first_and_each_shape_once():
    r = [list(BROW.subpaths), [s + (0.0, 2.0) for s in BROW.subpaths]]
    left = [_mirror(BROW.subpaths, (0.0, 2.0)), _mirror(BROW.subpaths)]
    pairs = sorted(mirror_pairs(r, left)[k][:2] for k in range(2))
    assert pairs == [(0, 1), (1, 0)]


@pytest.mark.parametrize("limit", [0.5, 2.0])
def test_the_limit_stops_early_above_it(limit):
    a = parse_path("M0 0 H10 V10 H0 Z")
    b = parse_path("M0 0 H10 V20 H0 Z")
    assert hausdorff(a, b, limit) > limit
