"""Keyframes and their easings: expressions at times, interpolated in intensity.

**Keyframes.** A :class:`Keyframe` is a time (seconds) and an :class:`~lianpu.Expression`.
Between keyframes ``k`` and ``k + 1`` the *effective* intensities (global intensity x
per-AU intensity: what the lattices receive) are interpolated as
``alpha(t) = (1 - s) alpha_k + s alpha_{k+1}``, ``s = ease((t - t_k) / (t_{k+1} - t_k))``,
with the easing of keyframe ``k`` (the segment *leaving* it, as in CSS keyframes) or else the
animation's. At a keyframe time the intensities are the keyframe's exactly (``s`` is exactly
0 or 1); before the first keyframe and after the last they hold. The deformation is linear in
the intensities, so interpolating intensities is interpolating the geometry. The easings of
:data:`EASINGS`, all monotone from exactly 0 to exactly 1:

- ``"linear"``: ``s = u``;
- ``"smoothstep"``: ``3u^2 - 2u^3`` (zero velocity at both keyframes);
- ``"ease-in"``, ``"ease-out"``, ``"ease-in-out"``: cubic, ``u^3``, ``1 - (1 - u)^3``, and
  ``4u^3`` / ``1 - (2 - 2u)^3 / 2`` on the two halves;
- ``"hold"``: the keyframe's intensities until the next keyframe (a cut).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Sequence

import numpy as np

from lianpu._util import budget as _budget
from lianpu._util.validate import is_number
from lianpu.animate.outputs import MAX_FPS, MIN_FPS
from lianpu.au.expression import Expression, parse_expression
from lianpu.errors import InputError


def _ease_in_out(u: np.ndarray) -> np.ndarray:
    return np.where(u < 0.5, 4.0 * u**3, 1.0 - (2.0 - 2.0 * u) ** 3 / 2.0)


def _hold(u: np.ndarray) -> np.ndarray:
    return np.where(u < 1.0, 0.0, 1.0)


#: Easing name -> ``s(u)`` on [0, 1], vectorised, with ``s(0) = 0`` and ``s(1) = 1`` exactly.
EASINGS: dict[str, Callable[[np.ndarray], np.ndarray]] = {
    "linear": lambda u: u,
    "smoothstep": lambda u: u * u * (3.0 - 2.0 * u),
    "ease-in": lambda u: u**3,
    "ease-out": lambda u: 1.0 - (1.0 - u) ** 3,
    "ease-in-out": _ease_in_out,
    "hold": _hold,
}


def check_easing(easing, what: str) -> str:
    """``easing`` if it names one of :data:`EASINGS`, else an error naming ``what``."""
    if easing not in EASINGS:
        raise InputError(f"{what}: expected one of {', '.join(EASINGS)}, got {easing!r}")
    return easing


def check_fps(v, what: str) -> float:
    """A frame rate in [:data:`MIN_FPS`, :data:`MAX_FPS`] frames per second, as float."""
    v = check_number(v, what, positive=True)
    if not MIN_FPS <= v <= MAX_FPS:
        raise InputError(f"{what}: expected {MIN_FPS:g} to {MAX_FPS:g} frames per second, got "
                         f"{v:g}")
    return v


def frame_count(span: float, fps: float, what: str, max_frames: int) -> int:
    """``floor(span * fps) + 1`` frames, refused over the budget before anything is made."""
    max_frames = _budget.limit(max_frames, "max_frames")
    _budget.check(what, span * fps + 1, max_frames, "max_frames", "frames")
    return math.floor(span * fps + 1e-9) + 1


def check_number(v, what: str, *, minimum: float | None = None,
                 positive: bool = False) -> float:
    """A finite number (at least ``minimum``, or > 0 when ``positive``), as float."""
    if not is_number(v):
        raise InputError(f"{what}: expected a number, got {v!r}")
    v = float(v)
    if not math.isfinite(v):
        raise InputError(f"{what}: expected a finite number, got {v!r}")
    if positive and v <= 0:
        raise InputError(f"{what}: expected a number > 0, got {v!r}")
    if minimum is not None and v < minimum:
        raise InputError(f"{what}: expected a number >= {minimum:g}, got {v!r}")
    return v


@dataclasses.dataclass(frozen=True)
class Keyframe:
    """An expression at a time.

    Attributes
    ----------
    time : float
        Seconds, >= 0.
    expression : Expression
        Its intensities and global intensity.
    easing : str or None
        The easing of the segment from this keyframe to the next (a name of
        :data:`EASINGS`); None: the animation's.
    """

    time: float
    expression: Expression
    easing: str | None = None

    def __post_init__(self):
        object.__setattr__(self, "time", check_number(self.time, "keyframe time", minimum=0.0))
        if not isinstance(self.expression, Expression):
            raise InputError(f"keyframe expression: expected an Expression, got "
                             f"{type(self.expression).__name__}")
        if self.easing is not None:
            check_easing(self.easing, "keyframe easing")


def as_keyframes(keyframes, au_bank) -> list[Keyframe]:
    """Keyframes from :class:`Keyframe` objects or ``(time, expression[, easing])`` tuples."""
    out = []
    for i, k in enumerate(keyframes):
        if not isinstance(k, Keyframe):
            try:
                time, expression, *rest = k
            except (TypeError, ValueError):
                raise InputError(f"keyframes[{i}]: expected a Keyframe or a (time, expression"
                                 f"[, easing]) tuple, got {k!r}") from None
            if isinstance(expression, str):
                expression = parse_expression(expression, au_bank)
            k = Keyframe(time, expression, *rest)
        out.append(k)
    if not out:
        raise InputError("keyframes: expected at least one keyframe, got none")
    for i in range(1, len(out)):
        if not out[i].time > out[i - 1].time:
            raise InputError(f"keyframes[{i}].time: {out[i].time:g} s is not after "
                             f"keyframes[{i - 1}].time {out[i - 1].time:g} s: expected "
                             "strictly increasing times")
    return out


def keyframe_intensities(keyframes: Sequence[Keyframe], times, names: Sequence[str], *,
                         easing: str = "linear") -> np.ndarray:
    """Effective intensities of keyframes interpolated at given times.

    Parameters
    ----------
    keyframes : sequence of Keyframe
        Strictly increasing times.
    times : array-like of shape (F,)
        Seconds.
    names : sequence of str
        AU order of the columns (:attr:`lianpu.rig.express.MakeupRig.names`).
    easing : str, default "linear"
        Easing of the segments whose keyframe has none (see :data:`EASINGS`).

    Returns
    -------
    ndarray of shape (F, A)
        float64 in [0, 1]; a keyframe's effective intensities exactly at its time, held
        before the first keyframe and after the last.

    Raises
    ------
    InputError
        Unsorted keyframes, an unknown easing, non-finite times.
    AUBankError
        An expression uses an AU that is not in ``names``.
    """
    check_easing(easing, "easing")
    keyframes = as_keyframes(keyframes, None)
    t = np.asarray(times, dtype=np.float64)
    if t.ndim != 1 or not np.isfinite(t).all():
        raise InputError(f"times: expected finite seconds of shape (F,), got shape {t.shape}")
    names = list(names)
    values = np.stack([k.expression.vector(names) for k in keyframes])  # (K, A)
    knots = np.array([k.time for k in keyframes])
    out = np.empty((len(t), len(names)))
    out[t <= knots[0]] = values[0]
    out[t >= knots[-1]] = values[-1]
    # Segment j holds knots[j] <= t < knots[j + 1]. One pass per easing, not per segment:
    # the work is frames x log(keyframes), not frames x keyframes.
    inside = (t > knots[0]) & (t < knots[-1])
    seg = np.clip(np.searchsorted(knots, t, side="right") - 1, 0, max(len(knots) - 2, 0))
    eases = np.array([k.easing or easing for k in keyframes])
    for name in np.unique(eases[:-1]) if len(keyframes) > 1 else ():
        sel = inside & (eases[seg] == name)
        if not sel.any():
            continue
        j = seg[sel]
        u = (t[sel] - knots[j]) / (knots[j + 1] - knots[j])
        s = EASINGS[name](u)[:, None]
        out[sel] = (1.0 - s) * values[j] + s * values[j + 1]
    # (1 - s) a + s b can round a hair above max(a, b); Expression refuses values above 1.
    return np.clip(out, 0.0, 1.0)
