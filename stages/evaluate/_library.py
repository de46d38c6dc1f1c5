"""Generalization as a picture: the library's demonstrations, the query and the rollout.

A generalize log holds, per query, the DMPs generalized to it and their rollout
(``/dmp/rollout/pose``), the task parameter asked for (its ``queries`` parameter) and, in
``/lwr/model``, the library's task parameters and its fit logs; the demonstrations those were
fitted to are evaluate's demonstration items. :class:`Generalized` is that, in memory, and
:func:`section` the report's section: one plot of every query with the library, and a table of
the rollouts (where each ends, how long it takes).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from imitate.stages.demonstration import Demonstration
from imitate.stages.evaluate._metrics import log_dimensionless_jerk, path_length
from imitate.stages.evaluate._report import Section
from imitate.stages.evaluate._table import num

__all__ = ["Generalized", "library_paths", "section"]


@dataclass
class Generalized:
    """One query of a generalize log and the library it was generalized from.

    Attributes
    ----------
    name : the item (``generalize:<file stem>``).
    query : (d,) the task parameter asked for, in ``frame`` (NaN when the log has none).
    task : the task parameter's kinds (``"object_start"``, ``"hand_end"``, ...).
    t, position : (N,), (N, 3) the generalized rollout.
    frame : the library's frame.
    task_points : (n, d) the library's task parameters.
    demos : the names (evaluate items) of the library's demonstrations found among the inputs.
    segments : the generalized segments' labels (the span of each demonstration shown).
    """

    name: str
    query: np.ndarray
    task: str
    t: np.ndarray
    position: np.ndarray
    frame: str = ""
    task_points: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    demos: list[str] = field(default_factory=list)
    segments: list[str] = field(default_factory=list)


def library_paths(gen: Generalized, demos: Mapping[str, Demonstration]
                  ) -> list[tuple[str, np.ndarray]]:
    """The hand paths of the library's demonstrations over the generalized segments (from the
    first one's start to the last one's end; the whole path when the labels are not found)."""
    out = []
    for name in gen.demos:
        d = demos.get(name)
        if d is None or d.position is None:
            continue
        spans = [s for s in d.segments if s.label in gen.segments]
        if spans:
            d = d.slice(min(s.start for s in spans), max(s.end for s in spans))
        out.append((name, np.asarray(d.position, float)))
    return out


def section(gens: Sequence[Generalized], demos: Mapping[str, Demonstration],
            figures: bool) -> Section:
    """The generalized rollouts: where each query asked for and where its rollout ends, with
    the library they were generalized from (plot)."""
    header = ["rollout", "task", "query", "ends at", "duration (s)", "path length (m)",
              "LDLJ", "library"]

    def xyz(v: np.ndarray) -> str:
        v = np.asarray(v, float)
        return "n/a" if not np.isfinite(v).all() else \
            "(" + ", ".join(f"{x:.3f}" for x in v[:3]) + ")"

    rows = [[g.name, g.task or "n/a", xyz(g.query), xyz(g.position[-1]),
             num(float(g.t[-1] - g.t[0])), num(path_length(g.position), 1, 3),
             num(log_dimensionless_jerk(g.t, g.position)),
             f"{len(g.task_points)} demonstration(s)"] for g in gens]
    frames = sorted({g.frame for g in gens if g.frame})
    text = ("Each query's DMPs are generalized from the library's demonstrations by their task "
            "parameters; the plot shows the library (thin, grey), the task parameter each "
            "demonstration was recorded at (dots), each query (star) and the rollout "
            "generalized to it (thick)"
            + (f", in frame {', '.join(frames)}." if frames else "."))
    sec = Section("Generalized to the queries", text, table=(header, rows))
    if figures and gens:
        from imitate.stages.evaluate import _figures as fig  # matplotlib, only to draw

        library = library_paths(gens[0], demos)
        points = next((g.task_points for g in gens if len(g.task_points)), np.zeros((0, 3)))
        queries = [(g.name, np.asarray(g.query, float), g.position) for g in gens
                   if np.isfinite(np.asarray(g.query, float)[:3]).all()]
        sec.images.append(("image/png", fig.library_plot(library, points, queries,
                                                          frames[0] if frames else ""),
                           "the library's demonstrations, their task parameters, the queries "
                           "and the generalized rollouts"))
    return sec
