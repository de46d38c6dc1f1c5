"""Orientation DMP (Ude, Nemec, Petric & Morimoto 2014), rotation-matrix and quaternion forms.

Equations (normalized time ``s = tau t / T``, ``' = d/ds``; ``eta`` is the angular velocity
in the fixed frame, in rad per unit ``s``)::

    eta' = alpha_z (beta_z e - eta) + f_0(x),      e = log(R_g R^T)  (= 2 log(q_g * conj(q)))
    R'   = [eta]x R                               (q' = 1/2 eta * q)
    "ijspeert2013" (the seed, Ude 2014):  f_0 = D_0 (sum psi w / sum psi) x,
                                         D_0 = diag(log(R_g R_0^T))
    "hoffmann2009" (default, the same reasoning as for position):
                                         f_0 = -K e_0 x + K (sum psi w / sum psi) x,
                                         e_0 = log(R_g R_0^T), K = alpha_z beta_z

The seed's ``D_0`` scaling has the same defect as ``(g - y0)``: a rotation whose start and
goal agree about an axis (or, as in drinking, overall) cannot be represented.

Integration: in the tangent space of the goal (``dmp._so3_tangent``): the error rotation
``e = log(R_g R^T)`` obeys the closed ODE ``e' = -J_r(e)^-1 eta`` next to ``eta' = ...``, stepped by
Heun's method with plain floats (no exponential map in the loop); the rotation is recovered
afterwards, vectorized, as ``R = exp(-[e]x) R_g`` (``q = exp(-e) * q_g``), so it is on SO(3) /
S^3 to rounding by construction, whatever the length of the run. The rollout integrates on a
fixed grid of ``H_MAX = 1/500`` of the movement (independent of ``dt`` and tau, so every rollout
samples one and the same trajectory of the phase) and samples it at the output times by cubic
Hermite interpolation of ``e`` and ``eta`` (node values and derivatives; error O(H^4), exact at
grid points); the closed-loop :meth:`OrientationDMP.step` splits a ``dt`` longer than ``H_MAX``
into equal substeps. Global error O(H^2). The RKMK-Heun step on the group
(``dmp._so3_integration``, the former integrator) is kept as the reference the tests compare
with (agreement O(H^2)).
Fitting: the forcing term from local-polynomial derivatives of the (sign-continuous)
quaternions, then ``refine`` Gauss-Newton passes against the demonstrated rotations
(:meth:`OrientationDMP._refine`), which remove the derivative estimation bias.
The matrix form (``form="matrix"``, the seed's) and the quaternion form (``"quaternion"``, the
default) are the same ``e`` trajectory mapped by the matrix and the quaternion exponential.
``log`` never uses ``arccos`` (``dmp._so3``). Demonstrations are made sign-continuous first, so
sign-flipped quaternions give the same model.

Parameters (``get_params`` / ``from_params``): ``"kind": "orientation"``, ``"formulation"``,
``"n_basis"``, ``"alpha_z"``, ``"beta_z"``, ``"alpha_x"``, ``"width_rule"``, ``"overlap"``,
``"method"`` ("ridge" | "lwr"), ``"regularization"``, ``"refine"`` (int), ``"centers"`` (N,),
``"widths"`` (N,), ``"weights"`` (3, N), ``"q0"`` (4,) and ``"goal"`` (4,) quaternions (x, y, z, w),
``"omega0"`` (3,) start angular velocity (rad/s), ``"duration"`` T (s).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from typing import Any

import numpy as np

from dmp._canonical_system import ALPHA_X_DEFAULT, phase
from dmp._derivatives import is_uniform, local_polynomial
from dmp._dmp import DMP, FORMULATIONS
from dmp._forcing_term import basis_matrix, gaussians
from dmp._so3 import (
    matrix_from_quat,
    quat_canonical,
    quat_conj,
    quat_continuous,
    quat_exp,
    quat_from_matrix,
    quat_log,
    quat_mul,
    quat_normalize,
    so3_exp,
)
from dmp._so3_tangent import dense_tangent, integrate_tangent

#: longest internal integration step, in normalized time (500 steps per movement)
H_MAX = 1.0 / 500.0


@dataclass
class OrientationState:
    """Closed-loop state: normalized time, quaternion (x, y, z, w), angular velocity (rad/s)."""

    s: float
    q: np.ndarray
    omega: np.ndarray
    q0: np.ndarray
    goal: np.ndarray


def _quat_arg(q: Any, default: np.ndarray, name: str) -> np.ndarray:
    if q is None:
        return default.copy()
    a = np.asarray(q, dtype=float)
    if a.shape == (3, 3):
        return quat_from_matrix(a)
    if a.shape != (4,):
        raise ValueError(f"{name} must be a quaternion (x, y, z, w) or a 3x3 matrix, got {a.shape}")
    return quat_canonical(quat_normalize(a))


class OrientationDMP:
    """Orientation DMP on one phase (Ude et al. 2014). Parameters as :class:`dmp.DMP`."""

    def __init__(
        self,
        n_basis: int = 50,
        formulation: str = "hoffmann2009",
        alpha_z: float = 25.0,
        beta_z: float | None = None,
        alpha_x: float = ALPHA_X_DEFAULT,
        width_rule: str = "overlap",
        overlap: float = 0.5,
        method: str = "ridge",
        regularization: float = 1e-10,
        derivative_window: int = 7,
        derivative_order: int = 3,
        refine: int = 1,
    ) -> None:
        if formulation not in FORMULATIONS:
            raise ValueError(f"formulation must be one of {FORMULATIONS}, got {formulation!r}")
        if method not in ("ridge", "lwr"):
            raise ValueError(f"orientation method must be 'ridge' or 'lwr', got {method!r}")
        self._lin = DMP(
            3, n_basis, formulation, alpha_z, beta_z, alpha_x, width_rule, overlap, method,
            regularization, derivative_window, derivative_order,
        )
        self._traj = DMP(
            3, n_basis, formulation, alpha_z, beta_z, alpha_x, width_rule, overlap, "trajectory",
            regularization,
        )
        if int(refine) < 0:
            raise ValueError(f"refine must be >= 0, got {refine}")
        self.refine = int(refine)
        self.n_basis = self._lin.n_basis
        self.formulation = formulation
        self.alpha_z, self.beta_z, self.alpha_x = self._lin.alpha_y, self._lin.beta_y, alpha_x
        self.width_rule, self.overlap = width_rule, float(overlap)
        self.method, self.regularization = method, float(regularization)
        self.centers, self.widths = self._lin.centers, self._lin.widths
        self.weights = np.zeros((3, self.n_basis))
        self.q0 = np.array([0.0, 0.0, 0.0, 1.0])
        self.goal = np.array([0.0, 0.0, 0.0, 1.0])
        self.omega0 = np.zeros(3)
        self.duration = 1.0

    @property
    def K(self) -> float:
        """Stiffness ``alpha_z beta_z``."""
        return self.alpha_z * self.beta_z

    def fit(self, t: np.ndarray, Q: np.ndarray) -> OrientationDMP:
        """Learn from sample times ``t`` (T,) and quaternions ``Q`` (T, 4) (x, y, z, w)."""
        t = np.asarray(t, dtype=float)
        Q = np.asarray(Q, dtype=float)
        if Q.shape != (t.size, 4):
            raise ValueError(f"expected Q ({t.size}, 4), got {Q.shape}")
        self._lin._check_demo(t, Q[:, :3])
        Q = quat_continuous(Q)
        T = float(t[-1] - t[0])
        s = (t - t[0]) / T
        lin = self._lin
        lin.centers, lin.widths = self.centers, self.widths
        qs, qd, qdd = local_polynomial(s, Q, lin.derivative_window, lin.derivative_order)
        qs = qs / np.linalg.norm(qs, axis=1, keepdims=True)
        cq = quat_conj(qs)
        eta = 2.0 * quat_mul(qd, cq)[:, :3]
        etad = 2.0 * quat_mul(qdd, cq)[:, :3]
        q0, qg = Q[0], Q[-1]
        e = quat_log(quat_mul(qg, quat_conj(qs)))
        e0 = quat_log(quat_mul(qg, quat_conj(q0)))
        x = phase(s, self.alpha_x)
        K = self.K
        extra = etad - self.alpha_z * (self.beta_z * e - eta)
        if self.formulation == "hoffmann2009":
            F = (extra + K * np.outer(x, e0)) / K
            bad = np.zeros(3, bool)
        else:
            bad = e0 == 0
            with np.errstate(divide="ignore", invalid="ignore"):
                F = np.where(bad, 0.0, extra / np.where(bad, 1.0, e0))
            if bad.any():
                warnings.warn(
                    "ijspeert2013 (Ude D_0 scaling): goal rotation equals the start about an "
                    "axis; that component cannot be represented (weights 0); use hoffmann2009",
                    RuntimeWarning,
                    stacklevel=2,
                )
        if self.method == "ridge":
            W = lin._design(s)["solve"](F[None])[0]
        else:
            psi = gaussians(x, self.centers, self.widths)
            sx = x[:, None] * psi
            W = (sx.T @ F).T / (x[:, None] * sx).sum(axis=0)
        W[bad] = 0.0
        self.weights = W
        self.q0, self.goal = q0.copy(), qg.copy()
        self.omega0 = eta[0] / T
        self.duration = T
        if self.refine and is_uniform(s):
            self._refine(s, Q, e0, bad)
        return self

    def _refine(self, s: np.ndarray, Q: np.ndarray, e0: np.ndarray, bad: np.ndarray) -> None:
        """Gauss-Newton refinement of the weights against the demonstrated rotations.

        Linearized about the rollout, a rotation error ``dtheta`` (``q = exp(dtheta) q_r``)
        obeys the transformation system's spring-damper, ``dtheta'' = -K dtheta - D dtheta' +
        scale * dF``, to first order; so the weight correction that removes the residual
        ``log(q_demo * conj(q_r))`` is the position DMP's trajectory-level solve of it.
        Each pass costs one rollout on the demonstration grid.
        """
        traj = self._traj
        traj.centers, traj.widths = self.centers, self.widths
        design = traj._design(s)
        scale = self.K if self.formulation == "hoffmann2009" else np.where(bad, 1.0, e0)
        n = s.size
        dt = self.duration / (n - 1)
        for _ in range(self.refine):
            _, Qr = self.rollout(dt=dt)
            d = quat_log(quat_mul(Q, quat_conj(Qr[:n])))
            dW = design["solve"](d[None])[0] / np.reshape(scale, (-1, 1))
            dW[bad] = 0.0
            self.weights = self.weights + dW

    def _forcing(
        self, s: np.ndarray, q0: np.ndarray, qg: np.ndarray, grid: tuple | None = None
    ) -> np.ndarray:
        """``f_0(x(s))`` (n, 3); ``grid = (n, h)``: ``s = k h``, basis cached."""
        if grid is None:
            x = phase(s, self.alpha_x)
            Phi = basis_matrix(x, self.centers, self.widths)
        else:
            lin = self._lin
            lin.centers, lin.widths = self.centers, self.widths
            x, Phi = lin._basis_on_grid(*grid)
        F = Phi @ self.weights.T
        e0 = quat_log(quat_mul(qg, quat_conj(q0)))
        if self.formulation == "hoffmann2009":
            return self.K * F - self.K * np.outer(x, e0)
        return F * e0

    def rollout(
        self,
        dt: float = 0.001,
        start: Any = None,
        goal: Any = None,
        tau: float = 1.0,
        duration: float | None = None,
        start_velocity: np.ndarray | None = None,
        form: str = "quaternion",
        return_velocity: bool = False,
    ):
        """Open-loop rollout on ``t_k = k dt`` over ``[0, T / tau]``.

        ``start``/``goal``: quaternion (x, y, z, w) or 3x3 matrix. ``form``: "quaternion"
        (returns Q (n, 4)) or "matrix" (the seed's form; returns R (n, 3, 3)).
        """
        if not dt > 0:
            raise ValueError(f"dt must be > 0, got {dt}")
        if duration is not None and not duration > 0:
            raise ValueError(f"duration must be > 0, got {duration}")
        tau = self._lin._tau(tau, None) if duration is None else self.duration / duration
        q0 = _quat_arg(start, self.q0, "start")
        qg = _quat_arg(goal, self.goal, "goal")
        k = tau / self.duration
        eta0 = self.omega0 * self.duration if start_velocity is None else (
            np.asarray(start_velocity, dtype=float).reshape(3) / k
        )
        n = math.ceil(self.duration / tau / dt - 1e-9) + 1
        t = np.arange(n) * dt
        h = dt * k
        s_out = np.arange(n) * h
        # internal grid s_j = j H, independent of dt and tau; outputs by dense interpolation
        M = max(1, math.ceil(s_out[-1] / H_MAX - 1e-9))
        if form not in ("quaternion", "matrix"):
            raise ValueError(f"form must be 'quaternion' or 'matrix', got {form!r}")
        F = self._forcing(np.arange(M + 1) * H_MAX, q0, qg, grid=(M + 1, H_MAX))
        e0 = quat_log(quat_mul(qg, quat_conj(q0)))
        nodes = integrate_tangent(e0, eta0, F, H_MAX, self.alpha_z, self.beta_z)
        e, E = dense_tangent(*nodes, H_MAX, s_out)
        # R = exp(-[e]x) R_g (q = exp(-e) * q_g): on SO(3) / S^3 to rounding
        if form == "matrix":
            Q = so3_exp(-e) @ matrix_from_quat(qg)
        else:
            Q = quat_mul(quat_exp(-e), qg)
            Q /= np.linalg.norm(Q, axis=1, keepdims=True)
        if return_velocity:
            return t, Q, E * k
        return t, Q

    def initial_state(self, start: Any = None, goal: Any = None) -> OrientationState:
        """State at ``s = 0`` for :meth:`step`."""
        q0 = _quat_arg(start, self.q0, "start")
        return OrientationState(0.0, q0.copy(), self.omega0.copy(), q0,
                                _quat_arg(goal, self.goal, "goal"))

    def step(
        self, state: OrientationState, dt: float, tau: float = 1.0,
        coupling: np.ndarray | None = None,
    ) -> OrientationState:
        """Advance by ``dt`` s (Heun steps of the tangent-space system, as :meth:`rollout`).

        ``coupling``: angular acceleration (rad/s^2) added to ``eta'`` and held over the step;
        ``state.q`` may be measured."""
        if not dt > 0 or not tau > 0:
            raise ValueError("dt and tau must be > 0")
        k = tau / self.duration
        h = dt * k
        m = max(1, math.ceil(h / H_MAX - 1e-9))
        F = self._forcing(state.s + np.arange(m + 1) * (h / m), state.q0, state.goal)
        if coupling is not None:
            F = F + np.asarray(coupling, dtype=float) / (k * k)
        e0 = quat_log(quat_mul(state.goal, quat_conj(quat_normalize(state.q))))
        e, _, E, _ = integrate_tangent(e0, state.omega / k, F, h / m, self.alpha_z, self.beta_z)
        q = quat_normalize(quat_mul(quat_exp(-e[-1]), state.goal))
        return OrientationState(state.s + h, q, E[-1] * k, state.q0, state.goal)

    def get_params(self) -> dict[str, Any]:
        """Plain-dict parameters (module docstring); arrays are copies."""
        return {
            "kind": "orientation",
            "formulation": self.formulation,
            "n_basis": self.n_basis,
            "alpha_z": self.alpha_z,
            "beta_z": self.beta_z,
            "alpha_x": self.alpha_x,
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
        o = cls(
            n, str(p.get("formulation", "hoffmann2009")), float(p["alpha_z"]), float(p["beta_z"]),
            float(p["alpha_x"]), str(p.get("width_rule", "overlap")), float(p.get("overlap", 0.5)),
            str(p.get("method", "ridge")), float(p.get("regularization", 1e-10)),
            refine=int(p.get("refine", 1)),
        )

        def arr(name: str, shape: tuple[int, ...]) -> np.ndarray:
            a = np.array(p[name], dtype=float)
            if a.size != math.prod(shape):
                raise ValueError(f"{name} must have shape {shape}, got {a.shape}")
            return a.reshape(shape)

        if "centers" in p:
            o.centers = o._lin.centers = arr("centers", (n,))
        if "widths" in p:
            o.widths = o._lin.widths = arr("widths", (n,))
        o.weights = arr("weights", (3, n))
        o.q0 = arr("q0", (4,))
        o.goal = arr("goal", (4,))
        o.omega0 = arr("omega0", (3,)) if "omega0" in p else np.zeros(3)
        o.duration = float(p["duration"])
        if not o.duration > 0:
            raise ValueError(f"duration must be > 0, got {o.duration}")
        return o
