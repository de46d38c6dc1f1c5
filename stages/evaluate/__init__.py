"""The evaluate stage: metrics of everything the pipeline made, and the report a person reads.

:func:`evaluate` takes what the other stages produced, in memory — demonstrations, DMP
reproductions (with the demonstration each was fitted to), simulations, and metrics other stages
already computed (generalization leave-one-out errors, simulation success) — and returns every
metric with its threshold (:data:`THRESHOLDS`) and the report's sections. :func:`report_html`
turns that into one self-contained HTML page.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

from stages.demonstration import Demonstration
from stages.evaluate import _figures as fig
from stages.evaluate._items import (
    Reproduction,
    Simulation,
    demo_metrics,
    reproduction_metrics,
    simulation_metrics,
)
from stages.evaluate._report import Section, gif_from_jpegs, render_html
from stages.evaluate._table import THRESHOLDS, Metric, metrics_from

__all__ = [
    "THRESHOLDS",
    "Evaluation",
    "Metric",
    "Reproduction",
    "Section",
    "Simulation",
    "evaluate",
    "report_html",
]


@dataclass
class Evaluation:
    """Every metric, and the report's sections in order."""

    metrics: list[Metric] = field(default_factory=list)
    sections: list[Section] = field(default_factory=list)

    @property
    def failed(self) -> list[Metric]:
        """Metrics that miss their threshold."""
        return [m for m in self.metrics if m.passed is False]


def evaluate(
    demos: Mapping[str, Demonstration] | None = None,
    reproductions: Sequence[Reproduction] = (),
    simulations: Sequence[Simulation] = (),
    generalization: Mapping[str, Mapping[str, float]] | None = None,
    extra: Sequence[Metric] = (),
    figures: bool = True,
) -> Evaluation:
    """Measure everything given.

    Parameters
    ----------
    demos : mapping of name to Demonstration
        Ingest or mirror outputs.
    reproductions : sequence of Reproduction
        DMP rollouts with their demonstrations.
    simulations : sequence of Simulation
        Simulated executions.
    generalization : mapping of method to {"path_error_m": .., "goal_error_m": ..}, optional
        Leave-one-out errors of LWR (key ``"lwr"``) and the baselines; gives the metric
        ``generalization.lwr_vs_best_baseline`` = LWR path error / best baseline's (< 1: LWR wins).
    extra : sequence of Metric
        Metrics other stages computed, reported as they are.
    figures : bool
        Draw the report's plots (False: metrics only).
    """
    ev = Evaluation()
    demos = dict(demos or {})
    if demos:
        for name, demo in demos.items():
            ev.metrics += metrics_from(name, "demo", demo_metrics(demo))
        if figures:
            frames = sorted({d.frame_id for d in demos.values() if d.position is not None})
            for frame in frames:
                group = [(n, d.position) for n, d in demos.items()
                         if d.position is not None and d.frame_id == frame]
                ev.sections.append(Section(
                    f"Demonstrations in frame {frame}",
                    f"{len(group)} demonstration(s): hand paths seen from above and the side.",
                    [("image/png", fig.demo_paths([n for n, _ in group],
                                                  [p for _, p in group]))]))
    for rep in reproductions:
        ev.metrics += metrics_from(rep.name, "reproduction", reproduction_metrics(rep))
        if figures:
            images = [("image/png", fig.reproduction_axes(rep)),
                      ("image/png", fig.speed_profile(rep))]
            err = fig.orientation_error(rep)
            if err is not None:
                images.append(("image/png", err))
            ev.sections.append(Section(f"Reproduction: {rep.name}", "", images))
    if generalization:
        _generalization(ev, generalization, figures)
    for sim in simulations:
        ev.metrics += metrics_from(sim.name, "simulation", simulation_metrics(sim))
        if figures:
            images = [("image/png", fig.simulation_plot(sim))]
            if sim.frames:
                images.append(("image/gif", gif_from_jpegs(sim.frames)))
                step = max(1, len(sim.frames) // 4)
                images += [("image/jpeg", f) for f in sim.frames[::step][:4]]
            ev.sections.append(Section(f"Simulation: {sim.name}", "", images))
    ev.metrics += list(extra)
    return ev


def _generalization(ev: Evaluation, table: Mapping[str, Mapping[str, float]], figures: bool
                    ) -> None:
    for method, values in table.items():
        ev.metrics += metrics_from(method, "generalization", dict(values))
    if "lwr" in table:
        baselines = [v["path_error_m"] for k, v in table.items() if k != "lwr"]
        if baselines:
            ratio = table["lwr"]["path_error_m"] / min(baselines)
            ev.metrics.append(Metric("lwr", "generalization.lwr_vs_best_baseline", ratio))
    if figures:
        methods = list(table)
        groups = {key: [table[m].get(key, float("nan")) * 1000 for m in methods]
                  for key in ("path_error_m", "goal_error_m")}
        ev.sections.append(Section(
            "Generalization (leave-one-out)",
            "Mean position error of each held-out demonstration predicted from its task "
            "parameter, along the path and at the goal (mm).",
            [("image/png", fig.bars("LWR vs baselines", methods,
                                    {k.replace("_m", " (mm)"): v for k, v in groups.items()},
                                    "error (mm)"))]))


def report_html(ev: Evaluation, title: str = "imitate report", subtitle: str = "") -> str:
    """The report page (see :mod:`stages.evaluate._report`)."""
    return render_html(title, subtitle, ev.sections, ev.metrics)
