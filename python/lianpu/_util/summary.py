"""Pieces of the one-line summaries that tracks and clips show as their ``repr``."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

__all__ = ["few_names", "time_span"]


def time_span(t: np.ndarray) -> str:
    """``"0-0.099 s"``: the first and last timestamp, seconds."""
    return f"{t[0]:g}-{t[-1]:g} s" if len(t) else "empty"


def few_names(names: Sequence[str]) -> str:
    """All names when there are at most four, else the first three and the last."""
    names = list(names)
    return ", ".join(names) if len(names) <= 4 else f"{', '.join(names[:3])}, ..., {names[-1]}"
