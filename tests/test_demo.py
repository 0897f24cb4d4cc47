"""The main job's demo: what it writes, and that it never overwrites without being told."""

import pytest

from lianpu.__main__ import main
from lianpu.demo import render_demo
from lianpu.errors import InputError


def test_demo_writes_every_file_and_refuses_to_overwrite(tmp_path):
    result = render_demo(tmp_path)
    assert result["makeups"] >= 10
    for name in ("demo.png", "gallery.png", "expressions.png"):
        assert (tmp_path / name).read_bytes()[:4] == b"\x89PNG"
    assert (tmp_path / "demo.svg").read_text(encoding="utf-8").startswith("<svg")
    assert len(list((tmp_path / "makeups").glob("*.svg"))) == result["makeups"]
    before = (tmp_path / "demo.png").read_bytes()
    with pytest.raises(InputError, match="exists"):
        render_demo(tmp_path)
    assert (tmp_path / "demo.png").read_bytes() == before
    render_demo(tmp_path, overwrite=True)


def test_demo_command(tmp_path, capsys):
    assert main(["demo", "--out", str(tmp_path)]) == 0
    assert "gallery.png" in capsys.readouterr().out
    assert main(["demo", "--out", str(tmp_path)]) == 2  # exists: refused, named
    assert "exists" in capsys.readouterr().err
