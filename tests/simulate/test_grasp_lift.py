"""Grasp and lift the bottle from Cartesian primitives under computed-torque control.

The "person" is a minimum-jerk reach and a minimum-jerk transport straight up by 0.2 m, so the
retargeted transport (the default) and the scripted lift (``transport="lift"``, 0.2 m) ask for
the same motion, and the lift is 0.2 m either way.
"""

from __future__ import annotations

import numpy as np
import pytest

from imitate.stages.errors import InputError
from imitate.stages.simulate import MAX_VELOCITY, SimulateParams, simulate
from tests.simulate._minjerk import MinimumJerk, lift

PRIMS = {"reach": MinimumJerk(1.0), "transport": lift(0.2)}


@pytest.fixture(scope="module")
def torque_run():
    return simulate(PRIMS, SimulateParams())


def _assert_grasped_and_lifted(r):
    m = r.metrics
    assert m["lifted_height_m"] >= 0.15
    assert m["fingers_on_bottle_at_end"] >= 2
    assert m["success"] == 1.0
    # held through the whole transport and hold (hold_time = 1 s at least)
    assert m["held_duration_s"] >= 1.0
    assert m["tracking_rms_mm"] <= 5.0


def test_grasps_and_lifts_with_computed_torque(torque_run):
    r = torque_run
    _assert_grasped_and_lifted(r)
    # the bottle rises with the hand: lift 0.2 m minus in-hand slip (a few mm)
    assert r.metrics["lifted_height_m"] == pytest.approx(0.2, abs=0.01)
    assert r.metrics["slip_mm"] < 10.0
    # time scaling keeps the commanded joint speeds at <= 80 % of the Jaco's limits
    assert r.metrics["max_joint_speed_ratio_ref"] <= 0.8 + 1e-3
    assert r.info["tau_reach"] < 1.0  # a 1 s reach is too fast for the Jaco: slowed down
    # effort = applied torques, within the peak torques
    assert np.all(np.abs(r.effort[:, :6]) <= [30.5] * 3 + [6.8] * 3)


def test_record_is_100_hz_and_consistent(torque_run):
    r = torque_run
    np.testing.assert_allclose(np.diff(r.t), 0.01, atol=1e-12)
    n = len(r.t)
    for a in (r.q, r.qd, r.effort):
        assert a.shape == (n, 9)
    assert r.ee_orientation.shape == (n, 4) and r.bottle_orientation.shape == (n, 4)
    np.testing.assert_allclose(np.linalg.norm(r.ee_orientation, axis=1), 1.0, atol=1e-9)
    # the ee target ends where the transport ends: the grasp pose raised by the person's lift
    np.testing.assert_allclose(r.target_position[-1], r.info["transport_goal_position"],
                               atol=1e-3)
    np.testing.assert_allclose(np.subtract(r.info["transport_goal_position"],
                                           r.info["grasp_position"]), [0, 0, 0.2], atol=1e-12)
    assert np.all(np.abs(r.qd_ref) <= MAX_VELOCITY)


def test_deterministic_bit_identical(torque_run):
    r2 = simulate(PRIMS, SimulateParams())
    for name in ("q", "qd", "effort", "ee_position", "bottle_position", "bottle_orientation",
                 "q_ref", "gripper"):
        np.testing.assert_array_equal(getattr(torque_run, name), getattr(r2, name), err_msg=name)
    assert torque_run.metrics == r2.metrics


def test_velocity_mode_also_lifts():
    r = simulate(PRIMS, SimulateParams(bottle=(0.62, -0.08), control="velocity"))
    _assert_grasped_and_lifted(r)
    np.testing.assert_allclose(r.effort[:, :6].max() <= 30.5, True)


def test_bottle_out_of_reach_is_an_input_error():
    with pytest.raises(InputError, match="out of reach"):
        simulate(PRIMS, SimulateParams(bottle=(0.92, 0.0)))


def test_primitive_selection_by_label_and_order():
    from imitate.stages.simulate._simulate import _select

    a, b, c = MinimumJerk(1.0), MinimumJerk(2.0), MinimumJerk(3.0)
    cp = SimulateParams()
    # default labels: by order when "reach"/"transport" are absent
    assert _select({"movement_1": a, "movement_2": b, "movement_3": c}, cp)[2:] == (
        "movement_1", "movement_2")
    assert _select({"approach": c, "reach": a, "transport": b}, cp)[:2] == (a, b)
    chosen = _select({"m1": a, "m2": b, "m3": c},
                     SimulateParams(reach_segment="m2", transport_segment="m3"))
    assert chosen[2:] == ("m2", "m3")
    with pytest.raises(InputError, match="'lift'"):
        _select({"reach": a, "transport": b}, SimulateParams(transport_segment="lift"))
    with pytest.raises(InputError, match="need a reach and a transport"):
        simulate({"reach": a})
    with pytest.raises(InputError, match="no primitive after"):
        _select({"m1": a, "m2": b}, SimulateParams(reach_segment="m2"))
