"""Conditioning a ProMP on via-points: Gaussian conditioning of its weight distribution.

Paraschos et al. 2013, sec. 2.2, eqs. (5)-(6): observing ``y* = O w + e``, ``e ~ N(0, R)``
(``O`` stacks the rows ``Psi(z_j)^T`` of the observed dimensions at the via-point phases
``z_j``, ``R`` the observation covariances block-diagonally), the weights' posterior is::

    mu'    = mu + Sigma O^T S^-1 (y* - O mu)
    Sigma' = Sigma - Sigma O^T S^-1 O Sigma,        S = O Sigma O^T + R

With the Cholesky factor ``S = L L^T`` (LAPACK ``dpotrf``) and ``X = L^-1 O Sigma``
(``dtrtrs``) this is ``mu' = mu + X^T L^-1 (y* - O mu)``, ``Sigma' = Sigma - X^T X``; numpy
computes ``X.T @ X`` as a symmetric product (BLAS ``syrk``, one triangle mirrored), so
``Sigma'`` is exactly symmetric when ``Sigma`` is (a ProMP's ``weight_cov_`` always is: ``fit``,
``from_params`` and conditioning keep it so, and ``get_params``/``from_params`` round trips
stay bit for bit).
Conditioning on several via-points at once is the same formula with more rows; it equals
conditioning on them one after another (the posterior of a Gaussian does not depend on the
order of independent observations).

``O`` is never formed: the row of dimension ``d`` at phase ``z_j`` is ``psi(z_j)^T`` (the
``n_basis`` basis values) in the weights of dimension ``d`` and zero elsewhere, so the column
of ``Sigma O^T`` for that row is ``Sigma[:, block d] psi(z_j)`` and ``O Sigma O^T`` is the same
contraction applied once more: ``n_w n_basis`` multiplications per dimension and phase,
against ``n_w^2`` per observed value for the dense product. :func:`condition_point` is the
common case, one phase with independent observation variances (:func:`one_point` recognizes
it from :meth:`ProMP.condition`'s arguments at the cost of a few type and shape tests);
:func:`condition_points` takes any phases, dimensions (NaN: free) and covariances.

An exact observation (``R = 0``) makes ``S`` singular when the prior has (almost) no variance
in an observed direction (fewer demonstrations than observed values, two via-points at one
phase). So ``S`` always gets the jitter ``CONDITION_JITTER * diag(O Sigma O^T)``: each observed
value's own prior variance times 1e-12 (per value, so dimensions in different units -- metres
and radians -- are treated alike). Where the prior can reach the via-points, the conditioned
mean passes them to ~1e-12 of the prior's deviation times the condition number of the
correlation matrix of ``S``; where it cannot (a via-point outside the span of the
demonstrations' variation), the jitter acts as a small observation noise and the answer is a
least-squares compromise instead of a failure.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from scipy.linalg import lapack

from imitate.dmp._promp_basis import check_phases

CONDITION_JITTER = 1e-12
_NUMBER = (int, float, np.integer, np.floating)


def psd_matrix(a: Any, n: int, name: str) -> np.ndarray:
    """``a`` as an (n, n) symmetric positive semi-definite matrix (ValueError naming ``name``)."""
    m = np.array(a, dtype=float)
    if m.shape != (n, n):
        raise ValueError(f"{name} must be a scalar or have shape ({n}, {n}), got {m.shape}")
    if not np.all(np.isfinite(m)):
        raise ValueError(f"{name} contains NaN or inf")
    scale = max(float(np.abs(m).max()), 1e-300)
    if np.abs(m - m.T).max() > 1e-10 * scale:
        raise ValueError(f"{name} must be symmetric")
    m = 0.5 * (m + m.T)
    if n and np.linalg.eigvalsh(m).min() < -1e-10 * scale:
        raise ValueError(f"{name} must be positive semi-definite")
    return m


def observation_covs(cov: Any, k: int, n: int, name: str = "cov") -> np.ndarray:
    """Per via-point observation covariances (k, n, n) from None/scalar/(n, n)/(k, n, n)."""
    if cov is None:
        return np.zeros((k, n, n))
    try:
        a = np.array(cov, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be None, a number or a matrix, got {cov!r}") from None
    if a.ndim == 0:
        if not (np.isfinite(a) and a >= 0):
            raise ValueError(f"{name} must be finite and >= 0, got {cov!r}")
        return np.broadcast_to(float(a) * np.eye(n), (k, n, n)).copy()
    if a.ndim == 3:
        if a.shape[0] != k:
            raise ValueError(f"{name} must have one ({n}, {n}) matrix per via-point ({k}), got "
                             f"shape {a.shape}")
        return np.stack([psd_matrix(c, n, f"{name}[{j}]") for j, c in enumerate(a)])
    return np.broadcast_to(psd_matrix(a, n, name), (k, n, n)).copy()


def observed_dims(dims: Any, n_dims: int) -> np.ndarray:
    """The observed dimensions: all (None) or distinct indices in [0, n_dims)."""
    if dims is None:
        return np.arange(n_dims)
    d = np.array(dims).reshape(-1)
    if (d.size == 0 or not np.issubdtype(d.dtype, np.integer) or d.min() < 0
            or d.max() >= n_dims or np.unique(d).size != d.size):
        raise ValueError(f"dims must be distinct integers in [0, {n_dims}), got {dims!r}")
    return d.astype(int)


def plain_variance(cov: Any) -> float | None:
    """``cov`` as one observation variance if it is None (0) or a finite number >= 0, else None
    (a matrix, or a bad value for :func:`observation_covs` to explain)."""
    if cov is None:
        return 0.0
    if isinstance(cov, _NUMBER) and 0.0 <= cov < math.inf:
        return float(cov)
    return None


def one_point(
    z: Any, y: Any, cov: Any, dims: Any, n_dims: int
) -> tuple[float, np.ndarray, float] | None:
    """``(z, y, r)`` when :meth:`ProMP.condition`'s arguments are its common case, else None.

    The common case: one phase ``z`` in [0, 1] given as a number, ``dims`` None, ``y`` of
    shape (n_dims,) or (1, n_dims) and finite, ``cov`` None or a number ``r >= 0``. Anything
    else (including every bad argument) goes through :func:`via_points`, which explains.
    """
    if dims is not None or not isinstance(z, _NUMBER) or not 0.0 <= z <= 1.0:
        return None
    r = plain_variance(cov)
    if r is None:
        return None
    try:
        Y = np.asarray(y, dtype=float)
    except (TypeError, ValueError):
        return None
    if Y.shape not in ((n_dims,), (1, n_dims)) or not math.isfinite(sum(Y.tolist())):
        return None  # NaN (a free value), inf (refused) or an overflowing sum: via_points
    return float(z), Y.reshape(n_dims), r


def via_points(
    z: Any, y: Any, cov: Any, dims: Any, n_dims: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """:meth:`ProMP.condition`'s arguments (its docstring), checked: phases (k,), values
    (k, m) (NaN: free), observation covariances (k, m, m) and the dimensions (m,)."""
    zs = check_phases(z)
    d = observed_dims(dims, n_dims)
    try:
        Y = np.array(y, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"y must be numeric, got {y!r}") from None
    if Y.ndim == 1 and zs.size == 1:
        Y = Y[None]
    elif Y.ndim == 1 and d.size == 1:
        Y = Y[:, None]
    if Y.shape != (zs.size, d.size):
        raise ValueError(f"y must have shape ({zs.size}, {d.size}) for {zs.size} phase(s) and "
                         f"{d.size} dimension(s), got {Y.shape}")
    if np.isinf(Y).any():
        raise ValueError("y contains inf")
    return zs, Y, observation_covs(cov, zs.size, d.size), d


def condition_point(
    mean: np.ndarray, cov: np.ndarray, phi: np.ndarray, y: np.ndarray, r: Any,
    dims: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Posterior of ``w ~ N(mean, cov)`` given the dimensions ``dims`` at one phase.

    ``phi`` (n_basis,) is the basis at the phase, ``y`` (m,) the finite values of ``dims``
    (None: all ``n_dims``, in order), ``r`` their observation variances (a number or (m,),
    independent values: ``R = diag(r)``).
    """
    n_basis, n_w = phi.size, mean.size
    n_dims = n_w // n_basis
    if dims is None:
        SOt = cov.reshape(n_w * n_dims, n_basis).dot(phi).reshape(n_w, n_dims)
        S = phi.dot(SOt.reshape(n_dims, n_basis, n_dims))
        resid = y - mean.reshape(n_dims, n_basis).dot(phi)
    else:
        SOt = cov.reshape(n_w, n_dims, n_basis)[:, dims].dot(phi)
        S = phi.dot(SOt.reshape(n_dims, n_basis, -1)[dims])
        resid = y - mean.reshape(n_dims, n_basis)[dims].dot(phi)
    return posterior(mean, cov, SOt, S, resid, r)


def condition_points(
    mean: np.ndarray, cov: np.ndarray, Phi: np.ndarray, y: np.ndarray, covs: np.ndarray,
    dims: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Posterior of ``w ~ N(mean, cov)`` given the non-NaN entries of ``y``.

    ``Phi`` (k, n_basis) is the basis at the via-points, ``y`` (k, len(dims)) the values of
    the dimensions ``dims`` (NaN: not observed), ``covs`` (k, len(dims), len(dims)) their
    observation covariances (independent between via-points).
    """
    n_basis, n_w = Phi.shape[1], mean.size
    n_dims = n_w // n_basis
    j, p = np.nonzero(~np.isnan(y))  # observed entries (via-point, column), row-major
    if j.size == 0:
        raise ValueError("y has no observed value (all NaN)")
    d = dims[p]
    # Sigma O^T: column (j, d) is Sigma[:, block d] psi(z_j); O Sigma O^T likewise on its rows
    SOt = (cov.reshape(n_w * n_dims, n_basis) @ Phi.T).reshape(n_w, n_dims, -1)[:, d, j]
    S = (Phi @ SOt.reshape(n_dims, n_basis, j.size))[d, j]
    resid = y[j, p] - (Phi @ mean.reshape(n_dims, n_basis).T)[j, d]
    R = np.where(j[:, None] == j[None, :], covs[j[:, None], p[:, None], p[None, :]], 0.0)
    return posterior(mean, cov, SOt, S, resid, R)


def posterior(
    mean: np.ndarray, cov: np.ndarray, SOt: np.ndarray, S: np.ndarray, resid: np.ndarray,
    R: Any,
) -> tuple[np.ndarray, np.ndarray]:
    """Eqs. (5)-(6) with the jitter of the module docstring, by the Cholesky factor of ``S``.

    ``SOt = Sigma O^T`` (n_w, n), ``S = O Sigma O^T`` (n, n; may be overwritten),
    ``resid = y* - O mu`` (n,), ``R`` the observation covariance (n, n), or variances (a number
    or (n,)).
    """
    n = S.shape[0]
    if isinstance(R, np.ndarray) and R.ndim == 2:
        jitter = CONDITION_JITTER * S.diagonal()
        S = S + R  # contiguous: reshape(-1) is a view
        S.reshape(-1)[:: n + 1] += jitter
    else:
        flat = S.reshape(-1)  # a copy unless S is contiguous: either way the one factored
        diag = flat[:: n + 1]
        diag += CONDITION_JITTER * diag + R
        S = flat.reshape(n, n)
    L, info = lapack.dpotrf(S, lower=1, clean=1)
    if info != 0:
        raise ValueError("cannot condition: the ProMP has no variance at the via-points and the "
                         "observation is exact (give cov > 0)")
    X, _ = lapack.dtrtrs(L, SOt.T, lower=1)  # L^-1 O Sigma, (n, n_w)
    v, _ = lapack.dtrtrs(L, resid, lower=1)
    XtX = X.T @ X  # numpy: BLAS syrk, exactly symmetric
    return mean + X.T.dot(v), np.subtract(cov, XtX, out=XtX)
