"""Keyframe files (TOML) for ``lianpu animate --keyframes`` and :func:`read_keyframes`.

**Keyframe files** (TOML) for ``lianpu animate --keyframes``; all fields but ``keyframe``
are optional::

    makeup = "guan_yu"      # a makeup id of the bank (or pass --makeup)
    fps = 25                # frames per second, > 0 (default 25)
    easing = "smoothstep"   # default easing of every segment (default "linear")
    duration = 4.0          # seconds, >= the last keyframe time (default: that time)

    [[keyframe]]
    time = 0.0              # seconds, >= 0, strictly increasing
    expression = "neutral"  # a preset or AU items, as lianpu.parse_expression reads them

    [[keyframe]]
    time = 1.0
    expression = "happy, AU26=0.2"
    intensity = 0.8         # global intensity 0..1 (default 1)
    easing = "ease-out"     # this keyframe to the next (default: the file's easing)

Errors name the file and the field, ``keyframe[i]`` counting the ``[[keyframe]]`` tables
from 0. ``lianpu.data.keyframes_file()`` is an example.
"""

from __future__ import annotations

import dataclasses
import os
from pathlib import Path

from lianpu._util import budget as _budget
from lianpu._util.budget import MAX_FRAMES, MAX_KEYFRAMES
from lianpu._util.files import excerpt
from lianpu._util.toml import check_fields, read_toml
from lianpu.animate.clip import Animation
from lianpu.animate.keyframes import Keyframe, check_easing, check_fps, check_number
from lianpu.animate.outputs import KEYFRAME_FPS
from lianpu.au.expression import parse_expression
from lianpu.errors import InputError, LianpuError
from lianpu.rig.express import MakeupRig


@dataclasses.dataclass(frozen=True)
class KeyframeFile:
    """A keyframe file, read and checked (see the module notes for the format).

    Attributes
    ----------
    path : Path
        The file.
    makeup : str or None
        The makeup id, if the file names one.
    fps : float
        Frames per second.
    easing : str
        Default easing of the segments.
    duration : float or None
        Seconds, if given.
    keyframes : tuple of Keyframe
        Strictly increasing times.
    """

    path: Path
    makeup: str | None
    fps: float
    easing: str
    duration: float | None
    keyframes: tuple[Keyframe, ...]

    def animation(self, rig: MakeupRig, *, fps: float | None = None,
                  easing: str | None = None, max_frames: int = MAX_FRAMES) -> Animation:
        """The animation of this file on a rig.

        Parameters
        ----------
        rig : MakeupRig
            The bound makeup (normally of :attr:`makeup`).
        fps : float, optional
            Replaces the file's frame rate.
        easing : str, optional
            Replaces the file's default easing (keyframes with their own keep theirs).
        max_frames : int, default :data:`lianpu._util.budget.MAX_FRAMES`
            Budget of frames, checked before any is made.

        Returns
        -------
        Animation
            As :meth:`Animation.from_keyframes`.
        """
        try:
            return Animation.from_keyframes(rig, self.keyframes,
                                            fps=self.fps if fps is None else fps,
                                            easing=self.easing if easing is None else easing,
                                            duration=self.duration, max_frames=max_frames,
                                            max_keyframes=len(self.keyframes))
        except InputError as e:
            raise InputError(f"{self.path}: {e}") from None


_TOP = ("duration", "easing", "fps", "keyframe", "makeup")


_KEY = ("easing", "expression", "intensity", "time")


def read_keyframes(path: str | os.PathLike, au_bank=None, *,
                   max_keyframes: int = MAX_KEYFRAMES) -> KeyframeFile:
    """Read a keyframe file (TOML; the format is in the module notes).

    Parameters
    ----------
    path : path-like
        The file.
    au_bank : AUBank, optional
        Resolves presets and AU names; the bundled bank by default.
    max_keyframes : int, default :data:`lianpu._util.budget.MAX_KEYFRAMES`
        Budget: a file of more ``[[keyframe]]`` tables is refused before they are read.

    Returns
    -------
    KeyframeFile
        The checked content.

    Raises
    ------
    InputError
        Unreadable or invalid TOML, an unknown or missing field, a value of the wrong type
        or range, times that do not strictly increase, an expression that does not parse
        (unknown preset or AU), more keyframes than the budget; the file and field are
        named.
    """
    from lianpu.au.aubank import AUBank

    max_keyframes = _budget.limit(max_keyframes, "max_keyframes")

    path = Path(path)
    doc = read_toml(path, error=InputError)
    unknown = sorted(set(doc) - set(_TOP))
    if unknown:
        raise InputError(f"{path}: {unknown[0]}: unknown field: expected only {list(_TOP)}")

    def field(name: str, check, default=None):
        if name not in doc:
            return default
        try:
            return check(doc[name])
        except InputError as e:
            raise InputError(f"{path}: {name}: {_reason(e, name)}") from None

    def text(v):
        if not isinstance(v, str) or not v:
            raise InputError(f"expected a non-empty string, got {v!r}")
        return v

    makeup = field("makeup", text)
    fps = field("fps", lambda v: check_fps(v, "fps"), KEYFRAME_FPS)
    easing = field("easing", lambda v: check_easing(v, "easing"), "linear")
    duration = field("duration", lambda v: check_number(v, "duration", minimum=0.0))
    tables = doc.get("keyframe")
    if tables is None:
        raise InputError(f"{path}: keyframe: missing field: expected [[keyframe]] tables with "
                         "time and expression")
    if not isinstance(tables, list) or not tables or \
            not all(isinstance(t, dict) for t in tables):
        raise InputError(f"{path}: keyframe: expected one or more [[keyframe]] tables, got "
                         f"{excerpt(tables)}")
    _budget.check(f"{path}: keyframe", len(tables), max_keyframes, "max_keyframes",
                  "keyframes")
    bank = au_bank if au_bank is not None else AUBank()
    frames: list[Keyframe] = []
    for i, table in enumerate(tables):
        where = f"{path}: keyframe[{i}]"
        check_fields(table, where, _KEY, ("time", "expression"), error=InputError)
        try:
            time = check_number(table["time"], "time", minimum=0.0)
        except InputError as e:
            raise InputError(f"{where}.time: {_reason(e, 'time')}") from None
        if frames and not time > frames[-1].time:
            raise InputError(f"{where}.time: {time:g} s is not after keyframe[{i - 1}].time "
                             f"{frames[-1].time:g} s: expected strictly increasing times")
        try:
            intensity = check_number(table.get("intensity", 1.0), "intensity", minimum=0.0)
            if intensity > 1.0:
                raise InputError(f"expected a number in [0, 1], got {intensity!r}")
        except InputError as e:
            raise InputError(f"{where}.intensity: {_reason(e, 'intensity')}") from None
        spec = table["expression"]
        if not isinstance(spec, str):
            raise InputError(f"{where}.expression: expected a string (a preset or AU=value "
                             f"items), got {spec!r}")
        try:
            expression = parse_expression(spec, bank, intensity)
        except LianpuError as e:
            raise InputError(f"{where}.expression: {_reason(e, 'expression')}") from None
        seg = table.get("easing")
        if seg is not None:
            try:
                check_easing(seg, "easing")
            except InputError as e:
                raise InputError(f"{where}.easing: {_reason(e, 'easing')}") from None
        frames.append(Keyframe(time, expression, seg))
    if duration is not None and duration < frames[-1].time:
        raise InputError(f"{path}: duration: expected at least the last keyframe's time "
                         f"{frames[-1].time:g} s, got {duration:g} s")
    return KeyframeFile(path, makeup, fps, easing, duration, tuple(frames))


def _reason(e: LianpuError, name: str) -> str:
    """The message of a check of field ``name`` without its leading ``name:``."""
    text = str(e)
    return text.removeprefix(f"{name}: ")
