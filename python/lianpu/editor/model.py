"""The expression editor's model: its whole state, turned into SVG or PNG, no browser needed.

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

import os
from pathlib import Path

import cv2
import numpy as np

from lianpu._util.files import write_atomic
from lianpu._util.validate import check_unit, is_number
from lianpu.au.aubank import AUBank
from lianpu.au.expression import Expression, presets
from lianpu.bank.drawing import Drawing
from lianpu.bank.makeup import Makeup
from lianpu.bank.patternbank import PatternBank
from lianpu.bank.schema import CANVAS
from lianpu.bank.svgpath import number
from lianpu.bank.svgwrite import drawing_svg
from lianpu.errors import AUBankError, InputError
from lianpu.render.raster import composite, encode_png, image_shape, layer_coverages
from lianpu.rig.express import DEFAULT_TOL, MakeupRig

__all__ = [
    "GROUPS",
    "LATTICE_COLOUR",
    "LATTICE_HALO",
    "LIVE_PRECISION",
    "LIVE_TOL",
    "EditorModel",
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
        value = check_unit(value, name)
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
        self._intensity = check_unit(value, "intensity")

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
        """The deformed face as PNG bytes (the exact-area rasteriser), lattices as in :meth:`svg`.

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
