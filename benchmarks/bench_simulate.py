"""Real-time factor of the torque-controlled grasp-and-lift simulation (rendering off).

One episode = CartesianDMPs (Hoffmann 2009, 30 basis functions) fitted to a synthetic human-like
reach and lift, mapped onto the Jaco (reach to a side grasp on the bottle, hand closing, lift
0.2 m, 1 s hold), differential IK, computed-torque control at 500 Hz with noslip contacts.
Prints, over R repetitions (median, min-max):

- the real-time factor of the simulation loop (simulated time / wall time of the 500 Hz control
  and physics loop, recording at 100 Hz included);
- the end-to-end factor including the planning (DMP rollouts, IK and time scaling);
- the success metrics of the episode (they are the same every repetition: deterministic).

Optionally the 5x5 bottle grid success rate with ``--grid`` (one DMP fitted to one synthetic
demonstration, goal changed per position: a stand-in for the LWR-generalized DMPs).

Run: ``.venv/bin/python benchmarks/bench_simulate.py [R] [--grid]``. Goal: >= 10x on 2 cores.
"""

from __future__ import annotations

import sys
import time

import numpy as np
from scipy.spatial.transform import Rotation

from dmp import CartesianDMP
from stages.simulate import ControlParams, SceneParams, run_grid, simulate

GRID_X = np.linspace(0.58, 0.72, 5)
GRID_Y = np.linspace(-0.16, 0.16, 5)


def synthetic_primitives() -> dict[str, CartesianDMP]:
    """Reach (1.2 s, 4 cm arc, wrist turning 25 deg) and lift (1 s, 0.18 m) at 100 Hz."""
    rng = np.random.default_rng(0)
    t = np.arange(121) * 0.01
    s = t / t[-1]
    s = 10 * s**3 - 15 * s**4 + 6 * s**5
    p0, p1 = np.array([0.20, -0.25, 1.05]), np.array([0.58, -0.20, 0.90])
    P = p0 + s[:, None] * (p1 - p0) + 0.04 * np.sin(np.pi * s)[:, None] * [0, 0, 1]
    Q = (Rotation.from_rotvec(np.outer(s, np.deg2rad([10, 0, 25])))
         * Rotation.from_euler("xyz", [80, 0, -10], degrees=True)).as_quat()
    t2 = np.arange(101) * 0.01
    s2 = t2 / t2[-1]
    s2 = 10 * s2**3 - 15 * s2**4 + 6 * s2**5
    P2 = p1 + s2[:, None] * [-0.02, 0.0, 0.18]
    Q2 = np.repeat(Q[-1:], len(t2), 0)
    return {
        "reach": CartesianDMP(n_basis=30).fit(t, P + rng.normal(0, 3e-4, P.shape), Q),
        "transport": CartesianDMP(n_basis=30).fit(t2, P2 + rng.normal(0, 3e-4, P2.shape), Q2),
    }


def main(argv: list[str]) -> None:
    reps = int(argv[0]) if argv and argv[0].isdigit() else 3
    prims = synthetic_primitives()
    loop, total, metrics = [], [], None
    for _ in range(reps):
        t0 = time.perf_counter()
        r = simulate(prims, SceneParams(), ControlParams())
        wall = time.perf_counter() - t0
        loop.append(r.timing["real_time_factor"])
        total.append(r.info["sim_time_s"] / wall)
        assert metrics is None or metrics == r.metrics, "not deterministic"
        metrics = r.metrics
    print(f"simulated {r.info['sim_time_s']:.2f} s per episode, {reps} repetitions")
    print(f"real-time factor, simulation loop : {np.median(loop):6.1f}x "
          f"(min {min(loop):.1f}, max {max(loop):.1f})   goal >= 10x")
    print(f"real-time factor, end to end      : {np.median(total):6.1f}x "
          f"(min {min(total):.1f}, max {max(total):.1f})")
    for k in ("lifted_height_m", "held_duration_s", "slip_mm", "tracking_rms_mm",
              "tracking_rms_deg", "max_joint_speed_ratio", "success"):
        print(f"  {k:24s} {metrics[k]:.4f}")
    if "--grid" in argv:
        g = run_grid(lambda xy: prims, GRID_X, GRID_Y)
        print(f"5x5 grid x {GRID_X.round(3).tolist()} y {GRID_Y.round(3).tolist()}: "
              f"success {g.success_rate:.0%} ({sum(g.success)}/{len(g.success)})")
        for xy, ok, m, e in zip(g.positions, g.success, g.metrics, g.errors, strict=True):
            what = e or (f"lifted {m['lifted_height_m']:.3f} m, slip {m['slip_mm']:.1f} mm, "
                         f"RMS {m['tracking_rms_mm']:.2f} mm")
            print(f"  ({xy[0]:.3f}, {xy[1]:+.3f}) {'ok  ' if ok else 'FAIL'} {what}")


if __name__ == "__main__":
    main(sys.argv[1:])
