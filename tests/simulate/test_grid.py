"""run_grid: one episode per bottle position, unreachable positions counted as failures."""

from __future__ import annotations

from imitate.stages.simulate import run_grid
from tests.simulate._minjerk import MinimumJerk, lift


def test_grid_counts_successes_and_refusals():
    asked = []

    def primitives_for(xy):
        asked.append(xy)
        return {"reach": MinimumJerk(1.0), "transport": lift(0.2)}

    g = run_grid(primitives_for, [0.62, 0.92], [0.05])
    assert asked == [(0.62, 0.05), (0.92, 0.05)]
    assert g.positions == asked
    assert g.success == [True, False]
    assert g.success_rate == 0.5
    assert g.errors[0] == "" and "out of reach" in g.errors[1]
    assert g.metrics[0]["lifted_height_m"] >= 0.15 and g.metrics[1] == {}
