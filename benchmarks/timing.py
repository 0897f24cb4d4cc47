"""Timers: best-of-repeats for throughput, median of many calls for per-call latency.

Every clock is :func:`time.perf_counter`. A measurement starts with one warm-up call, which
also estimates the cost; calls are then batched so that each sample lasts about
``budget / repeat`` seconds, and the best sample wins (the least disturbed one). A call
whose warm-up alone exceeds the budget is timed once, by that call: that is how the slow
NumPy baselines at a million points are measured.
"""

import statistics
import time
from dataclasses import dataclass


def _elapsed(fn, number):
    """Seconds taken by ``number`` back-to-back calls of ``fn``."""
    start = time.perf_counter()
    for _ in range(number):
        fn()
    return time.perf_counter() - start


@dataclass(frozen=True)
class Timer:
    """How long to spend on one measurement.

    Parameters
    ----------
    budget : float
        Rough time per :meth:`best` measurement, seconds.
    repeat : int
        Samples per :meth:`best` measurement.
    blocks : int
        Samples per :meth:`per_call` measurement.
    """

    budget: float = 0.2
    repeat: int = 5
    blocks: int = 400

    def best(self, fn):
        """Best time of one call of ``fn``, seconds."""
        first = _elapsed(fn, 1)
        if first >= self.budget:
            return first
        number = max(1, int(self.budget / self.repeat / first))
        return min(_elapsed(fn, number) / number for _ in range(self.repeat))

    def per_call(self, fn, inner=20):
        """Median over ``blocks`` blocks of ``inner`` calls of the time per call, seconds."""
        _elapsed(fn, inner)
        return statistics.median(_elapsed(fn, inner) for _ in range(self.blocks)) / inner
