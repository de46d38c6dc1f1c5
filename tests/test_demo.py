"""`make demo` in a reduced form (one bottle, no rendering): fresh synthetic data, then cached."""

from __future__ import annotations

import tomllib
from pathlib import Path

import pytest

from imitate.pipeline.config import load_graph
from imitate.pipeline.log import LogReader
from imitate.pipeline.runner import run_graph
from imitate.stages.synth import write_synthetic

ROOT = Path(__file__).resolve().parents[1]


def _toml(value: object) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, list):
        return "[" + ", ".join(_toml(v) for v in value) + "]"
    return repr(value)


def _reduced_demo_config(tmp: Path) -> Path:
    cfg = tomllib.loads((ROOT / "data" / "demo.toml").read_text())
    synth = tmp / "synth"
    write_synthetic(synth, seed=0)
    demos = cfg["demo"]
    cfg["pipeline"]["out"] = str(tmp / "out")
    cfg["simulate"]["bottles"] = cfg["simulate"]["bottles"][:1]
    cfg["simulate"]["render"] = False
    lines = []
    for section, table in cfg.items():
        if section == "demo":
            continue
        lines.append(f"[{section}]")
        lines += [f"{k} = {_toml(v)}" for k, v in table.items()]
    for d in demos:
        lines.append("[[demo]]")
        for k, v in d.items():
            if k == "path":
                v = str(synth / Path(v).name)
            lines.append(f"{k} = {_toml(v)}")
    path = tmp / "demo.toml"
    path.write_text("\n".join(lines) + "\n")
    return path


def test_bundled_demo_config_builds_the_whole_graph() -> None:
    graph = load_graph(ROOT / "data" / "demo.toml")
    stages = {n.stage for n in graph.nodes.values()}
    assert stages == {"ingest", "mirror", "fit", "generalize", "simulate", "evaluate"}


def test_reduced_demo_runs_end_to_end_and_then_is_cached(tmp_path: Path) -> None:
    cfg = _reduced_demo_config(tmp_path)
    graph = load_graph(cfg)
    first = run_graph(graph, jobs=1)
    failed = [(r.node, r.summary) for r in first if r.status != "ran"]
    assert not failed
    ev = LogReader(graph.nodes["evaluate"].output)
    assert ev.provenance.info["failed"] == []  # every check of the report passed
    status = next(iter(ev.messages("/eval/metrics"))).msg.status
    names = {s.name for s in status}
    assert any(n.startswith("simulate") for n in names)
    values = {kv.key: float(kv.value) for s in status if s.name.startswith("simulate")
              for kv in s.values}
    # the robot lifts the bottle as far as the (generalized, retargeted) person lifted it
    assert values["simulation.success"] == 1.0
    assert values["simulation.lifted_height_m"] == pytest.approx(
        values["simulation.retargeted_lift_m"], abs=0.006)
    assert values["simulation.fidelity_transport_mean_mm"] < 5.0
    assert (graph.out / "report" / "report.html").stat().st_size > 10_000
    again = run_graph(load_graph(cfg), jobs=1)
    assert {r.status for r in again} == {"cached"}


def test_real_data_config_names_existing_recordings(data_dir: Path,
                                                    monkeypatch) -> None:
    monkeypatch.setenv("IMITATE_DATA_DIR", str(data_dir))
    graph = load_graph(ROOT / "data" / "ue_adl.toml")
    ingests = [n for n in graph.nodes.values() if n.stage == "ingest"]
    assert len(ingests) == 20
    assert all(n.files[0].is_file() for n in ingests)
    assert {n.stage for n in graph.nodes.values()} == {
        "ingest", "mirror", "fit", "generalize", "simulate", "evaluate"}
