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

import numpy as np

from imitate.stages.demonstration import Demonstration
from imitate.stages.evaluate import _generalization as gen
from imitate.stages.evaluate import _library, _simulations
from imitate.stages.evaluate._items import (
    Reproduction,
    Simulation,
    demo_metrics,
    reproduction_metrics,
    simulation_metrics,
)
from imitate.stages.evaluate._library import Generalized
from imitate.stages.evaluate._params import DETAILS, EvaluateParams
from imitate.stages.evaluate._report import Section, render_html
from imitate.stages.evaluate._results import evaluate_results
from imitate.stages.evaluate._simulations import verdict
from imitate.stages.evaluate._table import THRESHOLDS, Metric, metrics_from
from imitate.stages.evaluate._table import num as _num

__all__ = [
    "DETAILS",
    "THRESHOLDS",
    "EvaluateParams",
    "Evaluation",
    "Generalized",
    "Metric",
    "Reproduction",
    "Section",
    "Simulation",
    "evaluate",
    "evaluate_results",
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
    generalization_by_segment: Mapping[str, Mapping[str, Mapping[str, float]]] | None = None,
    generalization_floor: Mapping[str, Mapping[str, float]] | None = None,
    extra: Sequence[Metric] = (),
    figures: bool = True,
    details: str = "worst",
    generalized: Sequence[Generalized] = (),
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
        Leave-one-out errors of the learned methods (``"lwr"``, ``"gpr"``, ``"promp"``) and the
        baselines; gives ``generalization.lwr_vs_best_baseline`` = LWR path error / best
        baseline's (< 1: LWR wins) and the best learned method against nearest and the floor
        (``_generalization``).
    generalization_by_segment : mapping of segment label to such a mapping, optional
        The same per segment (the means above are over segments): a table in the report.
    generalization_floor : mapping of segment label (and ``"mean"``) to errors, optional
        The repetition-noise floor of the same errors (``stages.generalize._floor``).
    extra : sequence of Metric
        Metrics other stages computed, reported as they are.
    figures : bool
        Draw the report's plots (False: metrics only).
    details : {"worst", "all"}
        Detail plots (per axis, speed, orientation error) of which reproductions with a
        demonstration: the one with the largest position error (default; the overview table and
        error plot cover every one), or all of them (folded but the worst). Reproductions
        without a demonstration get theirs, unless they are among ``generalized``.
    generalized : sequence of Generalized
        Generalized rollouts with their queries and library (``_library``): one section with
        the library's demonstrations, the queries and the rollouts in one plot, and a table;
        their reproductions are measured (duration, smoothness) but not tabled as
        reproductions (they have no demonstration to be compared with).
    """
    if details not in DETAILS:
        raise ValueError(f"details must be one of {', '.join(DETAILS)}, not {details!r}")
    ev = Evaluation()
    demos = dict(demos or {})
    if demos:
        for name, demo in demos.items():
            ev.metrics += metrics_from(name, "demo", demo_metrics(demo))
        if figures:
            from imitate.stages.evaluate import _figures as fig  # matplotlib, only to draw

            frames = sorted({d.frame_id for d in demos.values() if d.position is not None})
            for frame in frames:
                group = [(n, d.position) for n, d in demos.items()
                         if d.position is not None and d.frame_id == frame]
                ev.sections.append(Section(
                    f"Demonstrations in frame {frame}",
                    f"{len(group)} demonstration(s): hand paths seen from above and the side.",
                    [("image/png", fig.demo_paths([n for n, _ in group],
                                                  [p for _, p in group]))]))
    rep_rows = []
    shown = {g.name for g in generalized}
    for rep in reproductions:
        values = reproduction_metrics(rep)
        rows = metrics_from(rep.name, "reproduction", values)
        ev.metrics += rows
        if rep.name not in shown:
            rep_rows.append((rep, values, rows))
    if rep_rows:
        _reproductions(ev, rep_rows, figures, details == "all")
    if generalization:
        _generalization(ev, generalization, figures, generalization_by_segment or {},
                        generalization_floor or {})
    if generalized:
        ev.sections.append(_library.section(generalized, demos, figures))
    sim_rows = []
    for sim in simulations:
        rows = metrics_from(sim.name, "simulation", simulation_metrics(sim))
        ev.metrics += rows
        sim_rows.append((sim, rows))
    if sim_rows:
        ev.sections += _simulations.sections(sim_rows, figures)
    ev.metrics += list(extra)
    return ev


def _reproductions(ev: Evaluation, items: list, figures: bool, every: bool) -> None:
    """One overview table and error plot; the detail plots of the worst reproduction (largest
    position RMSE) open, with ``every`` the others' folded, and those of reproductions without
    a demonstration."""
    header = ["reproduction", "position RMSE (mm)", "max (mm)", "orientation RMSE (deg)",
              "goal error (mm)", "duration ratio", "smoothness gain (LDLJ)", "result"]
    table = [[rep.name, _num(v.get("position_rmse_m"), 1e3, 3),
              _num(v.get("position_max_m"), 1e3, 3), _num(v.get("orientation_rmse_deg"), 1, 3),
              _num(v.get("goal_error_m"), 1e3, 3), _num(v.get("duration_ratio"), 1, 3),
              _num(v.get("ldlj_gain")), verdict(rows)] for rep, v, rows in items]
    paired = [i for i, (rep, _, _) in enumerate(items)
              if rep.demo is not None and rep.demo.position is not None]

    def badness(i: int) -> float:  # a reproduction whose error is not a number is the worst
        e = items[i][1].get("position_rmse_m", float("nan"))
        return e if e == e else float("inf")

    worst = max(paired, key=badness) if paired else -1
    sec = Section("Reproductions", f"{len(items)} DMP rollout(s); {len(paired)} against the "
                  "demonstration each was fitted to, on a common normalized time grid.",
                  table=(header, table))
    ev.sections.append(sec)
    if not figures:
        return
    from imitate.stages.evaluate import _figures as fig  # matplotlib, only to draw

    if paired:
        hl = paired.index(worst) if worst in paired else -1
        sec.images.append(("image/png", fig.error_overview([items[i][0] for i in paired], hl)))
    for i, (rep, _, _) in enumerate(items):
        if i in paired and i != worst and not every:
            continue
        images = [("image/png", fig.reproduction_axes(rep)), ("image/png", fig.speed_profile(rep))]
        err = fig.orientation_error(rep)
        if err is not None:
            images.append(("image/png", err))
        title = f"Reproduction: {rep.name}" + (" (largest position error)"
                                              if i == worst and len(paired) > 1 else "")
        folded = i in paired and i != worst
        ev.sections.append(Section(title, "", images, collapsed=folded, contents=not folded,
                                   item=rep.name))


def headline(metrics: Sequence[Metric]) -> list[tuple[str, str]]:
    """The report's summary cards: (value, what it is) for what the metrics hold."""
    def values(name: str) -> list[float]:
        return [m.value for m in metrics if m.name == name]

    cards = []
    rmse = [v for v in values("reproduction.position_rmse_m") if v == v]
    if rmse:
        cards.append((f"{float(np.median(rmse)) * 1e3:.2g} mm",
                      f"median reproduction error ({len(rmse)} DMPs)"))
    gl = {(m.item, m.name): m.value for m in metrics if m.name.startswith("generalization.")}
    learned = [k for k in gen.LEARNED if np.isfinite(gl.get((k, "generalization.path_error_m"),
                                                              float("nan")))]
    if learned and ("nearest", "generalization.path_error_m") in gl:
        best = min(learned, key=lambda k: gl[(k, "generalization.path_error_m")])

        def pg(item: str) -> str:
            return (f"{gl[(item, 'generalization.path_error_m')] * 1e3:.1f} / "
                    f"{gl[(item, 'generalization.goal_error_m')] * 1e3:.1f} mm")

        floor = (f"; floor {pg('floor')}" if ("floor", "generalization.path_error_m") in gl
                 else "")
        cards.append((pg(best), f"LOO path / goal error, {best} (nearest {pg('nearest')}"
                      f"{floor})"))
    held = values("simulation.success")
    if held:
        cards.append((f"{sum(v == 1.0 for v in held)}/{len(held)}",
                      "simulations lifted and held"))
    lifted, person = values("simulation.lifted_height_m"), values("simulation.retargeted_lift_m")
    if lifted and len(person) == len(lifted):
        def span(v: list[float]) -> str:
            return f"{min(v):.2f}" if max(v) - min(v) < 0.005 else f"{min(v):.2f}-{max(v):.2f}"

        cards.append((f"{span(lifted)} m", f"lifted, as the person lifted {span(person)} m "
                      "(retargeted)"))
    fid = [v for v in values("simulation.fidelity_transport_mean_mm") if v == v]
    worst = [v for v in values("simulation.fidelity_transport_max_mm") if v == v]
    if fid and worst:
        cards.append((f"{float(np.mean(fid)):.1f} mm",
                      f"transport from the person's path, mean (max {max(worst):.1f} mm)"))
    return cards


def _generalization(ev: Evaluation, table: Mapping[str, Mapping[str, float]], figures: bool,
                    by_segment: Mapping[str, Mapping[str, Mapping[str, float]]],
                    floor: Mapping[str, Mapping[str, float]]) -> None:
    table = gen.finite(table)
    ev.metrics += gen.metrics(table, floor)
    sec = gen.section(table, by_segment or {"all": table}, floor)
    ev.sections.append(sec)
    if figures:
        from imitate.stages.evaluate import _figures as fig  # matplotlib, only to draw

        methods = gen.ordered(table) + (["floor"] if "mean" in floor else [])
        groups = {key: [table[m].get(key, float("nan")) * 1000 if m in table
                        else floor["mean"][key] * 1000 for m in methods]
                  for key in ("path_error_m", "goal_error_m")}
        sec.images.append(("image/png", fig.bars(
            "leave-one-out error per method, and the noise floor", methods,
            {k.replace("_error_m", " error (mm)"): v for k, v in groups.items()}, "error (mm)")))


def report_html(ev: Evaluation, title: str = "imitate report", subtitle: str = "",
                logs: Sequence[tuple[str, str, str]] = ()) -> str:
    """The report page (see :mod:`stages.evaluate._report`); ``logs``: (item, link to its
    MCAP relative to the report, the Foxglove layout that shows it) per input log."""
    return render_html(title, subtitle, ev.sections, ev.metrics, headline(ev.metrics), logs)
