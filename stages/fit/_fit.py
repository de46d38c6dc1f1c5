"""The fit stage's core: a :class:`Demonstration` -> :class:`Primitives` (+ reproduction).

Per selected segment (all of ``demo.segments`` by default; the whole recording, labelled
``movement``, when it has none) and per DOF group, the segment's samples are fitted with the
``dmp`` models (time measured from the segment start). The reproduction rolls every primitive
out from its demonstrated start at the demonstration's median sample interval; its errors
against the demonstration (position RMSE and goal error in m, orientation RMS and goal error in
degrees, joint/aperture RMSE) go into ``Primitives.info`` (the provenance of the output log).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from imitate.dmp import DMP, CartesianDMP, OrientationDMP
from imitate.dmp.rotations import angle_between
from imitate.stages.demonstration import Demonstration, Segment
from imitate.stages.errors import InputError
from imitate.stages.fit._family import fit_family
from imitate.stages.fit._params import DOF_GROUPS, FitParams, fit_kwargs
from imitate.stages.fit._primitives import Primitive, Primitives, increasing
from imitate.stages.fit._rhythmic import fit_segment as fit_rhythmic_segment
from imitate.stages.fit._rhythmic import reproduce as reproduce_rhythmic


def _groups_to_fit(demo: Demonstration, asked: tuple[str, ...]) -> list[str]:
    present = {
        "position": demo.position is not None,
        "orientation": demo.orientation is not None,
        "aperture": demo.aperture is not None,
        "joints": demo.joints is not None and len(demo.joint_names) > 0,
    }
    if not asked:
        return [g for g in DOF_GROUPS if present[g]]
    missing = [g for g in asked if not present[g]]
    if missing:
        raise InputError(demo.source or None, f"the demonstration has no {', '.join(missing)}")
    return [g for g in DOF_GROUPS if g in asked]


def _segments(demo: Demonstration, wanted: list[str]) -> list[Segment]:
    segs = list(demo.segments) or [Segment("movement", float(demo.t[0]), float(demo.t[-1]))]
    if not wanted:
        return segs
    have = [s.label for s in segs]
    missing = [w for w in wanted if w not in have]
    if missing:
        raise InputError(demo.source or None, f"no segment {', '.join(map(repr, missing))} "
                                              f"(segments: {', '.join(have)})")
    return [s for s in segs if s.label in wanted]


def fit(demo: Demonstration | Sequence[Demonstration], params: FitParams | None = None
        ) -> Primitives:
    """Fit DMPs to every selected segment and DOF group of ``demo``.

    Parameters
    ----------
    demo : Demonstration or sequence of Demonstration
        Ingest's or mirror's output. Several (>= 2) demonstrations of one task give one
        primitive per segment and group learned from all of them (``stages.fit._many``:
        the family's mean primitive, discrete models only).
    params : FitParams, optional
        Default ``FitParams()``.

    Returns
    -------
    Primitives
        The models, their reproduction and the reproduction errors (``info["errors"]``).

    Raises
    ------
    InputError
        A segment or DOF group that is not there, a segment too short to fit (a ValueError).
    """
    p = FitParams() if params is None else params
    if not isinstance(demo, Demonstration):
        return fit_family(list(demo), p)
    if p.model == "promp":
        raise InputError(demo.source or None, "--model promp learns from several "
                         "demonstrations: give >= 2")
    groups = _groups_to_fit(demo, p.dofs)
    kw = fit_kwargs(p)
    prims: list[Primitive] = []
    rollout: dict[str, dict[str, list[np.ndarray]]] = {}
    errors: dict[str, dict[str, float]] = {}
    t_all = np.asarray(demo.t, dtype=float)
    dt = float(np.median(np.diff(t_all))) if t_all.size > 1 else 0.01
    segments = _segments(demo, list(p.segments))
    for index, seg in enumerate(segments):
        part = demo.slice(seg.start, seg.end, segments=[seg])
        if part.n_samples < 3 or part.duration <= 0:
            raise InputError(demo.source or None, f"segment {seg.label!r} has "
                             f"{part.n_samples} samples; a primitive needs at least 3")
        t = np.asarray(part.t) - part.t[0]
        err: dict[str, float] = {}
        if p.model == "rhythmic":
            for group, names, model, q_ref in fit_rhythmic_segment(part, t, groups, p):
                prims.append(Primitive(seg.label, index, group, names, model,
                                       float(part.t[0]), demo.frame_id, q_ref))
                reproduce_rhythmic(group, prims[-1], part, t, dt, rollout, err)
        else:
            for group, names, model in _fit_groups(part, t, groups, kw, p):
                prims.append(Primitive(seg.label, index, group, names, model,
                                       float(part.t[0]), demo.frame_id))
                _reproduce(group, model, part, t, dt, rollout, err)
        errors[seg.label] = err
    out = {g: {k: np.concatenate(v) for k, v in r.items()} for g, r in rollout.items()}
    for g, r in out.items():
        keep = increasing(r["t"])
        out[g] = {k: v[keep] for k, v in r.items()}
    info = {"groups": [pr.group for pr in prims if pr.index == prims[0].index] if prims else [],
            "segments": [s.label for s in segments], "errors": errors}
    if p.model == "rhythmic":  # (a discrete fit's info is as it always was)
        info["model"] = "rhythmic"
    return Primitives(prims, out, info, demo.frame_id, int(demo.start_time_ns),
                      list(demo.joint_names), p)


def _fit_groups(part: Demonstration, t: np.ndarray, groups: list[str], kw: dict[str, Any],
                p: FitParams) -> list[tuple[str, list[str], Any]]:
    out = []
    pos, ori = "position" in groups, "orientation" in groups
    try:
        if pos and ori:
            c = CartesianDMP(method=p.method, orientation_method=p.orientation_method,
                             refine=p.refine, **kw)
            c.fit(t, part.position, part.orientation)
            out.append(("pose", ["x", "y", "z"], c))
        elif pos:
            out.append(("position", ["x", "y", "z"],
                        DMP(3, method=p.method, **kw).fit(t, part.position)))
        elif ori:
            okw = {("alpha_z" if k == "alpha_y" else k): v for k, v in kw.items()}
            o = OrientationDMP(method=p.orientation_method, refine=p.refine, **okw)
            out.append(("orientation", [], o.fit(t, part.orientation)))
        if "aperture" in groups:
            ap = np.asarray(part.aperture)[:, None]
            out.append(("aperture", ["aperture"], DMP(1, method=p.method, **kw).fit(t, ap)))
        if "joints" in groups:
            J = len(part.joint_names)
            out.append(("joints", list(part.joint_names),
                        DMP(J, method=p.method, **kw).fit(t, part.joints)))
    except ValueError as exc:
        raise InputError(part.source or None, f"segment {part.segments[0].label!r}: {exc}") \
            from None
    return out


def _reproduce(group, model, part, t, dt, rollout, err) -> None:
    r = rollout.setdefault(group, {})
    t0 = float(part.t[0])
    if group == "pose":
        tt, P, Q = model.rollout(dt=dt)
        r.setdefault("position", []).append(P)
        r.setdefault("orientation", []).append(Q)
        _pose_errors(t, tt, P, Q, part, err)
    elif group == "orientation":
        tt, Q = model.rollout(dt=dt)
        r.setdefault("orientation", []).append(Q)
        _pose_errors(t, tt, None, Q, part, err)
    else:
        tt, Y = model.rollout(dt=dt)
        r.setdefault("position", []).append(Y)
        ref = {"position": part.position, "aperture": None if part.aperture is None else
               np.asarray(part.aperture)[:, None], "joints": part.joints}[group]
        Yi = np.stack([np.interp(t, tt, Y[:, j]) for j in range(Y.shape[1])], 1)
        err[f"{group}_rmse"] = float(np.sqrt(np.mean(np.sum((Yi - ref) ** 2, axis=1))))
        err[f"{group}_goal_error"] = float(np.linalg.norm(Y[-1] - ref[-1]))
    r.setdefault("t", []).append(tt + t0)


def _pose_errors(t, tt, P, Q, part, err) -> None:
    if P is not None:
        Pi = np.stack([np.interp(t, tt, P[:, j]) for j in range(3)], 1)
        e = np.linalg.norm(Pi - part.position, axis=1)
        err["position_rmse_m"] = float(np.sqrt(np.mean(e**2)))
        err["position_goal_error_m"] = float(np.linalg.norm(P[-1] - part.position[-1]))
    # orientation at the demonstration's samples: nearest rollout sample (same grid when uniform)
    k = np.clip(np.searchsorted(tt, t - 1e-9), 0, len(tt) - 1)
    a = np.degrees(angle_between(Q[k], part.orientation))
    err["orientation_rms_deg"] = float(np.sqrt(np.mean(a**2)))
    err["orientation_goal_error_deg"] = float(np.degrees(angle_between(Q[-1],
                                                                       part.orientation[-1])))
