"""Fit one DMP per segment and DOF group to several demonstrations (the family's mean primitive).

``imitate fit A.mcap B.mcap ... -o OUT.mcap``: for every segment label all demonstrations have
(those asked for, or the first demonstration's labels that every other one has too, in its
order; a demonstration without segments is one ``movement``), the segment of each
demonstration (its first one of that label) is cut out, and ``fit_many`` of
:class:`imitate.dmp.DMP` / :class:`~imitate.dmp.OrientationDMP` / :class:`~imitate.dmp.CartesianDMP`
learns one primitive from all of them (``dmp._many``: the joint least-squares fit on normalized
time, each demonstration from its own start to its own goal; start, goal and duration the
means).  The result is an ordinary :class:`Primitives`: generalize, simulate and rollout take it
like a fit of one demonstration.

The reproduction rolls each family primitive out from its mean start; its errors are taken
against every demonstration on that demonstration's normalized time (the family's duration is
the mean, no demonstration's own), and ``info["errors"]`` holds their mean over the
demonstrations (the keys of a single fit) and their maximum (``*_max``): the family's spread
around its mean, not a fitting error.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from typing import Any

import numpy as np

from imitate.dmp import DMP, CartesianDMP, OrientationDMP
from imitate.dmp.rotations import angle_between
from imitate.stages.demonstration import Demonstration, Segment
from imitate.stages.errors import InputError, name_some
from imitate.stages.fit._params import DOF_GROUPS, FitParams


def _name(demo: Demonstration, k: int) -> str:
    return demo.source or f"demonstration {k}"


def shared_labels(demos: Sequence[Demonstration], wanted: Sequence[str]) -> list[str]:
    """The segment labels to fit: ``wanted`` (each in every demonstration), else the first
    demonstration's labels that all the others have."""
    labels = [[s.label for s in d.segments] or ["movement"] for d in demos]
    if wanted:
        for k, (d, have) in enumerate(zip(demos, labels, strict=True)):
            missing = [w for w in wanted if w not in have]
            if missing:
                raise InputError(_name(d, k), f"no segment {', '.join(map(repr, missing))} "
                                 f"(segments: {name_some(have)})")
        return list(wanted)
    common = [lab for lab in dict.fromkeys(labels[0]) if all(lab in h for h in labels[1:])]
    if not common:
        each = "; ".join(f"{_name(d, k)}: {name_some(list(dict.fromkeys(h)), limit=4)}"
                         for k, (d, h) in enumerate(zip(demos, labels, strict=True)))
        raise InputError(None, f"the demonstrations share no segment label ({each})")
    return common


def shared_groups(demos: Sequence[Demonstration], asked: Sequence[str]) -> list[str]:
    """The DOF groups all demonstrations have (or those asked for, which all must have)."""
    def present(d: Demonstration) -> set[str]:
        return {g for g, ok in (("position", d.position is not None),
                                ("orientation", d.orientation is not None),
                                ("aperture", d.aperture is not None),
                                ("joints", d.joints is not None and len(d.joint_names) > 0))
                if ok}

    have = [present(d) for d in demos]
    if asked:
        for k, (d, h) in enumerate(zip(demos, have, strict=True)):
            missing = [g for g in asked if g not in h]
            if missing:
                raise InputError(_name(d, k), f"the demonstration has no {', '.join(missing)}")
        return [g for g in DOF_GROUPS if g in asked]
    return [g for g in DOF_GROUPS if all(g in h for h in have)]


def segment_parts(demos: Sequence[Demonstration], label: str) -> list[Demonstration]:
    """Each demonstration's (first) segment ``label``, or the whole recording for ``movement``
    when it has no segments; at least 3 samples each."""
    out = []
    for k, d in enumerate(demos):
        if d.segments:
            s = next(s for s in d.segments if s.label == label)
        else:
            s = Segment(label, float(d.t[0]), float(d.t[-1]))
        part = d.slice(s.start, s.end, segments=[s])
        if part.n_samples < 3 or part.duration <= 0:
            raise InputError(_name(d, k), f"segment {label!r} has {part.n_samples} samples; "
                             "a primitive needs at least 3")
        out.append(part)
    return out


def check_family(demos: Sequence[Demonstration]) -> None:
    """Demonstrations of one family share their frame and their joint names."""
    frames = {d.frame_id for d in demos}
    if len(frames) > 1:
        raise InputError(None, f"the demonstrations are in different frames "
                         f"({', '.join(sorted(frames))}): mirror them all, or none")
    names = {tuple(d.joint_names) for d in demos if d.joints is not None}
    if len(names) > 1:
        raise InputError(None, "the demonstrations' joint names differ")


def fit_family(parts: Sequence[Demonstration], groups: list[str], kw: dict[str, Any],
               p: FitParams) -> list[tuple[str, list[str], Any]]:
    """(group, dof names, model fitted to all ``parts``) for one segment."""
    ts = [np.asarray(q.t) - q.t[0] for q in parts]
    out: list[tuple[str, list[str], Any]] = []
    pos, ori = "position" in groups, "orientation" in groups
    label = parts[0].segments[0].label
    try:
        if pos and ori:
            c = CartesianDMP(method=p.method, orientation_method=p.orientation_method,
                             refine=p.refine, **kw)
            out.append(("pose", ["x", "y", "z"], c.fit_many(
                ts, [q.position for q in parts], [q.orientation for q in parts])))
        elif pos:
            out.append(("position", ["x", "y", "z"], DMP(3, method=p.method, **kw).fit_many(
                ts, [q.position for q in parts])))
        elif ori:
            okw = {("alpha_z" if k == "alpha_y" else k): v for k, v in kw.items()}
            o = OrientationDMP(method=p.orientation_method, refine=p.refine, **okw)
            out.append(("orientation", [], o.fit_many(ts, [q.orientation for q in parts])))
        if "aperture" in groups:
            out.append(("aperture", ["aperture"], DMP(1, method=p.method, **kw).fit_many(
                ts, [np.asarray(q.aperture)[:, None] for q in parts])))
        if "joints" in groups:
            names = list(parts[0].joint_names)
            out.append(("joints", names, DMP(len(names), method=p.method, **kw).fit_many(
                ts, [q.joints for q in parts])))
    except ValueError as exc:
        raise InputError(error_source(exc, parts), f"segment {label!r}: {exc}") from None
    return out


def family_errors(group: str, tt: np.ndarray, arrays: dict[str, np.ndarray],
                  parts: Sequence[Demonstration]) -> dict[str, float]:
    """The family rollout against every demonstration, on normalized time: mean and max."""
    u = (tt - tt[0]) / (tt[-1] - tt[0])
    rows: list[dict[str, float]] = []
    for q in parts:
        v = (np.asarray(q.t) - q.t[0]) / q.duration
        e: dict[str, float] = {}
        if "position" in arrays and group in ("pose", "position"):
            P = np.column_stack([np.interp(v, u, arrays["position"][:, j]) for j in range(3)])
            d = np.linalg.norm(P - q.position, axis=1)
            e["position_rmse_m"] = float(np.sqrt(np.mean(d**2)))
            e["position_goal_error_m"] = float(np.linalg.norm(arrays["position"][-1]
                                                              - q.position[-1]))
        if "orientation" in arrays:
            k = np.clip(np.searchsorted(u, v - 1e-12), 0, u.size - 1)
            a = np.degrees(angle_between(arrays["orientation"][k], q.orientation))
            e["orientation_rms_deg"] = float(np.sqrt(np.mean(a**2)))
            e["orientation_goal_error_deg"] = float(np.degrees(angle_between(
                arrays["orientation"][-1], q.orientation[-1])))
        if group in ("aperture", "joints"):
            ref = np.asarray(q.aperture)[:, None] if group == "aperture" else q.joints
            Y = arrays["position"]
            Yi = np.column_stack([np.interp(v, u, Y[:, j]) for j in range(Y.shape[1])])
            e[f"{group}_rmse"] = float(np.sqrt(np.mean(np.sum((Yi - ref) ** 2, axis=1))))
            e[f"{group}_goal_error"] = float(np.linalg.norm(Y[-1] - ref[-1]))
        rows.append(e)
    out: dict[str, float] = {}
    for key in rows[0]:
        vals = [r[key] for r in rows]
        out[key] = float(np.mean(vals))
        out[f"{key}_max"] = float(np.max(vals))
    return out


def error_source(exc: ValueError, parts: Sequence[Demonstration]) -> str | None:
    """The demonstration an error names by index (``ts[k]``, ``Qs[k]``, ``demonstration k``)."""
    m = re.search(r"(?:\b(?:ts|Ps|Qs|Ys)\[|demonstration )(\d+)", str(exc))
    if m and int(m.group(1)) < len(parts):
        return parts[int(m.group(1))].source or None
    return None
