"""Summary of an MCAP log: topics, types, counts, time ranges, provenance."""

from __future__ import annotations

import os
from datetime import UTC, datetime
from typing import Any

from imitate.pipeline.log import LogReader
from imitate.pipeline.provenance import METADATA_NAME


def summarize(path: str | os.PathLike[str]) -> dict[str, Any]:
    """A JSON-ready summary of the log at ``path`` (raises InputError for a bad file)."""
    reader = LogReader(path)
    ranges = reader.topic_time_ranges()
    topics = []
    for name, info in reader.topics.items():
        first, last = ranges.get(name, (None, None))
        topics.append({
            "topic": name, "type": info.msgtype, "encoding": info.encoding,
            "count": info.count, "start_ns": first, "end_ns": last,
        })
    prov = reader.provenance
    out: dict[str, Any] = {
        "file": os.path.basename(os.fspath(path)),
        "profile": reader.profile,
        "library": reader.header.library,
        "messages": reader.message_count,
        "start_ns": reader.start_ns,
        "end_ns": reader.end_ns,
        "duration_s": None if reader.start_ns is None else (reader.end_ns - reader.start_ns) / 1e9,
        "topics": topics,
        "provenance": None,
        "metadata": {k: v for k, v in reader.metadata.items() if k != METADATA_NAME},
    }
    if prov is not None:
        out["provenance"] = {
            "stage": prov.stage, "params": prov.params, "inputs": prov.inputs,
            "version": prov.version, "versions": prov.versions, "cache_key": prov.cache_key,
            "info": prov.info,
        }
    return out


def _s(ns: int | None, start: int | None = None) -> str:
    """Seconds since ``start`` (``+1.5``), or since the Unix epoch without one."""
    if ns is None:
        return "-"
    return f"{ns / 1e9:.6f}" if start is None else f"+{(ns - start) / 1e9:.6f}"


def _utc(ns: int) -> str:
    """``2000-01-01 00:00:00.000000 UTC`` of nanoseconds since the Unix epoch."""
    sec, rest = divmod(int(ns), 1_000_000_000)
    stamp = datetime.fromtimestamp(sec, tz=UTC).strftime("%Y-%m-%d %H:%M:%S")
    return f"{stamp}.{rest // 1000:06d} UTC"


def _stage(summary: dict[str, Any]) -> str | None:
    from imitate.pipeline.steps import STAGES

    prov = summary["provenance"]
    return prov["stage"] if prov is not None and prov["stage"] in STAGES else None


def foxglove_layout(summary: dict[str, Any]) -> str:
    """The layout file (``data/foxglove_<name>.json``) made for the log of ``summary``: its
    stage's, else the one for every log."""
    from imitate.pipeline.foxglove import file_name, layout_for

    stage = _stage(summary)
    return "data/" + file_name(layout_for(stage) if stage else "layout")


def foxglove_line(summary: dict[str, Any]) -> str:
    """One line: which layout to import to view the log of ``summary`` in Foxglove."""
    stage = _stage(summary)
    what = f"{stage} log" if stage else "not a stage's log"
    return (f"foxglove  {what}: open it in Foxglove or Lichtblick, then Layouts -> Import from "
            f"file -> {foxglove_layout(summary)} (python -m imitate.pipeline.foxglove DIR "
            f"writes the layouts)")


def format_text(summary: dict[str, Any]) -> str:
    """Human-readable form of :func:`summarize`."""
    start = summary["start_ns"]
    span = "" if start is None else (f"from {_utc(start)} ({_s(start)} s) to "
                                     f"{_s(summary['end_ns'], start)} s  "
                                     f"({summary['duration_s']:.3f} s)")
    lines = [
        f"file      {summary['file']}  (profile {summary['profile'] or '-'}, "
        f"written by {summary['library'] or '-'})",
        f"messages  {summary['messages']}  {span}".rstrip(),
        "topics  (times from the log's start)" if start is not None else "topics",
    ]
    width = max([len(t["topic"]) for t in summary["topics"]] + [5])
    twidth = max([len(t["type"]) for t in summary["topics"]] + [4])
    for t in summary["topics"]:
        lines.append(
            f"  {t['topic']:<{width}}  {t['type']:<{twidth}}  {t['count']:>7} msgs  "
            f"{_s(t['start_ns'], start)} .. {_s(t['end_ns'], start)} s"
        )
    prov = summary["provenance"]
    if prov is None:
        lines.append("provenance  none (not written by imitate)")
    else:
        lines.append(f"provenance  stage {prov['stage']}, imitate {prov['version']}, "
                     f"cache_key {prov['cache_key']}")
        for inp in prov["inputs"]:
            lines.append(f"  input   {inp['name']}  sha256 {inp['sha256']}")
        params = ", ".join(f"{k}={v!r}" for k, v in sorted(prov["params"].items()))
        lines.append(f"  params  {params or '-'}")
        versions = ", ".join(f"{k} {v}" for k, v in sorted(prov["versions"].items()))
        lines.append(f"  versions  {versions}")
    for name in summary["metadata"]:
        lines.append(f"metadata  {name}")
    return "\n".join(lines)
