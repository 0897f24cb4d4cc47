"""The bad-input matrix: every public entry point, fed what users really feed it.

Each case names an entry point (a function, class or command), the input in words, and
the outcome: an error of the documented type (a :class:`lianpu.errors.LianpuError`) whose
message contains a fragment naming what was wrong, an exit status and message for a
command (never a traceback), or a correct answer. ``tests/BAD_INPUT.md`` is generated from
:data:`CASES` (``LIANPU_REGENERATE_BAD_INPUT=1 pytest tests/system/test_reliability_inputs.py``,
or ``python tests/system/test_reliability_inputs.py``), and a test keeps it current.

Cases marked *known* are bugs in files this suite's authors may not change (the C++ core,
the command line, the expression modules); they are strict xfails that pass once fixed.
Cases that may crash the interpreter or exhaust memory run in a child process.
"""

from __future__ import annotations

import contextlib
import dataclasses
import io
import os
import re
import shutil
import subprocess
import sys
import textwrap
from collections.abc import Callable
from pathlib import Path
from typing import Any
from unittest import mock

import numpy as np
import pytest

import lianpu
from lianpu import errors
from lianpu._util.toml import read_toml
from lianpu.animate import read_keyframes
from lianpu.au.aubank import AUBank, au_bank_path
from lianpu.au.channel_map import load_channel_map, smooth, to_expressions
from lianpu.au.expression import Expression, parse_expression, presets
from lianpu.au.lattices import load_lattices
from lianpu.au.tracks import read_au_file, read_openface, read_pyfeat
from lianpu.bank.canvas import load_canvas
from lianpu.bank.palette import load_palette
from lianpu.bank.patternbank import PatternBank
from lianpu.bank.svgfile import MAX_BYTES, parse_pattern_svg, read_pattern_svg
from lianpu.bank.svgpath import arc_to_cubics, parse_path
from lianpu.cli.main import main
from lianpu.errors import (
    AUBankError,
    AUDataError,
    InputError,
    LianpuError,
    PatternError,
    SvgError,
    WriteError,
)
from lianpu.render.files import write_render
from lianpu.render.raster import rasterize_makeup, shape_coverage
from lianpu.rig.express import MakeupRig, express

if __name__ == "__main__":  # run as a script: the shared helpers of tests/ on the path
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from paths import TESTS

HERE = TESTS
TABLE = HERE / "BAD_INPUT.md"
BANK = HERE / "data" / "bank"
REGENERATE = os.environ.get("LIANPU_REGENERATE_BAD_INPUT") == "1"


@dataclasses.dataclass(frozen=True)
class Case:
    """One row of the matrix."""

    group: str
    id: str
    entry: str  # the public function, class or command
    given: str  # the input, in words
    expect: Any  # an exception class, an exit status (int), or None for an answer
    fragment: str  # in the message (command: in stderr or stdout); for answers, what holds
    run: Callable[[Path], Any]
    check: Callable[[Any], None] | None = None
    known: str = ""  # a bug reported to the owner of the file: a strict xfail until fixed


CASES: list[Case] = []
_GROUP = [""]


def group(name: str) -> None:
    _GROUP[0] = name


def case(id: str, entry: str, given: str, expect: Any, fragment: str,
         run: Callable[[Path], Any], check: Callable[[Any], None] | None = None,
         known: str = "") -> None:
    assert all(c.id != id for c in CASES), id
    CASES.append(Case(_GROUP[0], id, entry, given, expect, fragment, run, check, known))


# -- helpers --------------------------------------------------------------------------------

def write(tmp: Path, name: str, data: bytes | str) -> Path:
    path = tmp / name
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(data.encode("utf-8") if isinstance(data, str) else data)
    return path


def edit(path: Path, old: str, new: str) -> Path:
    text = path.read_text(encoding="utf-8")
    assert old in text, f"{path.name}: {old!r} not found"
    path.write_text(text.replace(old, new, 1), encoding="utf-8")
    return path


def folder_at(path: Path) -> Path:
    """A folder where a file is expected."""
    path.mkdir()
    return path


def cli(*args: str) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            status = main(list(args))
        except SystemExit as e:  # argparse refusing an option value
            status = e.code
    return status, out.getvalue(), err.getvalue()


def au_copy(tmp: Path) -> Path:
    folder = tmp / "au_bank"
    if not folder.exists():
        shutil.copytree(au_bank_path(), folder, ignore=shutil.ignore_patterns("authoring"))
    return folder


def bank_copy(tmp: Path) -> Path:
    folder = tmp / "bank"
    if not folder.exists():
        shutil.copytree(BANK, folder)
    return folder


# Runs a case in a child: for inputs that abort the interpreter or exhaust memory (the
# child has 2 GB of address space). Re-raises the child's lianpu error here; anything else
# (a crash, another exception, an answer) is an AssertionError.
CHILD = textwrap.dedent("""
    import resource, sys
    resource.setrlimit(resource.RLIMIT_AS, (2 << 30, 2 << 30))
    import numpy as np, lianpu
    try:
        result = eval(sys.argv[1])
    except lianpu.LianpuError as e:
        print(f"raised {type(e).__name__}: {e}")
    except BaseException as e:
        print(f"other {type(e).__name__}: {e}")
    else:
        print(f"answered {getattr(result, 'shape', type(result).__name__)}")
""")


def isolated(expression: str) -> Callable[[Path], Any]:
    def run(tmp: Path) -> Any:
        r = subprocess.run([sys.executable, "-c", CHILD, expression], capture_output=True,
                           text=True, timeout=120)
        last = r.stdout.strip().splitlines()[-1] if r.stdout.strip() else ""
        if r.returncode == 0 and last.startswith("raised "):
            name, _, message = last[len("raised "):].partition(": ")
            raise getattr(errors, name)(message)
        raise AssertionError(f"child exit {r.returncode}: {last or r.stderr.strip()[-400:]}")
    return run


def svg(body: str | None = None, attrs: dict | None = None, title: str = "直眉 Straight brow",
        prolog: str = "") -> str:
    a = {"viewBox": "0 0 1000 1250", "data-id": "test_brow", "data-class": "brow",
         "data-region": "brow", "data-layer": "brow", "data-side": "right",
         "data-role": "black", "data-name-zh": "直眉", "data-name-en": "Straight brow",
         **(attrs or {})}
    attr = " ".join(f'{k}="{v}"' for k, v in a.items())
    body = PATH if body is None else body
    return (f'{prolog}<svg xmlns="http://www.w3.org/2000/svg" {attr}><title>{title}</title>'
            f"{body}</svg>")


PATH = '<path d="M230 505 C280 470 380 460 455 470 C470 480 470 500 455 508 Z"/>'
BOMB = ('<?xml version="1.0"?><!DOCTYPE svg [<!ENTITY a "aaaaaaaaaa">'
        + "".join(f'<!ENTITY {chr(98 + k)} "{("&" + chr(97 + k) + ";") * 10}">'
                  for k in range(8)) + "]>")
EXTERNAL = '<?xml version="1.0"?><!DOCTYPE svg [<!ENTITY x SYSTEM "file:///etc/passwd">]>'
ARC_BOMB = "M300 600 " + "a1e16 1e16 0 1 1 1 1 " * 80 + "Z"


def _named(data: bytes | str, stem: str) -> bytes:
    # A bank file's data-id is its file name; give it the one it is saved under.
    data = data.encode("utf-8") if isinstance(data, str) else data
    return data.replace(b'data-id="test_brow"', f'data-id="{stem}"'.encode())


def read_svg(tmp: Path, data: bytes | str) -> Any:
    return read_pattern_svg(write(tmp, "test_brow.svg", data))


# -- the compiled kernels -------------------------------------------------------------------
group("kernels")

RNG = np.random.default_rng(0)
LAT = lianpu.Lattice((0, 0, 10, 10), (2, 3))
DP = RNG.normal(0, 0.5, (3, 4, 2))
PTS = np.array([[1.0, 2.0], [5.0, 5.0]])
CUBIC = np.array([[[0, 0], [1, 2], [3, 2], [4, 0]]], float)
D = RNG.normal(0, 0.01, (2, 3, 4, 2))
ALPHA = np.array([0.5, 0.2])
BOUND = LAT.bind(PTS)


def _rig(D=D) -> lianpu.Rig:
    r = lianpu.Rig(2)
    r.add(BOUND, D)
    return r


RIG = _rig()
# (entry, argument) -> (a good value, the call with a value in its place)
ARGS: dict[tuple[str, str], tuple[np.ndarray, Callable]] = {
    ("Lattice", "box"): (np.array([0.0, 0, 10, 10]), lambda v: lianpu.Lattice(v, (2, 3))),
    ("Lattice", "weights"): (np.ones((3, 4)), lambda v: lianpu.Lattice((0, 0, 10, 10), (2, 3), v)),
    ("Lattice.deform", "points"): (PTS, lambda v: LAT.deform(v, DP)),
    ("Lattice.deform", "dP"): (DP, lambda v: LAT.deform(PTS, v)),
    ("Lattice.weights_matrix", "points"): (PTS, lambda v: LAT.weights_matrix(v)),
    ("Lattice.jacobian_det", "points"): (PTS, lambda v: LAT.jacobian_det(v, DP)),
    ("Lattice.jacobian_det", "dP"): (DP, lambda v: LAT.jacobian_det(PTS, v)),
    ("Lattice.invert", "targets"): (PTS, lambda v: LAT.invert(v, DP)),
    ("Lattice.invert", "dP"): (DP, lambda v: LAT.invert(PTS, v)),
    ("Lattice.inverse_map", "dP"): (DP, lambda v: LAT.inverse_map((8, 8), v)),
    ("Lattice.inverse_map", "rect"): (np.array([0.0, 0, 10, 10]),
                                      lambda v: LAT.inverse_map((8, 8), DP, rect=v)),
    ("Lattice.bind", "points"): (PTS, lambda v: LAT.bind(v)),
    ("BoundPoints.apply", "dP"): (DP, lambda v: BOUND.apply(v)),
    ("flatten_cubics", "ctrl"): (CUBIC, lambda v: lianpu.flatten_cubics(v, 0.1)),
    ("accumulate", "D"): (D, lambda v: lianpu.accumulate(v, ALPHA, (10, 10))),
    ("accumulate", "alpha"): (ALPHA, lambda v: lianpu.accumulate(D, v, (10, 10))),
    ("accumulate", "box_size"): (np.array([10.0, 10]), lambda v: lianpu.accumulate(D, ALPHA, v)),
    ("Rig.add", "D"): (D, lambda v: _rig().add(BOUND, v)),
    ("Rig.evaluate", "alpha"): (ALPHA, lambda v: RIG.evaluate(v)),
}


def _nan(g):
    v = np.array(g, float)
    v.flat[-1] = np.nan
    return v


def _inf(g):
    v = np.array(g, float)
    v.flat[0] = -np.inf
    return v


KINDS: dict[str, tuple[str, Callable]] = {
    "nan": ("a NaN", _nan),
    "inf": ("an -inf", _inf),
    "shape": ("one column too many", lambda g: np.concatenate([g, g[..., :1]], axis=-1)),
    "complex": ("complex dtype", lambda g: g.astype(complex)),
    "strings": ("strings", lambda g: np.full(g.shape, "x")),
    "booleans": ("booleans", lambda g: g > 0),
    "none": ("None", lambda g: None),
    "empty": ("empty (no rows)", lambda g: g[:0]),
}
OPTIONAL = {("Lattice", "weights"), ("Lattice.inverse_map", "rect")}  # None: the default
for (entry, arg), (good, call) in ARGS.items():
    for kind, (words, make) in KINDS.items():
        if kind == "none" and (entry, arg) in OPTIONAL:
            continue
        fragment = f"{arg}: expected"
        if (entry, arg, kind) == ("accumulate", "D", "empty"):
            fragment = "alpha: expected shape (0,)"  # zero actions, two intensities
        if entry == "Rig.evaluate" and kind in ("nan", "inf"):
            bad = "np.nan" if kind == "nan" else "-np.inf"
            case(f"{entry}-{arg}-{kind}", entry, f"{arg}: {words}", InputError, fragment,
                 isolated("(lambda r: (r.add(lianpu.Lattice((0,0,10,10),(2,3)).bind([[1.,2]]),"
                          f" np.zeros((2,3,4,2))), r.evaluate([0.5, {bad}])))(lianpu.Rig(2))"))
            continue
        case(f"{entry}-{arg}-{kind}", entry, f"{arg}: {words}", InputError, fragment,
             lambda tmp, call=call, make=make, good=good: call(make(good)))

case("deform-zero-frames", "Lattice.deform", "dP of shape (0, l+1, m+1, 2)", InputError,
     "dP: expected at least one frame",
     isolated("lianpu.Lattice((0,0,10,10),(2,3)).deform([[1.,2]], np.zeros((0,3,4,2)))"))
case("apply-zero-frames", "BoundPoints.apply", "dP of shape (0, l+1, m+1, 2)", InputError,
     "dP: expected at least one frame",
     isolated("lianpu.Lattice((0,0,10,10),(2,3)).bind([[1.,2]]).apply(np.zeros((0,3,4,2)))"))
case("accumulate-zero-frames", "accumulate", "alpha of shape (0, A)", InputError,
     "alpha: expected at least one frame",
     isolated("lianpu.accumulate(np.ones((2,3,4,2)), np.zeros((0,2)), (1,1))"))
case("rig-zero-frames", "Rig.evaluate", "alpha of shape (0, A)", InputError,
     "alpha: expected at least one frame",
     isolated("(lambda r: (r.add(lianpu.Lattice((0,0,10,10),(2,3)).bind([[1.,2]]), "
              "np.ones((2,3,4,2))), r.evaluate(np.zeros((0,2)))))(lianpu.Rig(2))"))

# A strided view too large to copy as float64 (1.6 TB here): the copy raises MemoryError,
# which must reach the caller, naming the argument, instead of a null array crashing.
HUGE_VIEW = "np.broadcast_to({}, (10**11,) + np.shape({}))"
for id, entry, arg, call in [
        ("deform-points-huge-view", "Lattice.deform", "points",
         "lianpu.Lattice((0,0,1,1),(1,1)).deform({}, np.zeros((2,2,2)))"),
        ("deform-dP-huge-view", "Lattice.deform", "dP",
         "lianpu.Lattice((0,0,1,1),(1,1)).deform([[.5,.5]], {})"),
        ("bind-points-huge-view", "Lattice.bind", "points",
         "lianpu.Lattice((0,0,1,1),(1,1)).bind({})"),
        ("flatten-ctrl-huge-view", "flatten_cubics", "ctrl", "lianpu.flatten_cubics({})"),
        ("accumulate-alpha-huge-view", "accumulate", "alpha",
         "lianpu.accumulate(np.ones((2,2,2,2)), {}, (1,1))"),
        ("rig-alpha-huge-view", "Rig.evaluate", "alpha",
         "(lambda r: (r.add(lianpu.Lattice((0,0,1,1),(1,1)).bind([[.5,.5]]), "
         "np.zeros((2,2,2,2))), r.evaluate({})))(lianpu.Rig(2))")]:
    good = {"points": "[.5,.5]", "dP": "np.zeros((2,2,2))", "ctrl": "np.zeros((4,2))",
            "alpha": "[.5,.5]"}[arg]
    case(id, entry, f"{arg}: a broadcast view of 10**11 rows (too large to copy)", InputError,
         f"{arg}: expected an array that can be copied as float64",
         isolated(call.format(HUGE_VIEW.format(good, good))))
case("rig-add-after-evaluate", "Rig.add", "a class added after the first evaluate", InputError,
     "Rig.add: this Rig is frozen", lambda tmp: (lambda r: (r.evaluate(ALPHA),
                                                          r.add(BOUND, D)))(_rig()))

case("lattice-degree-0", "Lattice", "degree (0, 2)", InputError, "degree: expected",
     lambda tmp: lianpu.Lattice((0, 0, 1, 1), (0, 2)))
case("lattice-degree-13", "Lattice", "degree (2, 13), above the largest", InputError,
     "degree: expected", lambda tmp: lianpu.Lattice((0, 0, 1, 1), (2, 13)))
case("lattice-degree-huge", "Lattice", "degree (2**70, 2)", InputError, "degree: expected",
     lambda tmp: lianpu.Lattice((0, 0, 1, 1), (2**70, 2)))
case("lattice-degree-fraction", "Lattice", "degree (2.5, 2)", InputError, "degree: expected",
     lambda tmp: lianpu.Lattice((0, 0, 1, 1), (2.5, 2)))
case("lattice-box-overflow", "Lattice", "box (-1.7e308, 0, 1.7e308, 1): width overflows to inf",
     InputError, "box: expected",
     lambda tmp: lianpu.Lattice((-1.7e308, 0, 1.7e308, 1), (2, 2)))
case("inverse-map-shape-huge", "Lattice.inverse_map", "shape (10**6, 10**6)", InputError,
     "shape: expected", lambda tmp: LAT.inverse_map((10**6, 10**6), DP))
case("inverse-map-shape-negative", "Lattice.inverse_map", "shape (-1, 8)", InputError,
     "shape: expected", lambda tmp: LAT.inverse_map((-1, 8), DP))
case("inverse-map-tol-nan", "Lattice.inverse_map", "tol NaN", InputError, "tol: expected",
     lambda tmp: LAT.inverse_map((8, 8), DP, tol=np.nan))
case("inverse-map-tol-str", "Lattice.inverse_map", "tol 'x'", InputError, "tol: expected",
     lambda tmp: LAT.inverse_map((8, 8), DP, tol="x"))
case("inverse-map-shape-1e300", "Lattice.inverse_map", "shape (1e300, 8)", InputError,
     "shape: expected", lambda tmp: LAT.inverse_map((1e300, 8), DP))
case("lattice-degree-nan", "Lattice", "degree (NaN, 2)", InputError, "degree: expected",
     lambda tmp: lianpu.Lattice((0, 0, 1, 1), (np.nan, 2)))


def _same_status_as_invert(result) -> None:
    (mx, my, status), expect = result
    assert np.array_equal(np.asarray(status), expect), (np.asarray(status), expect)


def _far_translation(tmp):
    lat = lianpu.Lattice((0, 0, 4, 4), (2, 2))
    dP = np.full((3, 3, 2), 1e10)  # every control point far away: nothing maps inside
    centres = np.array([[c + 0.5, r + 0.5] for r in range(4) for c in range(4)])
    return (lat.inverse_map((4, 4), dP, return_status=True),
            np.asarray(lat.invert(centres, dP)[1]).reshape(4, 4))


case("inverse-map-far", "Lattice.inverse_map", "dP of 1e10 (the box moved far away)", None,
     "the same statuses as Lattice.invert (NONE inside the box)", _far_translation,
     check=_same_status_as_invert)
HUGE_CUBIC = np.array([[[0, 0], [1e200, 1e200], [-1e200, 1e200], [1e200, 0]]])


def _flattened_as_at_any_scale(result) -> None:
    # Flattening is scale-invariant under powers of two: the same points, exactly.
    (points, _, t), (small, _, small_t) = result
    assert np.isfinite(points).all()
    assert np.array_equal(points, small * 2.0**600) and np.array_equal(t, small_t)


case("flatten-huge-coordinates", "flatten_cubics", "control points of 1e200, tol 1e192", None,
     "the points of the same curve scaled by 2**-600, scaled back (bit for bit)",
     lambda tmp: (lianpu.flatten_cubics(HUGE_CUBIC, 1e192),
                  lianpu.flatten_cubics(HUGE_CUBIC / 2.0**600, 1e192 / 2.0**600)),
     check=_flattened_as_at_any_scale)
case("flatten-tol-tiny", "flatten_cubics", "tol 1e-300", InputError, "tol: expected",
     lambda tmp: lianpu.flatten_cubics(CUBIC, 1e-300))
# Numbers in messages as Python's repr writes them, not 0.000001 for both.
case("flatten-tol-digits", "flatten_cubics",
     "tol 1e-6, just below the least for coordinates of 1000, 1e-9 * 1000", InputError,
     "tol: expected at least 1.0000000000000002e-06 (1e-9 of the largest coordinate), got 1e-06",
     lambda tmp: lianpu.flatten_cubics(CUBIC * 250, 1e-6))
case("flatten-tol-str", "flatten_cubics", "tol 'x'", InputError, "tol: expected",
     lambda tmp: lianpu.flatten_cubics(CUBIC, "x"))
case("accumulate-gain-none", "accumulate", "gain None", InputError, "gain: expected",
     lambda tmp: lianpu.accumulate(D, ALPHA, (10, 10), gain=None))
case("rig-aus-fraction", "Rig", "aus 2.5", InputError, "aus: expected",
     lambda tmp: lianpu.Rig(2.5))
case("accumulate-overflow", "accumulate", "D of 1e308 twice: the sum overflows", InputError,
     "D: expected", lambda tmp: lianpu.accumulate(np.full((2, 3, 4, 2), 1e308), [1, 1], (1, 1)))
case("deform-far-points", "Lattice.deform", "points at 1e300, far outside the box", None,
     "unchanged (outside points do not move)",
     lambda tmp: (LAT.deform([[1e300, 1e300], [-1e300, 5]], DP), [[1e300, 1e300], [-1e300, 5]]),
     check=lambda r: np.testing.assert_array_equal(*r))
case("rig-evaluate-3d", "Rig.evaluate", "alpha of shape (2, 2, 2)", InputError,
     "alpha: expected", lambda tmp: RIG.evaluate(np.zeros((2, 2, 2))))
case("rig-aus-0", "Rig", "aus 0", InputError, "aus: expected", lambda tmp: lianpu.Rig(0))
case("deform-out-readonly", "Lattice.deform", "out read-only", InputError, "out: expected",
     lambda tmp: LAT.deform(PTS, DP, out=_frozen_out()))


def _frozen_out() -> np.ndarray:
    out = np.zeros((2, 2))
    out.flags.writeable = False
    return out


# -- SVG path data --------------------------------------------------------------------------
group("SVG path data")


def _cubics_check(expect_segments: int | None = None):
    def check(subpaths) -> None:
        assert subpaths and all(np.isfinite(s).all() for s in subpaths)
        if expect_segments is not None:
            assert sum(len(s) for s in subpaths) == expect_segments
    return check


PATH_CASES = [
    ("not-a-string", "path data None", None, "expected a string"),
    ("garbage", "'hello'", "hello", "character 0: expected a moveto"),
    ("no-moveto", "'L10 10'", "L10 10", "expected a moveto"),
    ("missing-number", "'M10' (y missing)", "M10", "expected a number (y of M)"),
    ("open", "an open sub-path 'M0 0 L10 0 L10 10'", "M0 0 L10 0 L10 10", "Z or z to close"),
    ("unknown-command", "'M0 0 B1 1 Z'", "M0 0 B1 1 Z", "expected a command letter"),
    ("bad-flag", "arc flag 2", "M0 0 A5 5 0 2 1 10 0 Z", "large-arc-flag of A (0 or 1)"),
    ("number-inf", "'1e999'", "M0 0 L1e999 0 Z", "(a finite number)"),
    ("number-nan", "'nan'", "M0 0 Lnan 0 Z", "expected a number"),
    ("overflow", "relative moves adding up past 1.8e308", "M1e308 0 l1e308 0 l0 1 Z",
     "coordinates that stay finite"),
    ("arc-huge-radius", "an arc of radius 1e308", "M0 0 A1e308 1e308 0 0 1 10 0 Z",
     "an arc that can be approximated"),
    ("arc-overflow", "arc radii 1e-300 over a 1e10 chord (the radii overflow when scaled up)",
     "M0 0 A1e-300 1e-300 0 0 1 1e10 0 Z", "overflow double precision"),
    ("arc-bomb", "80 arcs of radius 1e16 (1500 segments each)", ARC_BOMB,
     "at most 100000 cubic segments"),
    ("trailing-comma", "'M0 0 L1 1, Z'", "M0 0 L1 1, Z", "a number after ','"),
]
for id_, words, d, fragment in PATH_CASES:
    case(f"path-{id_}", "parse_path", words, SvgError, fragment,
         lambda tmp, d=d: parse_path(d))
case("path-arcs", "parse_path", "arcs 'A50 50 0 0 1 100 0' and 'a30 20 45 1 0 -40 40'", None,
     "cubics within arc_tol", lambda tmp: parse_path("M0 0 A50 50 0 0 1 100 0 a30 20 45 1 0 "
                                                     "-40 40 Z"), check=_cubics_check())
case("path-gigantic", "parse_path", "coordinates of 1e300 (finite)", None,
     "finite cubics, as written", lambda tmp: parse_path("M0 0 L1e300 0 L0 1e300 Z"),
     check=_cubics_check(3))
case("path-arc-tol-0", "parse_path", "arc_tol 0 with an arc", SvgError, "tol: expected",
     lambda tmp: parse_path("M0 0 A5 5 0 0 1 10 0 Z", arc_tol=0))
case("arc-tol-nan", "arc_to_cubics", "tol NaN", InputError, "tol: expected",
     lambda tmp: arc_to_cubics((0, 0), 1, 1, 0, False, True, (1, 1), np.nan))

# -- SVG files ------------------------------------------------------------------------------
group("SVG files")

SVG_CASES = [
    ("not-xml", "a truncated document '<svg'", b"<svg", "not well-formed XML"),
    ("binary", "random bytes", bytes(range(256)) * 4, "not well-formed XML"),
    ("empty", "an empty file", b"", "not well-formed XML: no element found"),
    ("external-entity", "an external entity (SYSTEM file:///etc/passwd)",
     svg(title="&x;", prolog=EXTERNAL), "DOCTYPE: not allowed"),
    ("entity-bomb", "an entity-expansion bomb (10^9 'a')", svg(title="&i;", prolog=BOMB),
     "DOCTYPE: not allowed"),
    ("parameter-entity", "a parameter entity",
     '<!DOCTYPE svg [<!ENTITY % p SYSTEM "http://example.com/x.dtd"> %p;]>' + svg(),
     "DOCTYPE: not allowed"),
    ("undefined-entity", "an undefined entity &foo;", svg(title="&foo;"), "undefined entity"),
    ("deep", "40 nested elements", svg(body="<desc>" + "<a>" * 40 + "</a>" * 40 + "</desc>"),
     "too deep: expected at most 32"),
    ("very-deep", "100 000 nested groups", svg(body="<g>" * 100_000 + "</g>" * 100_000),
     "too deep"),
    ("xinclude", "an XInclude of /etc/passwd",
     svg(body='<xi:include xmlns:xi="http://www.w3.org/2001/XInclude" href="/etc/passwd"/>'),
     "<include> #2: element not allowed"),
    ("missing-d", "a <path> without d", svg(body="<path/>"), "d: missing or empty"),
    ("empty-d", "d=''", svg(body='<path d=""/>'), "d: missing or empty"),
    ("moveto-only", "d='M300 600' (nothing drawn)", svg(body='<path d="M300 600"/>'),
     "expected at least one sub-path with area"),
    ("bad-d", "d with a syntax error", svg(body='<path d="M300 600 L"/>'),
     "<path> #1: d: character 10: expected a number (x of L), got the end"),
    ("polygon", "a <polygon>", svg(body='<polygon points="0,0 1,1 1,0"/>'),
     "element not allowed"),
    ("group", "a <g> around the path", svg(body=f"<g>{PATH}</g>"), "element not allowed"),
    ("use", "a <use> of another file", svg(body='<use href="other.svg#p"/>'),
     "element not allowed"),
    ("transform", "transform='scale(2)' on the path",
     svg(body='<path transform="scale(2)" d="M230 505 L300 505 L300 600 Z"/>'),
     "attribute 'transform': not allowed (no transforms)"),
    ("root-transform", "transform on <svg>", svg(attrs={"transform": "rotate(3)"}),
     "attribute 'transform': not allowed"),
    ("style", "style='fill:red'", svg(body=PATH.replace("<path", '<path style="fill:red"')),
     "attribute 'style': not allowed"),
    ("xlink", "an xlink:href on the path", svg(body=PATH.replace(
        "<path", '<path xmlns:xlink="http://www.w3.org/1999/xlink" xlink:href="file:///x"')),
     "xlink}href': not allowed"),
    ("gigantic", "coordinates of 1e300",
     svg(body='<path d="M230 505 L1e300 505 L300 600 Z"/>'),
     "geometry: expected inside the canvas"),
    ("overflow", "relative moves past 1.8e308",
     svg(body='<path d="M1e308 0 l1e308 0 l0 1 Z"/>'), "coordinates that stay finite"),
    ("arc-bomb", "arcs of radius 1e16 making 100 000+ segments",
     svg(body=f'<path d="{ARC_BOMB}"/>' * 2), "at most"),
    ("nan-arc", "an arc whose radii overflow",
     svg(body='<path d="M230 505 A1e-300 1e-300 0 0 1 1e10 505 Z"/>'),
     "overflow double precision"),
    ("unknown-encoding", "encoding='x-nonsense' declared",
     svg(prolog='<?xml version="1.0" encoding="x-nonsense"?>'),
     "encoding 'x-nonsense': expected UTF-8"),
    ("multibyte-encoding", "encoding='shift_jis' declared",
     svg(prolog='<?xml version="1.0" encoding="shift_jis"?>'), "encoding 'shift_jis'"),
    ("latin1-undeclared", "Latin-1 bytes without a declaration",
     svg(title="直眉 Straight brow é").encode("utf-8").replace("é".encode(), b"\xe9"),
     "is not UTF-8: save the file as UTF-8"),
    ("wrong-root", "root <html>", b'<html xmlns="http://www.w3.org/2000/svg"/>',
     "root element: expected <svg>"),
    ("no-namespace", "<svg> without the SVG namespace", svg().replace(
        ' xmlns="http://www.w3.org/2000/svg"', ""), "without a namespace"),
    ("viewbox", "viewBox '0 0 1000 nan'", svg(attrs={"viewBox": "0 0 1000 nan"}),
     "viewBox: expected \"0 0 1000 1250\""),
    ("unknown-class", "data-class='eyebrow'", svg(attrs={"data-class": "eyebrow"}),
     "data-class: expected one of"),
    ("missing-title", "no <title>", svg().replace("<title>直眉 Straight brow</title>", ""),
     "<title>: missing"),
]
for id_, words, data, fragment in SVG_CASES:
    case(f"svg-{id_}", "read_pattern_svg", words, SvgError, fragment,
         lambda tmp, data=data: read_svg(tmp, data))
case("svg-too-large", "read_pattern_svg", f"a file of {MAX_BYTES + 1} bytes", SvgError,
     f"too large: expected at most {MAX_BYTES} bytes",
     lambda tmp: read_svg(tmp, svg() + " " * MAX_BYTES))
case("svg-missing-file", "read_pattern_svg", "a file that does not exist", SvgError,
     "cannot be read", lambda tmp: read_pattern_svg(tmp / "nope.svg"))
case("svg-folder", "read_pattern_svg", "a folder instead of a file", SvgError,
     "cannot be read", lambda tmp: read_pattern_svg(tmp))
case("svg-not-bytes", "parse_pattern_svg", "the number 5", SvgError,
     "expected the document as bytes or str", lambda tmp: parse_pattern_svg(5))
case("svg-arcs", "read_pattern_svg", "a path of arcs", None, "a pattern of cubics",
     lambda tmp: read_svg(tmp, svg(body='<path d="M230 505 A60 40 0 0 1 350 505 '
                                        'A60 30 0 0 1 230 505 Z"/>')),
     check=lambda p: (len(p.cubics) >= 4) or pytest.fail("no cubics"))
case("svg-utf16", "read_pattern_svg", "UTF-16 with a byte-order mark", None,
     "the pattern, as in UTF-8", lambda tmp: read_svg(tmp, svg().encode("utf-16")),
     check=lambda p: (p.title == "直眉 Straight brow") or pytest.fail(p.title))
case("svg-latin1-declared", "read_pattern_svg", "Latin-1 bytes, declared ISO-8859-1", None,
     "the pattern, its names decoded", lambda tmp: read_svg(tmp, svg(
         attrs={"data-name-zh": "x", "data-name-en": "Straight brow é"},
         title="x Straight brow é",
         prolog='<?xml version="1.0" encoding="ISO-8859-1"?>').encode("latin-1")),
     check=lambda p: (p.name_en == "Straight brow é") or pytest.fail(p.name_en))
case("svg-utf16-no-bom", "read_pattern_svg", "UTF-16 without a byte-order mark", None,
     "the pattern (expat detects UTF-16 from '<')",
     lambda tmp: read_svg(tmp, svg().encode("utf-16-le")),
     check=lambda p: (p.title == "直眉 Straight brow") or pytest.fail(p.title))
case("svg-bank-folder", "PatternBank.check", "a user folder of broken SVGs", None,
     "one error per broken file, naming it; the good ones still load",
     lambda tmp: _broken_folder(tmp), check=lambda r: _check_broken_report(*r))


BROKEN = {"brow/brow/not_xml.svg": b"<svg",
          "brow/brow/bomb.svg": svg(title="&i;", prolog=BOMB),
          "brow/brow/deep.svg": svg(body="<g>" * 50 + "</g>" * 50),
          "eye/socket/wrong_place.svg": svg()}


def _broken_folder(tmp: Path):
    folder = bank_copy(tmp)
    for rel, data in BROKEN.items():
        write(folder, rel, _named(data, Path(rel).stem))
    return PatternBank(folder, bundled=False).check(), folder


def _check_broken_report(report, folder) -> None:
    assert len(report.errors) == len(BROKEN), report.errors
    for rel in BROKEN:
        assert any(str(folder / rel) in e for e in report.errors), rel
    assert report.patterns == 6 and report.makeups == 1


# -- the AU bank ----------------------------------------------------------------------------
group("SVG drawings (read_svg)")
DRAWING = ('<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 100">{}</svg>')
DRAWING_CASES = [
    ("doctype", "a DOCTYPE", "<!DOCTYPE svg>" + DRAWING.format(""), SvgError,
     "DOCTYPE: not allowed"),
    ("no-size", "no viewBox, width or height", DRAWING.replace(' viewBox="0 0 100 100"',
                                                               "").format(""),
     SvgError, "viewBox: missing, and width is missing"),
    ("transform", "transform='rotate(1 2)'",
     DRAWING.format('<rect width="5" height="5" transform="rotate(1 2)"/>'), SvgError,
     "<rect>: transform: rotate: expected 1 or 3 numbers, got 2"),
    ("length", "width='wide'", DRAWING.format('<rect width="wide" height="5"/>'), SvgError,
     "<rect>: width: expected a length"),
    ("colour", "fill='reddish'", DRAWING.format('<circle r="5" fill="reddish"/>'), SvgError,
     "<circle>: fill: expected a colour"),
    ("non-scaling", "vector-effect='non-scaling-stroke' on a stroke",
     DRAWING.format('<path d="M0 0H5" stroke="red" vector-effect="non-scaling-stroke"/>'),
     SvgError, "non-scaling-stroke is not supported"),
    ("use-bomb", "<use> of <use> ten deep, ten wide", DRAWING.format(
        '<defs><g id="l0"/>' + "".join(f'<g id="l{k}">' + f'<use href="#l{k - 1}"/>' * 10
                                       + "</g>" for k in range(1, 11))
        + '</defs><use href="#l10"/>'), SvgError, "too many elements"),
]
for id_, words, data, expect, fragment in DRAWING_CASES:
    case(f"drawing-{id_}", "read_svg", words, expect, fragment,
         lambda tmp, data=data: lianpu.read_svg(write(tmp, "drawing.svg", data)))
case("drawing-missing-file", "read_svg", "a file that does not exist", SvgError,
     "cannot be read", lambda tmp: lianpu.read_svg(tmp / "nope.svg"))
case("drawing-gradient", "read_svg", "a gradient fill, a text", None,
     "a warning each, the shape in its stops' mean colour",
     lambda tmp: lianpu.read_svg(write(tmp, "drawing.svg", DRAWING.format(
         '<linearGradient id="g"><stop stop-color="#000"/><stop stop-color="#fff"/>'
         '</linearGradient><rect width="5" height="5" fill="url(#g)"/><text>x</text>'))),
     check=lambda d: (len(d.warnings) == 2 and d.shapes[0].fill == "#808080")
     or pytest.fail(str(d.warnings)))

group("AU bank")


# What the cases below edit, read off the bundled bank, so that refitting the actions or
# recomputing the boxes does not silently turn a case into another one.
_LATTICES = read_toml(au_bank_path() / "lattices.toml", error=AUBankError)
_GROUND = _LATTICES["brow_ground"]
GROUND_BOX = "box = [" + ", ".join(str(v) for v in _GROUND["box"]) + "]"
GROUND_ROWS, GROUND_COLUMNS = (d + 1 for d in _GROUND["degree"])
BROW_ROWS, BROW_COLUMNS = (d + 1 for d in _LATTICES["brow"]["degree"])
BROW_ACTION = [a["class"] for a in read_toml(au_bank_path() / "actions" / "AU1R.toml",
                                              error=AUBankError)["action"]].index("brow")
_FIRST = read_toml(au_bank_path() / "actions" / "AU1R.toml", error=AUBankError)["action"][0]
FIRST_ROWS = _LATTICES[_FIRST["class"]]["degree"][0] + 1  # the first dx the huge case edits
PUPIL_DEGREE = "degree = [" + ", ".join(str(v) for v in _LATTICES["pupil"]["degree"]) + "]"


def _au(edit_fn: Callable[[Path], Any]) -> Callable[[Path], Any]:
    def run(tmp: Path):
        folder = au_copy(tmp)
        edit_fn(folder)
        return AUBank(folder)
    return run


def _drop_row(folder: Path) -> None:
    path = folder / "actions" / "AU1R.toml"
    text = path.read_text(encoding="utf-8")
    start = text.index('class = "brow"')
    row = text.index("\n  [", start)
    path.write_text(text[:row] + text[text.index("\n", row + 1):], encoding="utf-8")


def _drop_column(folder: Path) -> None:
    path = folder / "actions" / "AU1R.toml"
    text = path.read_text(encoding="utf-8")
    start = text.index('class = "brow"')
    i = text.index("dx = [\n  [", start) + len("dx = [\n  [")
    path.write_text(text[:i] + text[text.index(",", i) + 2:], encoding="utf-8")


AU_CASES = [
    ("missing-field", "action_units.toml: facs_name removed from AU12R",
     lambda f: edit(f / "action_units.toml", 'facs_name = "Lip corner puller"\n', ""),
     "AU12R.facs_name: missing field"),
    ("wrong-type", "action_units.toml: facs = \"one\"",
     lambda f: edit(f / "action_units.toml", "facs = 1\n", 'facs = "one"\n'),
     ".facs: expected a int, got 'one'"),
    ("bad-name", "action_units.toml: name AU1X",
     lambda f: edit(f / "action_units.toml", 'name = "AU1R"', 'name = "AU1X"'),
     ".name: expected AU<facs><R|L|nothing for C>"),
    ("huge-int", "action_units.toml: facs of 30 digits",
     lambda f: edit(f / "action_units.toml", "facs = 1\n", "facs = " + "9" * 30 + "\n"),
     "expected an integer in TOML's 64-bit range"),
    ("not-toml", "action_units.toml is not TOML",
     lambda f: write(f, "action_units.toml", "[[au]\nname = "), "not valid TOML"),
    ("utf16", "action_units.toml saved as UTF-16",
     lambda f: write(f, "action_units.toml",
                     (f / "action_units.toml").read_text(encoding="utf-8").encode("utf-16")),
     "expected UTF-8 text"),
    ("deep", "action_units.toml nested 40 deep",
     lambda f: write(f, "action_units.toml", "x = " + "[" * 40 + "]" * 40), "nested too deep"),
    ("unknown-class", "actions/AU1R.toml: class 'eyebrow'",
     lambda f: edit(f / "actions" / "AU1R.toml", 'class = "brow"', 'class = "eyebrow"'),
     f"action[{BROW_ACTION}].class: unknown class"),
    ("rows", f"actions/AU1R.toml: a row of dx missing ({BROW_ROWS - 1} of {BROW_ROWS})",
     _drop_row, f"(brow).dx: expected {BROW_ROWS} rows"),
    ("columns", f"actions/AU1R.toml: a number of dx missing ({BROW_COLUMNS - 1} of "
     f"{BROW_COLUMNS})", _drop_column, f"(brow).dx: expected {BROW_ROWS} rows (l+1 control "
     f"columns along x) of {BROW_COLUMNS} numbers"),
    ("nan", "actions/AU1R.toml: nan in dx",
     lambda f: edit(f / "actions" / "AU1R.toml", "dx = [\n  [", "dx = [\n  [nan, "),
     "expected"),
    ("text", "actions/AU1R.toml: a string in dy",
     lambda f: edit(f / "actions" / "AU1R.toml", "dy = [\n  [", 'dy = [\n  ["x", '), "expected"),
    ("missing-dy", "actions/AU26.toml: dy removed",
     lambda f: edit(f / "actions" / "AU26.toml", "dy = [", "dz = ["),
     "action[0].dz: unknown field"),
    ("au-mismatch", "actions/AU1R.toml says au = 'AU2R'",
     lambda f: edit(f / "actions" / "AU1R.toml", 'au = "AU1R"', 'au = "AU2R"'),
     "au: expected 'AU1R' (the file name)"),
    ("stray-file", "actions/AU99R.toml, no such AU",
     lambda f: shutil.copy(f / "actions" / "AU1R.toml", f / "actions" / "AU99R.toml"),
     "no AU 'AU99R' in action_units.toml"),
    ("missing-file", "actions/AU15R.toml deleted",
     lambda f: (f / "actions" / "AU15R.toml").unlink(), "AU15R.toml: missing"),
    ("lattice-class", "lattices.toml: class [iris]",
     lambda f: edit(f / "lattices.toml", "[pupil]", "[iris]"), "[iris]: unknown class"),
    ("lattice-degree", "lattices.toml: degree [0, 2]",
     lambda f: edit(f / "lattices.toml", PUPIL_DEGREE, "degree = [0, 2]"),
     ".degree: expected [l, m], integers 1..12"),
    ("lattice-box", "lattices.toml: box of zero width",
     lambda f: edit(f / "lattices.toml", GROUND_BOX, "box = [97, 310, 97, 636]"),
     ".box: expected x1 > x0"),
    ("lattice-box-nan", "lattices.toml: box with nan",
     lambda f: edit(f / "lattices.toml", GROUND_BOX, "box = [97, nan, 488, 636]"),
     ".box: expected a finite number"),
    ("lattice-missing", "lattices.toml: box removed",
     lambda f: edit(f / "lattices.toml", GROUND_BOX, ""),
     "[brow_ground].box: missing field"),
    ("lattice-weights", "lattices.toml: weights of the wrong shape",
     lambda f: edit(f / "lattices.toml", GROUND_BOX,
                    GROUND_BOX + "\nweights = [[1, 1], [1, 1]]"),
     f".weights: expected {GROUND_ROWS} rows of {GROUND_COLUMNS}"),
    ("lattice-weights-negative", "lattices.toml: a negative weight",
     lambda f: edit(f / "lattices.toml", GROUND_BOX,
                    GROUND_BOX + "\nweights = " + str([[1] * GROUND_COLUMNS] * (GROUND_ROWS - 1)
                                                      + [[1] * (GROUND_COLUMNS - 1) + [-1]])),
     ".weights: expected finite positive numbers"),
]
for id_, words, fn, fragment in AU_CASES:
    case(f"au-{id_}", "AUBank", words, AUBankError, fragment, _au(fn))


def _message_of(run: Callable[[Path], Any], error: type) -> Callable[[Path], str]:
    def message(tmp: Path) -> str:
        with pytest.raises(error) as info:
            run(tmp)
        return str(info.value)
    return message


def _short_message(fragment: str) -> Callable[[str], None]:
    def check(message: str) -> None:
        assert fragment in message and len(message) <= 2100, (len(message), message[:300])
    return check


case("au-dx-huge", "AUBank", "actions/AU1R.toml: a dx of 240 000 rows", None,
     "an AUBankError quoting an excerpt (at most 2100 characters, not 720 KB)",
     _message_of(_au(lambda f: edit(f / "actions" / "AU1R.toml", "dx = [\n  [",
                                    "dx = [" + "[1]," * 240_000 + "\n  [")), AUBankError),
     check=_short_message(f".dx: expected {FIRST_ROWS} rows (l+1 control columns along x)"))


def _presets_of(edit_fn):
    def run(tmp: Path):
        folder = au_copy(tmp)
        edit_fn(folder)
        return presets(AUBank(folder))
    return run


case("au-preset-range", "presets", "expressions.toml: AU6 = 1.5",
     AUBankError, "[happy].aus.AU6: AU6: expected a number in [0, 1]",
     _presets_of(lambda f: edit(f / "expressions.toml", "AU6 = 1.0", "AU6 = 1.5")))
case("au-preset-unknown", "presets", "expressions.toml: AU99 = 1",
     AUBankError, "AU 'AU99': not in the AU bank",
     _presets_of(lambda f: edit(f / "expressions.toml", "AU6 = 1.0", "AU99 = 1.0")))


def _map_of(edit_fn):
    def run(tmp: Path):
        folder = au_copy(tmp)
        edit_fn(folder)
        return load_channel_map(folder / "channel_map.toml")
    return run


case("map-negative", "load_channel_map", "channel_map.toml: a weight of -1", AUBankError,
     "[openface].AU01_r.AU1: expected a weight >= 0",
     _map_of(lambda f: edit(f / "channel_map.toml", "AU01_r = { AU1 = 1.0 }",
                            "AU01_r = { AU1 = -1.0 }")))
case("map-unknown-au", "load_channel_map", "channel_map.toml: AU99", AUBankError,
     "AU01_r.AU99: not an AU of the bank",
     _map_of(lambda f: edit(f / "channel_map.toml", "AU01_r = { AU1 = 1.0 }",
                            "AU01_r = { AU99 = 1.0 }")))
case("map-section", "load_channel_map", "channel_map.toml: section [kinect]", AUBankError,
     "[kinect]: unknown section",
     _map_of(lambda f: edit(f / "channel_map.toml", "\n[openface]\n", "\n[kinect]\n")))
case("au-folder-missing", "AUBank", "a folder that does not exist", AUBankError,
     "cannot be read", lambda tmp: AUBank(tmp / "nope"))
case("lattices-file", "load_lattices", "a lattices.toml of 30-digit integers", AUBankError,
     "expected an integer in TOML's 64-bit range",
     lambda tmp: load_lattices(write(tmp, "lattices.toml", "[brow]\nside = \"right\"\n"
                                     "degree = [3, 2]\nbox = [1, 1, " + "9" * 30 + ", 2]\n")))

# -- tracker CSV files ----------------------------------------------------------------------
group("tracker CSV files")

OF = ("frame, timestamp, confidence, success, AU01_r, AU12_r, AU12_c\n"
      "1, 0.0, 0.9, 1, 1.0, 2.5, 1\n2, 0.04, 0.9, 1, 1.5, 3.0, 1\n")
PF = "frame,approx_time,AU01,AU12\n0,00:00,0.1,0.5\n1,00:01,0.2,0.6\n"
CSV_CASES = [
    ("truncated-row", read_au_file, "OpenFace cut in the middle of a row", OF[:-10],
     "line 3: truncated or malformed row: expected 7 columns"),
    ("truncated-number", read_au_file, "OpenFace cut inside the last number", OF[:-3],
     "line 3, column 'AU12_c': expected a number, got ''"),
    ("no-au-columns", read_openface, "OpenFace without AUxx_r columns",
     "frame, timestamp, confidence, success\n1, 0, 1, 1\n", "missing AU columns"),
    ("no-timestamp", read_openface, "OpenFace without timestamp",
     OF.replace("timestamp", "time"), "missing column 'timestamp'"),
    ("text", read_au_file, "'abc' in AU12_r", OF.replace("2.5", "abc"),
     "line 2, column 'AU12_r': expected a number, got 'abc'"),
    ("nan", read_openface, "'nan' in AU12_r", OF.replace("2.5", "nan"),
     "column 'AU12_r': expected a finite number, got 'nan'"),
    ("inf", read_openface, "'1e400' in AU12_r", OF.replace("2.5", "1e400"),
     "expected a finite number, got '1e400'"),
    ("success-text", read_openface, "'yes' in success", OF.replace("0.9, 1, 1.5", "0.9, yes, 1.5"),
     "line 3, column 'success': expected a number, got 'yes'"),
    ("utf16", read_au_file, "saved as UTF-16 (byte-order mark)", OF.encode("utf-16"),
     "got UTF-16 (its byte-order mark): save the file as UTF-8"),
    ("utf16-no-bom", read_au_file, "UTF-16 without a byte-order mark", OF.encode("utf-16-le"),
     "got NUL bytes (UTF-16 or a binary file?)"),
    ("latin1", read_au_file, "Latin-1 bytes (an é in the header)",
     OF.replace("confidence", "confidencé").encode("latin-1"),
     "line 1: expected UTF-8 text (OpenFace or Py-Feat CSV), got invalid continuation byte"),
    ("binary", read_au_file, "random bytes", bytes(range(1, 256)) * 8, "expected UTF-8 text"),
    ("empty", read_au_file, "an empty file", "", "empty file"),
    ("header-only", read_openface, "a header and no rows", OF.splitlines()[0] + "\n",
     "no data rows"),
    ("duplicate-column", read_openface, "AU12_r twice in the header",
     "frame, timestamp, confidence, success, AU12_r, AU12_r\n1, 0, 1, 1, 1, 2\n",
     "column 'AU12_r' appears twice (columns 5 and 6)"),
    ("huge-field", read_openface, "a field of 200 000 digits",
     OF + "3, 0.08, 0.9, 1, 1, 1, " + "1" * 200_000 + "\n", "line 4: not a OpenFace CSV row"),
    ("unterminated-quote", read_openface, "a quote opened and never closed",
     OF + '3, "0.08, 0.9, 1, 1, 1, 1\n', "line 4: truncated or malformed row"),
    ("neither", read_au_file, "a CSV of neither format", "a,b\n1,2\n",
     "not an OpenFace CSV"),
    ("pyfeat-text", read_pyfeat, "'x' in AU12", PF.replace("0.5", "x"),
     "line 2, column 'AU12': expected a number, got 'x'"),
    ("pyfeat-inf", read_pyfeat, "'inf' in AU12 (not a missing face)", PF.replace("0.5", "inf"),
     "column 'AU12': expected a finite number (or empty for no face), got 'inf'"),
    ("pyfeat-time", read_pyfeat, "approx_time 'soon'", PF.replace("00:01", "soon"),
     "column 'approx_time': expected MM:SS or HH:MM:SS, got 'soon'"),
    ("pyfeat-time-inf", read_pyfeat, "approx_time 'inf'", PF.replace("00:01", "inf"),
     "column 'approx_time': expected MM:SS or HH:MM:SS, got 'inf'"),
    ("pyfeat-no-aus", read_pyfeat, "Py-Feat without AU or blendshape columns",
     "frame,approx_time,FaceScore\n0,00:00,1\n", "missing AU columns"),
    ("pyfeat-no-time", read_pyfeat, "Py-Feat without approx_time (and no fps)",
     "frame,AU01\n0,0.1\n", "missing column 'approx_time'"),
]
for id_, reader, words, data, fragment in CSV_CASES:
    case(f"csv-{id_}", reader.__name__, words, AUDataError, fragment,
         lambda tmp, reader=reader, data=data: reader(write(tmp, "track.csv", data)))
def _wide_openface(tmp: Path, rows: int = 300) -> Path:
    # OpenFace's real layout: some 700 columns (gaze, pose, landmarks), 35 of them AUs.
    other = [f"x_{k}" for k in range(680)]
    aus = [f"AU{k:02d}_r" for k in range(1, 18)] + [f"AU{k:02d}_c" for k in range(1, 19)]
    head = ", ".join(["frame", "face_id", "timestamp", "confidence", "success", *other, *aus])
    tail = ", ".join(["1.2345"] * len(other) + ["2.5"] * len(aus))
    body = "".join(f"{k + 1}, 0, {k * 0.04:.2f}, 0.98, 1, {tail}\n" for k in range(rows))
    return write(tmp, "wide.csv", head + "\n" + body)


def _csv_memory(tmp: Path):
    import tracemalloc

    from lianpu.au import tracks as aureaders

    path = _wide_openface(tmp)
    with mock.patch.object(aureaders.csv, "reader", wraps=aureaders.csv.reader) as reader:
        tracemalloc.start()
        try:
            track = read_au_file(path)
            peak = tracemalloc.get_traced_memory()[1]
        finally:
            tracemalloc.stop()
    return path.stat().st_size, peak, reader.call_count, track


case("csv-memory", "read_au_file", "a 1.7 MB OpenFace CSV of 715 columns", None,
     "parsed once (one csv.reader), peak memory at most 3 times the file size (was 18)",
     _csv_memory, check=lambda r: (r[1] <= 3 * r[0] and r[2] == 1 and len(r[3]) == 300)
     or pytest.fail(f"file {r[0]} B, peak {r[1]} B, {r[2]} parses"))
case("csv-max-bytes", "read_au_file", "a file over max_bytes=100", AUDataError,
     "too large: expected at most 100 bytes; raise it with max_bytes= (--max-bytes on the "
     "command line)", lambda tmp: read_au_file(write(tmp, "t.csv", OF), max_bytes=100))
case("cli-animate-max-bytes", "lianpu animate --openface --max-bytes", "100, a larger file",
     2, "too large: expected at most 100 bytes; raise it with max_bytes=",
     lambda tmp: cli("animate", "--bank", str(BANK), "--openface", str(write(tmp, "t.csv", OF)),
                     "--makeup", "test_face", "--max-bytes", "100", "-o", str(tmp / "x.mp4")))
case("cli-animate-max-layers", "lianpu animate --max-layers", "1, a makeup of 6 layers", 2,
     "makeup test_face: 6 layers, over the budget of 1 layers",
     lambda tmp: cli("animate", "--bank", str(BANK), "--keyframes",
                     str(write(tmp, "k.toml", 'makeup = "test_face"\n[[keyframe]]\ntime = 0\n'
                               'expression = "neutral"\n')), "-o", str(tmp / "x.svg"),
                     "--max-layers", "1"))
case("cli-render-max-layers", "lianpu render --max-layers", "1, a makeup of 6 layers", 2,
     "makeup test_face: 6 layers, over the budget of 1 layers",
     lambda tmp: cli(*RENDER, "-o", str(tmp / "x.png"), "--expression", "happy",
                     "--max-layers", "1"))
case("csv-fps-bool", "read_pyfeat", "fps=True", AUDataError, "fps: expected a positive number",
     lambda tmp: read_pyfeat(write(tmp, "t.csv", PF), fps=True))
case("csv-failed", "read_openface", "failed='drop'", AUDataError,
     "failed: expected one of hold, skip, keep",
     lambda tmp: read_openface(write(tmp, "t.csv", OF), failed="drop"))
case("csv-face-id", "read_openface", "face_id 3 of a file with faces 0 and 1", AUDataError,
     "face_id 3: not in the file",
     lambda tmp: read_openface(write(tmp, "t.csv", "frame, face_id, timestamp, confidence, "
                                     "success, AU12_r\n1, 0, 0, 1, 1, 1\n1, 1, 0, 1, 1, 2\n"),
                               face_id=3))
case("csv-several-faces", "read_openface", "two faces, no face_id", AUDataError,
     "several faces (face_id [0, 1])",
     lambda tmp: read_openface(write(tmp, "t.csv", "frame, face_id, timestamp, confidence, "
                                     "success, AU12_r\n1, 0, 0, 1, 1, 1\n1, 1, 0, 1, 1, 2\n")))
case("csv-missing-file", "read_au_file", "a file that does not exist", AUDataError,
     "cannot be read", lambda tmp: read_au_file(tmp / "nope.csv"))
case("csv-cr", "read_au_file", "old Mac line ends (CR only)", None, "the same track as LF",
     lambda tmp: (read_au_file(write(tmp, "a.csv", OF.replace("\n", "\r"))),
                  read_au_file(write(tmp, "b.csv", OF))),
     check=lambda r: np.testing.assert_array_equal(r[0].values, r[1].values))
case("csv-clamped", "read_openface", "intensities above 5 and below 0", None,
     "clamped into [0, 1]",
     lambda tmp: read_openface(write(tmp, "t.csv", OF.replace("2.5", "7").replace("1.5", "-2"))),
     check=lambda t: (t.values.min() >= 0 and t.values.max() <= 1) or pytest.fail("not clamped"))
case("csv-no-channels", "to_expressions", "a track none of whose channels the map knows",
     InputError, "none of the channels of [openface] is in this",
     lambda tmp: to_expressions(read_openface(write(
         tmp, "t.csv", "frame, timestamp, confidence, success, AU99_r\n1, 0, 1, 1, 1\n"))))
case("smooth-window", "smooth", "centred window 4 (even)", InputError,
     "window: expected an odd number", lambda tmp: smooth([[0.5]], [0.0], "centred", 4))
case("smooth-nan", "smooth", "values with NaN", InputError,
     "values: expected a finite (F, C) array", lambda tmp: smooth([[np.nan]], [0.0], "ema"))
case("smooth-shape", "smooth", "values of shape (2,)", InputError,
     "values: expected a finite (F, C) array, got shape (2,)",
     lambda tmp: smooth([0.1, 0.2], [0.0, 1.0], "ema"))

# -- bank files: makeups, palette, canvas --------------------------------------------------
group("bank files")


def _makeup_of(edit_fn):
    def run(tmp: Path):
        folder = bank_copy(tmp)
        edit_fn(folder)
        return PatternBank(folder, bundled=False).makeup("test_face")
    return run


MAKEUP = "makeups/test_face.toml"
case("makeup-field", "PatternBank.makeup", "an unknown field 'colour'", PatternError,
     "colour: unknown field",
     _makeup_of(lambda f: edit(f / MAKEUP, "[colours]", 'colour = "red"\n[colours]')))
case("makeup-pattern", "PatternBank.makeup", "a layer naming a pattern not in the bank",
     PatternError, "layers[2].pattern: 'brow/brow/nope'",
     _makeup_of(lambda f: edit(f / MAKEUP, "brow/brow/test_brow", "brow/brow/nope")))
case("makeup-colour", "PatternBank.makeup", "a colour not in the palette", PatternError,
     "colours.main: expected a palette name",
     _makeup_of(lambda f: edit(f / MAKEUP, 'main = "zhu_hong"', 'main = "hot_pink"')))
case("makeup-huge-int", "PatternBank.makeup", "a 30-digit integer", PatternError,
     "expected an integer in TOML's 64-bit range",
     _makeup_of(lambda f: edit(f / MAKEUP, 'credits = "lianpu test fixture"',
                               "credits = " + "9" * 30)))
case("makeup-id-huge", "PatternBank.makeup", "an id of 990 000 characters", None,
     "a PatternError quoting an excerpt (at most 2100 characters)",
     _message_of(_makeup_of(lambda f: edit(f / MAKEUP, 'id = "test_face"',
                                           'id = "' + "x" * 990_000 + '"')), PatternError),
     check=_short_message("(990000 characters)"))
case("palette-hex", "load_palette", "hex '#12345'", PatternError, "hex: expected '#rrggbb'",
     lambda tmp: load_palette(write(tmp, "palette.toml",
                                    'red = { hex = "#12345", zh = "红", en = "red" }\n')))
case("canvas-arc-bomb", "load_canvas", "an outline of huge-radius arcs", PatternError,
     "at most 100000 cubic segments",
     lambda tmp: load_canvas(write(tmp, "canvas.toml", f'outline = "{ARC_BOMB * 2}"\n'
                                   "[landmarks]\nchin = [500, 1235]\n")))
case("canvas-huge-int", "load_canvas", "a landmark of 30-digit integers", PatternError,
     "landmarks.chin[0]: expected an integer in TOML's 64-bit range",
     lambda tmp: load_canvas(write(tmp, "canvas.toml", 'outline = "M0 0 L1 0 L1 1 Z"\n'
                                   "[landmarks]\nchin = [" + "9" * 30 + ", 1]\n")))
case("bank-not-folder", "PatternBank", "a folder that does not exist", PatternError,
     "expected a folder of patterns, got nothing", lambda tmp: PatternBank(tmp / "nope"))

# -- expressions, rigs, rendering, sweeps --------------------------------------------------
group("expressions and rendering")
MAKE = PatternBank(BANK, bundled=False).makeup("test_face")

case("expression-range", "Expression", "AU12R = 60", InputError,
     "AU12R: expected a number in [0, 1]", lambda tmp: Expression({"AU12R": 60}))
case("expression-nan", "Expression", "AU12R = NaN", InputError, "AU12R: expected a number",
     lambda tmp: Expression({"AU12R": float("nan")}))
case("expression-name", "Expression", "AU name 'AU12X'", InputError,
     "intensities: expected AU names like 'AU12R'", lambda tmp: Expression({"AU12X": 1}))
case("parse-range", "parse_expression", "'AU12R=60'", InputError, "AU12R: expected a number",
     lambda tmp: parse_expression("AU12R=60"))
case("parse-unknown", "parse_expression", "'AU99=1'", AUBankError,
     "AU 'AU99': not in the AU bank", lambda tmp: parse_expression("AU99=1"))
case("parse-empty", "parse_expression", "''", InputError, "expression: expected a preset",
     lambda tmp: parse_expression(""))
case("parse-none", "parse_expression", "None", InputError, "expression: expected",
     lambda tmp: parse_expression(None))
case("rig-tol", "MakeupRig", "tol 0", InputError, "tol: expected a positive number",
     lambda tmp: MakeupRig(MAKE, tol=0))
case("rig-max-layers", "MakeupRig", "a makeup of more layers than max_layers", InputError,
     "makeup test_face: 6 layers, over the budget of 1 layers: ask for less, or raise it "
     "with max_layers=", lambda tmp: MakeupRig(MAKE, max_layers=1))
case("rig-points", "MakeupRig.points", "a list of numbers, not Expressions", InputError,
     "expressions: expected", lambda tmp: MakeupRig(MAKE).points([1, 2]))
case("rig-frames-empty", "MakeupRig.frames", "no expressions", InputError, "expressions",
     lambda tmp: MakeupRig(MAKE).frames([]))
case("preset-unknown", "preset", "'grumpy'", AUBankError, "preset 'grumpy': expected one of",
     lambda tmp: lianpu.preset("grumpy"))
case("pattern-class", "Pattern", "class 'eyebrow'", PatternError, "class: expected one of",
     lambda tmp: lianpu.Pattern("p", "eyebrow", "brow", "brow", "right", "black", "眉", "brow",
                                ()))
case("pattern-shape", "Pattern", "a sub-path of shape (3, 2)", PatternError,
     "sub-path: expected shape (S, 4, 2)",
     lambda tmp: lianpu.Pattern("p", "brow", "brow", "brow", "right", "black", "眉", "brow",
                                (lianpu.bank.pattern.Shape((np.zeros((3, 2)),)),)))
case("makeup-role", "Makeup", "a colour for the role 'hair'", PatternError,
     "colours.hair: expected a role",
     lambda tmp: lianpu.Makeup("m", "脸", "face", {"hair": "#000000"}))
case("express-type", "express", "the number 5 as the expression", AUBankError,
     "expression: expected an Expression or a string", lambda tmp: express(MAKE, 5))
case("render-suffix", "write_render", "a .jpg file name", InputError,
     "expected a .svg or .png file name", lambda tmp: write_render(MAKE, tmp / "x.jpg"))
case("render-size-0", "write_render", "size 0 (PNG)", InputError,
     "size: expected a positive integer", lambda tmp: write_render(MAKE, tmp / "x.png", size=0))
case("render-size-svg", "write_render", "size -5 (SVG)", InputError,
     "size: expected a positive integer", lambda tmp: write_render(MAKE, tmp / "x.svg", size=-5))
case("render-size-huge", "write_render", "size 10**9", InputError, "up to 32768",
     lambda tmp: write_render(MAKE, tmp / "x.png", size=10**9))
case("render-folder", "write_render", "a folder where the file should go, overwrite=True",
     WriteError, "cannot be written: Is a directory",
     lambda tmp: write_render(MAKE, folder_at(tmp / "x.svg"), overwrite=True))
case("render-exists", "write_render", "an existing file, overwrite=False", InputError,
     "exists; pass overwrite=True",
     lambda tmp: write_render(MAKE, write(tmp, "x.svg", "mine"), size=32, overwrite=False))
case("raster-ss", "rasterize_makeup", "ss 0", InputError, "ss: expected an integer 1..32",
     lambda tmp: rasterize_makeup(MAKE, 16, ss=0))
case("coverage-nan", "shape_coverage", "a polyline with NaN", InputError,
     "shapes: polyline point 1: expected finite canvas coordinates",
     lambda tmp: shape_coverage([([np.array([[0, 0], [np.nan, 1], [1, 1]])], "nonzero")], 16))
case("coverage-huge", "shape_coverage", "a polyline point at 1e300", InputError,
     "points: point 1 (1e+300, 1.0) maps to pixel (1.6e+298, 0.016); expected within",
     lambda tmp: shape_coverage([([np.array([[0, 0], [1e300, 1], [1, 1]])], "nonzero")], 16))
case("compare-intensity", "compare", "intensity 2", InputError,
     "intensities: expected a number 0..1", lambda tmp: lianpu.compare("guan_yu", "angry", 2.0))
case("compare-method", "compare", "method 'blur'", InputError, "methods: expected one of",
     lambda tmp: lianpu.compare("guan_yu", "angry", 1.0, "blur"))
case("compare-resolution", "compare", "resolution 0", InputError,
     "resolutions: expected a positive integer",
     lambda tmp: lianpu.compare("guan_yu", "angry", 1.0, "nearest", 0))
case("compare-jobs", "compare", "jobs 0", InputError, "jobs: expected a positive integer",
     lambda tmp: lianpu.compare("guan_yu", "angry", 1.0, "nearest", 64, jobs=0))
case("compare-makeup", "compare", "makeup 'nope'", InputError, "makeups: expected one of",
     lambda tmp: lianpu.compare("nope", "angry", 1.0, "nearest", 64))

SWEEP = dict(makeups="guan_yu", expressions="happy", intensities=1.0, methods="nearest",
             resolutions=32, zooms=(1,))
case("compare-repeat", "compare", "expressions ['happy', 'happy']", InputError,
     "expressions: 'happy' given twice",
     lambda tmp: lianpu.compare(**{**SWEEP, "expressions": ["happy", "happy"]},
                                out=tmp / "c"))


def _failed_then_rerun(tmp: Path):
    out = tmp / "c"
    with mock.patch("lianpu.comparison.figures.intensity_figure", side_effect=RuntimeError("x")), \
            pytest.raises(RuntimeError):
        lianpu.compare(**SWEEP, out=out)
    left = sorted(p.name for p in tmp.iterdir())
    lianpu.compare(**SWEEP, out=out)  # no force needed: nothing was left
    return left, sorted(p.name for p in tmp.iterdir()), sorted(p.name for p in out.iterdir())


case("compare-fail-rerun", "compare", "a failure while the report is written, then a rerun",
     None, "nothing left by the failure; the rerun writes the whole folder without force",
     _failed_then_rerun, check=lambda r: (r == ([], ["c"], ["compare.csv", "figures",
                                                            "regions.csv"]))
     or pytest.fail(str(r)))


def _killed_then_rerun(tmp: Path):
    out = tmp / "c"
    code = ("import os, unittest.mock as m, lianpu\n"
            "with m.patch('lianpu.comparison.figures.intensity_figure', "
            "side_effect=lambda rows: os._exit(9)):\n"
            f"    lianpu.compare(**{SWEEP!r}, out={str(out)!r})\n")
    status = subprocess.run([sys.executable, "-c", code], timeout=300).returncode
    left = sorted(p.name for p in tmp.iterdir() if not p.name.startswith("."))
    lianpu.compare(**SWEEP, out=out)
    return status, left, sorted(p.name for p in tmp.iterdir())


case("compare-killed-rerun", "compare", "the process killed while the report is written",
     None, "no folder under the name; the rerun needs no force and removes the leftover",
     _killed_then_rerun, check=lambda r: (r == (9, [], ["c"])) or pytest.fail(str(r)))
case("cli-compare-repeat", "lianpu compare --expression", "happy twice", 2,
     "expressions: 'happy' given twice",
     lambda tmp: cli("compare", "--makeup", "guan_yu", "--expression", "happy",
                     "--expression", "happy", "--method", "nearest", "--resolution", "32",
                     "--zoom", "1", "--out", str(tmp / "c")))

# -- the command line -----------------------------------------------------------------------
group("command line")

_BAD_CHECK: dict[str, tuple[int, str, str]] = {}


def _bank_check(tmp: Path) -> tuple[int, str, str]:
    # One run over a user folder holding every kind of bad SVG; each case reads its line.
    if not _BAD_CHECK:
        folder = bank_copy(tmp)
        for rel, (data, _) in CLI_SVGS.items():
            write(folder, rel, _named(data, Path(rel).stem))
        _BAD_CHECK["run"] = cli("bank", "check", str(folder), "--sheet", "-")
    return _BAD_CHECK["run"]


CLI_SVGS = {  # file -> (content, what the report says of it)
    "brow/brow/not_xml.svg": (b"<svg", "not_xml.svg: not well-formed XML"),
    "brow/brow/bomb.svg": (svg(title="&i;", prolog=BOMB), "bomb.svg: DOCTYPE: not allowed"),
    "brow/brow/external.svg": (svg(title="&x;", prolog=EXTERNAL),
                               "external.svg: DOCTYPE: not allowed"),
    "brow/brow/deep.svg": (svg(body="<g>" * 50 + "</g>" * 50), "deep.svg: <g>: too deep"),
    "brow/brow/no_d.svg": (svg(body="<path/>"), "no_d.svg: <path> #1: d: missing"),
    "brow/brow/transform.svg": (svg(body='<path transform="scale(2)" d="M230 505 L300 505 '
                                         'L300 600 Z"/>'),
                                "transform.svg: <path> #1: attribute 'transform'"),
    "brow/brow/arc_bomb.svg": (svg(body=f'<path d="{ARC_BOMB}"/>' * 2),
                               "arc_bomb.svg: <path> #1: d: character"),
    "brow/brow/gigantic.svg": (svg(body='<path d="M230 505 L1e300 505 L300 600 Z"/>'),
                               "gigantic.svg: <path>: geometry"),
    "brow/brow/encoding.svg": (svg(prolog='<?xml version="1.0" encoding="x-nonsense"?>'),
                               "encoding.svg: XML declaration: encoding 'x-nonsense'"),
}
for rel, (_, fragment) in CLI_SVGS.items():
    case(f"cli-check-{Path(rel).stem}", "lianpu bank check DIR",
         f"a user folder with {Path(rel).name}", 1, fragment, _bank_check)


def _cli_au(edit_fn, *args):
    def run(tmp: Path):
        folder = au_copy(tmp)
        edit_fn(folder)
        return cli(*[str(folder) if a == "AU" else str(tmp / "x.png") if a == "OUT" else a
                     for a in args])
    return run


RENDER = ("render", "--bank", str(BANK), "--makeup", "test_face", "--size", "32")
case("cli-au-missing-field", "lianpu render --au-bank", "an AU bank missing a field", 2,
     "AU12R.facs_name: missing field",
     _cli_au(lambda f: edit(f / "action_units.toml", 'facs_name = "Lip corner puller"\n', ""),
             *RENDER, "-o", "OUT", "--expression", "happy", "--au-bank", "AU"))
case("cli-au-rows", "lianpu render --au-bank", "an AU bank with a row of dx missing", 2,
     f"(brow).dx: expected {BROW_ROWS} rows",
     _cli_au(_drop_row, *RENDER, "-o", "OUT", "--expression", "happy", "--au-bank", "AU"))
case("cli-au-class", "lianpu render --au-bank", "an AU bank with an unknown class", 2,
     ".class: unknown class",
     _cli_au(lambda f: edit(f / "actions" / "AU1R.toml", 'class = "brow"', 'class = "x"'),
             *RENDER, "-o", "OUT", "--expression", "happy", "--au-bank", "AU"))
case("cli-aus", "lianpu aus --au-bank", "an AU bank that is not TOML", 2, "not valid TOML",
     _cli_au(lambda f: write(f, "action_units.toml", "[[au]\n"), "aus", "--au-bank", "AU"))
case("cli-expressions", "lianpu expressions --au-bank", "a preset AU of 1.5", 2,
     "AU6: expected a number in [0, 1]",
     _cli_au(lambda f: edit(f / "expressions.toml", "AU6 = 1.0", "AU6 = 1.5"), "expressions",
             "--au-bank", "AU"))
case("cli-lattices", "lianpu au-bank lattices --check --au-bank", "a degree of 13", 2,
     ".degree: expected [l, m], integers 1..12",
     _cli_au(lambda f: edit(f / "lattices.toml", PUPIL_DEGREE, "degree = [13, 2]"),
             "au-bank", "lattices", "--check", "--au-bank", "AU"))
case("cli-render-range", "lianpu render --expression", "'AU12R=60'", 2,
     "AU12R: expected a number in [0, 1]",
     lambda tmp: cli(*RENDER, "-o", str(tmp / "x.png"), "--expression", "AU12R=60"))
case("cli-render-exists", "lianpu render -o", "an existing file, no --force", 2,
     "exists; pass overwrite=True (or --force)",
     lambda tmp: cli(*RENDER, "-o", str(write(tmp, "x.png", b"mine"))))
case("cli-render-folder", "lianpu render -o --force", "a folder x.png where the file goes", 2,
     "x.png: cannot be written: Is a directory",
     lambda tmp: cli(*RENDER, "-o", str(folder_at(tmp / "x.png")), "--force"))
case("cli-render-size", "lianpu render --size", "0", 2, "size: expected a positive integer",
     lambda tmp: cli(*RENDER[:-2], "--size", "0", "-o", str(tmp / "x.png")))
case("cli-render-size-text", "lianpu render --size", "'abc'", 2,
     "argument --size: invalid int value: 'abc'",
     lambda tmp: cli(*RENDER[:-2], "--size", "abc", "-o", str(tmp / "x.png")))
case("cli-render-suffix", "lianpu render -o", "x.jpg", 2, "expected a .svg or .png",
     lambda tmp: cli(*RENDER, "-o", str(tmp / "x.jpg")))
case("cli-check-missing", "lianpu bank check DIR", "a folder that does not exist", 2,
     "expected a folder of patterns, got nothing",
     lambda tmp: cli("bank", "check", str(tmp / "nope"), "--sheet", "-"))
case("cli-makeups", "lianpu makeups --bank", "a user folder with a broken makeup", 2,
     "colours.main: expected a palette name",
     lambda tmp: cli("makeups", "--bank", str(_broken_makeup(tmp))))
case("cli-compare-intensity", "lianpu compare --intensity", "2", 2,
     "intensities: expected a number 0..1",
     lambda tmp: cli("compare", "--makeup", "guan_yu", "--intensity", "2", "--out", str(tmp)))
case("cli-compare-method", "lianpu compare --method", "blur", 2, "methods: expected one of",
     lambda tmp: cli("compare", "--makeup", "guan_yu", "--method", "blur", "--out", str(tmp)))
case("cli-compare-number", "lianpu compare --resolution", "'big'", 2,
     "expected int values, got 'big'",
     lambda tmp: cli("compare", "--resolution", "big", "--out", str(tmp)))
case("cli-demo-tol", "lianpu demo --tol", "-1", 2, "tol: expected",
     lambda tmp: cli("demo", "--out", str(tmp / "demo"), "--tol", "-1"))


def _broken_makeup(tmp: Path) -> Path:
    folder = bank_copy(tmp)
    edit(folder / MAKEUP, 'main = "zhu_hong"', 'main = "hot_pink"')
    return folder


def _subprocess(*args: str) -> Callable[[Path], tuple[int, str, str]]:
    def run(tmp: Path):
        folder = bank_copy(tmp)
        write(folder, "brow/brow/bomb.svg", svg(title="&i;", prolog=BOMB))
        au = au_copy(tmp)
        _drop_row(au)
        (tmp / "DIR.png").mkdir()
        argv = [str(folder) if a == "DIR" else str(au) if a == "AU" else
                str(tmp / a) if a == "DIR.png" else a for a in args]
        r = subprocess.run([sys.executable, "-m", "lianpu", *argv], capture_output=True,
                           text=True, timeout=120, cwd=tmp)
        return r.returncode, r.stdout, r.stderr
    return run


case("process-check", "python -m lianpu bank check DIR", "an entity bomb in a user folder", 1,
     "bomb.svg: DOCTYPE: not allowed", _subprocess("bank", "check", "DIR", "--sheet", "-"))
case("process-au", "python -m lianpu render --au-bank", "3 of 4 rows of dx", 2,
     "lianpu: ", _subprocess(*RENDER, "-o", "x.png", "--expression", "happy", "--au-bank", "AU"))
case("process-folder", "python -m lianpu render -o DIR --force", "a folder x.png as output", 2,
     "DIR.png: cannot be written", _subprocess(*RENDER, "-o", "DIR.png", "--force"))


# -- exports: streamed files, temporaries, limits ----------------------------------------
group("exports and limits")


def _anim(tmp: Path | None = None, **kwargs) -> lianpu.Animation:
    return lianpu.Animation.from_keyframes(MakeupRig(MAKE), [(0, "neutral"), (0.08, "happy")],
                                           **kwargs)


def isolated_in(template: str) -> Callable[[Path], Any]:
    """As :func:`isolated`, with ``{tmp}`` in the expression the case's folder (a str)."""
    return lambda tmp: isolated(template.format(tmp=repr(str(tmp)), bank=repr(str(BANK))))(tmp)


# A child whose files may not grow past 100 bytes (SIGXFSZ ignored: writes fail with EFBIG),
# as a full disk would stop them.
_FULL = ("(__import__('signal').signal(__import__('signal').SIGXFSZ, "
         "__import__('signal').SIG_IGN), resource.setrlimit(resource.RLIMIT_FSIZE, (100, 100)),"
         " lianpu.Animation.from_keyframes(lianpu.MakeupRig(lianpu.PatternBank({bank}, "
         "bundled=False).makeup('test_face')), [(0, 'neutral'), (0.08, 'happy')])"
         ".write({tmp} + '/{name}', size=32))")
case("export-full-png", "Animation.write", "a PNG sequence onto a full disk", WriteError,
     "frames: cannot be written: File too large",
     isolated_in(_FULL.replace("{name}", "frames")))
case("export-full-mp4", "Animation.write", "an MP4 onto a full disk", WriteError,
     "x.mp4: cannot be written: ffmpeg",
     isolated_in(_FULL.replace("{name}", "x.mp4")))


def _stale_pid(tmp: Path):
    stale = write(tmp, ".x.mp4.99999999999999999999-ab.lianpu-tmp", b"left over")
    path = _anim().write(tmp / "x.mp4", size=16)
    return path, stale


case("export-stale-huge-pid", "Animation.write",
     "a stale .x.mp4.99999999999999999999-ab.lianpu-tmp beside x.mp4", None,
     "written; the temporary (no such process) removed", _stale_pid,
     check=lambda r: (r[0].is_file() and not r[1].exists()) or pytest.fail(str(r)))
LONG = "n" * 241  # with a 4-character suffix: 245 bytes, a valid name


def _long_names(tmp: Path):
    write(tmp, LONG + ".png", b"old")
    return [cli(*RENDER, "-o", str(tmp / (LONG + ".png")), "--force"),
            _anim().write(tmp / (LONG + ".mp4"), size=16),
            _anim().write(tmp / LONG, size=16), _anim().write(tmp / LONG, size=16,
                                                              overwrite=True)]


case("export-long-name", "lianpu render --force, Animation.write",
     "a 245-byte output name (render --force, MP4, PNG folder new and replaced)", None,
     "all written", _long_names,
     check=lambda r: (r[0][0] == 0 and r[1].is_file() and r[2].is_dir()
                      and len(list(r[3].iterdir())) == 3) or pytest.fail(str(r)))


def _linked_folder(tmp: Path):
    real = folder_at(tmp / "real")
    (tmp / "frames").symlink_to(real)
    _anim().write(tmp / "frames", size=16, overwrite=True)
    return sorted(p.name for p in tmp.iterdir())


case("export-png-symlink", "Animation.write", "overwrite=True onto a symlink to a folder",
     None, "the link replaced by the folder, no hidden .lianpu-old link left", _linked_folder,
     check=lambda names: (names == ["frames", "real"]) or pytest.fail(str(names)))


# Budgets: refused before the work, naming the input, the limit and the keyword to raise it.
BUDGET = "over the budget of"


def _keys(n: int, step: float = 1.0) -> str:
    return 'makeup = "test_face"\n' + "".join(
        f'[[keyframe]]\ntime = {k * step}\nexpression = "neutral"\n' for k in range(n))


RIG_T = MakeupRig(MAKE)
case("anim-duration-huge", "Animation.from_keyframes", "duration 1e9 s (25 billion frames)",
     InputError, "an animation of 1e+09 s at 25 fps: 25,000,000,001 frames, " + BUDGET
     + " 100,000 frames: ask for less, or raise it with max_frames=",
     lambda tmp: lianpu.Animation.from_keyframes(RIG_T, [(0, "neutral")], duration=1e9))
case("anim-time-huge", "Animation.from_keyframes", "a keyframe at time 1e9 s", InputError,
     "raise it with max_frames= (--max-frames on the command line)",
     lambda tmp: lianpu.Animation.from_keyframes(RIG_T, [(0, "neutral"), (1e9, "happy")]))
case("anim-max-frames", "Animation.from_keyframes", "1 s at 25 fps with max_frames=10",
     InputError, "26 frames, " + BUDGET + " 10 frames",
     lambda tmp: lianpu.Animation.from_keyframes(RIG_T, [(0, "neutral"), (1, "happy")],
                                                 max_frames=10))
case("anim-max-frames-0", "Animation.from_keyframes", "max_frames=0", InputError,
     "max_frames: expected a positive integer",
     lambda tmp: lianpu.Animation.from_keyframes(RIG_T, [(0, "neutral")], max_frames=0))
case("anim-keyframes-many", "read_keyframes", "20 keyframes with max_keyframes=10",
     InputError, "keyframe: 20 keyframes, " + BUDGET + " 10 keyframes",
     lambda tmp: read_keyframes(write(tmp, "k.toml", _keys(20, 0.04)), max_keyframes=10))
case("anim-fps-huge", "Animation.from_keyframes", "fps 1e300", InputError,
     "fps: expected 0.01 to 1000 frames per second, got 1e+300",
     lambda tmp: lianpu.Animation.from_keyframes(RIG_T, [(0, "neutral")], fps=1e300))
case("anim-fps-tiny", "Animation", "fps 0.0001 (MP4 was given -r 0)", InputError,
     "fps: expected 0.01 to 1000 frames per second",
     lambda tmp: lianpu.Animation(RIG_T, np.zeros((2, len(RIG_T.names))), 0.0001))
case("anim-fps-gif", "Animation.from_keyframes", "fps 0.001 to GIF (OverflowError)",
     InputError, "fps: expected 0.01 to 1000",
     lambda tmp: lianpu.Animation.from_keyframes(RIG_T, [(0, "neutral"), (2000, "happy")],
                                                 fps=0.001).write(tmp / "x.gif"))
case("anim-mp4-fps-1e12", "Animation.from_keyframes", "fps 1e12 to MP4", InputError,
     "fps: expected 0.01 to 1000",
     lambda tmp: lianpu.Animation.from_keyframes(RIG_T, [(0, "neutral")], fps=1e12))
TRACK_JUMP = ("frame, timestamp, confidence, success, AU12_r\n1, 0, 1, 1, 1\n"
              "2, 1, 1, 1, 2\n3, 1e9, 1, 1, 3\n")
case("anim-track-jump", "Animation.from_track", "OpenFace timestamps 0, 1, 1e9 s",
     InputError, "track timestamps over 1e+09 s, resampled at 30 fps: 30,000,000,001 frames",
     lambda tmp: lianpu.Animation.from_track(RIG_T, to_expressions(read_openface(
         write(tmp, "t.csv", TRACK_JUMP)))))
case("anim-gif-budget", "Animation.write", "a GIF of 51 frames of 320 px, max_pixels=320",
     InputError, "x.gif: 51 frames of 16 x 20 px (a GIF holds them all): 16,320 pixels (32 x "
     "max_pixels), over the budget of 10,240",
     lambda tmp: lianpu.Animation.from_keyframes(RIG_T, [(0, "neutral"), (2, "happy")]).write(
         tmp / "x.gif", size=16, max_pixels=320))
case("anim-svg-budget", "Animation.write", "an SVG storing more vertices than max_pixels",
     InputError, "stored frames of",
     lambda tmp: _anim().write(tmp / "x.svg", max_pixels=100))
case("anim-frame-budget", "Animation.write", "a PNG sequence of frames over max_pixels",
     InputError, "size 256 (256 x 320 px): 81,920 pixels, " + BUDGET + " 1,000 pixels",
     lambda tmp: _anim().write(tmp / "frames", max_pixels=1000))


def _streamed(tmp: Path):
    anim = _anim()
    anim.write(tmp / "frames", size=16)
    anim.write(tmp / "x.mp4", size=16)
    return anim


case("anim-streamed", "Animation.write", "a PNG sequence and an MP4", None,
     "written frame by frame: the geometry of all frames (Animation.points) never made",
     _streamed, check=lambda a: ("points" not in a.__dict__) or pytest.fail("points made"))
case("raster-max-layers", "rasterize_makeup", "a makeup of more layers than max_layers",
     InputError, "makeup test_face: 6 layers, " + BUDGET + " 1 layers: ask for less, or "
     "raise it with max_layers=", lambda tmp: rasterize_makeup(MAKE, 16, max_layers=1))
case("render-max-pixels", "write_render", "size 32768 (1.3 billion pixels)", InputError,
     "size 32768 (32768 x 40960 px): 1,342,177,280 pixels, " + BUDGET,
     isolated_in("lianpu.write_render(lianpu.PatternBank({bank}, "
                 "bundled=False).makeup('test_face'), {tmp} + '/x.png', size=32768)"))
SQUARE = np.array([[0, 0], [10, 0], [10, 10], [0, 10]], float)


def _shape(**kw):
    base = {"id": "sq", "label": "a square", "group": "g", "fill": "#d23a22", "opacity": 1.0,
            "fill_rule": "nonzero", "polylines": (SQUARE,)}
    return lianpu.FilledShape(**{**base, **kw})


case("editor-makeup", "EditorModel", "a makeup the bank lacks", PatternError,
     "makeup 'no_such': not in the bank (expected one of",
     lambda tmp: lianpu.EditorModel("no_such"))
case("editor-tol", "EditorModel", "tol -1", InputError,
     "tol: expected a positive number (canvas units), got -1",
     lambda tmp: lianpu.EditorModel("guan_yu", tol=-1))
case("drawing-fill-rule", "FilledShape", "fill_rule 'winding'", InputError,
     "fill_rule: expected one of ('nonzero', 'evenodd'), got 'winding'",
     lambda tmp: lianpu.Drawing.from_shapes([_shape(fill_rule="winding")]))
case("drawing-mixed-geometry", "Drawing.from_shapes", "a polyline shape after a cubic one",
     InputError, "shape 'sq': expected subpaths only (a drawing is all cubics or all polylines)",
     lambda tmp: lianpu.Drawing.from_shapes([_shape(polylines=None,
                                                    subpaths=(np.zeros((1, 4, 2)),)),
                                             _shape()]))
case("drawing-opacity", "Drawing.from_shapes", "opacity 1.5", InputError,
     "opacities: expected one value in [0, 1] per shape",
     lambda tmp: lianpu.Drawing.from_shapes([_shape(opacity=1.5)]))
case("drawing-points", "Drawing.with_points", "points of another layout", InputError,
     "points: expected shape (4, 2), got (5, 2)",
     lambda tmp: lianpu.Drawing.from_shapes([_shape()]).with_points(np.zeros((5, 2))))
case("drawing-nan", "Drawing.with_points", "a NaN point", InputError,
     "points: expected finite coordinates",
     lambda tmp: lianpu.Drawing.from_shapes([_shape()]).with_points(
         np.where(np.eye(4, 2, dtype=bool), np.nan, SQUARE)))
case("frames-points", "Frames", "(4, 2) points, not (F, 4, 2)", InputError,
     "points: expected shape (F, 4, 2), got (4, 2)",
     lambda tmp: lianpu.Frames(lianpu.Drawing.from_shapes([_shape()]), SQUARE))
case("makeup-svg-type", "makeup_svg", "a pattern", InputError,
     "expected a Makeup or a Drawing, got Pattern",
     lambda tmp: lianpu.makeup_svg(PatternBank().pattern("zheng_lian")))
case("plot-type", "plot", "a string", InputError,
     "obj: expected a Pattern, a Makeup or a Drawing, got str",
     lambda tmp: lianpu.plot("guan_yu"))
case("compare-max-cases", "compare", "2 jobs with max_cases=1", InputError,
     "2 jobs (makeups x expressions x intensities x resolutions): 2 jobs, " + BUDGET,
     lambda tmp: lianpu.compare(**{**SWEEP, "intensities": [0.5, 1.0]}, max_cases=1))
CLI_BUDGETS = [
    ("render", ("render", "--bank", str(BANK), "--makeup", "test_face", "--size", "32768",
                "-o", "TMP/x.png"), "size 32768 (32768 x 40960 px)"),
    ("compare-zoom", ("compare", "--makeup", "guan_yu", "--expression", "happy",
                      "--zoom", "500", "--out", "TMP/c"),
     "zooms: 500 at resolution 256 (a crop of 32000 x 32000 px)"),
    ("compare-resolution", ("compare", "--makeup", "guan_yu", "--expression", "happy",
                            "--resolution", "32768", "--out", "TMP/c"),
     "resolutions: 32768 (32768 x 40960 px)"),
    ("check-cell", ("bank", "check", str(BANK), "--cell", "32768", "--sheet", "TMP/s.png"),
     "cell 32768 ("),
    ("animate-size", ("animate", "--bank", str(BANK), "--keyframes", "KEYS", "--size",
                      "32768", "-o", "TMP/x.mp4"), "size 32768 (32768 x 40960 px)"),
    ("animate-frames", ("animate", "--bank", str(BANK), "--keyframes", "KEYS",
                        "--max-frames", "2", "-o", "TMP/x.mp4"),
     "raise it with max_frames= (--max-frames on the command line)"),
    ("animate-fps", ("animate", "--bank", str(BANK), "--keyframes", "KEYS", "--fps", "1e300",
                     "-o", "TMP/x.mp4"), "fps: expected 0.01 to 1000"),
    ("animate-track", ("animate", "--bank", str(BANK), "--openface", "TRACK", "--makeup",
                       "test_face", "-o", "TMP/x.mp4"), "30,000,000,001 frames"),
]


def _capped() -> None:
    import resource

    resource.setrlimit(resource.RLIMIT_AS, (2 << 30, 2 << 30))


def _cli_budget(args):
    # In a child with 2 GB of address space: without its budget, a case exhausts memory.
    def run(tmp: Path):
        keys = write(tmp, "k.toml", _keys(2, 0.08))
        track = write(tmp, "t.csv", TRACK_JUMP)
        argv = [str(tmp / a[4:]) if a.startswith("TMP/") else str(keys) if a == "KEYS"
                else str(track) if a == "TRACK" else a for a in args]
        r = subprocess.run([sys.executable, "-m", "lianpu", *argv], capture_output=True,
                           text=True, timeout=300, preexec_fn=_capped)
        return r.returncode, r.stdout, r.stderr
    return run


for id_, args, fragment in CLI_BUDGETS:
    case(f"cli-budget-{id_}", f"lianpu {args[0]}", " ".join(a for a in args[1:]
                                                             if not a.startswith("/")),
         2, fragment, _cli_budget(args))


# -- the importer: drawings from vector editors ---------------------------------------------
group("importer")

INKSCAPE = TESTS / "data" / "inkscape"
_FACE_D = "M500 20C800 20 900 300 900 620C900 1000 700 1230 500 1230C300 1230 100 1000 100 620C100 300 200 20 500 20Z"  # noqa: E501


def _drawing(*shapes: tuple[str, str, str], polylines: bool = False) -> lianpu.Drawing:
    """A drawing of (id, label, path data) shapes, a face first; fills cycle through hues."""
    items = [("face", "face", _FACE_D), *shapes]
    out = []
    for k, (ident, label, d) in enumerate(items):
        subs = tuple(parse_path(d))
        fill = "#f1d9c4" if k == 0 else "#" + "".join(f"{(f * k) % 256:02x}"
                                                      for f in (37, 91, 53))
        out.append(lianpu.FilledShape(ident, label, ident, fill, 1.0, "nonzero",
                                      subpaths=None if polylines else subs,
                                      polylines=tuple(s[:, 0] for s in subs) if polylines
                                      else None))
    return lianpu.Drawing.from_shapes(out)


_BROW_ACROSS = "M400 500C450 480 550 480 600 500C550 520 450 520 400 500Z"
_DOTS = [(f"dot{k}", "", f"M{150 + 60 * k} 1100h20v20h-20z") for k in range(12)]

case("import-not-a-path", "import_drawing", "path: the number 5", InputError,
     "path: expected an SVG file name or a lianpu.Drawing",
     lambda tmp: lianpu.import_drawing(5, tmp / "out"))
case("import-missing-file", "import_drawing", "a file that does not exist", LianpuError,
     "nope.svg", lambda tmp: lianpu.import_drawing(tmp / "nope.svg", tmp / "out"))
case("import-bad-id", "import_drawing", "id 'Guan Yu'", InputError,
     "id: expected ASCII snake_case", lambda tmp: lianpu.import_drawing(
         INKSCAPE / "layers_css.svg", tmp / "out", id="Guan Yu"))
case("import-bank-id", "import_drawing", "id of a bundled makeup", InputError,
     "is a makeup of the bank already", lambda tmp: lianpu.import_drawing(
         INKSCAPE / "layers_css.svg", tmp / "out", id="guan_yu"))
case("import-exists", "import_drawing", "an existing out_dir, overwrite=False", InputError,
     "exists", lambda tmp: lianpu.import_drawing(INKSCAPE / "layers_css.svg",
                                                 folder_at(tmp / "out"), overwrite=False))
case("import-polylines", "import_drawing", "a polyline drawing", InputError,
     "expected cubic sub-paths", lambda tmp: lianpu.import_drawing(
         _drawing(("b", "brow", _BROW_ACROSS), polylines=True), tmp / "out", id="x"))
case("import-across", "import_drawing", "map.toml makes a shape across the midline a brow",
     InputError, "class 'brow' has one-sided patterns only", lambda tmp: lianpu.import_drawing(
         _drawing(("b", "", _BROW_ACROSS)), tmp / "out", id="x",
         mapping={"classes": {"b": "brow"}}))
case("import-off-canvas", "import_drawing", "a shape outside the head", InputError,
     "shape 'cheek_r' (no label): off the face canvas",
     lambda tmp: lianpu.import_drawing(INKSCAPE / "transforms.svg", tmp / "out"))
case("import-face-only", "import_drawing", "a drawing of the face alone", InputError,
     "no shape to import", lambda tmp: lianpu.import_drawing(_drawing(), tmp / "out", id="x"))
case("import-colours", "import_drawing", "13 fills, more than the roles", InputError,
     "more colours than the makeup's 10 colour roles",
     lambda tmp: lianpu.import_drawing(_drawing(*_DOTS), tmp / "out", id="x"))
MAP_CASES = [  # (id, mapping, fragment)
    ("unknown-field", {"colour": 1}, "mapping.colour: unknown field"),
    ("class", {"classes": {"b": "eyebrows"}}, "classes.b: expected a class"),
    ("landmark-shape", {"landmarks": {"chin": [1.0]}}, "landmarks.chin: expected [x, y]"),
    ("landmark-name", {"landmarks": {"nose_tipp": [1, 2], "chin": [3, 4]}},
     "landmarks.nose_tipp: not a canvas landmark"),
    ("one-landmark", {"landmarks": {"chin": [3, 4]}}, "expected at least two landmarks"),
    ("tolerance", {"pair_tolerance": -1}, "pair_tolerance: expected a number >= 0"),
    ("names", {"name_zh": ""}, "name_zh: expected a non-empty string"),
    ("motion", {"motion": {"b": "stiff"}}, "motion.b: expected one of ['lattice', 'rigid']"),
]
for id_, mapping, fragment in MAP_CASES:
    case(f"import-map-{id_}", "import_drawing", f"mapping {mapping}", InputError, fragment,
         lambda tmp, mapping=mapping: lianpu.import_drawing(
             _drawing(("b", "brow", "M230 470C300 420 400 410 455 440C440 470 330 470 240 505Z")),
             tmp / "out", id="x", mapping=mapping))
case("import-map-not-toml", "import_drawing", "map.toml that is not TOML", InputError,
     "not valid TOML", lambda tmp: lianpu.import_drawing(
         INKSCAPE / "layers_css.svg", tmp / "out", mapping=write(tmp, "map.toml", "a = ")))
case("cli-import-exists", "lianpu import", "--out an existing folder", 2, "exists",
     lambda tmp: cli("import", str(INKSCAPE / "layers_css.svg"), "--out",
                     str(folder_at(tmp / "out"))))


# -- the command line: every failure one line, the conventional status -------------------
group("command line: failures")

KEYS = ('makeup = "test_face"\nfps = 25\n[[keyframe]]\ntime = 0.0\nexpression = "neutral"\n'
        '[[keyframe]]\ntime = 0.08\nexpression = "happy"\n')


def _animate(*args: str, keys: str = KEYS) -> Callable[[Path], tuple[int, str, str]]:
    return lambda tmp: cli("animate", "--bank", str(BANK), "--keyframes",
                           str(write(tmp, "k.toml", keys)), "--size", "16",
                           *[str(tmp / a[4:]) if a.startswith("TMP/") else a for a in args])


case("cli-stride-0", "lianpu animate --stride", "0", 2, "stride: expected an integer >= 1",
     _animate("-o", "TMP/x.svg", "--stride", "0"))
case("cli-expression-empty", "lianpu render --expression", "'' (not neutral)", 2,
     "expression: expected a preset",
     lambda tmp: cli(*RENDER, "-o", str(tmp / "x.png"), "--expression", ""))
case("cli-sheet-suffix", "lianpu bank check --sheet", "x.jpg", 2,
     "--sheet: expected a .png file name",
     lambda tmp: cli("bank", "check", str(BANK), "--sheet", str(tmp / "x.jpg")))
COMPARE_SMALL = ("compare", "--makeup", "guan_yu", "--expression", "happy", "--method",
                 "nearest", "--resolution", "32", "--zoom", "1", "--no-figures", "--jobs", "1")
case("cli-dask-refused", "lianpu compare --dask", "tcp://127.0.0.1:1 (nothing listens)", 2,
     "dask: cannot connect to the scheduler at 'tcp://127.0.0.1:1' within 5 s",
     lambda tmp: cli(*COMPARE_SMALL, "--out", str(tmp / "c"), "--dask", "tcp://127.0.0.1:1"))
case("cli-dask-not-address", "lianpu compare --dask", "'not a url'", 2,
     "dask: expected a scheduler address like tcp://host:8786, got 'not a url'",
     lambda tmp: cli(*COMPARE_SMALL, "--out", str(tmp / "c"), "--dask", "not a url"))


def _raising(error: BaseException, *extra: str):
    def run(tmp: Path):
        with mock.patch("lianpu.cli.main._cmd_aus", side_effect=error):
            return cli(*extra, "aus")
    return run


case("cli-interrupt", "lianpu aus", "Ctrl-C (KeyboardInterrupt)", 130, "lianpu: interrupted",
     _raising(KeyboardInterrupt()))
case("cli-memory", "lianpu aus", "a MemoryError", 1, "lianpu: out of memory",
     _raising(MemoryError()))
case("cli-oserror", "lianpu aus", "an OSError (a file vanished)", 1,
     "lianpu: /x/y: No such file or directory",
     _raising(FileNotFoundError(2, "No such file or directory", "/x/y")))
case("cli-debug", "lianpu --debug aus", "an OSError, with --debug", None,
     "the one line and, before it, the traceback",
     _raising(FileNotFoundError(2, "No such file or directory", "/x/y"), "--debug"),
     check=lambda r: (r[0] == 1 and "Traceback" in r[2] and r[2].rstrip().endswith(
         "lianpu: /x/y: No such file or directory")) or pytest.fail(str(r)))


def _process(stdout, *args: str) -> tuple[int, str, str]:
    r = subprocess.run([sys.executable, "-m", "lianpu", *args], stdout=stdout,
                       stderr=subprocess.PIPE, text=True, timeout=120)
    return r.returncode, "", r.stderr


def _closed_pipe(tmp: Path):
    read, written = os.pipe()
    os.close(read)  # the reader is gone before the first line: `lianpu aus | head -0`
    try:
        return _process(written, "aus")
    finally:
        os.close(written)


case("process-broken-pipe", "python -m lianpu aus | head", "stdout a pipe nobody reads", 141,
     "", _closed_pipe)
def _dev_full(tmp: Path):
    with open("/dev/full", "wb") as full:
        return _process(full, "aus")


case("process-dev-full", "python -m lianpu aus > /dev/full", "stdout on a full device", 1,
     "lianpu: standard output: cannot be written: No space left on device", _dev_full)


def _fifo_run(make_fifo: Callable[[Path], Path], *args: str):
    # In a child with a timeout: before the fix, opening the FIFO waited for a writer forever.
    def run(tmp: Path):
        os.mkfifo(make_fifo(tmp))
        argv = [str(bank_copy(tmp)) if a == "DIR" else str(au_copy(tmp)) if a == "AU" else a
                for a in args]
        r = subprocess.run([sys.executable, "-m", "lianpu", *argv], capture_output=True,
                           text=True, timeout=60, cwd=tmp)
        return r.returncode, r.stdout, r.stderr
    return run


def _bank_fifo(tmp: Path) -> Path:
    return bank_copy(tmp) / "brow" / "brow" / "a.svg"


def _au_fifo(tmp: Path) -> Path:
    path = au_copy(tmp) / "actions" / "AU1R.toml"
    path.unlink()
    return path


case("process-check-fifo", "python -m lianpu bank check DIR", "a FIFO brow/brow/a.svg", 1,
     "a.svg: cannot be read: not a regular file",
     _fifo_run(_bank_fifo, "bank", "check", "DIR", "--sheet", "-"))
case("process-au-fifo", "python -m lianpu aus --au-bank", "a FIFO actions/AU1R.toml", 2,
     "AU1R.toml: cannot be read: not a regular file",
     _fifo_run(_au_fifo, "aus", "--au-bank", "AU"))


# -- the tests ------------------------------------------------------------------------------

def _param(c: Case):
    marks = [pytest.mark.xfail(strict=True, reason=f"known: {c.known}")] if c.known else []
    return pytest.param(c, id=c.id, marks=marks)


@pytest.mark.parametrize("c", [_param(c) for c in CASES])
def test_bad_input(c: Case, tmp_path):
    if isinstance(c.expect, type):
        with pytest.raises(c.expect) as info:
            c.run(tmp_path)
        e = info.value
        assert isinstance(e, LianpuError) and isinstance(e, (ValueError, TypeError, OSError))
        assert c.fragment in str(e), f"{c.fragment!r} not in {str(e)!r}"
    elif isinstance(c.expect, int):
        status, out, err = c.run(tmp_path)
        assert "Traceback" not in err, err
        assert status == c.expect, (status, out, err)
        assert c.fragment in (err if status == 2 else out + err), (out, err)
    else:
        c.check(c.run(tmp_path))


def _outcome(c: Case) -> str:
    if isinstance(c.expect, type):
        return f"`{c.expect.__name__}`"
    if isinstance(c.expect, int):
        return f"exit {c.expect}"
    return "answers"


def _cell(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")


def table() -> str:
    """``tests/BAD_INPUT.md``: every case, grouped, generated from :data:`CASES`."""
    lines = [
        "# Bad input: the cases tried and their outcomes",
        "",
        "Generated from `tests/system/test_reliability_inputs.py` (do not edit by hand: run",
        "`LIANPU_REGENERATE_BAD_INPUT=1 pytest tests/system/test_reliability_inputs.py`, or",
        "`python tests/system/test_reliability_inputs.py`). Every row is a test. *Expected* is the",
        "error type raised (all are `lianpu.errors.LianpuError`, and `ValueError` or",
        "`OSError`), the exit status of a command (2: bad input, 1: the check found",
        "problems, 1 or 130 or 141: the run failed; never a traceback), or a correct",
        "answer; *message* is a fragment the message (for commands: stderr for exit 2,",
        "stdout or stderr otherwise) must contain. Rows marked",
        "**known** are bugs reported to the owners of the files involved; they are strict",
        "expected failures until fixed. The compiled core's own bad-input tests are in",
        "`tests/system/test_bad_input.py`; fuzzing is in `tests/system/test_fuzz.py` and `fuzz/`.",
        "",
        f"{len(CASES)} cases, {sum(bool(c.known) for c in CASES)} known bugs.",
    ]
    groups = list(dict.fromkeys(c.group for c in CASES))
    for g in groups:
        lines += ["", f"## {g}", "", "| case | entry point | input | expected | message |",
                  "| --- | --- | --- | --- | --- |"]
        for c in CASES:
            if c.group != g:
                continue
            expected = _outcome(c) + (f" — **known**: {c.known}" if c.known else "")
            lines.append(f"| `{c.id}` | `{_cell(c.entry)}` | {_cell(c.given)} | "
                         f"{_cell(expected)} | {_cell(c.fragment)} |")
    return "\n".join(lines) + "\n"


def test_table_is_current():
    text = table()
    if REGENERATE:
        TABLE.write_text(text, encoding="utf-8")
    assert TABLE.is_file() and TABLE.read_text(encoding="utf-8") == text, (
        f"{TABLE} is out of date: run LIANPU_REGENERATE_BAD_INPUT=1 pytest "
        "tests/system/test_reliability_inputs.py and review the diff")


# Public names that take no user input worth a case: records the loaders return, an enum.
NOT_FED = {"AUTrack", "ExpressionTrack", "InverseStatus", "ActionUnit", "Layer"}


def test_every_public_name_is_tried():
    tried = {re.split(r"[ .]", c.entry)[0] for c in CASES}
    names = [n for n in lianpu.__all__ if callable(getattr(lianpu, n)) and not (
        isinstance(getattr(lianpu, n), type) and issubclass(getattr(lianpu, n), Exception))]
    # lianpu.animate has its own bad-input and kill tests (tests/animate/test_animation.py).
    names = [n for n in names
             if not getattr(getattr(lianpu, n), "__module__", "").startswith("lianpu.animate")]
    untried = sorted(set(names) - tried - NOT_FED)
    assert not untried, f"public names without a bad-input case: {untried}"
    assert "lianpu" in tried  # and the command line


if __name__ == "__main__":
    TABLE.write_text(table(), encoding="utf-8")
    print(f"wrote {TABLE} ({len(CASES)} cases)")
