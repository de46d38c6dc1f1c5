"""The evaluate step end to end on real stage outputs: /eval/metrics and a valid report."""

from __future__ import annotations

import base64
import io
import re
import subprocess
import sys
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from imitate.pipeline.log import LogReader
from imitate.pipeline.steps import run_step
from imitate.stages.errors import InputError
from imitate.stages.synth import write_synthetic

ROOT = Path(__file__).resolve().parents[2]
VOID = {"meta", "img", "br", "hr", "link", "input"}


class _Checker(HTMLParser):
    def __init__(self) -> None:
        super().__init__()
        self.stack: list[str] = []
        self.images: list[str] = []
        self.errors: list[str] = []
        self.ids: list[str] = []
        self.links: list[str] = []
        self.tags: list[tuple[str, dict]] = []

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        a = dict(attrs)
        self.tags.append((tag, a))
        if "id" in a:
            self.ids.append(a["id"] or "")
        if tag == "a":
            self.links.append(a.get("href") or "")
        if tag == "img":
            self.images.append(a["src"] or "")
        if tag not in VOID:
            self.stack.append(tag)

    def handle_endtag(self, tag: str) -> None:
        if not self.stack or self.stack[-1] != tag:
            self.errors.append(f"unbalanced </{tag}>")
        else:
            self.stack.pop()


@pytest.fixture(scope="module")
def logs(tmp_path_factory: pytest.TempPathFactory) -> list[Path]:
    folder = tmp_path_factory.mktemp("eval")
    files = write_synthetic(folder / "synth", seed=5, positions=[(0.25, 0.3)])
    out = []
    for f in files:
        arm = "RHAN" if f.arm == "right" else "LHAN"
        ing = folder / f"ingest_{f.name}.mcap"
        run_step("ingest", [folder / "synth" / f"{f.name}.csv"], ing,
                 {"format": "vicon-csv", "body": arm})
        mir = folder / f"mirror_{f.name}.mcap"
        run_step("mirror", [ing], mir, {"target_arm": "right"})
        fit = folder / f"fit_{f.name}.mcap"
        run_step("fit", [mir], fit, {})
        out += [ing, mir, fit]
    return out


def test_report_is_valid_html_with_every_image_embedded(logs: list[Path], tmp_path: Path
                                                        ) -> None:
    out = tmp_path / "eval.mcap"
    proc = subprocess.run([sys.executable, "-m", "imitate.pipeline.cli", "evaluate",
                           *map(str, logs),
                           "-o", str(out), "--report", str(tmp_path / "rep")],
                          capture_output=True, text=True, cwd=ROOT)
    assert proc.returncode == 0, proc.stderr
    assert len(proc.stdout.strip().splitlines()) == 1
    page = (tmp_path / "rep" / "report.html").read_text(encoding="utf-8")
    checker = _Checker()
    checker.feed(page)
    checker.close()
    assert not checker.errors and checker.stack == []
    assert checker.images, "the report has plots"
    for src in checker.images:
        m = re.fullmatch(r"data:image/(png|gif|jpeg);base64,([A-Za-z0-9+/=]+)", src)
        assert m, src[:40]
        Image.open(io.BytesIO(base64.b64decode(m.group(2)))).verify()
    assert "http" not in page  # nothing external
    msgs = list(LogReader(out).messages("/eval/metrics"))
    assert len(msgs) == 1
    statuses = {s.name: s for s in msgs[0].msg.status}
    assert len(statuses) == len(logs)
    keys = {kv.key for s in statuses.values() for kv in s.values}
    assert {"demo.duration_s", "demo.path_length_m", "demo.ldlj"} <= keys
    dur = [float(kv.value) for s in statuses.values() for kv in s.values
           if kv.key == "demo.duration_s"]
    assert all(np.isfinite(dur)) and min(dur) > 1.0


def _page(logs: list[Path], folder: Path, params: dict) -> tuple[str, _Checker]:
    run_step("evaluate", logs, folder / "eval.mcap", params)
    page = (folder / "report" / "report.html").read_text(encoding="utf-8")
    checker = _Checker()
    checker.feed(page)
    return page, checker


def test_report_overview_contents_and_details(logs: list[Path], tmp_path: Path) -> None:
    """The page a person opens: what was evaluated by stage, headline cards, a contents list
    whose every link lands on a section, one overview row per reproduction and one error plot
    of all, and the detail plots of the worst reproduction only (3 plots: per axis, speed,
    orientation error); with details="all" every other one's too, folded away."""
    page, checker = _page(logs, tmp_path / "worst", {})
    n = len(logs) // 3
    assert f"<div class='sub'>{len(logs)} logs: {n} ingest, {n} mirror, {n} fit</div>" in page
    assert f"median reproduction error ({n} DMPs)" in page
    assert len(checker.ids) == len(set(checker.ids))
    inner = [h for h in checker.links if h.startswith("#")]
    assert inner and all(h[1:] in checker.ids for h in inner)
    # every other link is an input log, relative to the report's folder
    logs_linked = [h for h in checker.links if not h.startswith("#")]
    assert sorted({(tmp_path / "worst" / "report" / h).resolve() for h in logs_linked}) == \
        sorted({p.resolve() for p in logs})
    assert "imitate inspect LOG --foxglove" in page and "foxglove_fit.json" in page
    overview = page[page.index(">Reproductions</h2>"):]
    overview = overview[:overview.index("</table>")]
    assert overview.count("<tr>") == n + 1  # header + one row per fit
    assert overview.count("class='pass'>pass<") == n
    assert page.count("(largest position error)</") == 2  # its heading and its contents link

    def folded(c: _Checker) -> list[dict]:
        return [a for t, a in c.tags if t == "details" and a.get("class") == "section"
                and "open" not in a]

    sections = [a for t, a in checker.tags if t == "details" and a.get("class") == "section"]
    assert sections and not folded(checker)  # every section foldable, none folded
    _, checker_all = _page(logs, tmp_path / "all", {"details": "all"})
    assert len(folded(checker_all)) == n - 1
    assert len(checker_all.images) == len(checker.images) + 3 * (n - 1)
    with pytest.raises(InputError, match="details must be one of worst, all"):
        run_step("evaluate", logs, tmp_path / "bad" / "eval.mcap", {"details": "some"})
    assert not (tmp_path / "bad").exists()


def test_evaluate_is_deterministic(logs: list[Path], tmp_path: Path) -> None:
    for name in ("a", "b"):
        run_step("evaluate", logs, tmp_path / name / "eval.mcap", {})
    a, b = tmp_path / "a", tmp_path / "b"
    assert (a / "eval.mcap").read_bytes() == (b / "eval.mcap").read_bytes()
    assert (a / "report" / "report.html").read_bytes() == \
        (b / "report" / "report.html").read_bytes()


def test_bad_input_exit_2_and_no_output(tmp_path: Path) -> None:
    bad = tmp_path / "x.mcap"
    bad.write_bytes(b"nope")
    out = tmp_path / "eval.mcap"
    proc = subprocess.run([sys.executable, "-m", "imitate.pipeline.cli", "evaluate", str(bad), "-o",
                           str(out)], capture_output=True, text=True, cwd=ROOT)
    assert proc.returncode == 2
    assert proc.stderr.strip().startswith(f"imitate: error: {bad}: ")
    assert not out.exists() and not (tmp_path / "report").exists()


def test_paths_do_not_change_the_output(logs: list[Path], tmp_path: Path,
                                        monkeypatch: pytest.MonkeyPatch) -> None:
    """Where the inputs and the report are named from (absolute or relative paths, another
    working folder) changes no byte of the log; the report too is the same, as long as it
    stands where it stood to the logs (its links are relative to it)."""
    folder = logs[0].parent
    run_step("evaluate", logs, tmp_path / "a" / "eval.mcap",
             {"report": str((folder.parent / "rep_a").resolve())})
    monkeypatch.chdir(folder)
    rel = [Path(p.name) for p in logs]
    (tmp_path / "b").mkdir()
    run_step("evaluate", rel, tmp_path / "b" / "eval.mcap", {"report": "../rep_b"})
    a, b = tmp_path / "a" / "eval.mcap", tmp_path / "b" / "eval.mcap"
    assert a.read_bytes() == b.read_bytes()
    assert (folder.parent / "rep_a" / "report.html").read_bytes() == \
        (folder.parent / "rep_b" / "report.html").read_bytes()
    run_step("evaluate", rel, tmp_path / "c" / "eval.mcap", {"report": str(tmp_path / "rep_c")})
    assert (tmp_path / "c" / "eval.mcap").read_bytes() == a.read_bytes()
    page = (tmp_path / "rep_c" / "report.html").read_text(encoding="utf-8")
    assert str(tmp_path) not in page and str(folder) not in page  # relative links only


def test_report_folder_that_is_a_file_leaves_nothing(logs: list[Path], tmp_path: Path) -> None:
    blocker = tmp_path / "afile"
    blocker.write_text("x")
    out = tmp_path / "eval.mcap"
    proc = subprocess.run([sys.executable, "-m", "imitate.pipeline.cli", "evaluate",
                           str(logs[0]), "-o",
                           str(out), "--report", str(blocker)], capture_output=True, text=True,
                          cwd=ROOT)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert proc.stderr.strip() == (f"imitate: error: {blocker}: is a file, not a folder (it "
                                   f"would hold {blocker / 'report.html'})")
    assert not out.exists()
