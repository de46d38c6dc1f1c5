"""The fit step: a mirror (or ingest) log in, DMPs and their reproduction out.

Reads ``/demo/*`` (:func:`imitate.pipeline.codecs.demo.read_demo`), calls
:func:`imitate.stages.fit.fit`, writes ``/dmp/model`` (``imitate_msgs/msg/DMP``, one message per
primitive; :mod:`imitate.pipeline.codecs.dmp`) and the reproduction: ``/dmp/rollout/pose``
(PoseStamped), ``/dmp/rollout/joints`` (JointState) and ``/dmp/rollout/aperture``
(ScalarStamped) for the groups that were fitted. The reproduction errors per segment go into the
provenance record's ``info`` under ``fit``. :func:`read` gives a fit log back as
:class:`~imitate.stages.fit.Primitives`.
"""

from __future__ import annotations

from pathlib import Path

from imitate.pipeline.codecs.demo import read_demo
from imitate.pipeline.codecs.dmp import read_primitives_log, write_primitives
from imitate.pipeline.codecs.promp import TOPIC as PROMP_TOPIC
from imitate.pipeline.codecs.promp import read_promps_log, write_promps
from imitate.pipeline.log import LogReader, LogWriter
from imitate.pipeline.provenance import Provenance
from imitate.stages.errors import InputError
from imitate.stages.fit import FitParams, Primitives, fit

STAGE = "fit"
PARAMS = FitParams


def _read_demos(inputs: list[Path]) -> list:
    demos = []
    for path in inputs:
        r = LogReader(path)
        if "/demo/pose" not in r.topics and "/demo/joints" not in r.topics:
            raise InputError(str(path), "not a demonstration log (ingest or mirror output: "
                             "/demo/pose or /demo/joints)")
        demos.append(read_demo(r))
    return demos


def run(inputs: list[Path], output: Path, params: FitParams, provenance: Provenance) -> str:
    """Fit the input log(s) into ``output``; returns the summary line.

    One demonstration log: its DMPs. Several: one DMP per shared segment and group from all of
    them (``stages.fit._many``), or with ``--model promp`` one ProMP per segment and group.
    """
    if not inputs:
        raise InputError(None, "fit needs a demonstration log")
    name = str(inputs[0])
    demos = _read_demos(inputs)
    by_source = {d.source: str(p) for d, p in zip(demos, inputs, strict=True)}
    try:
        result = fit(demos[0] if len(demos) == 1 else demos, params)
    except InputError as exc:
        where = by_source.get(exc.path, exc.path) if exc.path else (name if len(demos) == 1
                                                                     else None)
        raise InputError(where, exc.message) from None
    with LogWriter(output, provenance) as log:
        write(log, result)
    n_seg = len(result.info["segments"])
    groups = ", ".join(result.info["groups"])
    kind = params.formulation
    if params.model == "promp":
        cov = [v for e in result.info["errors"].values() for k, v in e.items()
               if k.endswith("coverage_2sigma")]
        kind = "ProMP" + (f", {min(cov):.0%} of a held-out demonstration's samples within 2 "
                          "sigma of the others' ProMP" if cov else "")
    elif params.model == "rhythmic":
        periods = sorted({round(e["period_s"], 3) for e in result.info["errors"].values()})
        kind = f"rhythmic, period {', '.join(f'{p:g}' for p in periods)} s"
    what = Path(name).name if len(demos) == 1 else f"{len(demos)} demonstrations"
    basis = f"{params.n_basis} basis"
    used = sorted({int(v) for e in result.info["errors"].values() for k, v in e.items()
                   if k.endswith("_n_basis")})
    if used and used != [params.n_basis]:
        basis += f" ({', '.join(map(str, used))} where a segment has fewer samples)"
    spread = len(demos) > 1
    return (f"fit: {what}: {n_seg} segment(s) x ({groups}) = "
            f"{len(result.items)} primitives, {basis}, "
            f"{kind}{_worst(result.info['errors'], spread)} -> {output}")


def write(log: LogWriter, prims: Primitives) -> None:
    """The models, their reproduction and the fit's info, into an open log (ProMPs:
    ``/promp/model`` and their means on ``/promp/rollout/*``)."""
    if prims.probabilistic:
        write_promps(log, prims)
    else:
        write_primitives(log, prims)
    log.add_info(fit=prims.info)


def read(reader: LogReader) -> Primitives:
    """A fit log (or the first query of a generalize log) as :class:`Primitives`."""
    if PROMP_TOPIC in reader.topics and "/dmp/model" not in reader.topics:
        prims = read_promps_log(reader)
    else:
        prims = read_primitives_log(reader)
    prov = reader.provenance
    if prov is not None and prov.stage == STAGE:
        prims.params = FitParams.from_dict(prov.params)
        prims.info = prov.info.get("fit", {})
    return prims


def _worst(errors: dict[str, dict[str, float]], family: bool = False) -> str:
    """The worst reproduction and goal errors (of a family: its mean's distance from the
    demonstrations, their spread, not a fitting error)."""
    def worst(key: str) -> float | None:
        v = [e[key] for e in errors.values() if key in e]
        return max(v) if v else None

    out = ""
    first = "spread of the demonstrations around the family's DMP (mean RMSE)" if family \
        else "worst reproduction RMSE"
    for title, pos_key, ori_key in ((first, "position_rmse_m",
                                     "orientation_rms_deg"),
                                    ("goal error", "position_goal_error_m",
                                     "orientation_goal_error_deg")):
        parts = []
        if (p := worst(pos_key)) is not None:
            parts.append(f"{p * 1e3:.3g} mm")
        if (o := worst(ori_key)) is not None:
            parts.append(f"{o:.3g} deg")
        if parts:
            out += f"; {title} {', '.join(parts)}"
    return out
