"""``imitate inspect``: what a log holds."""

from __future__ import annotations

import json

import click

from imitate.pipeline.inspect import format_text, foxglove_layout, foxglove_line, summarize


@click.command("inspect")
@click.argument("log", metavar="LOG.mcap")
@click.option("--json", "as_json", is_flag=True, help="Print the summary as JSON.")
@click.option("--foxglove", is_flag=True,
              help="Also say which data/foxglove_*.json layout to import to view this log in "
                   "Foxglove or Lichtblick (with --json: the key foxglove_layout).")
def command(log: str, as_json: bool, foxglove: bool) -> None:
    """Summarize an MCAP log: topics, types, message counts, time range and provenance.

    Reads any ros2-profile MCAP, including ROS 2 bags and files written by rosbags.
    """
    summary = summarize(log)
    if as_json:
        if foxglove:
            summary["foxglove_layout"] = foxglove_layout(summary)
        click.echo(json.dumps(summary, indent=2, sort_keys=True))
    else:
        click.echo(format_text(summary))
        if foxglove:
            click.echo(foxglove_line(summary))
