"""imitate generalize on real vmci_pnp logs (ingest -> fit -> generalize): topics, losslessness,
the query's start, determinism, errors."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from imitate.dmp._lwr import LWR
from imitate.pipeline.codecs.demo import read_demo
from imitate.pipeline.codecs.dmp import read_models
from imitate.pipeline.log import LogReader
from imitate.pipeline.steps import run_step

RUNS = ("subject1_run1", "subject1_run4", "subject1_run7", "subject2_run1", "subject2_run4")
QUERY = "subject2_run6"


@pytest.fixture(scope="module")
def logs(data_dir, tmp_path_factory):
    """Ingest and fit logs of a few vmci runs (approach_forward, move_obj_table)."""
    d = tmp_path_factory.mktemp("vmci")
    out = {}
    for run in (*RUNS, QUERY):
        demo = d / f"{run}.demo.mcap"
        run_step("ingest", [data_dir / "vmci_pnp" / f"{run}.tsv"], demo,
                 {"body": "Hand", "object": "Box back,Box left"})
        fit = d / f"{run}.fit.mcap"
        run_step("fit", [demo], fit, {"segments": ["approach_forward", "move_obj_table"],
                                      "dofs": "position,orientation,aperture"})
        out[run] = (demo, fit)
    return out


def library_inputs(logs):
    return [p for run in RUNS for p in logs[run]]


@pytest.fixture(scope="module")
def generalized(logs, tmp_path_factory):
    out = tmp_path_factory.mktemp("gen") / "gen.mcap"
    line = run_step("generalize", library_inputs(logs), out,
                    {"query_from": str(logs[QUERY][0]), "queries": [[0.5, -0.77, 0.19]]})
    return out, line


def test_topics_and_summary(generalized):
    out, line = generalized
    assert line.startswith("generalize: 5 demonstrations x 2 segment(s)")
    r = LogReader(out)
    assert r.topics["/lwr/model"].count == 4  # 2 segments x (pose, aperture)
    for ns in ("", "/query_1"):
        assert r.topics[f"{ns}/dmp/model"].count == 4
        assert f"{ns}/dmp/rollout/pose" in r.topics and f"{ns}/dmp/rollout/aperture" in r.topics
    # every DOF group of a segment on one time base
    by = {}
    for m in r.messages(topics=["/dmp/model"]):
        by.setdefault(m.msg.name, []).append(m.msg.duration)
    assert all(len(set(v)) == 1 for v in by.values()) and len(by) == 2
    loo = r.provenance.info["loo"]
    assert set(loo) == {"lwr", "gpr", "promp", "nearest", "mean", "linear"}
    floor = r.provenance.info["loo_floor"]
    assert set(floor) == {"approach_forward", "move_obj_table", "mean"}
    assert all(v["path_error_m"] >= 0 and v["goal_error_m"] >= 0 for v in floor.values())
    assert "noise floor" in line and "gpr" in line


def test_lwr_model_message_is_lossless(generalized, logs):
    out, _ = generalized
    msg = next(m.msg for m in LogReader(out).messages(topics=["/lwr/model"]))
    n, d = int(msg.n_demos), int(msg.n_task)
    assert msg.segment == "approach_forward" and n == 5 and d == 3
    X = np.asarray(msg.task_parameters).reshape(n, d)
    Y = np.asarray(msg.values).reshape(n, -1)
    assert Y.shape[1] == int(np.sum(msg.predicted_columns))
    m = LWR.from_params({
        "X": X, "Y": Y, "metric": msg.metric, "base_metric": msg.base_metric,
        "bandwidth": msg.bandwidth, "regularization": msg.regularization,
        "input_scale": msg.input_scale, "penalty": msg.penalty,
        "output_scale": msg.output_scale, "loo_error": msg.loo_error})
    # the box of each demonstration (object at the segment's first frame) is the task parameter
    box0 = read_demo(LogReader(logs[RUNS[0]][0])).segment("approach_forward").object_position[0]
    np.testing.assert_allclose(X[0], box0, atol=1e-12)
    # the message alone predicts the weights of the DMP written for the --query
    names, cols = list(msg.predicted), np.asarray(msg.predicted_columns, dtype=int)
    a = int(cols[: names.index("weights")].sum())
    pred = m.predict(np.array([0.5, -0.77, 0.19]))[a: a + cols[names.index("weights")]]
    prim = next(p for p in read_models(LogReader(out))
                if p.label == "approach_forward" and p.group == "pose")
    np.testing.assert_allclose(prim.model.get_params()["weights"].reshape(-1), pred,
                               rtol=1e-12, atol=1e-12 * np.abs(pred).max())
    assert msg.goal_relative_to_task == "goal"


def test_query_from_recording_starts_at_its_first_frame(generalized, logs):
    out, _ = generalized
    r = LogReader(out)
    seg = read_demo(LogReader(logs[QUERY][0])).segment("approach_forward")
    ps = r.poses("/query_1/dmp/rollout/pose")
    np.testing.assert_allclose(ps.position[0], seg.position[0], atol=1e-9)
    q = ps.orientation[0]
    assert abs(abs(q @ seg.orientation[0]) - 1) < 1e-9
    _, ap = r.scalars("/query_1/dmp/rollout/aperture")
    assert ap[0] == pytest.approx(seg.aperture[0], abs=1e-9)
    # the DMPs written are the ones rolled out
    prims = read_models(LogReader(out))
    first = next(p for p in prims if p.label == "approach_forward" and p.group == "pose")
    _t, P, _ = first.model.rollout(dt=0.01)
    ps0 = r.poses("/dmp/rollout/pose")
    np.testing.assert_allclose(ps0.position[: len(P)], P, atol=1e-12)


def test_deterministic(generalized, logs, tmp_path):
    out, _ = generalized
    again = tmp_path / "again.mcap"
    run_step("generalize", library_inputs(logs), again,
             {"query_from": str(logs[QUERY][0]), "queries": [[0.5, -0.77, 0.19]]})
    assert again.read_bytes() == out.read_bytes()


def test_cli_and_errors(logs, tmp_path, imitate):
    fits = [str(logs[r][1]) for r in RUNS]
    out = tmp_path / "o.mcap"
    r = imitate("generalize", *fits, "-o", str(out), "--query", "0.5,-0.77,0.19",
                "--task", "hand_end", "--no-loo")
    assert r.returncode == 0 and r.stdout.startswith("generalize: 5 demonstrations")
    for args, msg in (
        ((*fits, "--query", "0.5,-0.77,0.19"), "needs the tracked object"),
        ((fits[0], "--query", "0.5,-0.77,0.19", "--task", "hand_end"), ">= 2 fit logs"),
        ((*fits, "--task", "hand_end"), "no query"),
        ((*fits, "--query", "0.5,-0.77", "--task", "hand_end"), "2 values"),
        ((*fits, "--query", "1,2,3", "--task", "cup"), "--task must be kinds joined by"),
    ):
        bad = tmp_path / "bad.mcap"
        r = imitate("generalize", *args, "-o", str(bad))
        assert r.returncode == 2 and msg in r.stderr, (args, r.stderr)
        assert len(r.stderr.strip().splitlines()) == 1 and not bad.exists()


def _synthetic_fits(tmp_path: Path, seed: int) -> list[Path]:
    """Fit logs (reach, lift) of four synthetic right-arm demonstrations."""
    from imitate.stages.synth import write_synthetic

    files = write_synthetic(tmp_path / "s", seed=seed, arms=("right",))
    fits = []
    for f in files[:4]:
        ing, fit = tmp_path / f"i_{f.name}.mcap", tmp_path / f"f_{f.name}.mcap"
        run_step("ingest", [tmp_path / "s" / f"{f.name}.csv"], ing, {"body": "RHAN"})
        run_step("fit", [ing], fit, {"segments": ["reach", "lift"]})
        fits.append(fit)
    return fits


def test_task_segment_gives_every_segment_the_reach_task(tmp_path: Path) -> None:
    """With task_segment, the lift is generalized from where the reach ended (one query for
    both), not from its own end."""
    fits = _synthetic_fits(tmp_path, seed=2)
    out = tmp_path / "g.mcap"
    run_step("generalize", fits, out, {"task": "hand_end", "task_segment": "reach",
                                        "segments": ["reach", "lift"], "loo": False,
                                        "queries": [[0.2, 0.3, 0.0]]})
    msgs = {m.msg.segment: m.msg for m in LogReader(out).messages("/lwr/model")
            if m.msg.group == "pose"}
    np.testing.assert_array_equal(msgs["lift"].task_parameters, msgs["reach"].task_parameters)
    own = tmp_path / "own.mcap"
    run_step("generalize", fits, own, {"task": "hand_end", "segments": ["reach", "lift"],
                                        "loo": False, "queries": [[0.2, 0.3, 0.0]]})
    mine = {m.msg.segment: m.msg for m in LogReader(own).messages("/lwr/model")
            if m.msg.group == "pose"}
    assert not np.allclose(mine["lift"].task_parameters, mine["reach"].task_parameters)


def test_absolute_goal_keeps_a_segments_goal_in_place(tmp_path: Path) -> None:
    """The nearest-demonstration baseline makes the rule exact: a query 1 cm from demo 0's
    reach end moves the lift goal by that 1 cm when the goal is relative to the task position
    (the default), and leaves it at demo 0's lift goal with absolute_goal; the reach's goal
    moves either way. An unknown label is one clear error."""
    from imitate.stages.errors import InputError

    fits = _synthetic_fits(tmp_path, seed=3)

    def goals(path: Path) -> dict[str, np.ndarray]:
        return {p.label: np.asarray(p.model.get_params()["goal"], float)[:3]
                for p in read_models(LogReader(path)) if p.group == "pose"}

    demo0 = goals(fits[0])
    shift = np.array([0.01, 0.0, 0.0])
    base = {"task": "hand_end", "task_segment": "reach", "segments": ["reach", "lift"],
            "method": "nearest", "loo": False, "queries": [list(demo0["reach"] + shift)]}
    moved, kept = tmp_path / "moved.mcap", tmp_path / "kept.mcap"
    run_step("generalize", fits, moved, base)
    run_step("generalize", fits, kept, {**base, "absolute_goal": ["lift"]})
    np.testing.assert_allclose(goals(moved)["lift"], demo0["lift"] + shift, atol=1e-12)
    np.testing.assert_allclose(goals(kept)["lift"], demo0["lift"], atol=1e-12)
    for out in (moved, kept):
        np.testing.assert_allclose(goals(out)["reach"], demo0["reach"] + shift, atol=1e-12)
    rel = {m.msg.segment: m.msg.goal_relative_to_task
           for m in LogReader(kept).messages("/lwr/model") if m.msg.group == "pose"}
    assert rel["lift"] == "" and rel["reach"] != ""
    with pytest.raises(InputError, match="absolute_goal: 'carry' is not a generalized segment"):
        run_step("generalize", fits, tmp_path / "bad.mcap", {**base, "absolute_goal": ["carry"]})
    assert not (tmp_path / "bad.mcap").exists()
    with pytest.raises(InputError, match="absolute-goal needs a task parameter with a position"):
        run_step("generalize", fits, tmp_path / "bad.mcap",
                 {**base, "task": "config", "task_values": [[0.0]] * 4, "absolute_goal": ["lift"]})


def test_a_library_of_three_compares_what_can_be_compared(logs, tmp_path):
    """With 3 demonstrations each leave-one-out fit has 2: promp (which needs 3) is n/a, the
    other methods are compared, and the run succeeds (no traceback)."""
    out = tmp_path / "g3.mcap"
    inputs = [p for run in RUNS[:3] for p in logs[run]]
    line = run_step("generalize", inputs, out, {"queries": [[0.5, -0.77, 0.19]],
                                                "method": "gpr"})
    assert "promp n/a/n/a" in line
    loo = LogReader(out).provenance.info["loo"]
    assert loo["promp"]["path_error_m"] is None
    assert all(loo[m]["path_error_m"] > 0 for m in ("nearest", "mean")), line
    import imitate
    from imitate.stages.evaluate import evaluate_results

    ev = evaluate_results({"generalize:00": imitate.load(out)})
    rows = next(s for s in ev.sections if s.title.startswith("Generalization")).table[1]
    assert next(r for r in rows if r[0] == "promp")[1] == "n/a"
