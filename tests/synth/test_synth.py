"""Synthetic demonstrations: determinism, the real Vicon layout, truth consistency, kinematics,
and ingest recovering the truth."""

from __future__ import annotations

import json
import re

import numpy as np
import pandas as pd
import pytest
from click.testing import CliRunner
from scipy.spatial.transform import Rotation

from imitate.stages.ingest import IngestParams, ingest
from imitate.stages.synth import DEFAULT_POSITIONS, MARKER_ORDER, write_synthetic
from imitate.stages.synth._demo import _CLUSTER

NOISE = 0.6  # mm per coordinate (the default)


@pytest.fixture(scope="module")
def synth_dir(tmp_path_factory):
    d = tmp_path_factory.mktemp("synth")
    files = write_synthetic(d, seed=0)
    return d, files


def _vicon_markers(path):
    """Independent minimal parse of a Vicon Trajectories CSV: {marker: (T, 3)} in mm."""
    lines = path.read_text(encoding="utf-8-sig").split("\n")
    names = [c.split(":")[1] for c in lines[2].split(",") if c]
    rows = [r.split(",") for r in lines[5:] if r]
    data = np.array([[float(c) if c else np.nan for c in r] for r in rows])
    return {n: data[:, 2 + 3 * k : 5 + 3 * k] for k, n in enumerate(names)}, data[:, 0]


def _truth(path):
    return pd.read_csv(path)


def test_deterministic_bytes(tmp_path, synth_dir):
    d, files = synth_dir
    again = tmp_path / "again"
    write_synthetic(again, seed=0)
    names = sorted(p.name for p in d.iterdir())
    assert names == sorted(p.name for p in again.iterdir())
    assert len(names) == 3 * len(files) + 1
    for name in names:
        assert (d / name).read_bytes() == (again / name).read_bytes(), name
    other = tmp_path / "other"
    write_synthetic(other, seed=1, positions=DEFAULT_POSITIONS[:1], arms=["right"])
    assert (other / "synth_right_01.csv").read_bytes() != (d / "synth_right_01.csv").read_bytes()


def test_layout_matches_real_vicon_file(synth_dir, data_dir):
    d, files = synth_dir
    assert len(files) == 2 * len(DEFAULT_POSITIONS)
    real = (data_dir / "ue_adl" / "ADL001DR1.csv").read_bytes()
    ours = (d / "synth_right_01.csv").read_bytes()
    for blob in (real, ours):
        assert blob.startswith(b"\xef\xbb\xbfTrajectories\n100\n,,")
        assert blob.endswith(b"\n\n") and b"\r" not in blob
        lines = blob.decode("utf-8-sig").split("\n")
        n_fields = len(lines[3].split(","))
        assert len(lines[2].split(",")) == n_fields + 1  # Nexus' trailing comma
        assert re.fullmatch(r",,(\w+:\w+,,,)+", lines[2])
        assert lines[3] == "Frame,Sub Frame," + ",".join(["X,Y,Z"] * ((n_fields - 2) // 3))
        assert lines[4] == ",," + ",".join(["mm"] * (n_fields - 2))
        row = re.compile(r"\d+,0(,(-?\d+\.\d{6})?)+")
        for k, line in enumerate(lines[5:-2], start=1):
            assert row.fullmatch(line) and len(line.split(",")) == n_fields
            assert line.startswith(f"{k},0,")
    names = [c.split(":")[1] for c in ours.decode("utf-8-sig").split("\n")[2].split(",") if c]
    assert names == list(MARKER_ORDER)


def test_vicon_reader_reads_it(synth_dir):
    from imitate.stages.ingest._vicon import read_vicon

    d, files = synth_dir
    for f in files[:2]:
        rec = read_vicon(d / f"{f.name}.csv")
        assert rec.rate == 100 and rec.units == "mm"
        assert sorted(rec.markers) == sorted(MARKER_ORDER)
        assert rec.t.size == f.frames
        gaps = {m: np.isnan(rec.markers[m][:, 0]).sum() for m in rec.markers}
        assert sum(gaps.values()) == sum(b - a + 1 for _, a, b in set(f.gaps))


def test_gaps_short_and_inside(synth_dir):
    _, files = synth_dir
    for f in files:
        assert 2 <= len(f.gaps) <= 4
        for _, a, b in f.gaps:
            assert (b - a + 1) / 100 < 0.1 and a >= 1 and b < f.frames - 1


def test_truth_consistent_with_markers(synth_dir):
    """Observed markers - truth = white noise of the configured size (statistics of N samples)."""
    d, files = synth_dir
    for f in (files[0], files[3]):
        markers, frames = _vicon_markers(d / f"{f.name}.csv")
        tr = _truth(d / f"{f.name}_truth.csv")
        assert (tr.frame.to_numpy() == frames).all()
        s = "R" if f.arm == "right" else "L"
        P = tr[["x", "y", "z"]].to_numpy() * 1000
        R = Rotation.from_quat(tr[["qx", "qy", "qz", "qw"]].to_numpy())
        cluster = np.stack([markers[f"{s}HAN{k}"] for k in range(1, 5)], axis=1)
        ok = ~np.isnan(cluster).any(axis=(1, 2))
        # centroid of 4 noisy markers: noise sigma / 2 per axis
        centroid_err = cluster[ok].mean(axis=1) - P[ok]
        n = ok.sum()
        assert np.abs(centroid_err.mean(axis=0)).max() < 5 * (NOISE / 2) / np.sqrt(n)
        assert centroid_err.std(axis=0) == pytest.approx(np.full(3, NOISE / 2), rel=0.2)
        # each marker, brought into the true hand frame, is a constant offset (+ noise)
        mirror = np.array([-1.0, 1.0, 1.0]) if f.arm == "left" else np.ones(3)
        for k in range(4):
            local = R[ok].inv().apply(cluster[ok, k] - P[ok])
            np.testing.assert_allclose(local.mean(axis=0), _CLUSTER[k] * mirror, atol=0.15)
            assert local.std(axis=0).max() < 1.25 * NOISE
        # aperture = distance between index and thumb tip markers
        seen = ~np.isnan(markers[f"{s}FTP"][:, 0] + markers[f"{s}THUM"][:, 0])
        dist = np.linalg.norm(markers[f"{s}FTP"] - markers[f"{s}THUM"], axis=1)[seen]
        err = dist - tr.aperture.to_numpy()[seen] * 1000
        assert abs(err.mean()) < 5 * np.sqrt(2) * NOISE / np.sqrt(seen.sum())
        assert err.std() == pytest.approx(np.sqrt(2) * NOISE, rel=0.2)
        # the bottle markers move with the true bottle position
        btl = markers["BTL2"] - tr[["bottle_x", "bottle_y", "bottle_z"]].to_numpy() * 1000
        btl = btl[~np.isnan(btl[:, 0])]
        assert btl.std(axis=0).max() < 1.25 * NOISE


def test_kinematics_are_human_like(synth_dir):
    d, files = synth_dir
    for f in files:
        tr = _truth(d / f"{f.name}_truth.csv")
        seg = {lab: (a, b) for lab, a, b in f.segments}
        assert [lab for lab, _, _ in f.segments] == ["reach", "grasp", "lift", "hold"]
        a, b = seg["reach"]
        P = tr[["x", "y", "z"]].to_numpy()
        v = np.linalg.norm(np.gradient(P, tr.t.to_numpy(), axis=0), axis=1)[a : b + 1]
        s = np.linspace(0, 1, v.size)
        bell = 30 * s**2 * (1 - s) ** 2
        # bell-shaped: peak near the middle, close to the minimum-jerk profile
        assert 0.4 <= np.argmax(v) / (v.size - 1) <= 0.6
        assert np.corrcoef(v, bell)[0, 1] > 0.97
        # the hand turns by 40-60 deg during the reach
        q = tr[["qx", "qy", "qz", "qw"]].to_numpy()
        turn = np.degrees((Rotation.from_quat(q[b]) * Rotation.from_quat(q[a]).inv()).magnitude())
        assert 30 <= turn <= 65
        # aperture: opens to a peak late in the reach, closes on the bottle
        ap = tr.aperture.to_numpy()
        peak = int(np.argmax(ap))
        assert 0.55 <= (peak - a) / (b - a) <= 0.75
        assert ap[seg["hold"][0]] < ap[peak] - 0.02
        # the bottle rises with the hand during the lift, by the demonstration's lift, and
        # stays up
        z = tr.bottle_z.to_numpy()
        assert z[: seg["lift"][0]].max() == 0 and z[-1] == pytest.approx(f.lift[2], abs=1e-6)
        assert 0.05 < z[-1] < 0.3
        # speeds of a calm human reach: peak 0.3-1 m/s
        assert 0.3 < v.max() < 1.0
        # durations that keep the demo fast
        assert 2.5 < f.duration < 4.0


def test_left_is_the_mirror_of_a_right_demo(synth_dir):
    d, files = synth_dir
    left = next(f for f in files if f.arm == "left")
    markers, _ = _vicon_markers(d / f"{left.name}.csv")
    travel = {m: np.nanmax(np.linalg.norm(markers[m] - markers[m][0], axis=1)) for m in markers}
    assert travel["LHAN1"] > 200 and travel["RHAN1"] < 10
    assert left.bottle[0] < 0
    tr = _truth(d / f"{left.name}_truth.csv")
    assert (tr.x < 0).all()


def test_segments_json_like_vmci(synth_dir, data_dir):
    d, files = synth_dir
    ours = json.loads((d / f"{files[0].name}_manually_segmented.json").read_text())
    real = json.loads((data_dir / "vmci_pnp" / "subject1_run1_manually_segmented.json").read_text())
    assert set(ours[0]) == set(real[0]) == {"start index", "end index", "label"}
    assert ours[0]["start index"] == files[0].segments[0][1] + 1  # Vicon Frame numbers from 1
    manifest = json.loads((d / "synth_manifest.json").read_text())
    assert [m["name"] for m in manifest["demos"]] == [f.name for f in files]
    assert "/" not in json.dumps(manifest).replace("/s", "")  # no paths


def test_ingest_recovers_truth(synth_dir):
    """Vicon CSV -> ingest (gap fill, 10 Hz low-pass, Kabsch) -> the true hand pose.

    Bounds from the noise: the centroid of 4 markers has sigma/2 = 0.3 mm per axis (0.52 mm 3-D)
    before filtering, so 1 mm RMS bounds it twice over; Kabsch on a ~33 mm cluster with 0.6 mm
    noise has ~0.6 deg per axis (1.1 deg 3-D) before filtering. The ingest frame differs from the
    truth frame by a constant rotation C = R_truth^T R_ingest, which must not vary.
    """
    d, files = synth_dir
    for f in (files[0], files[5]):
        demo = ingest(d / f"{f.name}.csv", IngestParams(trim_threshold=0, segments="none"))
        tr = _truth(d / f"{f.name}_truth.csv")
        idx = np.round(demo.t * 100).astype(int)
        P = tr[["x", "y", "z"]].to_numpy()[idx]
        err = np.linalg.norm(demo.position - P, axis=1)
        assert np.sqrt(np.mean(err**2)) < 1e-3
        C = Rotation.from_quat(
            tr[["qx", "qy", "qz", "qw"]].to_numpy()[idx]
        ).inv() * Rotation.from_quat(demo.orientation)
        spread = np.degrees((C.mean().inv() * C).magnitude())
        assert np.sqrt(np.mean(spread**2)) < 1.1
        assert demo.arm == f.arm
        assert demo.aperture is not None  # RFTP / RTHUM found by name
        ea = demo.aperture - tr.aperture.to_numpy()[idx]
        assert np.sqrt(np.mean(ea**2)) < 1e-3


def test_ingest_finds_the_true_segments(synth_dir):
    d, files = synth_dir
    f = files[2]
    demo = ingest(d / f"{f.name}.csv")  # --segments auto: the label file beside it
    assert [s.label for s in demo.segments] == ["reach", "grasp", "lift", "hold"]
    for seg, (_, a, b) in zip(demo.segments, f.segments, strict=True):
        # frame k (from 1) is at (k - 1) / 100 s; trimming may clip the outer ends
        assert seg.start == pytest.approx(a / 100, abs=0.011) or seg.start == demo.t[0]
        assert seg.end == pytest.approx(b / 100, abs=0.011) or seg.end == demo.t[-1]


def test_cli(tmp_path):
    from imitate.pipeline.cli import cli

    res = CliRunner().invoke(
        cli,
        [
            "synth",
            str(tmp_path / "out"),
            "--seed",
            "2",
            "--positions",
            "0.2,0.3;0.1,0.25",
            "--arms",
            "right",
        ],
    )
    assert res.exit_code == 0, res.output
    assert res.output.count("\n") == 1 and "wrote 2 demonstrations" in res.output
    assert sorted(p.name for p in (tmp_path / "out").iterdir())[0] == "synth_manifest.json"
    bad = CliRunner().invoke(cli, ["synth", str(tmp_path / "o2"), "--positions", "1,2,3"])
    assert bad.exit_code != 0 and "X,Y" in str(bad.exception)


def test_some_people_lift_less_and_some_more(synth_dir):
    """The bundled positions 3 and 5 are lifted by 8 and 26 cm (with either arm), every other
    one by 12-17 cm (drawn); the manifest says so, and a position's lift must be plausible."""
    d, files = synth_dir
    manifest = json.loads((d / "synth_manifest.json").read_text())
    lifts = {m["name"]: m["lift_m"][2] for m in manifest["demos"]}
    assert lifts == {f.name: f.lift[2] for f in files}
    for arm in ("right", "left"):
        assert lifts[f"synth_{arm}_03"] == 0.08 and lifts[f"synth_{arm}_05"] == 0.26
        others = [lifts[f"synth_{arm}_0{i}"] for i in (1, 2, 4)]
        assert all(0.12 <= v <= 0.17 for v in others)
    from imitate.stages.errors import InputError
    from imitate.stages.synth import synthesize

    with pytest.raises(InputError, match=r"lift 0\.6 m"):
        synthesize(positions=[(0.2, 0.3, 0.6)])
    with pytest.raises(InputError, match="X,Y or X,Y,LIFT"):
        synthesize(positions=[(0.2,)])
