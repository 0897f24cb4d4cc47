"""What the callgrind scripts share: building a driver as the core is built, and counting.

A driver is a small C++ program calling one kernel on data from a file; callgrind counts the
instructions executed inside the kernel only (``--toggle-collect``), which repeat exactly
from run to run, unlike the wall clock of a shared machine.
"""

import re
import subprocess
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]


def build_driver(source: str, kernel: str, out: Path) -> Path:
    """``HERE/source`` linked with ``cpp/src/kernel``, compiled with the core's flags
    (``LIANPU_FLAGS`` of CMakeLists.txt) by g++."""
    text = (ROOT / "CMakeLists.txt").read_text()
    flags = re.search(r"set\(LIANPU_FLAGS ([^)]*)\)", text).group(1).split()
    subprocess.run(["g++", "-std=c++17", *flags, f"-I{ROOT / 'cpp/include'}",
                    f"-I{ROOT / 'cpp/src'}", str(HERE / source), str(ROOT / "cpp/src" / kernel),
                    "-o", str(out)], check=True)
    return out


def count(command: list[str], toggle: str, folder: Path) -> tuple[int, str]:
    """(instructions inside functions matching ``toggle``, the command's standard output)
    of one run of ``command`` under ``valgrind --tool=callgrind``."""
    out = folder / "callgrind.out"
    run = subprocess.run(["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}",
                          f"--toggle-collect={toggle}", *command],
                         capture_output=True, text=True, check=True)
    summary = re.search(r"^summary:\s+(\d+)", out.read_text(), re.MULTILINE)
    return int(summary.group(1)), run.stdout
