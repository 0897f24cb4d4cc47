"""How well the fitted actions reproduce the measured face (``au_bank/fit/``, ``FIT.md``).

The actions of the fitted AUs (``au_bank/authoring/fit_facekit.py``) are lattice
displacements fitted to the ICT FaceKit's measured displacement fields (USC Institute for
Creative Technologies, MIT licence), registered onto the face canvas. The bank keeps what a
report needs, so that it can be recomputed from an installed package:

- ``fit/fit.toml``: the opera gain per region (``[gains]``), each fitted AU's region and
  FaceKit shapes (``[fitted.<AU>]``), why the others are hand-authored (``[hand.<AU>]``), and
  the registration residuals (``[registration]``).
- ``fit/measured.npz``: per class instance the pattern points the fit used
  (``points/<class>/<instance>``, canvas units) and per fitted AU the registered measured
  displacement at those points at intensity 1, before the gain
  (``field/<AU>/<class>/<instance>``, canvas units).

:func:`fit_table` compares, per (AU, class instance), the lattice motion of the bank's
action at those points with ``gain * measured``: their cosine similarity (over all points'
x and y together) and the relative residual ``|fitted - gain * measured| / |gain *
measured|``. :func:`format_fit_table` writes it as Markdown (``lianpu au-bank fit
--report``).
"""

from __future__ import annotations

import dataclasses
import math
import zipfile
from pathlib import Path

import numpy as np

from lianpu._util.toml import read_toml
from lianpu.au.aubank import AUBank
from lianpu.errors import AUBankError

__all__ = ["FitField", "FitRow", "MOVED", "TARGET_MEDIAN", "TARGET_MIN", "fit_fields", "fit_table",
           "format_fit_table", "load_fit"]

#: Canvas units: an action that moves a class instance by more than this must meet
#: :data:`TARGET_MIN`.
MOVED = 2.0
#: Target of the fit: the median cosine over every row.
TARGET_MEDIAN = 0.95
#: Target of the fit: the least cosine over the moved rows.
TARGET_MIN = 0.8


@dataclasses.dataclass(frozen=True)
class FitRow:
    """One (AU, class instance) of the fidelity table.

    Attributes
    ----------
    au, class_, instance : str
        The action.
    gain : float
        Opera gain of the AU's region.
    peak : float
        Largest motion of ``gain * measured`` at a pattern point, canvas units.
    cosine : float
        Cosine similarity of the fitted lattice motion and ``gain * measured``.
    residual : float
        ``|fitted - gain * measured| / |gain * measured|`` (Euclidean norms over every point).
    points : int
        Pattern points compared.
    """

    au: str
    class_: str
    instance: str
    gain: float
    peak: float
    cosine: float
    residual: float
    points: int

    @property
    def moved(self) -> bool:
        """The action moves the class by more than :data:`MOVED` canvas units."""
        return self.peak > MOVED


def load_fit(folder: str | Path) -> tuple[dict, dict[str, np.ndarray]]:
    """``fit/fit.toml`` and the arrays of ``fit/measured.npz`` of an AU bank folder.

    Parameters
    ----------
    folder : path-like
        The AU bank folder.

    Returns
    -------
    tuple of (dict, dict of str to ndarray)
        The TOML document and the arrays (float64).

    Raises
    ------
    AUBankError
        A file is missing or unreadable; the message names it.
    """
    folder = Path(folder) / "fit"
    toml, npz = folder / "fit.toml", folder / "measured.npz"
    for p in (toml, npz):
        if not p.is_file():
            raise AUBankError(f"{p}: missing: this AU bank has no fit data (written by "
                              "au_bank/authoring/fit_facekit.py)")
    doc = read_toml(toml, error=AUBankError)
    try:
        with np.load(npz, allow_pickle=False) as d:
            arrays = {k: np.asarray(d[k], dtype=np.float64) for k in d.files}
    except (OSError, ValueError, zipfile.BadZipFile) as e:
        raise AUBankError(f"{npz}: cannot be read as a .npz file: {e}") from None
    return doc, arrays


def _gain(doc: dict, au: str, where: Path) -> float:
    entry = doc.get("fitted", {}).get(au)
    region = entry.get("region") if isinstance(entry, dict) else None
    gain = doc.get("gains", {}).get(region)
    if isinstance(gain, bool) or not isinstance(gain, (int, float)) or not math.isfinite(gain):
        raise AUBankError(f"{where}: [fitted.{au}].region: expected a region of [gains], got "
                          f"{region!r}")
    return float(gain)


@dataclasses.dataclass(frozen=True)
class FitField:
    """The measured and the fitted motion of one (AU, class instance) at its pattern points.

    Attributes
    ----------
    au, class_, instance : str
        The action.
    gain : float
        Opera gain of the AU's region.
    points : ndarray of shape (n, 2)
        The class's pattern points on the canvas, canvas units.
    measured : ndarray of shape (n, 2)
        ``gain`` times the FaceKit's motion there, canvas units.
    fitted : ndarray of shape (n, 2)
        The fitted lattice action's motion there, canvas units.
    """

    au: str
    class_: str
    instance: str
    gain: float
    points: np.ndarray
    measured: np.ndarray
    fitted: np.ndarray


def fit_fields(au_bank: AUBank | None = None, au: str | None = None) -> list[FitField]:
    """Every fitted (AU, class instance) action beside the motion it was fitted to.

    Parameters
    ----------
    au_bank : AUBank, optional
        The bank; the bundled one by default.
    au : str, optional
        Only this AU's actions (none when it is not fitted); every AU's by default.

    Returns
    -------
    list of FitField
        In the order of ``fit/measured.npz``.

    Raises
    ------
    AUBankError
        The bank has no fit data, or it names an AU, class or instance the bank lacks, or
        its arrays do not match.

    Examples
    --------
    >>> f = fit_fields()[0]
    >>> f.points.shape == f.measured.shape == f.fitted.shape
    True
    """
    au_bank = AUBank() if au_bank is None else au_bank
    doc, arrays = load_fit(au_bank.folder)
    where = au_bank.folder / "fit" / "measured.npz"
    fields = []
    for key, m in arrays.items():
        parts = key.split("/")
        if parts[0] != "field":
            continue
        if len(parts) != 4:
            raise AUBankError(f"{where}: {key}: expected field/<AU>/<class>/<instance>")
        _, name, cls, inst = parts
        if au is not None and name != au:
            continue
        if name not in au_bank.aus or cls not in au_bank.lattices:
            raise AUBankError(f"{where}: {key}: no such AU or class in {au_bank.folder}")
        spec = au_bank.lattices[cls]
        q = arrays.get(f"points/{cls}/{inst}")
        if q is None or inst not in spec.instances or q.shape != m.shape or q.shape[-1] != 2:
            raise AUBankError(f"{where}: {key}: expected points/{cls}/{inst} of the same "
                              f"shape (n, 2), got {None if q is None else q.shape} and "
                              f"{m.shape}")
        gain = _gain(doc, name, au_bank.folder / "fit" / "fit.toml")
        fitted = au_bank.motion(cls, inst, [name]).motion(q)[0]
        fields.append(FitField(name, cls, inst, gain, q, gain * m, fitted))
    return fields


def fit_table(au_bank: AUBank | None = None) -> list[FitRow]:
    """The fidelity of every fitted (AU, class instance) action of a bank.

    Parameters
    ----------
    au_bank : AUBank, optional
        The bank; the bundled one by default.

    Returns
    -------
    list of FitRow
        In the order of ``fit/measured.npz``.

    Raises
    ------
    AUBankError
        As :func:`fit_fields`.
    """
    rows = []
    for f in fit_fields(au_bank):
        fitted, target = f.fitted, f.measured
        nf, nt = np.linalg.norm(fitted), np.linalg.norm(target)
        cosine = float((fitted * target).sum() / (nf * nt)) if nf > 0 and nt > 0 else 0.0
        residual = float(np.linalg.norm(fitted - target) / nt) if nt > 0 else math.inf
        rows.append(FitRow(f.au, f.class_, f.instance, f.gain,
                           float(np.hypot(*target.T).max()), cosine, residual, len(f.points)))
    return rows


def summary(rows: list[FitRow]) -> dict[str, float]:
    """Median and least cosine, count of moved rows below :data:`TARGET_MIN`."""
    cos = np.array([r.cosine for r in rows])
    moved = np.array([r.cosine for r in rows if r.moved])
    return {"rows": len(rows), "median": float(np.median(cos)) if len(cos) else math.nan,
            "min": float(cos.min()) if len(cos) else math.nan,
            "min_moved": float(moved.min()) if len(moved) else math.nan,
            "below": int((moved < TARGET_MIN).sum()),
            "median_residual": float(np.median([r.residual for r in rows])) if rows
            else math.nan}


def format_fit_table(rows: list[FitRow], doc: dict | None = None) -> str:
    """The fidelity table as Markdown (``au_bank/FIT.md``).

    Parameters
    ----------
    rows : list of FitRow
        From :func:`fit_table`.
    doc : dict, optional
        ``fit/fit.toml``: its hand-authored AUs and registration residuals are listed too.

    Returns
    -------
    str
        The document.
    """
    s = summary(rows)
    out = ["# How well the fitted actions reproduce the measured face", "",
           "Written by `lianpu au-bank fit --report -o au_bank/FIT.md` from `au_bank/fit/` "
           "(the fit itself: `au_bank/authoring/fit_facekit.py`). Measured fields: the ICT "
           "FaceKit (USC Institute for Creative Technologies, MIT licence), frontal projection, "
           "registered onto the canvas by a thin-plate warp of named landmarks. Per (AU, class "
           "instance): the opera gain, the peak of `gain * measured` at the class's pattern "
           "points (canvas units), the cosine similarity of the fitted lattice motion and "
           "`gain * measured` there, and the relative residual `|fitted - gain * measured| / "
           "|gain * measured|`.", "",
           f"**Summary.** {s['rows']} actions; median cosine {s['median']:.3f} (target >= "
           f"{TARGET_MEDIAN}); least cosine {s['min']:.3f}, {s['min_moved']:.3f} over the "
           f"actions moving a class by more than {MOVED:g} units; {s['below']} of those below "
           f"{TARGET_MIN} (target 0); median relative residual {s['median_residual']:.3f}.", "",
           "| AU | class | instance | gain | peak | cosine | residual | points |",
           "| --- | --- | --- | ---: | ---: | ---: | ---: | ---: |"]
    for r in rows:
        flag = "" if r.cosine >= TARGET_MIN or not r.moved else " **below**"
        out.append(f"| {r.au} | {r.class_} | {r.instance} | {r.gain:g} | {r.peak:.1f} | "
                   f"{r.cosine:.3f}{flag} | {r.residual:.3f} | {r.points} |")
    if doc is not None:
        hand = doc.get("hand", {})
        if hand:
            out += ["", "## Hand-authored AUs (`au_bank/authoring/author.py`)", ""]
            out += [f"- **{k}**: {v.get('why', '')}." for k, v in hand.items()
                    if isinstance(v, dict)]
        reg = doc.get("registration", {})
        marks = {k: v for k, v in reg.items() if isinstance(v, list) and len(v) == 3}
        if marks:
            out += ["", "## Registration residuals (canvas units)", "",
                    "| landmark | similarity | thin-plate | thin-plate, leave-one-out |",
                    "| --- | ---: | ---: | ---: |"]
            out += [f"| {k} | {a:.1f} | {b:.1f} | {c:.1f} |" for k, (a, b, c) in marks.items()]
            rms = [math.sqrt(sum(v[i] ** 2 for v in marks.values()) / len(marks))
                   for i in range(3)]
            out.append(f"| **RMS** | {rms[0]:.1f} | {rms[1]:.1f} | {rms[2]:.1f} |")
    return "\n".join(out) + "\n"
