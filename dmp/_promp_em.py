"""Expectation-maximization for a ProMP's weight distribution (``ProMP(method="em")``).

The hierarchical model of Lazaric & Ghavamzadeh 2010 (sec. 3.2) as movement_primitives'
``ProMP.imitate`` implements it, so that its numbers are reproduced: demonstration ``k`` (``T_k``
samples, ``n_dims`` dimensions stacked dimension-major into ``y_k``) has weights
``w_k ~ N(mu, Sigma)`` and ``H y_k = H Psi_k^T w_k + eps``, ``eps ~ N(0, v I)``, with the AR(1)
differencing matrix ``H`` (per dimension ``H_ii = 1``, ``H_i,i+1 = -gamma``, ``gamma = 0.7``;
the paper's ``P = I``, all hyper-priors 0). Starting from ``mu = 0, Sigma = I, v = 1``:

E-step (per demonstration)::

    C_k = pinv(A_k / v + pinv(Sigma)),    m_k = C_k (b_k / v + pinv(Sigma) mu)
    A_k = Psi_k H^T H Psi_k^T,    b_k = Psi_k H^T H y_k

M-step::

    mu = mean_k m_k,    Sigma = (sum_k (m_k - mu)(m_k - mu)^T + sum_k C_k) / N
    v  = sum_k [tr(A_k C_k) + |H y_k|^2 - 2 b_k^T m_k + m_k^T A_k m_k]
         / (||M||_F N n_dims n_samples + 2)

where ``M`` is the (N, n_weights) matrix of the ``m_k`` and ``n_samples = sum_k T_k``: that
denominator is movement_primitives' (its source marks it "why these factors?"; the line it
left commented out divides by ``n_dims n_samples + 2``, the number of observations + 2).
Iterate until ``|mu - mu_old| < min_delta`` or ``n_iter`` iterations. movement_primitives
inverts with ``pinv``; here the matrices are
inverted by LU once a Cholesky factorization has shown them positive definite (the same to
round-off), with numpy's ``pinv`` (``rcond = 1e-15``, as there) as the fallback.

Efficiency: ``H`` and ``Psi_k`` are block diagonal with one identical block per dimension, and
``H`` is bidiagonal, so with ``Phi_k`` the (T_k, n_basis) basis at the demonstration's phases
``A_k = I_{n_dims} (x) (H_1 Phi_k)^T (H_1 Phi_k)`` is one (n_basis, n_basis) block computed
with ``H_1 Phi_k = Phi_k[i] - gamma Phi_k[i + 1]`` -- never the dense (n_dims T_k)^2
matrices; the inverse of ``Sigma`` is computed once per iteration (not twice per
demonstration), and the posterior covariance once per distinct sampling grid (demonstrations
with the same phases share ``A_k``), all of them in one batched call.

References
----------
.. [1] Lazaric, A., Ghavamzadeh, M. (2010). Bayesian multi-task reinforcement learning.
   *ICML 2010*, 599-606. <https://hal.inria.fr/inria-00475214/document>
.. [2] Paraschos, A., Daniel, C., Peters, J., Neumann, G. (2013). Probabilistic movement
   primitives. *NeurIPS 26*.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

EM_GAMMA = 0.7


class EMResult(NamedTuple):
    """Weight mean (n_weights,), covariance (n_weights, n_weights), noise variance ``v`` and
    the number of iterations run."""

    mean: np.ndarray
    cov: np.ndarray
    variance: float
    n_iter: int


def inv_pd(M: np.ndarray) -> np.ndarray:
    """Inverse of symmetric positive definite matrices (batched over leading axes).

    LU (``numpy.linalg.inv``) once a Cholesky factorization has shown them positive definite
    -- then equal to movement_primitives' ``pinv`` to round-off, and several times faster;
    numpy's ``pinv`` (``rcond = 1e-15``, as there) otherwise.
    """
    try:
        np.linalg.cholesky(M)
    except np.linalg.LinAlgError:
        return np.linalg.pinv(M, hermitian=True)
    X = np.linalg.inv(M)
    return 0.5 * (X + np.swapaxes(X, -1, -2))


def _differenced(X: np.ndarray, gamma: float) -> np.ndarray:
    """``H_1 X`` for the bidiagonal ``H_1`` (rows ``X_i - gamma X_{i+1}``, the last kept)."""
    out = X.copy()
    out[:-1] -= gamma * X[1:]
    return out


def em(
    Phis: Sequence[np.ndarray], Ys: Sequence[np.ndarray], n_iter: int, min_delta: float,
    gamma: float = EM_GAMMA,
) -> EMResult:
    """Run the EM of the module docstring.

    Parameters
    ----------
    Phis : sequence of ndarray, shape (T_k, n_basis)
        Each demonstration's basis at its phases.
    Ys : sequence of ndarray, shape (T_k, n_dims)
        The demonstrations.
    n_iter : int
        Maximum number of iterations.
    min_delta : float
        Stop when the weight mean moved by less (Euclidean norm).
    gamma : float
        Coefficient of the differencing matrix.

    Returns
    -------
    EMResult
    """
    n = len(Ys)
    n_dims = Ys[0].shape[1]
    n_basis = Phis[0].shape[1]
    nw = n_dims * n_basis
    groups: dict[bytes, int] = {}
    blocks, group_of, bs, rr = [], np.empty(n, dtype=int), np.empty((n, nw)), np.empty(n)
    for k, (Phi, Y) in enumerate(zip(Phis, Ys, strict=True)):
        HPhi = _differenced(Phi, gamma)
        HY = _differenced(Y, gamma)
        A = HPhi.T @ HPhi
        key = A.tobytes()
        if key not in groups:
            groups[key] = len(blocks)
            blocks.append(A)
        group_of[k] = groups[key]
        bs[k] = (HPhi.T @ HY).T.reshape(-1)  # dimension-major, like the weights
        rr[k] = float(np.sum(HY * HY))
    A_g = np.stack(blocks)  # (G, n_basis, n_basis)
    counts = np.bincount(group_of, minlength=len(blocks)).astype(float)
    eye_d = np.eye(n_dims)
    A_full = np.einsum("de,gij->gdiej", eye_d, A_g).reshape(len(blocks), nw, nw)
    n_samples = float(sum(Y.shape[0] for Y in Ys))

    mu, Sigma, v = np.zeros(nw), np.eye(nw), 1.0
    iterations = 0
    for _ in range(int(n_iter)):
        iterations += 1
        mu_old = mu
        P = inv_pd(Sigma)
        C_g = inv_pd(A_full / v + P)  # (G, nw, nw)
        rhs = bs / v + P @ mu  # (N, nw)
        m = np.einsum("kij,kj->ki", C_g[group_of], rhs)
        mu = m.mean(axis=0)
        centered = m - mu
        Sigma = (centered.T @ centered + np.einsum("g,gij->ij", counts, C_g)) / n
        # sum_k tr(A_k C_k) and m_k^T A_k m_k with A_k block diagonal
        C4 = C_g.reshape(len(blocks), n_dims, n_basis, n_dims, n_basis)
        tr = np.einsum("g,gij,gdidj->", counts, A_g, C4)
        mr = m.reshape(n, n_dims, n_basis)
        quad = np.einsum("kdi,kij,kdj->", mr, A_g[group_of], mr)
        total = tr + rr.sum() - 2.0 * np.einsum("ki,ki->", bs, m) + quad
        v = float(total / (np.linalg.norm(m) * n * n_dims * n_samples + 2.0))
        if np.linalg.norm(mu - mu_old) < min_delta:
            break
    Sigma = 0.5 * (Sigma + Sigma.T)
    return EMResult(mu, Sigma, v, iterations)
