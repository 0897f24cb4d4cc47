"""The main job's demo: what it writes, and that it never overwrites without being told."""

import csv

import pytest

from lianpu.au.expression import presets
from lianpu.cli.demo import render_demo
from lianpu.cli.main import main
from lianpu.errors import InputError


def test_demo_writes_every_file_and_refuses_to_overwrite(tmp_path):
    result = render_demo(tmp_path)
    assert result["makeups"] >= 10
    for name in ("demo.png", "gallery.png", "expressions.png"):
        assert (tmp_path / name).read_bytes()[:4] == b"\x89PNG"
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
