"""The pattern bank: every pattern, the canvas, the palette and the makeups of a folder.

The bundled bank is found next to the package: ``lianpu/patterns`` inside an installed
wheel, or the repository's top-level ``patterns/`` in a development (editable) tree; the
environment variable ``LIANPU_PATTERNS`` points elsewhere. User folders with the same
layout (``<region>/<class>/<id>.svg``, optionally ``palette.toml``, ``canvas.toml``,
``makeups/*.toml``) are searched as well. Files are read lazily, on first use, and cached;
:meth:`PatternBank.check` reads and validates everything and reports every problem at once.
"""

from __future__ import annotations

import dataclasses
import os
import threading
from pathlib import Path
from typing import ClassVar

from lianpu._util.files import bundled_folder, folder_stamp
from lianpu.bank.canvas import Canvas, load_canvas
from lianpu.bank.makeup import Layer, Makeup, load_makeup
from lianpu.bank.palette import Colour, load_palette
from lianpu.bank.pattern import Pattern, Shape
from lianpu.bank.schema import CLASSES, LAYERS
from lianpu.bank.svgfile import read_pattern_svg
from lianpu.errors import LianpuError, PatternError, missing_file_error

__all__ = ["BankReport", "Layer", "Makeup", "Pattern", "PatternBank", "Shape", "bundled_path"]

_SKIP_DIRS = {"makeups"}


def bundled_path() -> Path | None:
    """The folder of the bank that ships with lianpu, or None when there is none.

    Looked up in order: ``$LIANPU_PATTERNS``; ``patterns/`` inside the installed package
    (wheels); the repository's ``patterns/`` beside ``python/lianpu/`` (development tree).

    Returns
    -------
    Path or None
        The folder.
    """
    return bundled_folder("patterns", ("FORMAT.md", "canvas.toml"), "LIANPU_PATTERNS")


@dataclasses.dataclass
class BankReport:
    """What :meth:`PatternBank.check` found.

    Attributes
    ----------
    roots : list of Path
        The folders checked.
    patterns : int
        Pattern files that loaded and validated.
    makeups : int
        Makeups that loaded and validated.
    errors : list of str
        One message per broken file (file, element or field, reason).
    notes : list of str
        Remarks that are not errors (e.g. a makeup painting out of the usual order).
    """

    roots: list[Path]
    patterns: int = 0
    makeups: int = 0
    errors: list[str] = dataclasses.field(default_factory=list)
    notes: list[str] = dataclasses.field(default_factory=list)

    @property
    def ok(self) -> bool:
        """True when there is no error."""
        return not self.errors

    def __str__(self) -> str:
        head = (f"{self.patterns} patterns, {self.makeups} makeups, {len(self.errors)} "
                f"errors in {', '.join(map(str, self.roots))}")
        lines = [head] + [f"error: {e}" for e in self.errors] + [f"note: {n}"
                                                                   for n in self.notes]
        return "\n".join(lines)


def _roots(folders, bundled: bool) -> list[Path]:
    roots: list[Path] = []
    if bundled:
        b = bundled_path()
        if b is None:
            raise PatternError("bundled bank: not found (expected lianpu/patterns in the "
                               "package or patterns/ in the source tree); set "
                               "LIANPU_PATTERNS or pass bundled=False with a folder")
        roots.append(b)
    for f in folders:
        p = Path(f)
        if not p.is_dir():
            kind = PatternError if p.exists() else missing_file_error(PatternError)
            raise kind(f"{p}: expected a folder of patterns, got "
                       f"{'a file' if p.exists() else 'nothing'}")
        if all(p.resolve() != r.resolve() for r in roots):
            roots.append(p)
    if not roots:
        raise PatternError("PatternBank: expected a folder (or bundled=True), got none")
    return roots


class PatternBank:
    """The patterns, canvas, palette and makeups of one or more folders.

    Parameters
    ----------
    *folders : path-like
        User folders laid out like ``patterns/``. A pattern key or makeup id may appear in
        one folder only.
    bundled : bool, default True
        Include the bank that ships with lianpu (searched first; its canvas is used unless
        it has none). Without it, at least one folder is needed.

    Examples
    --------
    >>> bank = PatternBank()
    >>> bank is PatternBank(), len(bank.patterns(class_="brow")) > 5
    (True, True)
    >>> m = bank.makeup("guan_yu").swap("brow", "bang_chui_mei")
    >>> [layer.pattern.id for layer in m.layers if layer.pattern.class_ == "brow"]
    ['bang_chui_mei']
    """

    # One bank per list of folders, shared (see AUBank): its patterns and makeups are read
    # once, so the same Makeup object comes back and rigs bound to it are reused.
    _cache: ClassVar[dict[tuple[Path, ...], PatternBank]] = {}
    _lock: ClassVar[threading.Lock] = threading.Lock()
    _stamp: tuple | None
    _pending: tuple[list[Path], tuple[Path, ...], tuple]

    def __new__(cls, *folders: str | os.PathLike, bundled: bool = True):
        """The cached bank of ``folders`` while their files are unchanged, else a new one."""
        roots = _roots(folders, bundled)
        stamp = folder_stamp(*roots)
        key = tuple(r.resolve() for r in roots)
        with cls._lock:
            hit = cls._cache.get(key)
        if hit is not None and hit._stamp == stamp:
            return hit
        self = super().__new__(cls)
        self._stamp = None
        self._pending = (roots, key, stamp)
        return self

    def __init__(self, *folders: str | os.PathLike, bundled: bool = True):
        if self._stamp is not None:
            return  # a cached bank, already indexed
        roots, key, stamp = self._pending
        self.roots = roots
        self._files: dict[str, Path] = {}
        self._stray: list[Path] = []
        self._makeup_files: dict[str, Path] = {}
        for root in roots:
            self._index(root)
        self._patterns: dict[str, Pattern] = {}
        self._makeups: dict[str, Makeup] = {}
        self._canvas: Canvas | None = None
        self._palette: dict[str, Colour] | None = None
        #: Palette colours a user folder redefined (filled when the palette is read).
        self.overrides: list[str] = []
        self._stamp = stamp
        with self._lock:
            self._cache[key] = self

    def _index(self, root: Path) -> None:
        for path in sorted(root.rglob("*.svg")):
            rel = path.relative_to(root).parts
            if rel[0] in _SKIP_DIRS:
                continue
            if len(rel) != 3 or rel[1] not in CLASSES or CLASSES[rel[1]].region != rel[0]:
                self._stray.append(path)
                continue
            key = "/".join((*rel[:2], path.stem))
            if key in self._files:
                raise PatternError(f"{path}: pattern {key}: already in {self._files[key]}; a "
                                   "key may appear in one folder only")
            self._files[key] = path
        for path in sorted((root / "makeups").glob("*.toml")):
            if path.stem in self._makeup_files:
                raise PatternError(f"{path}: makeup {path.stem!r}: already in "
                                   f"{self._makeup_files[path.stem]}")
            self._makeup_files[path.stem] = path

    # -- the canvas and the palette -------------------------------------------------------
    @property
    def canvas(self) -> Canvas:
        """The face canvas (``canvas.toml`` of the first folder that has one)."""
        if self._canvas is None:
            for root in self.roots:
                if (root / "canvas.toml").is_file():
                    self._canvas = load_canvas(root / "canvas.toml")
                    break
            else:
                raise PatternError(f"canvas.toml: not found in {', '.join(map(str, self.roots))}")
        return self._canvas

    @property
    def palette(self) -> dict[str, Colour]:
        """Every folder's ``palette.toml`` merged.

        A later folder's colour of the same name replaces the earlier one; the replacements
        are listed in :attr:`overrides`.
        """
        if self._palette is None:
            merged: dict[str, Colour] = {}
            origin: dict[str, Path] = {}
            for root in self.roots:
                path = root / "palette.toml"
                if not path.is_file():
                    continue
                for name, colour in load_palette(path).items():
                    if name in merged and merged[name] != colour:
                        self.overrides.append(f"{path}: colour {name!r} replaces the one in "
                                              f"{origin[name]}")
                    merged[name], origin[name] = colour, path
            if not merged:
                raise PatternError(f"palette.toml: not found in "
                                   f"{', '.join(map(str, self.roots))}")
            self._palette = merged
        return self._palette

    # -- patterns -------------------------------------------------------------------------
    def keys(self) -> list[str]:
        """Every pattern key ``region/class/id``, in painting order then by name."""
        return sorted(self._files, key=lambda k: (LAYERS[CLASSES[k.split("/")[1]].layer], k))

    def __len__(self) -> int:
        return len(self._files)

    def __contains__(self, name: str) -> bool:
        try:
            self._key(name)
        except PatternError:
            return False
        return True

    def _key(self, name: str) -> str:
        if name in self._files:
            return name
        hits = [k for k in self._files if k.rsplit("/", 1)[-1] == name]
        if len(hits) == 1:
            return hits[0]
        if hits:
            raise PatternError(f"pattern {name!r}: ambiguous: expected one of {hits}")
        raise PatternError(f"pattern {name!r}: not in the bank (expected a region/class/id "
                           f"key or an id; {len(self._files)} patterns in "
                           f"{', '.join(map(str, self.roots))})")

    def pattern(self, name: str) -> Pattern:
        """One pattern, by ``region/class/id`` key or by id when that is unique.

        Parameters
        ----------
        name : str
            Key or id.

        Returns
        -------
        Pattern
            The validated pattern.

        Raises
        ------
        PatternError
            Not in the bank, or its file is broken (an :class:`~lianpu.errors.SvgError`).
        """
        key = self._key(name)
        if key not in self._patterns:
            self._patterns[key] = read_pattern_svg(self._files[key], bank_layout=True)
        return self._patterns[key]

    def patterns(self, *, class_: str | None = None, region: str | None = None,
                 layer: str | None = None, side: str | None = None) -> list[Pattern]:
        """Patterns filtered by class, region, painting layer and side, in painting order.

        Parameters
        ----------
        class_, region, layer, side : str, optional
            Keep only patterns with these values.

        Returns
        -------
        list of Pattern
            The matching patterns.
        """
        out = []
        for key in self.keys():
            r, c, _ = key.split("/")
            if (class_ and c != class_) or (region and r != region) or (
                layer and CLASSES[c].layer != layer
            ):
                continue
            p = self.pattern(key)
            if side is None or p.side == side:
                out.append(p)
        return out

    def by_layer(self) -> dict[str, list[Pattern]]:
        """Every pattern grouped by painting layer, layers in painting order."""
        out: dict[str, list[Pattern]] = {}
        for p in self.patterns():
            out.setdefault(p.layer, []).append(p)
        return out

    def classes(self) -> dict[str, list[str]]:
        """Class name -> the keys of its patterns, for every class present."""
        out: dict[str, list[str]] = {}
        for key in self.keys():
            out.setdefault(key.split("/")[1], []).append(key)
        return out

    def class_box(self, class_: str) -> tuple[float, float, float, float]:
        """The lattice box of a class: the bounding box of all its bank patterns.

        Parameters
        ----------
        class_ : str
            The class.

        Returns
        -------
        tuple of 4 floats
            ``(x0, y0, x1, y1)``, canvas units, on the side the patterns are authored.
        """
        members = self.patterns(class_=class_)
        if not members:
            raise PatternError(f"class {class_!r}: no patterns in the bank")
        boxes = [p.right_bounds for p in members]
        return (min(b[0] for b in boxes), min(b[1] for b in boxes),
                max(b[2] for b in boxes), max(b[3] for b in boxes))

    # -- makeups --------------------------------------------------------------------------
    def makeup_ids(self) -> list[str]:
        """The ids of every makeup, sorted."""
        return sorted(self._makeup_files)

    def makeup(self, name: str) -> Makeup:
        """One makeup by id, loaded with its patterns, palette and canvas.

        Parameters
        ----------
        name : str
            The makeup id (file stem of ``makeups/<id>.toml``).

        Returns
        -------
        Makeup
            The validated makeup.
        """
        if name not in self._makeup_files:
            raise PatternError(f"makeup {name!r}: not in the bank (expected one of "
                               f"{self.makeup_ids()})")
        if name not in self._makeups:
            canvas = self.canvas if self._has_canvas() else None
            self._makeups[name] = load_makeup(self._makeup_files[name], self.pattern,
                                              self.palette, canvas)
        return self._makeups[name]

    def makeups(self) -> list[Makeup]:
        """Every makeup, loaded, sorted by id."""
        return [self.makeup(m) for m in self.makeup_ids()]

    def new_makeup(self, id: str, name_zh: str, name_en: str, colours: dict[str, str],
                   **fields) -> Makeup:
        """An empty makeup bound to this bank (its palette, canvas and pattern names).

        Parameters
        ----------
        id : str
            snake_case id.
        name_zh, name_en : str
            Names.
        colours : dict of str to str
            Role -> palette name or ``#rrggbb``.
        **fields
            Other :class:`Makeup` fields (``face_type``, ``credits``).

        Returns
        -------
        Makeup
            With no layers; add them with :meth:`Makeup.add`.
        """
        canvas = self.canvas if self._has_canvas() else None
        return Makeup(id=id, name_zh=name_zh, name_en=name_en, colours=colours,
                      palette=self.palette, canvas=canvas, lookup=self.pattern, **fields)

    def _has_canvas(self) -> bool:
        return any((r / "canvas.toml").is_file() for r in self.roots)

    # -- validation -----------------------------------------------------------------------
    def check(self) -> BankReport:
        """Read and validate every file; collect every problem instead of stopping.

        Returns
        -------
        BankReport
            Counts, errors (file, element or field, reason) and notes.
        """
        report = BankReport(roots=list(self.roots))
        for what, load in (("canvas", lambda: self.canvas), ("palette", lambda: self.palette)):
            try:
                load()
            except LianpuError as e:
                report.errors.append(f"{what}: {e}")
        for path in self._stray:
            report.errors.append(
                f"{path}: expected patterns/<region>/<class>/<id>.svg with a region/class "
                f"from FORMAT.md ({', '.join(s.key for s in CLASSES.values())})"
            )
        ids: dict[str, list[str]] = {}
        for key in self.keys():
            try:
                self.pattern(key)
                report.patterns += 1
                ids.setdefault(key.rsplit("/", 1)[1], []).append(key)
            except LianpuError as e:
                report.errors.append(str(e))
        for ident, keys in ids.items():
            if len(keys) > 1:
                report.notes.append(f"id {ident!r} is used by {keys}: name them by key")
        names = self.makeup_ids()
        if any(e.startswith(("canvas:", "palette:")) for e in report.errors):
            report.notes.append(f"{len(names)} makeups not checked: the canvas or palette is "
                                "broken")
            names = []
        for name in names:
            try:
                m = self.makeup(name)
                report.makeups += 1
            except LianpuError as e:
                report.errors.append(str(e))
                continue
            ranks = [LAYERS[layer.pattern.layer] for layer in m.layers]
            for i in range(1, len(ranks)):
                if ranks[i] < ranks[i - 1]:
                    report.notes.append(
                        f"makeup {name}: layer {i} ({m.layers[i].pattern.key}, painting "
                        f"layer {m.layers[i].pattern.layer}) is painted after a later layer"
                    )
        report.notes.extend(self.overrides)
        return report

    def __repr__(self) -> str:
        return (f"<PatternBank {len(self._files)} patterns, {len(self._makeup_files)} makeups "
                f"in {', '.join(map(str, self.roots))}>")
