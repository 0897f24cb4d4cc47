"""Expressions over time: keyframes and tracker clips, exported as GIF, MP4, SVG or PNGs.

- :mod:`~lianpu.animate.keyframes`: keyframes and easings (:class:`lianpu.Keyframe`);
- :mod:`~lianpu.animate.clip`: the clip (:class:`Animation`): its frames, from keyframes or
  from a tracker's track, in one core call;
- :mod:`~lianpu.animate.keyframe_file`: keyframe files (:func:`lianpu.read_keyframes`);
- :mod:`~lianpu.animate.export`: one module per format (GIF, MP4, SVG, PNG sequence), and
  :mod:`~lianpu.animate.outputs`, the rules they share (no file half-written or silently
  replaced).
"""

from lianpu.animate.clip import Animation
from lianpu.animate.export.gif import gif_palette
from lianpu.animate.keyframe_file import KeyframeFile, read_keyframes
from lianpu.animate.keyframes import EASINGS, Keyframe, keyframe_intensities
from lianpu.animate.outputs import (
    DEFAULT_SIZE,
    DEFAULT_SS,
    KEYFRAME_FPS,
    MAX_FPS,
    MAX_GIF_FPS,
    MAX_TRACK_FPS,
    MIN_FPS,
    TRACK_FPS,
)

__all__ = [
    "DEFAULT_SIZE",
    "DEFAULT_SS",
    "EASINGS",
    "KEYFRAME_FPS",
    "MAX_FPS",
    "MAX_GIF_FPS",
    "MIN_FPS",
    "MAX_TRACK_FPS",
    "TRACK_FPS",
    "Animation",
    "Keyframe",
    "KeyframeFile",
    "gif_palette",
    "keyframe_intensities",
    "read_keyframes",
]
