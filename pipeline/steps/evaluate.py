"""The evaluate step: any logs in, ``/eval/metrics`` and ``report.html`` out.

Each input is recognised by its topics: ingest and mirror logs give demonstrations, fit and
generalize logs reproductions (``/dmp/rollout/pose``), paired with the demonstration they were
fitted to when that log is among the inputs (by its sha256 in the fit's provenance; compared over
the time span the rollout covers), simulate logs the ``/sim/*`` states and ``/sim/metrics``;
generalize logs may carry leave-one-out errors in their provenance info (``loo``,
``loo_by_segment`` in the segments' execution order, and the noise floor ``loo_floor``: taken
from the first input that has them; the generalize logs of one pipeline share their library, so
they all carry the same). ``/eval/metrics`` holds one
``diagnostic_msgs/msg/DiagnosticStatus`` per item (level OK when every check passes, ERROR when one
fails, values = the metrics as KeyValue).
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np

from imitate.pipeline.atomic import atomic_output
from imitate.pipeline.codecs.demo import read_demo
from imitate.pipeline.log import LogReader, LogWriter
from imitate.pipeline.messages import header, msgclass
from imitate.pipeline.provenance import Provenance
from imitate.stages.demonstration import LOG_EPOCH_NS
from imitate.stages.errors import InputError
from imitate.stages.evaluate import (
    EvaluateParams,
    Evaluation,
    Generalized,
    Metric,
    Reproduction,
    Simulation,
    evaluate,
    report_html,
)

STAGE = "evaluate"
PARAMS = EvaluateParams  # ``report`` says where the report goes, not what it says: it is an
#                          output parameter, kept out of the provenance


def report_path(output: Path, params: dict[str, Any] | EvaluateParams) -> Path:
    """``<report>/report.html``; the folder defaults to ``report`` beside the output log."""
    folder = params["report"] if isinstance(params, dict) else params.report
    return (Path(folder) if folder else output.parent / "report") / "report.html"


def extra_outputs(output: Path, params: dict[str, Any]) -> list[Path]:
    """The report: a cached evaluation must still have it."""
    return [report_path(output, params)]


def _item_name(path: Path, reader: LogReader) -> str:
    """``<stage>:<file stem>`` (no folder names: the result must not depend on where the logs
    are); made unique by :func:`collect` when two inputs share one."""
    prov = reader.provenance
    stage = prov.stage if prov is not None else "log"
    return f"{stage}:{path.stem}"


def _simulation(name: str, reader: LogReader) -> Simulation:
    """The episode read back (``steps.simulate.read``: its record, info and logged metrics) and
    its camera frames with their times from the episode's start."""
    from imitate.pipeline.steps import simulate as sim_step

    result = sim_step.read(reader, links=False)
    frames, times = [], []
    if "/sim/camera/image" in reader.topics:
        t0 = int(reader.joint_states("/sim/joint_states").t_ns[0])
        for m in reader.messages("/sim/camera/image"):
            frames.append(bytes(m.msg.data))
            times.append((int(m.log_time_ns) - t0) / 1e9)
    return Simulation(name, result, frames, times)


def _rollout(name: str, reader: LogReader, demos_by_sha: dict[str, Any]) -> Reproduction:
    ps = reader.poses("/dmp/rollout/pose")
    prov = reader.provenance
    demo = None
    if prov is not None and prov.inputs:
        demo = demos_by_sha.get(prov.inputs[0]["sha256"])
        if demo is not None:
            # the rollout shares the demonstration's log-time base: compare the span it covers
            # (the fitted segments), not the rest before and after them
            lo = (int(ps.t_ns[0]) - demo.start_time_ns) / 1e9
            hi = (int(ps.t_ns[-1]) - demo.start_time_ns) / 1e9
            demo = demo.slice(lo, hi)
    t = (ps.t_ns - ps.t_ns[0]) / 1e9
    return Reproduction(name, demo, t, ps.position, ps.orientation)


def _generalized(name: str, reader: LogReader, by_sha: dict[str, Any],
                 names_by_sha: dict[str, str]) -> Generalized | None:
    """A generalize log's query, rollout and library (``stages.evaluate._library``): the
    query from its parameters, the library's task parameters from ``/lwr/model``, its
    demonstrations among the inputs by sha256."""
    prov = reader.provenance
    if prov is None or prov.stage != "generalize" or "/dmp/rollout/pose" not in reader.topics:
        return None
    params = prov.params or {}
    queries = params.get("queries") or []
    query = np.asarray(queries[0], float) if queries else np.full(3, np.nan)
    points, frame = np.zeros((0, 3)), ""
    for m in reader.messages("/lwr/model"):
        msg = m.msg
        if msg.group == "pose" and msg.n_demos:
            points = np.asarray(msg.task_parameters, float).reshape(int(msg.n_demos), -1)
            frame = str(msg.header.frame_id)
            break
    ps = reader.poses("/dmp/rollout/pose")
    demos = [names_by_sha[i["sha256"]] for i in prov.inputs
             if i["sha256"] in names_by_sha and i["sha256"] in by_sha]
    segments = list(prov.info.get("generalize", {}).get("segments", []) or
                    params.get("segments", []) or [])
    return Generalized(name, query, str(params.get("task", "")), (ps.t_ns - ps.t_ns[0]) / 1e9,
                       ps.position, frame or ps.frame_id, points, demos, segments)


def _inputs_line(stages: list[str]) -> str:
    """The report's subtitle: how many logs of each stage, in pipeline order."""
    from imitate.pipeline.steps import STAGES

    counts = {s: stages.count(s) for s in dict.fromkeys(stages)}
    order = sorted(counts, key=lambda s: (STAGES.index(s) if s in STAGES else len(STAGES), s))
    return f"{len(stages)} logs: " + ", ".join(f"{counts[s]} {s}" for s in order)


def collect(inputs: list[Path], digests: list[str]) -> dict[str, Any]:
    """Read every input log into the in-memory objects :func:`stages.evaluate.evaluate` takes
    (``digests``: the inputs' sha256, in order, as the provenance holds them), and under
    ``stages`` the stage that wrote each input (``log`` without provenance)."""
    readers = [(p, LogReader(p)) for p in inputs]
    names: list[str] = []
    for p, r in readers:
        name = _item_name(p, r)
        names.append(name if name not in names else f"{name}#{len(names) + 1}")
    demos: dict[str, Any] = {}
    by_sha: dict[str, Any] = {}
    names_by_sha: dict[str, str] = {}
    reproductions, simulations, generalized = [], [], []
    generalization: dict[str, dict[str, float]] = {}
    by_segment: dict[str, dict[str, dict[str, float]]] = {}
    floor: dict[str, dict[str, float]] = {}
    for (_, reader), name, digest in zip(readers, names, digests, strict=True):
        if "/demo/pose" in reader.topics or "/demo/joints" in reader.topics:
            demo = read_demo(reader)
            demos[name] = demo
            by_sha[digest] = demo
            names_by_sha[digest] = name
    for (_, reader), name in zip(readers, names, strict=True):
        if "/dmp/rollout/pose" in reader.topics:
            reproductions.append(_rollout(name, reader, by_sha))
        if "/sim/ee_pose" in reader.topics:
            simulations.append(_simulation(name, reader))
        g = _generalized(name, reader, by_sha, names_by_sha)
        if g is not None:
            generalized.append(g)
        prov = reader.provenance
        loo = (prov.info.get("loo") if prov is not None else None) or {}
        if loo and not generalization:  # the first generalize log that has them, both tables
            generalization = {m: {k: _value(v) for k, v in values.items()}
                              for m, values in loo.items()}
            per = prov.info.get("loo_by_segment") or {}
            order = list(prov.info.get("generalize", {}).get("segments", []))
            order += [label for label in per if label not in order]  # execution order
            by_segment = {label: {m: {k: _value(v) for k, v in values.items()}
                                  for m, values in per[label].items()}
                          for label in order if label in per}
            floor = {label: {k: _value(v) for k, v in values.items()}
                     for label, values in (prov.info.get("loo_floor") or {}).items()}
    stages = [n.split(":", 1)[0] for n in names]
    return {"demos": demos, "reproductions": reproductions, "simulations": simulations,
            "generalization": generalization or None,
            "generalization_by_segment": by_segment or None,
            "generalization_floor": floor or None, "generalized": generalized,
            "stages": stages}


def _value(v: Any) -> float:
    """A leave-one-out error from the provenance: None (a method that could not predict every
    held-out demonstration) is NaN, "n/a" in the report."""
    return float("nan") if v is None else float(v)


def _diagnostics(ev: Evaluation) -> Any:
    Status = msgclass("diagnostic_msgs/msg/DiagnosticStatus")
    KV = msgclass("diagnostic_msgs/msg/KeyValue")
    by_item: dict[str, list[Metric]] = {}
    for m in ev.metrics:
        by_item.setdefault(m.item, []).append(m)
    statuses = []
    for item, metrics in by_item.items():
        judged = [m for m in metrics if m.passed is not None]
        failed = [m for m in judged if not m.passed]
        level = Status.ERROR if failed else Status.OK
        msg = f"{len(judged) - len(failed)}/{len(judged)} checks passed"
        if failed:
            msg += "; failed: " + ", ".join(m.name for m in failed)
        values = [KV(key=m.name, value=repr(float(m.value))) for m in metrics]
        statuses.append(Status(level=np.int8(level).item(), name=item, message=msg,
                               hardware_id="imitate", values=values))
    return msgclass("diagnostic_msgs/msg/DiagnosticArray")(header=header(LOG_EPOCH_NS, ""),
                                                           status=statuses)


def write(log: LogWriter, ev: Evaluation) -> None:
    """``/eval/metrics`` (one DiagnosticStatus per item, at the log epoch: an evaluation has no
    clock of its own) and the failed checks into the info."""
    log.write("/eval/metrics", "diagnostic_msgs/msg/DiagnosticArray", _diagnostics(ev),
              LOG_EPOCH_NS)
    log.add_info(failed=[f"{m.item} {m.name}" for m in ev.failed])


def read(reader: LogReader) -> Evaluation:
    """An evaluate log back as an :class:`~imitate.stages.evaluate.Evaluation` (its metrics;
    the report's sections are in report.html, not in the log)."""
    metrics = []
    for m in reader.messages("/eval/metrics"):
        for status in m.msg.status:
            for kv in status.values:
                metrics.append(Metric(str(status.name), str(kv.key), float(kv.value)))
    return Evaluation(metrics)


def _log_links(inputs: list[Path], stages: list[str], folder: Path
               ) -> list[tuple[str, str, str]]:
    """(item, link relative to the report's folder, Foxglove layout file) per input: the same
    bytes wherever the logs and the report are, as long as they are where they are to each
    other (a pipeline's ``<out>/<stage>/`` and ``<out>/report/``)."""
    from imitate.pipeline.foxglove import file_name, layout_for

    names: list[str] = []
    out = []
    for path, stage in zip(inputs, stages, strict=True):
        name = f"{stage}:{path.stem}"
        names.append(name if name not in names else f"{name}#{len(names) + 1}")
        href = Path(os.path.relpath(os.path.abspath(path), os.path.abspath(folder))).as_posix()
        try:
            layout = file_name(layout_for(stage))
        except ValueError:  # a log no stage of imitate wrote
            layout = file_name("layout")
        out.append((names[-1], href, layout))
    return out


def run(inputs: list[Path], output: Path, params: EvaluateParams,
        provenance: Provenance) -> str:
    """Evaluate ``inputs``; write ``/eval/metrics`` to ``output`` and the report."""
    got = collect(inputs, [i["sha256"] for i in provenance.inputs[:len(inputs)]])
    stages = got.pop("stages")
    ev = evaluate(figures=params.figures, details=params.details, **got)
    report = report_path(output, params)
    if report.parent.exists() and not report.parent.is_dir():
        raise InputError(os.fspath(report.parent), "the report folder is a file")
    page = report_html(ev, params.title, _inputs_line(stages),
                       _log_links(inputs, stages, report.parent))
    # the report first: if it cannot be written, no log claims a finished evaluation
    try:
        atomic_output(report, lambda p: p.write_text(page, encoding="utf-8"))
    except OSError as exc:
        raise InputError(os.fspath(report), f"cannot write the report ({exc.strerror})") from None
    with LogWriter(output, provenance) as log:
        write(log, ev)
    judged = [m for m in ev.metrics if m.passed is not None]
    return (f"evaluate: {len(inputs)} logs, {len(ev.metrics)} metrics, "
            f"{len(judged) - len(ev.failed)}/{len(judged)} checks passed -> {output}, "
            f"{os.fspath(report)}")
