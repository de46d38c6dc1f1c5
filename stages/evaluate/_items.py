"""What evaluate measures, per kind of input: demonstrations, reproductions, simulations."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from imitate.stages.demonstration import Demonstration
from imitate.stages.evaluate._metrics import (
    compare_paths,
    log_dimensionless_jerk,
    path_length,
    speed,
)


@dataclass
class Reproduction:
    """A DMP rollout (``/dmp/rollout/pose``) and the demonstration it was fitted to."""

    name: str
    demo: Demonstration | None
    t: np.ndarray
    position: np.ndarray
    orientation: np.ndarray | None


@dataclass
class Simulation:
    """A simulated episode and its rendered keyframes.

    ``result`` is a :class:`~imitate.stages.simulate.SimResult`: the simulation's own, or one
    read back from its simulate log (``pipeline.steps.simulate.read``); its metrics are
    computed from it by the simulate stage's :func:`~imitate.stages.simulate.episode_metrics`,
    the one definition both stages use. ``frames`` are JPEG bytes at ``frame_times`` (s from the
    episode's start), when it was rendered.
    """

    name: str
    result: Any
    frames: list[bytes] = field(default_factory=list)
    frame_times: list[float] = field(default_factory=list)


def demo_metrics(demo: Demonstration) -> dict[str, float]:
    """Duration, path length, peak speed and smoothness of a demonstration's hand path."""
    out: dict[str, float] = {"duration_s": demo.duration, "samples": float(demo.n_samples)}
    if demo.position is not None:
        v = speed(demo.t, demo.position)
        out.update(path_length_m=path_length(demo.position), peak_speed_mps=float(v.max()),
                   ldlj=log_dimensionless_jerk(demo.t, demo.position))
    out["segments"] = float(len(demo.segments))
    return out


def reproduction_metrics(rep: Reproduction) -> dict[str, float]:
    """Reproduction error against the demonstration on a normalized time grid, and smoothness.

    Smoothness is reported as the reproduction's log dimensionless jerk minus the
    demonstration's (> 0: smoother than the human).
    """
    out: dict[str, float] = {"duration_s": float(rep.t[-1] - rep.t[0]),
                             "ldlj": log_dimensionless_jerk(rep.t, rep.position)}
    demo = rep.demo
    if demo is not None and demo.position is not None:
        out.update(compare_paths(demo.t, demo.position, demo.orientation, rep.t, rep.position,
                                 rep.orientation))
        out["ldlj_gain"] = out["ldlj"] - log_dimensionless_jerk(demo.t, demo.position)
    return out


#: what a simulation with obstacles logs: recorded steps with a robot-obstacle contact, and the
#: hand's smallest distance to an obstacle's surface (m); computed by the simulation from the
#: per-step contacts, which the record does not hold
OBSTACLE_METRICS = ("obstacle_contacts", "obstacle_clearance_m")


def simulation_metrics(sim: Simulation) -> dict[str, float]:
    """Every metric of a simulated episode: :func:`imitate.stages.simulate.episode_metrics` of
    its record (lifted height, held time, slip, tracking, joint speeds, imitation fidelity:
    the definitions are there), and with obstacles what the simulation logged
    (:data:`OBSTACLE_METRICS`)."""
    from imitate.stages.simulate import episode_metrics  # numpy/scipy only: no simulator

    out = episode_metrics(sim.result)
    for key in OBSTACLE_METRICS:
        if key in sim.result.metrics:
            out[key] = float(sim.result.metrics[key])
    return out
