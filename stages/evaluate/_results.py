"""In-memory results (the other stages' typed outputs) as the items :func:`evaluate` measures.

``evaluate_results({"demo": Demonstration, "fit": Primitives, "sim": SimResult, ...})``: a
:class:`~imitate.stages.demonstration.Demonstration` is a demonstration, a ``Primitives`` or
``Generalized`` a reproduction (its first query) -- compared with the demonstration named in
``fitted_from`` over the span its rollout covers --, a ``SimResult`` a simulation, and a
``Generalized`` also gives the leave-one-out tables.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from imitate.stages.demonstration import Demonstration
from imitate.stages.evaluate._items import Reproduction, Simulation
from imitate.stages.evaluate._params import EvaluateParams


def reproduction(name: str, prims: Any, demo: Demonstration | None) -> Reproduction | None:
    """The pose rollout of a ``Primitives`` (or a ``Generalized``'s first query)."""
    prims = prims.queries[0] if hasattr(prims, "queries") else prims
    r = prims.reproduction.get("pose") or prims.reproduction.get("position")
    if r is None:
        return None
    if demo is not None:  # the rollout shares the demonstration's time base: the span it covers
        offset = (prims.start_time_ns - demo.start_time_ns) / 1e9
        demo = demo.slice(offset + float(r["t"][0]), offset + float(r["t"][-1]))
    return Reproduction(name, demo, r["t"] - r["t"][0], r["position"], r.get("orientation"))


def simulation(name: str, sim: Any) -> Simulation:
    """A ``SimResult`` as a :class:`Simulation` (its frames as JPEG, as its log holds them)."""
    from imitate.stages.simulate import jpeg_bytes

    return Simulation(name, sim, [jpeg_bytes(f) for f in sim.frames], list(sim.frame_times))


def evaluate_results(results: Mapping[str, Any], params: EvaluateParams | None = None,
                     fitted_from: Mapping[str, str] | None = None) -> Any:
    """Measure typed results of the other stages; returns an :class:`Evaluation`.

    Parameters
    ----------
    results : mapping of name to Demonstration, Primitives, Generalized or SimResult
    params : EvaluateParams, optional
    fitted_from : mapping of name to name, optional
        For a reproduction, the demonstration it was fitted to (by its name in ``results``).
    """
    from imitate.stages.evaluate import evaluate

    p = EvaluateParams() if params is None else params
    fitted_from = fitted_from or {}
    demos = {n: r for n, r in results.items() if isinstance(r, Demonstration)}
    reps, sims, loo, loo_by, floor = [], [], None, None, None
    for name, r in results.items():
        if hasattr(r, "reproduction") or hasattr(r, "queries"):
            rep = reproduction(name, r, demos.get(fitted_from.get(name, "")))
            if rep is not None:
                reps.append(rep)
            if getattr(r, "loo", None) and loo is None:
                loo, loo_by = r.loo, r.loo_by_segment or None
                floor = getattr(r, "floor", None) or None
        elif hasattr(r, "ee_position"):
            sims.append(simulation(name, r))
    return evaluate(demos=demos, reproductions=reps, simulations=sims, generalization=loo,
                    generalization_by_segment=loo_by, generalization_floor=floor,
                    figures=p.figures, details=p.details)
