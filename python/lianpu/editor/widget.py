"""The expression editor in Jupyter: an ``ipywidgets.VBox`` showing an :class:`EditorModel`.

Every control only forwards its value to the model (:mod:`lianpu.editor.model`) and redraws
the face once; the export buttons pick the next free file name (:func:`free_path`).
"""

from __future__ import annotations

import contextlib
import functools
import math
import os
from html import escape
from pathlib import Path
from typing import TYPE_CHECKING

from lianpu._util.optional import require
from lianpu.bank.makeup import Makeup
from lianpu.editor.model import LIVE_PRECISION, LIVE_TOL, EditorModel, free_path
from lianpu.errors import InputError, LianpuError

# The editor is a Jupyter widget: without ipywidgets this module says which extra to install.
if TYPE_CHECKING:
    import ipywidgets as widgets
else:
    widgets = require("ipywidgets", "lianpu.editor.widget (the Jupyter expression editor)")

__all__ = ["EditorModel", "ExpressionEditor"]

_CUSTOM = ""  # the preset dropdown's value when the sliders match no preset
_EXPORT_ATTEMPTS = 10  # free names tried by an export button before it gives up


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
