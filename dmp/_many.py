"""One DMP from several demonstrations: the family's mean primitive.

For the gated and Hoffmann formulations the rollout of a DMP on a normalized time grid is linear
in its parameters,

    y_k(s) = e_00(s) y0_k + e_01(s) v0_k + K r_1(s) g_k - K r_x(s) (g_k - y0_k) + K M(s) w

(``dmp._weights``: the responses of the exactly discretized system to the start, the start
velocity, the goal, the gate and each basis function), and the forcing term's scale K does not
depend on the start or the goal.  So the weights that best fit N demonstrations jointly, each
started from its own start towards its own goal,

    w* = argmin_w  sum_k sum_s |y_k(s; w) - Y_k(s)|^2

over one normalized grid s shared by all demonstrations (each is resampled to the largest
sample count first: cubic spline, quaternions by slerp) are the mean of the weights fitted to
each demonstration alone, w* = 1/N sum_k w_k: the normal equations of the joint problem are the
sum of the single ones, which share M^T M (on different grids each would have its own M, and the
mean would only approximate the joint fit).  (The end-point
constraint of the single fits is linear too, and the mean of the constrained solutions is the
solution under the mean constraint.)  Start, goal, start velocity and duration are the
demonstrations' means (orientations: the chordal L2 mean of the start and of the goal
quaternions, :meth:`scipy.spatial.transform.Rotation.mean`); the per-demonstration weights are
kept (``demo_weights_``, not written to a log) so their spread is at hand.  For
``ijspeert2013`` the forcing is scaled by ``(g - y0)``, different in every demonstration, and
the mean of the weights is only an approximation of the joint fit (stated, not hidden).

This is the "mean of per-demonstration weights" family model of ProMPs (Paraschos et al. 2013)
restricted to its mean, inside a DMP: it rolls out, generalizes and simulates like any DMP.
"""

from __future__ import annotations

import copy
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np


def _demos(ts: Sequence[Any], arrays: Sequence[Sequence[Any]], names: Sequence[str]
           ) -> list[tuple[np.ndarray, ...]]:
    if isinstance(ts, np.ndarray) and ts.ndim == 1:
        raise ValueError("ts must be a sequence of time arrays, one per demonstration "
                         "(for one demonstration use fit)")
    n = len(ts)
    if n < 2:
        raise ValueError(f"ts: fit_many needs >= 2 demonstrations, got {n}")
    for name, a in zip(names, arrays, strict=True):
        if len(a) != n:
            raise ValueError(f"{name}: {len(a)} demonstrations for {n} time arrays")
    return [(np.asarray(t, float), *(np.asarray(a[k], float) for a in arrays))
            for k, t in enumerate(ts)]


def _common_grid(demo: tuple[np.ndarray, ...], n: int, quaternion: Sequence[bool]
                 ) -> tuple[np.ndarray, ...]:
    """One demonstration resampled to n uniform samples over its own time span (cubic spline;
    quaternions by slerp), so every demonstration has the same normalized grid."""
    from scipy.interpolate import CubicSpline

    from imitate.dmp.rotations import quat_continuous, quat_normalize, slerp

    t = demo[0]
    if t.size == n and np.allclose(np.diff(t), (t[-1] - t[0]) / (n - 1), rtol=1e-9, atol=0):
        return demo
    if t.ndim != 1 or t.size < 2 or not np.all(np.diff(t) > 0):
        return demo  # the model's fit names what is wrong
    tn = np.linspace(t[0], t[-1], n)
    out = [tn]
    for a, q in zip(demo[1:], quaternion, strict=True):
        if a.ndim < 1 or a.shape[0] != t.size or not np.all(np.isfinite(a)):
            return demo
        out.append(slerp(t, quat_continuous(quat_normalize(a)), tn) if q
                   else CubicSpline(t, a, axis=0)(tn))
    return tuple(out)


def fit_each(model: Any, ts: Sequence[Any], arrays: Sequence[Sequence[Any]],
             names: Sequence[str], quaternion: Sequence[bool] | None = None) -> list[Any]:
    """A copy of ``model`` fitted to each demonstration, all resampled to one normalized grid
    (the largest sample count: the joint fit's equivalence needs the same design for all);
    ValueErrors name the demonstration."""
    demos = _demos(ts, arrays, names)
    quats = list(quaternion) if quaternion is not None else [False] * len(arrays)
    n = max(d[0].size for d in demos)
    out = []
    for k, demo in enumerate(demos):
        m = copy.deepcopy(model)
        try:
            m.fit(*_common_grid(demo, n, quats))
        except ValueError as exc:
            raise ValueError(f"demonstration {k}: {exc}") from None
        out.append(m)
    return out


def mean_quaternion(Q: np.ndarray) -> np.ndarray:
    """Chordal L2 mean (x, y, z, w) of unit quaternions (N, 4), sign-aligned to the first."""
    from scipy.spatial.transform import Rotation

    q = Rotation.from_quat(np.asarray(Q, float)).mean().as_quat()
    return -q if float(np.dot(q, Q[0])) < 0 else q


def combine(fitted: Sequence[Any], arrays: dict[str, Callable[[np.ndarray], np.ndarray]]
            ) -> dict[str, np.ndarray]:
    """Means of the named attributes over the fitted models (``arrays``: attribute -> reducer
    of the stacked values)."""
    return {k: f(np.stack([np.asarray(getattr(m, k), float) for m in fitted]))
            for k, f in arrays.items()}


def mean0(a: np.ndarray) -> np.ndarray:
    """Mean over the first axis."""
    return a.mean(axis=0)
