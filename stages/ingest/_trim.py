"""Onset / offset trimming by a hand-speed threshold.

The movement starts at the first sample whose speed reaches ``threshold`` times the peak speed
and ends at the last such sample -- the rule of the UE ADL processing (3 % of the peak fingertip
velocity; UE ADL database, github.com/MiaH-kin/UE_ADLdatabase, San Francisco State
University, 2021). Speed is
``|dp/dt|`` by central differences (``numpy.gradient``) of the filtered position.
"""

from __future__ import annotations

import numpy as np


def speed(t: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Speed |dp/dt| of positions ``p`` (T, 3) sampled at times ``t`` (central differences)."""
    if len(t) < 2:
        return np.zeros(len(t))
    v = np.gradient(np.asarray(p, dtype=float), np.asarray(t, dtype=float), axis=0)
    return np.linalg.norm(v, axis=1)


def onset_offset(t: np.ndarray, p: np.ndarray, threshold: float) -> tuple[int, int]:
    """First and last sample index with speed >= ``threshold`` x peak speed.

    Parameters
    ----------
    threshold : float
        Fraction of the peak speed, 0 < threshold < 1.

    Returns
    -------
    (int, int)
        ``(i0, i1)``, inclusive; ``(0, T - 1)`` when the position never moves.
    """
    if not 0 < threshold < 1:
        raise ValueError(f"trim threshold must be in (0, 1), not {threshold}")
    s = speed(t, p)
    peak = float(s.max()) if s.size else 0.0
    if not peak > 0:
        return 0, len(t) - 1
    above = np.flatnonzero(s >= threshold * peak)
    return int(above[0]), int(above[-1])
