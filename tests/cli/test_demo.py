"""The main job's demo: what it writes, and that it never overwrites without being told."""

import csv

import pytest

from lianpu.au.expression import presets
from lianpu.bank.patternbank import PatternBank
from lianpu.cli.demo import (
    FIG9_PAIRS,
    FIG9_SETTINGS,
    FIG9_VIEW,
    GALLERY_ROWS,
    fig9_sheet,
    fig11_sheet,
    gallery_order,
    render_demo,
)
from lianpu.cli.main import main
from lianpu.errors import InputError
from lianpu.render.labels import label_height


def test_demo_writes_every_file_and_refuses_to_overwrite(tmp_path):
    result = render_demo(tmp_path)
    assert result["makeups"] >= 10
    for name in ("demo.png", "gallery.png", "expressions.png", "fig9.png", "fig11.png"):
        assert (tmp_path / name).read_bytes()[:4] == b"\x89PNG"
    assert result["makeups"] == 20
    assert (tmp_path / "demo.svg").read_text(encoding="utf-8").startswith("<svg")
    assert len(list((tmp_path / "makeups").glob("*.svg"))) == result["makeups"]
    assert {p.stem for p in (tmp_path / "presets").glob("*.png")} == set(presets())
    with open(tmp_path / "compare" / "compare.csv", encoding="utf-8") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == result["compare_rows"] > 0
    assert {"makeup", "expression", "intensity", "method", "resolution", "zoom", "psnr",
            "ssim", "seconds"} <= set(rows[0])
    before = (tmp_path / "demo.png").read_bytes()
    with pytest.raises(InputError, match="exists"):
        render_demo(tmp_path, overwrite=False)
    assert (tmp_path / "demo.png").read_bytes() == before


def test_demo_command_refuses_an_existing_file(tmp_path, capsys):
    (tmp_path / "demo.svg").write_text("mine", encoding="utf-8")
    assert main(["demo", "--out", str(tmp_path)]) == 2  # exists: refused, named
    assert "exists" in capsys.readouterr().err
    assert (tmp_path / "demo.svg").read_text(encoding="utf-8") == "mine"


def test_gallery_rows_name_every_makeup_once():
    bank = PatternBank()
    named = [m for _, ids in GALLERY_ROWS for m in ids]
    assert sorted(named) == sorted(bank.makeup_ids())  # each row heads five makeups
    assert all(len(ids) == 5 for _, ids in GALLERY_ROWS)
    assert [m.id for m in gallery_order(bank)] == named


def test_paper_figures_are_headed_sheets():
    bank = PatternBank()
    fig9 = fig9_sheet(bank, cell=64)
    band = label_height(64)
    tile_rows = round(64 * FIG9_VIEW[3] / FIG9_VIEW[2])
    assert fig9.shape[0] == band + len(FIG9_PAIRS) * tile_rows
    assert fig9.shape[1] > len(FIG9_SETTINGS) * 64  # the row headings' band on the left
    fig11 = fig11_sheet(bank, cell=64)
    assert fig11.shape[0] == 2 * band + 3 * 80  # two headed sheets: two rows, the ramp
    assert fig11.shape[1] > 4 * 64
