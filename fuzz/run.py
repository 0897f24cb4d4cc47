"""Run every atheris target of ``fuzz/`` for a bounded time; fail on the first finding.

Each target runs in its own process with libFuzzer's limits: ``-max_total_time`` (the
budget), ``-timeout`` (one input taking longer is a hang) and ``-rss_limit_mb`` (one input
blowing up memory). The seed corpus ``fuzz/corpus/<target>/`` is copied into
``build/fuzz/<target>/corpus/``, where libFuzzer keeps what it learns, so later runs start
from there (the seeds in git are never modified). A finding is saved by libFuzzer under
``build/fuzz/<target>/``; this script prints the input and exits 1. A fixed finding
becomes a regression test by copying its file to ``tests/data/fuzz_regressions/<kind>/``.

Usage: ``python fuzz/run.py [--seconds 20] [--only svg_reader]``; ``./dev fuzz [S]``.
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
TARGETS = {"svg_reader": "svg", "csv_reader": "csv"}  # target -> corpus and regressions
MAX_LEN = 8192  # bytes per input: room for every construct, small enough to mutate fast


def run(target: str, seconds: int) -> bool:
    """Fuzz one target for ``seconds``; True when nothing was found."""
    kind = TARGETS[target]
    work = ROOT / "build" / "fuzz" / target
    corpus = work / "corpus"
    corpus.mkdir(parents=True, exist_ok=True)
    seeds = [*sorted((HERE / "corpus" / kind).iterdir()),
             *sorted((ROOT / "tests" / "data" / "fuzz_regressions" / kind).glob("*"))]
    for seed in seeds:
        if seed.is_file() and seed.name != "README.md":
            shutil.copyfile(seed, corpus / f"seed-{seed.name}")
    for old in work.glob("*-*"):  # findings of an earlier run
        if old.is_file():
            old.unlink()
    command = [sys.executable, str(HERE / f"{target}.py"), str(corpus),
               f"-max_total_time={seconds}", "-timeout=10", "-rss_limit_mb=2048",
               f"-max_len={MAX_LEN}", f"-artifact_prefix={work}/", "-print_final_stats=1"]
    # The CSV readers take files: one scratch file, in memory where /dev/shm exists.
    scratch = Path("/dev/shm" if os.path.isdir("/dev/shm") else work) / f"lianpu-fuzz-{target}"
    start = time.monotonic()
    try:
        result = subprocess.run(command, capture_output=True, text=True, errors="replace",
                                env={**os.environ, "LIANPU_FUZZ_SCRATCH": str(scratch)})
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
    elapsed = time.monotonic() - start
    log = result.stdout + result.stderr
    runs = re.findall(r"Done (\d+) runs", log)
    execs = runs[-1] if runs else "?"
    findings = sorted(p for p in work.glob("*-*") if p.is_file())
    if result.returncode == 0 and not findings:
        print(f"fuzz {target}: {execs} inputs in {elapsed:.0f} s, nothing found "
              f"({sum(1 for _ in corpus.iterdir())} in the corpus)")
        return True
    print(f"fuzz {target}: FOUND a problem after {elapsed:.0f} s (exit {result.returncode})")
    print("\n".join(log.splitlines()[-60:]))
    for path in findings:
        data = path.read_bytes()
        print(f"\ninput {path} ({len(data)} bytes):\n{data[:2000]!r}")
        print(f"reproduce: python -c \"import sys; sys.path.insert(0, 'fuzz'); import harness; "
              f"harness.check_{kind}(open('{path}', 'rb').read())\"")
        print(f"once fixed, keep it: cp {path} tests/data/fuzz_regressions/{kind}/")
    return False


def main(argv: list[str] | None = None) -> int:
    """Fuzz the targets; the exit status is 1 when any found a problem."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=int, default=20, help="budget per target")
    parser.add_argument("--only", choices=sorted(TARGETS), help="one target")
    args = parser.parse_args(argv)
    ok = all([run(t, args.seconds) for t in TARGETS if args.only in (None, t)])
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
