"""Budgets: how much work and memory user input may ask for, checked before the work starts.

Every operation whose cost grows with what it is given (frames, pixels, layers, keyframes,
sweep cases) compares the amount with a limit first and refuses with an error naming the
input, the amount, the limit and how to raise it (a keyword in Python, an option of the
``lianpu`` command), instead of running for minutes and dying of a MemoryError.

The defaults keep one operation within about a gigabyte and a few minutes.
"""

from __future__ import annotations

from lianpu._util.validate import is_int
from lianpu.errors import InputError

__all__ = ["MAX_CASES", "MAX_FRAMES", "MAX_KEYFRAMES", "MAX_LAYERS", "MAX_PIXELS", "check",
           "check_layers", "limit"]

#: Frames of an animation: an hour at 25 fps, about 24 MB of intensities.
MAX_FRAMES = 100_000
#: Pixels of one raster: 5 000 px wide on the face canvas, about 1 GB of working memory
#: (the compositor keeps some 32 bytes a pixel).
MAX_PIXELS = 1 << 25
#: Layers of one makeup rendered (the bank's have tens; each costs a pass over the image).
MAX_LAYERS = 1_000
#: Keyframes of one animation.
MAX_KEYFRAMES = 10_000
#: Jobs of one comparison sweep (makeups x expressions x intensities x resolutions).
MAX_CASES = 1_000


def limit(value, keyword: str) -> int:
    """A budget given by the user: a positive integer, or an error naming ``keyword``."""
    if not is_int(value) or value < 1:
        raise InputError(f"{keyword}: expected a positive integer (a budget), got {value!r}")
    return value


def check_layers(makeup, max_layers: int) -> None:
    """Refuse a makeup of more layers than ``max_layers`` (each costs a pass of the work)."""
    layers = getattr(makeup, "layers", None)
    if layers is None:  # a Drawing: its groups are the layers
        what, count = f"drawing {makeup.title or ''}".rstrip(), len(makeup.layout.groups)
    else:
        what, count = f"makeup {makeup.id}", len(layers)
    check(what, count, limit(max_layers, "max_layers"), "max_layers", "layers")


def check(what: str, amount: float, budget: int, keyword: str, unit: str) -> None:
    """Refuse ``amount`` of ``unit`` over ``budget``.

    Parameters
    ----------
    what : str
        The input that asks for it, e.g. ``"duration 1e+09 s at 25 fps"``.
    amount : float
        What it asks for (may be inf).
    budget : int
        The limit.
    keyword : str
        The keyword that raises it, e.g. ``"max_frames"``; the message names the command
        line option too (``--max-frames``).
    unit : str
        Plural noun of ``amount``, e.g. ``"frames"``.

    Raises
    ------
    InputError
        ``amount`` is over ``budget``.
    """
    if not amount <= budget:  # also NaN
        shown = f"{amount:,.0f}" if amount < 1e18 else f"{amount:g}"
        raise InputError(f"{what}: {shown} {unit}, over the budget of {budget:,} {unit}: ask "
                         f"for less, or raise it with {keyword}= (--{keyword.replace('_', '-')} "
                         "on the command line)")
