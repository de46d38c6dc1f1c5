"""``imitate generalize``: new DMPs for new task situations from a library of fit logs."""

from __future__ import annotations

import click

from imitate.pipeline.commands._common import echo_summary
from imitate.pipeline.commands._options import given, stage_options
from imitate.pipeline.steps import run_step
from imitate.stages.generalize import GeneralizeParams


@click.command("generalize")
@click.argument("inputs", nargs=-1, required=True, metavar="FIT.mcap...")
@click.option("-o", "--output", required=True, metavar="OUT.mcap", help="Output log.")
@stage_options(GeneralizeParams)
def command(inputs: tuple[str, ...], output: str, **options: object) -> None:
    """Generalize the DMPs of FIT.mcap... (one per demonstration) to new task parameters.

    From each demonstration's task parameter to its DMP parameters (weights of every DOF, goal,
    duration): locally weighted regression (--method lwr, Ude et al. 2010; bandwidth and ridge
    by leave-one-out), Gaussian process regression (gpr; hyperparameters by marginal
    likelihood), a ProMP of the demonstrations conditioned on the task parameter (promp), or a
    baseline (nearest, mean, linear). The leave-one-out path and goal errors of every method
    and the repetition-noise floor go into the provenance. The task parameters object_* need
    the demonstration logs (ingest/mirror output) among the inputs. Writes /lwr/model and, per
    query, /dmp/model and /dmp/rollout/pose.
    """
    echo_summary(run_step("generalize", list(inputs), output, given(GeneralizeParams, options)))
