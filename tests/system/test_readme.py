"""The README runs as written: its Python blocks in order, then each of its command lines.

Everything runs in an empty folder, so an example that needs a file it does not make (or
an import it does not show) fails here instead of in a reader's hands.
"""

import os
import re
import shlex

import pytest

from lianpu.cli.main import main
from paths import ROOT

README = ROOT / "README.md"
TEXT = README.read_text(encoding="utf-8")

pytestmark = pytest.mark.slow


def python_blocks(text: str) -> list[str]:
    return re.findall(r"^```python\n(.*?)^```", text, flags=re.S | re.M)


def command_lines(text: str) -> list[str]:
    """Lines of indented code blocks that start with ``lianpu `` (comments dropped)."""
    out = []
    for line in text.splitlines():
        if line.startswith("    lianpu "):
            out.append(line.strip().split("  #")[0].strip())
    return out


def test_the_readme_has_examples():
    assert len(python_blocks(TEXT)) >= 6 and len(command_lines(TEXT)) >= 8


def test_readme_runs_as_written(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("MPLBACKEND", "Agg")
    namespace: dict = {"__name__": "readme"}
    for k, block in enumerate(python_blocks(TEXT)):
        try:
            exec(compile(block, f"README.md python block {k + 1}", "exec"), namespace)
        except Exception as e:  # pragma: no cover - the message is the point
            pytest.fail(f"README python block {k + 1} fails: {type(e).__name__}: {e}\n{block}")
    for line in command_lines(TEXT):
        try:
            status = main(shlex.split(line)[1:])
        except SystemExit as e:  # argparse refusing the line
            status = e.code
        assert status == 0, f"README line {line!r} exits {status}: {capsys.readouterr().err}"
    assert (tmp_path / "guan_yu.mp4").stat().st_size > 0
    assert (tmp_path / "report" / "compare.csv").is_file()
    assert sorted(os.listdir(tmp_path))  # something was written, in the empty folder only
