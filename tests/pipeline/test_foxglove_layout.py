"""``data/foxglove_*.json``: well-formed Foxglove/Lichtblick layouts naming only what is written.

Foxglove itself does not run here, so this checks what can go wrong in the files, against real
stage outputs (a synthetic demonstration through ingest, mirror, fit, simulate and evaluate):
each file is what :mod:`imitate.pipeline.foxglove` generates; the split tree names only
configured panels and every configured panel is placed; every panel has its title under both
apps' keys; every topic a layout shows is written by each stage it is for (the layout for every
log: by one of them); every plotted message path resolves to a number in that topic's message
type (the file's own type, through the project's typestore); the display frame a layout fixes
is in the tf tree of every log it is for, and the layout for every log fixes none (Foxglove then
shows whichever root frame a log has); ``imitate inspect --foxglove`` names each log's layout.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from imitate.pipeline.codecs.tf_tree import read_tree
from imitate.pipeline.foxglove import STAGES, file_name, layout_text
from imitate.pipeline.log import LogReader
from imitate.pipeline.messages import typestore
from imitate.pipeline.steps import run_step
from imitate.stages.demonstration import LOG_EPOCH_NS

ROOT = Path(__file__).resolve().parents[2]
LAYOUTS = {name: json.loads((ROOT / "data" / file_name(name)).read_text(encoding="utf-8"))
           for name in STAGES}
NUMBERS = {"float32", "float64", "int8", "int16", "int32", "int64", "uint8", "uint16", "uint32",
           "uint64"}  # fmt: skip
RUN = ("ingest", "mirror", "fit", "simulate", "evaluate")  # the stages the fixture runs


@pytest.fixture(scope="module")
def logs(tmp_path_factory) -> dict[str, Path]:
    """The log of every stage, for one synthetic demonstration."""
    import os

    from imitate.stages.synth import write_synthetic

    os.environ.setdefault("MUJOCO_GL", "egl")
    d = tmp_path_factory.mktemp("layout")
    f = write_synthetic(d / "synth", seed=4, arms=("right",))[0]
    out = {s: d / f"{s}.mcap" for s in RUN}
    run_step("ingest", [d / "synth" / f"{f.name}.csv"], out["ingest"],
             {"body": "RHAN", "object": "BTL1,BTL2,BTL3"})
    run_step("mirror", [out["ingest"]], out["mirror"], {})
    run_step("fit", [out["mirror"]], out["fit"], {"segments": ["reach", "lift"]})
    run_step("simulate", [out["fit"]], out["simulate"],
             {"reach_segment": "reach", "transport_segment": "lift"})
    run_step("evaluate", [out[s] for s in ("mirror", "fit", "simulate")], out["evaluate"],
             {"figures": False})
    return out


@pytest.fixture(scope="module")
def written(logs) -> dict[str, dict[str, str]]:
    """Stage -> (topic -> message type) of its log."""
    return {s: {t: i.msgtype for t, i in LogReader(p).topics.items()} for s, p in logs.items()}


def _panels(node) -> list[str]:
    if isinstance(node, str):
        return [node]
    return _panels(node["first"]) + _panels(node["second"])


def _topics(layout: dict) -> set[str]:
    out: set[str] = set()
    for cfg in layout["configById"].values():
        out |= set(cfg.get("topics", {}))
        paths = [*cfg.get("paths", []), *([cfg["xAxisPath"]] if "xAxisPath" in cfg else [])]
        out |= {p["value"].split(".", 1)[0] for p in paths}
        for field in ("topicToRender", "topicPath"):
            if cfg.get(field):
                out.add(cfg[field])
    return out


@pytest.mark.parametrize("name", sorted(STAGES))
def test_the_file_is_what_the_module_generates(name: str) -> None:
    text = (ROOT / "data" / file_name(name)).read_text(encoding="utf-8")
    assert text == layout_text(name), "run: python -m imitate.pipeline.foxglove data"


@pytest.mark.parametrize("name", sorted(STAGES))
def test_every_panel_is_configured_placed_and_titled_for_both_apps(name: str) -> None:
    layout = LAYOUTS[name]
    assert sorted(_panels(layout["layout"])) == sorted(layout["configById"])
    for panel, cfg in layout["configById"].items():
        assert cfg["foxglovePanelTitle"] == cfg["lichtblickPanelTitle"] != "", panel
        assert "title" not in cfg, panel  # Foxglove's old Plot key, which Lichtblick drops


@pytest.mark.parametrize("name", sorted(STAGES))
def test_every_topic_is_written_by_the_stages_it_is_for(written, name: str) -> None:
    stages = [s for s in STAGES[name] if s in RUN]
    assert stages
    if name == "layout":  # the layout for every log: each topic by one of them
        missing = _topics(LAYOUTS[name]) - set().union(*(written[s] for s in stages))
        assert not missing, missing
    for stage in stages if name != "layout" else []:
        missing = _topics(LAYOUTS[name]) - set(written[stage])
        assert not missing, (stage, missing)


@pytest.mark.parametrize("name", sorted(STAGES))
def test_the_display_frame_is_in_every_log_it_is_for(logs, name: str) -> None:
    for panel, cfg in LAYOUTS[name]["configById"].items():
        if not panel.startswith("3D!"):
            continue
        if name == "layout":
            assert "followTf" not in cfg  # whichever root frame a log has
        for stage in (s for s in STAGES[name] if s in RUN and "followTf" in cfg):
            _, tree = read_tree(LogReader(logs[stage]))
            assert cfg["followTf"] in tree.frames, (stage, cfg["followTf"])
            hidden = [k.split(":", 1)[1] for k in cfg["transforms"]]
            assert set(hidden) <= set(tree.frames), (stage, hidden)


def _plotted() -> list[tuple[str, str]]:
    out = []
    for name, layout in sorted(LAYOUTS.items()):
        for cfg in layout["configById"].values():
            paths = [*cfg.get("paths", []), *([cfg["xAxisPath"]] if "xAxisPath" in cfg else [])]
            out += [(name, p["value"]) for p in paths]
    return sorted(set(out))


@pytest.mark.parametrize(("name", "path"), _plotted())
def test_every_plotted_path_is_a_number_of_its_message(written, name: str, path: str) -> None:
    topic, fields = path.split(".", 1)
    defs = typestore().fielddefs
    msgtype = next(w[topic] for w in written.values() if topic in w)
    kind: object = None
    for part in fields.split("."):
        field, index = re.fullmatch(r"(\w+)(\[\d+\])?", part).groups()
        entry = dict(defs[msgtype][1])[field]
        nodetype, spec = entry
        if index:  # a sequence or array of the element type
            assert nodetype.name in ("SEQUENCE", "ARRAY"), path
            (nodetype, spec), _count = spec
        if nodetype.name == "NAME":
            msgtype = spec
        else:
            kind = spec[0]  # a base type: (name, string bound)
    assert kind in NUMBERS, (path, kind)


def test_inspect_names_each_logs_layout(logs, imitate) -> None:
    want = {"ingest": "demo", "mirror": "demo", "fit": "fit", "simulate": "simulate",
            "evaluate": "evaluate"}
    for stage, path in logs.items():
        res = imitate("inspect", path, "--foxglove")
        assert res.returncode == 0, res.stderr
        line = res.stdout.strip().splitlines()[-1]
        assert line.startswith("foxglove") and f"data/{file_name(want[stage])}" in line, line
        res = imitate("inspect", path, "--foxglove", "--json")
        assert json.loads(res.stdout)["foxglove_layout"] == f"data/{file_name(want[stage])}"


def test_the_evaluation_is_stamped_at_the_epoch(logs) -> None:
    (m,) = list(LogReader(logs["evaluate"]).messages("/eval/metrics"))
    assert m.log_time_ns == LOG_EPOCH_NS
