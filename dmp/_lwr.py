"""Locally weighted regression (LWR) for task-specific generalization of DMP parameters.

The seed's formulation (Atkeson, Moore & Schaal 1997, "Locally weighted learning"; used for
DMP generalization by Ude, Gams, Asfour & Morimoto 2010, "Task-specific generalization of
discrete and periodic dynamic movement primitives", IEEE T-RO 26(5)): for a query x_q, with the
library inputs as rows of X extended by a bias column, X_b = [X 1],

    w_k    = exp(-1/2 (x_k - x_q)^T D (x_k - x_q))            (Gaussian weight, metric D)
    beta_q = (X_b^T W X_b)^-1 X_b^T W y,    W = diag(w_k)
    y_q    = [x_q^T 1] beta_q.

What this module adds to the seed, and why:

* **Ridge on the slopes, not on the bias.**  With few demonstrations (n <= d + 1, or all weight
  on fewer than d + 1 of them) X_b^T W X_b is singular.  We solve

      beta_q = (X_b^T W X_b + lambda R)^-1 X_b^T W y,   R = diag(s_1^2, ..., s_d^2, 0),

  where s_j is the spread (standard deviation) of input j (generally R_jj = 1 / M_jj, M the
  base metric below), so that lambda is dimensionless: it is the weight of a pseudo-observation
  (at unit kernel weight, in standardized units) that pulls each slope to zero.  A constant
  input (s_j = 0) gets R_jj = 1: its slope is not identifiable from the data, and any positive
  penalty sets it to exactly 0.  The bias is not
  penalized, so a query far from every demonstration falls back to the kernel-weighted mean
  instead of to zero.  lambda = 0 is the seed's formula exactly.
* **Underflow.**  The weights are computed as exp(l_k - m) with l_k the log-weight and
  m = max_k l_k, and the penalty is scaled by exp(-m) (capped at exp(700)).  Both sides of the
  normal equations are multiplied by the same factor exp(-m), so beta_q is unchanged
  mathematically, but a query far from the library no longer makes every weight 0.
* **Equivalent kernel.**  The prediction is linear in y:  y_q = l(x_q)^T Y  with
  l(x_q) = W X_b (X_b^T W X_b + lambda R)^-1 [x_q; 1].  Many queries and many outputs are then
  one batched solve and one matrix product (``smoother``).
* **Bandwidth by leave-one-out.**  D = M / h^2 with the base metric M = diag(1/s_j^2) (or one the
  caller gives) and the bandwidth h chosen from a grid (h = inf is D = 0: global ridge-linear
  regression) by the leave-one-out error.  LOO for demonstration i means: the query is x_i and
  demonstration i is removed from the local fit (its own weight, which is the largest,
  w_ii = 1, is set to 0); the others keep their weights w_k(x_i) and the penalty is unchanged.
  Setting one weight of a weighted least-squares problem to zero is a rank-one update, so
  (Sherman-Morrison) the held-out residual is the in-sample residual over (1 - H_ii), with
  H_ii = l_i(x_i) the diagonal of the smoother matrix:

      y_i - y_hat_{-i}(x_i) = (y_i - y_hat(x_i)) / (1 - H_ii).

  Where H_ii > 1 - 1e-8 (all kernel weight on the point itself; the closed form divides by
  ~0) the point is refitted explicitly without itself.  The LOO error is the mean over
  demonstrations of the squared residual summed over outputs, each output divided by its
  spread (so that DMP weights, goals in metres and durations in seconds count alike; constant
  outputs count zero), or, when the caller gives one, r_i^T M r_i with an output metric M.
  The hyper-parameters (metric, lambda, R) are those of the full library in every held-out
  fit.  Bandwidth and lambda are searched jointly on a grid; for libraries larger than
  ``max_loo`` the criterion is averaged over a fixed (seeded) subset of held-out points.
* **Cost.**  Squared distances and X_b^T W X_b are matrix products (the distance expanded
  about the library mean), so one query against n demonstrations with p outputs costs
  O(n (d + 1)^2 + n p).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

#: Default bandwidth grid, in units of the input spread (D = M / h^2); inf = global linear.
DEFAULT_BANDWIDTHS: tuple[float, ...] = (*np.geomspace(0.1, 10.0, 25).tolist(), np.inf)

_CHUNK = 1 << 22  # queries x library points per block in predict (32 MB of kernel)
_EXP_CAP = 700.0  # exp(700) ~ 1e304: largest penalty scale before overflow


def _spread(A: np.ndarray) -> np.ndarray:
    """Per-column standard deviation, 0 for constant columns."""
    s = A.std(axis=0)
    return np.where(s > 1e-12 * np.maximum(1.0, np.abs(A).max(axis=0)), s, 0.0)


def _as_2d(a: Any, name: str) -> np.ndarray:
    a = np.asarray(a, dtype=float)
    if a.ndim == 1:
        a = a[:, None]
    if a.ndim != 2:
        raise ValueError(f"{name} must be 1-D or 2-D, got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name} contains NaN or inf")
    return a


class LWR:
    """Locally weighted (ridge) regression with a Gaussian kernel and LOO-chosen bandwidth.

    Parameters
    ----------
    bandwidth : float or "loo"
        h in D = M / h^2 (``np.inf`` for global linear regression), or ``"loo"`` to choose it
        from ``bandwidths`` by leave-one-out error.
    regularization : float or sequence of float
        lambda of the slope ridge (dimensionless, see module docstring); a sequence is searched
        jointly with the bandwidth by leave-one-out error.
    metric : ndarray, shape (d, d), optional
        Base metric M.  Default diag(1 / s_j^2), s_j the spread of input j (0 for constant
        inputs, which then do not affect the weights).  For inputs that are positions,
        :func:`isotropic_metric` (one length scale per 3-D block) keeps a coordinate that
        barely varies (marker noise) from counting as much as one that does.
    bandwidths : sequence of float
        Grid for ``bandwidth="loo"``.
    max_loo : int
        Libraries larger than this evaluate the leave-one-out criterion on a fixed random
        subset (seed 0) of this many held-out demonstrations: the criterion is a mean over
        held-out points, and each costs O(n p); a subset estimates it without bias.

    Attributes (after ``fit``)
    --------------------------
    metric_ : ndarray (d, d)       the metric D = M / h^2 actually used
    bandwidth_ : float             the chosen h
    regularization_ : float        the chosen lambda
    loo_error_ : float             standardized LOO mean squared error at the chosen values
    """

    def __init__(
        self,
        bandwidth: float | str = "loo",
        regularization: float | Sequence[float] = 1e-3,
        metric: np.ndarray | None = None,
        bandwidths: Sequence[float] = DEFAULT_BANDWIDTHS,
        max_loo: int = 250,
    ) -> None:
        if isinstance(bandwidth, str) and bandwidth != "loo":
            raise ValueError(f"bandwidth must be a positive number or 'loo', not {bandwidth!r}")
        if not isinstance(bandwidth, str) and not bandwidth > 0:
            raise ValueError(f"bandwidth must be positive, got {bandwidth}")
        regs = np.atleast_1d(np.asarray(regularization, dtype=float))
        if regs.size == 0 or np.any(~np.isfinite(regs)) or np.any(regs < 0):
            raise ValueError("regularization must be finite and >= 0")
        bws = np.asarray(bandwidths, dtype=float)
        if bws.size == 0 or np.any(~(bws > 0)):
            raise ValueError("bandwidths must be positive")
        self.bandwidth = bandwidth
        self.regularization = regularization
        self.metric = None if metric is None else np.asarray(metric, dtype=float)
        self.bandwidths = bws
        if int(max_loo) < 1:
            raise ValueError(f"max_loo must be >= 1, got {max_loo}")
        self.max_loo = int(max_loo)

    # ------------------------------------------------------------------ fitting
    def fit(self, X: np.ndarray, Y: np.ndarray, output_metric: np.ndarray | None = None) -> LWR:
        """Store the library (X, Y) and choose bandwidth / regularization.

        Parameters
        ----------
        X : ndarray, shape (n, d) or (n,)
            Task parameters of the n demonstrations.
        Y : ndarray, shape (n, p) or (n,)
            What is predicted (e.g. a whole DMP parameter vector per demonstration).
        output_metric : ndarray, shape (p, p), optional
            PSD matrix M of the leave-one-out criterion mean_i r_i^T M r_i (r_i the held-out
            residual of demonstration i).  Default diag(1 / s_j^2) (s_j the spread of output j;
            0 for constant outputs).  A caller that knows what an output error costs (e.g. the
            trajectory error a DMP parameter error causes) passes it here.
        """
        X = _as_2d(X, "X")
        Y = _as_2d(Y, "Y")
        if X.shape[0] != Y.shape[0]:
            raise ValueError(f"X has {X.shape[0]} rows but Y has {Y.shape[0]}")
        if X.shape[0] < 1:
            raise ValueError("need at least one demonstration")
        d = X.shape[1]
        self.X_, self.Y_ = X, Y
        self.scale_ = _spread(X)
        if self.metric is None:
            inv = np.zeros(d)
            nz = self.scale_ > 0
            inv[nz] = 1.0 / self.scale_[nz] ** 2
            base = np.diag(inv)
        else:
            base = self.metric
            if base.shape != (d, d) or not np.allclose(base, base.T):
                raise ValueError(f"metric must be a symmetric ({d}, {d}) matrix")
            if np.linalg.eigvalsh(base).min() < -1e-12 * max(1.0, np.abs(base).max()):
                raise ValueError("metric must be positive semi-definite")
        self.base_metric_ = base
        # slope ridge in the metric's units: R_jj = 1 / M_jj (= s_j^2 for the default metric)
        mdiag = np.diag(base)
        self.penalty_ = np.append(np.where(mdiag > 0, 1.0 / np.where(mdiag > 0, mdiag, 1.0),
                                           1.0), 0.0)
        self.output_scale_ = _spread(Y)
        if output_metric is not None:
            output_metric = np.asarray(output_metric, dtype=float)
            if output_metric.shape != (Y.shape[1], Y.shape[1]):
                raise ValueError(f"output_metric must be ({Y.shape[1]}, {Y.shape[1]}), "
                                 f"got {output_metric.shape}")
        self.output_metric_ = output_metric
        n = X.shape[0]
        if n > self.max_loo:  # a fixed (seeded) subset of held-out points for large libraries
            pick = np.random.default_rng(0).choice(n, self.max_loo, replace=False)
            self.loo_index_ = np.sort(pick)
        else:
            self.loo_index_ = np.arange(n)
        regs = np.atleast_1d(np.asarray(self.regularization, dtype=float))
        bws = self.bandwidths if self.bandwidth == "loo" else np.array([float(self.bandwidth)])
        best = None
        results = {}
        for h in bws:
            D = base * 0.0 if np.isinf(h) else base / h**2
            Ls = (self._kernels(X[self.loo_index_], D, regs) if X.shape[0] > 1
                  else [None] * len(regs))
            for lam, L in zip(regs, Ls, strict=True):
                results[(float(lam), float(h))] = (self._loo(D, float(lam), L), D)
        for lam in regs:  # same order of preference as before: smallest lambda, then h
            for h in bws:
                err, D = results[(float(lam), float(h))]
                if best is None or err < best[0] - 1e-12 * abs(best[0]):
                    best = (err, float(h), float(lam), D)
        self.loo_error_, self.bandwidth_, self.regularization_, self.metric_ = best
        return self

    # ------------------------------------------------------------------ core
    def _kernel(self, Xq: np.ndarray, D: np.ndarray, lam: float,
                exclude: np.ndarray | None = None) -> np.ndarray:
        """Equivalent kernel L (m, n): prediction = L @ Y.  See module docstring."""
        return self._kernels(Xq, D, (lam,), exclude)[0]

    def _design(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Cached: library mean, centered X, X_b = [X 1] and the rows' outer products."""
        cache = getattr(self, "_cache", None)
        if cache is None or cache[0] is not self.X_:
            X = self.X_
            n, d = X.shape
            c = X.mean(axis=0)
            Xb = np.concatenate([X, np.ones((n, 1))], axis=1)
            outer = (Xb[:, :, None] * Xb[:, None, :]).reshape(n, (d + 1) ** 2)
            cache = (X, c, X - c, Xb, outer)
            self._cache = cache
        return cache[1:]

    def _kernels(self, Xq: np.ndarray, D: np.ndarray, lams: Sequence[float],
                 exclude: np.ndarray | None = None) -> list[np.ndarray]:
        """Equivalent kernels for several ridge values (weights and X^T W X computed once).

        ``exclude[k]``: index of a library point whose weight is 0 for query k (its own).
        """
        d = self.X_.shape[1]
        # squared Mahalanobis distances by one matrix product, about the library mean (so that
        # the expansion x^T D x - 2 q^T D x + q^T D q does not lose digits far from the origin)
        c, Xc, Xb, outer = self._design()
        Qc = Xq - c
        XD = Xc @ D
        d2 = (np.sum(XD * Xc, axis=1)[None, :] - 2.0 * (Qc @ XD.T)
              + np.sum((Qc @ D) * Qc, axis=1)[:, None])
        logw = -0.5 * np.maximum(d2, 0.0)
        if exclude is not None:
            logw[np.arange(len(exclude)), exclude] = -np.inf
        m = logw.max(axis=1, keepdims=True)                          # (m, 1)
        w = np.exp(logw - m)
        A0 = (w @ outer).reshape(-1, d + 1, d + 1)                   # X_b^T W X_b
        qb = np.concatenate([Xq, np.ones((Xq.shape[0], 1))], axis=1)
        scale = np.exp(np.minimum(-m, _EXP_CAP))[:, :, None] * np.diag(self.penalty_)
        out = []
        for lam in lams:
            z = _solve(A0 + lam * scale, qb)                         # A^-1 [x_q; 1]
            out.append(w * (z @ Xb.T))                               # (m, n)
        return out

    def _loo(self, D: np.ndarray, lam: float, L: np.ndarray | None = None) -> float:
        resid = self._loo_residuals(D, lam, L)
        if self.output_metric_ is not None:
            return float(np.mean(np.einsum("ij,jk,ik->i", resid, self.output_metric_, resid)))
        sc = self.output_scale_
        nz = sc > 0
        if not nz.any():
            return 0.0
        return float(np.mean(np.sum((resid[:, nz] / sc[nz]) ** 2, axis=1)))

    def _loo_residuals(self, D: np.ndarray, lam: float, L: np.ndarray | None = None
                       ) -> np.ndarray:
        """y_i - y_hat_{-i}(x_i) for every demonstration, closed form where it is defined."""
        X, Y = self.X_, self.Y_
        n = X.shape[0]
        idx = self.loo_index_
        if n < 2:
            return np.zeros((idx.size, Y.shape[1]))
        if L is None:
            L = self._kernel(X[idx], D, lam)
        H = L[np.arange(idx.size), idx]
        resid = Y[idx] - L @ Y
        bad = H > 1.0 - 1e-8
        ok = ~bad
        resid[ok] /= (1.0 - H[ok])[:, None]
        if bad.any():
            Lx = self._kernel(X[idx[bad]], D, lam, exclude=idx[bad])
            resid[bad] = Y[idx[bad]] - Lx @ Y
        return resid

    # ------------------------------------------------------------------ public API
    def _check_fitted(self) -> None:
        if not hasattr(self, "metric_"):
            raise ValueError("LWR is not fitted: call fit(X, Y) first")

    def _queries(self, Xq: np.ndarray) -> tuple[np.ndarray, bool]:
        self._check_fitted()
        a = np.asarray(Xq, dtype=float)
        d = self.X_.shape[1]
        single = a.ndim == 1 and (d > 1 or a.size == 1) and a.size == d
        a = a.reshape(1, d) if single else _as_2d(a, "Xq")
        if a.shape[1] != d:
            raise ValueError(f"queries have {a.shape[1]} columns, the library has {d}")
        return a, single

    def smoother(self, Xq: np.ndarray) -> np.ndarray:
        """Equivalent kernel L, shape (m, n): ``predict(Xq) == smoother(Xq) @ Y``."""
        q, _ = self._queries(Xq)
        return self._kernel(q, self.metric_, self.regularization_)

    def predict(self, Xq: np.ndarray) -> np.ndarray:
        """Predictions [x_q^T 1] beta_q for one query (d,) -> (p,) or many (m, d) -> (m, p)."""
        q, single = self._queries(Xq)
        step = max(1, _CHUNK // self.X_.shape[0])  # bounded (m, n, d+1) temporaries
        out = np.concatenate([self._kernel(q[i:i + step], self.metric_, self.regularization_)
                              @ self.Y_ for i in range(0, q.shape[0], step)])
        return out[0] if single else out

    def loo_error(self) -> float:
        """Standardized leave-one-out mean squared error at the chosen bandwidth."""
        self._check_fitted()
        return float(self.loo_error_)

    def loo_predictions(self) -> np.ndarray:
        """y_hat_{-i}(x_i), shape (n, p): each demonstration predicted without itself.

        For a library larger than ``max_loo``: the rows of ``loo_index_`` only.
        """
        self._check_fitted()
        return self.Y_[self.loo_index_] - self._loo_residuals(self.metric_, self.regularization_)

    def get_params(self) -> dict[str, Any]:
        """Everything ``from_params`` needs to predict bit-identically (numpy arrays, floats)."""
        self._check_fitted()
        return {
            "X": self.X_.copy(), "Y": self.Y_.copy(), "metric": self.metric_.copy(),
            "base_metric": self.base_metric_.copy(), "bandwidth": self.bandwidth_,
            "regularization": self.regularization_, "input_scale": self.scale_.copy(),
            "penalty": self.penalty_.copy(),
            "output_scale": self.output_scale_.copy(), "loo_error": self.loo_error_,
        }

    @classmethod
    def from_params(cls, params: dict[str, Any]) -> LWR:
        """Rebuild a fitted LWR from ``get_params()`` (no refitting)."""
        try:
            X = _as_2d(params["X"], "X")
            Y = _as_2d(params["Y"], "Y")
            d = X.shape[1]
            obj = cls(bandwidth=float(params["bandwidth"]),
                      regularization=float(params["regularization"]))
            obj.X_, obj.Y_ = X, Y
            obj.metric_ = np.asarray(params["metric"], dtype=float).reshape(d, d)
            obj.base_metric_ = np.asarray(params["base_metric"], dtype=float).reshape(d, d)
            obj.scale_ = np.asarray(params["input_scale"], dtype=float).reshape(d)
            obj.penalty_ = np.asarray(params["penalty"], dtype=float).reshape(d + 1)
            obj.output_scale_ = np.asarray(params["output_scale"], dtype=float).reshape(-1)
            obj.bandwidth_ = float(params["bandwidth"])
            obj.regularization_ = float(params["regularization"])
            obj.loo_error_ = float(params["loo_error"])
            obj.output_metric_ = None
            obj.max_loo = max(X.shape[0], 1)
            obj.loo_index_ = np.arange(X.shape[0])
        except KeyError as e:
            raise ValueError(f"LWR parameters lack {e.args[0]!r}") from None
        if X.shape[0] != Y.shape[0] or obj.output_scale_.size != Y.shape[1]:
            raise ValueError("LWR parameters have inconsistent shapes")
        return obj


def isotropic_metric(X: np.ndarray, groups: Sequence[Sequence[int]] | None = None) -> np.ndarray:
    """Base metric with one length scale per group of columns: M = I / mean_j(s_j^2) per group.

    Parameters
    ----------
    X : ndarray (n, d)
        Library inputs.
    groups : sequence of column-index sequences, optional
        E.g. [[0, 1, 2], [3, 4, 5]] for an object position followed by a start position;
        columns in no group are standardized individually.  Default: one group of all columns.
    """
    X = _as_2d(X, "X")
    d = X.shape[1]
    s2 = _spread(X) ** 2
    inv = np.where(s2 > 0, 1.0 / np.where(s2 > 0, s2, 1.0), 0.0)
    for g in [list(range(d))] if groups is None else groups:
        idx = np.asarray(list(g), dtype=int)
        v = s2[idx].mean() if idx.size else 0.0
        inv[idx] = 1.0 / v if v > 0 else 0.0
    return np.diag(inv)


def _solve(A: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Batched solve A z = b, (m, k, k) and (m, k); least squares for a singular A."""
    try:
        return np.linalg.solve(A, b[:, :, None])[:, :, 0]
    except np.linalg.LinAlgError:
        out = np.empty_like(b)
        for i in range(A.shape[0]):
            out[i] = np.linalg.lstsq(A[i], b[i], rcond=None)[0]
        return out
