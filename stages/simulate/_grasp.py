"""The grasp-and-lift schedule: reach (hand open), close the hand, transport (lift), hold.

The hand closes at the end of the reach: the arm holds the reach's last reference while the
fingers' velocity actuators are driven closed for ``close_time`` (the kinova hand closes in
~1.2 s and then presses with its force limit, 1 N m per finger, ~25 N grip); the fingers keep
being driven closed through the transport and the hold, so the grip force stays on.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from imitate.stages.simulate._mapping import SegmentPlan
from imitate.stages.simulate._result import PHASES
from imitate.stages.simulate._scene import Scene


@dataclass
class Schedule:
    """Per-time-step references of the whole episode (N steps of the simulation)."""

    q: np.ndarray  # (N, 6)
    qd: np.ndarray
    qdd: np.ndarray
    P: np.ndarray  # (N, 3) ee target
    R: np.ndarray  # (N, 3, 3)
    finger: np.ndarray  # (N,) finger velocity command, rad/s
    phase: np.ndarray  # (N,) index into PHASES

    @property
    def n_steps(self) -> int:
        """Number of simulation steps."""
        return len(self.q)

    def phase_start(self, name: str) -> int:
        """First step of a phase."""
        return int(np.argmax(self.phase == PHASES.index(name)))


def _hold(plan: SegmentPlan, n: int) -> tuple[np.ndarray, ...]:
    z = np.zeros((n, 6))
    return (np.repeat(plan.q[-1:], n, 0), z, z, np.repeat(plan.P[-1:], n, 0),
            np.repeat(plan.R[-1:], n, 0))


def build_schedule(reach: SegmentPlan, transport: SegmentPlan, dt: float,
                   close_time: float = 1.0, hold_time: float = 1.0,
                   finger_speed: float = 2.0, multiple_of: int = 1) -> Schedule:
    """Concatenate the phases into per-step references.

    The hold is lengthened by less than ``multiple_of`` steps so that the episode is a whole
    number of record periods (the last record falls on the record grid).
    """
    n_close = round(close_time / dt)
    n_hold = round(hold_time / dt)
    n_hold += (-(len(reach.q) + n_close + len(transport.q) + n_hold)) % multiple_of
    parts = [
        (reach.q, reach.qd, reach.qdd, reach.P, reach.R),
        _hold(reach, n_close),
        (transport.q, transport.qd, transport.qdd, transport.P, transport.R),
        _hold(transport, n_hold),
    ]
    lengths = [len(p[0]) for p in parts]
    cols = [np.concatenate([p[i] for p in parts]) for i in range(5)]
    phase = np.concatenate([np.full(n, i) for i, n in enumerate(lengths)])
    finger = np.where(phase == 0, -finger_speed, finger_speed).astype(float)
    return Schedule(*cols, finger=finger, phase=phase)


def finger_contacts(scene: Scene) -> int:
    """How many of the three fingers touch the bottle now (from ``data.contact``)."""
    d = scene.data
    if d.ncon == 0:
        return 0
    g1, g2 = d.contact.geom1[: d.ncon], d.contact.geom2[: d.ncon]
    f = scene.finger_of_geom
    hit = np.concatenate([f[g2[g1 == scene.bottle_geom]], f[g1[g2 == scene.bottle_geom]]])
    return len(set(hit[hit >= 0].tolist()))


def closure(scene: Scene) -> float:
    """Mean finger closure, 0 (open, 0.15 rad) to 1 (closed, 1.35 rad)."""
    m = scene.model
    q = scene.data.qpos[scene.finger_qpos]
    lo, hi = m.jnt_range[m.dof_jntid[scene.finger_dof]].T
    return float(np.mean((q - lo) / (hi - lo)))
