"""atheris target: OpenFace and Py-Feat CSV files (``fuzz/harness.py: check_csv``).

Run through ``fuzz/run.py`` (bounded in time, crashes printed and saved), or by hand with
libFuzzer's options, e.g. ``python fuzz/csv_reader.py fuzz/corpus/csv -max_total_time=60``.
The first byte of an input chooses the reader (``read_au_file``, ``read_openface``,
``read_pyfeat``); the rest is the file.
"""

import sys
from pathlib import Path

import atheris

sys.path.insert(0, str(Path(__file__).resolve().parent))

from harness import check_csv, instrument_lianpu  # noqa: E402


def main() -> None:
    """Instrument lianpu and fuzz the CSV readers."""
    instrument_lianpu()
    atheris.Setup(sys.argv, check_csv)
    atheris.Fuzz()


if __name__ == "__main__":
    main()
