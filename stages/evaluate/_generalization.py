"""The report's generalization section: leave-one-out errors of every method, and the floor.

Rows are the methods (the learned ones -- LWR, GPR, ProMP conditioning -- then the baselines
nearest, mean, linear) and the repetition-noise floor (``stages.generalize._floor``: what no
method can go below); columns the path and goal error per segment and their mean over the
segments, and the mean errors relative to ``nearest`` (the best learned method should be well
below 1 on both, and near the floor).  Metrics: every method's errors, the floor's, and

* ``generalization.lwr_vs_best_baseline``: LWR's path error over the best baseline's
  (nearest, mean, linear), threshold < 1;
* ``generalization.best_vs_nearest_path`` / ``_goal``: the best learned method's (by mean path
  error) over nearest's, and ``generalization.best_vs_floor_path`` over the floor (no
  thresholds: they are read against the floor).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from imitate.stages.evaluate._report import Section
from imitate.stages.evaluate._table import Metric, metrics_from, num

LEARNED = ("lwr", "gpr", "promp")
BASELINES = ("nearest", "mean", "linear")
KEYS = ("path_error_m", "goal_error_m")

Table = Mapping[str, Mapping[str, float]]


def ordered(table: Table) -> list[str]:
    """The methods of ``table``: the learned ones, the baselines, then any other."""
    known = LEARNED + BASELINES
    return [m for m in known if m in table] + [m for m in table if m not in known]


def finite(table: Table) -> dict[str, dict[str, float]]:
    """The table with None (a method that could not predict every held-out demonstration)
    as NaN."""
    return {m: {k: float("nan") if v is None else float(v) for k, v in vals.items()}
            for m, vals in table.items()}


def best_learned(table: Table) -> str | None:
    """The learned method with the smallest mean path error (None when none has one)."""
    have = [m for m in LEARNED if m in table and np.isfinite(table[m]["path_error_m"])]
    return min(have, key=lambda m: table[m]["path_error_m"]) if have else None


def _ratio(a: float | None, b: float | None) -> float:
    return float("nan") if a is None or b is None or not b > 0 else a / b


def metrics(table: Table, floor: Mapping[str, Mapping[str, float]]) -> list[Metric]:
    """Every method's errors, the floor's, and the comparisons (module docstring)."""
    table = finite(table)
    out: list[Metric] = []
    for method, values in table.items():
        out += metrics_from(method, "generalization", dict(values))
    if "mean" in floor:
        out += metrics_from("floor", "generalization", dict(floor["mean"]))
    base = [table[m]["path_error_m"] for m in BASELINES
            if m in table and np.isfinite(table[m]["path_error_m"])]
    if "lwr" in table and base:
        out.append(Metric("lwr", "generalization.lwr_vs_best_baseline",
                          table["lwr"]["path_error_m"] / min(base)))
    best = best_learned(table)
    if best is not None and "nearest" in table:
        for key, what in zip(KEYS, ("path", "goal"), strict=True):
            out.append(Metric(best, f"generalization.best_vs_nearest_{what}",
                              _ratio(table[best][key], table["nearest"][key])))
        if "mean" in floor:
            out.append(Metric(best, "generalization.best_vs_floor_path",
                              _ratio(table[best]["path_error_m"],
                                     floor["mean"]["path_error_m"])))
    return out


def section(table: Table, by_segment: Mapping[str, Table],
            floor: Mapping[str, Mapping[str, float]]) -> Section:
    """The table (module docstring) as a report section."""
    table = finite(table)
    by_segment = {label: finite(t) for label, t in by_segment.items()}
    segments = list(by_segment)
    header = ["method"]
    for label in segments:
        header += [f"{label} path", f"{label} goal"]
    header += ["mean path", "mean goal", "path / nearest", "goal / nearest"]
    near = table.get("nearest", {})

    def row(name: str, per: Mapping[str, Mapping[str, float]], mean: Mapping[str, float]
            ) -> list[str]:
        cells = [name]
        for label in segments:
            cells += [num(per.get(label, {}).get(k), 1e3, 1) for k in KEYS]
        cells += [num(mean.get(k), 1e3, 1) for k in KEYS]
        cells += [num(_ratio(mean.get(k), near.get(k)), 1, 2) for k in KEYS]
        return cells

    methods = ordered(table)
    rows = [row(m, {lab: t.get(m, {}) for lab, t in by_segment.items()}, table[m])
            for m in methods]
    if "mean" in floor:
        rows.append(row("noise floor", floor, floor["mean"]))
    best = best_learned(table)
    text = ("Each demonstration held out in turn and predicted from the others by its task "
            "parameter: mean position error along the path and at the goal (mm), per segment "
            "and averaged over the segments. The noise floor is the demonstrator's repetition "
            "spread (Gamma test): no method can be expected below it.")
    if best is not None and "nearest" in table:
        b, n = table[best], table["nearest"]
        text += (f" Best learned method: {best}, path {b['path_error_m'] * 1e3:.1f} mm vs "
                 f"nearest {n['path_error_m'] * 1e3:.1f} mm, goal "
                 f"{b['goal_error_m'] * 1e3:.1f} vs {n['goal_error_m'] * 1e3:.1f} mm")
        if "mean" in floor:
            f = floor["mean"]
            text += (f"; floor {f['path_error_m'] * 1e3:.1f} / {f['goal_error_m'] * 1e3:.1f} mm")
        text += "."
    return Section("Generalization (leave-one-out)", text, table=(header, rows))
