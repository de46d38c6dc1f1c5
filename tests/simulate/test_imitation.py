"""The robot imitates the person: its lift follows the person's, the scripted lift does not.

The "person" is a minimum-jerk reach and a minimum-jerk transport that lifts by 8 cm or by
26 cm (and 3 cm back towards the body). Retargeted (the default) the bottle rises by the
person's lift, less what it slips in the hand; the scripted lift (``transport="lift"``) takes it
0.2 m up whatever the person did, and the fidelity says how far that is from the person.
"""

from __future__ import annotations

import numpy as np
import pytest

from imitate.stages.simulate import SimulateParams, simulate
from tests.simulate._minjerk import MinimumJerk, lift

#: the bottle slips in the hand by a few mm during a transport (slip_mm ~2 mm): the lifted
#: height follows the hand within this (m)
SLIP = 0.006


@pytest.fixture(scope="module", params=[0.08, 0.26])
def person(request):
    height = request.param
    prims = {"reach": MinimumJerk(1.0), "transport": lift(height, back=0.03)}
    return (height, simulate(prims, SimulateParams()),
            simulate(prims, SimulateParams(transport="lift", lift_height=0.2)))


def test_the_robot_lifts_as_far_as_the_person(person):
    height, r, _ = person
    m = r.metrics
    assert m["success"] == 1.0
    assert m["retargeted_lift_m"] == pytest.approx(height, abs=1e-9)
    assert m["lifted_height_m"] == pytest.approx(height, abs=SLIP)
    # and brings it 3 cm back, as the person did
    np.testing.assert_allclose(np.subtract(r.info["transport_goal_position"],
                                           r.info["grasp_position"]),
                               [-0.03, 0.0, height], atol=1e-12)
    # the executed transport is within tracking error of the person's (retargeted) path
    assert m["fidelity_transport_mean_mm"] < 2.0 and m["fidelity_transport_max_mm"] < 5.0
    assert m["fidelity_transport_orientation_mean_deg"] < 0.5
    # never faster than the person (a DMP is only slowed down, for the joint speed limits)
    assert m["fidelity_transport_duration_ratio"] >= 1.0


def test_the_scripted_lift_ignores_the_person(person):
    """The fixed lift ends 0.2 m up (and not 3 cm back): at the end the hand is
    |(0.03, 0, 0.2 - h)| from the person's, which the transport fidelity's max reports."""
    height, _, scripted = person
    m = scripted.metrics
    assert m["success"] == 1.0
    assert m["lifted_height_m"] == pytest.approx(0.2, abs=SLIP)
    gap = np.hypot(0.03, 0.2 - height) * 1e3
    assert m["fidelity_transport_max_mm"] == pytest.approx(gap, abs=3.0)
    assert m["fidelity_transport_mean_mm"] > 10.0
