"""The comparison sweep: schema, determinism, no silent overwrite, CLI, Dask = serial."""

import csv
import math
import os
from pathlib import Path

import pytest

import lianpu
from lianpu.cli.main import main
from lianpu.comparison.sweep import COLUMNS, REGION_COLUMNS, compare, equal_tables, read_csv
from lianpu.errors import InputError

SMALL = dict(zooms=(1, 4))
CASE = ("guan_yu", ["angry", "neutral"], [0.5, 1.0], ["nearest", "bilinear", "tps"], 64)


@pytest.fixture(scope="module")
def serial(tmp_path_factory):
    out = tmp_path_factory.mktemp("serial")
    rows = compare(*CASE, out=out, **SMALL)
    return out, rows


def test_exported():
    assert lianpu.compare is compare


def test_schema(serial):
    out, rows = serial
    assert len(rows) == 1 * 2 * 2 * 3 * 1 * 2
    with open(out / "compare.csv", newline="") as f:
        header = next(csv.reader(f))
    assert tuple(header) == COLUMNS
    for col in ("makeup", "expression", "intensity", "method", "resolution", "zoom", "psnr",
                "ssim", "seconds"):
        assert col in header
    with open(out / "regions.csv", newline="") as f:
        assert tuple(next(csv.reader(f))) == REGION_COLUMNS
    regions = read_csv(out / "regions.csv")
    assert {r["colour"] for r in regions} >= {"#a52a22", "#ffffff"}  # face red, background
    back = read_csv(out / "compare.csv")
    assert equal_tables(back, rows)
    assert {r["zoom"] for r in back} == {1, 4}
    figures = sorted(p.name for p in (out / "figures").iterdir())
    assert "metrics-vs-intensity.png" in figures
    assert "crops-guan_yu-angry.png" in figures


def test_values(serial):
    _, rows = serial
    for r in rows:
        assert 0 <= r["ssim"] <= 1 and r["seconds"] >= 0
        if r["expression"] == "neutral" and r["zoom"] == 1 and r["method"] != "field_remap":
            assert r["psnr"] == math.inf and r["ssim"] == 1.0  # the identity warp is exact
    angry = [r for r in rows if r["expression"] == "angry" and r["zoom"] == 1]
    assert all(r["psnr"] < 60 for r in angry)
    # More intensity, more error.
    for m in ("nearest", "bilinear", "tps"):
        lo, hi = (next(r for r in angry if r["method"] == m and r["intensity"] == i)
                  for i in (0.5, 1.0))
        assert hi["psnr"] < lo["psnr"]


def test_stage_timings_add_up_per_job(serial):
    # Each job (makeup, expression, intensity, size) reports one render time covering its
    # zoom-1 truth; every row its own warp and measurement.
    _, rows = serial
    jobs = {}
    for r in rows:
        jobs.setdefault((r["makeup"], r["expression"], r["intensity"], r["resolution"]),
                        []).append(r)
    assert len(jobs) == 4
    for job in jobs.values():
        assert len({r["render_seconds"] for r in job}) == 1
        assert len({r["vector_seconds"] for r in job}) == 1
        assert job[0]["render_seconds"] >= job[0]["vector_seconds"] > 0
        assert all(r["metrics_seconds"] > 0 and r["seconds"] >= 0 for r in job)
        # A method's warp is timed once and shared by its zooms.
        for m in {r["method"] for r in job}:
            assert len({r["seconds"] for r in job if r["method"] == m}) == 1


def test_rerun_is_deterministic_and_refuses_overwrite(serial, tmp_path):
    out, rows = serial
    with pytest.raises(InputError, match="exists; pass overwrite=True"):
        compare(*CASE, out=out, overwrite=False, **SMALL)
    again = compare(*CASE, out=out, figures=False, **SMALL)  # the default replaces it
    assert equal_tables(rows, again)
    assert equal_tables(rows, read_csv(out / "compare.csv"))


def test_local_processes_equal_serial(serial):
    _, rows = serial
    assert equal_tables(rows, compare(*CASE, jobs=2, **SMALL))


def test_dask_local_cluster_equals_serial(serial):
    distributed = pytest.importorskip("distributed")
    _, rows = serial
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        # The scheduler address, as for a real cluster.
        got = compare(*CASE, dask=cluster.scheduler_address, **SMALL)
    assert equal_tables(rows, got)
    with pytest.raises(InputError, match="dask: expected True, a scheduler address"):
        compare(*CASE, dask=3, **SMALL)


@pytest.mark.skipif(not Path("/proc/self/environ").exists(), reason="reads /proc")
def test_local_cluster_workers_start_with_the_malloc_thresholds():
    # glibc reads MALLOC_* when a process starts: the workers' initial environment (what
    # /proc/PID/environ keeps) must have them, and this process's must be left as it was.
    distributed = pytest.importorskip("distributed")
    from lianpu.comparison.sweep import WORKER_ENV, local_cluster

    before = dict(os.environ)

    def initial_environment():
        return dict(line.split("=", 1) for line in
                    Path("/proc/self/environ").read_text().split("\0") if "=" in line)

    with local_cluster(2) as cluster, distributed.Client(cluster) as client:
        seen = client.run(initial_environment)
    assert len(seen) == 2
    for env in seen.values():
        assert {k: env.get(k) for k in WORKER_ENV} == WORKER_ENV
    # (Dask's own marker for its child processes' titles aside.)
    after = {k: v for k, v in os.environ.items() if k != "__DASK_PARENT_PID"}
    assert after == {k: v for k, v in before.items() if k != "__DASK_PARENT_PID"}


@pytest.mark.parametrize("kwargs, message", [
    (dict(makeups="nobody"), "makeups: expected one of"),
    (dict(methods="bilateral"), "methods: expected one of"),
    (dict(intensities=1.5), "intensities: expected a number 0..1"),
    (dict(resolutions=0), "resolutions: expected a positive integer"),
    (dict(zooms=[1, 2.5]), "zooms: expected a positive integer"),
    (dict(jobs=0), "jobs: expected a positive integer"),
    (dict(expressions="AU99R=1"), "AU99R"),
    (dict(makeups=[]), "makeups: expected at least one value"),
    (dict(methods="vector_points@0"), "vector_points@TOL with TOL a positive number"),
    (dict(methods="vector_pointz"), r"methods: expected vector_points\[@TOL\] or vector_controls"),
])
def test_bad_arguments_are_named(kwargs, message):
    args = dict(makeups="guan_yu", expressions="angry", intensities=1.0, methods="nearest",
                resolutions=32, zooms=(1,))
    args.update(kwargs)
    with pytest.raises(lianpu.LianpuError, match=message):
        compare(**args)


def test_cli(tmp_path, capsys):
    argv = ["compare", "--makeup", "guan_yu", "--expression", "happy", "--intensity",
            "0.5,1", "--method", "bilinear", "--method", "piecewise_affine",
            "--resolution", "48", "--zoom", "1", "--out", str(tmp_path), "--jobs", "1"]
    assert main(argv) == 0
    assert "4 rows" in capsys.readouterr().out
    rows = read_csv(tmp_path / "compare.csv")
    assert [(r["intensity"], r["method"]) for r in rows] == [
        (0.5, "bilinear"), (0.5, "piecewise_affine"), (1.0, "bilinear"),
        (1.0, "piecewise_affine")]
    assert main(argv) == 2  # exists: refused, named
    assert "exists" in capsys.readouterr().err
    assert main(argv + ["--force", "--no-figures"]) == 0
    assert main(["compare", "--intensity", "x", "--out", str(tmp_path)]) == 2


def test_crops_title_names_the_makeup_in_chinese(monkeypatch):
    import matplotlib.figure
    import numpy as np

    from lianpu.comparison.figures import crops_figure

    titles = []
    original = matplotlib.figure.Figure.suptitle
    monkeypatch.setattr(matplotlib.figure.Figure, "suptitle",
                        lambda self, t, **kw: titles.append(t) or original(self, t, **kw))
    image = np.zeros((8, 8, 3), np.uint8)
    png = crops_figure({"nearest": (image, image)}, makeup=lianpu.PatternBank().makeup("guan_yu"),
                       title="angry at 1, 64 px")
    assert png[:4] == b"\x89PNG"
    assert titles == ["关羽 Guan Yu (guan_yu), angry at 1, 64 px"]


def test_vector_methods_are_rows_of_the_sweep(tmp_path):
    methods = ["bilinear", "vector_points@0.3", "vector_controls"]
    rows = compare("guan_yu", ["neutral", "angry"], 1.0, methods, 64, zooms=(1, 2),
                   out=tmp_path, figures=False)
    assert len(rows) == 2 * 3 * 2
    back = read_csv(tmp_path / "compare.csv")
    assert equal_tables(back, rows)
    for r in back:
        assert 0 <= r["flip"] <= 1
        if r["method"] == "bilinear":
            assert math.isnan(r["deviation_max"]) and math.isnan(r["deform_seconds"])
            continue
        assert all(math.isfinite(r[c]) for c in ("ssim", "flip", "deviation_max",
                                                  "deviation_mean", "deform_seconds"))
        assert r["psnr"] > 30
        assert 0 <= r["deviation_mean"] <= r["deviation_max"]
        assert 0 <= r["deform_seconds"] <= r["seconds"]
    neutral = {r["method"]: r for r in back if r["expression"] == "neutral" and r["zoom"] == 1}
    assert neutral["vector_controls"]["deviation_max"] < 1e-9  # the identity moves nothing
    # Flattening alone deviates by at most its tolerance, 0.3 canvas units (0.0192 px).
    assert 0 < neutral["vector_points@0.3"]["deviation_max"] <= 0.3 * 64 / 1000
    assert neutral["bilinear"]["flip"] == 0.0  # the identity warp is exact
    # A zoom row of a vector method shares its geometry's deviation.
    for m in methods[1:]:
        assert len({r["deviation_max"] for r in back if r["method"] == m
                    and r["expression"] == "angry"}) == 1


def test_crops_show_the_difference_and_flip_maps_with_colour_bars(monkeypatch):
    import matplotlib.figure
    import numpy as np

    from lianpu.comparison.figures import crops_figure
    from lianpu.comparison.metrics import flip_map

    bars, maps = [], []
    colorbar, imshow = matplotlib.figure.Figure.colorbar, matplotlib.axes.Axes.imshow
    monkeypatch.setattr(matplotlib.figure.Figure, "colorbar",
                        lambda self, m, **kw: bars.append(kw.get("label")) or colorbar(self, m,
                                                                                      **kw))
    monkeypatch.setattr(matplotlib.axes.Axes, "imshow",
                        lambda self, img, **kw: maps.append(img) or imshow(self, img, **kw))
    truth = np.zeros((16, 16, 3), np.uint8)
    test = truth.copy()
    test[4:8, 4:8] = 200
    crops_figure({"nearest": (truth, test), "bilinear": (truth, truth)})
    assert bars == ["|difference|, grey levels (largest channel)", "FLIP error (0..1)"]
    np.testing.assert_array_equal(maps[2], np.abs(truth.astype(int) - test).max(axis=2))
    np.testing.assert_array_equal(maps[3], flip_map(truth, test))
    # the truth once, then per method its image, difference and FLIP map
    np.testing.assert_array_equal(maps[0], truth)
    assert len(maps) == 7
    assert not maps[5].any() and not maps[6].any()  # the same image: no difference anywhere
