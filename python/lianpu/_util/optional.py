"""Optional dependencies, imported where a feature needs them, with the extra that brings each.

The core (kernels, banks, SVG and PNG output, the comparison's tables) needs none of these;
a feature whose package is missing raises :class:`~lianpu.errors.MissingExtraError` naming
the ``pip install "lianpu[...]"`` line, instead of a bare ``ModuleNotFoundError``.
"""

from __future__ import annotations

import importlib
import importlib.util
from types import ModuleType

from lianpu.errors import MissingExtraError

__all__ = ["EXTRAS", "available", "require"]

#: Top-level module -> (the extra of pyproject.toml that installs it, the PyPI name).
EXTRAS = {
    "matplotlib": ("plot", "matplotlib"),
    "ipywidgets": ("jupyter", "ipywidgets"),
    "imageio_ffmpeg": ("video", "imageio-ffmpeg"),
    "PIL": ("video", "pillow"),
    "distributed": ("dask", "dask[distributed]"),
    "tqdm": ("progress", "tqdm"),
    "pandas": ("pandas", "pandas"),
}


def available(module: str) -> bool:
    """Whether the optional ``module`` (a key of :data:`EXTRAS`) can be imported."""
    return importlib.util.find_spec(module.split(".")[0]) is not None


def require(module: str, feature: str) -> ModuleType:
    """Import an optional module, or say which extra to install.

    Parameters
    ----------
    module : str
        Dotted module name whose top level is a key of :data:`EXTRAS`
        (``"matplotlib.pyplot"``).
    feature : str
        What needs it, for the message (``"comparison figures"``).

    Returns
    -------
    module
        The imported module.

    Raises
    ------
    MissingExtraError
        The package is not installed; the message names the pip line.
    """
    top = module.split(".")[0]
    extra, package = EXTRAS[top]
    try:
        return importlib.import_module(module)
    except ModuleNotFoundError as e:
        if e.name is None or e.name.split(".")[0] != top:
            raise  # the package is there but broken: its own error says more
        raise MissingExtraError(f"{feature} needs {package}, which is not installed: "
                                f'pip install "lianpu[{extra}]"') from e
