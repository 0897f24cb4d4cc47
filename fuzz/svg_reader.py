"""atheris target: pattern SVG files and SVG path data (``fuzz/harness.py: check_svg``).

Run through ``fuzz/run.py`` (bounded in time, crashes printed and saved), or by hand with
libFuzzer's options, e.g. ``python fuzz/svg_reader.py fuzz/corpus/svg -max_total_time=60``.
"""

import sys
from pathlib import Path

import atheris

sys.path.insert(0, str(Path(__file__).resolve().parent))

from harness import check_svg, instrument_lianpu  # noqa: E402


def main() -> None:
    """Instrument lianpu and fuzz the SVG readers."""
    instrument_lianpu()
    atheris.Setup(sys.argv, check_svg)
    atheris.Fuzz()


if __name__ == "__main__":
    main()
