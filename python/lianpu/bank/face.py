"""The head a makeup is painted on: skin under the layers, hair and a dark contour over them.

One place for every renderer, through :meth:`lianpu.Makeup.drawing`, which puts these groups
in every drawing: :func:`under` is what goes beneath the pattern layers, the canvas outline
in the skin colour; :func:`over` is what goes on top of them,

- the hair (``canvas.hair``, the head above the hairline 发际) in :data:`DEFAULT_HAIR`, so
  that the painted face ends at the hairline as on a real head;
- a thin dark contour along the outline (:data:`CONTOUR_WIDTH` canvas units, centred on it),
  in :data:`DEFAULT_CONTOUR`, so that a white face (曹操, 司马懿) stays a face on a white or
  light ground, and patterns that run to the edge end cleanly.

The rig binds all three to the field lattice, so that they move with the face.
"""

from __future__ import annotations

import numpy as np

from lianpu.bank.canvas import Canvas
from lianpu.bank.pattern import Shape
from lianpu.bank.svgpath import line_cubics

__all__ = ["CONTOUR_WIDTH", "DEFAULT_CONTOUR", "DEFAULT_HAIR", "DEFAULT_SKIN", "FACE_GROUPS",
           "FaceGroup", "contour", "over", "under"]

#: Skin colour under a makeup that gives its ``skin`` role no colour.
DEFAULT_SKIN = "#f1d9c4"
#: The hair above the hairline: a dark slate, apart from both 墨黑 faces and the contour.
DEFAULT_HAIR = "#2e3138"
#: The contour along the head's outline.
DEFAULT_CONTOUR = "#1c1a19"
#: Contour width, canvas units (3 px on a 512 px image), centred on the outline.
CONTOUR_WIDTH = 6.0
#: Samples per curved cubic of the outline before it is offset.
_PER_CURVE = 24

#: ``(group id, title, "#rrggbb", shapes)``: one group of the face, in painting order.
FaceGroup = tuple[str, str, str, tuple[Shape, ...]]


def _samples(sub: np.ndarray) -> np.ndarray:
    """Points along closed cubics ``(S, 4, 2)``, the last end left out.

    A straight cubic (the rig's deformed polylines) gives its start only, a curved one
    :data:`_PER_CURVE` points evenly in its parameter, so a deformed outline always gives as
    many points as the rig's (an animation's frames keep their vertex counts).
    """
    p0, p1, p2, p3 = sub[:, 0], sub[:, 1], sub[:, 2], sub[:, 3]
    chord = p3 - p0
    scale = np.maximum(np.hypot(chord[:, 0], chord[:, 1]), 1e-12)
    def off(q):
        d = q - p0
        return np.abs(chord[:, 0] * d[:, 1] - chord[:, 1] * d[:, 0]) / scale

    off1, off2 = off(p1), off(p2)
    straight = (off1 < 1e-6 * (1 + scale)) & (off2 < 1e-6 * (1 + scale))
    t = np.arange(_PER_CURVE)[:, None] / _PER_CURVE
    out = []
    for k in range(len(sub)):
        if straight[k]:
            out.append(p0[k][None])
        else:
            out.append((1 - t) ** 3 * p0[k] + 3 * t * (1 - t) ** 2 * p1[k]
                       + 3 * t ** 2 * (1 - t) * p2[k] + t ** 3 * p3[k])
    return np.concatenate(out) if out else np.zeros((0, 2))


def contour(outline: tuple[np.ndarray, ...], width: float = CONTOUR_WIDTH) -> Shape:
    """A band ``width`` wide centred on each closed sub-path of ``outline``.

    Parameters
    ----------
    outline : tuple of ndarray of shape (S, 4, 2)
        Closed cubic sub-paths, canvas units.
    width : float, default :data:`CONTOUR_WIDTH`
        Band width, canvas units.

    Returns
    -------
    Shape
        Two closed polygons per sub-path (the outline sampled, then offset out and in by
        ``width / 2`` along the vertex normals), filled ``evenodd``: a ring.

    Examples
    --------
    >>> from lianpu.bank.svgpath import parse_path
    >>> ring = contour(tuple(parse_path("M0 0 H100 V100 H0 Z")), 4.0)
    >>> len(ring.subpaths), ring.fill_rule
    (2, 'evenodd')
    """
    subs = []
    for sub in outline:
        poly = _samples(np.asarray(sub, dtype=np.float64))
        if len(poly) < 3:
            continue
        t = np.roll(poly, -1, axis=0) - np.roll(poly, 1, axis=0)
        t /= np.maximum(np.hypot(t[:, 0], t[:, 1]), 1e-12)[:, None]
        n = np.stack([t[:, 1], -t[:, 0]], 1)  # right of the direction of travel
        x, y = poly[:, 0], poly[:, 1]
        area = 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))
        n *= -1.0 if area < 0 else 1.0  # outward, whichever way the path runs
        subs += [line_cubics(poly + n * width / 2), line_cubics(poly - n * width / 2)]
    return Shape(tuple(subs), "evenodd")


def under(canvas: Canvas | None, skin: str = DEFAULT_SKIN) -> list[FaceGroup]:
    """What is painted beneath the pattern layers: the outline in the skin colour.

    Parameters
    ----------
    canvas : Canvas or None
        The head; nothing without an outline.
    skin : str, default :data:`DEFAULT_SKIN`
        ``#rrggbb`` (:attr:`lianpu.Makeup.skin`).

    Returns
    -------
    list of FaceGroup
        ``[("face", "脸 Face", skin, (outline,))]`` or ``[]``.
    """
    if canvas is None or not canvas.outline:
        return []
    return [("face", "脸 Face", skin, (Shape(tuple(canvas.outline), "nonzero"),))]


def over(canvas: Canvas | None) -> list[FaceGroup]:
    """What is painted over the pattern layers: the hair, then the contour.

    Parameters
    ----------
    canvas : Canvas or None
        As :func:`under`.

    Returns
    -------
    list of FaceGroup
        ``("hair", "发 Hair", DEFAULT_HAIR, ...)`` when the canvas has hair, then
        ``("contour", "轮廓 Contour", DEFAULT_CONTOUR, (ring,))``; ``[]`` without an outline.
    """
    if canvas is None or not canvas.outline:
        return []
    hair = ([("hair", "发 Hair", DEFAULT_HAIR, (Shape(tuple(canvas.hair), "nonzero"),))]
            if canvas.hair else [])
    return hair + [("contour", "轮廓 Contour", DEFAULT_CONTOUR,
                    (contour(tuple(canvas.outline)),))]


#: The ids of the face's groups in a drawing (:func:`under`, :func:`over`).
FACE_GROUPS = ("face", "hair", "contour")
