"""Progress bars for long work: a count and an ETA, where someone is watching.

``progress=None`` (the default everywhere) shows a bar when output goes to a terminal or a
Jupyter kernel and tqdm is installed (``lianpu[progress]``), and nothing when it goes to a
file or a pipe; ``True`` asks for one (and says which extra to install when tqdm is
missing), ``False`` never shows one.
"""

from __future__ import annotations

import sys

from lianpu._util.optional import available, require
from lianpu.errors import InputError

__all__ = ["bar", "wanted"]


def _in_jupyter() -> bool:
    """True inside a running Jupyter (IPython) kernel."""
    shell = sys.modules.get("IPython")
    if shell is None or "ipykernel" not in sys.modules:
        return False
    try:
        ip = shell.get_ipython()
    except AttributeError:
        return False
    return ip is not None and "IPKernelApp" in getattr(ip, "config", {})


def wanted(progress) -> bool:
    """Whether to show a bar for ``progress`` (None, True or False).

    Raises
    ------
    InputError
        ``progress`` is not None or a bool.
    MissingExtraError
        ``progress`` is True and tqdm is not installed.
    """
    if progress is None:
        stream = sys.stderr
        watched = _in_jupyter() or bool(getattr(stream, "isatty", lambda: False)())
        return watched and available("tqdm")
    if not isinstance(progress, bool):
        raise InputError(f"progress: expected None (automatic), True or False, got "
                         f"{progress!r}")
    if progress:
        require("tqdm", "progress bars")
    return progress


class _Silent:
    """What :func:`bar` gives when no bar is wanted: the same calls, doing nothing."""

    def update(self, n: int = 1) -> None:
        pass

    def __enter__(self) -> _Silent:
        return self

    def __exit__(self, *exc) -> None:
        pass


def bar(total: int, description: str, progress=None, unit: str = "it"):
    """A progress bar over ``total`` steps, as a context manager with ``update(n)``.

    Parameters
    ----------
    total : int
        Steps to come.
    description : str
        What is being done (``"compare"``, ``"x.mp4"``).
    progress : bool or None, default None
        See the module notes.
    unit : str, default "it"
        What a step is (``"frame"``, ``"case"``).

    Returns
    -------
    context manager
        A tqdm bar on standard error (a widget in Jupyter), or a silent stand-in.
    """
    if not wanted(progress):
        return _Silent()
    # The notebook flavour needs ipywidgets; without it tqdm's text bar still works.
    module = "tqdm.auto" if _in_jupyter() and available("ipywidgets") else "tqdm.std"
    tqdm = require(module, "progress bars").tqdm
    return tqdm(total=total, desc=description, unit=unit, file=sys.stderr, leave=True,
                dynamic_ncols=True)
