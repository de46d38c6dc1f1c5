"""Cartesian DMP: a 3-D position DMP and an orientation DMP driven by one phase.

Position follows :class:`dmp.DMP` (exact discretization), orientation
:class:`dmp.OrientationDMP` (Ude 2014, exponential-map steps); both share ``alpha_x``, the basis,
the duration ``T`` and tau, so they stay synchronized. Start and goal poses may be given as a 4x4
homogeneous transform or as a pair ``(p, q)`` (``q`` a quaternion (x, y, z, w) or a 3x3 matrix).

Parameters (``get_params`` / ``from_params``): one flat dict, ``"kind": "cartesian"``, the
position keys of :mod:`dmp._dmp` (``weights`` (3, N), ``y0``/``goal``/``yd0`` (3,), ...) plus
``"alpha_z"``, ``"beta_z"``, ``"orientation_method"``, ``"refine"``, ``"orientation_weights"``
(3, N),
``"q0"``, ``"q_goal"`` (4,) and ``"omega0"`` (3,).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from dmp._canonical_system import ALPHA_X_DEFAULT
from dmp._dmp import DMP, DMPState
from dmp._orientation_dmp import OrientationDMP, OrientationState
from dmp._so3 import matrix_from_quat, quat_canonical, quat_from_matrix, quat_normalize


def split_pose(pose: Any, name: str) -> tuple[np.ndarray | None, np.ndarray | None]:
    """``(p, q)`` of a 4x4 transform or a ``(p, q_or_R)`` pair; ``(None, None)`` for None."""
    if pose is None:
        return None, None
    if isinstance(pose, (tuple, list)) and len(pose) == 2:
        p = None if pose[0] is None else np.asarray(pose[0], dtype=float).reshape(3)
        q = pose[1]
        if q is not None:
            q = np.asarray(q, dtype=float)
            q = quat_from_matrix(q) if q.shape == (3, 3) else quat_canonical(quat_normalize(q))
        return p, q
    a = np.asarray(pose, dtype=float)
    if a.shape != (4, 4):
        raise ValueError(f"{name} must be a 4x4 transform or (p, q), got shape {a.shape}")
    return a[:3, 3].copy(), quat_from_matrix(a[:3, :3])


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
    """Position + orientation DMP on one phase. Keyword arguments as :class:`dmp.DMP`."""

    def __init__(
        self,
        n_basis: int = 50,
        formulation: str = "hoffmann2009",
        alpha_y: float = 25.0,
        beta_y: float | None = None,
        alpha_z: float | None = None,
        beta_z: float | None = None,
        alpha_x: float = ALPHA_X_DEFAULT,
        width_rule: str = "overlap",
        overlap: float = 0.5,
        method: str = "trajectory",
        orientation_method: str = "ridge",
        regularization: float = 1e-10,
        derivative_window: int = 7,
        derivative_order: int = 3,
        refine: int = 1,
    ) -> None:
        self.position = DMP(
            3, n_basis, formulation, alpha_y, beta_y, alpha_x, width_rule, overlap, method,
            regularization, derivative_window, derivative_order,
        )
        self.orientation = OrientationDMP(
            n_basis, formulation, alpha_y if alpha_z is None else alpha_z, beta_z, alpha_x,
            width_rule, overlap, orientation_method, regularization, derivative_window,
            derivative_order, refine,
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

    def fit(self, t: np.ndarray, P: np.ndarray, Q: np.ndarray) -> CartesianDMP:
        """Learn from times ``t`` (T,), positions ``P`` (T, 3), quaternions ``Q`` (T, 4) xyzw."""
        self.position.fit(t, P)
        self.orientation.fit(t, Q)
        return self

    def rollout(
        self,
        dt: float = 0.001,
        start: Any = None,
        goal: Any = None,
        tau: float = 1.0,
        duration: float | None = None,
        start_velocity: tuple[np.ndarray, np.ndarray] | None = None,
        return_velocity: bool = False,
        form: str = "quaternion",
    ):
        """Open-loop rollout: ``t (n,), P (n, 3), Q (n, 4)`` [``, V (n, 3), W (n, 3)``].

        ``start``/``goal``: 4x4 transform or ``(p, q)``; either part of a pair may be None
        (keep the demonstrated one). ``start_velocity``: ``(v, omega)`` in m/s and rad/s.
        ``form="matrix"`` maps the orientation by the rotation-matrix exponential (the seed's
        form; Q is still returned as quaternions).
        """
        p0, q0 = split_pose(start, "start")
        pg, qg = split_pose(goal, "goal")
        v0, w0 = (None, None) if start_velocity is None else start_velocity
        t, P, V = self.position.rollout(dt, p0, pg, tau, duration, v0, return_velocity=True)
        _, Q, W = self.orientation.rollout(
            dt, q0, qg, tau, duration, w0, form=form, return_velocity=True
        )
        if form == "matrix":
            Q = quat_from_matrix(Q)
            flips = np.concatenate([[0], np.cumsum(np.einsum("ij,ij->i", Q[1:], Q[:-1]) < 0)])
            Q = Q * np.where(flips % 2 == 1, -1.0, 1.0)[:, None]
        if return_velocity:
            return t, P, Q, V, W
        return t, P, Q

    def rollout_transforms(self, dt: float = 0.001, **kwargs: Any) -> tuple[np.ndarray, np.ndarray]:
        """``t (n,)`` and 4x4 homogeneous transforms ``(n, 4, 4)`` (the seed's output form)."""
        t, P, Q = self.rollout(dt, **kwargs)
        return t, transforms(P, Q)

    def initial_state(self, start: Any = None, goal: Any = None) -> CartesianState:
        """State at ``s = 0`` for :meth:`step`."""
        p0, q0 = split_pose(start, "start")
        pg, qg = split_pose(goal, "goal")
        return CartesianState(
            self.position.initial_state(p0, pg), self.orientation.initial_state(q0, qg)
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
            "method": p.get("orientation_method", "ridge"),
            "regularization": p.get("regularization", 1e-10),
            "refine": int(p.get("refine", 1)),
            "weights": p["orientation_weights"],
            "q0": p["q0"],
            "goal": p["q_goal"],
            "omega0": p.get("omega0", np.zeros(3)),
            "duration": p["duration"],
        }
        for k in ("centers", "widths"):
            if k in p:
                ori[k] = p[k]
        c.orientation = OrientationDMP.from_params(ori)
        return c
