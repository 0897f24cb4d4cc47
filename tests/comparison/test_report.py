"""The comparison report: its statistics, what report.html says, the figures and the CLI."""

import html
import math
import re

import numpy as np
import pytest

from lianpu.cli.main import main
from lianpu.comparison.report import (
    TRUTH,
    bootstrap_median,
    per_makeup,
    report,
    summarize,
)
from lianpu.comparison.sweep import compare, read_csv, run_job
from lianpu.errors import InputError

SWEEP = dict(makeups=["guan_yu", "bao_zheng"], expressions=["angry"], intensities=[1.0],
             methods=["nearest", "tps", "vector_points@0.3"], resolution=64, zooms=(1, 2),
             dask=False, jobs=1)


@pytest.fixture(scope="module")
def made(tmp_path_factory):
    out = tmp_path_factory.mktemp("report")
    rows = report(out, **SWEEP)
    return out, rows


# -- statistics ------------------------------------------------------------------------------

def test_bootstrap_median_is_the_median_inside_its_interval():
    v = [3.0, 1.0, 4.0, 1.0, 5.0, 9.0, 2.0, 6.0]
    median, low, high = bootstrap_median(v)
    assert median == float(np.median(v))
    assert low <= median <= high and low >= min(v) and high <= max(v)
    assert bootstrap_median(v) == (median, low, high)  # seeded: reproducible


def test_bootstrap_median_edge_cases():
    assert bootstrap_median([2.5]) == (2.5, 2.5, 2.5)
    assert all(math.isnan(x) for x in bootstrap_median([]))
    assert bootstrap_median([1.0, math.nan, 3.0])[0] == 2.0  # NaN left out
    assert bootstrap_median([7.0] * 5) == (7.0, 7.0, 7.0)


def test_bootstrap_interval_has_the_width_of_the_median_standard_error():
    # The median of n normal samples has standard error about 1.2533 sigma / sqrt(n), so a
    # 95 % interval spans about 2 x 1.96 x that: 1.10 sigma at n = 20.
    widths = []
    for seed in range(20):
        v = np.random.default_rng(100 + seed).normal(0.0, 1.0, 20)
        _, low, high = bootstrap_median(v, seed=seed)
        widths.append(high - low)
    assert 0.8 < float(np.mean(widths)) < 1.4


def test_per_makeup_and_summarize_on_a_known_table():
    def row(makeup, method, zoom, psnr, **kw):
        base = {k: 0.5 for k in ("ssim", "flip", "contour_mean", "edge_width", "off_palette",
                                 "edge_width_truth", "off_palette_truth")}
        return {"makeup": makeup, "method": method, "zoom": zoom, "psnr": psnr, **base, **kw}

    rows = [row("a", "nearest", 1, 10.0), row("a", "nearest", 1, 20.0),
            row("b", "nearest", 1, 30.0), row("b", "nearest", 1, math.inf),
            row("c", "nearest", 1, 50.0, edge_width_truth=0.9)]
    assert per_makeup(rows, "psnr") == {("nearest", 1): {"a": 15.0, "b": 30.0, "c": 50.0}}
    stats = {(s["method"], s["metric"]): s for s in summarize(rows)}
    assert stats[("nearest", "psnr")]["median"] == 30.0
    assert stats[("nearest", "psnr")]["makeups"] == 3
    assert stats[(TRUTH, "edge_width")]["median"] == 0.5
    assert (TRUTH, "psnr") not in stats  # the truth has no PSNR against itself


# -- the report ------------------------------------------------------------------------------

def _text(out) -> str:
    return html.unescape((out / "report.html").read_text(encoding="utf-8"))


def test_report_writes_the_tables_the_html_and_every_figure_it_links(made):
    import cv2

    out, rows = made
    assert len(rows) == 2 * 1 * 1 * 3 * 2
    assert len(read_csv(out / "compare.csv")) == len(rows)
    page = (out / "report.html").read_text(encoding="utf-8")
    links = re.findall(r"(?:src|href)='([^']+)'", page)
    assert "figures/report-fig2.png" in links and "compare.csv" in links
    for link in links:
        assert (out / link).is_file(), link
        if link.endswith(".png"):
            assert cv2.imread(str(out / link)) is not None
    for metric in ("psnr", "ssim", "flip", "contour_mean", "edge_width", "off_palette"):
        assert f"figures/report-{metric}.png" in links
    # crops figures are the plain sweep's; the report has its Fig. 2 panels
    assert not any(p.name.startswith("crops-") for p in (out / "figures").iterdir())


def test_report_headline_medians_are_those_of_the_table(made):
    out, rows = made
    text = _text(out)
    for method in ("nearest", "tps", "vector_points@0.3"):
        for zoom in (1, 2):
            values = [r["psnr"] for r in rows if r["method"] == method and r["zoom"] == zoom]
            assert f"{np.median(values):.2f}" in text, (method, zoom)
    assert "2 jobs, 12 rows" in text
    assert "1 process" in text and "wall time" in text
    assert "numpy" in text and "logical CPUs" in text


def test_fig2_shows_the_best_and_the_worst_bitmap_method_by_psnr(made):
    out, rows = made
    medians = {m: np.median([r["psnr"] for r in rows if r["method"] == m and r["zoom"] == 2])
               for m in ("nearest", "tps")}
    best, worst = sorted(medians, key=lambda m: -medians[m])
    caption = re.search(r"Fig\. 2.*?<figcaption>(.*?)</figcaption>", _text(out), re.S)[1]
    assert f"{best} ({medians[best]:.1f} dB median PSNR) and {worst}" in caption
    assert "Ghosting" in caption and "Revealed regions" in caption


def test_report_flip_choices(tmp_path):
    small = dict(SWEEP, makeups=["guan_yu"], methods=["bilinear"])
    rows = report(tmp_path / "whole", flip="whole", **small)
    assert all(math.isfinite(r["flip"]) == (r["zoom"] == 1) for r in rows)
    rows = report(tmp_path / "none", flip="none", **small)
    assert all(math.isnan(r["flip"]) for r in rows)
    assert not (tmp_path / "none" / "figures" / "report-flip.png").exists()
    with pytest.raises(InputError, match="flip: expected one of"):
        compare("guan_yu", "angry", 1.0, "bilinear", 32, zooms=(1,), flip="some")
    with pytest.raises(InputError, match="flip: expected one of"):
        run_job("guan_yu", "angry", 1.0, 32, ("bilinear",), (1,), flip="some")


def test_report_needs_a_folder_and_replaces_its_own():
    with pytest.raises(InputError, match="report: needs out"):
        compare("guan_yu", "angry", 1.0, "bilinear", 32, zooms=(1,), report=True)


def test_report_replaces_an_earlier_report_and_refuses_without_overwrite(made, tmp_path):
    out = tmp_path / "again"
    small = dict(SWEEP, makeups=["guan_yu"], methods=["bilinear"], zooms=(1,))
    report(out, **small)
    with pytest.raises(InputError, match="exists"):
        report(out, overwrite=False, **small)
    report(out, **small)  # report.html is the sweep's own: replaced with the rest
    assert (out / "report.html").is_file()


def test_cli_report(tmp_path, capsys):
    argv = ["compare", "--report", "--makeup", "guan_yu", "--expression", "happy",
            "--intensity", "1", "--method", "bilinear,vector_controls", "--resolution", "48",
            "--zoom", "1,2", "--jobs", "1", "--out", str(tmp_path / "r")]
    assert main(argv) == 0
    said = capsys.readouterr().out
    assert "compare: 1 jobs x 2 methods x 2 zooms = 4 rows at 48 px" in said
    assert "report.html" in said and (tmp_path / "r" / "report.html").is_file()


@pytest.mark.parametrize("argv, message", [
    (["--quick"], "--quick: a small report sweep; it needs --report"),
    (["--report", "--no-figures"], "--no-figures: the report is its figures"),
    (["--report", "--resolution", "64,128"], "--resolution: the report is made at one size"),
    # the sweep's budgets hold for the report too, before any job starts
    (["--report", "--quick", "--max-cases", "2"], "12 jobs"),
    (["--report", "--quick", "--max-pixels", "1000"], "max_pixels"),
])
def test_cli_report_refusals(tmp_path, capsys, argv, message):
    assert main(["compare", *argv, "--out", str(tmp_path / "r")]) == 2
    assert message in capsys.readouterr().err
    assert not (tmp_path / "r").exists()
