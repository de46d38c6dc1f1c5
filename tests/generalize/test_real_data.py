"""Leave-one-out generalization on the real libraries (vmci_pnp, ue_adl), through stages.ingest.

The numbers themselves are in benchmarks/bench_generalize.py; here: the libraries are what the
data README says, and LWR does what its construction guarantees on them.
"""

from __future__ import annotations

import numpy as np
import pytest

from imitate.stages.generalize import leave_one_out
from imitate.stages.generalize._datasets import RISE, library, ue_adl_reaches, vmci_segments

CASES = {
    "approach_forward": ("vmci", "approach_forward", "object_start"),
    "move_obj_table": ("vmci", "move_obj_table", "object_start"),
    "ue_adl_R": ("ue_adl", "R", "hand_end"),
    "ue_adl_L": ("ue_adl", "L", "hand_end"),
    "ue_adl_both": ("ue_adl", "both", "hand_end"),
}


@pytest.fixture(scope="module")
def libraries(data_dir):
    out = {}
    for name, (ds, which, task) in CASES.items():
        segs = vmci_segments(data_dir, which) if ds == "vmci" else ue_adl_reaches(data_dir, which)
        out[name] = (segs, library(segs, task))
    return out


@pytest.fixture(scope="module")
def results(libraries):
    return {name: leave_one_out(lib, task_slice=slice(0, 3), groups=[[0, 1, 2]])
            for name, (_, lib) in libraries.items()}


def test_libraries_are_the_documented_ones(libraries):
    for name in ("approach_forward", "move_obj_table"):
        segs, lib = libraries[name]
        assert len(segs) == 15  # subject 1 runs 1-9, subject 2 runs 1-6
        box = np.array([d.task for d in lib])
        # the box stands on the shelf at the start of both segments (README: box moves
        # between table and shelf); within a few cm of each other in height
        assert np.ptp(box[:, 2]) < 0.03
    assert len(libraries["ue_adl_both"][0]) == 20
    assert {s.frame_id for s in libraries["ue_adl_both"][0]} == {"body"}
    for arm in ("R", "L"):
        segs, lib = libraries[f"ue_adl_{arm}"]
        assert len(segs) == 10  # 2 subjects x 5 trials
        for s in segs:
            assert s.position[-1, 2] <= s.position[0, 2] + RISE  # ends at the cup, not the mouth
            assert 0.3 < s.duration < 3.0
            assert s.arm in (None, {"R": "right", "L": "left"}[arm])


def test_fitted_library_reproduces_the_demonstrations(libraries):
    from imitate.stages.generalize._evaluate import compare
    from imitate.stages.generalize._rollout import rollout

    for _, lib in libraries.values():
        for d in lib[:3]:
            t, P, _ = rollout(d.params)
            path, goal, _ = compare(t, P, d.t, d.position)
            assert path < 0.005 and goal < 0.005  # 50 basis: mm-level reproduction (issue 4)


def test_lwr_beats_nearest_and_mean(results):
    for name, r in results.items():
        lwr = r["lwr"][:, 0].mean()
        for base in ("nearest", "mean"):
            assert lwr < r[base][:, 0].mean(), (name, base)


def test_lwr_never_far_from_global_linear(results):
    """LWR contains the global linear fit (h = inf is in its grid): choosing h by LOO on n - 1
    demonstrations can cost only through selection noise."""
    for name, r in results.items():
        assert r["lwr"][:, 0].mean() < 1.05 * r["linear"][:, 0].mean(), name


def test_grasp_location_goal(results):
    """ue_adl: the task parameter is the grasp location, the end of the reach; the goal is
    predicted to well under the 2 mm of issue 4's reproduction goal."""
    for arm in ("R", "L", "both"):
        assert results[f"ue_adl_{arm}"]["lwr"][:, 1].max() < 0.002


def test_every_method_predicts_every_held_out_demonstration(results):
    """LWR, GPR, ProMP conditioning and the baselines all give a finite prediction of every
    held-out demonstration of every library (the report's table has no n/a)."""
    for name, r in results.items():
        assert set(r) == {"lwr", "gpr", "promp", "nearest", "mean", "linear"}, name
        for m, e in r.items():
            assert np.all(np.isfinite(e)), (name, m)


def test_noise_floor(libraries):
    """The goal of a reach whose task parameter is its own end (ue_adl, grasp location) moves
    exactly with the task: its floor is 0. The box tasks of vmci have a positive floor (a
    person never repeats a movement exactly)."""
    from imitate.stages.generalize import noise_floor

    for name, (_, lib) in libraries.items():
        f = noise_floor(lib, task_slice=slice(0, 3), groups=[[0, 1, 2]])
        assert f["path_error_m"] > 0, name
        if name.startswith("ue_adl"):
            assert f["goal_error_m"] < 1e-6, name
        else:
            assert f["goal_error_m"] > 0.005, name
