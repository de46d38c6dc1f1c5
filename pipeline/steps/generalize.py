"""The generalize step: a library of fit logs in, /lwr/model and one DMP per query out.

Inputs: fit logs (``/dmp/model``), one per demonstration, and optionally the demonstration logs
they were fitted from (ingest/mirror output, ``/demo/*``), paired by the sha256 in the fit's
provenance -- needed when the task parameter is the tracked object (``object_start``,
``object_end``: ``/demo/object/pose`` at the segment's first/last frame).  ``hand_end`` and
``start`` are read from the DMPs themselves (demonstrated goal and start).  ``task_values`` (one
list per fit log, in input order) replaces the task parameter by values from the config.

For every segment label the fit logs share (or those in ``segments``), the pose (else position)
primitives form a library; :class:`stages.generalize.Generalizer` maps the task parameter to the
DMP parameters; a pose/position goal is regressed relative to the task position (it moves with
the object), except for the segments in ``absolute_goal``, whose goal is a place of its own (a
transport to the mouth: the mouth does not move with the cup).  Queries: ``queries`` (task
parameters; the start pose is then that of the library demonstration nearest in task space) and
``query_from`` (a demonstration log: the task parameter and the start pose at the first frame of
each segment).  The first segment starts at
the query's start, each further one where the previous rollout ended.

Output topics: ``/lwr/model`` (``imitate_msgs/msg/LWR``, one per segment), and per query the
DMPs (``/dmp/model``) and their rollout (``/dmp/rollout/pose``) -- the first query on these bare
topics (so that a generalize log is consumed like a fit log), query k >= 1 under
``/query_<k>/``.  With ``loo`` the library's leave-one-out errors of LWR and the baselines (each
held-out demonstration against its own DMP reproduction) go into the provenance info ``loo``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from imitate.pipeline.codecs.demo import read_demo
from imitate.pipeline.codecs.dmp import read_primitives_log, write_primitives
from imitate.pipeline.log import LogReader, LogWriter
from imitate.pipeline.messages import header, msgclass
from imitate.pipeline.provenance import Provenance
from imitate.pipeline.steps.fit import read as read_fit
from imitate.stages.errors import InputError, name_some
from imitate.stages.generalize import Generalized, GeneralizeParams, SegmentModel, generalize

STAGE = "generalize"
PARAMS = GeneralizeParams
LWR_MSGTYPE = "imitate_msgs/msg/LWR"


def _read_inputs(inputs: list[Path], digests: list[str]) -> tuple[list, dict]:
    """Fit logs (name, Primitives, provenance), and demonstration logs by sha256 (``digests``:
    the provenance's, in order)."""
    fits, demos, demo_names = [], {}, []
    for path, digest in zip(inputs, digests, strict=True):
        r = LogReader(path)
        if "/dmp/model" in r.topics:
            fits.append((str(path), read_fit(r), r.provenance))
        elif "/promp/model" in r.topics:
            raise InputError(str(path), "holds ProMPs (imitate fit --model promp): generalize "
                             "takes one DMP fit per demonstration, and --method promp learns "
                             "its ProMP from them")
        elif "/demo/pose" in r.topics or "/demo/joints" in r.topics:
            demos[digest] = read_demo(r)
            demo_names.append(path.name)
        else:
            raise InputError(str(path), "neither a fit log (/dmp/model) nor a demonstration log")
    if len(fits) < 2:
        have = [Path(name).name for name, _, _ in fits]
        what = f"got {len(fits)} fit log(s){': ' + name_some(have, limit=3) if have else ''}"
        if demo_names:
            demos = name_some(demo_names, limit=3)
            what += f" and {len(demo_names)} demonstration log(s) ({demos}): fit them first"
        raise InputError(None, f"generalize needs a library of >= 2 fit logs (/dmp/model), {what}")
    return fits, demos


def run(inputs: list[Path], output: Path, params: GeneralizeParams,
        provenance: Provenance) -> str:
    """Generalize the library of fit logs ``inputs`` to the queries; returns the summary line."""
    fits, demos = _read_inputs(inputs, [i["sha256"] for i in provenance.inputs[:len(inputs)]])
    paired = [demos.get(prov.inputs[0]["sha256"]) if prov and prov.inputs else None
              for _, _, prov in fits]
    qdemo = read_demo(LogReader(params.query_from)) if params.query_from else None
    result = generalize([prims for _, prims, _ in fits], params, paired, qdemo,
                        [Path(name).name for name, _, _ in fits])
    with LogWriter(output, provenance) as log:
        write(log, result)
    best = ""
    if result.loo:
        def mm(v: float | None) -> str:
            return "n/a" if v is None else f"{v * 1e3:.1f}"

        best = " | LOO path/goal error (mm): " + ", ".join(
            f"{m} {mm(v['path_error_m'])}/{mm(v['goal_error_m'])}"
            for m, v in result.loo.items())
        if "mean" in result.floor:
            f = result.floor["mean"]
            best += (f"; noise floor {f['path_error_m'] * 1e3:.1f}/"
                     f"{f['goal_error_m'] * 1e3:.1f}")
    spread = result.info.get("predictive_std")
    if spread and spread[0]:
        goal = max(v["goal_m"] for v in spread[0].values())
        best += f"; first query's predictive goal spread {goal * 1e3:.1f} mm"
    n = len(result.queries)
    return (f"generalize: {len(fits)} demonstrations x {len(result.labels)} segment(s) "
            f"({', '.join(result.labels)}), {params.method}, {n} quer"
            f"{'y' if n == 1 else 'ies'}{best} -> {output}")


def write(log: LogWriter, g: Generalized) -> None:
    """``/lwr/model`` per (segment, group), the queries' DMPs and rollouts (query k >= 1 under
    ``/query_<k>/``), the decisions and leave-one-out errors into the provenance ``info``."""
    p = g.params or GeneralizeParams()
    for (label, group), m in g.models.items():
        log.write("/lwr/model", LWR_MSGTYPE, _lwr_msg(m, label, group, p, g.sources), 0)
    for k, prims in enumerate(g.queries):
        write_primitives(log, prims, "" if k == 0 else f"/query_{k}")
    log.add_info(generalize=g.info)
    if g.loo:
        log.add_info(loo=g.loo, loo_by_segment=g.loo_by_segment)
    if g.floor:
        log.add_info(loo_floor=g.floor)


def read(reader: LogReader) -> Generalized:
    """A generalize log back as :class:`~imitate.stages.generalize.Generalized` (the queries,
    the leave-one-out tables and the info; the fitted LWR objects are not in a log)."""
    k, queries = 1, [read_primitives_log(reader)]
    while f"/query_{k}/dmp/model" in reader.topics:
        queries.append(read_primitives_log(reader, f"/query_{k}"))
        k += 1
    prov = reader.provenance
    info = prov.info if prov is not None else {}
    params = GeneralizeParams.from_dict(prov.params) if prov and prov.stage == STAGE else None
    gen = info.get("generalize", {})
    return Generalized(queries, {}, list(gen.get("segments", [])), info.get("loo", {}),
                       info.get("loo_by_segment", {}), gen, params,
                       [i["name"] for i in prov.inputs] if prov is not None else [],
                       info.get("loo_floor", {}))


def _lwr_msg(m: SegmentModel, label: str, group: str, p: GeneralizeParams,
             sources: list[str]) -> Any:
    d = m.generalizer.describe()
    X, P = d["task_parameters"], d["values"]
    f = np.ascontiguousarray

    def flat(key: str) -> np.ndarray:
        return f(np.asarray(d[key], dtype=float).reshape(-1))

    return msgclass(LWR_MSGTYPE)(
        header=header(0, m.library[0].frame_id), segment=label, group=group,
        method=d["method"], task="config" if p.task_values else p.task, sources=sources,
        n_demos=X.shape[0], n_task=X.shape[1], task_parameters=flat("task_parameters"),
        predicted=d["predicted"],
        predicted_columns=np.array(d["predicted_columns"], dtype=np.uint32),
        goal_relative_to_task=d["goal_relative_to_task"], values=f(P.reshape(-1)),
        metric=flat("metric"), base_metric=flat("base_metric"), bandwidth=d["bandwidth"],
        regularization=d["regularization"], penalty=flat("penalty"),
        input_scale=flat("input_scale"), output_scale=flat("output_scale"),
        loo_error=d["loo_error"], criterion=d["criterion"],
    )
