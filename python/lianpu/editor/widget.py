"""The expression editor in Jupyter: a plain-Python model and a thin ipywidgets view.

Cai & Yu's editing interface (§4, Fig. 10) — preset templates, a global intensity slider
(0-100 %), one slider per action unit — live in a notebook:

- :class:`EditorModel` holds the whole state (makeup, per-AU intensities, global intensity,
  left/right lock, show-lattice flag) and turns it into SVG or PNG. It needs no browser
  and no kernel, so the tests drive it directly.
- :class:`ExpressionEditor` is an ``ipywidgets.VBox`` that shows a model: every control
  only forwards its value to the model and redraws the face once.

Binding a makeup costs 20-120 ms (flattening every pattern within the tolerance of any
expression, :class:`~lianpu.rig.express.MakeupRig`), so the model binds each makeup once per
tolerance and keeps the rig; after that one slider update is one call into the compiled
core plus the SVG text, whose length is what costs. The live view therefore draws at the
tolerance and precision of a screen (:data:`LIVE_TOL`, :data:`LIVE_PRECISION`: a median
of 6-11 ms per update for the bank's makeups, against 14-35 ms at the exact settings), and
the exports at the model's own, exact ones.

:meth:`EditorModel.export` replaces the file it is given, atomically, as ``savefig`` does
(``overwrite=False`` refuses an existing one); the editor's export buttons instead pick the
next free name, ``guan_yu-angry.svg``, then
``guan_yu-angry-1.svg``, ``guan_yu-angry-2.svg``, ... (:func:`free_path`).
"""

from __future__ import annotations

import contextlib
import functools
import math
import os
from html import escape
from pathlib import Path
from typing import TYPE_CHECKING

import cv2
import numpy as np

from lianpu._util.files import write_atomic
from lianpu._util.optional import require
from lianpu._util.validate import is_number
from lianpu.au.aubank import AUBank
from lianpu.au.expression import Expression, _unit, presets
from lianpu.bank.drawing import Drawing
from lianpu.bank.makeup import Makeup
from lianpu.bank.patternbank import PatternBank
from lianpu.bank.schema import CANVAS
from lianpu.bank.svgpath import number
from lianpu.bank.svgwrite import drawing_svg
from lianpu.errors import AUBankError, InputError, LianpuError
from lianpu.render.raster import composite, encode_png, image_shape, layer_coverages
from lianpu.rig.express import DEFAULT_TOL, MakeupRig

# The editor is a Jupyter widget: without ipywidgets this module says which extra to install.
if TYPE_CHECKING:
    import ipywidgets as widgets
else:
    widgets = require("ipywidgets", "lianpu.editor.widget (the Jupyter expression editor)")

__all__ = [
    "GROUPS",
    "LATTICE_COLOUR",
    "LATTICE_HALO",
    "LIVE_PRECISION",
    "LIVE_TOL",
    "EditorModel",
    "ExpressionEditor",
    "au_groups",
    "free_path",
]

#: The slider groups, in the order the editor shows them. The AU bank's ``region`` field
#: (``au_bank/action_units.toml``) chooses the group of each expression AU; every companion
#: AU (``companion = true``: eyeballs, pupils, lids, teeth) goes to ``companion`` whatever
#: its region, because those move the eyes and teeth rather than the painted patterns.
#: The bank has a ``cheek`` region (AU6 cheek raiser, AU11 nasolabial deepener), so there
#: is a ``cheeks`` group between the eyes and the nose.
GROUPS: tuple[str, ...] = ("brows", "eyes", "cheeks", "nose", "mouth", "jaw", "companion")

# Bank region -> group name. A region of a user's bank that is not listed here gets a group
# of its own, named after the region, after the listed ones.
_REGION_GROUP = {"brow": "brows", "eye": "eyes", "cheek": "cheeks", "nose": "nose",
                 "mouth": "mouth", "jaw": "jaw"}

#: Decimal places of coordinates in the live view (a hundredth of a canvas unit).
LIVE_PRECISION = 2

#: Flattening tolerance of the live view, canvas units: 0.18 px in the default 360-px view,
#: below the 0.25 px that antialiasing hides (exports use the model's ``tol``, 0.1).
LIVE_TOL = 0.5

#: Colours of the lattice overlay: lines and control points, and the halo under them.
LATTICE_COLOUR = "#00d4ff"
LATTICE_HALO = "#0b1a2e"

_CUSTOM = ""  # the preset dropdown's value when the sliders match no preset
_EXPORT_ATTEMPTS = 10  # free names tried by an export button before it gives up


def au_groups(au_bank: AUBank) -> dict[str, list[str]]:
    """The AUs of a bank grouped for the editor's sliders.

    Parameters
    ----------
    au_bank : AUBank
        The bank; each AU's ``region`` and ``companion`` fields choose its group.

    Returns
    -------
    dict of str to list of str
        Group name (:data:`GROUPS` order, then any region of the bank not in the table) ->
        AU names in catalogue order. Empty groups are left out.

    Examples
    --------
    >>> au_groups(AUBank())["brows"][:2]
    ['AU1R', 'AU1L']
    """
    found: dict[str, list[str]] = {}
    for name, au in au_bank.aus.items():
        group = "companion" if au.companion else _REGION_GROUP.get(au.region, au.region)
        found.setdefault(group, []).append(name)
    order = [g for g in GROUPS if g in found] + [g for g in found if g not in GROUPS]
    return {g: found[g] for g in order}


def free_path(path: str | os.PathLike) -> Path:
    """``path`` when no file is there, else the first free ``<stem>-<k><suffix>``, k = 1, 2, ...

    Parameters
    ----------
    path : path-like
        The wished-for file name.

    Returns
    -------
    Path
        A name that does not exist yet (in the same folder).

    Examples
    --------
    >>> free_path("/nonexistent/guan_yu-angry.svg").name
    'guan_yu-angry.svg'
    """
    path = Path(path)
    k = 0
    candidate = path
    while os.path.lexists(candidate):  # a dangling link takes the name too
        k += 1
        candidate = path.with_name(f"{path.stem}-{k}{path.suffix}")
    return candidate


def _check_bool(value, what: str) -> bool:
    if not isinstance(value, (bool, np.bool_)):
        raise InputError(f"{what}: expected True or False, got {value!r}")
    return bool(value)


class EditorModel:
    """The state of the expression editor, and the face it shows, without any widget.

    Parameters
    ----------
    makeup : Makeup or str, default "guan_yu"
        The makeup to edit, or the id of a makeup of ``pattern_bank``.
    preset : str, optional
        A preset to start from (``"angry"``); neutral (every AU at 0) by default.
    intensity : float, default 1.0
        Global intensity, 0..1 (the paper's 0-100 % slider).
    lock : bool, default True
        Left/right lock: moving one side of a bilateral AU (``AU12R``) moves the other
        (``AU12L``) to the same value.
    show_lattice : bool, default False
        Draw the deformed lattices (control net and control points) over the face.
    pattern_bank : PatternBank, optional
        Where makeup ids are looked up; the bundled bank by default.
    au_bank : AUBank, optional
        The action units; the bundled bank by default.
    tol : float, default 0.1
        Flattening tolerance of the deformed face, canvas units, for every output that
        is not given another (:meth:`svg`, :meth:`png`, :meth:`export`).

    Attributes
    ----------
    pattern_bank : PatternBank
        The pattern bank.
    au_bank : AUBank
        The AU bank.
    presets : dict of str to Expression
        The bank's presets, in file order.
    groups : dict of str to list of str
        Slider group -> AU names (:func:`au_groups`).

    Raises
    ------
    PatternError
        ``makeup`` is an id the bank does not have.
    AUBankError
        ``preset`` is not a preset of the bank.
    InputError
        ``intensity`` outside [0, 1], or a wrong type.

    Examples
    --------
    >>> model = EditorModel("guan_yu", preset="angry")
    >>> model.set_au("AU12R", 0.4)
    ('AU12R', 'AU12L')
    >>> model.set_intensity(0.6)
    >>> model.preset is None, model.expression().effective["AU12L"]
    (True, 0.24)
    >>> model.svg().count("<g id=") == len(model.makeup.layers) + 3   # face, hair, contour
    True
    >>> model.export("angry.png")                                # doctest: +SKIP
    """

    def __init__(self, makeup: Makeup | str = "guan_yu", *, preset: str | None = None,
                 intensity: float = 1.0, lock: bool = True, show_lattice: bool = False,
                 pattern_bank: PatternBank | None = None, au_bank: AUBank | None = None,
                 tol: float = DEFAULT_TOL):
        self.pattern_bank = pattern_bank if pattern_bank is not None else PatternBank()
        self.au_bank = au_bank if au_bank is not None else AUBank()
        self.presets: dict[str, Expression] = presets(self.au_bank)
        self.groups = au_groups(self.au_bank)
        if not is_number(tol) or not tol > 0:
            raise InputError(f"tol: expected a positive number (canvas units), got {tol!r}")
        self.tol = float(tol)
        self._names = self.au_bank.names
        self._alpha = dict.fromkeys(self._names, 0.0)
        self._intensity = 1.0
        self.lock = lock
        self.show_lattice = show_lattice
        # Makeups given as objects, by id: they take the place of the bank's makeup of the
        # same id in this editor (a recoloured guan_yu stays recoloured when chosen again).
        self._given: dict[str, Makeup] = {}
        # (makeup id, tolerance) -> the makeup bound at that tolerance.
        self._rigs: dict[tuple[str, float], MakeupRig] = {}
        # (class, instance) -> (rest control points, AU stack, box size): per AU bank, so
        # shared by every makeup.
        self._lattices: dict[tuple[str, str], np.ndarray] = {}  # rest control points
        self._makeup: Makeup
        self.choose_makeup(makeup)
        self.set_intensity(intensity)
        if preset is not None:
            self.choose_preset(preset)

    # -- state ------------------------------------------------------------------------------
    @property
    def makeup(self) -> Makeup:
        """The neutral makeup being edited."""
        return self._makeup

    @property
    def makeup_id(self) -> str:
        """Its id."""
        return self._makeup.id

    @property
    def makeup_ids(self) -> list[str]:
        """Every makeup the editor can switch to: the bank's and any given as an object."""
        return sorted(set(self.pattern_bank.makeup_ids()) | set(self._given))

    @property
    def names(self) -> list[str]:
        """Every AU name, in catalogue order."""
        return list(self._names)

    @property
    def intensities(self) -> dict[str, float]:
        """AU name -> intensity 0..1, every AU of the bank (a copy)."""
        return dict(self._alpha)

    @property
    def intensity(self) -> float:
        """The global intensity, 0..1."""
        return self._intensity

    @property
    def lock(self) -> bool:
        """Left/right lock: moving ``AUxxR`` moves ``AUxxL`` to the same value, and back."""
        return self._lock

    @lock.setter
    def lock(self, value: bool) -> None:
        # Locking changes no value: the sides meet at the next move of either of them.
        self._lock = _check_bool(value, "lock")

    @property
    def show_lattice(self) -> bool:
        """Whether :meth:`svg` and :meth:`export` draw the deformed lattices over the face."""
        return self._show_lattice

    @show_lattice.setter
    def show_lattice(self, value: bool) -> None:
        self._show_lattice = _check_bool(value, "show_lattice")

    @property
    def preset(self) -> str | None:
        """The first preset whose intensities the AU sliders hold exactly, or None (custom).

        The global intensity does not count: ``angry`` at 60 % is still ``angry``.
        """
        current = {k: v for k, v in self._alpha.items() if v > 0}
        for name, expression in self.presets.items():
            if expression.intensities == current:
                return name
        return None

    # -- changing it ------------------------------------------------------------------------
    def set_au(self, name: str, value: float) -> tuple[str, ...]:
        """Set one AU's intensity (and, when locked, its other side's).

        Parameters
        ----------
        name : str
            An AU of the bank (``"AU12R"``).
        value : float
            Intensity, 0..1 (refused, not clamped, outside).

        Returns
        -------
        tuple of str
            The AUs set: ``(name,)``, or ``(name, partner)`` when the lock moved the pair.

        Raises
        ------
        AUBankError
            ``name`` is not an AU of the bank.
        InputError
            ``value`` is not a number in [0, 1].
        """
        if not isinstance(name, str) or name not in self._alpha:
            raise AUBankError(f"name: expected an AU of the bank ({', '.join(self._names)}), "
                              f"got {name!r}")
        value = _unit(value, name)
        changed = [name]
        partner = self.au_bank.aus[name].partner
        if self._lock and partner is not None:
            changed.append(partner)
        for au in changed:
            self._alpha[au] = value
        return tuple(changed)

    def set_intensity(self, value: float) -> None:
        """Set the global intensity, 0..1 (the editor's slider shows it as 0-100 %).

        Parameters
        ----------
        value : float
            Global intensity; refused outside [0, 1] with :class:`~lianpu.errors.InputError`.
        """
        self._intensity = _unit(value, "intensity")

    def choose_preset(self, name: str) -> None:
        """Set every AU slider to a preset's intensities (the global intensity is kept).

        Parameters
        ----------
        name : str
            A preset of the bank (:attr:`presets`).

        Raises
        ------
        AUBankError
            ``name`` is not a preset.
        """
        if not isinstance(name, str) or name not in self.presets:
            raise AUBankError(f"preset: expected one of {', '.join(self.presets)}, got "
                              f"{name!r}")
        values = self.presets[name].intensities
        for au in self._names:
            self._alpha[au] = values.get(au, 0.0)

    def choose_makeup(self, makeup: Makeup | str) -> None:
        """Edit another makeup, keeping the expression.

        The makeup is bound (:class:`~lianpu.rig.express.MakeupRig`, 20-120 ms) at the
        model's tolerance now, and at any other on first use; the rigs are kept, so
        switching back is instant.

        Parameters
        ----------
        makeup : Makeup or str
            A makeup, or the id of one in :attr:`makeup_ids`.

        Raises
        ------
        PatternError
            An id that neither the bank nor an earlier given makeup has.
        InputError
            Neither a Makeup nor a string.
        """
        given = isinstance(makeup, Makeup)
        if isinstance(makeup, str):
            makeup = self._given.get(makeup) or self.pattern_bank.makeup(makeup)
        elif not given:
            raise InputError(f"makeup: expected a Makeup or a makeup id, got "
                             f"{type(makeup).__name__}")
        self._bound(makeup, self.tol)  # first, so that a makeup that fails changes nothing
        if given:
            self._given[makeup.id] = makeup
        self._makeup = makeup

    def rig(self, tol: float | None = None) -> MakeupRig:
        """The current makeup bound to the AU bank's lattices, bound once per tolerance.

        Parameters
        ----------
        tol : float, optional
            Flattening tolerance, canvas units; the model's :attr:`tol` by default.

        Returns
        -------
        MakeupRig
            Cached by makeup id and tolerance (rebound when a different makeup object of
            the same id was chosen since).
        """
        return self._bound(self._makeup, self.tol if tol is None else tol)

    def _bound(self, makeup: Makeup, tol: float) -> MakeupRig:
        key = (makeup.id, tol)
        rig = self._rigs.get(key)
        if rig is None or rig.makeup is not makeup:
            rig = MakeupRig(makeup, self.au_bank, tol=tol)
            self._rigs[key] = rig
        return rig

    def reset(self) -> None:
        """Back to neutral: every AU at 0 and the global intensity at 100 %.

        The makeup, the lock and the show-lattice flag (choices of view, not of
        expression) are kept.
        """
        self._alpha = dict.fromkeys(self._names, 0.0)
        self._intensity = 1.0

    # -- what it shows ----------------------------------------------------------------------
    def expression(self) -> Expression:
        """The current expression: AU intensities, global intensity, preset name if any."""
        return Expression({k: v for k, v in self._alpha.items() if v > 0}, self._intensity,
                          name=self.preset)

    def deformed(self, *, tol: float | None = None) -> Drawing:
        """The makeup under the current expression (:meth:`MakeupRig.drawing`).

        Parameters
        ----------
        tol : float, optional
            Flattening tolerance, canvas units; the model's :attr:`tol` by default.

        Returns
        -------
        Drawing
            The deformed makeup, polylines in canvas units.
        """
        return self.rig(tol).drawing(self.expression())

    def lattice_points(self) -> dict[tuple[str, str], np.ndarray]:
        """The deformed control points of every lattice the makeup is bound to.

        Returns
        -------
        dict of (str, str) to ndarray of shape (l+1, m+1, 2)
            ``(class, instance)`` -> rest control points plus the expression's
            displacements, canvas units; point ``[i, j]`` is column ``i`` along x, row ``j``
            along y (down).
        """
        out = {}
        for key, dP in self.rig().displacements(self.expression()).items():
            if key not in self._lattices:
                cls, instance = key
                self._lattices[key] = self.au_bank.lattices[cls].lattice(instance).rest_points
            out[key] = self._lattices[key] + dP
        return out

    def svg(self, *, precision: int | None = None, width: float | None = None,
            tol: float | None = None) -> str:
        """The deformed face as a layered SVG document.

        Parameters
        ----------
        precision : int, optional
            Decimal places of coordinates; exact round-trip floats by default (the live
            view uses :data:`LIVE_PRECISION`).
        width : float, optional
            ``width`` attribute, px; none by default (the document fills its container).
        tol : float, optional
            Flattening tolerance, canvas units; the model's :attr:`tol` by default (the
            live view uses :data:`LIVE_TOL`).

        Returns
        -------
        str
            :func:`lianpu.bank.svgwrite.drawing_svg` of :meth:`deformed` (a face ``<g>`` and one
            ``<g>`` per layer); with :attr:`show_lattice`, then a ``<g id="lattice">`` on
            top holding one ``<g id="lattice-<class>-<instance>">`` per lattice: a path of
            the control net's lines and a circle per control point.
        """
        doc = drawing_svg(self.deformed(tol=tol), precision=precision, width=width)
        if not self._show_lattice:
            return doc
        end = doc.rindex("</svg>")
        return doc[:end] + self._lattice_svg(precision) + doc[end:]

    def _lattice_svg(self, precision: int | None) -> str:
        def f(v: float) -> str:
            return number(v, precision)

        # Every line and point is drawn twice, a wide dark halo under a thin light one, so
        # the lattice reads on every makeup colour (red, black, white, blue, gold faces).
        out = [f'<g id="lattice" fill="none" stroke-linejoin="round" '
               f'data-halo="{LATTICE_HALO}" data-colour="{LATTICE_COLOUR}">',
               "<title>FFD lattices</title>"]
        for (cls, instance), grid in self.lattice_points().items():
            lines = [*grid, *grid.transpose(1, 0, 2)]  # columns (i fixed), then rows (j)
            d = "".join("M" + "L".join(f"{f(x)} {f(y)}" for x, y in line) for line in lines)
            points = grid.reshape(-1, 2)
            # The face-wide field lattice is drawn fainter: it spans everything else.
            faint = ' opacity="0.5"' if cls == "field" else ""
            out.append(f'<g id="lattice-{cls}-{instance}" data-class="{cls}" '
                       f'data-instance="{instance}"{faint}>')
            out.append(f'<path d="{d}" stroke="{LATTICE_HALO}" stroke-opacity="0.6" '
                       'stroke-width="3.5"/>')
            out.append(f'<path d="{d}" stroke="{LATTICE_COLOUR}" stroke-width="1.5"/>')
            out += [f'<circle cx="{f(x)}" cy="{f(y)}" r="4" fill="{LATTICE_COLOUR}" '
                    f'stroke="{LATTICE_HALO}" stroke-width="1.5"/>' for x, y in points]
            out.append("</g>")
        out.append("</g>")
        return "\n".join(out) + "\n"

    def png(self, size: int = 512) -> bytes:
        """The deformed face as PNG bytes (the reference rasteriser), lattices as in :meth:`svg`.

        Parameters
        ----------
        size : int, default 512
            Width, px (height 1.25 times that).

        Returns
        -------
        bytes
            The PNG file: straight RGBA, transparent around the face.
        """
        layers = [(c, cov) for _, c, cov in layer_coverages(self.deformed(), size)]
        if self._show_lattice:
            layers += self._lattice_layers(image_shape(size), size)
        return encode_png(composite(layers, image_shape(size)))

    def _lattice_layers(self, shape: tuple[int, int], size: int
                        ) -> list[tuple[str, np.ndarray]]:
        """:meth:`lattice_points` as ``(colour, coverage)`` layers over the face, as in the SVG.

        The opacities of the SVG (the halo's, the faint field lattice's) are folded into the
        coverages, so :func:`lianpu.render.raster.composite` paints them with the face's layers.
        """
        x0, y0, w, _ = CANVAS
        ss = 4  # masks drawn 4 x larger and averaged down: line widths below a pixel hold
        scale = ss * size / w
        shift = 4  # OpenCV's fixed-point coordinates: sixteenths of a pixel
        rows, cols = shape
        faint: list[np.ndarray] = []
        strong: list[np.ndarray] = []
        for (cls, _), grid in self.lattice_points().items():
            (faint if cls == "field" else strong).append(
                np.rint((grid - (x0, y0)) * scale * (1 << shift)).astype(np.int32))
        layers = []
        for grids, opacity in ((faint, 0.5), (strong, 1.0)):
            if not grids:
                continue
            # The halo at 0.6 opacity, then the lines and points, at the group's opacity.
            for width, radius, colour, alpha in ((3.5, 4.75, LATTICE_HALO, 0.6),
                                                 (1.5, 3.25, LATTICE_COLOUR, 1.0)):
                mask = np.zeros((rows * ss, cols * ss), np.uint8)
                for px in grids:
                    lines = [np.ascontiguousarray(p) for p in (*px, *px.transpose(1, 0, 2))]
                    cv2.polylines(mask, lines, False, 255, max(1, round(width * scale)),
                                  cv2.LINE_8, shift)
                    for x, y in px.reshape(-1, 2):
                        cv2.circle(mask, (int(x), int(y)), round(radius * scale * (1 << shift)),
                                   255, -1, cv2.LINE_8, shift)
                coverage = cv2.resize(mask, (cols, rows), interpolation=cv2.INTER_AREA)
                layers.append((colour, coverage * (alpha * opacity / 255.0)))
        return layers

    def export(self, path: str | os.PathLike, *, overwrite: bool = True,
               size: int = 512) -> Path:
        """Write what the editor shows to an ``.svg`` or ``.png`` file.

        Parameters
        ----------
        path : path-like
            Destination; the suffix chooses the format. The SVG is :meth:`svg` exactly
            (round-trip floats, no ``width``); the PNG is :meth:`png`. Both include the
            lattices when :attr:`show_lattice` is on.
        overwrite : bool, default True
            Replace an existing file, atomically; False refuses one (the editor's buttons
            use :func:`free_path` to pick a new name instead).
        size : int, default 512
            PNG width, px.

        Returns
        -------
        Path
            The file written (atomically, through :func:`lianpu._util.files.write_atomic`).

        Raises
        ------
        InputError
            Another suffix, or the file exists and ``overwrite`` is False.
        OSError
            The file cannot be written (no permission, a file where its folder should be).
        """
        path = Path(path)
        suffix = path.suffix.lower()
        if suffix not in (".svg", ".png"):
            raise InputError(f"path: expected a .svg or .png file name, got {str(path)!r}")
        overwrite = _check_bool(overwrite, "overwrite")
        if not overwrite and os.path.lexists(path):  # before a second of rasterising
            raise InputError(f"path: {path} exists; pass overwrite=True to replace it")
        data: bytes | str = self.svg() if suffix == ".svg" else self.png(size)
        return write_atomic(path, data, overwrite=overwrite)

    def __repr__(self) -> str:
        lattice = ", lattice shown" if self._show_lattice else ""
        lock = "locked" if self._lock else "unlocked"
        return (f"<EditorModel {self.makeup_id}: {self.expression()!r}, sides {lock}"
                f"{lattice}>")


class ExpressionEditor(widgets.VBox):
    """The expression editor: an ipywidgets panel over an :class:`EditorModel`.

    Makeup and preset dropdowns, the global intensity slider (0-100 %), one slider per
    AU grouped by region in an accordion, a left/right lock, reset, a show-lattice
    checkbox, export buttons and the live face, redrawn as SVG after every change.

    Parameters
    ----------
    makeup : Makeup or str, default "guan_yu"
        The makeup, or its id in the pattern bank.
    preset : str, optional
        A preset to start from.
    width : float, default 360
        Width of the face view, px.
    precision : int or None, default 2
        Decimal places of coordinates in the live view (exact floats with None).
    live_tol : float, default 0.5
        Flattening tolerance of the live view, canvas units (:data:`LIVE_TOL`); the
        exports use the model's ``tol``.
    folder : path-like, optional
        Where the export buttons write; the working directory at the click by default
        (in Jupyter and Voilà, the notebook's folder).
    png_size : int, default 512
        Width of exported PNGs, px.
    **options
        Passed to :class:`EditorModel` (``intensity``, ``lock``, ``show_lattice``,
        ``pattern_bank``, ``au_bank``, ``tol``).

    Attributes
    ----------
    model : EditorModel
        The state; change it through the widgets (or call :meth:`refresh` after
        changing it directly).
    makeup_dropdown, preset_dropdown : ipywidgets.Dropdown
        The choosers; the preset shows ``(custom)`` when the sliders match no preset.
    intensity_slider : ipywidgets.IntSlider
        Global intensity, percent.
    au_sliders : dict of str to ipywidgets.FloatSlider
        By AU name, 0..1.
    au_accordion : ipywidgets.Accordion
        One panel per group (:func:`au_groups`); the first one open.
    lock_toggle : ipywidgets.ToggleButton
        Left/right lock.
    lattice_checkbox : ipywidgets.Checkbox
        Show the lattices.
    reset_button, export_svg_button, export_png_button : ipywidgets.Button
        Actions; the export buttons never overwrite (:func:`free_path`).
    view : ipywidgets.HTML
        The live SVG.
    status : ipywidgets.HTML
        The last export, or the error that stopped it.

    Examples
    --------
    >>> from lianpu.editor.widget import ExpressionEditor              # doctest: +SKIP
    >>> ExpressionEditor("guan_yu", preset="angry")               # doctest: +SKIP
    """

    def __init__(self, makeup: Makeup | str = "guan_yu", *, preset: str | None = None,
                 width: float = 360, precision: int | None = LIVE_PRECISION,
                 live_tol: float = LIVE_TOL, folder: str | os.PathLike | None = None,
                 png_size: int = 512, **options):
        for value, what, kind in ((width, "width", "a positive number (px)"),
                                  (live_tol, "live_tol", "a positive number (canvas units)"),
                                  (png_size, "png_size", "a positive integer (px)")):
            number = (int,) if what == "png_size" else (int, float)
            if isinstance(value, bool) or not isinstance(value, number) or not value > 0:
                raise InputError(f"{what}: expected {kind}, got {value!r}")
        if precision is not None and (isinstance(precision, bool)
                                      or not isinstance(precision, int) or precision < 0):
            raise InputError(f"precision: expected None or a whole number of decimal places "
                             f">= 0, got {precision!r}")
        self.model = EditorModel(makeup, preset=preset, **options)
        self.width = width
        self.precision = precision
        self.live_tol = live_tol
        self.png_size = png_size
        self.folder = None if folder is None else Path(folder)
        self._quiet = 0
        m = self.model
        self.makeup_dropdown = widgets.Dropdown(options=m.makeup_ids, value=m.makeup_id,
                                                description="makeup")
        self.preset_dropdown = widgets.Dropdown(
            options=[("(custom)", _CUSTOM)] + [(p, p) for p in m.presets],
            value=m.preset or _CUSTOM, description="preset")
        self.intensity_slider = widgets.IntSlider(
            value=round(100 * m.intensity), min=0, max=100, step=1,
            description="intensity", readout_format="d",
            tooltip="global intensity, percent")
        self.lock_toggle = widgets.ToggleButton(
            value=m.lock, description="lock L/R",
            tooltip="move the left and right side of an AU together")
        self.lattice_checkbox = widgets.Checkbox(value=m.show_lattice,
                                                 description="show lattice", indent=False)
        self.reset_button = widgets.Button(description="reset",
                                           tooltip="every AU to 0, intensity 100 %")
        self.export_svg_button = widgets.Button(description="export SVG")
        self.export_png_button = widgets.Button(description="export PNG")
        self.status = widgets.HTML()
        self.view = widgets.HTML(layout=widgets.Layout(width=f"{width}px"))
        self.au_sliders: dict[str, widgets.FloatSlider] = {}
        panels = []
        for names in m.groups.values():
            sliders = []
            for name in names:
                au = m.au_bank.aus[name]
                side = {"R": ", subject's right", "L": ", subject's left"}.get(au.side, "")
                s = widgets.FloatSlider(value=m.intensities[name], min=0.0, max=1.0,
                                        step=0.01, description=name,
                                        readout_format=".2f",
                                        tooltip=f"{au.facs_name}{side}")
                s.observe(functools.partial(self._on_au, name), names="value")
                self.au_sliders[name] = s
                sliders.append(s)
            panels.append(widgets.VBox(sliders))
        self.au_accordion = widgets.Accordion(children=panels, titles=tuple(m.groups),
                                           selected_index=0)
        self.makeup_dropdown.observe(self._on_makeup, names="value")
        self.preset_dropdown.observe(self._on_preset, names="value")
        self.intensity_slider.observe(self._on_intensity, names="value")
        self.lock_toggle.observe(self._on_lock, names="value")
        self.lattice_checkbox.observe(self._on_lattice, names="value")
        self.reset_button.on_click(self._on_reset)
        self.export_svg_button.on_click(lambda _button: self.export_svg())
        self.export_png_button.on_click(lambda _button: self.export_png())
        controls = widgets.VBox([
            self.makeup_dropdown, self.preset_dropdown, self.intensity_slider,
            widgets.HBox([self.lock_toggle, self.reset_button]),
            self.lattice_checkbox, self.au_accordion,
            widgets.HBox([self.export_svg_button, self.export_png_button]), self.status,
        ])
        super().__init__([widgets.HBox([self.view, controls])])
        self.add_class("lianpu-editor")
        self.refresh()

    # -- model -> widgets ------------------------------------------------------------------
    @contextlib.contextmanager
    def _quietly(self):
        # Widget values set from the model must not come back as user changes: one
        # user change, one model update, one redraw.
        self._quiet += 1
        try:
            yield
        finally:
            self._quiet -= 1

    def refresh(self) -> None:
        """Set every control from the model and redraw the face."""
        m = self.model
        with self._quietly():
            self.makeup_dropdown.options = m.makeup_ids
            self.makeup_dropdown.value = m.makeup_id
            self.intensity_slider.value = round(100 * m.intensity)
            self.lock_toggle.value = m.lock
            self.lattice_checkbox.value = m.show_lattice
            values = m.intensities
            for name, slider in self.au_sliders.items():
                slider.value = values[name]
            self.preset_dropdown.value = m.preset or _CUSTOM
        self._redraw()

    def _redraw(self) -> None:
        doc = self.model.svg(precision=self.precision, width=self.width, tol=self.live_tol)
        # The XML declaration means nothing inside HTML: show the <svg> element only.
        self.view.value = doc[doc.index("<svg"):]

    # -- widgets -> model ------------------------------------------------------------------
    def _on_au(self, name: str, change) -> None:
        if self._quiet:
            return
        changed = self.model.set_au(name, change["new"])
        with self._quietly():
            for other in changed:
                if other != name:
                    self.au_sliders[other].value = change["new"]
            self.preset_dropdown.value = self.model.preset or _CUSTOM
        self._redraw()

    def _on_preset(self, change) -> None:
        if self._quiet:
            return
        if change["new"] != _CUSTOM:
            self.model.choose_preset(change["new"])
        self.refresh()  # "(custom)" chosen by hand changes nothing: show what is set

    def _on_makeup(self, change) -> None:
        if self._quiet:
            return
        self.model.choose_makeup(change["new"])
        self._redraw()

    def _on_intensity(self, change) -> None:
        if self._quiet:
            return
        self.model.set_intensity(change["new"] / 100)
        self._redraw()

    def _on_lock(self, change) -> None:
        self.model.lock = change["new"]  # no redraw: locking moves nothing by itself

    def _on_lattice(self, change) -> None:
        if self._quiet:
            return
        self.model.show_lattice = change["new"]
        self._redraw()

    def _on_reset(self, _button) -> None:
        self.model.reset()
        self.refresh()

    def _export(self, suffix: str) -> Path | None:
        m = self.model
        folder = self.folder if self.folder is not None else Path.cwd()
        stem = f"{m.makeup_id}-{m.preset or 'custom'}"
        if not math.isclose(m.intensity, 1.0):
            stem += f"-{round(100 * m.intensity)}pct"
        for _ in range(_EXPORT_ATTEMPTS):
            path = free_path(folder / f"{stem}{suffix}")
            try:
                written = m.export(path, overwrite=False, size=self.png_size)
                break
            except (LianpuError, OSError) as e:
                if isinstance(e, InputError) and os.path.lexists(path):
                    continue  # another process took the name while we drew: the next one
                self.status.value = (f"<span style='color:#b00'>export failed: "
                                     f"{escape(str(e))}</span>")
                return None
        else:
            self.status.value = (f"<span style='color:#b00'>export failed: every name up to "
                                 f"{escape(str(path))} was taken while writing</span>")
            return None
        self.status.value = f"wrote <code>{escape(str(written))}</code>"
        return written

    def __repr__(self) -> str:
        # ipywidgets' own repr lists every child with its value: the whole SVG.
        return f"<ExpressionEditor over {self.model!r}>"

    def export_svg(self) -> Path | None:
        """What the SVG button does: write ``<makeup>-<preset>.svg`` under a free name.

        Returns
        -------
        Path or None
            The file written, or None when writing failed (the reason is in
            :attr:`status`).
        """
        return self._export(".svg")

    def export_png(self) -> Path | None:
        """What the PNG button does: write ``<makeup>-<preset>.png`` under a free name.

        Returns
        -------
        Path or None
            The file written, or None when writing failed (the reason is in
            :attr:`status`).
        """
        return self._export(".png")
