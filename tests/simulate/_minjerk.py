"""Test helpers: a minimum-jerk Cartesian primitive with the CartesianDMP rollout interface."""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation, Slerp


class MinimumJerk:
    """Straight-line minimum-jerk position (Flash & Hogan 1985), slerp orientation, same profile.

    ``rollout(dt, start=(p, q), goal=(p, q), tau)`` lasts ``duration / tau`` like a DMP; a None
    (or a None part of a pair) takes the "demonstrated" ``start`` / ``goal`` given at creation.
    """

    def __init__(self, duration: float = 2.0, start=None, goal=None) -> None:
        identity = np.array([0.0, 0.0, 0.0, 1.0])
        self.duration = duration
        self.start = start if start is not None else (np.zeros(3), identity)
        self.goal = goal if goal is not None else (np.array([0.1, 0.0, 0.0]), identity)

    def rollout(self, dt, start=None, goal=None, tau=1.0):
        start = _merge(start, self.start)
        goal = _merge(goal, self.goal)
        T = self.duration / tau
        n = round(T / dt) + 1
        t = np.arange(n) * dt
        s = np.clip(t / T, 0.0, 1.0)
        s = np.clip(10 * s**3 - 15 * s**4 + 6 * s**5, 0.0, 1.0)
        p0, q0 = (np.asarray(x, float) for x in start)
        p1, q1 = (np.asarray(x, float) for x in goal)
        P = p0 + s[:, None] * (p1 - p0)
        slerp = Slerp([0.0, 1.0], Rotation.from_quat([q0, q1]))
        return t, P, slerp(s).as_quat()


def _merge(given, default):
    if given is None:
        return default
    p, q = given
    return (default[0] if p is None else p, default[1] if q is None else q)


def lift(height: float = 0.2, duration: float = 1.0, back: float = 0.0) -> MinimumJerk:
    """A demonstrated transport: minimum jerk straight up by ``height`` (and ``back`` towards
    the body, -x), the orientation kept."""
    return MinimumJerk(duration, goal=(np.array([-back, 0.0, height]),
                                       np.array([0.0, 0.0, 0.0, 1.0])))
