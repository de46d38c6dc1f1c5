"""``imitate fit A.mcap B.mcap ...``: one DMP learned from several demonstrations, and
``--model promp``: one ProMP per segment and DOF group, through the real log layer."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from imitate.dmp import CartesianDMP, CartesianProMP, ProMP
from imitate.pipeline.codecs.demo import write_demo
from imitate.pipeline.log import LogReader, LogWriter
from imitate.pipeline.provenance import Provenance
from imitate.pipeline.steps import run_step
from imitate.stages.fit import FitParams, fit


def _variant(demo, k: int):
    """The demonstration displaced and slowed down a little: a family of repetitions."""
    scale = 1.0 + 0.1 * k
    return dataclasses.replace(
        demo, t=demo.t * scale, position=demo.position + np.array([0.01 * k, -0.005 * k, 0.0]),
        segments=[dataclasses.replace(s, start=s.start * scale, end=s.end * scale)
                  for s in demo.segments], source=f"demo_{k}.csv")


@pytest.fixture
def family(tmp_path, demo):
    paths, demos = [], []
    for k in range(3):
        d = _variant(demo, k)
        path = tmp_path / f"demo_{k}.mcap"
        with LogWriter(path, Provenance(stage="mirror", params={}, inputs=[])) as log:
            write_demo(log, d)
        paths.append(path)
        demos.append(d)
    return paths, demos


def test_family_dmp_is_the_mean_primitive(family):
    _, demos = family
    prims = fit(demos, FitParams(n_basis=20))
    pose = prims.get("reach", "pose").model
    assert isinstance(pose, CartesianDMP)
    # displacements 0, 1, 2 cm and durations x1.0, 1.1, 1.2: the mean primitive starts at the
    # mean start and lasts the mean duration
    np.testing.assert_allclose(pose.position.y0, demos[1].position[0], atol=1e-12)
    assert pose.duration == pytest.approx(1.2 * 1.1, rel=1e-9)
    assert pose.position.demo_weights_.shape == (3, 3, 20)
    err = prims.info["errors"]["reach"]
    assert err["n_demos"] == 3 and err["position_rmse_m_max"] >= err["position_rmse_m"]
    # a pure translation family: the mean reproduction is 1 cm from the outer two, so the
    # spread (mean RMSE) is (1 + 0 + 1) / 3 cm up to the DMP's fit error
    assert err["position_rmse_m"] == pytest.approx(np.hypot(0.01, 0.005) * 2 / 3, abs=1e-3)
    assert prims.info["n_demos"] == 3 and prims.info["demonstrations"][0] == "demo_0.csv"


def test_family_log_feeds_simulate_like_any_fit(family, tmp_path):
    paths, _ = family
    out = tmp_path / "family.mcap"
    line = run_step("fit", paths, out, {"n_basis": 20})
    assert line.startswith("fit: 3 demonstrations: 2 segment(s)")
    r = LogReader(out)
    assert r.topics["/dmp/model"].count == 6  # 2 segments x (pose, aperture, joints)
    assert [i["name"] for i in r.provenance.inputs] == [p.name for p in paths]
    again = tmp_path / "again.mcap"
    run_step("fit", paths, again, {"n_basis": 20})
    assert out.read_bytes() == again.read_bytes()
    from imitate.pipeline.codecs.dmp import read_primitives

    assert set(read_primitives(r)) == {"reach", "transport"}


def test_promp_fit_log_is_lossless(family, tmp_path):
    paths, demos = family
    out = tmp_path / "promp.mcap"
    line = run_step("fit", paths, out, {"model": "promp", "n_basis": 15})
    assert "ProMP" in line and "within 2 sigma" in line  # leave-one-out: 3 demonstrations
    r = LogReader(out)
    assert r.topics["/promp/model"].count == 6 and "/dmp/model" not in r.topics
    assert "/promp/rollout/pose" in r.topics and "/promp/rollout/joints" in r.topics
    import imitate

    back = imitate.load(out)
    direct = fit([imitate.load(p) for p in paths], FitParams(model="promp", n_basis=15))
    assert back.probabilistic and [p.group for p in back.items][:3] == ["pose", "aperture",
                                                                         "joints"]
    for a, b in zip(direct.items, back.items, strict=True):
        assert type(a.model) is type(b.model) and (a.label, a.group) == (b.label, b.group)
        pa, pb = a.model.get_params(), b.model.get_params()
        for k, v in pa.items():
            np.testing.assert_array_equal(np.asarray(v), np.asarray(pb[k]), err_msg=k)
    assert isinstance(back.items[0].model, CartesianProMP)
    assert isinstance(back.items[1].model, ProMP)
    # the mean start is the mean of the demonstrations' reconstructed starts (a translation
    # family: demos[1]'s start), within the worst reconstruction error at z = 0
    from imitate.dmp import promp_basis

    model = back.items[0].model
    P, _ = model.mean(np.array([0.0]))
    phi0 = promp_basis(np.array([0.0]), model.n_basis)[0]
    W = model.weights_.reshape(len(demos), 6, model.n_basis)
    recon = np.array([[phi0 @ W[k, j] for j in range(3)] for k in range(len(demos))])
    worst = max(np.linalg.norm(recon[k] - d.position[0]) for k, d in enumerate(demos))
    np.testing.assert_allclose(P[0], recon.mean(axis=0), atol=1e-12)
    assert np.linalg.norm(P[0] - demos[1].position[0]) <= worst + 1e-12


def test_refusals_exit_2_without_output(imitate, family, demo_log, tmp_path):
    paths, _ = family
    out = tmp_path / "x.mcap"
    for args, what in (
        ([demo_log, "--model", "promp"], "several demonstrations"),
        ([*paths, "--model", "rhythmic"], "fits one demonstration"),
        ([*paths, "--segment", "grasp"], "no segment 'grasp'"),
    ):
        proc = imitate("fit", *args, "-o", out)
        assert proc.returncode == 2 and what in proc.stderr, proc.stderr
        assert len(proc.stderr.strip().splitlines()) == 1 and not out.exists()
    promp = tmp_path / "promp.mcap"
    run_step("fit", paths, promp, {"model": "promp", "n_basis": 10})
    proc = imitate("simulate", promp, "-o", out)
    assert proc.returncode == 2 and "are ProMPs" in proc.stderr and not out.exists()
    fit_log = tmp_path / "fit.mcap"
    run_step("fit", [paths[0]], fit_log, {"n_basis": 10})
    proc = imitate("fit", paths[0], fit_log, "-o", out)
    assert proc.returncode == 2 and "not a demonstration log" in proc.stderr


def test_family_dmp_runs_on_the_simulated_robot(family, tmp_path):
    """The family's mean DMP drives the real dm_control simulation like any fit."""
    paths, _ = family
    fam, sim = tmp_path / "family.mcap", tmp_path / "sim.mcap"
    run_step("fit", paths, fam, {"n_basis": 20})
    line = run_step("simulate", [fam], sim, {"reach_segment": "reach",
                                             "transport_segment": "transport"})
    assert "lifted and held" in line, line
