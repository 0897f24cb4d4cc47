"""Bank makeups redrawn as an editor would hand them over: moved, scaled and relabelled."""

import numpy as np

import lianpu
from lianpu.bank.drawing import Drawing, FilledShape
from lianpu.importer.classify import CLASS_NAMES

#: The similarity the tests put the art through: canvas -> "page" units.
SCALE, SHIFT = 0.37, np.array([120.0, -40.0])


def chinese(cls: str) -> str:
    return next(n for n in CLASS_NAMES[cls] if not n.isascii())


def editor_drawing(makeup, *, scale=SCALE, shift=SHIFT, labels=True) -> Drawing:
    """``makeup``'s drawing in page units, each pattern shape labelled by its class.

    Shapes keep their group (one per makeup layer); a shape's label is ``<title>/<class>``,
    the class name in English for even layers and in Chinese for odd ones, so that both
    are read. The face keeps its ``脸 Face`` label; hair and contour theirs.
    """
    d = makeup.drawing()
    parts = makeup.parts()
    by_group = {}
    for part in parts:
        if part.pattern is not None:
            by_group[part.group.id] = part.pattern.class_
    layer_of = {g.id: k for k, g in enumerate(d.layout.groups)}
    shapes = []
    for s in d.shapes:
        label = s.label
        cls = by_group.get(s.group)
        if labels and cls is not None:
            name = cls if layer_of[s.group] % 2 == 0 else chinese(cls)
            label = f"{s.label}/{name}"
        elif not labels and cls is not None:
            label = ""
        subs = tuple(np.asarray(sub) * scale + shift for sub in s.subpaths)
        shapes.append(FilledShape(s.id, label, s.group, s.fill, s.opacity, s.fill_rule,
                                  subpaths=subs))
    x0, y0, x1, y1 = d.view
    view = tuple(np.array([x0, y0, x1, y1]) * scale + np.tile(shift, 2))
    return Drawing.from_shapes(shapes, groups=d.layout.groups, view=view, title=d.title)


def bank():
    return lianpu.PatternBank()
