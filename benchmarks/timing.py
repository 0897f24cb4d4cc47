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

    def best_pair(self, fn, baseline):
        """Best times of one call of ``fn`` and of ``baseline``, seconds, sampled alternately.

        For a ratio of the two: measured one after the other, each in its own
        :meth:`best`, a change in the machine's speed between them (its neighbours' load
        comes and goes within seconds) reaches one and not the other; alternating their
        samples, it reaches both. Four times as many samples as :meth:`best`, each a quarter
        as long, in the same budget per function.
        """
        fns = (fn, baseline)
        firsts = [_elapsed(f, 1) for f in fns]
        samples = 4 * self.repeat
        numbers = [max(1, int(self.budget / samples / first)) for first in firsts]
        best = [float("inf")] * 2
        for _ in range(samples):
            for k, f in enumerate(fns):
                best[k] = min(best[k], _elapsed(f, numbers[k]) / numbers[k])
        return best[0], best[1]

    def per_call(self, fn, inner=20):
        """Median over ``blocks`` blocks of ``inner`` calls of the time per call, seconds."""
        _elapsed(fn, inner)
        return statistics.median(_elapsed(fn, inner) for _ in range(self.blocks)) / inner
