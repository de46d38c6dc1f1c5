"""The generalize stage's core: a library of fitted demonstrations -> DMPs for new queries.

For every segment label the library shares (or those asked for), the pose (else position)
primitives and every other DOF group form a library; a :class:`Generalizer` per (segment,
group) maps the task parameter to the DMP parameters. A pose/position goal is regressed relative
to the task position (it moves with the object), except for the segments in ``absolute_goal``,
whose goal is a place of its own. Queries: task parameters (``queries``; the start pose is then
that of the library demonstration nearest in task space) and a query demonstration (its task
parameter and its start pose at the first frame of each segment). Each query's DMPs run back to
back: the first segment starts at the query's start, each further one where the previous
rollout ended. With ``loo``, the leave-one-out errors of LWR and the baselines.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from imitate.stages.demonstration import Demonstration
from imitate.stages.errors import InputError
from imitate.stages.fit import GROUP_ORDER, Primitive, Primitives
from imitate.stages.generalize._evaluate import Demo, leave_one_out, noise_floor
from imitate.stages.generalize._model import Generalizer
from imitate.stages.generalize._params import GeneralizeParams
from imitate.stages.generalize._query import queries, run_query
from imitate.stages.generalize._rollout import rollout
from imitate.stages.generalize._task import (
    parse_kinds,
    task_groups,
    task_parameter,
    task_position_slice,
)


@dataclass
class SegmentModel:
    """The generalization of one (segment, DOF group): the fitted model and its library."""

    generalizer: Generalizer
    library: list[Primitive]  # one per demonstration
    task: np.ndarray  # (n, d) task parameters
    params: list[dict[str, Any]]  # the library's DMP parameters


@dataclass
class Generalized:
    """DMPs generalized to queries (what ``imitate generalize`` logs, what simulate runs).

    Attributes
    ----------
    queries : list of Primitives
        Per query the predicted DMPs (every segment x DOF group) and their rollout.
    models : dict
        ``(segment, group) -> SegmentModel`` (empty for a result read back from a log: the
        log keeps the LWR's parameters, ``/lwr/model``, not the fitted object).
    labels : list of str
        The generalized segments, in execution order.
    loo, loo_by_segment : dict
        Leave-one-out errors per method (mean over segments, and per segment), when computed.
    floor : dict
        The repetition-noise floor of the path and goal error per segment, and ``"mean"``
        over them (``_floor``: what no method can go below), when the errors were computed.
    info : dict
        Bandwidths and regularization per segment, counts.
    params : GeneralizeParams or None
    sources : list of str
        Names of the library's demonstrations (fit logs), in order.
    """

    queries: list[Primitives]
    models: dict[tuple[str, str], SegmentModel] = field(default_factory=dict)
    labels: list[str] = field(default_factory=list)
    loo: dict[str, dict[str, float]] = field(default_factory=dict)
    loo_by_segment: dict[str, dict[str, dict[str, float]]] = field(default_factory=dict)
    info: dict[str, Any] = field(default_factory=dict)
    params: GeneralizeParams | None = None
    sources: list[str] = field(default_factory=list)
    floor: dict[str, dict[str, float]] = field(default_factory=dict)

    def pose(self) -> dict[str, Any]:
        """The first query's pose models by segment label (what simulate runs)."""
        return self.queries[0].pose()


def generalize(library: Sequence[Primitives], params: GeneralizeParams | None = None,
               demos: Sequence[Demonstration | None] | None = None,
               query_demo: Demonstration | None = None,
               sources: Sequence[str] | None = None) -> Generalized:
    """Generalize a library of fitted demonstrations to the queries.

    Parameters
    ----------
    library : sequence of Primitives
        The fit of each demonstration (at least 2).
    params : GeneralizeParams, optional
        Queries, task parameter, method (default ``GeneralizeParams()``: no query -- give
        ``queries`` or ``query_demo``).
    demos : sequence of Demonstration or None, optional
        The demonstration each fit came from (aligned with ``library``), needed when the task
        parameter is the tracked object (``object_start``, ``object_end``).
    query_demo : Demonstration, optional
        A query recording: its task parameter and its start pose per segment.
    sources : sequence of str, optional
        Names of the library's demonstrations for messages (default ``demonstration k``).

    Returns
    -------
    Generalized

    Raises
    ------
    InputError
        Too small a library, a segment or DOF group not in every fit, a task parameter the data
        cannot give, no query (a ValueError).

    Notes
    -----
    Task-specific generalization [1]_: each demonstration ``k`` gives its task parameter ``x_k``
    and its fitted DMP parameters ``theta_k``; a query ``x_q`` gets the locally weighted
    regression [2]_ ::

        w_k = exp(-1/2 (x_k - x_q)^T M (x_k - x_q)),    W = diag(w_k),    X_b = [X 1]
        beta_q = (X_b^T W X_b + lambda R)^-1 X_b^T W Theta,    theta_q = [x_q^T 1] beta_q

    (``lambda R`` a ridge on the slopes only), and the DMP with ``theta_q`` rolls out from the
    query's own start pose. The baselines ``method="nearest"``, ``"mean"`` and
    ``"linear"`` take the nearest demonstration's parameters, the library mean and a global
    least-squares line.

    References
    ----------
    .. [1] Ude, A., Gams, A., Asfour, T., Morimoto, J. (2010). Task-specific generalization of
       discrete and periodic dynamic movement primitives. *IEEE Trans. Robotics* 26(5),
       800-815. <https://doi.org/10.1109/TRO.2010.2065430>
    .. [2] Atkeson, C. G., Moore, A. W., Schaal, S. (1997). Locally weighted learning.
       *Artificial Intelligence Review* 11, 11-73. <https://doi.org/10.1023/A:1006559212014>
    """
    p = GeneralizeParams() if params is None else params
    names = list(sources) if sources is not None else [f"demonstration {k}"
                                                       for k in range(len(library))]
    demos = list(demos) if demos is not None else [None] * len(library)
    for name, prims in zip(names, library, strict=False):
        if getattr(prims, "rhythmic", False):
            raise InputError(name, "holds rhythmic primitives (imitate fit --model rhythmic): "
                                   "generalize takes discrete fits")
    if len(library) < 2:
        raise InputError(None, f"generalize needs a library of >= 2 fits, got {len(library)}")
    if p.task_values and len(p.task_values) != len(library):
        raise InputError(None, f"task_values has {len(p.task_values)} rows for {len(library)} "
                               "fit logs")
    labels = _labels(library, names, list(p.segments))
    for label in p.absolute_goal:
        if label not in labels:
            raise InputError(None, f"absolute_goal: {label!r} is not a generalized segment "
                             f"({', '.join(labels)})")
    if not p.queries and query_demo is None:
        raise InputError(None, "no query: give --query X,Y,Z or --query-from RECORDING.mcap")
    if query_demo is not None and p.task_values and not p.queries:
        raise InputError(p.query_from or None, "task_values come from the config: a recording "
                         "cannot give the task parameter of a query (use --query)")
    models, loo_all, floors = _models(library, demos, names, labels, p)
    qlist = queries(p, query_demo, labels, models)
    qs = [run_query(labels, models, xs, start, t0, p.dt) for xs, start, t0 in qlist]
    info: dict[str, Any] = {"segments": labels, "n_demos": len(library), "queries": len(qs)}
    spread = [_spread(models, labels, xs) for xs, _, _ in qlist]
    if any(spread):
        info["predictive_std"] = spread
    for (label, group), m in models.items():
        lw = getattr(m.generalizer.predictor_, "lwr_", None)
        if lw is not None and group in ("pose", "position"):
            h = lw.bandwidth_  # JSON has no inf: "inf" = global linear
            info[f"bandwidth.{label}"] = h if np.isfinite(h) else "inf"
            info[f"regularization.{label}"] = lw.regularization_
    if floors:
        floors["mean"] = {k: float(np.mean([f[k] for f in floors.values()]))
                          for k in ("path_error_m", "goal_error_m")}
    return Generalized(qs, models, labels, _mean_loo(loo_all) if loo_all else {}, loo_all,
                       info, p, [str(n) for n in names], floors)


def _spread(models: dict[tuple[str, str], SegmentModel], labels: list[str],
            xs: dict[str, np.ndarray]) -> dict[str, dict[str, float]]:
    """The predictive spread of one query per segment (gpr, promp): the goal position's
    standard deviation (m, the norm over x, y, z) and the duration's (s)."""
    out = {}
    for label in labels:
        m = models.get((label, "pose")) or models.get((label, "position"))
        sd = None if m is None else m.generalizer.predictive_std(xs[label])
        if sd:
            out[label] = sd
    return out


def _labels(library: Sequence[Primitives], names: list[str], wanted: list[str]) -> list[str]:
    """The segment labels to generalize: those asked for (in every fit), else the shared ones."""
    common = list(dict.fromkeys(pr.label for pr in library[0].items
                                if pr.group in ("pose", "position")))
    for name, prims in zip(names[1:], library[1:], strict=True):
        have = {pr.label for pr in prims.items if pr.group in ("pose", "position")}
        for label in wanted:
            if label not in have:
                raise InputError(name, f"no pose primitive for segment {label!r}")
        common = [c for c in common if c in have]
    if wanted:
        return list(wanted)
    if not common:
        raise InputError(None, "the fit logs share no segment label")
    return common


def _groups(library: Sequence[Primitives], label: str) -> list[str]:
    """DOF groups of ``label`` present in every fit (pose first)."""
    have = [{pr.group for pr in prims.items if pr.label == label} for prims in library]
    return [g for g in GROUP_ORDER if all(g in h for h in have)]


def _task(p: GeneralizeParams, prim: Primitive, demo: Demonstration | None, name: str,
          i: int) -> np.ndarray:
    """The task parameter of demonstration ``i`` for the segment of ``prim``."""
    if p.task_values:
        return np.asarray(p.task_values[i], dtype=float)
    params = prim.model.get_params()
    parts = []
    for kind in parse_kinds(p.task):
        if kind == "hand_end":
            parts.append(np.asarray(params["goal"], float)[:3])
        elif kind == "start":
            parts.append(np.asarray(params["y0"], float)[:3])
        else:
            if demo is None:
                raise InputError(name, f"task {kind!r} needs the tracked object: give the "
                                 "demonstration log it was fitted from as an input too, or "
                                 "task_values")
            a = prim.segment_start
            seg = demo.slice(a, a + float(params["duration"]))
            parts.append(task_parameter(seg, kind))
    return np.concatenate(parts)


def _task_matrix(library: Sequence[Primitives], demos: list, names: list[str], label: str,
                 p: GeneralizeParams) -> np.ndarray:
    rows = []
    for i, (name, prims) in enumerate(zip(names, library, strict=True)):
        prim = prims.find(label)
        task_label = p.task_segment or label
        task_prim = prim if task_label == label else prims.find(task_label)
        if prim is None or task_prim is None:
            missing = label if prim is None else task_label
            raise InputError(name, f"no pose primitive for segment {missing!r}")
        rows.append(_task(p, task_prim, demos[i], name, i))
    return np.array(rows)


def _models(library: Sequence[Primitives], demos: list, names: list[str], labels: list[str],
            p: GeneralizeParams) -> tuple[dict[tuple[str, str], SegmentModel], dict, dict]:
    """A fitted :class:`Generalizer` per (segment, group); the leave-one-out errors and the
    noise floor per segment."""
    tslice = None if p.task_values else task_position_slice(p.task)
    groups = None if p.task_values else task_groups(p.task)
    g_args = {"task_slice": tslice, "criterion": p.criterion, "groups": groups}
    models: dict[tuple[str, str], SegmentModel] = {}
    loo_all: dict[str, dict] = {}
    floors: dict[str, dict[str, float]] = {}
    for label in labels:
        X = _task_matrix(library, demos, names, label, p)
        for group in _groups(library, label):
            prims = [ps.find(label, (group,)) for ps in library]
            lib = [q.model.get_params() for q in prims]
            relative = group in ("pose", "position") and label not in p.absolute_goal
            try:
                g = Generalizer(method=p.method, relative_goal=relative, **g_args).fit(X, lib)
            except ValueError as exc:
                raise InputError(None, f"segment {label!r} ({group}): {exc}") from None
            models[(label, group)] = SegmentModel(g, prims, X, lib)
            if p.loo and len(lib) >= 3 and group in ("pose", "position"):
                try:
                    loo_all[label], floors[label] = _loo(g_args, X, lib, p.dt, relative)
                except ValueError as exc:
                    raise InputError(None, f"segment {label!r}: leave-one-out: {exc}") from None
    return models, loo_all, floors


def _start(prim_params: dict[str, Any]) -> dict[str, Any]:
    s = {"y0": np.asarray(prim_params["y0"], float).copy()}
    if "q0" in prim_params:
        s["q0"] = np.asarray(prim_params["q0"], float).copy()
    return s


def _loo(g_args: dict[str, Any], X: np.ndarray, params: list[dict], dt: float,
         relative_goal: bool | None = None) -> tuple[dict, dict[str, float]]:
    """Leave-one-out errors of every method, and the noise floor, against each demonstration's
    own DMP reproduction."""
    demos = []
    for x, q in zip(X, params, strict=True):
        t, P, _ = rollout(q, dt)
        demos.append(Demo(task=x, params=q, start=_start(q), t=t, position=P))
    r = leave_one_out(demos, dt=dt, relative_goal=relative_goal, **g_args)
    floor = noise_floor(demos, task_slice=g_args["task_slice"], groups=g_args["groups"],
                        relative_goal=relative_goal, dt=dt)
    keys = ("path_error_m", "goal_error_m", "duration_error_s")
    return ({m: {k: _plain(e[:, j].mean()) for j, k in enumerate(keys)} for m, e in r.items()},
            floor)


def _plain(v: float) -> float | None:
    """A mean for the provenance: None (JSON null, "n/a" in the report) when a method could not
    predict every held-out demonstration (NaN)."""
    return float(v) if np.isfinite(v) else None


def _mean_loo(loo_all: dict[str, dict]) -> dict[str, dict[str, float | None]]:
    """Per method the mean over the segments (None when a segment's is None)."""
    methods = next(iter(loo_all.values())).keys()

    def mean(vals: list[float | None]) -> float | None:
        return None if any(v is None for v in vals) else float(np.mean(vals))

    return {m: {k: mean([v[m][k] for v in loo_all.values()])
                for k in ("path_error_m", "goal_error_m", "duration_error_s")} for m in methods}
