"""``imitate fit --model promp``: one ProMP per segment and DOF group from several demonstrations.

For every segment label the demonstrations share (``_many.shared_labels``), each
demonstration's segment is one sample of the movement: a :class:`imitate.dmp.CartesianProMP`
(position and orientation, the orientation as a rotation vector in the tangent space at the
demonstrations' mean orientation) for the pose, a :class:`imitate.dmp.ProMP` for a position
alone, the aperture and the joints (Paraschos et al. 2013: per-demonstration weights by least
squares on the phase z = (t - t_0) / T_k, then their mean and covariance; ``n_basis`` Gaussians
per dimension).  The "reproduction" is the mean trajectory over the mean duration; its errors
against every demonstration (``_many.family_errors``: mean and max over them) and the share of
the demonstrated positions that lie inside the model's +-2 sigma band (``coverage_2sigma``,
about 0.95 for Gaussian demonstrations: a check that the variance is the demonstrations')
go into ``info["errors"]``.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from imitate.dmp import CartesianProMP, ProMP
from imitate.stages.demonstration import Demonstration
from imitate.stages.errors import InputError
from imitate.stages.fit import _many
from imitate.stages.fit._params import FitParams


def coverage(model: Any, parts: Sequence[Demonstration], group: str) -> float:
    """Share of the demonstrated samples within +-2 sigma of the mean (every dimension)."""
    inside = total = 0
    for q in parts:
        z = (np.asarray(q.t) - q.t[0]) / q.duration
        if group == "pose":
            m, _ = model.mean(z)
            v, _ = model.var(z)
            Y = q.position
        else:
            m, v = model.mean(z), model.var(z)
            Y = {"position": q.position, "joints": q.joints,
                 "aperture": None if q.aperture is None else np.asarray(q.aperture)[:, None]
                 }[group]
        ok = np.abs(Y - m) <= 2.0 * np.sqrt(v)
        inside += int(ok.sum())
        total += ok.size
    return inside / total


def fit_segment(parts: Sequence[Demonstration], groups: list[str], p: FitParams
                ) -> list[tuple[str, list[str], Any]]:
    """(group, dof names, fitted ProMP) for one segment's demonstrations."""
    ts = [np.asarray(q.t) - q.t[0] for q in parts]
    pos, ori = "position" in groups, "orientation" in groups
    label = parts[0].segments[0].label
    out: list[tuple[str, list[str], Any]] = []
    try:
        if pos and ori:
            out.append(("pose", ["x", "y", "z", "rx", "ry", "rz"],
                        CartesianProMP(n_basis=p.n_basis).fit(
                            ts, [q.position for q in parts], [q.orientation for q in parts])))
        elif pos:
            out.append(("position", ["x", "y", "z"], ProMP(3, p.n_basis).fit(
                ts, [q.position for q in parts])))
        elif ori:
            raise InputError(None, "--model promp: an orientation alone has no ProMP here; fit "
                             "position and orientation together (the pose)")
        if "aperture" in groups:
            out.append(("aperture", ["aperture"], ProMP(1, p.n_basis).fit(
                ts, [np.asarray(q.aperture)[:, None] for q in parts])))
        if "joints" in groups:
            names = list(parts[0].joint_names)
            out.append(("joints", names, ProMP(len(names), p.n_basis).fit(
                ts, [q.joints for q in parts])))
    except ValueError as exc:
        raise InputError(None, f"segment {label!r}: {exc}") from None
    return out


def mean_arrays(group: str, model: Any, dt: float) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """The mean trajectory over the mean duration, sampled every ``dt``."""
    n = max(3, round(model.duration_ / dt) + 1)
    z = np.linspace(0.0, 1.0, n)
    t = z * model.duration_
    if group == "pose":
        P, Q = model.mean(z)
        return t, {"position": P, "orientation": Q}
    return t, {"position": model.mean(z)}


def check(demos: Sequence[Demonstration], p: FitParams) -> None:
    """What a ProMP fit needs: >= 2 demonstrations of one family."""
    if len(demos) < 2:
        raise InputError(None, f"--model promp learns from several demonstrations: give >= 2 "
                         f"demonstration logs, got {len(demos)}")
    _many.check_family(demos)
