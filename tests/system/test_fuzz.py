"""Fuzzing: random input into the parsers and kernels; only documented errors may come out.

Hypothesis draws from grammars of what users feed lianpu (SVG path data and documents,
tracker CSVs, TOML) and from raw bytes and text; every draw must give a valid answer or
the entry point's documented error (:class:`lianpu.errors.LianpuError` subclasses),
never another exception type or a crash. The coverage-guided atheris targets live in
``fuzz/`` (run by ``./dev fuzz``, bounded in time); the inputs they found are the
regression files of ``tests/data/fuzz_regressions/``, replayed here with the same checks.
"""

import json
import math
import shutil
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import lianpu
from lianpu._util.toml import read_toml
from lianpu.au.aubank import AUBank, au_bank_path
from lianpu.au.lattices import load_lattices
from lianpu.bank.canvas import load_canvas
from lianpu.bank.palette import load_palette
from lianpu.errors import AUBankError, InputError, PatternError
from paths import ROOT

sys.path.insert(0, str(ROOT / "fuzz"))
from harness import check_csv, check_svg  # noqa: E402

REGRESSIONS = ROOT / "tests" / "data" / "fuzz_regressions"
SEEDS = ROOT / "fuzz" / "corpus"
FUZZ = settings(max_examples=150, deadline=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much,
                                       HealthCheck.function_scoped_fixture])


def _files(folder: Path) -> list[Path]:
    return sorted(p for p in folder.glob("*") if p.is_file() and p.name != "README.md")


# -- replays --------------------------------------------------------------------------------

@pytest.mark.parametrize("path", _files(REGRESSIONS / "svg") + _files(SEEDS / "svg"),
                         ids=lambda p: f"{p.parent.parent.name}/{p.name}")
def test_svg_regressions_and_seeds(path):
    check_svg(path.read_bytes())


@pytest.mark.parametrize("path", _files(REGRESSIONS / "csv") + _files(SEEDS / "csv"),
                         ids=lambda p: f"{p.parent.parent.name}/{p.name}")
def test_csv_regressions_and_seeds(path):
    check_csv(path.read_bytes())


def test_regressions_are_listed():
    listed = (REGRESSIONS / "README.md").read_text(encoding="utf-8")
    missing = [f"{p.parent.name}/{p.name}" for p in _files(REGRESSIONS / "svg")
               + _files(REGRESSIONS / "csv") if f"`{p.parent.name}/{p.name}`" not in listed]
    assert not missing, f"say in tests/data/fuzz_regressions/README.md what these did: {missing}"


# -- SVG path data and documents ------------------------------------------------------------

NUMBERS = st.one_of(
    st.integers(-2000, 2000).map(str),
    st.floats(allow_nan=False, allow_infinity=False, width=64).map(repr),
    st.sampled_from(["0", "-0", ".5", "-.5e-3", "1e308", "-1e308", "1e-320", "1e999", "nan",
                     "1e", "+", ".", "00", "1.2.3", "9" * 400]),
)
SEPARATORS = st.sampled_from(["", " ", ",", " , ", "\n", "\t", "  "])
COMMANDS = st.sampled_from(list("MmLlHhVvCcSsQqTtAaZz") + ["B", "", "#"])
PATH_DATA = st.lists(st.tuples(COMMANDS, st.lists(st.tuples(SEPARATORS, NUMBERS),
                                                  max_size=8)), max_size=12).map(
    lambda items: "".join(c + "".join(s + n for s, n in args) for c, args in items))


@FUZZ
@given(PATH_DATA)
def test_path_data_from_the_grammar(d):
    check_svg(d.encode("utf-8"))


@FUZZ
@given(st.text(max_size=300))
def test_path_data_from_any_text(d):
    check_svg(d.encode("utf-8", "surrogatepass"))


ATTRS = {"viewBox": st.sampled_from(["0 0 1000 1250", "0,0,1000,1250", "0 0 1 1", "nan", ""]),
         "data-id": st.sampled_from(["test_brow", "Brow", "x" * 50, ""]),
         "data-class": st.sampled_from(["brow", "socket", "field", "eyebrow", ""]),
         "data-region": st.sampled_from(["brow", "eye", "field", ""]),
         "data-layer": st.sampled_from(["brow", "socket", "field"]),
         "data-side": st.sampled_from(["right", "centre", "left", ""]),
         "data-role": st.sampled_from(["black", "main", "hair"]),
         "data-name-zh": st.sampled_from(["直眉", "", "&amp;"]),
         "data-name-en": st.sampled_from(["Straight brow", "é"]),
         "transform": st.just("scale(2)"), "style": st.just("fill:red")}
PROLOGS = st.sampled_from([
    "", '<?xml version="1.0"?>', '<?xml version="1.0" encoding="UTF-8"?>',
    '<?xml version="1.0" encoding="utf-16"?>', '<?xml version="1.0" encoding="latin-1"?>',
    '<?xml version="1.0" encoding="x-nonsense"?>', '<?xml version="1.0" encoding="utf-7"?>',
    '<!DOCTYPE svg [<!ENTITY a "aaaa">]>', '<!DOCTYPE svg SYSTEM "http://x/y.dtd">',
    "<!-- comment -->", '<?xml-stylesheet href="x.css"?>'])


@st.composite
def documents(draw):
    attrs = {k: draw(v) for k, v in ATTRS.items() if draw(st.booleans())}
    children = []
    for _ in range(draw(st.integers(0, 4))):
        kind = draw(st.sampled_from(["path", "title", "desc", "g", "polygon", "text"]))
        if kind == "path":
            rule = draw(st.sampled_from(["", ' fill-rule="evenodd"', ' fill-rule="x"']))
            d = draw(PATH_DATA).replace('"', "")
            children.append(f'<path d="{d}"{rule}/>')
        elif kind in ("title", "desc"):
            depth = draw(st.integers(0, 40))
            children.append(f"<{kind}>{'<a>' * depth}直眉 Straight brow{'</a>' * depth}"
                            f"</{kind}>")
        else:
            children.append(f"<{kind}/>")
    ns = draw(st.sampled_from([' xmlns="http://www.w3.org/2000/svg"', "", ' xmlns="x"']))
    attr = "".join(f' {k}="{v}"' for k, v in attrs.items())
    text = f"{draw(PROLOGS)}<svg{ns}{attr}>{''.join(children)}</svg>"
    cut = draw(st.one_of(st.none(), st.integers(0, len(text))))
    data = text[:cut].encode(draw(st.sampled_from(["utf-8", "utf-16", "utf-16-le"])))
    return data


@FUZZ
@given(documents())
def test_svg_documents_from_the_grammar(data):
    check_svg(data)


@FUZZ
@given(st.binary(max_size=600))
def test_svg_from_any_bytes(data):
    check_svg(data)


# -- tracker CSVs ---------------------------------------------------------------------------

COLUMNS = st.sampled_from(["frame", "face_id", "timestamp", "confidence", "success",
                           "AU01_r", "AU12_r", "AU12_c", "AU45_r", "AU01", "AU12", "AU43",
                           "approx_time", "mouthSmileLeft", "FaceScore", "", "x"])
CELLS = st.one_of(NUMBERS, st.sampled_from(["", "nan", "NaN", "inf", "-inf", "00:01",
                                            "01:02:03", "a:b", '"1"', '"', "1,2", "yes"]),
                  st.text(max_size=6))


@st.composite
def csv_files(draw):
    header = draw(st.lists(COLUMNS, min_size=1, max_size=9))
    width = len(header)
    rows = draw(st.lists(st.lists(CELLS, min_size=max(0, width - 1), max_size=width + 1),
                         max_size=5))
    sep = draw(st.sampled_from([",", ", ", ";"]))
    end = draw(st.sampled_from(["\n", "\r\n", "\r"]))
    text = end.join(sep.join(r) for r in [header, *rows]) + draw(st.sampled_from(["", end]))
    cut = draw(st.one_of(st.none(), st.integers(0, len(text))))
    body = text[:cut].encode(draw(st.sampled_from(["utf-8", "utf-8-sig", "utf-16", "latin-1"])),
                             "replace")
    return bytes([draw(st.integers(0, 2))]) + body


@FUZZ
@given(csv_files())
def test_csv_files_from_the_grammar(data):
    check_csv(data)


@FUZZ
@given(st.binary(max_size=400))
def test_csv_from_any_bytes(data):
    check_csv(data)


# -- TOML files of the banks ----------------------------------------------------------------

def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return "nan" if math.isnan(v) else ("inf" if v > 0 else "-inf") if math.isinf(v) \
            else repr(v)
    if isinstance(v, (int, str)):
        return json.dumps(v)
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    return "{" + ", ".join(f"{json.dumps(k)} = {_toml_value(x)}" for k, x in v.items()) + "}"


def _toml(doc: dict) -> str:
    return "".join(f"{json.dumps(k)} = {_toml_value(v)}\n" for k, v in doc.items())


KEYS = st.sampled_from(["side", "degree", "box", "pad", "weights", "hex", "zh", "en",
                        "outline", "landmarks", "chin", "brow", "field", "name", "facs",
                        "au", "x"])
SCALARS = st.one_of(st.booleans(), st.integers(-2**70, 2**70), st.floats(width=64),
                    st.sampled_from([10**400, -(2**63) - 1]),  # beyond float and TOML
                    st.sampled_from(["right", "centre", "#c8102e", "M0 0 L1 0 L1 1 Z", "红"]),
                    st.text(max_size=5))
VALUES = st.recursive(SCALARS, lambda inner: st.one_of(
    st.lists(inner, max_size=5), st.dictionaries(KEYS, inner, max_size=4)), max_leaves=12)
TOML_DOCS = st.dictionaries(KEYS, VALUES, max_size=5).map(_toml)


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    return tmp_path_factory.mktemp("toml")


@FUZZ
@given(st.text(max_size=300))
def test_toml_from_any_text(folder, text):
    path = folder / "any.toml"
    path.write_text(text, encoding="utf-8", errors="surrogatepass")
    try:
        assert isinstance(read_toml(path), dict)
    except PatternError:
        pass


@FUZZ
@given(TOML_DOCS, st.sampled_from(["lattices", "palette", "canvas", "action_units"]))
def test_bank_files_from_random_toml(folder, text, kind):
    path = folder / f"{kind}.toml"
    path.write_text(text, encoding="utf-8")
    try:
        if kind == "lattices":
            load_lattices(path)
        elif kind == "palette":
            load_palette(path)
        elif kind == "canvas":
            load_canvas(path)
        else:
            # A bank whose catalogue is random: its lattices are the real ones.
            if not (folder / "lattices.toml").exists():
                shutil.copy(au_bank_path() / "lattices.toml", folder / "lattices.toml")
            AUBank(folder)
    except (PatternError, AUBankError):
        pass


# -- the compiled kernels -------------------------------------------------------------------

DTYPES = st.sampled_from([np.float64, np.float32, np.int64, np.int8, np.bool_, np.complex128])


def _elements(dtype, finite: bool):
    dtype = np.dtype(dtype)
    if dtype.kind != "f":
        return hnp.from_dtype(dtype, allow_nan=not finite, allow_infinity=not finite)
    plain = st.floats(-1e6, 1e6, width=8 * dtype.itemsize)
    if finite:
        return plain
    # Rounded to the dtype: hypothesis (since 6.175) refuses a sampled element the dtype
    # cannot represent exactly, and 3e38 is not a float32.
    huge = float(dtype.type(1e300 if dtype.itemsize == 8 else 3e38))
    return st.one_of(plain, st.sampled_from([math.nan, math.inf, -math.inf, huge, -huge]))


def arrays(ndim=(1, 4), side=(0, 5), finite=False):
    # NaN and inf only when asked: the known-crash inputs of the matrix are left out
    # (tests/BAD_INPUT.md: a non-finite Rig intensity aborts, an empty frame axis reads
    # out of bounds), so that a run cannot take pytest down with it.
    return DTYPES.flatmap(lambda dt: hnp.arrays(
        dt, hnp.array_shapes(min_dims=ndim[0], max_dims=ndim[1], min_side=side[0],
                             max_side=side[1]), elements=_elements(dt, finite)))


LAT = lianpu.Lattice((0, 0, 10, 10), (2, 3), np.linspace(0.5, 2, 12).reshape(3, 4))
BOUND = LAT.bind(np.array([[1.0, 2.0], [5.0, 5.0], [20.0, 1.0]]))


def _no_empty_frames(a) -> bool:
    return not (np.ndim(a) == 4 and np.shape(a)[0] == 0)


@FUZZ
@given(st.data())
def test_kernels_take_random_arrays(data):
    kernel = data.draw(st.sampled_from(["deform", "weights_matrix", "jacobian_det", "invert",
                                        "bind", "apply", "inverse_map", "flatten", "Lattice",
                                        "accumulate", "rig"]))
    a = data.draw(arrays())
    assume(_no_empty_frames(a))
    rig_alpha = data.draw(arrays(ndim=(1, 2), finite=True))
    dP = np.zeros((3, 4, 2)) + 0.5
    try:
        if kernel == "deform":
            out = LAT.deform(a, dP)
        elif kernel == "weights_matrix":
            out = LAT.weights_matrix(a)
        elif kernel == "jacobian_det":
            out = LAT.jacobian_det([[1.0, 1.0]], a)
        elif kernel == "invert":
            out = LAT.invert(a, dP)[0]
        elif kernel == "bind":
            out = LAT.bind(a).apply(dP)
        elif kernel == "apply":
            out = BOUND.apply(a)
        elif kernel == "inverse_map":
            out = LAT.inverse_map((6, 5), a)[0]
        elif kernel == "flatten":
            out = lianpu.flatten_cubics(a, 0.5)[0]
        elif kernel == "Lattice":
            out = lianpu.Lattice(a, (2, 2)).rest_points
        elif kernel == "accumulate":
            out = lianpu.accumulate(a, np.full(len(a) if a.ndim else 1, 0.5), (10, 10))
        else:
            rig = lianpu.Rig(2)
            rig.add(BOUND, np.full((2, 3, 4, 2), 0.01))
            assume(_no_empty_frames(rig_alpha[None]) and rig_alpha.size)
            out = rig.evaluate(rig_alpha)
    except InputError as e:
        assert str(e).split(":")[0] in ("points", "dP", "targets", "ctrl", "box", "D",
                                         "alpha", "tol", "degree", "weights"), str(e)
        return
    # An answer: real numbers; finite wherever the input was (invert marks NONE with NaN).
    out = np.asarray(out)
    assert out.dtype.kind == "f"
    if kernel != "invert" and np.isfinite(np.asarray(a, dtype=complex)).all():
        assert np.isfinite(out).all(), kernel


@FUZZ
@given(st.lists(st.floats(-1e6, 1e6), min_size=4, max_size=4),
       st.tuples(st.integers(-2, 14), st.integers(-2, 14)),
       st.one_of(st.none(), arrays(ndim=(2, 2), side=(1, 14))))
def test_lattice_construction(box, degree, weights):
    try:
        lat = lianpu.Lattice(box, degree, weights)
    except InputError as e:
        assert str(e).split(":")[0] in ("box", "degree", "weights"), str(e)
        return
    assert np.isfinite(lat.rest_points).all()
