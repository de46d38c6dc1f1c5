"""The generalize stage's parameters: the single definition of each (type, default, help)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from imitate.stages.generalize._methods import METHODS
from imitate.stages.generalize._model import CRITERIA
from imitate.stages.generalize._task import KINDS, parse_kinds, task_position_slice
from imitate.stages.params import ParamError, StageParams, param


@dataclass(frozen=True)
class GeneralizeParams(StageParams):
    """How a library of fitted demonstrations is generalized to queries (``imitate generalize``;
    ``[generalize]`` in a config)."""

    stage: ClassVar[str] = "generalize"

    queries: tuple[tuple[float, ...], ...] = param(
        (), "Task parameter of a query (repeatable; with --query-from a recording gives one).",
        option="--query", metavar="X,Y,Z", unit="m", ge=-100.0, le=100.0)
    query_from: str = param("", "A demonstration log: the task parameter and the start pose "
                            "at the first frame of each segment.", metavar="RECORDING.mcap",
                            file=True)
    segments: tuple[str, ...] = param((), "Segment labels to generalize (default: every label "
                                      "all fit logs share).", option="--segment",
                                      metavar="LABEL")
    task: str = param("object_start", "Task parameter kinds joined by '+' (object_start, "
                      "object_end, hand_end, start).", metavar="KIND[+KIND]")
    task_segment: str = param("", "Label whose task parameter every segment uses ('': its "
                              "own).", metavar="LABEL")
    absolute_goal: tuple[str, ...] = param(
        (), "Segments whose goal stays put when the task position moves (a transport to the "
        "mouth: the mouth does not move with the cup).", metavar="LABEL")
    task_values: tuple[tuple[float, ...], ...] = param(
        (), "One task parameter per fit log (from a config), instead of --task.", cli=False,
        ge=-1e3, le=1e3)
    method: str = param("lwr", "lwr: locally weighted regression (the seed's); gpr: Gaussian "
                        "process regression; promp: a ProMP of the library conditioned on the "
                        "task parameter; or a baseline: nearest demonstration, mean, global "
                        "linear.", choices=METHODS)
    criterion: str = param("parameters", "Leave-one-out criterion of the LWR bandwidth.",
                           choices=CRITERIA)
    dt: float = param(0.01, "Sample interval of the rollouts.", unit="s", gt=0.0, le=1.0)
    loo: bool = param(True, "Leave-one-out errors of every method and the repetition-noise "
                      "floor into the provenance.")

    def check(self) -> None:
        """The task kinds parse; absolute goals need a task position; ``absolute_goal`` is a
        set (sorted: its order changes nothing)."""
        if not self.task_values:
            try:
                parse_kinds(self.task)
            except ValueError:
                raise ParamError("task", f"must be kinds joined by '+' from "
                                 f"{', '.join(KINDS)}, not {self.task!r}") from None
        object.__setattr__(self, "absolute_goal", tuple(sorted(set(self.absolute_goal))))
        if self.absolute_goal and (self.task_values or task_position_slice(self.task) is None):
            raise ParamError("absolute_goal", "needs a task parameter with a position "
                             "(object_start, object_end, hand_end or start): without one no "
                             "goal moves with it")
