"""Position DMP for any number of dimensions (Ijspeert et al. 2013; Hoffmann et al. 2009).

Equations (normalized time ``s = tau t / T``, ``T`` the demonstration's duration, ``' = d/ds``)::

    y'' = K (g - y) - D y' - K (g - y0) gamma(s) + K f(x)           "gated" (default)
    y'' = K (g - y) - D y' - K (g - y0) x + K f(x)                  "hoffmann2009"
          f(x) = (sum_i psi_i w_i / sum_i psi_i) x,  K = alpha_y beta_y,  D = alpha_y
    y'' = alpha_y (beta_y (g - y) - y') + f(x)                       "ijspeert2013" (the seed)
          f(x) = (sum_i psi_i w_i / sum_i psi_i) x (g - y0)
    x = exp(-alpha_x s)

``gamma`` is the goal-shift gate of ``dmp._gate``: chosen so that the spring's response to a new
start or goal is a minimum-jerk blend that is complete at ``s = 1``. So the default reaches any
new goal at ``t = T / tau`` by construction (exactly, up to the integration's hold error),
with no velocity left, while keeping what Hoffmann's form buys over the seed's (no ``(g - y0)``
factor: ``g = y0`` and a goal on the other side of the start stay well behaved). Hoffmann's
exponential gate is still 0.01 at ``s = 1`` and misses a new goal by 2.5 % of the change;
it is kept, with the seed's form, for comparison. In the default form the forcing term also
ends with the movement, ``f = 0`` for ``s > 1``: past ``T / tau`` the DMP is the plain
spring-damper on the goal, so a rollout that arrives at rest stays there and one that arrives
moving settles without drifting (the residual forcing of the other forms, ``x(1) = 0.01`` times
the last weights, keeps pushing: 5.8 mm after T on a 10 cm bump that ends at rest; the gated
form stays within 5 um). The acceleration then changes at T by the demonstration's own
acceleration at its end (zero for a demonstration that comes to rest smoothly).

In real time this is the seed's ``ydd = tau^2 [alpha_y (beta_y (g - y) - yd / tau) + f]`` with
the seed's tau replaced by ``tau / T``: the damping term carries one factor of tau less than the
seed writes it. That is what makes tau change the duration *exactly* (``y_tau(t) = y_1(tau t)``:
tau = 0.5 is the same path in twice the time); at tau = 1 (and T = 1 s) the two coincide.

Online goal changes (:meth:`DMP.step`): the transformation system follows a low-pass filtered
goal ``g_f' = alpha_g (g - g_f)`` (Ijspeert et al. 2013, sec. 3.1.3), so a goal that jumps
mid-movement moves the attractor continuously and the acceleration stays bounded.

Integration: exact discretization of the linear transformation system with the input held
piecewise-linear over a step (``dmp._spring_damper``); open loop on a uniform grid in one filter
call, closed loop by :meth:`DMP.step`. Steps longer than ``H_MAX = 1/1000`` of the movement are
split into equal substeps (and the trajectory-level fit uses the same internal grid), so the
model is the continuous-time DMP, sampled at whatever ``dt`` (hold error O(h^2) at h <= H_MAX).

Fitting (``method``): ``"trajectory"`` (default) solves ridge-regularized least squares for the
weights against the demonstrated *positions*, using that the exactly discretized rollout is
linear in the weights -- no second derivatives of noisy data, smallest reproduction error for
the basis -- with the end point as an equality constraint, so the reproduction ends exactly at
the demonstrated goal; ``"ridge"`` is regularized least squares against the forcing term
computed from local-polynomial derivatives; ``"lwr"`` is the seed's per-basis formula
``w_i = s^T Psi_i f_d / (s^T Psi_i s)``, ``s = x (g - y0)`` (``s = K x`` for the other two).

Parameters as a plain dict: ``get_params`` / ``from_params`` (``dmp._dmp_params``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from imitate.dmp import _closed_loop as closed
from imitate.dmp import _dmp_params, _many, _weights
from imitate.dmp import _open_loop as open_loop
from imitate.dmp._arguments import (
    finite_vector,
    positive,
)
from imitate.dmp._canonical_system import ALPHA_X_DEFAULT, phase
from imitate.dmp._closed_loop import DMPState
from imitate.dmp._forcing_term import basis_matrix, centers, widths
from imitate.dmp._gate import FORMULATIONS, gate
from imitate.dmp._open_loop import Rollout

METHODS = ("trajectory", "ridge", "lwr")


class DMP:
    """Discrete position DMP in ``n_dims`` dimensions on one phase.

    Parameters
    ----------
    n_dims : int
        Number of degrees of freedom (>= 1).
    n_basis : int
        Basis functions per dimension (>= 2).
    formulation : {"gated", "hoffmann2009", "ijspeert2013"}
        Goal-shift term (module docstring and ``dmp._gate``); the default reaches any new goal
        at ``T / tau``.
    alpha_y : float
        Transformation-system gain (dimensionless, > 0): damping ``D = alpha_y``.
    beta_y : float, optional
        Stiffness ``K = alpha_y beta_y`` (> 0); default ``alpha_y / 4`` (critical damping).
    alpha_x : float
        Phase decay; ``ln 100`` gives ``x(1) = 0.01``.
    alpha_g : float, optional
        Rate of the goal filter used by :meth:`step` (1 / unit normalized time); default
        ``alpha_y / 2``.
    width_rule : {"overlap", "seed"}
        Constant overlap, or the seed's ``h_i = N^1.5 / (alpha_x c_i)``.
    overlap : float
        Crossing height of neighbouring basis functions (``"overlap"`` rule).
    method : {"trajectory", "ridge", "lwr"}
        Weight fitting (module docstring).
    regularization : float
        Relative ridge parameter (>= 0).
    derivative_window : int
        Samples of the local polynomial used for demonstration derivatives
        (``dmp._derivatives``; methods "ridge" and "lwr").
    derivative_order : int
        Its degree.

    Notes
    -----
    In normalized time ``s = tau t / T`` (``T`` the demonstration's duration, ``' = d/ds``)::

        y'' = K (g - y) - D y' - K (g - y0) gamma(s) + K f(x),    x = exp(-alpha_x s)
        f(x) = x sum_i psi_i(x) w_i / sum_i psi_i(x),    K = alpha_y beta_y,    D = alpha_y

    The goal-shift gate ``gamma`` (:func:`imitate.dmp.gate`) is the formulation: ``"gated"``
    ``1 - r - (D r' + r'') / K`` with ``r`` the minimum-jerk blend [3]_, ``"hoffmann2009"``
    ``gamma = x`` [2]_, ``"ijspeert2013"`` ``gamma = 0`` with ``f`` scaled by ``(g - y0)``
    and not by ``K`` [1]_. With ``"gated"`` a new start or goal moves the rollout by exactly
    ``(g - g_demo) r(s) + (y0 - y0_demo) (1 - r(s))``: it ends at the goal at ``t = T / tau``
    with no velocity left, for any gains, tau, shrink, growth, reversal or ``g = y0``.
    :meth:`step` follows the filtered goal ``g_f' = alpha_g (g - g_f)`` ([1]_, sec. 3.1.3).

    References
    ----------
    .. [1] Ijspeert, A. J., Nakanishi, J., Hoffmann, H., Pastor, P., Schaal, S. (2013).
       Dynamical movement primitives: learning attractor models for motor behaviors.
       *Neural Computation* 25(2), 328-373. <https://doi.org/10.1162/NECO_a_00393>
    .. [2] Hoffmann, H., Pastor, P., Park, D.-H., Schaal, S. (2009). Biologically-inspired
       dynamical systems for movement generation: automatic real-time goal adaptation and
       obstacle avoidance. *ICRA 2009*, 2587-2592. <https://doi.org/10.1109/ROBOT.2009.5152423>
    .. [3] Flash, T., Hogan, N. (1985). The coordination of arm movements: an experimentally
       confirmed mathematical model. *J. Neurosci.* 5(7), 1688-1703.
       <https://doi.org/10.1523/JNEUROSCI.05-07-01688.1985>
    """

    def __init__(
        self,
        n_dims: int = 1,
        n_basis: int = 50,
        formulation: str = "gated",
        alpha_y: float = 25.0,
        beta_y: float | None = None,
        alpha_x: float = ALPHA_X_DEFAULT,
        width_rule: str = "overlap",
        overlap: float = 0.5,
        method: str = "trajectory",
        regularization: float = 1e-10,
        derivative_window: int = 7,
        derivative_order: int = 3,
        alpha_g: float | None = None,
    ) -> None:
        if int(n_dims) < 1:
            raise ValueError(f"n_dims must be >= 1, got {n_dims}")
        if int(n_basis) < 2:
            raise ValueError(f"n_basis must be >= 2, got {n_basis}")
        if formulation not in FORMULATIONS:
            raise ValueError(f"formulation must be one of {FORMULATIONS}, got {formulation!r}")
        if method not in METHODS:
            raise ValueError(f"method must be one of {METHODS}, got {method!r}")
        positive(alpha_y, "alpha_y")
        positive(alpha_x, "alpha_x")
        if beta_y is not None:
            positive(beta_y, "beta_y")
        if alpha_g is not None:
            positive(alpha_g, "alpha_g")
        if not (math.isfinite(regularization) and regularization >= 0):
            raise ValueError(f"regularization must be >= 0, got {regularization}")
        self.n_dims = int(n_dims)
        self.n_basis = int(n_basis)
        self.formulation = formulation
        self.alpha_y = float(alpha_y)
        self.beta_y = float(alpha_y / 4.0 if beta_y is None else beta_y)
        self.alpha_x = float(alpha_x)
        self.alpha_g = float(alpha_y / 2.0 if alpha_g is None else alpha_g)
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
        self.fitted = False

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

    def gate(self, s: np.ndarray) -> np.ndarray:
        """The goal-shift gate ``gamma(s)`` of this model's formulation (``dmp._gate``)."""
        return gate(self.formulation, s, self.K, self.D, self.alpha_x)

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
        self, s: np.ndarray, y0: np.ndarray, g: np.ndarray, W: np.ndarray,
        grid: tuple | None = None, forcing: bool = True,
    ) -> np.ndarray:
        """Input ``u(s) = K g - K (g - y0) gamma(s) + forcing``, shape (len(s), n_dims).

        ``g`` may be one goal (n_dims,) or one per sample (len(s), n_dims) (a filtered goal).
        The gated form's forcing term ends at ``s = 1``: its integrators
        (``dmp._transformation``) split there and ask for ``forcing=False`` past it.
        """
        if not forcing:
            F = np.zeros((len(s), self.n_dims))
        elif grid is None:
            x = phase(s, self.alpha_x)
            F = basis_matrix(x, self.centers, self.widths) @ W.T
        else:
            F = self._basis_on_grid(*grid)[1] @ W.T
        u = self.K * g + F * self._scale(y0, g)
        if self.formulation != "ijspeert2013":
            u -= self.K * self.gate(s)[:, None] * (g - y0)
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
        if not np.all(np.isfinite(Y)) or not np.all(np.isfinite(t)):
            raise ValueError("demonstration contains NaN or inf")
        if not np.all(np.diff(t) > 0):
            raise ValueError("t must be strictly increasing")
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
        self.__dict__.pop("demo_weights_", None)  # a fit of one demonstration has no family
        res = _weights.fit_batch(self, t, Y[None], checked=True)
        self.weights = res["weights"][0]
        self.y0, self.goal, self.yd0 = res["y0"][0], res["goal"][0], res["yd0"][0]
        self.duration = float(res["duration"][0])
        self.fitted = True
        return self

    def fit_many(self, ts: Sequence[np.ndarray], Ys: Sequence[np.ndarray]) -> DMP:
        """Learn one DMP from several demonstrations: the family's mean primitive.

        Parameters
        ----------
        ts : sequence of ndarray, each (T_k,)
            Sample times of each demonstration (any lengths, offsets and durations; each is
            resampled to the largest sample count, uniformly over its own span).
        Ys : sequence of ndarray, each (T_k, n_dims)
            Demonstrated positions.

        Returns
        -------
        self
            Weights, start, goal, start velocity and duration are the means over the
            demonstrations; ``demo_weights_`` (N, n_dims, n_basis) the single fits' weights.

        Notes
        -----
        For the gated and Hoffmann formulations the mean of the single fits' weights is the
        joint least-squares fit of all demonstrations on one normalized time grid, each from
        its own start to its own goal (``dmp._many``): the normal equations add up, and the
        forcing scale K is the same in all of them.
        """
        fitted = _many.fit_each(self, ts, [Ys], ["Ys"])
        m = _many.combine(fitted, dict.fromkeys(("weights", "y0", "goal", "yd0", "duration"),
                                                _many.mean0))
        self.weights, self.y0, self.goal, self.yd0 = m["weights"], m["y0"], m["goal"], m["yd0"]
        self.duration = float(m["duration"])
        self.demo_weights_ = np.stack([f.weights for f in fitted])
        self.fitted = True
        return self

    def fit_batch(
        self, t: np.ndarray, Y: np.ndarray, durations: np.ndarray | None = None, chunk: int = 256
    ) -> dict[str, np.ndarray]:
        """Fit many demonstrations ``Y`` (B, T, n_dims) that share this basis and sample count,
        vectorized; the parameters as in :func:`imitate.dmp._weights.fit_batch`.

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
    def _vec(self, v: Any, default: np.ndarray, name: str) -> np.ndarray:
        if v is None:
            return default.copy()
        return finite_vector(v, self.n_dims, name)

    def rollout(
        self,
        dt: float = 0.001,
        start: np.ndarray | None = None,
        goal: np.ndarray | None = None,
        tau: float | None = None,
        duration: float | None = None,
        start_velocity: np.ndarray | None = None,
        extra_time: float = 0.0,
        settle: float | None = None,
        via: Sequence[tuple[float, Any]] | None = None,
        final_velocity: np.ndarray | None = None,
    ) -> tuple[np.ndarray, np.ndarray]:
        """Open-loop rollout on the uniform grid ``t_k = k dt`` covering ``[0, T / tau]``.

        Parameters
        ----------
        dt : float
            Sample interval (s).
        start, goal : ndarray, shape (n_dims,), optional
            New start / goal (default: the demonstrated ones).
        tau : float, optional
            Temporal scaling (default 1): the rollout lasts ``T / tau`` and follows the same
            path.
        duration : float, optional
            Instead of tau: the movement's duration in s (``tau = T / duration``).
        start_velocity : ndarray, optional
            Initial velocity (units/s); default the demonstrated one played at ``tau``.
        extra_time : float
            Seconds to continue past ``T / tau`` (the system keeps converging to the goal).
        settle : float, optional
            Continue past ``T / tau`` (after ``extra_time``) until the distance to the goal
            stays within ``settle`` (units of y), for at most ``10 T / tau`` more.
        via : sequence of (t, point), optional
            Via-points: the rollout passes ``point`` (n_dims,) at ``t`` s from its start
            (``0 < t < T / tau``); the weights are adapted by the smallest change of the
            acceleration that keeps the start, the goal and the end velocity
            (``dmp._via_points``).
        final_velocity : ndarray, shape (n_dims,), optional
            Velocity (units/s) at ``T / tau``, where the goal is reached; past it the DMP keeps
            moving at it (a moving goal, Kober et al. 2010; ``dmp._final_velocity``). Default:
            the reproduction's own, and rest at the goal afterwards. Formulation "gated" only.

        Returns
        -------
        t : ndarray (n,)
            Sample times from 0 (s).
        Y : ndarray (n, n_dims)
            Positions.

        See Also
        --------
        rollout_with_velocity : the same, with the velocities.
        """
        r = self.rollout_with_velocity(dt, start, goal, tau, duration, start_velocity,
                                       extra_time, settle, via, final_velocity)
        return r.t, r.y

    def rollout_with_velocity(
        self,
        dt: float = 0.001,
        start: np.ndarray | None = None,
        goal: np.ndarray | None = None,
        tau: float | None = None,
        duration: float | None = None,
        start_velocity: np.ndarray | None = None,
        extra_time: float = 0.0,
        settle: float | None = None,
        via: Sequence[tuple[float, Any]] | None = None,
        final_velocity: np.ndarray | None = None,
    ) -> Rollout:
        """:meth:`rollout` with the velocities: a :class:`Rollout` ``(t, y, yd)``."""
        return open_loop.rollout(self, dt, start, goal, tau, duration, start_velocity,
                                 extra_time, settle, via, final_velocity)

    def end_velocity(self) -> np.ndarray:
        """The reproduction's velocity at ``T`` (units/s): demonstrated start, goal, tau = 1."""
        return closed.end_velocity(self)

    # -- closed loop -----------------------------------------------------------------------
    def initial_state(
        self,
        start: np.ndarray | None = None,
        goal: np.ndarray | None = None,
        start_velocity: np.ndarray | None = None,
        final_velocity: np.ndarray | None = None,
    ) -> DMPState:
        """State at ``s = 0`` for :meth:`step` (defaults as in :meth:`rollout`, at tau = 1).

        ``final_velocity`` (units/s at tau = 1; :meth:`step` scales it by tau) as in
        :meth:`rollout`.
        """
        return closed.initial_state(self, start, goal, start_velocity, final_velocity)

    def step(
        self, state: DMPState, dt: float, tau: float = 1.0, coupling: np.ndarray | None = None
    ) -> DMPState:
        """Advance a closed-loop rollout by ``dt`` seconds (``dmp._closed_loop``).

        The position and velocity in ``state`` may come from the plant (measured); ``coupling``
        is an external acceleration term (units / s^2) added to ``ydd`` and held over the step.
        The filtered goal moves exactly, ``g_f(s + h) = goal + (g_f(s) - goal) exp(-alpha_g h)``;
        the step is the exact discretization with the input linear over the step. A
        ``state.final_velocity`` ``v_f`` adds ``(v_f - v_1) (q'' + D q' + K q)`` before ``s = 1``
        (``v_1`` = :meth:`end_velocity`) and moves the goal at ``v_f`` after it
        (``dmp._final_velocity``).
        """
        return closed.step(self, state, dt, tau, coupling)

    # -- parameters ------------------------------------------------------------------------
    def get_params(self) -> dict[str, Any]:
        """Plain-dict parameters (keys in ``dmp._dmp_params``); arrays are copies."""
        return _dmp_params.get(self)

    @classmethod
    def from_params(cls, p: dict[str, Any]) -> DMP:
        """Build a model from :meth:`get_params` output (entries may have been changed)."""
        return _dmp_params.build(cls, p)
