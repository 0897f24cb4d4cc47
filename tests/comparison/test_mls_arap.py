"""Moving least squares and ARAP warps: the paper's formulas, exact reproduction, no flips."""

import math

import cv2
import numpy as np
import pytest
from scipy.spatial import Delaunay

import lianpu
from lianpu.au.expression import Expression, presets
from lianpu.cli.main import main
from lianpu.comparison.arap import ArapMesh
from lianpu.comparison.bitmap import Scene, _arap_mesh, _frame_corners, _landmark_pixels
from lianpu.comparison.mls import MLS_KINDS, mls_backward_map, mls_deform
from lianpu.comparison.sweep import read_csv

SHAPE = (50, 40)  # rows, cols of the small maps


def _handles(seed, n=40, scale=60.0):
    return np.random.default_rng(seed).uniform(-10, scale, (n, 2))


def _grid(shape):
    rows, cols = shape
    gx, gy = np.meshgrid(np.arange(cols, dtype=float), np.arange(rows, dtype=float))
    return gx, gy


def _rotation(theta):
    c, s = math.cos(theta), math.sin(theta)
    return np.array([[c, -s], [s, c]])


# -- an independent, per-point evaluation of the paper's formulas ---------------------------
def _perp(u):
    """The paper's perpendicular, (x, y)^perp = (-y, x)."""
    return np.array([-u[1], u[0]])


def _mls_direct(v, p, q, kind):
    """Schaefer, McPhail & Warren (2006), Eqs. 5-8, one point at a time, row vectors."""
    w = np.array([1.0 / np.dot(pi - v, pi - v) for pi in p])
    p_star = sum(wi * pi for wi, pi in zip(w, p, strict=True)) / w.sum()
    q_star = sum(wi * qi for wi, qi in zip(w, q, strict=True)) / w.sum()
    ph, qh = p - p_star, q - q_star
    if kind == "affine":  # Eq. 5
        P = sum(wi * np.outer(a, a) for wi, a in zip(w, ph, strict=True))
        Q = sum(wi * np.outer(a, b) for wi, a, b in zip(w, ph, qh, strict=True))
        return (v - p_star) @ np.linalg.inv(P) @ Q + q_star
    d = v - p_star
    A = [wi * np.array([a, -_perp(a)]) @ np.array([d, -_perp(d)]).T
         for wi, a in zip(w, ph, strict=True)]  # the paper's A_i, 2 x 2
    f = sum(b @ Ai for b, Ai in zip(qh, A, strict=True))
    if kind == "similarity":  # Eq. 7
        mu = sum(wi * np.dot(a, a) for wi, a in zip(w, ph, strict=True))
        return f / mu + q_star
    # Eq. 8: the rigid map keeps the length of v - p*.
    return np.linalg.norm(d) * f / np.linalg.norm(f) + q_star


@pytest.mark.parametrize("kind", MLS_KINDS)
def test_mls_agrees_with_the_papers_formulas_point_by_point(kind):
    rng = np.random.default_rng(7)
    p = _handles(1, n=30)
    q = p + rng.normal(0, 4, p.shape)
    v = rng.uniform(-15, 65, (300, 2))
    want = np.array([_mls_direct(x, p, q, kind) for x in v])
    assert np.abs(mls_deform(v, p, q, kind) - want).max() < 1e-9


@pytest.mark.parametrize("kind", MLS_KINDS)
def test_mls_interpolates_the_handles(kind):
    rng = np.random.default_rng(3)
    p = _handles(2)
    q = p + rng.normal(0, 5, p.shape)
    assert np.abs(mls_deform(p, p, q, kind) - q).max() < 1e-9
    # ... and tends to them: a point 1e-7 px away lands within a few 1e-7 px.
    near = p + 1e-7 * rng.normal(size=p.shape)
    assert np.abs(mls_deform(near, p, q, kind) - q).max() < 1e-5


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("kind, family", [
    ("affine", "affine"), ("affine", "similarity"), ("similarity", "similarity"),
    ("similarity", "rigid"), ("rigid", "rigid")])
def test_mls_reproduces_its_family_at_every_pixel(kind, family, seed):
    rng = np.random.default_rng(seed)
    if family == "affine":
        A = rng.normal(size=(2, 2)) + 2 * np.eye(2)
    else:
        A = _rotation(rng.uniform(-3, 3)) * (rng.uniform(0.5, 2) if family == "similarity"
                                             else 1.0)
    t = rng.uniform(-20, 20, 2)
    p = _handles(seed + 10)
    mx, my = mls_backward_map(SHAPE, p, p @ A.T + t, kind)
    gx, gy = _grid(SHAPE)
    want = np.stack([gx, gy], -1) @ A.T + t
    assert np.abs(np.stack([mx, my], -1) - want).max() < 1e-9


def test_mls_families_differ():
    """The reproduction tests can fail: the narrower families do not follow a wider map."""
    p = _handles(5)
    v = np.random.default_rng(5).uniform(0, 50, (100, 2))
    shear = np.array([[1.0, 0.6], [0.0, 1.0]])
    assert np.abs(mls_deform(v, p, p @ shear.T, "similarity") - v @ shear.T).max() > 1.0
    assert np.abs(mls_deform(v, p, 1.5 * p, "rigid") - 1.5 * v).max() > 1.0


@pytest.mark.parametrize("kind", MLS_KINDS)
def test_mls_of_unmoved_handles_is_the_identity(kind):
    p = _handles(4)
    mx, my = mls_backward_map(SHAPE, p, p, kind)
    gx, gy = _grid(SHAPE)
    assert np.abs(mx - gx).max() < 1e-9 and np.abs(my - gy).max() < 1e-9


def test_mls_memory_chunks_do_not_change_the_result(monkeypatch):
    import lianpu.comparison.mls as mls

    rng = np.random.default_rng(8)
    p, v = _handles(8), rng.uniform(0, 50, (1000, 2))
    q = p + rng.normal(0, 3, p.shape)
    whole = mls_deform(v, p, q, "rigid")
    monkeypatch.setattr(mls, "CHUNK_ELEMENTS", 7 * len(p))
    assert np.abs(mls_deform(v, p, q, "rigid") - whole).max() < 1e-12


@pytest.mark.parametrize("call, message", [
    (lambda: mls_deform([(0, 0)], [(0, 0), (1, 0), (0, 1)], [(0, 0)] * 3, "shear"),
     "kind: expected one of"),
    (lambda: mls_deform([(0, 0)], [(0, 0), (1, 0)], [(0, 0)] * 3), "targets: expected one per"),
    (lambda: mls_deform([(0, 0)], [(0, 0), (0, 0), (1, 1)], [(0, 0)] * 3), "distinct"),
    (lambda: mls_deform([(0, 0)], [(0, 0), (1, 1), (2, 2)], [(0, 0)] * 3, "affine"),
     "three handles not on one line"),
    (lambda: mls_deform([(0, 0, 0)], [(0, 0), (1, 1)], [(0, 0)] * 2), "points: expected an"),
    (lambda: mls_deform([(0, 0)], [(0, np.nan), (1, 1)], [(0, 0)] * 2), "handles: expected fin"),
    (lambda: mls_deform([(0, 0)], [(0, 0), (1, 1)], [(0, 0)] * 2, alpha=0), "alpha"),
    (lambda: ArapMesh([(0, 0)], 1.0), "at least two"),
    (lambda: ArapMesh([(0, 0), (1, 1)], -1.0), "spacing: expected a positive"),
    (lambda: ArapMesh([(0, 0), (5, 5)], 1.0, box=(0, 0, 4, 4)), "box: expected"),
    (lambda: ArapMesh([(0, 0), (5, 5)], 1.0, box=(9, 9, 0, 0)), "box: expected"),
    (lambda: ArapMesh([(0, 0), (5, 5)], 1.0, box=(0, 0, 9)), "box: expected"),
    (lambda: ArapMesh([(0, 0), (5, 0)], 1.0), "spanning an area"),
    (lambda: ArapMesh([(0, 0), (5, 5)], 1.0).deform([(0, 0)]), "moved: expected one target"),
])
def test_bad_input_is_named(call, message):
    with pytest.raises(lianpu.InputError, match=message):
        call()


# -- ARAP --------------------------------------------------------------------------------------
def _arap_direct(mesh, moved):
    """Igarashi, Moscovich & Hughes (2005), both steps, dense, one triangle at a time."""
    r, tris, H = mesh.vertices, mesh.triangles, mesh.handle_count
    V = len(r)
    R90 = np.array([[0.0, -1.0], [1.0, 0.0]])
    rows = []
    for t in tris:
        for k in range(3):
            i0, i1, i2 = t[k], t[(k + 1) % 3], t[(k + 2) % 3]
            e = r[i1] - r[i0]
            x, y = np.linalg.solve(np.column_stack([e, R90 @ e]), r[i2] - r[i0])
            # v2 - (v0 + x (v1 - v0) + y R90 (v1 - v0)) as a 2 x 2V matrix.
            M = np.zeros((2, 2 * V))
            M[:, 2 * i2:2 * i2 + 2] += np.eye(2)
            M[:, 2 * i0:2 * i0 + 2] -= (1 - x) * np.eye(2) - y * R90
            M[:, 2 * i1:2 * i1 + 2] -= x * np.eye(2) + y * R90
            rows.append(M)
    A = np.vstack(rows)
    q = np.asarray(moved, float).ravel()
    u = np.linalg.lstsq(A[:, 2 * H:], -A[:, :2 * H] @ q, rcond=None)[0]
    inter = np.concatenate([q, u]).reshape(-1, 2)
    edges, wanted = [], []
    for t in tris:
        # Fit: the similarity (a, b) with rest @ [[a, b], [-b, a]] + c closest to inter.
        P, Q = r[t] - r[t].mean(0), inter[t] - inter[t].mean(0)
        a = np.sum(P * Q) / np.sum(P * P)
        b = np.sum(P[:, 0] * Q[:, 1] - P[:, 1] * Q[:, 0]) / np.sum(P * P)
        rot = np.array([[a, -b], [b, a]]) / math.hypot(a, b)
        for k in range(3):
            i, j = t[k], t[(k + 1) % 3]
            row = np.zeros(V)
            row[i], row[j] = -1.0, 1.0
            edges.append(row)
            wanted.append(rot @ (r[j] - r[i]))
    D, want = np.array(edges), np.array(wanted)
    free = np.linalg.lstsq(D[:, H:], want - D[:, :H] @ q.reshape(-1, 2), rcond=None)[0]
    return np.concatenate([q.reshape(-1, 2), free])


def test_arap_agrees_with_a_dense_evaluation_of_the_paper():
    rng = np.random.default_rng(11)
    handles = rng.uniform(0, 40, (8, 2))
    mesh = ArapMesh(handles, 8.0, box=(-2, -2, 42, 42))
    assert len(mesh.vertices) > 2 * len(handles)
    moved = handles + rng.normal(0, 3, handles.shape)
    assert np.abs(mesh.deform(moved) - _arap_direct(mesh, moved)).max() < 1e-9


def test_arap_mesh_is_a_valid_triangulation_of_its_box():
    handles = _handles(12, n=25)
    mesh = ArapMesh(handles, 6.0)
    assert np.array_equal(mesh.vertices[:25], handles)
    assert np.all(mesh.signed_areas(mesh.vertices) > 0)
    lo, hi = handles.min(0), handles.max(0)
    assert math.isclose(mesh.signed_areas(mesh.vertices).sum() / 2, np.prod(hi - lo))
    # No free vertex but the box's corners crowds a handle.
    free = mesh.vertices[25:]
    corner = np.all((free == lo) | (free == hi), axis=1)
    assert corner.sum() == 4
    d = np.linalg.norm(free[~corner, None] - handles[None], axis=2)
    assert d.min() >= 6.0


def test_arap_moves_rigidly_with_a_rigid_motion_of_every_handle():
    handles = _handles(13, n=20, scale=45)  # the frame free: the box is the handles' own
    mesh = ArapMesh(handles, 5.0)
    R, t = _rotation(0.4), np.array([6.0, -4.0])
    moved = handles @ R.T + t
    deformed = mesh.deform(moved)
    assert np.abs(deformed - (mesh.vertices @ R.T + t)).max() < 1e-9
    mx, my = mesh.backward_map(SHAPE, moved)
    gx, gy = _grid(SHAPE)
    src = (np.stack([gx, gy], -1) - t) @ R  # the inverse motion
    lo, hi = handles.min(0), handles.max(0)
    inside = np.all((src > lo + 1e-6) & (src < hi - 1e-6), axis=-1)
    outside = np.any((src < lo - 1e-6) | (src > hi + 1e-6), axis=-1)
    assert inside.sum() > 500 and outside.sum() > 100
    got = np.stack([mx, my], -1)
    assert np.abs(got - src)[inside].max() < 1e-9
    assert np.array_equal(mx[outside], gx[outside]) and np.array_equal(my[outside], gy[outside])


def test_arap_of_unmoved_handles_is_the_identity():
    handles = _handles(14)
    mesh = ArapMesh(handles, 4.0, box=(-12, -12, 62, 62))
    assert np.abs(mesh.deform(handles) - mesh.vertices).max() < 1e-9
    mx, my = mesh.backward_map(SHAPE, handles)
    gx, gy = _grid(SHAPE)
    assert np.abs(mx - gx).max() < 1e-9 and np.abs(my - gy).max() < 1e-9


def test_arap_follows_the_handles_and_keeps_triangles_rigid():
    handles = np.array([(0.0, 0.0), (60.0, 0.0), (0.0, 40.0), (60.0, 40.0), (30.0, 20.0)])
    mesh = ArapMesh(handles, 5.0)
    moved = handles.copy()
    moved[4] += (6.0, 3.0)
    deformed = mesh.deform(moved)
    assert np.array_equal(deformed[:5], moved)
    assert np.all(mesh.signed_areas(deformed) > 0)
    # The free vertices follow, none beyond the handle.
    shift = np.linalg.norm(deformed[5:] - mesh.vertices[5:], axis=1)
    assert np.median(shift) > 1.0 and shift.max() < np.hypot(6.0, 3.0)


# -- inside lianpu compare ---------------------------------------------------------------------
@pytest.fixture(scope="module")
def au_bank():
    return lianpu.AUBank()


@pytest.fixture(scope="module")
def scene(au_bank):
    return Scene(lianpu.PatternBank().makeup("guan_yu"), 64, au_bank=au_bank)


@pytest.mark.parametrize("method", ["mls_affine", "mls_similarity", "mls_rigid", "arap"])
def test_neutral_expression_is_the_raster_bit_for_bit_with_nearest(scene, method):
    if method == "arap":
        src, dst = _landmark_pixels(scene, Expression(), _frame_corners(scene.shape))
        mx, my = _arap_mesh(scene, src).backward_map(scene.shape, dst)
    else:
        src, dst = _landmark_pixels(scene, Expression())
        mx, my = mls_backward_map(scene.shape, dst, src, method[4:])
    out = cv2.remap(scene.image, mx.astype(np.float32), my.astype(np.float32),
                    cv2.INTER_NEAREST, borderMode=cv2.BORDER_REPLICATE)
    assert np.array_equal(out, scene.image)


def test_warps_use_the_landmarks_of_tps(scene, au_bank):
    """The landmark pixels move as the expression says: MLS puts each one on its target."""
    e = presets(au_bank)["surprise"]
    src, dst = _landmark_pixels(scene, e)
    assert np.abs(src - dst).max() > 0.5
    assert np.abs(mls_deform(dst, dst, src, "rigid") - src).max() < 1e-9
    src, dst = _landmark_pixels(scene, e, _frame_corners(scene.shape))
    deformed = _arap_mesh(scene, src).deform(dst)
    assert np.array_equal(deformed[:len(dst)], dst)


def _signed_areas(points, triangles):
    v = points[triangles]
    e1, e2 = v[:, 1] - v[:, 0], v[:, 2] - v[:, 0]
    return e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]


@pytest.mark.parametrize("makeup", ["guan_yu", "cao_cao", "sun_wukong"])
def test_arap_folds_only_where_the_landmarks_themselves_cross(au_bank, makeup):
    """No flipped triangle, except beside handles that the expression moves across each
    other (so that the handles' own triangulation flips: any interpolating warp folds)."""
    scene = Scene(lianpu.PatternBank().makeup(makeup), 128, au_bank=au_bank)
    clean = 0
    for name, expression in presets(au_bank).items():
        src, dst = _landmark_pixels(scene, expression.at(1.0), _frame_corners(scene.shape))
        mesh = _arap_mesh(scene, src)
        handle_tris = Delaunay(src).simplices
        crossed = handle_tris[_signed_areas(src, handle_tris) * _signed_areas(dst, handle_tris)
                              <= 0]
        flipped = mesh.triangles[mesh.signed_areas(mesh.deform(dst)) <= 0]
        assert np.all(np.isin(flipped, crossed).any(axis=1)), name
        clean += len(crossed) == 0
        if len(crossed) == 0:
            assert len(flipped) == 0, name
    assert clean >= 2  # neutral, contempt and more: the test is not empty


def test_cli_compare_mls_rigid_and_arap(tmp_path, capsys):
    argv = ["compare", "--makeup", "guan_yu", "--expression", "angry", "--intensity", "1",
            "--method", "mls_rigid,arap", "--resolution", "128", "--zoom", "1", "--out",
            str(tmp_path), "--jobs", "1", "--no-figures"]
    assert main(argv) == 0
    assert "2 rows" in capsys.readouterr().out
    rows = read_csv(tmp_path / "compare.csv")
    assert [r["method"] for r in rows] == ["mls_rigid", "arap"]
    for r in rows:
        assert math.isfinite(r["psnr"]) and 14 < r["psnr"] < 60
        assert 0 < r["ssim"] < 1
