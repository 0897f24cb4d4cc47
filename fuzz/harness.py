"""What the fuzz targets share: the one-input checks, and coverage of lianpu's own code.

The checks are plain functions of bytes, so that the atheris targets (``svg_reader.py``,
``csv_reader.py``), the regression tests (``tests/system/test_fuzz.py``) and anyone reproducing a
crash by hand run exactly the same code. An input passes when the reader returns or raises
its documented error; anything else (another exception, a crash, a hang) is a finding.
"""

from __future__ import annotations

import atexit
import os
import shutil
import sys
import tempfile
import types
from pathlib import Path

import numpy as np

from lianpu.au.tracks import read_au_file, read_openface, read_pyfeat
from lianpu.bank.svgfile import parse_pattern_svg
from lianpu.bank.svgpath import parse_path
from lianpu.errors import AUDataError, SvgError

__all__ = ["check_csv", "check_svg", "instrument_lianpu"]


def check_svg(data: bytes) -> None:
    """Feed one input to the SVG file reader and to the path-data parser.

    Parameters
    ----------
    data : bytes
        The document; its UTF-8 decoding (errors replaced) is also parsed as path data.

    Raises
    ------
    AssertionError
        A result that breaks the readers' promises (non-finite or open geometry).
    Exception
        Anything but :class:`lianpu.errors.SvgError`: the finding.
    """
    try:
        pattern = parse_pattern_svg(data)
    except SvgError:
        pass
    else:
        for sub in pattern.subpaths:
            assert np.isfinite(sub).all() and sub.shape[1:] == (4, 2)
    try:
        subpaths = parse_path(data.decode("utf-8", "replace"))
    except SvgError:
        return
    for sub in subpaths:
        assert sub.ndim == 3 and sub.shape[1:] == (4, 2) and np.isfinite(sub).all()
        assert (sub[-1, 3] == sub[0, 0]).all(), "a sub-path that is not closed"


_READERS = (read_au_file, read_openface, read_pyfeat)
_SCRATCH: list[Path] = []


def check_csv(data: bytes) -> None:
    """Feed one input to an AU-file reader, chosen by its first byte.

    Parameters
    ----------
    data : bytes
        The file's content (written to a scratch file: the readers take paths).

    Raises
    ------
    AssertionError
        A track with values outside [0, 1] or non-finite timestamps.
    Exception
        Anything but :class:`lianpu.errors.AUDataError`: the finding.
    """
    if not _SCRATCH:
        # fuzz/run.py names a folder (in memory when it can) and removes it after the run;
        # otherwise a temporary one, removed at exit.
        folder = os.environ.get("LIANPU_FUZZ_SCRATCH")
        if folder:
            Path(folder).mkdir(parents=True, exist_ok=True)
        else:
            folder = tempfile.mkdtemp(prefix="lianpu-fuzz-")
            atexit.register(shutil.rmtree, folder, ignore_errors=True)
        _SCRATCH.append(Path(folder) / f"{os.getpid()}.csv")
    path = _SCRATCH[0]
    path.write_bytes(data[1:])
    reader = _READERS[data[0] % 3] if data else read_au_file
    try:
        track = reader(path)
    except AUDataError:
        return
    assert track.values.ndim == 2 and len(track.values) == len(track.timestamps)
    assert np.isfinite(track.timestamps).all(), "non-finite timestamps"
    assert ((track.values >= 0) & (track.values <= 1)).all(), "values outside [0, 1]"


def instrument_lianpu() -> int:
    """Add atheris' coverage instrumentation to every function of lianpu's Python modules.

    ``atheris.instrument_imports`` cannot wrap modules that the editable install's import
    hook loads, and ``atheris.instrument_all`` takes seconds over numpy and the rest; this
    instruments only what is under ``python/lianpu`` (nested functions come with their
    parents' code).

    Returns
    -------
    int
        The number of functions instrumented.
    """
    import atheris

    count = 0
    for name, module in list(sys.modules.items()):
        if not (name == "lianpu" or name.startswith("lianpu.")) or module is None:
            continue
        for obj in list(vars(module).values()):
            functions = [obj] if isinstance(obj, types.FunctionType) else [
                f for f in vars(obj).values() if isinstance(f, types.FunctionType)
            ] if isinstance(obj, type) else []
            for f in functions:
                if f.__module__ == name and not getattr(f, "_lianpu_instrumented", False):
                    atheris.instrument_func(f)
                    f._lianpu_instrumented = True
                    count += 1
    return count
