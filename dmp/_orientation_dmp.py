"""Orientation DMP: error-space (default, Koutras & Doulgeri 2020) and Ude et al. 2014 forms.

``formulation="gated"`` (default): the linear DMP on the error rotation ``e = log(R_g R^T)`` of
``dmp._orientation_gated`` -- the position DMP's equations, goal attainment by construction and
trajectory-level fit, with ``q = exp(-e) * q_g``.

``"hoffmann2009"`` and ``"ijspeert2013"`` (kept for comparison): Ude, Nemec, Petric & Morimoto
2014, with the angular velocity as the state (normalized time ``s = tau t / T``, ``' = d/ds``;
``eta`` the angular velocity in the fixed frame, in rad per unit ``s``)::

    eta' = alpha_z (beta_z e - eta) + f_0(x),      e = log(R_g R^T)  (= 2 log(q_g * conj(q)))
    R'   = [eta]x R                               (q' = 1/2 eta * q)
    "ijspeert2013" (the seed, Ude 2014):  f_0 = D_0 (sum psi w / sum psi) x,
                                         D_0 = diag(log(R_g R_0^T))
    "hoffmann2009":                      f_0 = -K e_0 x + K (sum psi w / sum psi) x,
                                         e_0 = log(R_g R_0^T), K = alpha_z beta_z

The seed's ``D_0`` scaling has the same defect as ``(g - y0)``: a rotation whose start and
goal agree about an axis (or, as in drinking, overall) cannot be represented; Hoffmann's gate
misses a new goal rotation by 2.5 % of the change at T (``dmp._gate``).

Integration of the Ude forms: in the tangent space of the goal (``dmp._so3_tangent``): the error
rotation obeys ``e' = -J_r(e)^-1 eta`` next to ``eta' = ...``, stepped by Heun's method with plain
floats; the rotation is recovered afterwards as ``R = exp(-[e]x) R_g`` (``q = exp(-e) * q_g``), on
SO(3) / S^3 to rounding. The rollout integrates on a fixed grid of ``H_MAX = 1/500`` of the
movement and samples it at the output times by cubic Hermite interpolation; the closed-loop
:meth:`OrientationDMP.step` splits a ``dt`` longer than ``H_MAX`` into equal substeps. Global
error O(H^2). Fitting: the forcing term from local-polynomial derivatives of the
(sign-continuous) quaternions, then ``refine`` Gauss-Newton passes against the demonstrated
rotations (:meth:`OrientationDMP._refine`).
The matrix form (``form="matrix"``, the seed's) and the quaternion form (``"quaternion"``, the
default) are the same ``e`` trajectory mapped by the matrix and the quaternion exponential.
``log`` never uses ``arccos`` (``dmp.rotations``). Demonstrations are made sign-continuous first, so
sign-flipped quaternions give the same model.

Parameters (``get_params`` / ``from_params``): ``"kind": "orientation"``, ``"formulation"``,
``"n_basis"``, ``"alpha_z"``, ``"beta_z"``, ``"alpha_x"``, ``"alpha_g"``, ``"width_rule"``,
``"overlap"``, ``"method"`` ("trajectory" | "ridge" | "lwr"), ``"regularization"``,
``"refine"`` (int, Gauss-Newton passes of the Ude forms' trajectory fit), ``"centers"`` (N,),
``"widths"`` (N,), ``"weights"`` (3, N), ``"q0"`` (4,) and ``"goal"`` (4,) quaternions
(x, y, z, w; their relative sign is the demonstrated turn's branch), ``"omega0"`` (3,) start
angular velocity (rad/s), ``"duration"`` T (s).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np

from imitate.dmp import _many
from imitate.dmp import _orientation_gated as gated
from imitate.dmp import _orientation_ude as ude
from imitate.dmp._arguments import (
    check_dt,
    check_fitted,
    finite_vector,
    non_negative,
    param_array,
    positive,
    resolve_tau,
    rollout_samples,
    settle_index,
)
from imitate.dmp._canonical_system import ALPHA_X_DEFAULT
from imitate.dmp._dmp import DMP, METHODS
from imitate.dmp._gate import FORMULATIONS, blend
from imitate.dmp._goal_filter import filter_quat_goal
from imitate.dmp._so3_tangent import angular_velocity
from imitate.dmp.rotations import (
    angle_between,
    matrix_from_quat,
    quat_canonical,
    quat_continuous,
    quat_from_matrix,
    quat_normalize,
    rotvec_branch,
    so3_exp,
)

#: the Ude forms' internal step (re-exported for the tests)
H_MAX = ude.H_MAX


class OrientationRollout(NamedTuple):
    """An open-loop rollout: times (n,) s, quaternions (n, 4) (x, y, z, w) -- or rotation
    matrices (n, 3, 3) for ``form="matrix"`` -- and angular velocities (n, 3) rad/s."""

    t: np.ndarray
    q: np.ndarray
    omega: np.ndarray


@dataclass
class OrientationState:
    """Closed-loop state: normalized time, quaternion (x, y, z, w), angular velocity (rad/s),
    the start the goal-shift term refers to, the goal, and the filtered goal followed."""

    s: float
    q: np.ndarray
    omega: np.ndarray
    q0: np.ndarray
    goal: np.ndarray
    goal_filtered: np.ndarray


def quat_arg(q: Any, default: np.ndarray | None, name: str) -> np.ndarray:
    """A quaternion (x, y, z, w) or 3x3 matrix argument as a unit quaternion (``w >= 0``)."""
    if q is None:
        if default is None:
            raise ValueError(f"{name} is required")
        return default.copy()
    a = np.asarray(q, dtype=float)
    if a.shape == (3, 3):
        if not np.all(np.isfinite(a)):
            raise ValueError(f"{name} contains NaN or inf")
        if np.abs(a @ a.T - np.eye(3)).max() > 1e-6 or np.linalg.det(a) < 0:
            raise ValueError(f"{name} is not a rotation matrix")
        return quat_from_matrix(a)
    if a.shape != (4,):
        raise ValueError(f"{name} must be a quaternion (x, y, z, w) or a 3x3 matrix, got "
                         f"shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} contains NaN or inf: {a.tolist()}")
    if not np.linalg.norm(a) > 1e-9:
        raise ValueError(f"{name} is a zero quaternion")
    return quat_canonical(quat_normalize(a))


class OrientationDMP:
    """Orientation DMP on one phase (unit quaternions, ROS order x, y, z, w).

    Parameters as :class:`dmp.DMP`, with ``alpha_z``/``beta_z`` the gains. ``method="trajectory"``
    fits against the demonstrated rotations: the error-space trajectory-level least squares for
    "gated"; for the Ude forms the ridge estimate followed by ``refine`` Gauss-Newton passes
    (``refine`` applies there only).

    Notes
    -----
    ``"gated"`` (default) is the error-space DMP of [2]_: with ``e = log(q_g * conj(q))`` (the
    rotation vector from the current orientation to the goal)::

        e'' = -K e - D e' + K e0 gamma(s) + K f(x),    eta = -J_r(e) e',    q = exp(-e) * q_g

    (``' = d/ds``, ``eta`` the angular velocity per unit ``s``): the position DMP of
    :class:`dmp.DMP` with goal 0, so a new start or goal orientation only changes ``e0`` and the
    rotation reaches the goal at ``T / tau`` with no angular velocity left. ``"hoffmann2009"``
    and ``"ijspeert2013"`` integrate the angular velocity of [1]_,
    ``eta' = alpha_z (beta_z e - eta) + f_0(x)`` with ``f_0 = -K e0 x + K f(x)`` and the seed's
    ``f_0 = diag(e0) f(x)``.

    References
    ----------
    .. [1] Ude, A., Nemec, B., Petric, T., Morimoto, J. (2014). Orientation in Cartesian space
       dynamic movement primitives. *ICRA 2014*, 2997-3004.
       <https://doi.org/10.1109/ICRA.2014.6907291>
    .. [2] Koutras, L., Doulgeri, Z. (2020). A correct formulation for the orientation dynamic
       movement primitives for robot control in the Cartesian space. *Conference on Robot
       Learning (CoRL 2019)*, PMLR 100, 293-302 (no DOI).
       <https://proceedings.mlr.press/v100/koutras20a.html>
    """

    def __init__(
        self,
        n_basis: int = 50,
        formulation: str = "gated",
        alpha_z: float = 25.0,
        beta_z: float | None = None,
        alpha_x: float = ALPHA_X_DEFAULT,
        width_rule: str = "overlap",
        overlap: float = 0.5,
        method: str = "trajectory",
        regularization: float = 1e-10,
        derivative_window: int = 7,
        derivative_order: int = 3,
        refine: int = 1,
        alpha_g: float | None = None,
    ) -> None:
        if formulation not in FORMULATIONS:
            raise ValueError(f"formulation must be one of {FORMULATIONS}, got {formulation!r}")
        if method not in METHODS:
            raise ValueError(f"orientation method must be one of {METHODS}, got {method!r}")
        if int(refine) < 0:
            raise ValueError(f"refine must be >= 0, got {refine}")
        lin_method = method if formulation == "gated" else method.replace("trajectory", "ridge")
        self._lin = DMP(
            3, n_basis, formulation, alpha_z, beta_z, alpha_x, width_rule, overlap, lin_method,
            regularization, derivative_window, derivative_order, alpha_g,
        )
        if formulation != "gated":
            self._traj = DMP(3, n_basis, formulation, alpha_z, beta_z, alpha_x, width_rule,
                             overlap, "trajectory", regularization)
        self.refine = int(refine)
        self.n_basis = self._lin.n_basis
        self.formulation = formulation
        self.alpha_z, self.beta_z, self.alpha_x = self._lin.alpha_y, self._lin.beta_y, alpha_x
        self.alpha_g = self._lin.alpha_g
        self.width_rule, self.overlap = width_rule, float(overlap)
        self.method, self.regularization = method, float(regularization)
        self.centers, self.widths = self._lin.centers, self._lin.widths
        self.weights = np.zeros((3, self.n_basis))
        self.q0 = np.array([0.0, 0.0, 0.0, 1.0])
        self.goal = np.array([0.0, 0.0, 0.0, 1.0])
        self.omega0 = np.zeros(3)
        self.duration = 1.0
        self.fitted = False

    @property
    def K(self) -> float:
        """Stiffness ``alpha_z beta_z``."""
        return self.alpha_z * self.beta_z

    def _sync(self) -> None:
        """Hand this model's parameters to the error-space DMP (``formulation="gated"``)."""
        lin = self._lin
        lin.centers, lin.widths, lin.weights = self.centers, self.widths, self.weights
        lin.duration, lin.fitted = self.duration, self.fitted
        lin.y0 = gated.error_of(self.goal, self.q0)
        lin.goal = np.zeros(3)
        lin.yd0 = gated.error_rate_of(lin.y0, self.omega0)

    def fit(self, t: np.ndarray, Q: np.ndarray) -> OrientationDMP:
        """Learn from sample times ``t`` (T,) and quaternions ``Q`` (T, 4) (x, y, z, w).

        Returns
        -------
        self
        """
        t = np.asarray(t, dtype=float)
        Q = np.asarray(Q, dtype=float)
        if Q.ndim != 2 or Q.shape != (t.size, 4):
            raise ValueError(f"expected Q ({t.size}, 4), got {Q.shape}")
        self._lin._check_demo(t, Q[:, :3])
        if not np.all(np.isfinite(Q)):
            raise ValueError("demonstration contains NaN or inf")
        Q = quat_continuous(quat_normalize(Q))
        self.__dict__.pop("demo_weights_", None)  # a fit of one demonstration has no family
        if self.formulation != "gated":
            ude.fit(self, t, Q)
            return self
        lin = self._lin
        lin.centers, lin.widths = self.centers, self.widths
        _, self.omega0 = gated.fit(lin, t, Q)
        self.weights = lin.weights
        self.q0, self.goal = Q[0].copy(), Q[-1].copy()
        self.duration = lin.duration
        self.fitted = True
        return self

    def fit_many(self, ts: Sequence[np.ndarray], Qs: Sequence[np.ndarray]) -> OrientationDMP:
        """Learn one orientation DMP from several demonstrations (the family's mean primitive).

        Weights, start angular velocity and duration are the means of the single fits; start
        and goal the chordal L2 means of the demonstrated start and goal quaternions
        (``dmp._many``; for ``"gated"`` the weights live in the goal-relative error space
        ``log(q_g conj(q))``, where the forcing scale does not depend on start or goal, so
        their mean is the joint fit). ``demo_weights_`` (N, 3, n_basis): the single fits'.
        """
        fitted = _many.fit_each(self, ts, [Qs], ["Qs"], quaternion=[True])
        m = _many.combine(fitted, {"weights": _many.mean0, "omega0": _many.mean0,
                                   "duration": _many.mean0, "q0": _many.mean_quaternion,
                                   "goal": _many.mean_quaternion})
        self.weights, self.omega0 = m["weights"], m["omega0"]
        self.q0, self.goal = m["q0"], m["goal"]
        self.duration = float(m["duration"])
        self.demo_weights_ = np.stack([f.weights for f in fitted])
        self.fitted = True
        if self.formulation == "gated":
            self._sync()
        return self

    def rollout(
        self,
        dt: float = 0.001,
        start: Any = None,
        goal: Any = None,
        tau: float | None = None,
        duration: float | None = None,
        start_velocity: np.ndarray | None = None,
        form: str = "quaternion",
        extra_time: float = 0.0,
        settle: float | None = None,
        via: Sequence[tuple[float, Any]] | None = None,
    ) -> tuple[np.ndarray, np.ndarray]:
        """Open-loop rollout on ``t_k = k dt`` over ``[0, T / tau]``: ``t (n,), Q (n, 4)``.

        Parameters
        ----------
        dt : float
            Sample interval (s).
        start, goal : quaternion (x, y, z, w) or 3x3 matrix, optional
            New start / goal orientation (default: the demonstrated ones).
        tau, duration : float, optional
            Temporal scaling or the movement's duration in s (not both; default tau = 1).
        start_velocity : ndarray (3,), optional
            Start angular velocity (rad/s); default the demonstrated one played at tau.
        form : {"quaternion", "matrix"}
            Return quaternions (n, 4) or rotation matrices (n, 3, 3) (the seed's form).
        extra_time : float
            Seconds to continue past ``T / tau``.
        settle : float, optional
            Continue past ``T / tau`` until the angle to the goal stays within ``settle`` (rad),
            for at most ``10 T / tau`` more.
        via : sequence of (t, orientation), optional
            Via-orientations (quaternion (x, y, z, w) or 3x3 matrix) the rollout passes at ``t``
            s from its start (``0 < t < T / tau``); formulation "gated" only: the via-points
            of its error-space DMP, ``e_v = log(q_g * conj(q_v))`` (``dmp._via_points``).
        """
        r = self.rollout_with_velocity(dt, start, goal, tau, duration, start_velocity, form,
                                       extra_time, settle, via)
        return r.t, r.q

    def rollout_with_velocity(
        self,
        dt: float = 0.001,
        start: Any = None,
        goal: Any = None,
        tau: float | None = None,
        duration: float | None = None,
        start_velocity: np.ndarray | None = None,
        form: str = "quaternion",
        extra_time: float = 0.0,
        settle: float | None = None,
        via: Sequence[tuple[float, Any]] | None = None,
    ) -> OrientationRollout:
        """:meth:`rollout` with the angular velocities: ``(t, q, omega)``."""
        check_fitted(self)
        check_dt(dt)
        if form not in ("quaternion", "matrix"):
            raise ValueError(f"form must be 'quaternion' or 'matrix', got {form!r}")
        tau = resolve_tau(tau, duration, self.duration)
        extra_time = non_negative(extra_time, "extra_time")
        q0 = quat_arg(start, self.q0, "start")
        qg = quat_arg(goal, self.goal, "goal")
        if start is None and goal is None:  # the demonstrated pair keeps its branch
            q0, qg = self.q0, self.goal
        k = tau / self.duration
        omega0 = self.omega0 * tau if start_velocity is None else finite_vector(
            start_velocity, 3, "start_velocity")
        if via is not None and self.formulation != "gated":
            raise ValueError(f"orientation via-points need formulation='gated', not "
                             f"{self.formulation!r}")
        if self.formulation == "gated":
            self._sync()
            t, e, ed, Q = gated.rollout(self._lin, q0, qg, omega0, dt, tau, extra_time, settle,
                                        self._via_errors(via, q0, qg, tau))
            W = angular_velocity(e, ed)
        else:
            n, first = rollout_samples(self.duration / tau, dt, extra_time, settle)
            t = np.arange(n) * dt
            e, E = ude.rollout(self, q0, qg, omega0 / k, t * k)
            W = E * k
            Q = gated.quat_from_error(e, qg)
            if settle is not None:
                m = settle_index(angle_between(Q, qg), settle, first) + 1
                t, e, Q, W = t[:m], e[:m], Q[:m], W[:m]
        if form == "matrix":
            return OrientationRollout(t, so3_exp(-e) @ matrix_from_quat(qg), W)
        return OrientationRollout(t, Q, W)

    def _via_errors(self, via: Any, q0: np.ndarray, qg: np.ndarray, tau: float
                    ) -> list[tuple[float, np.ndarray]] | None:
        """Via-orientations as via-points of the error-space DMP: ``(t, log(q_g * conj(q_v)))``
        on the branch nearer the nominal error ``e0 (1 - r(s))`` at that time."""
        if via is None:
            return None
        if isinstance(via, (str, bytes)) or not isinstance(via, Sequence):
            raise ValueError(f"via must be a sequence of (t, orientation) pairs, got "
                             f"{type(via).__name__}")
        e0 = gated.start_error(self._lin, q0, qg)
        out = []
        for i, item in enumerate(via):
            if not (isinstance(item, (tuple, list)) and len(item) == 2):
                raise ValueError(f"via[{i}] must be a pair (t, orientation), got {item!r}")
            qv = quat_arg(item[1], None, f"via[{i}] orientation")
            try:
                s_v = float(item[0]) * tau / self.duration
            except (TypeError, ValueError):
                raise ValueError(f"via[{i}] time must be a number (s), got {item[0]!r}") from None
            ref = e0 * (1.0 - float(blend(s_v)))
            out.append((item[0], rotvec_branch(gated.error_of(qg, qv), ref)))
        return out

    # -- closed loop -----------------------------------------------------------------------
    def initial_state(self, start: Any = None, goal: Any = None,
                      start_velocity: np.ndarray | None = None) -> OrientationState:
        """State at ``s = 0`` for :meth:`step` (defaults as in :meth:`rollout`, at tau = 1)."""
        check_fitted(self)
        q0 = quat_arg(start, self.q0, "start")
        qg = quat_arg(goal, self.goal, "goal")
        if start is None and goal is None:
            q0, qg = self.q0.copy(), self.goal.copy()
        w = self.omega0.copy() if start_velocity is None else finite_vector(
            start_velocity, 3, "start_velocity")
        return OrientationState(0.0, q0.copy(), w, q0, qg, qg.copy())

    def step(
        self, state: OrientationState, dt: float, tau: float = 1.0,
        coupling: np.ndarray | None = None,
    ) -> OrientationState:
        """Advance by ``dt`` s from a (possibly measured) ``state.q``, ``state.omega``.

        ``coupling``: angular acceleration (rad/s^2) added to the system and held over the
        step. ``state.goal`` may change between steps: the system follows the filtered goal
        (``dmp._goal_filter``), which moves by the exact slerp over the step.
        """
        check_fitted(self)
        check_dt(dt)
        positive(tau, "tau")
        goal = quat_arg(state.goal, None, "state.goal")
        if coupling is not None:
            coupling = finite_vector(coupling, 3, "coupling")
        k = tau / self.duration
        h = dt * k
        gf = state.goal_filtered
        if self.formulation == "gated":
            self._sync()
            q, w = gated.step(self._lin, state.s, state.q, state.omega, state.q0, gf, dt, tau,
                              coupling)
        else:
            q, w = ude.step(self, state.s, state.q, state.omega, state.q0, gf, h, k, coupling)
        gf_next = filter_quat_goal(gf, goal, h, self.alpha_g)[0]
        return OrientationState(state.s + h, q, w, state.q0, state.goal, gf_next)

    # -- parameters ------------------------------------------------------------------------
    def get_params(self) -> dict[str, Any]:
        """Plain-dict parameters (module docstring); arrays are copies."""
        return {
            "kind": "orientation",
            "formulation": self.formulation,
            "n_basis": self.n_basis,
            "alpha_z": self.alpha_z,
            "beta_z": self.beta_z,
            "alpha_x": self.alpha_x,
            "alpha_g": self.alpha_g,
            "width_rule": self.width_rule,
            "overlap": self.overlap,
            "method": self.method,
            "regularization": self.regularization,
            "refine": self.refine,
            "centers": self.centers.copy(),
            "widths": self.widths.copy(),
            "weights": self.weights.copy(),
            "q0": self.q0.copy(),
            "goal": self.goal.copy(),
            "omega0": self.omega0.copy(),
            "duration": float(self.duration),
        }

    @classmethod
    def from_params(cls, p: dict[str, Any]) -> OrientationDMP:
        """Inverse of :meth:`get_params` (entries may have been changed)."""
        if p.get("kind", "orientation") != "orientation":
            raise ValueError(f"not an orientation DMP: kind {p.get('kind')!r}")
        n = int(p["n_basis"])
        formulation = str(p.get("formulation", "gated"))
        o = cls(
            n, formulation, float(p["alpha_z"]), float(p["beta_z"]), float(p["alpha_x"]),
            str(p.get("width_rule", "overlap")), float(p.get("overlap", 0.5)),
            str(p.get("method") or "trajectory"), float(p.get("regularization", 1e-10)),
            refine=int(p.get("refine", 1)),
            alpha_g=float(p["alpha_g"]) if p.get("alpha_g") else None,
        )

        def arr(name: str, shape: tuple[int, ...]) -> np.ndarray:
            return param_array(p, name, shape)

        if "centers" in p:
            o.centers = o._lin.centers = arr("centers", (n,))
        if "widths" in p:
            o.widths = o._lin.widths = arr("widths", (n,))
        o.weights = arr("weights", (3, n))
        o.q0 = quat_normalize(arr("q0", (4,)))
        o.goal = quat_normalize(arr("goal", (4,)))
        o.omega0 = arr("omega0", (3,)) if "omega0" in p else np.zeros(3)
        o.duration = positive(float(p["duration"]), "duration")
        o.fitted = True
        return o
