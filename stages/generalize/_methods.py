"""Predictors of a DMP parameter row from a task parameter: LWR, GPR and the three baselines.

All act on the matrix P of :mod:`stages.generalize._library`, where the position goal is stored
relative to the task position when the task has one.  Then

* ``nearest`` -- the nearest demonstration's parameters with the DMP's own goal change: its goal
  offset from the object is kept, i.e. g = g_nn + (x_q - x_nn) (the goal moves with the task
  parameter), everything else (weights, duration, orientation goal) as demonstrated;
* ``mean`` -- the mean of the library's parameters (mean weights, mean duration) with the goal
  change: g = x_q + mean_k (g_k - x_k);
* ``linear`` -- global linear regression of every parameter on the task parameter (the LWR with
  D = 0, slope ridge chosen by leave-one-out);
* ``lwr`` -- locally weighted regression (:class:`dmp._lwr.LWR`), bandwidth and ridge chosen by
  leave-one-out;
* ``gpr`` -- Gaussian process regression (:mod:`stages.generalize._gpr`), hyperparameters by
  marginal likelihood, with a predictive standard deviation.

``promp`` (ProMP conditioning on the task parameter) works on trajectories, not on P: it lives in
:mod:`stages.generalize._promp_method`.

Distances for ``nearest`` use the same base metric as the LWR: one length scale per group of
task columns (``groups``, e.g. one per 3-D position: ``dmp._lwr.isotropic_metric``), or
diag(1 / s_j^2) when no groups are given.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from imitate.dmp import LWR, isotropic_metric
from imitate.stages.generalize._gpr import BlockGPR

#: every generalization method (``--method``); the first four learn, the last three are baselines
METHODS = ("lwr", "gpr", "promp", "nearest", "mean", "linear")
#: the methods that predict a row of P (``promp`` predicts a trajectory)
ROW_METHODS = ("lwr", "gpr", "nearest", "mean", "linear")
#: ridge grid searched by leave-one-out (dimensionless, see dmp._lwr)
REGULARIZATION_GRID = (1e-6, 1e-4, 1e-2, 1.0, 1e2)


class Predictor:
    """``fit(X, P)`` then ``predict(Xq)`` -> rows of P; ``method`` one of :data:`METHODS`."""

    def __init__(self, method: str = "lwr", regularization: Any = REGULARIZATION_GRID,
                 bandwidth: Any = "loo", groups: list[list[int]] | None = None,
                 blocks: list[slice] | None = None) -> None:
        if method not in ROW_METHODS:
            raise ValueError(f"method must be one of {ROW_METHODS}, not {method!r}")
        self.method = method
        self.regularization = regularization
        self.bandwidth = bandwidth
        self.groups = groups
        self.blocks = blocks  # gpr: column blocks with hyperparameters of their own

    def fit(self, X: np.ndarray, P: np.ndarray, output_metric: np.ndarray | None = None
            ) -> Predictor:
        """Learn from task parameters X (n, d) and parameter rows P (n, p).

        ``output_metric`` (p, p): the LWR's leave-one-out criterion (``dmp._lwr.LWR.fit``).
        """
        X = np.asarray(X, float)
        P = np.asarray(P, float)
        if X.ndim != 2 or P.ndim != 2 or X.shape[0] != P.shape[0]:
            raise ValueError(f"X {X.shape} and P {P.shape} must be (n, d) and (n, p)")
        self.X_, self.P_ = X, P
        groups = self.groups if self.groups is not None else [[j] for j in range(X.shape[1])]
        self.metric_ = isotropic_metric(X, groups)
        self.inv_scale_ = np.sqrt(np.diag(self.metric_))
        if self.method in ("lwr", "linear"):
            bw = np.inf if self.method == "linear" else self.bandwidth
            self.lwr_ = LWR(bandwidth=bw, regularization=self.regularization,
                            metric=self.metric_).fit(X, P, output_metric=output_metric)
        elif self.method == "gpr":
            self.gpr_ = BlockGPR(self.inv_scale_, self.blocks).fit(X, P)
        return self

    def predict(self, Xq: np.ndarray) -> np.ndarray:
        Xq = np.atleast_2d(np.asarray(Xq, float))
        if self.method in ("lwr", "linear"):
            return self.lwr_.predict(Xq)
        if self.method == "gpr":
            return self.gpr_.predict(Xq)
        if self.method == "mean":
            return np.repeat(self.P_.mean(axis=0, keepdims=True), Xq.shape[0], axis=0)
        d = (((self.X_[None] - Xq[:, None]) * self.inv_scale_) ** 2).sum(axis=2)
        return self.P_[np.argmin(d, axis=1)]

    def predict_std(self, Xq: np.ndarray) -> np.ndarray | None:
        """Predictive standard deviation of the rows (GPR only; None for the others)."""
        if self.method != "gpr":
            return None
        return self.gpr_.predict_std(np.atleast_2d(np.asarray(Xq, float)))
