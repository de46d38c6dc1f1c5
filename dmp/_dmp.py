"""Position DMP for any number of dimensions (Ijspeert et al. 2013; Hoffmann et al. 2009).

Equations (normalized time ``s = tau t / T``, ``T`` the demonstration's duration, ``' = d/ds``)::

    y'' = alpha_y (beta_y (g - y) - y') + f(x)                       "ijspeert2013" (the seed)
          f(x) = (sum_i psi_i w_i / sum_i psi_i) x (g - y0)
    y'' = K (g - y) - D y' - K (g - y0) x + K f(x)                   "hoffmann2009"
          f(x) = (sum_i psi_i w_i / sum_i psi_i) x,  K = alpha_y beta_y,  D = alpha_y
    x = exp(-alpha_x s)

In real time this is the seed's ``ydd = tau^2 [alpha_y (beta_y (g - y) - yd / tau) + f]`` with
the seed's tau replaced by ``tau / T``: the damping term carries one factor of tau less than the
seed writes it. That is what makes tau change the duration *exactly* (``y_tau(t) = y_1(tau t)``:
tau = 0.5 is the same path in twice the time); at tau = 1 (and T = 1 s) the two coincide.

Default formulation: ``"hoffmann2009"``. The seed's ``(g - y0)`` factor makes the forcing term
vanish when a coordinate ends where it started (drinking returns the hand to its start) and
blows the weights up as ``1 / (g - y0)`` when it nearly does, so any goal change is then
amplified into a distorted, mirrored or exploding path. Hoffmann's form has no such factor: it
reproduces ``g = y0`` motions and a new goal only adds a smooth correction.

Integration: exact discretization of the linear transformation system with the forcing term held
piecewise-linear over a step (``dmp._spring_damper``); open loop on a uniform grid in one filter
call, closed loop by :meth:`DMP.step`. Steps longer than ``H_MAX = 1/1000`` of the movement are
split into equal substeps (and the trajectory-level fit uses the same internal grid), so the
model is the continuous-time DMP, sampled at whatever ``dt`` (hold error O(h^2) at h <= H_MAX).

Fitting (``method``): ``"trajectory"`` (default) solves ridge-regularized least squares for the
weights against the demonstrated *positions*, using that the exactly discretized rollout is
linear in the weights -- no second derivatives of noisy data, smallest reproduction error for
the basis; ``"ridge"`` is regularized least squares against the forcing term computed from
local-polynomial derivatives; ``"lwr"`` is the seed's per-basis formula
``w_i = s^T Psi_i f_d / (s^T Psi_i s)``, ``s = x (g - y0)`` (``s = K x`` for Hoffmann).

Parameter representation (``get_params`` / ``from_params``)
-----------------------------------------------------------
``DMP.get_params() -> dict`` returns a plain dict (numpy float64 arrays, Python floats/ints/strs)
that :meth:`DMP.from_params` turns back into an identical model (same rollout bit for bit)::

    "kind":           "position"
    "formulation":    "hoffmann2009" | "ijspeert2013"
    "n_dims":         int
    "n_basis":        int
    "alpha_y":        float    (D = alpha_y)
    "beta_y":         float    (K = alpha_y * beta_y)
    "alpha_x":        float    phase decay, x(s) = exp(-alpha_x s)
    "width_rule":     "overlap" | "seed"
    "overlap":        float
    "method":         "trajectory" | "ridge" | "lwr"
    "regularization": float
    "centers":        ndarray (n_basis,)
    "widths":         ndarray (n_basis,)
    "weights":        ndarray (n_dims, n_basis)
    "y0":             ndarray (n_dims,)   demonstrated start
    "goal":           ndarray (n_dims,)   demonstrated goal
    "yd0":            ndarray (n_dims,)   demonstrated start velocity (units / s)
    "duration":       float    T, demonstrated duration in s (rollout lasts T / tau)

``from_params(p)`` accepts such a dict with any entries changed (e.g. weights, goal and duration
predicted by LWR); "centers" and "widths" may be omitted (then recomputed from n_basis,
alpha_x, width_rule, overlap). Shapes are checked (ValueError).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from dmp import _spring_damper as sd
from dmp import _weights
from dmp._canonical_system import ALPHA_X_DEFAULT, phase
from dmp._forcing_term import basis_matrix, centers, widths

FORMULATIONS = ("hoffmann2009", "ijspeert2013")
METHODS = ("trajectory", "ridge", "lwr")


@dataclass
class DMPState:
    """State of a closed-loop rollout (:meth:`DMP.step`): normalized time, position, velocity.

    ``y0`` and ``goal`` are the start and goal the forcing term is scaled with; change ``goal``
    between steps to move the goal on line.
    """

    s: float
    y: np.ndarray
    yd: np.ndarray
    y0: np.ndarray
    goal: np.ndarray


class DMP:
    """Discrete position DMP in ``n_dims`` dimensions on one phase.

    Parameters
    ----------
    n_dims : int
        Number of degrees of freedom.
    n_basis : int
        Basis functions per dimension.
    formulation : {"hoffmann2009", "ijspeert2013"}
        See the module docstring (default Hoffmann: stable for g = y0 and new goals).
    alpha_y, beta_y : float
        Transformation-system gains (dimensionless); ``beta_y = alpha_y / 4`` (critical damping)
        by default.
    alpha_x : float
        Phase decay; ``ln 100`` gives ``x(1) = 0.01``.
    width_rule : {"overlap", "seed"}
        Constant overlap, or the seed's ``h_i = N^1.5 / (alpha_x c_i)``.
    overlap : float
        Crossing height of neighbouring basis functions (``"overlap"`` rule).
    method : {"trajectory", "ridge", "lwr"}
        Weight fitting (module docstring).
    regularization : float
        Relative ridge parameter.
    derivative_window, derivative_order : int
        Local polynomial used for demonstration derivatives (``dmp._derivatives``).
    """

    def __init__(
        self,
        n_dims: int = 1,
        n_basis: int = 50,
        formulation: str = "hoffmann2009",
        alpha_y: float = 25.0,
        beta_y: float | None = None,
        alpha_x: float = ALPHA_X_DEFAULT,
        width_rule: str = "overlap",
        overlap: float = 0.5,
        method: str = "trajectory",
        regularization: float = 1e-10,
        derivative_window: int = 7,
        derivative_order: int = 3,
    ) -> None:
        if int(n_dims) < 1:
            raise ValueError(f"n_dims must be >= 1, got {n_dims}")
        if formulation not in FORMULATIONS:
            raise ValueError(f"formulation must be one of {FORMULATIONS}, got {formulation!r}")
        if method not in METHODS:
            raise ValueError(f"method must be one of {METHODS}, got {method!r}")
        if not alpha_y > 0:
            raise ValueError(f"alpha_y must be > 0, got {alpha_y}")
        if not regularization >= 0:
            raise ValueError(f"regularization must be >= 0, got {regularization}")
        self.n_dims = int(n_dims)
        self.n_basis = int(n_basis)
        self.formulation = formulation
        self.alpha_y = float(alpha_y)
        self.beta_y = float(alpha_y / 4.0 if beta_y is None else beta_y)
        self.alpha_x = float(alpha_x)
        self.width_rule = width_rule
        self.overlap = float(overlap)
        self.method = method
        self.regularization = float(regularization)
        self.derivative_window = int(derivative_window)
        self.derivative_order = int(derivative_order)
        self.centers = centers(self.n_basis, self.alpha_x)
        self.widths = widths(self.centers, self.alpha_x, width_rule, overlap)
        self.weights = np.zeros((self.n_dims, self.n_basis))
        self.y0 = np.zeros(self.n_dims)
        self.goal = np.zeros(self.n_dims)
        self.yd0 = np.zeros(self.n_dims)
        self.duration = 1.0

    # -- gains ---------------------------------------------------------------------------
    @property
    def K(self) -> float:
        """Stiffness ``alpha_y beta_y``."""
        return self.alpha_y * self.beta_y

    @property
    def D(self) -> float:
        """Damping ``alpha_y``."""
        return self.alpha_y

    def _scale(self, y0: np.ndarray, g: np.ndarray) -> np.ndarray:
        """Per-dimension factor multiplying ``Phi w`` in the input (broadcasts over batches)."""
        if self.formulation == "ijspeert2013":
            return g - y0
        return np.full(np.shape(g), self.K)

    def _basis_on_grid(self, n: int, h: float) -> tuple[np.ndarray, np.ndarray]:
        """Phase and basis matrix on the grid ``s_k = k h`` (cached: repeated rollouts)."""
        key = ("grid", n, h, self.alpha_x, self.centers.tobytes(), self.widths.tobytes())
        hit = _weights.cache_get(key)
        if hit is None:
            x = phase(np.arange(n) * h, self.alpha_x)
            hit = _weights.cache_put(key, {"x": x, "Phi": basis_matrix(x, self.centers,
                                                                       self.widths)})
        return hit["x"], hit["Phi"]

    def _input(
        self, s: np.ndarray, y0: np.ndarray, g: np.ndarray, W: np.ndarray, grid: tuple | None = None
    ) -> np.ndarray:
        """Input ``u(s) = K g + forcing`` of the linear system, shape (len(s), n_dims)."""
        if grid is None:
            x = phase(s, self.alpha_x)
            Phi = basis_matrix(x, self.centers, self.widths)
        else:
            x, Phi = self._basis_on_grid(*grid)
        F = Phi @ W.T
        u = self.K * g + F * self._scale(y0, g)
        if self.formulation == "hoffmann2009":
            u -= self.K * np.outer(x, g - y0)
        return u

    # -- fitting ---------------------------------------------------------------------------
    def _check_demo(self, t: np.ndarray, Y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        t = np.asarray(t, dtype=float)
        Y = np.asarray(Y, dtype=float)
        if Y.ndim == 1 and self.n_dims == 1:
            Y = Y[:, None]
        if t.ndim != 1 or Y.shape != (t.size, self.n_dims):
            raise ValueError(f"expected t (T,) and Y (T, {self.n_dims}), got {t.shape}, {Y.shape}")
        if t.size < 3:
            raise ValueError("a demonstration needs at least 3 samples")
        if not np.all(np.diff(t) > 0):
            raise ValueError("t must be strictly increasing")
        if not np.all(np.isfinite(Y)) or not np.all(np.isfinite(t)):
            raise ValueError("demonstration contains NaN or inf")
        return t, Y

    def fit(self, t: np.ndarray, Y: np.ndarray) -> DMP:
        """Learn weights, start, goal and duration from one demonstration.

        Parameters
        ----------
        t : ndarray, shape (T,)
            Strictly increasing sample times in s (need not be uniform).
        Y : ndarray, shape (T, n_dims)
            Demonstrated positions.

        Returns
        -------
        self
        """
        t, Y = self._check_demo(t, Y)
        res = _weights.fit_batch(self, t, Y[None], checked=True)
        self.weights = res["weights"][0]
        self.y0, self.goal, self.yd0 = res["y0"][0], res["goal"][0], res["yd0"][0]
        self.duration = float(res["duration"][0])
        return self

    def fit_batch(
        self, t: np.ndarray, Y: np.ndarray, durations: np.ndarray | None = None, chunk: int = 256
    ) -> dict[str, np.ndarray]:
        """Fit many demonstrations that share this basis and sample count, vectorized.

        Parameters
        ----------
        t : ndarray, shape (T,)
            Sample times of the demonstrations (the same for all, or a template whose
            normalized grid ``(t - t0) / (t[-1] - t0)`` all demonstrations share).
        Y : ndarray, shape (B, T, n_dims)
        durations : ndarray, shape (B,), optional
            Per-demonstration durations when they differ (same normalized grid); default
            ``t[-1] - t[0]`` for all.
        chunk : int
            Demonstrations processed per block (bounds temporary memory).

        Returns
        -------
        dict
            ``weights`` (B, n_dims, n_basis), ``y0``, ``goal``, ``yd0`` (B, n_dims),
            ``duration`` (B,). :meth:`from_params` builds a model from row i.
        """
        return _weights.fit_batch(self, t, Y, durations, chunk)

    def _design(self, s: np.ndarray) -> dict[str, Any]:
        """Everything of a fit that depends only on the grid and the basis (cached)."""
        return _weights.design(self, s)

    # -- rollout ---------------------------------------------------------------------------
    def _tau(self, tau: float, duration: float | None) -> float:
        if duration is not None:
            if not duration > 0:
                raise ValueError(f"duration must be > 0, got {duration}")
            return self.duration / float(duration)
        if not tau > 0:
            raise ValueError(f"tau must be > 0, got {tau}")
        return float(tau)

    def _vec(self, v: Any, default: np.ndarray, name: str) -> np.ndarray:
        if v is None:
            return default.copy()
        a = np.asarray(v, dtype=float).reshape(-1)
        if a.shape != (self.n_dims,):
            raise ValueError(f"{name} must have {self.n_dims} values, got {a.shape}")
        return a

    def rollout(
        self,
        dt: float = 0.001,
        start: np.ndarray | None = None,
        goal: np.ndarray | None = None,
        tau: float = 1.0,
        duration: float | None = None,
        start_velocity: np.ndarray | None = None,
        return_velocity: bool = False,
    ):
        """Open-loop rollout on the uniform grid ``t_k = k dt`` covering ``[0, T / tau]``.

        Parameters
        ----------
        dt : float
            Sample interval (s).
        start, goal : ndarray, shape (n_dims,), optional
            New start / goal (default: the demonstrated ones).
        tau : float
            Temporal scaling: the rollout lasts ``T / tau`` and follows the same path.
        duration : float, optional
            Alternative to tau: the rollout's duration in s.
        start_velocity : ndarray, optional
            Initial velocity (units/s); default the demonstrated one played at ``tau``.
        return_velocity : bool
            Also return the velocity.

        Returns
        -------
        t : ndarray (n,), Y : ndarray (n, n_dims)[, Yd : ndarray (n, n_dims)]
        """
        if not dt > 0:
            raise ValueError(f"dt must be > 0, got {dt}")
        tau = self._tau(tau, duration)
        y0 = self._vec(start, self.y0, "start")
        g = self._vec(goal, self.goal, "goal")
        scale_t = tau / self.duration  # ds/dt
        if start_velocity is None:
            v0 = self.yd0 * self.duration
        else:
            v0 = self._vec(start_velocity, self.yd0, "start_velocity") / scale_t
        n = math.ceil(self.duration / tau / dt - 1e-9) + 1
        t = np.arange(n) * dt
        h = dt * scale_t
        m = sd.substeps(h)
        nf, hf = (n - 1) * m + 1, h / m
        u = self._input(np.arange(nf) * hf, y0, g, self.weights, grid=(nf, hf))
        Y, V = sd.simulate_uniform(self.K, self.D, hf, np.vstack([y0, v0]), u)
        if m > 1:
            Y, V = Y[::m], V[::m]
        if return_velocity:
            return t, Y, V * scale_t
        return t, Y

    # -- closed loop -----------------------------------------------------------------------
    def initial_state(
        self,
        start: np.ndarray | None = None,
        goal: np.ndarray | None = None,
        start_velocity: np.ndarray | None = None,
    ) -> DMPState:
        """State at ``s = 0`` for :meth:`step` (defaults as in :meth:`rollout`, at tau = 1)."""
        y0 = self._vec(start, self.y0, "start")
        yd = self._vec(start_velocity, self.yd0, "start_velocity")
        return DMPState(0.0, y0.copy(), yd, y0, self._vec(goal, self.goal, "goal"))

    def step(
        self, state: DMPState, dt: float, tau: float = 1.0, coupling: np.ndarray | None = None
    ) -> DMPState:
        """Advance a closed-loop rollout by ``dt`` seconds.

        The position and velocity in ``state`` may come from the plant (measured); ``coupling``
        is an external acceleration term (units / s^2) added to ``ydd`` and held over the step.
        The step is the exact discretization with the forcing term linear over the step.
        """
        if not dt > 0 or not tau > 0:
            raise ValueError("dt and tau must be > 0")
        k = tau / self.duration
        h = dt * k
        m = sd.substeps(h)
        u = self._input(state.s + np.arange(m + 1) * (h / m), state.y0, state.goal, self.weights)
        if coupling is not None:
            u = u + np.asarray(coupling, dtype=float) / (k * k)
        y, v = state.y, state.yd / k
        for i in range(m):
            y, v = sd.step(self.K, self.D, h / m, y, v, u[i], u[i + 1])
        return DMPState(state.s + h, y, v * k, state.y0, state.goal)

    # -- parameters ------------------------------------------------------------------------
    def get_params(self) -> dict[str, Any]:
        """Plain-dict parameters (see the module docstring); arrays are copies."""
        return {
            "kind": "position",
            "formulation": self.formulation,
            "n_dims": self.n_dims,
            "n_basis": self.n_basis,
            "alpha_y": self.alpha_y,
            "beta_y": self.beta_y,
            "alpha_x": self.alpha_x,
            "width_rule": self.width_rule,
            "overlap": self.overlap,
            "method": self.method,
            "regularization": self.regularization,
            "centers": self.centers.copy(),
            "widths": self.widths.copy(),
            "weights": self.weights.copy(),
            "y0": self.y0.copy(),
            "goal": self.goal.copy(),
            "yd0": self.yd0.copy(),
            "duration": float(self.duration),
        }

    @classmethod
    def from_params(cls, p: dict[str, Any]) -> DMP:
        """Build a model from :meth:`get_params` output (entries may have been changed)."""
        kind = p.get("kind", "position")
        if kind != "position":
            raise ValueError(f"not a position DMP: kind {kind!r}")
        n_dims = int(p["n_dims"])
        n_basis = int(p["n_basis"])
        d = cls(
            n_dims=n_dims,
            n_basis=n_basis,
            formulation=str(p.get("formulation", "hoffmann2009")),
            alpha_y=float(p["alpha_y"]),
            beta_y=float(p["beta_y"]),
            alpha_x=float(p["alpha_x"]),
            width_rule=str(p.get("width_rule", "overlap")),
            overlap=float(p.get("overlap", 0.5)),
            method=str(p.get("method", "trajectory")),
            regularization=float(p.get("regularization", 1e-10)),
        )

        def arr(name: str, shape: tuple[int, ...]) -> np.ndarray:
            a = np.array(p[name], dtype=float).reshape(shape) if np.size(p[name]) == math.prod(
                shape
            ) else None
            if a is None:
                raise ValueError(f"{name} must have shape {shape}, got {np.shape(p[name])}")
            return a

        if "centers" in p:
            d.centers = arr("centers", (n_basis,))
        if "widths" in p:
            d.widths = arr("widths", (n_basis,))
        d.weights = arr("weights", (n_dims, n_basis))
        d.y0 = arr("y0", (n_dims,))
        d.goal = arr("goal", (n_dims,))
        d.yd0 = arr("yd0", (n_dims,)) if "yd0" in p else np.zeros(n_dims)
        d.duration = float(p["duration"])
        if not d.duration > 0:
            raise ValueError(f"duration must be > 0, got {d.duration}")
        return d
