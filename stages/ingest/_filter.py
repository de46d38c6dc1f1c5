"""Zero-phase low-pass filtering, resampling to a uniform rate, quaternion sign continuity.

Low-pass: a Butterworth filter of order n run forwards and backwards
(``scipy.signal.sosfiltfilt``), so the phase lag is zero and the magnitude response is
``|H(f)|^2 = 1 / (1 + (f / f_c)^(2n))`` -- the standard treatment of marker data (Winter,
*Biomechanics and Motor Control of Human Movement*, 4th ed., 2009, sec. 2.2.4.4). The effective
-3 dB cutoff of the double pass is ``f_c (sqrt(2) - 1)^(1 / (2n))``; it is recorded.

Quaternions q and -q are the same rotation; a recording may switch sign between samples, which
breaks filtering, interpolation and DMP fitting. :func:`quaternion_continuity` flips each sample
to the hemisphere of the previous one (q_k . q_{k-1} >= 0).
"""

from __future__ import annotations

import numpy as np
from scipy.interpolate import CubicSpline
from scipy.signal import butter, sosfiltfilt
from scipy.spatial.transform import Rotation, Slerp


def lowpass(x: np.ndarray, rate: float, cutoff: float, order: int = 2) -> np.ndarray:
    """Zero-phase Butterworth low-pass of ``x`` (shape (T,) or (T, D)) along axis 0.

    Parameters
    ----------
    rate : float
        Sample rate in Hz (uniform sampling).
    cutoff : float
        Cutoff frequency of one pass in Hz, 0 < cutoff < rate / 2.
    order : int
        Order of one pass (the double pass doubles the attenuation slope).

    Returns
    -------
    ndarray
        Filtered copy; ``x`` unchanged when it is too short for the filter's edge padding.

    Raises
    ------
    ValueError
        Cutoff not below the Nyquist frequency, or non-positive.
    """
    if not 0 < cutoff < rate / 2:
        raise ValueError(f"low-pass cutoff {cutoff} Hz must be in (0, {rate / 2}) Hz")
    sos = butter(order, cutoff, btype="low", fs=rate, output="sos")
    x = np.asarray(x, dtype=float)
    padlen = 3 * (2 * len(sos) + 1)
    if x.shape[0] <= padlen:
        return x.copy()
    return sosfiltfilt(sos, x, axis=0)


def effective_cutoff(cutoff: float, order: int) -> float:
    """-3 dB frequency of the forward-backward Butterworth filter (Winter 2009, eq. 2.24)."""
    return float(cutoff * (np.sqrt(2.0) - 1.0) ** (1.0 / (2 * order)))


def uniform_grid(t: np.ndarray, rate: float) -> np.ndarray:
    """Times ``t[0] + k / rate`` for k = 0, 1, ... up to ``t[-1]`` (with 1e-9 s slack)."""
    n = int(np.floor((t[-1] - t[0]) * rate + 1e-6)) + 1
    return t[0] + np.arange(n) / rate


def resample(t: np.ndarray, x: np.ndarray, t_new: np.ndarray) -> np.ndarray:
    """Cubic-spline resampling of ``x`` (shape (T, ...)) from times ``t`` to ``t_new``."""
    x = np.asarray(x, dtype=float)
    if len(t) < 4:
        flat = x.reshape(len(t), -1)
        out = np.column_stack([np.interp(t_new, t, flat[:, j]) for j in range(flat.shape[1])])
        return out.reshape((len(t_new), *x.shape[1:]))
    return CubicSpline(t, x, axis=0, bc_type="not-a-knot")(t_new)


def resample_quaternions(t: np.ndarray, q: np.ndarray, t_new: np.ndarray) -> np.ndarray:
    """Spherical linear interpolation (Shoemake 1985) of unit quaternions (x, y, z, w)."""
    out = Slerp(t, Rotation.from_quat(q))(np.clip(t_new, t[0], t[-1])).as_quat()
    return quaternion_continuity(out)


def quaternion_continuity(q: np.ndarray) -> np.ndarray:
    """Flip signs so that consecutive quaternions lie in the same hemisphere (NaN rows skipped)."""
    q = np.array(q, dtype=float)
    ok = np.flatnonzero(np.isfinite(q).all(axis=1))
    if ok.size < 2:
        return q
    v = q[ok]
    dots = np.einsum("ij,ij->i", v[1:], v[:-1])
    flips = np.concatenate([[1.0], np.cumprod(np.where(dots < 0, -1.0, 1.0))])
    q[ok] = v * flips[:, None]
    return q


def normalize_quaternions(q: np.ndarray) -> np.ndarray:
    """Unit quaternions (after filtering components), sign-continuous."""
    q = np.asarray(q, dtype=float)
    return quaternion_continuity(q / np.linalg.norm(q, axis=1, keepdims=True))
