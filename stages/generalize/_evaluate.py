"""Leave-one-out evaluation of generalization: predict each held-out demonstration.

For every demonstration k of a library: fit the generalizer on the other n - 1 (for LWR this
includes choosing bandwidth and ridge by an inner leave-one-out on those n - 1 only), predict the
DMP from x_k, roll it out from demonstration k's own start, and compare with what the person did:

* path error: mean over the demonstration's samples of || p_pred(u) - p_demo(u) ||, both curves
  taken at the same normalized time u = (t - t_0) / T in [0, 1] (each with its own duration, so a
  wrong predicted duration does not count as a path error; the duration error is reported
  separately);
* goal error: || p_pred(1) - p_demo(1) ||, the end of the rollout against the demonstration's
  last position;
* duration error: | T_pred - T_demo |.

:func:`noise_floor` estimates, on the same errors, what no method can go below: the
demonstrator's repetition noise (Gamma test, :mod:`stages.generalize._floor`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from imitate.stages.generalize._floor import gamma_floor, transported
from imitate.stages.generalize._methods import METHODS
from imitate.stages.generalize._model import Generalizer, default_relative_goal
from imitate.stages.generalize._rollout import rollout

Rollout = Callable[[dict[str, Any], dict[str, Any]], tuple[np.ndarray, np.ndarray]]


@dataclass(frozen=True)
class Demo:
    """What the evaluation needs of one demonstration segment."""

    task: np.ndarray              # task parameter x_k
    params: dict[str, Any]        # fitted DMP parameters (get_params())
    start: dict[str, Any]         # flat start entries, e.g. {"y0": p0}
    t: np.ndarray                 # recorded times of the segment
    position: np.ndarray          # recorded hand positions (T, 3)


def rollout_positions(params: dict[str, Any], dt: float = 0.01) -> tuple[np.ndarray, np.ndarray]:
    """Rollout of a parameter dict (``DMP`` with 3 dims or ``CartesianDMP``): (t, P (T, 3))."""
    t, P, _ = rollout(params, dt)
    return t, P


def compare(t_pred: np.ndarray, P_pred: np.ndarray, t: np.ndarray, P: np.ndarray
            ) -> tuple[float, float, float]:
    """(path error, goal error, duration error) of a rollout against a recording."""
    t = np.asarray(t, float)
    u = (t - t[0]) / (t[-1] - t[0])
    up = (t_pred - t_pred[0]) / (t_pred[-1] - t_pred[0])
    Pi = np.column_stack([np.interp(u, up, P_pred[:, j]) for j in range(3)])
    e = np.linalg.norm(Pi - P, axis=1)
    return float(e.mean()), float(np.linalg.norm(P_pred[-1] - P[-1])), float(
        abs((t_pred[-1] - t_pred[0]) - (t[-1] - t[0])))


def leave_one_out(demos: list[Demo], methods: tuple[str, ...] = METHODS,
                  task_slice: slice | None = None, dt: float = 0.01,
                  criterion: str = "parameters", groups: list[list[int]] | None = None,
                  relative_goal: bool | None = None,
                  rollout: Callable[[dict[str, Any], float], tuple[np.ndarray, np.ndarray]]
                  = rollout_positions) -> dict[str, np.ndarray]:
    """Per method, an array (n, 3) of (path, goal, duration) errors of each held-out demo.

    A method that cannot learn from the n - 1 others (``promp`` needs 3, a prediction too far
    outside the library, ...) gets NaN for that held-out demonstration: the report shows n/a,
    and the other methods are still compared.
    """
    n = len(demos)
    if n < 2:
        raise ValueError("leave-one-out needs at least 2 demonstrations")
    X = np.array([d.task for d in demos], float)
    out: dict[str, np.ndarray] = {}
    for m in methods:
        errs = np.full((n, 3), np.nan)
        for k in range(n):
            keep = [i for i in range(n) if i != k]
            try:
                g = Generalizer(method=m, task_slice=task_slice, criterion=criterion,
                                groups=groups, relative_goal=relative_goal).fit(
                    X[keep], [demos[i].params for i in keep])
                p = g.predict(X[k], start=demos[k].start)
            except ValueError:
                continue
            tp, Pp = rollout(p, dt)
            errs[k] = compare(tp, Pp, demos[k].t, demos[k].position)
        out[m] = errs
    return out


def noise_floor(demos: list[Demo], task_slice: slice | None = None,
                groups: list[list[int]] | None = None, relative_goal: bool | None = None,
                dt: float = 0.01,
                rollout: Callable[[dict[str, Any], float], tuple[np.ndarray, np.ndarray]]
                = rollout_positions) -> dict[str, float]:
    """The repetition-noise floor of the path and goal error (``_floor``), in m.

    Predicting demonstration i by a neighbour j means j's DMP started at i's start, its goal
    moved by the task position change when the goal moves with the task (as ``nearest`` does),
    scored by :func:`compare` against demonstration i.
    """
    from imitate.dmp import isotropic_metric

    X = np.array([d.task for d in demos], float)
    rel = (default_relative_goal(demos[0].params) if relative_goal is None else relative_goal)
    rel = rel and task_slice is not None
    inv = np.sqrt(np.diag(isotropic_metric(X, groups if groups is not None
                                             else [[j] for j in range(X.shape[1])])))

    def error(i: int, j: int) -> np.ndarray:
        dx = (X[i] - X[j])[task_slice] if rel else None
        p = transported(demos[j].params, dx, demos[i].start, rel)
        tp, Pp = rollout(p, dt)
        return np.array(compare(tp, Pp, demos[i].t, demos[i].position)[:2])

    f = gamma_floor(X, inv, error)
    return {"path_error_m": float(f[0]), "goal_error_m": float(f[1])}


def table(results: dict[str, np.ndarray], unit: float = 1000.0, label: str = "mm") -> str:
    """A plain-text table: mean (and max) path / goal error per method."""
    lines = [f"{'method':<8} {'path mean':>10} {'goal mean':>10} {'path max':>10} "
             f"{'goal max':>10} {'T err (s)':>10}   ({label})"]
    for m, e in results.items():
        lines.append(f"{m:<8} {e[:, 0].mean() * unit:>10.1f} {e[:, 1].mean() * unit:>10.1f} "
                     f"{e[:, 0].max() * unit:>10.1f} {e[:, 1].max() * unit:>10.1f} "
                     f"{e[:, 2].mean():>10.3f}")
    return "\n".join(lines)
