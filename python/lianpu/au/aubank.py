"""The action-unit bank (``au_bank/``): FACS AUs as lattice displacements per pattern class.

Files (all TOML, validated on load; a broken file fails with the file and field named):

- ``lattices.toml``: the lattice of each class (:mod:`lianpu.au.lattices`).
- ``coupling.toml`` (optional): the classes that follow others' motion near their
  outlines (:mod:`lianpu.au.coupling`; the rig fits it per makeup, :mod:`lianpu.rig.couple`).
- ``action_units.toml``: the catalogue, one ``[[au]]`` per AU with ``name`` (``AU1R``),
  ``facs`` (1), ``side`` (``R``, ``L`` or ``C``: the *subject's* side), ``facs_name``,
  ``muscle``, ``region``, ``companion``, ``description`` and ``source``, and optionally
  ``arkit`` (the nearest ARKit/MediaPipe blendshape).
- ``actions/<name>.toml``: the actions of one R or C AU, ``au = "<name>"`` and one
  ``[[action]]`` per class it moves, ``class`` and the relative control-point displacements
  ``dx``, ``dy`` (Cai & Yu eq. 3: ``d = (dx / W, dy / H)``), each ``l+1`` rows (``i`` along
  x) of ``m+1`` numbers (``j`` along y, down).

Sides and mirroring. An R AU's action on a ``right`` class moves the right instance only;
on a ``centre`` class it moves that lattice. An L AU is the exact mirror image of its R
partner: control point ``[i, j]`` takes ``(-dx, dy)`` of ``[l - i, j]`` of the same class
(the left lattice instance is the mirror image of the right one; a centre lattice is
symmetric), unless ``actions/<L name>.toml`` exists, whose actions then replace the mirrored
ones class by class (given on the left instance). A C AU moves a ``right`` class on both
sides: the right instance as stored and the left one mirrored, unless an action with
``instance = "left"`` gives the left one (gaze: both pupils move the same way).
"""

from __future__ import annotations

import dataclasses
import math
import os
import re
import threading
from collections.abc import Mapping
from pathlib import Path
from types import MappingProxyType
from typing import TYPE_CHECKING, ClassVar

import numpy as np

from lianpu._util.files import bundled_folder, excerpt, folder_stamp
from lianpu._util.toml import check_fields, read_toml
from lianpu._util.validate import is_number
from lianpu.au.coupling import load_coupling
from lianpu.au.lattices import InstanceMotion, LatticeSpec, check_lattices, load_lattices
from lianpu.errors import AUBankError

if TYPE_CHECKING:
    from lianpu.au.expression import Expression

__all__ = ["AUBank", "ActionUnit", "au_bank_path", "bank_au_folder", "mirror_displacement"]

_NAME = re.compile(r"AU([1-9][0-9]?)([RL]?)")
_AU_FIELDS = {"name": str, "facs": int, "side": str, "facs_name": str, "muscle": str,
              "region": str, "companion": bool, "arkit": str, "description": str,
              "source": str}
_ACTION_FIELDS = {"class", "dx", "dy", "detail_dx", "detail_dy", "instance", "note"}


def au_bank_path() -> Path | None:
    """The folder of the AU bank that ships with lianpu, or None.

    Looked up in order: ``$LIANPU_AU_BANK``; ``au_bank/`` inside the installed package;
    the repository's ``au_bank/`` beside ``python/lianpu/`` (development tree).

    Returns
    -------
    Path or None
        The folder.
    """
    return bundled_folder("au_bank", ("action_units.toml",), "LIANPU_AU_BANK")


def bank_au_folder(bank_folder: str | os.PathLike | None) -> Path | None:
    """The AU bank a pattern-bank folder carries, ``<bank_folder>/au_bank/``, or None.

    ``lianpu import`` writes one beside patterns that need grown lattices; the makeups of
    that folder use it by default (:meth:`AUBank.for_makeup`, ``--bank`` on the command line).

    Parameters
    ----------
    bank_folder : path-like or None
        A pattern-bank folder.

    Returns
    -------
    Path or None
        The folder, when it holds ``action_units.toml``.
    """
    if bank_folder is None:
        return None
    folder = Path(bank_folder) / "au_bank"
    return folder if (folder / "action_units.toml").is_file() else None


def mirror_displacement(D) -> np.ndarray:
    """The mirror image of relative control-point displacements.

    Control point ``[i, j]`` of the result is ``(-dx, dy)`` of ``[l - i, j]``: the action
    on the mirrored lattice (or, on a lattice symmetric about the midline, the mirrored
    action). Exact: only a sign changes.

    Parameters
    ----------
    D : array-like of shape (..., l+1, m+1, 2)
        Relative displacements.

    Returns
    -------
    ndarray
        Same shape.

    Examples
    --------
    >>> mirror_displacement([[[0.1, 0.2]], [[0.0, 0.0]]])[1, 0].tolist()
    [-0.1, 0.2]
    """
    D = np.asarray(D, dtype=np.float64)
    out = np.array(D[..., ::-1, :, :])
    out[..., 0] = -out[..., 0]
    return out


@dataclasses.dataclass(frozen=True)
class ActionUnit:
    """One action unit of the catalogue.

    Attributes
    ----------
    name : str
        FACS number and side, ``"AU12R"``, ``"AU12L"``, ``"AU26"``.
    facs : int
        FACS number.
    side : str
        ``"R"``, ``"L"`` (the subject's) or ``"C"`` (midline).
    facs_name, muscle, region, arkit, description, source : str
        FACS name, main muscle, face region, nearest ARKit blendshape, what it does,
        where the definition comes from.
    companion : bool
        One of the 10 companion AUs (eyes, teeth) rather than the 40 expression AUs.
    """

    name: str
    facs: int
    side: str
    facs_name: str
    muscle: str
    region: str
    companion: bool
    arkit: str
    description: str
    source: str

    @property
    def partner(self) -> str | None:
        """The AU of the other side (``AU1R`` <-> ``AU1L``), None for a midline AU."""
        if self.side == "C":
            return None
        return f"AU{self.facs}{'L' if self.side == 'R' else 'R'}"


def _read(path: Path) -> dict:
    return read_toml(path, error=AUBankError)


def read_catalogue(path: Path) -> dict[str, ActionUnit]:
    """The AU catalogue of ``action_units.toml`` by name, every entry checked (the file named)."""
    doc = _read(path)
    entries = doc.get("au")
    if set(doc) != {"au"} or not isinstance(entries, list) or not entries:
        raise AUBankError(f"{path}: expected only [[au]] tables")
    out: dict[str, ActionUnit] = {}
    for k, e in enumerate(entries):
        where = f"{path}: au[{k}]"
        if not isinstance(e, dict):
            raise AUBankError(f"{where}: expected a table")
        if isinstance(e.get("name"), str):
            where = f"{path}: {e['name']}"
        check_fields(e, where, _AU_FIELDS, error=AUBankError)
        e = {"arkit": "-", **e}  # no ARKit equivalent (AU11, AU13, ...)
        for field, kind in _AU_FIELDS.items():
            if field not in e:
                raise AUBankError(f"{where}.{field}: missing field")
            v = e[field]
            if not isinstance(v, kind) or (kind is int and isinstance(v, bool)) or (
                    isinstance(v, str) and not v.strip()):
                raise AUBankError(f"{where}.{field}: expected a {'non-empty string' if kind is str else kind.__name__}, got {v!r}")  # noqa: E501
        m = _NAME.fullmatch(e["name"])
        side = {"R": "R", "L": "L", "": "C"}[m.group(2)] if m else None
        if m is None or int(m.group(1)) != e["facs"] or side != e["side"]:
            raise AUBankError(f"{where}.name: expected AU<facs><R|L|nothing for C> matching "
                              f"facs = {e['facs']} and side = {e['side']!r}, got "
                              f"{e['name']!r}")
        if e["name"] in out:
            raise AUBankError(f"{where}: AU {e['name']} listed twice")
        out[e["name"]] = ActionUnit(**e)
    for au in out.values():
        if au.partner is not None and au.partner not in out:
            raise AUBankError(f"{path}: {au.name}: its other side {au.partner} is missing")
    return out


#: One stored action of a class instance: its displacements and its detail lattice's.
_Stored = tuple[np.ndarray, "np.ndarray | None"]


def _mirror(pair: _Stored) -> _Stored:
    """The mirror image of a stored ``(D, detail D or None)``."""
    D, Dd = pair
    return mirror_displacement(D), None if Dd is None else mirror_displacement(Dd)


def _detail_matrix(a: dict, spec: LatticeSpec, where: str) -> np.ndarray | None:
    """An action's ``detail_dx`` and ``detail_dy`` as ``(ld+1, md+1, 2)``, or None."""
    given = [k for k in ("detail_dx", "detail_dy") if k in a]
    if not given:
        return None
    if spec.detail is None:
        raise AUBankError(f"{where}.{given[0]}: class {spec.class_} has no detail lattice "
                          "in lattices.toml")
    if len(given) == 1:
        raise AUBankError(f"{where}: {given[0]} without "
                          f"{({'detail_dx', 'detail_dy'} - set(given)).pop()}: expected both")
    D = np.stack([_matrix(a["detail_dx"], spec.detail.shape, f"{where}.detail_dx"),
                  _matrix(a["detail_dy"], spec.detail.shape, f"{where}.detail_dy")], axis=-1)
    if np.any(D[~spec.detail.free()] != 0.0):
        raise AUBankError(f"{where}: detail_dx/detail_dy move edge control points of the "
                          "detail lattice: expected 0 in the first and last rows and columns")
    return D


def _matrix(v, shape: tuple[int, int], where: str) -> np.ndarray:
    rows, cols = shape
    if (not isinstance(v, list) or len(v) != rows
            or not all(isinstance(r, list) and len(r) == cols for r in v)):
        got = (f"{len(v)} rows of {excerpt([len(r) if isinstance(r, list) else r for r in v])}"
               if isinstance(v, list) else excerpt(v))
        raise AUBankError(f"{where}: expected {rows} rows (l+1 control columns along x) of "
                          f"{cols} numbers (m+1 along y), {rows * cols} control points, got "
                          f"{got}")
    for r in v:
        for x in r:
            if not is_number(x) or not math.isfinite(x):
                raise AUBankError(f"{where}: expected finite numbers, got {excerpt(x)}")
    return np.array(v, dtype=np.float64)


def _bank_folder(folder) -> Path:
    if folder is None:
        folder = au_bank_path()
        if folder is None:
            raise AUBankError("bundled AU bank: not found (expected lianpu/au_bank in the "
                              "package or au_bank/ in the source tree); set LIANPU_AU_BANK")
    return Path(folder)


class AUBank:
    """The action units, their lattices and their displacements.

    Parameters
    ----------
    folder : path-like, optional
        An AU bank folder; the bundled ``au_bank/`` by default.
    pattern_bank : PatternBank, optional
        When given, every pattern of every class must lie inside its lattice box.

    Attributes
    ----------
    folder : Path
        Where it was read from.
    lattices : dict of str to LatticeSpec
        By class.
    coupling : dict of str to dict of str to float
        The classes that follow others (``coupling.toml``, :mod:`lianpu.au.coupling`):
        follower -> {leader: reach in canvas units}, leaders first.
    kept_actions : dict of str to tuple of str
        Per follower, the AUs under which it keeps its own action (``keep_own``).
    aus : dict of str to ActionUnit
        By name, in catalogue order.

    A bank is read once per folder and shared: constructing it again for the same folder
    returns the same object while no file of the folder changed (a changed, added or
    removed file gives a fresh bank). Treat it as immutable.

    Examples
    --------
    >>> bank = AUBank()
    >>> bank is AUBank(), "brow" in bank.classes_moved("AU1R")
    (True, True)
    """

    # One bank per folder, shared: reading 36 TOML files costs tens of ms, and a rig bound
    # to a bank is reused for as long as the bank is (lianpu.MakeupRig keeps its rigs).
    _cache: ClassVar[dict[Path, AUBank]] = {}
    _lock: ClassVar[threading.Lock] = threading.Lock()
    _bundled: ClassVar[tuple[str | None, AUBank] | None] = None
    _stamp: tuple | None
    _pending: tuple[Path, tuple]

    def __new__(cls, folder: str | os.PathLike | None = None, *, pattern_bank=None):
        """The cached bank of ``folder`` while its files are unchanged, else a new one."""
        path = _bank_folder(folder)
        stamp = folder_stamp(path, suffixes=(".toml",))
        with cls._lock:
            hit = cls._cache.get(path.resolve())
        if hit is not None and hit._stamp == stamp:
            return hit
        self = super().__new__(cls)
        self._stamp = None
        self._pending = (path, stamp)
        return self

    def __init__(self, folder: str | os.PathLike | None = None, *, pattern_bank=None):
        if self._stamp is None:  # a new bank: read it (a cached one is already read)
            path, stamp = self._pending
            self.folder = path
            self.lattices: Mapping[str, LatticeSpec] = MappingProxyType(
                load_lattices(self.folder / "lattices.toml"))
            self.aus: Mapping[str, ActionUnit] = MappingProxyType(
                read_catalogue(self.folder / "action_units.toml"))
            coupling, kept = load_coupling(self.folder / "coupling.toml", self.lattices,
                                           self.aus)
            self.coupling: Mapping[str, Mapping[str, float]] = MappingProxyType(coupling)
            self.kept_actions: Mapping[str, tuple[str, ...]] = MappingProxyType(kept)
            # (au, class) -> {instance: D}, relative displacements, as stored or derived;
            # the same for the detail lattices (relative to the detail box).
            self._actions: dict[tuple[str, str], dict[str, np.ndarray]] = {}
            self._details: dict[tuple[str, str], dict[str, np.ndarray]] = {}
            self._load_actions()
            self._presets: dict | None = None
            self._stamp = stamp
            with self._lock:
                self._cache[path.resolve()] = self
                if folder is None:
                    AUBank._bundled = (os.environ.get("LIANPU_AU_BANK"), self)
        if pattern_bank is not None:
            problems = check_lattices(self.lattices, pattern_bank)
            if problems:
                raise AUBankError(f"{self.folder / 'lattices.toml'}: " + "; ".join(problems))

    @classmethod
    def bundled(cls) -> AUBank:
        """The bundled bank as last constructed by ``AUBank()`` (files not re-checked)."""
        # Keyed by $LIANPU_AU_BANK, which chooses the bundled folder (au_bank_path).
        env, bank = cls._bundled if cls._bundled is not None else (None, None)
        if bank is not None and env == os.environ.get("LIANPU_AU_BANK"):
            return bank
        return cls()

    @classmethod
    def for_makeup(cls, makeup) -> AUBank:
        """The AU bank of a makeup's bank folder, ``<folder>/au_bank/``, else the bundled one.

        A folder written by ``lianpu import`` carries its own AU bank when its patterns
        needed grown lattices; its makeups (``<folder>/makeups/<id>.toml``) use it by
        default.

        Parameters
        ----------
        makeup : Makeup
            A makeup (its ``file`` says where it was read from; None for one built in
            Python, which takes the bundled bank).

        Returns
        -------
        AUBank
        """
        file = getattr(makeup, "file", None)
        folder = bank_au_folder(Path(file).parent.parent) if file is not None else None
        return cls(folder) if folder is not None else cls.bundled()

    def presets(self) -> dict[str, Expression]:
        """The preset expressions of ``expressions.toml``, by name, read once per bank.

        Returns
        -------
        dict of str to Expression
            In file order; each has ``name`` set.
        """
        return {name: e for name, (e, _) in self._preset_table().items()}

    def preset(self, name: str) -> Expression:
        """One preset by name (``"happy"``), with a clear error for unknown names."""
        table = self._preset_table()
        if name not in table:
            raise AUBankError(f"preset {name!r}: expected one of {', '.join(table)}")
        return table[name][0]

    def _preset_table(self) -> dict[str, tuple[Expression, str]]:
        if self._presets is None:
            from lianpu.au.expression import load_presets

            self._presets = load_presets(self)
        return self._presets

    # -- loading ----------------------------------------------------------------------------
    def _load_file(self, au: ActionUnit, path: Path) -> dict[str, dict[str, _Stored]]:
        doc = _read(path)
        check_fields(doc, str(path), ("au", "action"), error=AUBankError)
        if doc.get("au") != au.name:
            raise AUBankError(f"{path}: au: expected {au.name!r} (the file name), got "
                              f"{doc.get('au')!r}")
        actions = doc.get("action", [])
        if not isinstance(actions, list):
            raise AUBankError(f"{path}: action: expected [[action]] tables")
        out: dict[str, dict[str, _Stored]] = {}
        for k, a in enumerate(actions):
            where = f"{path}: action[{k}]"
            if not isinstance(a, dict):
                raise AUBankError(f"{where}: expected a table")
            check_fields(a, where, _ACTION_FIELDS, ("class", "dx", "dy"), AUBankError)
            cls = a["class"]
            spec = self.lattices.get(cls) if isinstance(cls, str) else None
            if spec is None:
                raise AUBankError(f"{where}.class: unknown class: expected one of "
                                  f"{sorted(self.lattices)}, got {cls!r}")
            where = f"{path}: action[{k}] ({cls})"
            default = "left" if au.side == "L" and spec.side == "right" else spec.instances[0]
            instance = a.get("instance", default)
            allowed = {"R": ("right", "centre"), "L": ("left", "centre"),
                       "C": ("right", "left", "centre")}[au.side]
            if instance not in spec.instances or instance not in allowed:
                raise AUBankError(f"{where}.instance: expected one of "
                                  f"{[i for i in spec.instances if i in allowed]}, got "
                                  f"{instance!r}")
            D = np.stack([_matrix(a["dx"], spec.shape, f"{where}.dx"),
                          _matrix(a["dy"], spec.shape, f"{where}.dy")], axis=-1)
            if instance in out.get(cls, {}):
                raise AUBankError(f"{where}: class {cls} ({instance}) given twice")
            free = spec.free(instance)
            if np.any(D[~free] != 0.0):
                raise AUBankError(f"{where}: moves control points of the pinned box edges "
                                  f"{list(spec.pinned)} of lattices.toml: expected 0 there")
            out.setdefault(cls, {})[instance] = (D, _detail_matrix(a, spec, where))
        return out

    def _load_actions(self) -> None:
        folder = self.folder / "actions"
        files = {p.stem: p for p in sorted(folder.glob("*.toml"))} if folder.is_dir() else {}
        for stem, path in files.items():
            if stem not in self.aus:
                raise AUBankError(f"{path}: no AU {stem!r} in action_units.toml")
        stored = {name: self._load_file(self.aus[name], path) for name, path in files.items()}
        for name, au in self.aus.items():
            if au.side in ("R", "C") and name not in stored:
                raise AUBankError(f"{folder / (name + '.toml')}: missing: every R and C AU "
                                  "needs its actions file")
        for name, au in self.aus.items():
            if au.side == "L" and au.partner is not None:  # every L AU has its R partner
                acts = {}
                for cls, by_inst in stored[au.partner].items():
                    spec = self.lattices[cls]
                    src = by_inst[spec.instances[0]]
                    acts[cls] = {"left" if spec.side == "right" else "centre": _mirror(src)}
                for cls, by_inst in stored.get(name, {}).items():
                    acts[cls] = by_inst  # the file overrides the mirror image
            else:
                acts = {}
                for cls, by_inst in stored[name].items():
                    spec = self.lattices[cls]
                    acts[cls] = dict(by_inst)
                    if au.side == "C" and spec.side == "right":
                        if "right" not in by_inst:
                            raise AUBankError(f"{files[name]}: {cls}: the left instance is "
                                              "given without the right one")
                        acts[cls].setdefault("left", _mirror(by_inst["right"]))
                    elif au.side == "R" and spec.side == "right" and "right" not in by_inst:
                        raise AUBankError(f"{files[name]}: {cls}: expected the right "
                                          "instance")
            for cls, by_inst in acts.items():
                self._actions[(name, cls)] = {i: D for i, (D, _) in by_inst.items()}
                details = {i: Dd for i, (_, Dd) in by_inst.items() if Dd is not None}
                if details:
                    self._details[(name, cls)] = details

    # -- reading ----------------------------------------------------------------------------
    @property
    def names(self) -> list[str]:
        """Every AU name, in catalogue order (the order of intensity vectors)."""
        return list(self.aus)

    def au(self, name: str) -> ActionUnit:
        """One AU by name (``"AU12R"``), with a clear error for unknown names."""
        if name not in self.aus:
            raise AUBankError(f"AU {name!r}: not in the bank (expected one of "
                              f"{', '.join(self.aus)})")
        return self.aus[name]

    def classes_moved(self, name: str) -> list[str]:
        """The classes an AU acts on, in the order of ``lattices.toml``."""
        self.au(name)
        return [c for c in self.lattices if (name, c) in self._actions]

    def actions(self) -> list[tuple[str, str]]:
        """Every ``(AU, class)`` action, AUs in catalogue order."""
        return [(a, c) for a in self.aus for c in self.classes_moved(a)]

    def displacement(self, name: str, class_: str, instance: str | None = None
                     ) -> np.ndarray:
        """The relative control-point displacements of one AU on one class instance.

        Parameters
        ----------
        name : str
            AU name.
        class_ : str
            Pattern class.
        instance : str, optional
            ``"right"``, ``"left"`` or ``"centre"``; the authored one by default.

        Returns
        -------
        ndarray of shape (l+1, m+1, 2)
            ``(dx / W, dy / H)`` per control point; zeros where the AU does not act.
        """
        self.au(name)
        spec = self._spec(class_)
        instance = instance or spec.instances[0]
        spec._check_instance(instance)
        D = self._actions.get((name, class_), {}).get(instance)
        return np.zeros(spec.shape + (2,)) if D is None else D.copy()

    def stack(self, class_: str, instance: str | None = None,
              names: list[str] | None = None) -> np.ndarray:
        """Every AU's displacements of one class instance, for :class:`lianpu.Rig`.

        Parameters
        ----------
        class_ : str
            Pattern class.
        instance : str, optional
            Lattice instance; the authored one by default.
        names : list of str, optional
            AU order; :attr:`names` by default.

        Returns
        -------
        ndarray of shape (A, l+1, m+1, 2)
            Relative displacements.
        """
        names = self.names if names is None else names
        return np.stack([self.displacement(n, class_, instance) for n in names])

    def detail_stack(self, class_: str, instance: str | None = None,
                     names: list[str] | None = None) -> np.ndarray | None:
        """As :meth:`stack`, for the class instance's detail lattice: ``(A, ld+1, md+1, 2)``.

        Relative to the detail box (:class:`lianpu.au.lattices.DetailSpec`); zeros for the
        AUs that do not move it; None for a class without a detail lattice.
        """
        spec = self._spec(class_)
        if spec.detail is None:
            return None
        instance = instance or spec.instances[0]
        spec._check_instance(instance)
        names = self.names if names is None else names
        zero = np.zeros(spec.detail.shape + (2,))
        for n in names:
            self.au(n)
        return np.stack([self._details.get((n, class_), {}).get(instance, zero).copy()
                         for n in names])

    def motion(self, class_: str, instance: str | None = None,
               names: list[str] | None = None) -> InstanceMotion:
        """How one class instance moves under every AU (arguments as :meth:`stack`).

        Returns
        -------
        InstanceMotion
            Its lattice and detail lattice with their stacks in ``names`` order.
        """
        spec = self._spec(class_)
        instance = instance or spec.instances[0]
        return InstanceMotion(spec, instance, self.stack(class_, instance, names),
                              self.detail_stack(class_, instance, names))

    def _spec(self, class_: str) -> LatticeSpec:
        if class_ not in self.lattices:
            raise AUBankError(f"class {class_!r}: no lattice (expected one of "
                              f"{sorted(self.lattices)})")
        return self.lattices[class_]

    def __repr__(self) -> str:
        return (f"<AUBank {len(self.aus)} AUs, {len(self.actions())} actions, "
                f"{len(self.lattices)} lattices in {self.folder}>")
