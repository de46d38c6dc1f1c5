"""Real-time factor of the torque-controlled grasp-and-lift simulation (rendering off).

One episode = CartesianDMPs (Hoffmann 2009, 30 basis functions) fitted to a synthetic human-like
reach and lift, mapped onto the Jaco (reach to a side grasp on the bottle, hand closing, lift
0.2 m, 1 s hold), differential IK, computed-torque control at 500 Hz with noslip contacts.
Prints, over R repetitions (median, min-max):

- the real-time factor of the simulation loop (simulated time / wall time of the 500 Hz control
  and physics loop, recording at 100 Hz included);
- the end-to-end factor including the planning (DMP rollouts, IK and time scaling);
- the success metrics of the episode (they are the same every repetition: deterministic).

Optionally the 5x5 bottle grid success rate:

- ``--grid``: one DMP pair fitted to one synthetic demonstration, goal changed per position;
- ``--grid-lwr``: DMPs generalized by LWR (``stages.generalize.Generalizer``) from a library of
  the 5 bundled synthetic right-arm demonstrations (``stages.synth`` -> ingest -> mirror -> fit),
  task parameter = the reach's end (hand at the bottle, body frame). A robot bottle position is
  queried at the library's mean task parameter plus the grasp pose's offset from the grid
  centre (body frame and robot_base share x forward, y left, z up).

``--real``: every ue_adl drinking trial (ADL001/ADL002, left and right arm, 5 each; left
trials mirrored onto the right): CartesianDMPs fitted to its first two movements (reach to the
cup, bring it up) grasp and lift the default bottle; ``--mapping dmp|similarity`` sets the
transport's mapping (default similarity).

Run: ``.venv/bin/python benchmarks/bench_simulate.py [R] [--grid] [--grid-lwr] [--real]``.
Goals: >= 10x real time on 2 cores; >= 90 % of the grid lifted and held.
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from imitate.dmp import CartesianDMP
from imitate.stages.simulate import SimulateParams, run_grid, simulate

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


def lwr_primitives_for(workdir: Path):
    """A ``primitives_for(xy)`` of LWR-generalized reach and lift DMPs (see module docstring)."""
    from imitate.dmp import model_from_params
    from imitate.stages.fit import fit
    from imitate.stages.generalize import Generalizer
    from imitate.stages.ingest import IngestParams, ingest
    from imitate.stages.mirror import mirror
    from imitate.stages.simulate import build_scene, grasp_pose
    from imitate.stages.simulate._scene import tcp_pose
    from imitate.stages.synth import write_synthetic

    write_synthetic(workdir, arms=("right",))
    params: dict[str, list] = {"reach": [], "lift": []}
    X = []
    for csv in sorted(workdir.glob("synth_right_??.csv")):
        demo = mirror(ingest(csv, IngestParams(body="RHAN")))
        res = fit(demo)
        pose = {p.label: p.model for p in res.items if p.group == "pose"}
        X.append(pose["reach"].get_params()["goal"])
        for label in params:
            params[label].append(pose[label].get_params())
    X = np.asarray(X)
    gens = {k: Generalizer(task_slice=slice(0, 3)).fit(X, v) for k, v in params.items()}
    p0, _ = tcp_pose(build_scene())
    centre = grasp_pose(SimulateParams(bottle=(float(GRID_X[2]), float(GRID_Y[2]))), p0)[0]

    def primitives_for(xy):
        pg = grasp_pose(SimulateParams(bottle=xy), p0)[0]
        xq = X.mean(axis=0) + (pg - centre)
        return {k: model_from_params(g.predict(xq)) for k, g in gens.items()}

    return primitives_for, X


def _print_grid(title: str, g) -> None:
    print(f"{title}: x {GRID_X.round(3).tolist()} y {GRID_Y.round(3).tolist()}: "
          f"success {g.success_rate:.0%} ({sum(g.success)}/{len(g.success)})")
    for xy, ok, m, e in zip(g.positions, g.success, g.metrics, g.errors, strict=True):
        what = e or (f"lifted {m['lifted_height_m']:.3f} m, slip {m['slip_mm']:.1f} mm, "
                     f"RMS {m['tracking_rms_mm']:.2f} mm")
        print(f"  ({xy[0]:.3f}, {xy[1]:+.3f}) {'ok  ' if ok else 'FAIL'} {what}")


def real_trials(transport_mapping: str) -> None:
    """Grasp-and-lift with DMPs fitted to each real ue_adl drinking trial (module docstring)."""
    from imitate.pipeline.datadir import data_dir
    from imitate.stages.errors import InputError
    from imitate.stages.ingest import IngestParams, ingest
    from imitate.stages.mirror import mirror

    root = data_dir() / "ue_adl"
    ok = 0
    n = 0
    for subject in ("ADL001", "ADL002"):
        for arm in ("L", "R"):
            for k in range(1, 6):
                name = f"{subject}D{arm}{k}.csv"
                demo = mirror(ingest(root / name, IngestParams(body=f"{arm}HAN")))
                labels = [s.label for s in demo.segments]
                prims = {}
                for role, label in (("reach", labels[0]), ("transport", labels[1])):
                    seg = demo.segment(label)
                    prims[role] = CartesianDMP(n_basis=50).fit(seg.t - seg.t[0], seg.position,
                                                               seg.orientation)
                n += 1
                try:
                    r = simulate(prims, SimulateParams(transport_mapping=transport_mapping))
                except InputError as e:
                    print(f"  {name} REFUSED {e.line()}")
                    continue
                m = r.metrics
                ok += int(m["success"])
                print(f"  {name} {'ok  ' if m['success'] else 'FAIL'} lifted "
                      f"{m['lifted_height_m']:.3f} m, slip {m['slip_mm']:.1f} mm, tracking RMS "
                      f"{m['tracking_rms_mm']:.2f} mm / {m['tracking_rms_deg']:.2f} deg, taus "
                      f"{r.info['tau_reach']:.2f} {r.info['tau_transport']:.2f}")
    print(f"real ue_adl drinking trials (transport mapping {transport_mapping}): "
          f"{ok}/{n} lifted and held")


def main(argv: list[str]) -> None:
    reps = int(argv[0]) if argv and argv[0].isdigit() else 3
    prims = synthetic_primitives()
    loop, total, metrics = [], [], None
    for _ in range(reps):
        t0 = time.perf_counter()
        r = simulate(prims, SimulateParams())
        wall = time.perf_counter() - t0
        loop.append(r.timing["loop_real_time_factor"])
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
        _print_grid("5x5 grid, one synthetic DMP pair with goal change",
                    run_grid(lambda xy: prims, GRID_X, GRID_Y))
    if "--grid-lwr" in argv:
        with tempfile.TemporaryDirectory() as tmp:
            primitives_for, X = lwr_primitives_for(Path(tmp))
        print(f"LWR library: {len(X)} synthetic demonstrations, reach ends (body frame) "
              f"{X.round(3).tolist()}")
        _print_grid("5x5 grid, LWR-generalized DMPs", run_grid(primitives_for, GRID_X, GRID_Y))
    if "--real" in argv:
        mapping = argv[argv.index("--mapping") + 1] if "--mapping" in argv else "similarity"
        real_trials(mapping)


if __name__ == "__main__":
    main(sys.argv[1:])
