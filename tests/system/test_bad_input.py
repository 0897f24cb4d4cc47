"""Bad input to the compiled core: every case is a ValueError from lianpu.errors that names
the argument; nothing crashes, hangs or answers wrongly. Float32 and non-contiguous input
are converted, not refused."""

import threading

import numpy as np
import pytest

import lianpu
from lianpu.errors import InputError, LianpuError

LAT = lianpu.Lattice((0, 0, 10, 10), (2, 3))
DP = np.zeros((3, 4, 2))
PTS = np.array([[1.0, 2.0], [5.0, 5.0]])
CUBIC = np.array([[[0, 0], [1, 2], [3, 2], [4, 0]]], float)


def raises(argument, call):
    with pytest.raises(InputError, match=argument) as info:
        call()
    assert isinstance(info.value, ValueError) and isinstance(info.value, LianpuError)
    return str(info.value)


BAD_POINTS = {
    "nan": [[np.nan, 1.0]],
    "inf": [[1.0, np.inf]],
    "three columns": [[1.0, 2.0, 3.0]],
    "flat": [1.0, 2.0],
    "batched": np.zeros((2, 3, 2)),
    "complex": np.array([[1 + 1j, 2]]),
    "strings": [["a", "b"]],
    "objects": np.array([[None, 1]], dtype=object),
    "ragged": [[1.0, 2.0], [3.0]],
    "booleans": np.array([[True, False]]),
    "empty": np.zeros((0, 2)),
}


@pytest.mark.parametrize("case", sorted(BAD_POINTS))
@pytest.mark.parametrize(
    "method",
    [
        lambda p: LAT.deform(p, DP),
        lambda p: LAT.weights_matrix(p),
        lambda p: LAT.jacobian_det(p, DP),
        lambda p: LAT.bind(p),
    ],
    ids=["deform", "weights_matrix", "jacobian_det", "bind"],
)
def test_bad_points(method, case):
    raises("points", lambda: method(BAD_POINTS[case]))


@pytest.mark.parametrize("case", sorted(BAD_POINTS))
def test_bad_targets(case):
    raises("targets", lambda: LAT.invert(BAD_POINTS[case], DP))


def test_nan_message_names_the_row():
    message = raises("points", lambda: LAT.deform([[1, 1], [2, 2], [np.nan, 0]], DP))
    assert "row 2" in message


@pytest.mark.parametrize(
    "dP",
    [np.zeros((3, 3, 2)), np.zeros((4, 3, 2)), np.zeros((3, 4)), np.zeros((2, 2, 3, 4, 2)),
     np.full((3, 4, 2), np.nan), "x"],
    ids=["short", "transposed", "no-xy", "5d", "nan", "string"],
)
def test_bad_displacements(dP):
    raises("dP", lambda: LAT.deform(PTS, dP))
    raises("dP", lambda: LAT.bind(PTS).apply(dP))
    raises("dP", lambda: LAT.inverse_map((8, 8), dP))


def test_batched_dP_only_where_documented():
    raises("dP", lambda: LAT.jacobian_det(PTS, np.zeros((2, 3, 4, 2))))
    raises("dP", lambda: LAT.invert(PTS, np.zeros((2, 3, 4, 2))))


@pytest.mark.parametrize(
    ("box", "degree", "weights", "argument"),
    [
        ((0, 0, 0, 1), (2, 2), None, "box"),
        ((0, 0, 1, -1), (2, 2), None, "box"),
        ((0, 0, np.nan, 1), (2, 2), None, "box"),
        ((0, 0, 1), (2, 2), None, "box"),
        ((0, 0, 1, 1), (0, 2), None, "degree"),
        ((0, 0, 1, 1), (2, 13), None, "degree"),
        ((0, 0, 1, 1), (-1, 2), None, "degree"),
        ((0, 0, 1, 1), (2.5, 2), None, "degree"),
        ((0, 0, 1, 1), (2,), None, "degree"),
        ((0, 0, 1, 1), (1, 1), [[1, 1], [1, 0]], "weights"),
        ((0, 0, 1, 1), (1, 1), [[1, 1], [1, -2]], "weights"),
        ((0, 0, 1, 1), (1, 1), [[1, np.nan], [1, 1]], "weights"),
        ((0, 0, 1, 1), (1, 1), [[1, 1, 1], [1, 1, 1]], "weights"),
    ],
)
def test_bad_lattice(box, degree, weights, argument):
    raises(argument, lambda: lianpu.Lattice(box, degree, weights))


@pytest.mark.parametrize("tol", [0.0, -1.0, np.nan, np.inf, 1e-300])
def test_bad_tolerance(tol):
    raises("tol", lambda: lianpu.flatten_cubics(CUBIC, tol))


@pytest.mark.parametrize(
    "ctrl",
    [np.zeros((1, 3, 2)), np.zeros((4, 2)), np.zeros((0, 4, 2)), np.full((1, 4, 2), np.inf)],
    ids=["three-controls", "flat", "empty", "inf"],
)
def test_bad_control_points(ctrl):
    raises("ctrl", lambda: lianpu.flatten_cubics(ctrl, 0.1))


def test_bad_inverse_map_arguments():
    raises("shape", lambda: LAT.inverse_map((0, 8), DP))
    raises("shape", lambda: LAT.inverse_map((8.5, 8), DP))
    raises("shape", lambda: LAT.inverse_map((8,), DP))
    raises("rect", lambda: LAT.inverse_map((8, 8), DP, rect=(0, 0, 0, 8)))
    raises("tol", lambda: LAT.inverse_map((8, 8), DP, tol=0.0))


def test_bad_accumulate_arguments():
    D = np.zeros((2, 3, 4, 2))
    raises("D", lambda: lianpu.accumulate(np.zeros((3, 4, 2)), [1.0], (1, 1)))
    raises("D", lambda: lianpu.accumulate(np.full((2, 3, 4, 2), np.nan), [1, 0], (1, 1)))
    raises("alpha", lambda: lianpu.accumulate(D, [1.0, 0.5, 0.2], (1, 1)))
    raises("alpha", lambda: lianpu.accumulate(D, [1.0, np.nan], (1, 1)))
    raises("box_size", lambda: lianpu.accumulate(D, [1.0, 0.5], (0, 1)))
    raises("box_size", lambda: lianpu.accumulate(D, [1.0, 0.5], (1, 2, 3)))
    raises("gain", lambda: lianpu.accumulate(D, [1.0, 0.5], (1, 1), gain=np.inf))


def test_bad_rig_arguments():
    raises("aus", lambda: lianpu.Rig(0))
    rig = lianpu.Rig(2)
    bound = LAT.bind(PTS)
    raises("D", lambda: rig.add(bound, np.zeros((3, 3, 4, 2))))
    raises("D", lambda: rig.add(bound, np.full((2, 3, 4, 2), np.nan)))
    rig.add(bound, np.zeros((2, 3, 4, 2)))
    raises("alpha", lambda: rig.evaluate([1.0]))
    raises("alpha", lambda: rig.evaluate([[1.0, 2.0, 3.0]]))


def test_bad_out_arrays():
    good = np.empty((2, 2))
    raises("out", lambda: LAT.deform(PTS, DP, out=np.empty((2, 2), np.float32)))
    raises("out", lambda: LAT.deform(PTS, DP, out=np.empty((3, 2))))
    raises("out", lambda: LAT.deform(PTS, DP, out=np.empty((2, 4))[:, ::2]))
    raises("out", lambda: LAT.deform(PTS, DP, out=[[0, 0], [0, 0]]))
    frozen = good.copy()
    frozen.flags.writeable = False
    raises("out", lambda: LAT.deform(PTS, DP, out=frozen))
    many = np.zeros((4, 2))
    raises("out", lambda: LAT.deform(many[:2], np.zeros((2, 3, 4, 2)), out=many.reshape(2, 2, 2)))


def test_out_is_written_and_returned():
    dP = np.random.default_rng(0).normal(size=(3, 4, 2))
    out = np.empty((2, 2))
    result = LAT.deform(PTS, dP, out=out)
    assert result is out or np.shares_memory(result, out)
    np.testing.assert_array_equal(out, LAT.deform(PTS, dP))
    in_place = PTS.copy()
    LAT.deform(in_place, dP, out=in_place)
    np.testing.assert_array_equal(in_place, out)
    bound_out = np.empty((2, 2))
    LAT.bind(PTS).apply(dP, out=bound_out)
    np.testing.assert_array_equal(bound_out, out)


def test_float32_non_contiguous_and_integer_input_are_converted():
    rng = np.random.default_rng(1)
    dP = rng.normal(size=(3, 4, 2))
    pts = rng.uniform(0, 10, (50, 2))
    expect = LAT.deform(pts, dP)
    wide = np.zeros((50, 4))
    wide[:, ::2] = pts
    assert not wide[:, ::2].flags.c_contiguous
    np.testing.assert_array_equal(LAT.deform(wide[:, ::2], dP), expect)
    np.testing.assert_array_equal(LAT.deform(np.asfortranarray(pts), dP), expect)
    p32 = pts.astype(np.float32)
    np.testing.assert_array_equal(LAT.deform(p32, dP), LAT.deform(p32.astype(float), dP))
    np.testing.assert_array_equal(
        LAT.deform(np.array([[1, 2], [3, 4]]), dP), LAT.deform([[1.0, 2.0], [3.0, 4.0]], dP)
    )
    np.testing.assert_array_equal(LAT.deform(pts.tolist(), dP.tolist()), expect)


def test_threads_share_read_only_inputs_and_agree():
    # The kernels release the GIL: many threads on the same inputs give identical results.
    rng = np.random.default_rng(2)
    lat = lianpu.Lattice((0, 0, 100, 100), (3, 3), rng.uniform(0.5, 2, (4, 4)))
    pts = rng.uniform(-10, 110, (20000, 2))
    dP = rng.normal(size=(4, 4, 2))
    bound = lat.bind(pts)
    expect = lat.deform(pts, dP), bound.apply(dP), lat.jacobian_det(pts[:500], dP)
    results, errors = [], []

    def work():
        try:
            for _ in range(5):
                results.append(
                    (lat.deform(pts, dP), bound.apply(dP), lat.jacobian_det(pts[:500], dP))
                )
        except Exception as e:  # pragma: no cover - reported below
            errors.append(e)

    threads = [threading.Thread(target=work) for _ in range(8)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors and len(results) == 40
    for got in results:
        for a, b in zip(got, expect, strict=True):
            np.testing.assert_array_equal(a, b)
