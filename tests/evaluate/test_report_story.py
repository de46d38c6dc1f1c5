"""The report tells the story: per simulation the person's path, the DMP and the robot; the
keyframes spread over approach, grasp, lift and hold; the library with its queries; foldable
sections, metrics grouped by item, every log linked with its Foxglove layout."""

from __future__ import annotations

import io
import re

import numpy as np
from PIL import Image

from imitate.stages.demonstration import Demonstration, Segment
from imitate.stages.evaluate import Generalized, Simulation, evaluate, report_html
from imitate.stages.evaluate._keyframes import keyframes
from tests.evaluate._episode import episode


def _jpeg(level: int) -> bytes:
    buf = io.BytesIO()
    Image.fromarray(np.full((24, 32, 3), level, np.uint8)).save(buf, format="JPEG")
    return buf.getvalue()


def _rendered() -> Simulation:
    """The constructed episode (reach 0-2 s, close 2-2.5 s, transport 2.5-3.5 s, hold to
    4.99 s) with a frame every 0.1 s."""
    times = [round(0.1 * k, 1) for k in range(50)]
    return Simulation("simulate:00", episode(), [_jpeg(k) for k in range(50)], times)


def test_keyframes_are_one_per_phase_of_the_story():
    """Approach half-way through the reach (0.995 s -> the frame at 1.0 s), grasp at the end of
    the closing (2.49 s -> 2.5 s), lift half-way through the transport (2.995 s -> 3.0 s),
    hold at the end (4.99 s -> the last frame, 4.9 s): four distinct frames, in order."""
    sim = _rendered()
    got = keyframes(sim.result, sim.frame_times)
    assert [k for k, _ in got] == [10, 25, 30, 49]
    captions = [c for _, c in got]
    assert [c.split(" at ")[0] for c in captions] == ["approach", "grasp", "lift", "hold"]
    assert captions[0].startswith("approach at t = 1.00 s") and "4.90 s" in captions[-1]
    assert keyframes(sim.result, []) == []
    # a frame too far from a moment (a 2 s camera) is left out, none is shown twice
    sparse = keyframes(sim.result, [0.0, 2.0, 4.0])
    assert len({k for k, _ in sparse}) == len(sparse)


def _library() -> tuple[dict[str, Demonstration], Generalized]:
    t = np.linspace(0, 2, 201)
    demos = {}
    for i, y in enumerate((-0.25, -0.15)):
        P = np.column_stack([0.3 + 0.1 * t, y + 0 * t, -0.2 + 0.05 * t])
        Q = np.tile([0.0, 0.0, 0.0, 1.0], (len(t), 1))
        demos[f"mirror:d{i}"] = Demonstration(t=t, position=P, orientation=Q, frame_id="body",
                                              segments=[Segment("reach", 0.0, 1.0),
                                                        Segment("lift", 1.0, 2.0)])
    gen = Generalized("generalize:00", np.array([0.5, -0.2, -0.18]), "object_start", t,
                      demos["mirror:d0"].position + np.array([0, 0.05, 0]), "body",
                      np.array([[0.5, -0.25, -0.18], [0.5, -0.15, -0.18]]),
                      list(demos), ["reach", "lift"])
    return demos, gen


def test_the_report_tells_the_story():
    demos, gen = _library()
    sim = _rendered()
    ev = evaluate(demos, [], [sim], generalized=[gen])
    titles = [s.title for s in ev.sections]
    assert titles.index("Generalized to the queries") < titles.index("Simulations") < \
        titles.index("Simulation: simulate:00")
    lib = ev.sections[titles.index("Generalized to the queries")]
    _, rows = lib.table
    assert rows[0][:4] == ["generalize:00", "object_start", "(0.500, -0.200, -0.180)",
                           "(0.500, -0.200, -0.100)"]
    story = ev.sections[titles.index("Simulation: simulate:00")]
    captions = [im[2] for im in story.images]
    assert "the person's hand (retargeted" in captions[0] and "grasp point" in captions[0]
    assert len(story.frames) == 4
    logs = [("simulate:00", "../simulate/00.mcap", "foxglove_simulate.json"),
            ("mirror:d0", "../mirror/d0.mcap", "foxglove_demo.json")]
    page = report_html(ev, "t", "s", logs)
    alts = re.findall(r"alt='([^']*)'", page)
    assert len(alts) == len(set(alts)) >= 4 + 3  # keyframes, story, timeline, GIF, library
    # every section folds (open), the log of the simulation under its title, all logs listed
    assert page.count("<details class='section'") == len(ev.sections) + 2  # + logs, metrics
    assert "log: <a href='../simulate/00.mcap'>" in page
    assert page.count("foxglove_simulate.json") == 2 and "imitate inspect LOG --foxglove" in page
    # the metric table grouped by item: one folded group each
    for item in ("simulate:00", "mirror:d0", "mirror:d1"):
        assert re.search(rf"<details><summary><span>{re.escape(item)}</span>: \d+ metrics",
                         page), item
