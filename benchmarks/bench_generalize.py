"""Generalization benchmark: LWR query time and leave-one-out accuracy on real libraries.

    .venv/bin/python benchmarks/bench_generalize.py [--criterion parameters] [--no-tables]
        [--no-timing] [--variants]

1. Query time for a 1000-demonstration library of Cartesian DMPs (50 basis: 300 weights + goal,
   orientation goal, duration, start velocities = 310 predicted values, task = 3-D position):
   one LWR query (``LWR.predict``) and one full query (``Generalizer.predict``: LWR + the
   parameter dict a ``CartesianDMP.from_params`` takes).  Goal: < 1 ms.
2. Leave-one-out on vmci_pnp (approach_forward, move_obj_table; task = box position) and ue_adl
   drinking reaches (per arm, and both arms mirrored onto the right: 20 trials; task = grasp
   location): mean position error along the path and at the goal of every method -- LWR, GPR,
   ProMP conditioning, and the baselines nearest, mean, linear -- against the recorded
   demonstrations, the repetition-noise floor of the same errors (Gamma test,
   ``stages.generalize._floor``), the best learned method's errors over nearest's and over the
   floor, and the paired difference LWR - baseline over the held-out demonstrations (mean +-
   standard error).  ``--variants`` adds the task "box + start pose" for vmci.  Data:
   ``$IMITATE_DATA_DIR`` or ../shared/data.
"""

from __future__ import annotations

import os

# a latency benchmark on a shared machine: single-threaded BLAS (set before numpy loads)
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse
import time

import numpy as np

from imitate.pipeline.datadir import data_dir
from imitate.stages.generalize import METHODS, Generalizer, leave_one_out, noise_floor, table
from imitate.stages.generalize._datasets import library, ue_adl_reaches, vmci_segments


def synthetic_library(n: int, seed: int = 0) -> tuple[np.ndarray, list[dict]]:
    """n Cartesian DMPs whose weights, goal and duration vary smoothly with a 3-D task."""
    from imitate import dmp

    rng = np.random.default_rng(seed)
    t = np.linspace(0.0, 1.5, 150)
    s = t / t[-1]
    mj = 10 * s**3 - 15 * s**4 + 6 * s**5
    P = np.column_stack([0.4 * mj, 0.1 * np.sin(np.pi * mj), 0.2 * mj])
    ang = 0.6 * mj
    Q = np.column_stack([np.zeros_like(ang), np.sin(ang / 2), np.zeros_like(ang), np.cos(ang / 2)])
    base = dmp.CartesianDMP(n_basis=50).fit(t, P, Q).get_params()
    X = rng.uniform(-0.2, 0.2, (n, 3))
    lib = []
    for x in X:
        p = dict(base)
        p["weights"] = base["weights"] * (1 + np.sin(3 * x[0])) + 5 * x[1]
        p["orientation_weights"] = base["orientation_weights"] * (1 + x[2])
        p["goal"] = base["goal"] + x
        p["duration"] = 1.5 + x[0] ** 2
        lib.append(p)
    return X, lib


def timing(n: int = 1000, repeats: int = 2000) -> None:
    X, lib = synthetic_library(n)
    t0 = time.perf_counter()
    g = Generalizer(method="lwr", task_slice=slice(0, 3), groups=[[0, 1, 2]]).fit(X, lib)
    fit_s = time.perf_counter() - t0
    lwr = g.predictor_.lwr_
    q = np.array([0.05, -0.03, 0.1])
    start = {"y0": np.zeros(3), "q0": np.array([0.0, 0.0, 0.0, 1.0])}
    for f in (lambda: lwr.predict(q), lambda: g.predict(q, start=start)):
        f()
    times = {}
    for name, f in (("LWR.predict", lambda: lwr.predict(q)),
                    ("Generalizer.predict", lambda: g.predict(q, start=start))):
        ts = np.empty(repeats)
        for i in range(repeats):
            a = time.perf_counter()
            f()
            ts[i] = time.perf_counter() - a
        times[name] = ts
    Q = np.random.default_rng(1).uniform(-0.2, 0.2, (1000, 3))
    a = time.perf_counter()
    lwr.predict(Q)
    batch = (time.perf_counter() - a) / len(Q)
    print(f"OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS')}")
    print(f"library: {n} Cartesian DMPs, {lwr.Y_.shape[1]} predicted values, task dim 3; "
          f"fit incl. LOO bandwidth/ridge search: {fit_s:.2f} s "
          f"(h = {lwr.bandwidth_:.3g}, lambda = {lwr.regularization_:.3g})")
    for name, ts in times.items():
        ok = "OK" if np.median(ts) < 1e-3 else "SLOW"
        print(f"  {name:<20} median {np.median(ts) * 1e3:.3f} ms, p95 "
              f"{np.percentile(ts, 95) * 1e3:.3f} ms  (goal < 1 ms: {ok})")
    print(f"  batched, 1000 queries: {batch * 1e6:.1f} us per query")


def paired(results: dict[str, np.ndarray]) -> str:
    lines = []
    lwr = results["lwr"]
    for m, e in results.items():
        if m == "lwr":
            continue
        parts = []
        for col, what in ((0, "path"), (1, "goal")):
            d = (lwr[:, col] - e[:, col]) * 1e3
            parts.append(f"{what} {d.mean():+.1f} +- {d.std(ddof=1) / np.sqrt(d.size):.1f} mm")
        lines.append(f"  LWR - {m:<8} {', '.join(parts)}")
    return "\n".join(lines)


def against_floor(results: dict[str, np.ndarray], floor: dict[str, float]) -> str:
    """The best learned method (by mean path error) against nearest and the floor."""
    learned = [m for m in ("lwr", "gpr", "promp") if m in results]
    best = min(learned, key=lambda m: results[m][:, 0].mean())
    b, n = results[best].mean(axis=0), results["nearest"].mean(axis=0)
    fp, fg = floor["path_error_m"], floor["goal_error_m"]

    def ratio(a: float, c: float) -> str:
        return f"{a / c:.2f}" if c > 1e-6 else "n/a (0)"

    return (f"  noise floor      path {fp * 1e3:.1f} mm, goal {fg * 1e3:.1f} mm\n"
            f"  best learned: {best}: path / nearest {ratio(b[0], n[0])}, goal / nearest "
            f"{ratio(b[1], n[1])}; path / floor {ratio(b[0], fp)}, goal / floor "
            f"{ratio(b[1], fg)}; nearest path / floor {ratio(n[0], fp)}")


def tables(criterion: str, variants: bool) -> None:
    root = data_dir()
    if not root.is_dir():
        print(f"real recordings not found at {root}: tables skipped")
        return
    cases = [("vmci_pnp approach_forward, task = box position", "vmci", "approach_forward",
              "object_start"),
             ("vmci_pnp move_obj_table, task = box position", "vmci", "move_obj_table",
              "object_start"),
             ("ue_adl drinking reach, right arm, task = grasp location", "ue", "R", "hand_end"),
             ("ue_adl drinking reach, left arm, task = grasp location", "ue", "L", "hand_end"),
             ("ue_adl drinking reach, both arms mirrored to the right (body frame), task = "
              "grasp location", "ue", "both", "hand_end")]
    if variants:
        cases += [(f"vmci_pnp {s}, task = box position + start", "vmci", s, "object_start+start")
                  for s in ("approach_forward", "move_obj_table")]
    for title, ds, which, task in cases:
        segs = vmci_segments(root, which) if ds == "vmci" else ue_adl_reaches(root, which)
        lib = library(segs, task)
        groups = [[3 * i, 3 * i + 1, 3 * i + 2] for i in range(len(lib[0].task) // 3)]
        a = time.perf_counter()
        r = leave_one_out(lib, methods=METHODS, task_slice=slice(0, 3), criterion=criterion,
                          groups=groups)
        floor = noise_floor(lib, task_slice=slice(0, 3), groups=groups)
        print(f"\n{title}: n = {len(lib)}, leave-one-out ({time.perf_counter() - a:.1f} s)")
        print(table(r))
        print(against_floor(r, floor))
        print(paired(r))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--criterion", default="parameters",
                    choices=("parameters", "entries", "entries_equal", "trajectory"))
    ap.add_argument("--no-tables", action="store_true")
    ap.add_argument("--no-timing", action="store_true")
    ap.add_argument("--variants", action="store_true")
    a = ap.parse_args()
    if not a.no_timing:
        timing()
    if not a.no_tables:
        tables(a.criterion, a.variants)


if __name__ == "__main__":
    main()
