"""Time profiles of human reaching: minimum jerk, piecewise minimum jerk, physiological tremor.

Minimum-jerk point-to-point movement (Flash & Hogan 1985, J. Neurosci. 5(7):1688): the path that
minimises the integrated squared jerk between two rest states is, with ``s = (t - t0) / D``,

    x(t) = x0 + (x1 - x0) (10 s^3 - 15 s^4 + 6 s^5),      0 <= s <= 1

whose speed ``30 s^2 (1 - s)^2 |x1 - x0| / D`` is the bell-shaped profile of human reaches
(symmetric, peak 1.875 |x1 - x0| / D at s = 1/2).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

__all__ = ["minimum_jerk", "minimum_jerk_velocity", "piecewise_minimum_jerk", "tremor"]


def minimum_jerk(t: np.ndarray, t0: float, t1: float) -> np.ndarray:
    """Progress ``s(t)`` in [0, 1] of a minimum-jerk movement from ``t0`` to ``t1``.

    ``10 s^3 - 15 s^4 + 6 s^5`` with ``s = clip((t - t0) / (t1 - t0), 0, 1)`` (Flash & Hogan 1985).
    """
    if not t1 > t0:
        raise ValueError(f"minimum_jerk needs t1 > t0, got {t0}, {t1}")
    s = np.clip((np.asarray(t, dtype=float) - t0) / (t1 - t0), 0.0, 1.0)
    return s**3 * (10.0 - 15.0 * s + 6.0 * s**2)


def minimum_jerk_velocity(t: np.ndarray, t0: float, t1: float) -> np.ndarray:
    """Time derivative of :func:`minimum_jerk`: ``30 s^2 (1 - s)^2 / (t1 - t0)``."""
    s = np.clip((np.asarray(t, dtype=float) - t0) / (t1 - t0), 0.0, 1.0)
    return 30.0 * s**2 * (1.0 - s) ** 2 / (t1 - t0)


def piecewise_minimum_jerk(
    t: np.ndarray, knots: Sequence[float], values: Sequence[float]
) -> np.ndarray:
    """Through ``values[k]`` at ``knots[k]``, minimum jerk (zero velocity) between knots.

    Constant before the first and after the last knot. Used for the grasp aperture (opening to a
    peak at about 2/3 of the reach, then closing on the object: Jeannerod 1984, J. Mot. Behav.
    16(3):235).
    """
    if len(knots) != len(values) or len(knots) < 1:
        raise ValueError("knots and values must have the same, non-zero length")
    t = np.asarray(t, dtype=float)
    out = np.full(t.shape, float(values[0]))
    for k in range(1, len(knots)):
        s = minimum_jerk(t, knots[k - 1], knots[k])
        out = np.where(t >= knots[k - 1], values[k - 1] + (values[k] - values[k - 1]) * s, out)
    return out


def tremor(
    t: np.ndarray, rng: np.random.Generator, amplitude: float, band: tuple[float, float] = (8, 12)
) -> np.ndarray:
    """Physiological tremor: three sinusoids per axis at random frequencies in ``band`` (Hz).

    Returns an array (T, 3) with an RMS of ``amplitude`` per axis (McAuley & Marsden 2000, Brain
    123(8):1545: physiological tremor 8-12 Hz, well below a millimetre at the hand).
    """
    t = np.asarray(t, dtype=float)
    freqs = rng.uniform(band[0], band[1], size=(3, 3))
    phases = rng.uniform(0.0, 2.0 * np.pi, size=(3, 3))
    weights = rng.uniform(0.5, 1.0, size=(3, 3))
    weights *= np.sqrt(2.0) / np.linalg.norm(weights, axis=0)  # sum of sines: RMS 1 per axis
    waves = np.sin(2.0 * np.pi * freqs[None] * t[:, None, None] + phases[None]) * weights[None]
    return amplitude * waves.sum(axis=1)
