"""Expressions: intensities per action unit and a global intensity (Cai & Yu §4).

An :class:`Expression` holds intensities ``alpha_a`` in [0, 1] per AU name and a global
intensity ``g`` in [0, 1] (the paper's 0-100 % slider); a class lattice then moves by
``dP_c = g * sum_a alpha_a * D_ac * (W_c, H_c)`` (DESIGN.md step 5).

**Out-of-range values are refused, never clamped**: an intensity or global intensity
outside [0, 1] (or not finite) raises :class:`~lianpu.errors.InputError` naming the AU and
the value, so a typo like ``AU12R=60`` is an error instead of a silent 1. Arithmetic follows
the deformation, which is linear in ``g * alpha`` ("effective" intensities):

- ``a + b``: effective intensities added (global intensity 1); refused where a sum
  passes 1 (scale first: ``0.5 * (a + b)``);
- ``k * a``: intensities scaled by ``k``, global intensity kept;
- ``a.interpolate(b, t)``: effective intensities ``(1 - t) a + t b`` (global 1), ``t`` in
  [0, 1]; ``a.at(g)``: the same intensities at another global intensity.

Presets are named expressions in ``au_bank/expressions.toml`` (:func:`presets`); names
without a side (``AU12``) mean both sides.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping

import numpy as np

from lianpu._util.toml import check_fields, read_toml
from lianpu._util.validate import check_unit, is_number
from lianpu.errors import AUBankError, InputError

__all__ = ["Expression", "parse_expression", "preset", "preset_descriptions", "presets"]

_AU = re.compile(r"AU[1-9][0-9]?[RL]?")


class Expression:
    """Intensities per AU (0..1) and a global intensity (0..1).

    Parameters
    ----------
    intensities : mapping of str to float, optional
        AU name (``"AU12R"``) -> intensity in [0, 1]; zeros are dropped.
    intensity : float, default 1.0
        Global intensity in [0, 1].
    name : str, optional
        A label (preset name).
    **aus : float
        More intensities by keyword (``AU12R=0.8``).

    Raises
    ------
    InputError
        A name that is not ``AU<number><R|L|>`` or a value outside [0, 1].

    Examples
    --------
    >>> e = Expression({"AU12R": 0.8}, AU6R=0.5)
    >>> (0.5 * e).intensities
    {'AU12R': 0.4, 'AU6R': 0.25}
    """

    __slots__ = ("_alpha", "_g", "name")

    def __init__(self, intensities: Mapping[str, float] | None = None,
                 intensity: float = 1.0, *, name: str | None = None, **aus: float):
        alpha: dict[str, float] = {}
        for src in (intensities or {}), aus:
            if not isinstance(src, Mapping):
                raise InputError(f"intensities: expected a mapping AU name -> 0..1, got "
                                 f"{type(src).__name__}")
            for au, v in src.items():
                if not isinstance(au, str) or not _AU.fullmatch(au):
                    raise InputError(f"intensities: expected AU names like 'AU12R', 'AU12L' "
                                     f"or 'AU26', got {au!r}")
                v = check_unit(v, au)
                if v > 0:
                    alpha[au] = v
        self._alpha = alpha
        self._g = check_unit(intensity, "intensity")
        self.name = name

    @classmethod
    def _checked(cls, alpha: dict[str, float], intensity: float, name: str | None
                 ) -> Expression:
        """An expression from values already checked (the arithmetic below): no re-check."""
        self = object.__new__(cls)
        self._alpha, self._g, self.name = alpha, intensity, name
        return self

    # -- reading ----------------------------------------------------------------------------
    @property
    def intensities(self) -> dict[str, float]:
        """AU name -> intensity (a copy; zeros left out)."""
        return dict(self._alpha)

    @property
    def intensity(self) -> float:
        """The global intensity, 0..1."""
        return self._g

    @property
    def effective(self) -> dict[str, float]:
        """AU name -> global intensity x intensity: what the lattices receive."""
        return {k: self._g * v for k, v in self._alpha.items()}

    def vector(self, names: list[str]) -> np.ndarray:
        """Effective intensities ``(A,)`` in the order of ``names``.

        Parameters
        ----------
        names : list of str
            AU order (:attr:`lianpu.au.aubank.AUBank.names`).

        Returns
        -------
        ndarray of shape (A,)
            float64.

        Raises
        ------
        AUBankError
            An AU of the expression is not in ``names``.
        """
        index = {n: i for i, n in enumerate(names)}
        out = np.zeros(len(names))
        for au, v in self.effective.items():
            if au not in index:
                raise AUBankError(f"expression: AU {au!r} is not in the AU bank (expected "
                                  f"one of {', '.join(names)})")
            out[index[au]] = v
        return out

    # -- arithmetic -------------------------------------------------------------------------
    def at(self, intensity: float) -> Expression:
        """The same intensities at another global intensity (0..1)."""
        return Expression._checked(self._alpha, check_unit(intensity, "intensity"), self.name)

    def __add__(self, other: Expression) -> Expression:
        if not isinstance(other, Expression):
            return NotImplemented
        a, b = self.effective, other.effective
        out = {}
        for k in {**a, **b}:
            v = a.get(k, 0.0) + b.get(k, 0.0)
            if v > 1.0 + 1e-12:
                raise InputError(f"{k}: the sum is {v:g}, above 1 (intensities are refused, "
                                 "not clamped); scale the terms first, e.g. 0.5 * (a + b)")
            if v > 0:
                out[k] = min(v, 1.0)
        return Expression._checked(out, 1.0, None)

    def __mul__(self, k: float) -> Expression:
        if not is_number(k):
            return NotImplemented
        if not math.isfinite(k) or k < 0:
            raise InputError(f"scale: expected a finite number >= 0, got {k!r}")
        scaled = {a: k * v for a, v in self._alpha.items() if k * v > 0}
        bad = next((a for a, v in scaled.items() if v > 1.0), None)
        if bad is not None:
            raise InputError(f"{bad}: expected a number in [0, 1] (intensities are refused, "
                             f"not clamped, outside it), got {scaled[bad]!r}")
        return Expression._checked(scaled, self._g, self.name)

    __rmul__ = __mul__

    def interpolate(self, other: Expression, t: float) -> Expression:
        """``(1 - t) self + t other`` of the effective intensities, ``t`` in [0, 1].

        Parameters
        ----------
        other : Expression
            The end.
        t : float
            0 gives ``self``'s deformation, 1 ``other``'s.

        Returns
        -------
        Expression
            Global intensity 1.
        """
        t = check_unit(t, "t")
        a, b = self.effective, other.effective
        return Expression({k: (1 - t) * a.get(k, 0.0) + t * b.get(k, 0.0) for k in {**a, **b}})

    def __eq__(self, other) -> bool:
        if not isinstance(other, Expression):
            return NotImplemented
        return self._alpha == other._alpha and self._g == other._g

    def __hash__(self) -> int:
        return hash((tuple(sorted(self._alpha.items())), self._g))

    def __repr__(self) -> str:
        body = ", ".join(f"{k}={v:g}" for k, v in self._alpha.items())
        label = f"{self.name}: " if self.name else ""
        return f"<Expression {label}{body or 'neutral'} at {self._g:.0%}>"

    def _repr_html_(self) -> str:
        """A compact table for Jupyter: each AU, its intensity and what the lattices get."""
        from html import escape

        title = escape(self.name or "expression")
        head = (f"<b>{title}</b> at {self._g:.0%} global intensity"
                + ("" if self._alpha else ": neutral"))
        rows = "".join(f"<tr><td>{escape(k)}</td><td>{v:.3g}</td><td>{self._g * v:.3g}</td>"
                       "</tr>" for k, v in self._alpha.items())
        table = ("<table><tr><th>AU</th><th>intensity</th><th>effective</th></tr>"
                 f"{rows}</table>") if rows else ""
        return f"<div>{head}{table}</div>"


# -- presets and parsing ---------------------------------------------------------------------

def _sides(au: str, bank) -> list[str]:
    """An AU name without a side expands to both sides when the bank has them."""
    if au in bank.aus:
        return [au]
    both = [au + "R", au + "L"]
    if all(b in bank.aus for b in both):
        return both
    raise AUBankError(f"AU {au!r}: not in the AU bank (expected one of "
                      f"{', '.join(bank.aus)}, or AU<number> for both sides)")


def presets(au_bank=None) -> dict[str, Expression]:
    """The preset expressions of ``au_bank/expressions.toml``, by name.

    Parameters
    ----------
    au_bank : AUBank, optional
        The bundled bank by default.

    Returns
    -------
    dict of str to Expression
        In file order; each has ``name`` set and a ``description`` in
        :func:`preset_descriptions`.
    """
    return _bank(au_bank).presets()


def preset_descriptions(au_bank=None) -> dict[str, str]:
    """Preset name -> its description and source."""
    return {name: d for name, (_, d) in _bank(au_bank)._preset_table().items()}


def _bank(au_bank):
    from lianpu.au.aubank import AUBank

    return au_bank if au_bank is not None else AUBank.bundled()


def load_presets(bank) -> dict[str, tuple[Expression, str]]:
    """Read ``expressions.toml`` of an AU bank: name -> (expression, description).

    :meth:`lianpu.AUBank.presets` calls it once per bank; use that.
    """
    path = bank.folder / "expressions.toml"
    doc = read_toml(path, error=AUBankError)
    out = {}
    for name, table in doc.items():
        where = f"{path}: [{name}]"
        if not isinstance(table, dict) or not isinstance(table.get("aus"), dict):
            raise AUBankError(f"{where}.aus: missing field: expected a table AU = 0..1")
        check_fields(table, where, ("aus", "description"), error=AUBankError)
        desc = table.get("description", "")
        if not isinstance(desc, str):
            raise AUBankError(f"{where}.description: expected a string, got {desc!r}")
        alpha = {}
        for au, v in table["aus"].items():
            try:
                v = check_unit(v, au)
                for full in _sides(au, bank):
                    alpha[full] = v
            except (InputError, AUBankError) as e:
                raise AUBankError(f"{where}.aus.{au}: {e}") from None
        out[name] = (Expression(alpha, name=name), desc)
    return out


def preset(name: str, au_bank=None) -> Expression:
    """One preset by name (``"happy"``), with a clear error for unknown names.

    Examples
    --------
    >>> preset("happy").name
    'happy'
    """
    return _bank(au_bank).preset(name)


def parse_expression(spec: str, au_bank=None, intensity: float = 1.0) -> Expression:
    """An expression from text: preset names and ``AU=value`` items, summed.

    Parameters
    ----------
    spec : str
        Items separated by commas or spaces: a preset name (``happy``), optionally weighted
        (``happy=0.5``), or an AU with its intensity (``AU12R=0.8``; ``AU12=0.8`` for both
        sides; a bare ``AU4`` means 1).
    au_bank : AUBank, optional
        The bundled bank by default.
    intensity : float, default 1.0
        Global intensity, 0..1.

    Returns
    -------
    Expression
        The sum (refused where an AU passes 1).

    Examples
    --------
    >>> parse_expression("sad, AU26=0.3").intensities["AU26"]
    0.3
    """
    if not isinstance(spec, str):
        raise InputError(f"expression: expected a preset name or AU=value items (a string), "
                         f"got {type(spec).__name__}")
    bank = _bank(au_bank)
    table = bank.presets()
    total = Expression()
    items = [s for s in re.split(r"[,\s]+", spec.strip()) if s]
    if not items:
        raise InputError("expression: expected a preset name or AU=value items, got nothing")
    for item in items:
        key, _, value = item.partition("=")
        try:
            v = float(value) if value else 1.0
        except ValueError:
            raise InputError(f"expression: {item!r}: expected NAME=number") from None
        if key in table:
            term = v * table[key]
        elif _AU.fullmatch(key) or re.fullmatch(r"AU[1-9][0-9]?", key):
            check_unit(v, key)
            term = Expression({full: v for full in _sides(key, bank)})
        else:
            raise InputError(f"expression: {key!r}: expected a preset ({', '.join(table)}) or "
                             "an AU name like AU12R, AU12 (both sides) or AU26")
        try:
            total = total + term
        except InputError as e:
            # A comma adds its terms; someone who wrote "angry,happy" often meant two cases.
            raise InputError(f"expression {spec[:200]!r}: {e}; the items of one spec add "
                             "up: to compare cases instead, give each its own --expression "
                             "(or a list to lianpu.compare)") from None
    return total.at(intensity)
