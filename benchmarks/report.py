"""Result rows and their output: an aligned text table, CSV and JSON.

A row's ``ratio`` is always *baseline time / measured time* for the same work, so a ratio
above 1 means faster than the baseline. A ``target`` is ``(">=", x)`` or ``("<=", x)`` on
the row's ``value``; ``measured/target`` is ``value / x``.
"""

import csv
import json
from dataclasses import asdict, dataclass

COLUMNS = ("bench", "case", "value", "unit", "baseline", "ratio", "target", "meas/target", "ok")


@dataclass
class Row:
    """One measurement."""

    bench: str
    case: str
    value: float
    unit: str
    baseline: str = ""
    ratio: float | None = None
    target: tuple[str, float] | None = None

    @property
    def vs_target(self):
        """float or None: value / target."""
        return None if self.target is None else self.value / self.target[1]

    @property
    def target_text(self):
        """str: the target as text, e.g. '>= 150', or ''."""
        return "" if self.target is None else f"{self.target[0]} {self.target[1]:.4g}"

    @property
    def ok(self):
        """bool or None: whether the target is met."""
        if self.target is None:
            return None
        op, bound = self.target
        return self.value >= bound if op == ">=" else self.value <= bound

    def record(self):
        """dict: the row with derived fields, for CSV and JSON."""
        out = asdict(self)
        out["target"] = self.target_text
        out["measured_over_target"] = self.vs_target
        out["ok"] = self.ok
        return out


def fmt(v):
    """Compact text for a number (4 significant digits, no exponent below 1e4)."""
    if v is None:
        return ""
    if isinstance(v, bool):
        return "ok" if v else "MISS"
    if abs(v) >= 1000:
        return f"{v:.0f}"
    return f"{v:.4g}"


def table(rows):
    """str: the rows as a table with aligned columns."""
    cells = [COLUMNS] + [
        (r.bench, r.case, fmt(r.value), r.unit, r.baseline, fmt(r.ratio),
         r.target_text, fmt(r.vs_target),
         fmt(r.ok))
        for r in rows
    ]
    widths = [max(len(c[i]) for c in cells) for i in range(len(COLUMNS))]
    numeric = {2, 5, 7}
    lines = []
    for k, c in enumerate(cells):
        lines.append("  ".join(s.rjust(w) if i in numeric else s.ljust(w)
                               for i, (s, w) in enumerate(zip(c, widths, strict=True))).rstrip())
        if k == 0:
            lines.append("  ".join("-" * w for w in widths))
    return "\n".join(lines)


def write(rows, machine, path_stem):
    """Write ``<path_stem>.csv`` and ``<path_stem>.json``; return both paths."""
    records = [r.record() for r in rows]
    csv_path, json_path = path_stem.with_suffix(".csv"), path_stem.with_suffix(".json")
    with open(csv_path, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(records[0]) if records else ["bench"])
        writer.writeheader()
        writer.writerows(records)
    with open(json_path, "w") as f:
        json.dump({"machine": machine, "rows": records}, f, indent=1)
    return csv_path, json_path
