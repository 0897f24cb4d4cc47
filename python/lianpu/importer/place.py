"""Placing a drawing on the face canvas: by its face outline, or by named landmarks.

A drawing's coordinates are its own (an editor's page, any size). The importer maps them
to the face canvas with a similarity (uniform scale, rotation only with landmarks, and a
translation), so the art keeps its proportions:

- by the face outline (:func:`face_placement`): the shape labelled ``face`` or ``脸`` (or
  the largest shape), whose bounding box is scaled to the height of the canvas outline,
  its top on the outline's top and its centre on the midline X = 500;
- by landmarks (:func:`landmark_placement`): two or more points of the drawing named after
  canvas landmarks (``eye_centre_r``, ``chin``, ...), fitted in the least-squares sense
  (Umeyama 1991, "Least-squares estimation of transformation parameters between two point
  patterns", IEEE TPAMI 13(4)).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from lianpu.bank.canvas import Canvas
from lianpu.bank.drawing import Drawing
from lianpu.bank.pattern import cubic_bounds
from lianpu.bank.schema import MIDLINE
from lianpu.errors import InputError

__all__ = ["FACE_LABELS", "GRID", "GRID_DECIMALS", "Placement", "face_placement", "face_shape",
           "is_face", "landmark_placement", "names_only"]

#: Words that name the face outline: a shape whose id, or a component of whose label, is
#: made of these words only (``face``, ``脸``, ``脸 Face``) is the face.
FACE_LABELS = ("face", "脸", "outline")


@dataclasses.dataclass(frozen=True)
class Placement:
    """A similarity from drawing units to canvas units, ``X = matrix @ x + offset``.

    Attributes
    ----------
    matrix : ndarray of shape (2, 2)
        Scale times rotation (no reflection).
    offset : ndarray of shape (2,)
        Canvas units.
    how : str
        What it was fitted to, for the report.
    residual : float
        Root-mean-square distance of the landmarks after the fit, canvas units (0 for the
        face outline).
    """

    matrix: np.ndarray
    offset: np.ndarray
    how: str
    residual: float = 0.0

    @property
    def scale(self) -> float:
        """Canvas units per drawing unit."""
        return float(np.sqrt(abs(np.linalg.det(self.matrix))))

    def apply(self, points) -> np.ndarray:
        """Drawing points of any shape ``(..., 2)`` in canvas units, on a grid of GRID.

        The round-off of the page transform (a few ulps of 1000) would make a drawing
        exported from the bank and imported back differ from the bank's own coordinates in
        the last bits; binding flattens adaptively, and an edge on the tolerance's boundary
        flips with such bits, so the rebuilt makeup would be sampled (and its coupled
        pieces fitted) otherwise. On the grid, coordinates the bank wrote with up to six
        decimals come back exactly.
        """
        p = np.asarray(points, dtype=np.float64)
        return np.round(p @ self.matrix.T + self.offset, GRID_DECIMALS)


#: Placed coordinates are rounded to this many decimals of a canvas unit (the canvas is
#: 1250 units high, so 1e-6 units is below a millionth of a pixel at any practical size).
GRID_DECIMALS = 6
#: The grid step, canvas units.
GRID = 10.0 ** -GRID_DECIMALS


def names_only(text: str, words) -> bool:
    """Whether ``text`` (an id or one label component) is made of ``words`` only.

    Numbers are ignored (``face-2``, ``Layer 1``: editors number copies).
    """
    parts = [p for p in text.strip().lower().replace("_", " ").replace("-", " ").split()
             if not p.isdigit()]
    return bool(parts) and all(p in words for p in parts)


def is_face(shape) -> bool:
    """Whether a shape's id, group or a component of its label names the face outline."""
    return any(names_only(p, FACE_LABELS)
               for p in [shape.id, shape.group, *shape.label.split("/")])


def face_shape(drawing: Drawing) -> tuple[int, bool]:
    """The index of the drawing's face outline, and whether it is labelled so.

    The first shape whose id, group, or a component of whose ``/``-separated label, is
    made of the words of :data:`FACE_LABELS` (case-insensitive, numbers ignored);
    otherwise the shape with the largest bounding box.

    Parameters
    ----------
    drawing : Drawing
        A cubic drawing with at least one shape.

    Returns
    -------
    (int, bool)
        Index into ``drawing.shapes``; True when it was found by its label.
    """
    shapes = drawing.shapes
    if not shapes:
        raise InputError("drawing: expected at least one filled shape, got none")
    named = [k for k, s in enumerate(shapes) if is_face(s)]
    if named:
        return named[0], True
    areas = []
    for s in shapes:
        x0, y0, x1, y1 = cubic_bounds(np.concatenate(s.subpaths or ()))
        areas.append((x1 - x0) * (y1 - y0))
    return int(np.argmax(areas)), False


def face_placement(drawing: Drawing, canvas: Canvas, face: int | None = None) -> Placement:
    """The placement that puts the drawing's face outline on the canvas outline.

    Parameters
    ----------
    drawing : Drawing
        A cubic drawing.
    canvas : Canvas
        The face canvas (its outline).
    face : int, optional
        The face shape's index; :func:`face_shape` by default.

    Returns
    -------
    Placement
        Uniform scale: the face's height becomes the outline's; its top goes to the
        outline's top and its horizontal centre to the midline.
    """
    face = face_shape(drawing)[0] if face is None else face
    s = drawing.shapes[face]
    x0, y0, x1, y1 = cubic_bounds(np.concatenate(s.subpaths or ()))
    if not (y1 > y0 and x1 > x0):
        raise InputError(f"shape {s.id!r} (the face outline): expected an area, got the box "
                         f"({x0:g}, {y0:g}, {x1:g}, {y1:g})")
    cx0, cy0, cx1, cy1 = cubic_bounds(np.concatenate(canvas.outline))
    scale = (cy1 - cy0) / (y1 - y0)
    matrix = np.array([[scale, 0.0], [0.0, scale]])
    offset = np.array([MIDLINE - scale * 0.5 * (x0 + x1), cy0 - scale * y0])
    return Placement(matrix, offset, f"face outline {s.id!r}")


def landmark_placement(points: dict[str, tuple[float, float]], canvas: Canvas,
                       where: str = "landmarks") -> Placement:
    """The similarity that best maps named drawing points onto the canvas landmarks.

    Parameters
    ----------
    points : dict of str to (x, y)
        Landmark name (a key of ``canvas.landmarks``, ``_r`` and ``_l`` alike) -> the point
        in drawing units.
    canvas : Canvas
        The face canvas.
    where : str, default "landmarks"
        What error messages call the table.

    Returns
    -------
    Placement
        Least-squares scale, rotation and translation (no reflection).

    Raises
    ------
    InputError
        Fewer than two landmarks, an unknown name, or points that all coincide.
    """
    unknown = [n for n in points if n not in canvas.landmarks]
    if unknown:
        raise InputError(f"{where}.{unknown[0]}: not a canvas landmark: expected one of "
                         f"{', '.join(sorted(canvas.landmarks))}")
    if len(points) < 2:
        raise InputError(f"{where}: expected at least two landmarks, got {len(points)}")
    src = np.array([points[n] for n in points], dtype=np.float64)
    dst = np.array([canvas.landmarks[n] for n in points], dtype=np.float64)
    ms, md = src.mean(axis=0), dst.mean(axis=0)
    a, b = src - ms, dst - md
    var = float((a * a).sum()) / len(src)
    if var <= 0:
        raise InputError(f"{where}: expected distinct points, got {len(src)} that coincide")
    u, sig, vt = np.linalg.svd(b.T @ a / len(src))
    d = np.diag([1.0, np.sign(np.linalg.det(u @ vt)) or 1.0])
    rot = u @ d @ vt
    scale = float(np.trace(np.diag(sig) @ d)) / var
    matrix = scale * rot
    offset = md - matrix @ ms
    fitted = src @ matrix.T + offset
    residual = float(np.sqrt(np.mean(np.sum((fitted - dst) ** 2, axis=1))))
    return Placement(matrix, offset, f"{len(src)} landmarks ({', '.join(points)})", residual)
