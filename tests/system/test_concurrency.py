"""Many threads on the compiled kernels, many processes on one folder.

The kernels release the GIL around their whole inner loops (docs/reference/kernels.md), so threads
really run them at once. Shared read-only inputs must give results bit-identical to the
single-threaded ones, leave the inputs as they were, and let nothing of one call (scratch
buffers, ``out`` arrays) leak into another. Processes that render and write into the same
folder must never leave a file that is half one thing, or silently replace one another's
new file.
"""

import json
import os
import subprocess
import sys
import textwrap
import threading
import time
from concurrent.futures import ThreadPoolExecutor

import cv2
import numpy as np
import pytest

import lianpu
from paths import TESTS

THREADS = 12
ROUNDS = 4  # calls of every kernel per thread
DATA = TESTS / "data" / "bank"


@pytest.fixture(scope="module")
def shared():
    """Inputs every thread reads, frozen, and their single-threaded results."""
    rng = np.random.default_rng(7)
    lat = lianpu.Lattice((0, 0, 100, 120), (3, 4), rng.uniform(0.5, 2.0, (4, 5)))
    pts = rng.uniform(-10, 110, (20000, 2))
    dP = rng.normal(0, 4, (4, 5, 2))
    frames = rng.normal(0, 4, (3, 4, 5, 2))
    bound = lat.bind(pts)
    targets = lat.deform(pts[:3000], dP)
    theta = rng.uniform(0, 2 * np.pi, (400, 4))
    cubics = np.stack([np.cos(theta), np.sin(theta)], axis=-1) * rng.uniform(5, 80, (400, 4, 1))
    D = rng.normal(0, 0.05, (16, 4, 5, 2))
    alpha = rng.uniform(0, 1, (5, 16))
    rig = lianpu.Rig(16)
    rig.add(bound, D)
    rig.add(lianpu.Lattice((20, 20, 80, 90), (2, 2)).bind(pts[::3]), D[:, :3, :3])
    inputs = {"pts": pts, "dP": dP, "frames": frames, "targets": targets, "cubics": cubics,
              "D": D, "alpha": alpha}
    for a in inputs.values():
        a.flags.writeable = False  # a kernel writing to its input would fail loudly
    calls = {
        "deform": lambda: lat.deform(pts, dP),
        "deform frames": lambda: lat.deform(pts, frames),
        "bind.apply": lambda: bound.apply(frames),
        "jacobian_det": lambda: lat.jacobian_det(pts[:5000], dP),
        "invert": lambda: lat.invert(targets, dP),
        "inverse_map": lambda: lat.inverse_map((96, 80), dP, rect=(0, 0, 100, 120),
                                               return_status=True),
        "flatten_cubics": lambda: lianpu.flatten_cubics(cubics, 0.05),
        "accumulate": lambda: lianpu.accumulate(D, alpha, (100, 120)),
        "Rig.evaluate": lambda: rig.evaluate(alpha),
    }
    expected = {name: call() for name, call in calls.items()}
    copies = {name: np.array(a) for name, a in inputs.items()}
    return calls, expected, inputs, copies


def _same(got, want) -> bool:
    got = got if isinstance(got, tuple) else (got,)
    want = want if isinstance(want, tuple) else (want,)
    return len(got) == len(want) and all(
        np.array_equal(np.asarray(a), np.asarray(b), equal_nan=True)
        for a, b in zip(got, want, strict=True))


def test_threads_agree_bit_for_bit_and_leave_inputs_alone(shared):
    calls, expected, inputs, copies = shared
    names = list(calls) * ROUNDS
    start = threading.Barrier(THREADS)

    def work(k: int) -> list[str]:
        start.wait()  # every thread in the kernels at the same moment
        order = names[k % len(names):] + names[:k % len(names)]  # different mixes
        return [name for name in order if not _same(calls[name](), expected[name])]

    with ThreadPoolExecutor(THREADS) as pool:
        wrong = [name for bad in pool.map(work, range(THREADS)) for name in bad]
    assert not wrong, f"results differ from the single-threaded ones: {sorted(set(wrong))}"
    for name, a in inputs.items():
        assert np.array_equal(a, copies[name]), f"{name} changed"


def test_out_arrays_of_threads_stay_their_own(shared):
    calls, expected, inputs, _ = shared
    rng = np.random.default_rng(8)
    lat = lianpu.Lattice((0, 0, 100, 120), (3, 4))
    pts = inputs["pts"]
    dPs = rng.normal(0, 4, (THREADS, 4, 5, 2))
    want = [lat.deform(pts, d) for d in dPs]
    start = threading.Barrier(THREADS)

    def work(k: int) -> bool:
        out = np.full_like(pts, np.nan)
        start.wait()
        ok = True
        for _ in range(ROUNDS):
            result = lat.deform(pts, dPs[k], out=out)
            ok &= np.shares_memory(result, out) and np.array_equal(out, want[k])
        return ok

    with ThreadPoolExecutor(THREADS) as pool:
        assert all(pool.map(work, range(THREADS)))


@pytest.mark.parametrize("kernel", ["deform", "flatten_cubics", "Rig.evaluate",
                                    "inverse_map", "SegmentGrid.distances"])
def test_the_gil_is_released(kernel):
    # While a long kernel call runs, another Python thread keeps ticking; a held GIL would
    # stop it for the whole call.
    rng = np.random.default_rng(9)
    lat = lianpu.Lattice((0, 0, 100, 100), (5, 5))
    dP = rng.normal(0, 3, (6, 6, 2))
    # Sizes for calls of some tens of milliseconds (more under the sanitizers).
    if kernel == "deform":
        fine = lianpu.Lattice((0, 0, 100, 100), (12, 12))
        pts = rng.uniform(0, 100, (2_000_000, 2))
        dP12 = rng.normal(0, 3, (13, 13, 2))
        call = lambda: fine.deform(pts, dP12)  # noqa: E731
    elif kernel == "flatten_cubics":
        cubics = rng.uniform(0, 1000, (20_000, 4, 2))
        call = lambda: lianpu.flatten_cubics(cubics, 0.02)  # noqa: E731
    elif kernel == "Rig.evaluate":
        rig = lianpu.Rig(8)
        rig.add(lat.bind(rng.uniform(0, 100, (400_000, 2))), rng.normal(0, 0.01, (8, 6, 6, 2)))
        alpha = rng.uniform(0, 1, (12, 8))
        call = lambda: rig.evaluate(alpha)  # noqa: E731
    elif kernel == "SegmentGrid.distances":
        starts = rng.uniform(0, 1000, (100_000, 2))
        grid = lianpu._core.SegmentGrid(starts, starts + rng.normal(0, 1, (100_000, 2)))
        queries = rng.uniform(0, 1000, (300_000, 2))
        call = lambda: grid.distances(queries)  # noqa: E731
    else:
        call = lambda: lat.inverse_map((3072, 3072), dP, rect=(0, 0, 100, 100))  # noqa: E731
    ticks: list[float] = []
    stop = threading.Event()

    def ticker():
        while not stop.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    t = threading.Thread(target=ticker)
    t.start()
    calls: list[tuple[float, float]] = []
    try:
        time.sleep(0.02)
        while sum(b - a for a, b in calls) < 0.25:  # calls long enough to see, in all
            t0 = time.perf_counter()
            call()
            calls.append((t0, time.perf_counter()))
    finally:
        stop.set()
        t.join()
    # The ticker reads the clock holding the GIL: a tick inside a call proves it was free.
    # (Not near the ends: the threads may switch just before a call starts or ends.)
    margin = 0.003
    during = sum(1 for x in ticks for a, b in calls if a + margin < x < b - margin)
    assert during >= 3, (f"{kernel}: the other thread ticked {during} times during "
                         f"{len(calls)} calls: the GIL was held")


# -- who may change a compiled object while another thread reads it -------------------------

# Every public attribute of every compiled class, as a reader or a mutator. Lattice and
# BoundPoints never change after construction; a Rig changes (add) until its first
# evaluate, which freezes it (the class docstrings). A new attribute must be put here, so
# that its thread safety is decided and raced below.
READERS = {
    "Lattice": {"box", "degree", "shape", "weights", "rest_points", "weights_matrix", "deform",
                "jacobian_det", "invert", "inverse_map", "bind"},
    "BoundPoints": {"lattice", "points", "apply"},
    "Rig": {"aus", "size", "classes", "offsets", "frozen", "evaluate"},
    "SegmentGrid": {"segments", "distances"},
}
MUTATORS = {"Lattice": set(), "BoundPoints": set(), "Rig": {"add"}, "SegmentGrid": set()}


def test_every_compiled_attribute_is_a_reader_or_a_mutator():
    core = lianpu._core
    classes = {name for name, v in vars(core).items()
               if isinstance(v, type) and not hasattr(v, "__members__")}  # not the enum
    assert classes == set(READERS)
    for name, readers in READERS.items():
        cls = getattr(core, name)
        assert {a for a in dir(cls) if not a.startswith("_")} == readers | MUTATORS[name], name
        for attr in readers:
            if isinstance(getattr(cls, attr), property):
                assert getattr(cls, attr).fset is None, f"{name}.{attr} can be set"


# Two threads add classes while two evaluate and one reads every other attribute, round
# after round, in a child process (a race that corrupts memory may crash it). The first
# evaluate freezes the Rig, so every evaluate of a round must give the single-threaded
# result of a Rig holding exactly the classes that were added (in their offsets' order).
RACE = textwrap.dedent("""
    import json, random, threading, time
    import numpy as np, lianpu
    from lianpu.errors import InputError

    AUS, ROUNDS, EVALS = 5, 30, 4
    rng = np.random.default_rng(11)
    classes = []
    for k in range(13):
        lat = lianpu.Lattice((0, 0, 100 + k, 80), (2 + k % 3, 3))
        classes.append((lat.bind(rng.uniform(-5, 110, (1500, 2))),
                        rng.normal(0, 0.05, (AUS,) + lat.shape + (2,))))
    alpha = rng.uniform(0, 1, (3, AUS))
    wrong, added, refused, seen = [], [], 0, set()

    def evaluated(order):
        rig = lianpu.Rig(AUS)
        for k in order:
            rig.add(*classes[k])
        return rig.evaluate(alpha)

    for r in range(ROUNDS):
        rig = lianpu.Rig(AUS)
        rig.add(*classes[0])
        offsets = {0: 0}  # offset -> class
        results, stop = [], threading.Event()
        start = threading.Barrier(5)

        def adder(mine):
            global refused
            start.wait()
            for k in mine:
                try:
                    offsets[rig.add(*classes[k])] = k
                except InputError as e:
                    refused += 1
                    if "frozen" not in str(e):
                        wrong.append(f"round {r}: {e}")
                time.sleep(0)  # let the others in

        def evaluator():
            start.wait()
            time.sleep(random.Random(r).uniform(0, 0.002))  # some adds first, or none
            for _ in range(EVALS):
                results.append(rig.evaluate(alpha))

        def reader():
            start.wait()
            while not stop.is_set():
                o = rig.offsets
                ok = (o[0] == 0 and o == sorted(set(o)) and len(o) <= len(classes)
                      and rig.size >= o[-1] and rig.aus == AUS and rig.classes >= 1)
                seen.add(rig.frozen)
                if not ok:
                    wrong.append(f"round {r}: offsets {o}, size {rig.size}")

        threads = [threading.Thread(target=adder, args=(range(1, 13, 2),)),
                   threading.Thread(target=adder, args=(range(2, 13, 2),)),
                   threading.Thread(target=evaluator), threading.Thread(target=evaluator),
                   threading.Thread(target=reader)]
        for t in threads:
            t.start()
        for t in threads[:-1]:
            t.join()
        stop.set()
        threads[-1].join()
        want = evaluated([offsets[o] for o in sorted(offsets)])
        added.append(len(offsets))
        if len(results) != 2 * EVALS or not all(np.array_equal(x, want) for x in results):
            wrong.append(f"round {r}: {len(offsets)} classes added, results differ")
    print(json.dumps({"wrong": wrong, "added": added, "refused": refused,
                      "seen": sorted(seen)}))
""")


def test_rig_add_races_every_reader():
    r = subprocess.run([sys.executable, "-c", RACE], capture_output=True, text=True,
                       timeout=120)
    assert r.returncode == 0, f"exit {r.returncode}: {r.stderr[-2000:]}"
    result = json.loads(r.stdout.splitlines()[-1])
    assert not result["wrong"], result["wrong"][:5]
    # The race happened: some adds came before an evaluate and some were refused after one.
    assert max(result["added"]) > 1 and result["refused"] > 0, result


# -- processes writing into one folder ----------------------------------------------------

WORKER = textwrap.dedent("""
    import json, sys, time
    from pathlib import Path
    import lianpu
    from lianpu._util.files import write_atomic
    from lianpu.errors import InputError
    from lianpu.render.files import write_render

    folder, me, go = Path(sys.argv[1]), int(sys.argv[2]), Path(sys.argv[3])
    makeup = lianpu.PatternBank(sys.argv[4], bundled=False).makeup("test_face")
    mine = f"writer {me}\\n".encode() * 100_000  # long enough for the writes to overlap
    print("ready", flush=True)
    while not go.exists():
        time.sleep(0.0005)
    result = {"race": None}
    try:
        write_atomic(folder / "race.txt", mine, overwrite=False)  # all create one new file
        result["race"] = "wrote"
    except InputError as e:
        result["race"] = "refused" if "exists" in str(e) else str(e)
    for k in range(6):
        write_render(makeup, folder / "shared.png", size=24 + 8 * me, overwrite=True)
        write_render(makeup, folder / "shared.svg", size=24 + 8 * me, overwrite=True)
        write_render(makeup, folder / f"own-{me}-{k}.png", size=24)
    print(json.dumps(result), flush=True)
""")


def _valid_png(data: bytes, widths) -> bool:
    image = cv2.imdecode(np.frombuffer(data, np.uint8), cv2.IMREAD_UNCHANGED)
    return image is not None and image.shape[1] in widths


def test_processes_writing_one_folder_never_corrupt_a_file(tmp_path):
    folder, go = tmp_path / "out", tmp_path / "go"
    n = 4
    procs = [subprocess.Popen([sys.executable, "-c", WORKER, str(folder), str(k), str(go),
                               str(DATA)], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                              text=True) for k in range(n)]
    try:
        for p in procs:
            assert p.stdout.readline().strip() == "ready", p.stderr.read()
        go.touch()
        # Read the shared files while they are being replaced: every read is one whole file.
        seen = 0
        while any(p.poll() is None for p in procs):
            for name in ("shared.png", "shared.svg"):
                try:
                    data = (folder / name).read_bytes()
                except FileNotFoundError:
                    continue
                seen += 1
                if name.endswith(".png"):
                    assert _valid_png(data, [24 + 8 * k for k in range(n)]), "a torn PNG"
                else:
                    assert data.rstrip().endswith(b"</svg>"), "a torn SVG"
        results = []
        for p in procs:
            out, err = p.communicate(timeout=120)
            assert p.returncode == 0, err
            results.append(json.loads(out.splitlines()[-1]))
    finally:
        for p in procs:
            if p.poll() is None:
                p.kill()
    # Exactly one process created race.txt; the others were refused, not silently replacing
    # it (a check-then-rename lets all of them "win", one after the other).
    races = sorted(r["race"] for r in results)
    assert races == ["refused"] * (n - 1) + ["wrote"], races
    lines = set((folder / "race.txt").read_text().splitlines())
    assert len(lines) == 1 and (folder / "race.txt").stat().st_size == 9 * 100_000
    names = sorted(os.listdir(folder))
    want = sorted(["race.txt", "shared.png", "shared.svg"]
                  + [f"own-{k}-{j}.png" for k in range(n) for j in range(6)])
    assert names == want, f"stray files: {sorted(set(names) - set(want))}"
    assert all(_valid_png((folder / f).read_bytes(), [24]) for f in names if f.startswith("own"))
    assert seen > 0
