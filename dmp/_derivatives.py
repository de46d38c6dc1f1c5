"""Derivatives of demonstrations: local polynomial regression, robust to noise, any sample times.

At every sample a polynomial of degree ``order`` is fitted by least squares to the ``window``
nearest samples (a Savitzky-Golay filter generalized to non-uniform times; Savitzky & Golay 1964,
Schafer 2011 "What is a Savitzky-Golay filter?"), and the value and first two derivatives of the
fitted polynomial at the sample are returned. For a polynomial signal of degree <= ``order`` the
result is exact; for noise of standard deviation sigma on uniform samples the k-th derivative's
noise is about ``sigma / (window dt)^k`` (a wider window trades bias for noise). Near the ends the
window is shifted inward (same size), so the ends are estimated from one-sided data.

Everything is vectorized: all windows are solved at once as a batch of small normal equations
(time offsets scaled to [-1, 1] first, so they stay well conditioned); for uniform samples and an
odd window the identical estimator runs as a fixed filter (a Savitzky-Golay filter with
:func:`scipy.signal.savgol_filter`'s ``mode="interp"`` ends), whose weights are read off the
general solver once per (window, order, step) and cached.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
from scipy.ndimage import correlate1d


def local_polynomial(
    t: np.ndarray, Y: np.ndarray, window: int = 7, order: int = 3, n_derivatives: int = 2
) -> list[np.ndarray]:
    """Smoothed value and derivatives of ``Y`` at the sample times ``t``.

    Parameters
    ----------
    t : ndarray, shape (T,)
        Strictly increasing sample times (need not be uniform).
    Y : ndarray, shape (T, ...)
        Samples; any trailing shape.
    window : int
        Samples per local fit (odd, > order). Clipped to T.
    order : int
        Polynomial degree (>= n_derivatives).
    n_derivatives : int
        How many derivatives to return.

    Returns
    -------
    list of ndarray
        ``[Y_smooth, dY/dt, d2Y/dt2, ...]``, each shaped like ``Y``.
    """
    t = np.asarray(t, dtype=float)
    Y = np.asarray(Y, dtype=float)
    n = t.size
    if Y.shape[0] != n:
        raise ValueError(f"Y has {Y.shape[0]} samples, t has {n}")
    if n < 2:
        raise ValueError("need at least 2 samples to differentiate")
    if n > 1 and not np.all(np.diff(t) > 0):
        raise ValueError("t must be strictly increasing")
    window = int(min(window, n))
    order = int(min(order, window - 1))
    if order < n_derivatives:
        raise ValueError(f"order {order} too low for {n_derivatives} derivatives (window {window})")
    if window % 2 == 1 and n > 4 * window and is_uniform(t):
        # uniform samples: the same estimator is a fixed filter (Savitzky-Golay; at the ends
        # the same inward-shifted window), its weights computed once per grid step
        delta = (t[-1] - t[0]) / (n - 1)
        ops = _uniform_operators(window, order, n_derivatives, float(delta))
        Yf = Y.reshape(n, -1)
        half = window // 2
        out = []
        for head, mid, tail in ops:
            d = correlate1d(Yf, mid, axis=0, mode="nearest")  # interior: centered windows
            d[:half] = head @ Yf[:window]
            d[n - half :] = tail @ Yf[n - window :]
            out.append(d.reshape(Y.shape))
        return out
    return _general(t, Y, window, order, n_derivatives)


def _general(t: np.ndarray, Y: np.ndarray, window: int, order: int, n_derivatives: int):
    """The estimator for any sample times: all windows' normal equations solved at once."""
    n = t.size
    half = window // 2
    start = np.clip(np.arange(n) - half, 0, n - window)
    idx = start[:, None] + np.arange(window)  # (T, W)
    dt = t[idx] - t[:, None]  # offsets from the evaluation point
    scale = np.abs(dt).max(axis=1)  # (T,)
    u = dt / scale[:, None]
    V = u[:, :, None] ** np.arange(order + 1)  # (T, W, order+1)
    G = np.einsum("twi,twj->tij", V, V)
    Yw = Y[idx].reshape(n, window, -1)  # (T, W, m)
    rhs = np.einsum("twi,twm->tim", V, Yw)
    coef = np.linalg.solve(G, rhs)  # (T, order+1, m)
    out = []
    fact = 1.0
    for k in range(n_derivatives + 1):
        if k > 0:
            fact *= k
        d = coef[:, k, :] * fact / scale[:, None] ** k
        out.append(d.reshape(Y.shape))
    return out


@lru_cache(maxsize=32)
def _uniform_operators(window: int, order: int, n_derivatives: int, delta: float):
    """Weights of the uniform-grid estimator: per derivative ``(head (h, W), mid (W,), tail
    (h, W))``, ``h = W // 2``, read off the general solver applied to unit samples (so the
    filter is the same estimator, window shifted inward at the ends, to rounding)."""
    m = 2 * window
    t = np.arange(m) * delta
    half = window // 2
    res = _general(t, np.eye(m), window, order, n_derivatives)
    out = []
    for d in res:
        d.flags.writeable = False
        out.append((d[:half, :window].copy(), d[half, :window].copy(),
                    d[m - half :, m - window :].copy()))
    return tuple(out)


def derivatives(
    t: np.ndarray, Y: np.ndarray, window: int = 7, order: int = 3
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(Y_smooth, Yd, Ydd)`` by :func:`local_polynomial` (see there)."""
    y, yd, ydd = local_polynomial(t, Y, window=window, order=order, n_derivatives=2)
    return y, yd, ydd


def is_uniform(t: np.ndarray, rtol: float = 1e-9) -> bool:
    """True when the sample times are evenly spaced to relative tolerance ``rtol``."""
    t = np.asarray(t, dtype=float)
    if t.size < 3:
        return True
    d = np.diff(t)
    return bool(np.abs(d - (t[-1] - t[0]) / (t.size - 1)).max() <= rtol * (t[-1] - t[0]))
