"""Evaluate reports a simulation's obstacle metrics with a pass/fail check (no contact)."""

from __future__ import annotations

from imitate.stages.evaluate import Simulation, evaluate
from imitate.stages.evaluate._items import simulation_metrics
from tests.evaluate._episode import episode


def _sim(name: str, logged: dict[str, float]) -> Simulation:
    return Simulation(name, episode(obstacle=logged))


def test_obstacle_metrics_pass_without_contact_and_fail_with_one():
    clear = _sim("clear", {"obstacle_contacts": 0.0, "obstacle_clearance_m": 0.11})
    hit = _sim("hit", {"obstacle_contacts": 12.0, "obstacle_clearance_m": -0.004})
    none = _sim("none", {})
    assert simulation_metrics(clear)["obstacle_contacts"] == 0.0
    assert simulation_metrics(clear)["obstacle_clearance_m"] == 0.11
    assert "obstacle_contacts" not in simulation_metrics(none)  # no obstacle: not reported
    ev = evaluate({}, [], [clear, hit, none], figures=False)
    verdict = {(m.item, m.name): m.passed for m in ev.metrics if "obstacle" in m.name}
    assert verdict == {("clear", "simulation.obstacle_contacts"): True,
                       ("clear", "simulation.obstacle_clearance_m"): True,
                       ("hit", "simulation.obstacle_contacts"): False,
                       ("hit", "simulation.obstacle_clearance_m"): False}
    assert {(m.item, m.name) for m in ev.failed if "obstacle" in m.name} == {
        ("hit", "simulation.obstacle_contacts"), ("hit", "simulation.obstacle_clearance_m")}
