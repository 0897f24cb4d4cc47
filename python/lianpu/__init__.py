"""lianpu (脸谱): expressive Peking-opera facial makeup.

Vector patterns are flattened to polylines, bound to free-form deformation (FFD) lattices
per pattern class, and deformed by expressions accumulated from FACS action units. The
kernels are compiled (``lianpu._core``); ``lianpu._reference`` holds their NumPy twins.
Coordinates are face-canvas user units (SVG, y down) throughout.
"""

from lianpu import data
from lianpu._core import (
    BoundPoints,
    InverseStatus,
    Lattice,
    Rig,
    accumulate,
    flatten_cubics,
)
from lianpu._version import __version__
from lianpu.animation import Animation, Keyframe, read_keyframes
from lianpu.aubank import ActionUnit, AUBank
from lianpu.aumap import ExpressionTrack, load_channel_map, to_expressions
from lianpu.aureaders import AUTrack, read_au_file, read_openface, read_pyfeat
from lianpu.bank import PatternBank
from lianpu.errors import (
    AUBankError,
    AUDataError,
    InputError,
    LianpuError,
    LianpuWarning,
    MissingExtraError,
    MissingFileError,
    PatternError,
    SvgError,
    WriteError,
)
from lianpu.express import MakeupRig, express
from lianpu.expression import Expression, parse_expression, preset, presets
from lianpu.makeup import Layer, Makeup
from lianpu.pattern import Pattern
from lianpu.sweep import compare

__all__ = [
    "__version__",
    "data",
    "Animation",
    "Keyframe",
    "read_keyframes",
    "AUDataError",
    "AUTrack",
    "ExpressionTrack",
    "load_channel_map",
    "read_au_file",
    "read_openface",
    "read_pyfeat",
    "to_expressions",
    "AUBank",
    "AUBankError",
    "ActionUnit",
    "Expression",
    "MakeupRig",
    "BoundPoints",
    "InputError",
    "InverseStatus",
    "Lattice",
    "Layer",
    "LianpuError",
    "LianpuWarning",
    "MissingExtraError",
    "MissingFileError",
    "Makeup",
    "Pattern",
    "PatternBank",
    "PatternError",
    "Rig",
    "SvgError",
    "WriteError",
    "accumulate",
    "compare",
    "express",
    "flatten_cubics",
    "parse_expression",
    "preset",
    "presets",
]
