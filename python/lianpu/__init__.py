"""lianpu (脸谱): expressive Peking-opera facial makeup.

Vector patterns are flattened to polylines, bound to free-form deformation (FFD) lattices
per pattern class, and deformed by expressions accumulated from FACS action units. The
kernels are compiled (``lianpu._core``); ``lianpu._reference`` holds their NumPy twins.
Coordinates are face-canvas user units (SVG, y down) throughout.
"""

from lianpu import data
from lianpu._kernels import (
    BoundPoints,
    InverseStatus,
    Lattice,
    Rig,
    accumulate,
    flatten_cubics,
)
from lianpu._version import __version__
from lianpu.animate import Animation, Keyframe, read_keyframes
from lianpu.au.aubank import ActionUnit, AUBank
from lianpu.au.channel_map import ExpressionTrack, load_channel_map, to_expressions
from lianpu.au.expression import Expression, parse_expression, preset, presets
from lianpu.au.tracks import AUTrack, read_au_file, read_openface, read_pyfeat
from lianpu.bank.drawing import Drawing, FilledShape, Frames
from lianpu.bank.makeup import Layer, Makeup
from lianpu.bank.pattern import Pattern
from lianpu.bank.patternbank import PatternBank
from lianpu.bank.svgread import read_svg
from lianpu.comparison.sweep import compare
from lianpu.editor.model import EditorModel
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
from lianpu.importer import import_drawing
from lianpu.render.files import write_render
from lianpu.render.plot import plot
from lianpu.render.raster import rasterize_makeup
from lianpu.render.svg import makeup_svg
from lianpu.rig.express import MakeupRig, express


def __getattr__(name: str):
    # The editor needs ipywidgets (lianpu[jupyter]): imported when it is asked for, so that
    # `import lianpu` stays light.
    if name == "ExpressionEditor":
        from lianpu.editor.widget import ExpressionEditor

        return ExpressionEditor
    raise AttributeError(f"module 'lianpu' has no attribute {name!r}")


__all__ = [
    "__version__",
    "data",
    "Animation",
    "Keyframe",
    "read_keyframes",
    "read_svg",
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
    "Drawing",
    "EditorModel",
    "FilledShape",
    "Frames",
    "makeup_svg",
    "plot",
    "rasterize_makeup",
    "write_render",
    "express",
    "flatten_cubics",
    "import_drawing",
    "parse_expression",
    "preset",
    "presets",
]
