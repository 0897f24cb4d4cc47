"""The benchmarks run, on their quick grid: their own consistency checks hold.

Several benchmarks check, before they time a new code path against the former one it
replaced, that both give the same result (``bench_compare``: the kept backward map gives
the image of a fresh one, image for image). Those checks live in ``benchmarks/``; this test
runs them, so that a change to the library that breaks a benchmark fails here and not in
the next snapshot. No time is asserted: speed is the benchmarks' own report.
"""

from __future__ import annotations

import subprocess
import sys

import pytest

from paths import ROOT


@pytest.mark.slow
def test_quick_benchmarks_run(tmp_path):
    run = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "run.py"), "--quick",
                          "--out", str(tmp_path)], capture_output=True, text=True,
                         timeout=1200)
    assert run.returncode == 0, run.stderr[-4000:]
    assert "targets missed" in run.stdout  # the table was printed to the end
    assert (tmp_path / "bench-quick.csv").is_file() and (tmp_path / "bench-quick.json").is_file()
