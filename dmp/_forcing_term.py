"""Basis functions of the forcing term: centers, widths and the normalized basis matrix.

The forcing term of a DMP (Ijspeert et al. 2013, eq. 3) is a normalized mixture of Gaussians in
the phase x,

    f(x) = (sum_i psi_i(x) w_i / sum_i psi_i(x)) x [scale],   psi_i(x) = exp(-h_i (x - c_i)^2).

Centers are spaced evenly in normalized time: ``c_i = exp(-alpha_x i / (N - 1))``. Two width
rules:

* ``"seed"``: the seed's rule ``h_i = N^1.5 / (alpha_x c_i)`` (as in pydmps). It only gives an
  even overlap for ``alpha_x = 1``, where the phase is still 0.37 at the end of the movement.
* ``"overlap"``: constant overlap; neighbouring basis functions cross at ``overlap`` (0.5) of
  their height: ``h_i = -ln(overlap) / ((c_{i+1} - c_i) / 2)^2`` (the last one uses the spacing
  to its left neighbour). Combined with ``alpha_x = ln 100`` (x(1) = 0.01) this is the default.
"""

from __future__ import annotations

import math

import numpy as np

WIDTH_RULES = ("overlap", "seed")


def centers(n_basis: int, alpha_x: float) -> np.ndarray:
    """Centers ``c_i = exp(-alpha_x i / (N - 1))``, i = 0..N-1 (one center at x = 1 when N = 1)."""
    if n_basis < 1:
        raise ValueError(f"n_basis must be >= 1, got {n_basis}")
    if n_basis == 1:
        return np.ones(1)
    return np.exp(-alpha_x * np.linspace(0.0, 1.0, n_basis))


def widths(
    c: np.ndarray, alpha_x: float, rule: str = "overlap", overlap: float = 0.5
) -> np.ndarray:
    """Widths ``h_i`` for centers ``c`` by ``rule`` (see the module docstring).

    Parameters
    ----------
    c : ndarray, shape (N,)
        Centers in phase space, decreasing.
    alpha_x : float
        Phase decay rate.
    rule : {"overlap", "seed"}
    overlap : float
        Height at which neighbours cross, in (0, 1) (rule ``"overlap"`` only).
    """
    c = np.asarray(c, dtype=float)
    n = c.size
    if rule == "seed":
        return n**1.5 / (alpha_x * c)
    if rule != "overlap":
        raise ValueError(f"width rule must be one of {WIDTH_RULES}, got {rule!r}")
    if not 0 < overlap < 1:
        raise ValueError(f"overlap must be in (0, 1), got {overlap}")
    if n == 1:
        return np.ones(1)
    d = np.abs(np.diff(c))
    d = np.append(d, d[-1])
    return -math.log(overlap) / (0.5 * d) ** 2


def basis_matrix(x: np.ndarray, c: np.ndarray, h: np.ndarray) -> np.ndarray:
    """Normalized, phase-weighted basis ``phi_i(x) = x psi_i(x) / sum_j psi_j(x)``.

    Parameters
    ----------
    x : ndarray, shape (T,)
        Phase values.
    c, h : ndarray, shape (N,)
        Centers and widths.

    Returns
    -------
    ndarray, shape (T, N)
        ``f(x) = basis_matrix(x) @ w`` (times the formulation's scale).

    Notes
    -----
    Rows where every Gaussian underflows (far from all centers) are evaluated relative to the
    largest one (a log-sum-exp shift), so the normalization stays finite everywhere.
    """
    x = np.asarray(x, dtype=float)
    # computed as (N, T) rows and returned transposed (a Fortran-ordered view): the
    # trajectory-level fit filters the basis functions along time, as contiguous rows
    psi = np.subtract.outer(np.asarray(c, dtype=float), x)
    psi *= psi
    psi *= -np.asarray(h, dtype=float)[:, None]
    top = psi.max(axis=0)
    far = top < -600.0  # exp would underflow below ~1e-260
    if far.any():
        psi[:, far] -= top[far]
    np.exp(psi, out=psi)
    psi *= x / psi.sum(axis=0)
    return psi.T


def gaussians(x: np.ndarray, c: np.ndarray, h: np.ndarray) -> np.ndarray:
    """Unnormalized ``psi_i(x) = exp(-h_i (x - c_i)^2)``, shape (T, N) (the seed's LWR weights)."""
    x = np.asarray(x, dtype=float)
    return np.exp(-h * (x[:, None] - c) ** 2)
