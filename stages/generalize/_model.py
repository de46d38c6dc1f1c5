"""Generalization model: task parameter -> DMP parameters of one segment, and back to a DMP.

Task-specific generalization (Ude, Gams, Asfour & Morimoto 2010): a library of n demonstrations
of one segment, each with its task parameter x_k and its fitted DMP parameters theta_k
(``get_params()``), gives the mapping x -> theta by locally weighted regression; a query x_q
gives a new DMP, which is rolled out from the query's own start pose.

What is predicted: every numeric parameter that varies across the library (weights of every
DOF, goal -- relative to the task position when the task has one --, duration, start velocity,
orientation goal as a rotation vector); constants (gains, basis) are copied.  The start
(``y0``; for a Cartesian DMP the start position and orientation) is not predicted: it is set
from the query.

Parameter dicts may be nested (a Cartesian DMP holding a position and an orientation part):
keys are joined with ``/`` for the regression and split again afterwards.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from imitate.stages.generalize._library import Layout, flatten, unflatten
from imitate.stages.generalize._methods import Predictor
from imitate.stages.generalize._promp_method import ProMPConditioner
from imitate.stages.generalize._rollout import trajectory_metric

SEP = "/"
CRITERIA = ("parameters", "entries", "entries_equal", "trajectory")


def flat_dict(p: dict[str, Any], prefix: str = "") -> dict[str, Any]:
    """{"a": {"b": 1}} -> {"a/b": 1}."""
    out: dict[str, Any] = {}
    for k, v in p.items():
        if isinstance(v, dict):
            out.update(flat_dict(v, f"{prefix}{k}{SEP}"))
        else:
            out[f"{prefix}{k}"] = v
    return out


def nest_dict(p: dict[str, Any]) -> dict[str, Any]:
    """Inverse of :func:`flat_dict`."""
    out: dict[str, Any] = {}
    for k, v in p.items():
        node = out
        *head, last = k.split(SEP)
        for h in head:
            node = node.setdefault(h, {})
        node[last] = v
    return out


@dataclass(frozen=True)
class Roles:
    """Which (flat) parameter keys play which role."""

    start: tuple[str, ...] = ()            # replaced by the query's start, not predicted
    start_orientation: str | None = None   # a start quaternion (set from the query)
    goal_position: str | None = None       # 3-D goal in the task's frame (goal change)
    quaternions: tuple[str, ...] = ()      # unit quaternions (x, y, z, w)


def roles_for(params: dict[str, Any]) -> Roles:
    """Roles of the keys of a ``DMP`` or ``CartesianDMP`` parameter dict (flat keys)."""
    flat = flat_dict(params)
    quats = tuple(k for k, v in flat.items() if _looks_quaternion(k, v)
                  or (params.get("kind") == "orientation" and k == "goal"))
    starts = [k for k in flat if k.split(SEP)[-1] in ("y0", "start", "start_position", "p0")]
    start_q = next((k for k in quats if k.split(SEP)[-1] in ("q0", "start_orientation",
                                                             "start_quaternion")), None)
    goal = None
    for k in ("goal", "goal_position", f"position{SEP}goal", "g"):
        if k in flat and np.shape(flat[k]) == (3,):
            goal = k
            break
    return Roles(start=tuple(starts), start_orientation=start_q, goal_position=goal,
                 quaternions=quats)


def default_relative_goal(params: dict[str, Any]) -> bool:
    """Whether the 3-D goal moves with the task by default: a Cartesian DMP or a 3-D position
    DMP (not joints, not the aperture)."""
    kind = params.get("kind")
    return kind == "cartesian" or (kind == "position" and params.get("n_dims") == 3)


def _looks_quaternion(key: str, value: Any) -> bool:
    last = key.split(SEP)[-1]
    return np.shape(value) == (4,) and any(s in last for s in ("q", "orientation", "quat"))


@dataclass
class Generalizer:
    """Task parameter -> DMP parameter dict for one segment (see module docstring).

    Parameters
    ----------
    method : {"lwr", "gpr", "promp", "nearest", "mean", "linear"}
        ``promp`` conditions a ProMP of the library's trajectories on the task parameter
        (``_promp_method``); the others predict the DMP parameters (``_methods``).
    task_slice : slice or None
        Columns of the task parameter that are a position the goal moves with.
    regularization : float or sequence, optional
        Ridge grid of the LWR (default ``_methods.REGULARIZATION_GRID``).
    groups : list of list of int, optional
        Task columns that share one length scale (a 3-D position each); default: each column
        standardized on its own.
    relative_goal : bool, optional
        Store the 3-D goal relative to the task position (``task_slice``).  Default: when the
        model is a Cartesian DMP or a 3-D position DMP (not for joints or the aperture).
    criterion : {"parameters", "entries", "entries_equal", "trajectory"}
        Leave-one-out criterion of the LWR's bandwidth / ridge choice: ``"parameters"``
        (default) the parameter error with every column standardized (``dmp._lwr``);
        ``"entries"`` one scale per entry (all weights of a DMP share one); ``"entries_equal"``
        the same with every entry counting equally; ``"trajectory"`` the path and goal error
        the parameter errors cause (``_rollout.trajectory_metric``).
        ``benchmarks/bench_generalize.py`` compares them on the real libraries.
    """

    method: str = "lwr"
    task_slice: slice | None = None
    regularization: Any = None
    criterion: str = "parameters"
    groups: list[list[int]] | None = None
    relative_goal: bool | None = None
    layout_: Layout | None = field(default=None, repr=False)
    predictor_: Predictor | None = field(default=None, repr=False)
    roles_: Roles | None = None
    X_: np.ndarray | None = field(default=None, repr=False)

    def fit(self, X: np.ndarray, params: list[dict[str, Any]]) -> Generalizer:
        """Learn from task parameters X (n, d) and the n demonstrations' ``get_params()``."""
        X = np.asarray(X, float)
        if X.ndim == 1:
            X = X[:, None]
        if X.shape[0] != len(params):
            raise ValueError(f"{X.shape[0]} task parameters for {len(params)} demonstrations")
        flats = [flat_dict(p) for p in params]
        roles = roles_for(params[0])
        # the start is the query's: drop it from what is regressed
        drop = set(roles.start) | ({roles.start_orientation} - {None})
        trimmed = [{k: v for k, v in f.items() if k not in drop} for f in flats]
        tp = X[:, self.task_slice] if self.task_slice is not None else None
        rel = self.relative_goal
        if rel is None:
            rel = default_relative_goal(params[0])
        goal = roles.goal_position if tp is not None and rel else None
        P, layout = flatten(trimmed, quaternion_keys=roles.quaternions, goal_key=goal,
                            task_positions=tp)
        kw = {} if self.regularization is None else {"regularization": self.regularization}
        self.layout_, self.roles_, self.X_ = layout, roles, X
        self.reference_ = flats[0]
        metric = None
        if self.criterion not in CRITERIA:
            raise ValueError(f"criterion must be one of {CRITERIA}, not {self.criterion!r}")
        if self.method in ("lwr", "linear") and P.shape[1]:
            if self.criterion == "trajectory":
                metric = self._metric(P, tp)
            elif self.criterion in ("entries", "entries_equal"):
                metric = self._entry_metric(P, self.criterion == "entries_equal")
        if self.method == "promp":
            self.predictor_ = ProMPConditioner(groups=self.groups).fit(X, params)
            return self
        blocks = [slice(a, b) for _, _, a, b, _ in layout.entries]
        self.predictor_ = Predictor(self.method, groups=self.groups, blocks=blocks, **kw).fit(
            X, P, output_metric=metric)
        return self

    def _metric(self, P: np.ndarray, tp: np.ndarray | None) -> np.ndarray:
        """Trajectory-error metric of the LOO criterion, linearized at the library mean."""
        tmean = None if tp is None else tp.mean(axis=0)

        def decode(row: np.ndarray) -> dict[str, Any]:
            out = unflatten(row, self.layout_, task_position=tmean)
            for k in self._start_keys():
                out[k] = self.reference_[k]
            return nest_dict(out)

        dur = self.layout_.columns("duration")
        quats = [j for k, _, a, b, kind in self.layout_.entries if kind == "quaternion"
                 for j in range(a, b)]
        spread = P.std(axis=0)
        return trajectory_metric(decode, P.mean(axis=0), spread,
                                 None if dur is None else dur.start, quats)

    def _entry_metric(self, P: np.ndarray, equal: bool) -> np.ndarray:
        """One scale per parameter entry: diag(1 / mean variance of the entry's columns)."""
        diag = np.zeros(P.shape[1])
        var = P.var(axis=0)
        for _, _, a, b, _ in self.layout_.entries:
            v = var[a:b].mean()
            if v > 0:
                diag[a:b] = 1.0 / v / ((b - a) if equal else 1)
        return np.diag(diag)

    def _start_keys(self) -> tuple[str, ...]:
        r = self.roles_
        return r.start + ((r.start_orientation,) if r.start_orientation else ())

    def describe(self) -> dict[str, Any]:
        """What a fitted generalizer is, as plain numbers (the ``/lwr/model`` message's fields).

        ``task_parameters`` X (n, d), ``predicted`` (entry names), ``predicted_columns`` (their
        widths), ``goal_relative_to_task``, ``values`` P (n, p), ``metric`` and ``base_metric``
        (the input metric of the regression), ``bandwidth``, ``regularization``, ``penalty``
        and ``loo_error`` of the LWR (NaN for a baseline), ``input_scale``/``output_scale``
        (standard deviations), ``method``, ``criterion``.
        """
        pr = self.predictor_
        lw = getattr(pr, "lwr_", None)
        lp = lw.get_params() if lw is not None else None
        nan = float("nan")
        X, P = self.X_, pr.P_
        if self.method == "promp":  # the ProMP's trajectory weights and ln T are regressed
            return {
                "task_parameters": X, "values": P, "method": self.method,
                "criterion": "weights", "predicted": ["promp_weights", "log_duration"],
                "predicted_columns": [P.shape[1] - 1, 1], "goal_relative_to_task": "",
                "metric": pr.metric_, "base_metric": pr.metric_, "bandwidth": nan,
                "regularization": pr.noise_, "penalty": np.array([nan]),
                "loo_error": pr.loo_error_, "input_scale": X.std(axis=0),
                "output_scale": P.std(axis=0),
            }
        return {
            "task_parameters": X, "values": P, "method": self.method,
            "criterion": self.criterion,
            "predicted": [e[0] for e in self.layout_.entries],
            "predicted_columns": [e[3] - e[2] for e in self.layout_.entries],
            "goal_relative_to_task": self.layout_.goal_key or "",
            "metric": lp["metric"] if lp else pr.metric_,
            "base_metric": lp["base_metric"] if lp else pr.metric_,
            "bandwidth": float(lp["bandwidth"]) if lp else nan,
            "regularization": float(lp["regularization"]) if lp else nan,
            "penalty": lp["penalty"] if lp else np.array([nan]),
            "loo_error": float(lp["loo_error"]) if lp else nan,
            "input_scale": X.std(axis=0), "output_scale": P.std(axis=0),
        }

    def predictive_std(self, xq: np.ndarray) -> dict[str, float] | None:
        """How uncertain the prediction at ``xq`` is (``gpr``, ``promp``; None for the others):
        ``goal_m``, the norm of the goal position's standard deviations (m), and
        ``duration_s``, the duration's (s)."""
        xq = np.asarray(xq, float).reshape(-1)
        if self.method == "promp":
            return self.predictor_.predictive_std(xq)
        sd = self.predictor_.predict_std(xq)
        if sd is None:
            return None
        out = {"goal_m": 0.0, "duration_s": 0.0}
        goal = self.layout_.columns(self.roles_.goal_position) if self.roles_.goal_position \
            else None
        if goal is not None:
            out["goal_m"] = float(np.linalg.norm(sd[0, goal]))
        dur = self.layout_.columns("duration")
        if dur is not None:
            out["duration_s"] = float(sd[0, dur][0])
        return out

    def predict_row(self, Xq: np.ndarray) -> np.ndarray:
        """Predicted rows of P, (m, p)."""
        return self.predictor_.predict(np.atleast_2d(np.asarray(Xq, float)))

    def predict(self, xq: np.ndarray, start: dict[str, Any] | None = None) -> dict[str, Any]:
        """The DMP parameter dict for one query (nested like the library's).

        Parameters
        ----------
        xq : ndarray (d,)
            Task parameter of the query.
        start : dict, optional
            Flat key -> value for the start entries (``Roles.start`` / ``start_orientation``),
            e.g. ``{"y0": p0}``; default the first demonstration's.
        """
        xq = np.asarray(xq, float).reshape(-1)
        if self.method == "promp":
            out = flat_dict(self.predictor_.predict(xq))
            for k in self._start_keys():
                v = self.reference_[k] if start is None or k not in start else start[k]
                out[k] = np.array(v, dtype=float, copy=True)
            return nest_dict(out)
        row = self.predict_row(xq)[0]
        tp = xq[self.task_slice] if self.task_slice is not None else None
        out = unflatten(row, self.layout_, task_position=tp)
        dur = out.get("duration")
        if isinstance(dur, float) and not dur > 0:
            raise ValueError(f"predicted duration {dur:.3g} s at task parameter "
                             f"{np.round(xq, 4).tolist()}: the query is too far outside the "
                             "library for this method")
        for k in self._start_keys():
            v = self.reference_[k] if start is None or k not in start else start[k]
            out[k] = np.array(v, dtype=float, copy=True)
        return nest_dict(out)
