"""Evaluate's metrics on constructed inputs with known answers."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from imitate.stages.demonstration import Demonstration
from imitate.stages.evaluate import Reproduction, Simulation, evaluate
from imitate.stages.evaluate._items import simulation_metrics
from imitate.stages.evaluate._metrics import angle_between, compare_paths, log_dimensionless_jerk
from tests.evaluate._episode import episode


def _min_jerk(n: int = 400, T: float = 1.5, D: float = 0.3) -> tuple[np.ndarray, np.ndarray]:
    t = np.linspace(0, T, n)
    s = t / T
    x = D * (10 * s**3 - 15 * s**4 + 6 * s**5)
    return t, np.column_stack([x, 0.5 * x, np.zeros(n)])


def test_identical_and_offset_paths() -> None:
    t, P = _min_jerk()
    Q = Rotation.from_rotvec(np.outer(np.linspace(0, 1, len(t)), [0, 0, 1.0])).as_quat()
    same = compare_paths(t, P, Q, t, P, Q)
    assert same["position_rmse_m"] == pytest.approx(0, abs=1e-15)
    assert same["orientation_rmse_deg"] == pytest.approx(0, abs=1e-6)
    shift = np.array([0.003, -0.004, 0.0])  # 5 mm everywhere
    tilt = Rotation.from_rotvec([0.0, np.radians(2.0), 0.0])
    Q2 = (Rotation.from_quat(Q) * tilt).as_quat()
    off = compare_paths(t, P, Q, 2 * t, P + shift, -Q2)  # slower, sign-flipped quaternions
    assert off["position_rmse_m"] == pytest.approx(0.005, rel=1e-9)
    assert off["goal_error_m"] == pytest.approx(0.005, rel=1e-9)
    assert off["orientation_rmse_deg"] == pytest.approx(2.0, rel=1e-6)
    assert off["duration_ratio"] == pytest.approx(2.0)


def test_angle_between_is_accurate_near_zero_and_pi() -> None:
    axis = np.array([1.0, 2.0, 2.0]) / 3.0
    for angle in (1e-9, 1e-4, np.pi - 1e-7, np.pi):
        q = Rotation.from_rotvec(angle * axis).as_quat()
        got = angle_between(np.array([[0, 0, 0, 1.0]]), q[None])[0]
        assert got == pytest.approx(angle, rel=1e-7, abs=1e-15)


def test_ldlj_of_minimum_jerk_matches_the_closed_form() -> None:
    """Minimum jerk: integral of jerk^2 = 720 D^2 / T^5 and v_peak = 1.875 D / T, so
    LDLJ = -ln(720 / 1.875^2) whatever D and T; central differences on 2000 samples are
    second-order accurate (relative error ~ (1/n)^2 * O(100))."""
    expected = -np.log(720 / 1.875**2)
    for T, D in ((1.0, 0.3), (2.5, 0.05)):
        t, P = _min_jerk(n=2000, T=T, D=D)
        assert log_dimensionless_jerk(t, P) == pytest.approx(expected, abs=0.02)
    # a jerkier path (a tremor on top) is less smooth
    t, P = _min_jerk(n=2000)
    P_tremor = P + 0.0005 * np.sin(2 * np.pi * 10 * t)[:, None]
    assert log_dimensionless_jerk(t, P_tremor) < expected - 1.0


def test_simulation_metrics_on_a_constructed_lift() -> None:
    """The constructed episode (tests/evaluate/_episode.py): lifted 0.2 m, tracked 3 mm off,
    held from the record where the smoothstep rise passes 2 cm (3 s^2 - 2 s^3 = 0.1 at
    s = 0.1958, t = 2.696 s: the record at 2.70 s) to the end (4.99 s)."""
    sim = Simulation("sim", episode())
    m = simulation_metrics(sim)
    assert m["lifted_height_m"] == pytest.approx(0.2, abs=1e-12)
    assert m["tracking_rms_mm"] == pytest.approx(3.0, rel=1e-9)
    assert m["success"] == 1.0
    assert m["held_duration_s"] == pytest.approx(4.99 - 2.70, abs=1e-9)
    assert m["slip_mm"] == pytest.approx(0.0, abs=1e-9)
    assert m["retargeted_lift_m"] == pytest.approx(0.2, abs=1e-12)
    # success needs the bottle 5 cm clear of the table (LIFT_CLEAR): 4 cm fails, 6 cm passes
    assert simulation_metrics(Simulation("low", episode(height=0.04)))["success"] == 0.0
    assert simulation_metrics(Simulation("ok", episode(height=0.06)))["success"] == 1.0


def test_fidelity_of_a_known_offset_path() -> None:
    """The person's retargeted path 5 mm (3, 4, 0 mm) from the executed one everywhere, turned
    by 0.03 rad about z; the person took half the executed durations: mean = max = 5 mm,
    orientation 0.03 rad, duration ratio 2, for both segments."""
    sim = Simulation("sim", episode(offset=0.0, human_offset=(0.003, 0.004, 0.0),
                                    human_turn=0.03, human_durations=(1.0, 0.5)))
    m = simulation_metrics(sim)
    for seg in ("reach", "transport"):
        assert m[f"fidelity_{seg}_mean_mm"] == pytest.approx(5.0, rel=1e-12)
        assert m[f"fidelity_{seg}_max_mm"] == pytest.approx(5.0, rel=1e-12)
        assert m[f"fidelity_{seg}_orientation_mean_deg"] == pytest.approx(np.degrees(0.03),
                                                                          rel=1e-9)
        assert m[f"fidelity_{seg}_duration_ratio"] == pytest.approx(2.0, rel=1e-15)
    # an offset only during the transport's second half: the mean is half of it, the max all
    ep = episode(offset=0.0)
    late = (ep.phase == 2) & (ep.t >= 3.0)
    ep.human_position = ep.human_position + np.where(late[:, None], [0.0, 0.0, 0.01], 0.0)
    m = simulation_metrics(Simulation("late", ep))
    n = np.count_nonzero(ep.phase == 2)
    assert m["fidelity_transport_max_mm"] == pytest.approx(10.0, rel=1e-12)
    assert m["fidelity_transport_mean_mm"] == pytest.approx(10.0 * late.sum() / n, rel=1e-12)
    assert m["fidelity_reach_mean_mm"] == pytest.approx(0.0, abs=1e-12)


def test_thresholds_give_pass_and_fail() -> None:
    t, P = _min_jerk()
    Q = np.tile([0, 0, 0, 1.0], (len(t), 1))
    demo = Demonstration(t=t, position=P, orientation=Q)
    good = Reproduction("good", demo, t, P + 0.001, Q)
    bad = Reproduction("bad", demo, t, P + 0.01, Q)
    ev = evaluate({"d": demo}, [good, bad], [Simulation("sim", episode())], figures=False)
    verdict = {(m.item, m.name): m.passed for m in ev.metrics if m.passed is not None}
    assert verdict[("good", "reproduction.position_rmse_m")] is True
    assert verdict[("bad", "reproduction.position_rmse_m")] is False
    assert verdict[("sim", "simulation.success")] is True
    assert verdict[("sim", "simulation.fidelity_transport_mean_mm")] is True
    assert {(m.item, m.name) for m in ev.failed} == {("bad", "reproduction.position_rmse_m"),
                                                     ("bad", "reproduction.goal_error_m")}


def test_generalization_ratio() -> None:
    table = {"lwr": {"path_error_m": 0.01, "goal_error_m": 0.005},
             "nearest": {"path_error_m": 0.02, "goal_error_m": 0.01},
             "mean": {"path_error_m": 0.04, "goal_error_m": 0.03}}
    ev = evaluate(generalization=table, figures=False)
    ratio = next(m for m in ev.metrics if m.name == "generalization.lwr_vs_best_baseline")
    assert ratio.value == pytest.approx(0.5) and ratio.passed is True


def test_a_nan_value_fails_its_threshold() -> None:
    from imitate.stages.evaluate import Metric

    assert Metric("sim", "simulation.tracking_rms_mm", float("nan")).passed is False
    assert Metric("sim", "simulation.slip_mm", float("nan")).passed is None  # no threshold


def test_detail_plots_go_to_the_worst_reproduction_a_nan_one_included() -> None:
    """Three reproductions of one demonstration, 1 mm, 4 mm and 2 mm off: the 4 mm one gets the
    detail plots and the others none; when one has diverged (NaN) it is the worst. A single
    reproduction gets its plots without a "largest" label."""
    t, P = _min_jerk()
    Q = Rotation.identity(len(t)).as_quat()
    demo = Demonstration(t=t, position=P, orientation=Q)

    def rep(name: str, off: float) -> Reproduction:
        return Reproduction(name, demo, t, P + np.array([off, 0.0, 0.0]), Q)

    def detailed(reps: list) -> list[str]:
        ev = evaluate(reproductions=reps)
        return [s.title for s in ev.sections if s.title.startswith("Reproduction:")]

    three = [rep("a", 0.001), rep("b", 0.004), rep("c", 0.002)]
    assert detailed(three) == ["Reproduction: b (largest position error)"]
    diverged = Reproduction("d", demo, t, np.full_like(P, np.nan), Q)
    with np.errstate(invalid="ignore"):
        assert detailed([*three, diverged]) == ["Reproduction: d (largest position error)"]
    assert detailed(three[:1]) == ["Reproduction: a"]
    everyone = evaluate(reproductions=three, details="all")
    folded = [s.title for s in everyone.sections if s.collapsed]
    assert folded == ["Reproduction: a", "Reproduction: c"]
    with pytest.raises(ValueError, match="details must be one of"):
        evaluate(reproductions=three, details="best")


def test_generalization_table_per_segment_and_mean() -> None:
    """The leave-one-out errors per segment are one table row each (mm), then their mean."""
    seg = {"reach": {"lwr": {"path_error_m": 0.006, "goal_error_m": 0.0003},
                     "nearest": {"path_error_m": 0.008, "goal_error_m": 0.0004}},
           "lift": {"lwr": {"path_error_m": 0.026, "goal_error_m": 0.022},
                    "nearest": {"path_error_m": 0.027, "goal_error_m": 0.018}}}
    mean = {m: {k: (seg["reach"][m][k] + seg["lift"][m][k]) / 2 for k in seg["reach"][m]}
            for m in ("lwr", "nearest")}
    ev = evaluate(generalization=mean, generalization_by_segment=seg, figures=False)
    (sec,) = [s for s in ev.sections if s.title.startswith("Generalization")]
    header, rows = sec.table
    assert header == ["method", "reach path", "reach goal", "lift path", "lift goal", "mean path",
                      "mean goal", "path / nearest", "goal / nearest"]
    assert rows == [["lwr", "6.0", "0.3", "26.0", "22.0", "16.0", "11.2", "0.91", "1.21"],
                    ["nearest", "8.0", "0.4", "27.0", "18.0", "17.5", "9.2", "1.00", "1.00"]]
    ratio = [m.value for m in ev.metrics if m.name == "generalization.lwr_vs_best_baseline"]
    assert ratio == [pytest.approx(0.016 / 0.0175)]
    # the headline is honest on both: path and goal, next to nearest
    best = {m.name: m.value for m in ev.metrics if m.item == "lwr"}
    assert best["generalization.best_vs_nearest_path"] == pytest.approx(0.016 / 0.0175)
    assert best["generalization.best_vs_nearest_goal"] == pytest.approx(0.01115 / 0.0092)


def test_generalization_floor_row_and_learned_methods() -> None:
    """Every learned method and baseline is a row, the noise floor the last; the best learned
    method (by path error) is compared with nearest and with the floor."""
    table = {"lwr": {"path_error_m": 0.010, "goal_error_m": 0.004},
             "gpr": {"path_error_m": 0.008, "goal_error_m": 0.005},
             "promp": {"path_error_m": 0.012, "goal_error_m": 0.003},
             "nearest": {"path_error_m": 0.011, "goal_error_m": 0.006},
             "mean": {"path_error_m": 0.020, "goal_error_m": 0.010}}
    floor = {"reach": {"path_error_m": 0.004, "goal_error_m": 0.002},
             "mean": {"path_error_m": 0.004, "goal_error_m": 0.002}}
    ev = evaluate(generalization=table, generalization_by_segment={"reach": table},
                  generalization_floor=floor, figures=False)
    (sec,) = [s for s in ev.sections if s.title.startswith("Generalization")]
    _, rows = sec.table
    assert [r[0] for r in rows] == ["lwr", "gpr", "promp", "nearest", "mean", "noise floor"]
    assert rows[-1][1:5] == ["4.0", "2.0", "4.0", "2.0"]
    m = {(x.item, x.name): x.value for x in ev.metrics}
    assert m[("gpr", "generalization.best_vs_nearest_path")] == pytest.approx(0.008 / 0.011)
    assert m[("gpr", "generalization.best_vs_nearest_goal")] == pytest.approx(0.005 / 0.006)
    assert m[("gpr", "generalization.best_vs_floor_path")] == pytest.approx(2.0)
    assert m[("floor", "generalization.path_error_m")] == pytest.approx(0.004)
    # LWR against the baselines only (gpr and promp are not baselines)
    assert m[("lwr", "generalization.lwr_vs_best_baseline")] == pytest.approx(0.010 / 0.011)
    assert "gpr" in sec.text and "floor 4.0 / 2.0 mm" in sec.text
