"""Small files that ship with lianpu, so that every example runs from an empty folder.

========================  ==================================================================
``sample_track_file()``   ``openface_sample.csv``: the action units OpenFace 1.x measured on
                          100 frames of a real face (from Py-Feat's test data, MIT; see
                          ``README.md`` beside this file). Its timestamps step by 1 ms, not
                          a capture rate: animate it with ``video_fps=`` / ``--video-fps``.
``keyframes_file()``      ``keyframes.toml``: 关羽 smiles, holds it, turns angry and calms
                          down over 4 s (the format is in :mod:`lianpu.animate.keyframe_file`).
``inkscape_face_file()``  ``inkscape_face.svg``: a makeup drawn as Inkscape 1.2 saves it
                          (layers, a ``<style>`` sheet, ellipses, a hidden layer), for
                          :func:`lianpu.read_svg` and :func:`lianpu.import_drawing`.
========================  ==================================================================

The functions return paths inside the installed package; read them with
:func:`lianpu.read_au_file` and :func:`lianpu.read_keyframes`, or copy them out with
``lianpu data NAME -o FILE``.
"""

from __future__ import annotations

from pathlib import Path

__all__ = ["FILES", "inkscape_face_file", "keyframes_file", "path", "sample_track_file"]

HERE = Path(__file__).resolve().parent

#: The name `lianpu data` takes -> the shipped file.
FILES = {"sample-track": "openface_sample.csv", "keyframes": "keyframes.toml",
         "inkscape-face": "inkscape_face.svg"}


def path(name: str) -> Path:
    """The shipped file called ``name`` (a key of :data:`FILES`).

    Parameters
    ----------
    name : str
        ``"sample-track"``, ``"keyframes"`` or ``"inkscape-face"``.

    Returns
    -------
    Path
        The file inside the installed package.

    Raises
    ------
    InputError
        An unknown name.
    """
    from lianpu.errors import InputError

    if name not in FILES:
        raise InputError(f"name: expected one of {sorted(FILES)}, got {str(name)[:80]!r}")
    return HERE / FILES[name]


def sample_track_file() -> Path:
    """The OpenFace sample, 100 frames of real AU measurements (CSV).

    Returns
    -------
    Path
        ``openface_sample.csv`` inside the package.

    Examples
    --------
    >>> import lianpu
    >>> len(lianpu.read_au_file(sample_track_file()))
    100
    """
    return path("sample-track")


def keyframes_file() -> Path:
    """The example keyframe file (TOML): 关羽, neutral to happy to angry and back, 4 s.

    Returns
    -------
    Path
        ``keyframes.toml`` inside the package.

    Examples
    --------
    >>> import lianpu
    >>> lianpu.read_keyframes(keyframes_file()).makeup
    'guan_yu'
    """
    return path("keyframes")


def inkscape_face_file() -> Path:
    """A makeup drawn as Inkscape saves it (SVG): layers, CSS classes, ellipses.

    Returns
    -------
    Path
        ``inkscape_face.svg`` inside the package.

    Examples
    --------
    >>> import lianpu
    >>> len(lianpu.read_svg(inkscape_face_file()))
    10
    """
    return path("inkscape-face")
