"""A fit of several demonstrations: the family's mean DMP (``_many``) or a ProMP (``_promp``)
per shared segment and DOF group (``imitate fit A.mcap B.mcap ... [--model promp]``)."""

from __future__ import annotations

from typing import Any

import numpy as np

from imitate.stages.demonstration import Demonstration
from imitate.stages.errors import InputError
from imitate.stages.fit import _many, _promp
from imitate.stages.fit._params import FitParams, fit_kwargs
from imitate.stages.fit._primitives import Primitive, Primitives, increasing


def fit_family(demos: list[Demonstration], p: FitParams) -> Primitives:
    """One primitive per shared segment and group from all ``demos``: the family's mean DMP
    (``_many``) or, with ``model="promp"``, a ProMP (``_promp``)."""
    promp = p.model == "promp"
    if promp:
        _promp.check(demos, p)
    elif len(demos) < 2:
        raise InputError(None, f"a fit of several demonstrations needs >= 2, got {len(demos)}")
    elif p.model != "discrete":
        raise InputError(None, f"--model {p.model} fits one demonstration; several "
                         "demonstrations make one discrete DMP (or use --model promp)")
    _many.check_family(demos)
    groups = _many.shared_groups(demos, p.dofs)
    labels = _many.shared_labels(demos, list(p.segments))
    dt = float(np.median([np.median(np.diff(d.t)) for d in demos]))
    prims: list[Primitive] = []
    rollout: dict[str, dict[str, list[np.ndarray]]] = {}
    errors: dict[str, dict[str, float]] = {}
    for index, label in enumerate(labels):
        parts = _many.segment_parts(demos, label)
        t0 = float(np.mean([q.t[0] for q in parts]))
        err: dict[str, float] = {"n_demos": float(len(parts))}
        fitted = (_promp.fit_segment(parts, groups, p) if promp
                  else _many.fit_family(parts, groups, fit_kwargs(p), p))
        for group, names, model in fitted:
            prims.append(Primitive(label, index, group, names, model, t0, demos[0].frame_id))
            tt, arrays = (_promp.mean_arrays(group, model, dt) if promp
                          else _family_rollout(group, model, dt))
            r = rollout.setdefault(group, {})
            for k, v in arrays.items():
                r.setdefault(k, []).append(v)
            r.setdefault("t", []).append(tt + t0)
            err.update(_many.family_errors(group, tt, arrays, parts))
            if promp:
                err[f"{group}_n_basis"] = float(model.n_basis)
                cov = _promp.coverage(parts, group, p)
                if cov is not None:
                    err[f"{group}_coverage_2sigma"] = cov
        errors[label] = err
    out = {g: {k: np.concatenate(v) for k, v in r.items()} for g, r in rollout.items()}
    for g, r in out.items():
        keep = increasing(r["t"])
        out[g] = {k: v[keep] for k, v in r.items()}
    info = {"groups": [pr.group for pr in prims if pr.index == 0],
            "segments": labels, "errors": errors, "n_demos": len(demos),
            "demonstrations": [d.source for d in demos]}
    if promp:
        info["model"] = "promp"
    return Primitives(prims, out, info, demos[0].frame_id, int(demos[0].start_time_ns),
                      list(demos[0].joint_names), p)


def _family_rollout(group: str, model: Any, dt: float) -> tuple[np.ndarray, dict]:
    if group == "pose":
        tt, P, Q = model.rollout(dt=dt)
        return tt, {"position": P, "orientation": Q}
    if group == "orientation":
        tt, Q = model.rollout(dt=dt)
        return tt, {"orientation": Q}
    tt, Y = model.rollout(dt=dt)
    return tt, {"position": Y}
