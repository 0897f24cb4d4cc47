"""Classes that follow other classes' motion (``au_bank/coupling.toml``).

Every class has its own lattice, so two layers whose edges meet in the art (the colour
field under a white ground, the mouth-corner strokes at the lips) move apart under an
expression when their lattices move differently, and a sliver of the lower colour opens
between them. A *coupling* says that a follower class moves as its leader classes near
their outlines: a follower point at distance ``d`` from a leader's outline takes the
leader's motion with weight ``w = smoothstep(1 - d / reach)`` and its own action with
weight ``1 - w``. The rig fits that motion into the follower's lattice for each makeup
(:mod:`lianpu.rig.couple`); this module reads and checks the declaration.

The file holds one table per follower class, ``[field]``, with ``leaders``: an inline
table of leader class to reach (canvas units, > 0). A leader may follow others in turn;
:func:`coupling_order` gives the followers leaders first, and a cycle is an error.
Optional ``keep_own``: AUs under which the follower keeps its own action wherever the
leaders reach (:func:`load_coupling`): the gaze moves the pupil inside an eye white
that stays still.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from pathlib import Path

from lianpu._util.toml import check_fields, read_toml
from lianpu._util.validate import is_number
from lianpu.errors import AUBankError

__all__ = ["coupling_order", "load_coupling"]


def load_coupling(path: str | os.PathLike, classes: Mapping, aus: Mapping
                  ) -> tuple[dict[str, dict[str, float]], dict[str, tuple[str, ...]]]:
    """Read and validate ``coupling.toml``; an absent file couples nothing.

    Parameters
    ----------
    path : path-like
        The file.
    classes : mapping of str to LatticeSpec
        The bank's lattices: followers and leaders must be among them.
    aus : mapping of str to ActionUnit
        The catalogue: the ``keep_own`` names must be among it.

    Returns
    -------
    coupling : dict of str to dict of str to float
        Follower class -> {leader class: reach in canvas units}, followers in
        :func:`coupling_order`.
    kept : dict of str to tuple of str
        Follower class -> the AUs under which it keeps its own action (``keep_own``);
        followers without one are absent.

    Raises
    ------
    AUBankError
        An unknown class, a class following itself, a reach that is not a positive finite
        number, a ``keep_own`` that is not a list of distinct AU names of the catalogue, or
        a cycle; the message names the file and the table.
    """
    path = Path(path)
    if not path.is_file():
        return {}, {}
    doc = read_toml(path, error=AUBankError)
    out: dict[str, dict[str, float]] = {}
    kept: dict[str, tuple[str, ...]] = {}
    for follower, table in doc.items():
        where = f"{path}: [{follower}]"
        if follower not in classes:
            raise AUBankError(f"{where}: unknown class: expected one of {sorted(classes)}")
        if not isinstance(table, dict):
            raise AUBankError(f"{where}: expected a table, got {table!r}")
        check_fields(table, where, ("leaders", "keep_own"), ("leaders",), AUBankError)
        leaders = table["leaders"]
        if not isinstance(leaders, dict) or not leaders:
            raise AUBankError(f"{where}.leaders: expected a table of leader class = reach, "
                              f"got {leaders!r}")
        reach: dict[str, float] = {}
        for leader, r in leaders.items():
            if leader not in classes:
                raise AUBankError(f"{where}.leaders.{leader}: unknown class: expected one of "
                                  f"{sorted(classes)}")
            if leader == follower:
                raise AUBankError(f"{where}.leaders.{leader}: a class cannot follow itself")
            if not is_number(r) or not math.isfinite(r) or r <= 0:
                raise AUBankError(f"{where}.leaders.{leader}: expected a positive reach in "
                                  f"canvas units, got {r!r}")
            reach[leader] = float(r)
        out[follower] = reach
        if "keep_own" in table:
            kept[follower] = _kept(table["keep_own"], f"{where}.keep_own", aus)
    order = coupling_order(out, where=str(path))
    return {f: out[f] for f in order}, kept


def _kept(names, where: str, aus: Mapping) -> tuple[str, ...]:
    if (not isinstance(names, list) or not all(isinstance(a, str) for a in names)
            or len(set(names)) != len(names)):
        raise AUBankError(f"{where}: expected a list of distinct AU names, got {names!r}")
    unknown = [a for a in names if a not in aus]
    if unknown:
        raise AUBankError(f"{where}: {unknown[0]!r} is not an AU of the catalogue "
                          "(action_units.toml)")
    return tuple(names)


def coupling_order(coupling: Mapping[str, Mapping[str, float]], *, where: str = "coupling"
                   ) -> list[str]:
    """The follower classes, each after every follower it leads from (leaders first).

    Parameters
    ----------
    coupling : mapping of str to mapping of str to float
        Follower -> leaders.
    where : str
        Names the source in the error.

    Returns
    -------
    list of str
        The followers.

    Raises
    ------
    AUBankError
        The followers form a cycle.

    Examples
    --------
    >>> coupling_order({"field": {"mouth_corner": 30}, "mouth_corner": {"interior": 60}})
    ['mouth_corner', 'field']
    """
    done: list[str] = []
    state: dict[str, int] = {}  # 1: being visited, 2: done

    def visit(c: str, path: tuple[str, ...]) -> None:
        if state.get(c) == 2:
            return
        if state.get(c) == 1:
            cycle = " -> ".join((*path[path.index(c):], c))
            raise AUBankError(f"{where}: classes follow each other in a cycle: {cycle}")
        state[c] = 1
        for leader in coupling.get(c, {}):
            if leader in coupling:
                visit(leader, (*path, c))
        state[c] = 2
        done.append(c)

    for c in coupling:
        visit(c, ())
    return done
