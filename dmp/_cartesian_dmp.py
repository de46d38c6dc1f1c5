"""Cartesian DMP: a 3-D position DMP and an orientation DMP driven by one phase.

Position follows :class:`dmp.DMP`, orientation :class:`dmp.OrientationDMP` (by default the
error-space form of Koutras & Doulgeri 2020; Ude et al. 2014 for the other formulations); both
share the formulation, ``alpha_x``, the basis, the duration ``T`` and tau, so they stay
synchronized, and with the default formulation both reach a new goal pose at ``T / tau``.
Start and goal poses may be given as a 4x4 homogeneous transform or as a pair ``(p, q)``
(``q`` a quaternion (x, y, z, w) or a 3x3 matrix).

Parameters (``get_params`` / ``from_params``): one flat dict, ``"kind": "cartesian"``, the
position keys of :mod:`dmp._dmp` (``weights`` (3, N), ``y0``/``goal``/``yd0`` (3,), ``alpha_g``,
...) plus ``"alpha_z"``, ``"beta_z"``, ``"orientation_method"``, ``"refine"``,
``"orientation_weights"`` (3, N), ``"q0"``, ``"q_goal"`` (4,) and ``"omega0"`` (3,).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np

from imitate.dmp._arguments import check_fitted, finite_vector, resolve_tau
from imitate.dmp._canonical_system import ALPHA_X_DEFAULT
from imitate.dmp._dmp import DMP, DMPState
from imitate.dmp._orientation_dmp import OrientationDMP, OrientationState, quat_arg
from imitate.dmp.rotations import matrix_from_quat, quat_continuous, quat_from_matrix


class CartesianRollout(NamedTuple):
    """An open-loop rollout: times (n,) s, positions (n, 3) m, quaternions (n, 4) (x, y, z, w),
    velocities (n, 3) m/s and angular velocities (n, 3) rad/s."""

    t: np.ndarray
    p: np.ndarray
    q: np.ndarray
    v: np.ndarray
    omega: np.ndarray


def split_pose(pose: Any, name: str) -> tuple[np.ndarray | None, np.ndarray | None]:
    """``(p, q)`` of a 4x4 transform or a ``(p, q_or_R)`` pair; ``(None, None)`` for None.

    Either part of a pair may be None (keep the demonstrated one); ``q`` is a quaternion
    (x, y, z, w) or a 3x3 rotation matrix. Anything else is a ValueError naming ``name``.
    """
    if pose is None:
        return None, None
    if isinstance(pose, (tuple, list)) and len(pose) == 2:
        p = None if pose[0] is None else finite_vector(pose[0], 3, f"{name} position")
        q = None if pose[1] is None else quat_arg(pose[1], None, f"{name} orientation")
        return p, q
    a = np.asarray(pose, dtype=float)
    if a.shape != (4, 4):
        raise ValueError(f"{name} must be a 4x4 transform or (p, q), got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} contains NaN or inf")
    return a[:3, 3].copy(), quat_arg(a[:3, :3], None, f"{name} rotation")


def split_via(via: Any) -> tuple[list | None, list | None]:
    """Via-poses ``[(t, pose)]`` -> via-positions ``[(t, p)]`` and via-orientations
    ``[(t, q)]`` (``pose`` as in :func:`split_pose`; a part given as None is left free)."""
    if via is None:
        return None, None
    if isinstance(via, (str, bytes)) or not isinstance(via, Sequence):
        raise ValueError(f"via must be a sequence of (t, pose) pairs, got {type(via).__name__}")
    ps, qs = [], []
    for i, item in enumerate(via):
        if not (isinstance(item, (tuple, list)) and len(item) == 2):
            raise ValueError(f"via[{i}] must be a pair (t, pose), got {item!r}")
        p, q = split_pose(item[1], f"via[{i}]")
        if p is None and q is None:
            raise ValueError(f"via[{i}] gives neither a position nor an orientation")
        if p is not None:
            ps.append((item[0], p))
        if q is not None:
            qs.append((item[0], q))
    return ps or None, qs or None


def transforms(P: np.ndarray, Q: np.ndarray) -> np.ndarray:
    """Homogeneous transforms (n, 4, 4) from positions (n, 3) and quaternions (n, 4)."""
    n = P.shape[0]
    H = np.zeros((n, 4, 4))
    H[:, :3, :3] = matrix_from_quat(Q)
    H[:, :3, 3] = P
    H[:, 3, 3] = 1.0
    return H


@dataclass
class CartesianState:
    """Closed-loop state of a :class:`CartesianDMP`."""

    position: DMPState
    orientation: OrientationState


class CartesianDMP:
    """Position + orientation DMP on one phase. Keyword arguments as :class:`dmp.DMP`.

    Notes
    -----
    A :class:`dmp.DMP` in three dimensions for the position (Ijspeert et al. 2013) and an
    :class:`dmp.OrientationDMP` for the orientation (the error space of Koutras & Doulgeri 2020
    for ``"gated"``, Ude et al. 2014 otherwise), driven by the same phase
    ``x = exp(-alpha_x tau t / T)``, so both end together at ``T / tau``. The papers, with their
    DOIs, are listed under those two classes.
    """

    def __init__(
        self,
        n_basis: int = 50,
        formulation: str = "gated",
        alpha_y: float = 25.0,
        beta_y: float | None = None,
        alpha_z: float | None = None,
        beta_z: float | None = None,
        alpha_x: float = ALPHA_X_DEFAULT,
        width_rule: str = "overlap",
        overlap: float = 0.5,
        method: str = "trajectory",
        orientation_method: str = "trajectory",
        regularization: float = 1e-10,
        derivative_window: int = 7,
        derivative_order: int = 3,
        refine: int = 1,
        alpha_g: float | None = None,
    ) -> None:
        self.position = DMP(
            3, n_basis, formulation, alpha_y, beta_y, alpha_x, width_rule, overlap, method,
            regularization, derivative_window, derivative_order, alpha_g,
        )
        self.orientation = OrientationDMP(
            n_basis, formulation, alpha_y if alpha_z is None else alpha_z, beta_z, alpha_x,
            width_rule, overlap, orientation_method, regularization, derivative_window,
            derivative_order, refine, alpha_g,
        )

    @property
    def duration(self) -> float:
        """Demonstrated duration T (s)."""
        return self.position.duration

    @property
    def n_basis(self) -> int:
        return self.position.n_basis

    @property
    def formulation(self) -> str:
        return self.position.formulation

    @property
    def fitted(self) -> bool:
        """Both parts fitted (or built from parameters)."""
        return self.position.fitted and self.orientation.fitted

    def fit(self, t: np.ndarray, P: np.ndarray, Q: np.ndarray) -> CartesianDMP:
        """Learn from times ``t`` (T,), positions ``P`` (T, 3), quaternions ``Q`` (T, 4) xyzw."""
        self.position.fit(t, P)
        self.orientation.fit(t, Q)
        return self

    def fit_many(self, ts: Sequence[np.ndarray], Ps: Sequence[np.ndarray],
                 Qs: Sequence[np.ndarray]) -> CartesianDMP:
        """Learn one pose DMP from several demonstrations: :meth:`DMP.fit_many` for the position
        and :meth:`OrientationDMP.fit_many` for the orientation (both on the mean duration)."""
        self.position.fit_many(ts, Ps)
        self.orientation.fit_many(ts, Qs)
        return self

    def rollout(
        self,
        dt: float = 0.001,
        start: Any = None,
        goal: Any = None,
        tau: float | None = None,
        duration: float | None = None,
        start_velocity: tuple[np.ndarray, np.ndarray] | None = None,
        form: str = "quaternion",
        extra_time: float = 0.0,
        settle: float | None = None,
        settle_angle: float | None = None,
        via: Sequence[tuple[float, Any]] | None = None,
        final_velocity: np.ndarray | None = None,
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Open-loop rollout: ``t (n,), P (n, 3), Q (n, 4)``.

        Parameters
        ----------
        dt : float
            Sample interval (s).
        start, goal : 4x4 transform or (p, q), optional
            New start / goal pose; either part of a pair may be None (keep the demonstrated
            one); ``q`` a quaternion (x, y, z, w) or a 3x3 rotation matrix.
        tau, duration : float, optional
            Temporal scaling or the movement's duration in s (not both; default tau = 1).
        start_velocity : (v, omega), optional
            Start velocity (m/s) and angular velocity (rad/s).
        form : {"quaternion", "matrix"}
            Map the orientation by the quaternion or the rotation-matrix exponential (the
            seed's form); Q is returned as quaternions either way.
        extra_time : float
            Seconds to continue past ``T / tau``.
        settle, settle_angle : float, optional
            Continue past ``T / tau`` until the position stays within ``settle`` (m) and the
            orientation within ``settle_angle`` (rad) of the goal (either alone if only one is
            given), for at most ``10 T / tau`` more.
        via : sequence of (t, pose), optional
            Via-poses the rollout passes at ``t`` s from its start (``0 < t < T / tau``): a 4x4
            transform or ``(p, q)`` with either part None (a via-position or a
            via-orientation only). See :meth:`DMP.rollout` and :meth:`OrientationDMP.rollout`.
        final_velocity : ndarray, shape (3,), optional
            Linear velocity (m/s) at ``T / tau``, kept past it (:meth:`DMP.rollout`); the
            orientation comes to rest at its goal.
        """
        r = self.rollout_with_velocity(dt, start, goal, tau, duration, start_velocity, form,
                                       extra_time, settle, settle_angle, via, final_velocity)
        return r.t, r.p, r.q

    def rollout_with_velocity(
        self,
        dt: float = 0.001,
        start: Any = None,
        goal: Any = None,
        tau: float | None = None,
        duration: float | None = None,
        start_velocity: tuple[np.ndarray, np.ndarray] | None = None,
        form: str = "quaternion",
        extra_time: float = 0.0,
        settle: float | None = None,
        settle_angle: float | None = None,
        via: Sequence[tuple[float, Any]] | None = None,
        final_velocity: np.ndarray | None = None,
    ) -> CartesianRollout:
        """:meth:`rollout` with the velocities: ``(t, p, q, v, omega)``."""
        check_fitted(self)
        p0, q0 = split_pose(start, "start")
        pg, qg = split_pose(goal, "goal")
        v0, w0 = (None, None) if start_velocity is None else start_velocity
        via_p, via_q = split_via(via)
        pr = self.position.rollout_with_velocity(dt, p0, pg, tau, duration, v0, extra_time,
                                                 settle, via_p, final_velocity)
        orr = self.orientation.rollout_with_velocity(dt, q0, qg, tau, duration, w0, form,
                                                     extra_time, settle_angle, via_q)
        n = max(len(pr.t), len(orr.t))
        if len(pr.t) != len(orr.t):  # the part that settled first runs on to the other's end
            movement = self.duration / resolve_tau(tau, duration, self.duration)
            extra = max((n - 1) * dt - movement, 0.0)
            if len(pr.t) < n:
                pr = self.position.rollout_with_velocity(dt, p0, pg, tau, duration, v0, extra,
                                                         None, via_p, final_velocity)
            else:
                orr = self.orientation.rollout_with_velocity(dt, q0, qg, tau, duration, w0,
                                                             form, extra, None, via_q)
            pr = type(pr)(*(a[:n] for a in pr))
            orr = type(orr)(*(a[:n] for a in orr))
        Q = orr.q
        if form == "matrix":
            Q = quat_continuous(quat_from_matrix(Q))
        return CartesianRollout(pr.t, pr.y, Q, pr.yd, orr.omega)

    def rollout_transforms(
        self, dt: float = 0.001, start: Any = None, goal: Any = None, tau: float | None = None,
        duration: float | None = None,
    ) -> tuple[np.ndarray, np.ndarray]:
        """``t (n,)`` and 4x4 homogeneous transforms ``(n, 4, 4)`` (the seed's output form)."""
        t, P, Q = self.rollout(dt, start, goal, tau, duration)
        return t, transforms(P, Q)

    def initial_state(
        self, start: Any = None, goal: Any = None,
        start_velocity: tuple[np.ndarray, np.ndarray] | None = None,
    ) -> CartesianState:
        """State at ``s = 0`` for :meth:`step` (arguments as in :meth:`rollout`)."""
        check_fitted(self)
        p0, q0 = split_pose(start, "start")
        pg, qg = split_pose(goal, "goal")
        v0, w0 = (None, None) if start_velocity is None else start_velocity
        return CartesianState(
            self.position.initial_state(p0, pg, v0), self.orientation.initial_state(q0, qg, w0)
        )

    def step(
        self, state: CartesianState, dt: float, tau: float = 1.0,
        coupling: tuple[np.ndarray | None, np.ndarray | None] | None = None,
    ) -> CartesianState:
        """One closed-loop step; ``coupling = (linear acc, angular acc)``, either may be None."""
        cp, co = (None, None) if coupling is None else coupling
        return CartesianState(
            self.position.step(state.position, dt, tau, cp),
            self.orientation.step(state.orientation, dt, tau, co),
        )

    def get_params(self) -> dict[str, Any]:
        """Flat plain-dict parameters (module docstring)."""
        p = self.position.get_params()
        o = self.orientation.get_params()
        p.update(
            kind="cartesian",
            alpha_z=o["alpha_z"],
            beta_z=o["beta_z"],
            orientation_method=o["method"],
            refine=o["refine"],
            orientation_weights=o["weights"],
            q0=o["q0"],
            q_goal=o["goal"],
            omega0=o["omega0"],
        )
        return p

    @classmethod
    def from_params(cls, p: dict[str, Any]) -> CartesianDMP:
        """Inverse of :meth:`get_params`."""
        if p.get("kind") != "cartesian":
            raise ValueError(f"not a Cartesian DMP: kind {p.get('kind')!r}")
        c = cls.__new__(cls)
        pos = {k: v for k, v in p.items() if k not in ("orientation_weights", "q0", "q_goal")}
        pos["kind"] = "position"
        c.position = DMP.from_params(pos)
        ori = {
            "kind": "orientation",
            "formulation": p["formulation"],
            "n_basis": p["n_basis"],
            "alpha_z": p["alpha_z"],
            "beta_z": p["beta_z"],
            "alpha_x": p["alpha_x"],
            "width_rule": p.get("width_rule", "overlap"),
            "overlap": p.get("overlap", 0.5),
            "method": p.get("orientation_method") or "trajectory",
            "regularization": p.get("regularization", 1e-10),
            "refine": int(p.get("refine", 1)),
            "weights": p["orientation_weights"],
            "q0": p["q0"],
            "goal": p["q_goal"],
            "omega0": p.get("omega0", np.zeros(3)),
            "duration": p["duration"],
            "alpha_g": p.get("alpha_g"),
        }
        for k in ("centers", "widths"):
            if k in p:
                ori[k] = p[k]
        c.orientation = OrientationDMP.from_params(ori)
        return c
