"""ProMP conditioning on the task parameter (``method="promp"``, ``_promp_method``)."""

from __future__ import annotations

import numpy as np
import pytest

from imitate.dmp import CartesianDMP
from imitate.stages.generalize import Generalizer, leave_one_out
from imitate.stages.generalize._evaluate import Demo
from imitate.stages.generalize._promp_method import NOISE_GRID, ProMPConditioner


def _library(n: int, seed: int = 0, noise: float = 0.0) -> tuple[np.ndarray, list[dict]]:
    """Reaches whose goal is the task position and whose arc height grows with x[1]."""
    rng = np.random.default_rng(seed)
    X = np.column_stack([rng.uniform(0.3, 0.5, n), rng.uniform(-0.1, 0.1, n),
                         np.full(n, 0.1)])
    t = np.linspace(0.0, 1.2, 121)
    s = t / 1.2
    mj = 10 * s**3 - 15 * s**4 + 6 * s**5
    lib = []
    for x in X:
        P = np.outer(mj, x) + np.outer(np.sin(np.pi * mj), [0.0, 0.0, 0.05 + 0.5 * x[1]])
        P = P + noise * rng.standard_normal(P.shape)
        Q = np.tile([0.0, 0.0, 0.0, 1.0], (t.size, 1))
        lib.append(CartesianDMP(n_basis=30).fit(t, P, Q).get_params())
    return X, lib


def test_linear_family_is_predicted() -> None:
    """A family that is linear in the task: the conditioned mean passes the held-out goal and
    its arc within a few millimetres (ProMP basis and DMP refit approximation)."""
    X, lib = _library(12)
    demos = []
    for x, p in zip(X, lib, strict=True):
        t, P, _ = CartesianDMP.from_params(p).rollout(dt=0.01)
        demos.append(Demo(task=x, params=p, start={"y0": P[0], "q0": np.array([0, 0, 0, 1.0])},
                          t=t, position=P))
    r = leave_one_out(demos, methods=("promp", "mean"), task_slice=slice(0, 3),
                      groups=[[0, 1, 2]])
    assert r["promp"][:, 0].mean() < 0.003 and r["promp"][:, 1].mean() < 0.003
    assert r["promp"][:, 0].mean() < 0.2 * r["mean"][:, 0].mean()


def test_noise_is_chosen_and_the_model_described() -> None:
    X, lib = _library(10, noise=0.002)
    g = Generalizer(method="promp", task_slice=slice(0, 3), groups=[[0, 1, 2]]).fit(X, lib)
    c = g.predictor_
    assert isinstance(c, ProMPConditioner) and c.noise_ in NOISE_GRID
    d = g.describe()
    assert d["method"] == "promp" and d["predicted"] == ["promp_weights", "log_duration"]
    assert d["values"].shape == (10, 6 * 20 + 1)
    p = g.predict(X[0], start={"y0": np.zeros(3), "q0": np.array([0.0, 0.0, 0.0, 1.0])})
    np.testing.assert_array_equal(p["y0"], np.zeros(3))
    std = c.predict_std(X[0])
    assert std.shape == (6 * 20 + 1,) and np.all(std >= 0)
    # Gaussian conditioning: the posterior spread is below the prior's and the same at every
    # query (unlike a GP's, it does not grow away from the library: documented)
    prior = np.sqrt(np.diag(c.cov_)[3:])
    assert np.all(std <= prior + 1e-12)
    np.testing.assert_allclose(c.predict_std(X[0] + [1.0, 1.0, 0.0]), std, rtol=1e-9)


def test_refuses_too_small_a_library() -> None:
    X, lib = _library(2)
    with pytest.raises(ValueError, match=">= 3"):
        ProMPConditioner().fit(X, lib)
