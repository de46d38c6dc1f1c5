"""``imitate fit``: DMPs for every segment and DOF group of a demonstration log."""

from __future__ import annotations

import click

from imitate.pipeline.commands._common import echo_summary
from imitate.pipeline.commands._options import given, stage_options
from imitate.pipeline.steps import run_step
from imitate.stages.fit import FitParams


@click.command("fit")
@click.argument("sources", nargs=-1, required=True, metavar="IN.mcap...")
@click.option("-o", "--output", required=True, metavar="OUT.mcap", help="Output log.")
@stage_options(FitParams)
def command(sources: tuple[str, ...], output: str, **options: object) -> None:
    """Learn DMPs (/dmp/model) and write their reproduction (/dmp/rollout/*).

    One primitive per segment and group: the hand pose (position and orientation on one phase),
    the grasp aperture, the joint angles. The summary line reports the worst reproduction
    error and the worst goal error (where the reproduction ends vs the demonstrated goal).

    Several demonstration logs of one task: one DMP per shared segment and group learned from
    all of them (their mean primitive), or with --model promp one ProMP per segment and group
    (/promp/model: the distribution over their trajectories).
    """
    echo_summary(run_step("fit", list(sources), output, given(FitParams, options)))
