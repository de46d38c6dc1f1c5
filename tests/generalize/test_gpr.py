"""GPR generalization (``method="gpr"``, ``stages.generalize._gpr``)."""

from __future__ import annotations

import numpy as np
import pytest

from imitate.stages.generalize import Predictor
from imitate.stages.generalize._gpr import GPR


def _data(n: int, noise: float, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    X = rng.uniform(-1.0, 1.0, (n, 2))
    f = np.column_stack([np.sin(2 * X[:, 0]) + X[:, 1], 0.5 * X[:, 0] - X[:, 1] ** 2,
                         np.full(n, 3.0)])
    return X, f + noise * rng.standard_normal(f.shape) * [1, 1, 0]


def test_recovers_a_smooth_function_to_the_noise() -> None:
    X, P = _data(60, 0.05)
    g = GPR(np.ones(2)).fit(X, P)
    Xq, Pq = _data(200, 0.0, seed=1)
    err = g.predict(Xq) - Pq
    # the posterior mean is within a few noise levels of the truth inside the data
    assert np.sqrt(np.mean(err[:, :2] ** 2)) < 0.05
    np.testing.assert_allclose(g.predict(Xq)[:, 2], 3.0, atol=1e-9)  # a constant column


def test_predictive_spread_grows_away_from_the_data() -> None:
    X, P = _data(30, 0.02)
    g = GPR(np.ones(2)).fit(X, P)
    near = g.predict_std(X[:5])
    far = g.predict_std(np.array([[6.0, 6.0]]))
    assert np.all(far[0, :2] > 3 * near[:, :2].max())
    assert np.all(g.predict_std(X)[:, 2] == 0)  # no spread for a constant output


def test_linear_trend_outside_the_library() -> None:
    """The dot-product term keeps a linear relation going outside the library (a goal that
    moves with the object), where a squared-exponential GP alone returns to the mean."""
    rng = np.random.default_rng(2)
    X = rng.uniform(-1, 1, (25, 1))
    P = 2.0 * X + 0.01 * rng.standard_normal(X.shape)
    g = GPR(np.ones(1)).fit(X, P)
    assert g.predict(np.array([[3.0]]))[0, 0] == pytest.approx(6.0, rel=0.05)


def test_deterministic_and_through_the_predictor() -> None:
    X, P = _data(20, 0.05)
    a = Predictor("gpr").fit(X, P).predict(X[:3])
    b = Predictor("gpr").fit(X, P).predict(X[:3])
    np.testing.assert_array_equal(a, b)
    assert Predictor("gpr").fit(X, P).predict_std(X[:3]).shape == (3, 3)
    assert Predictor("lwr").fit(X, P).predict_std(X[:3]) is None


def test_spread_is_the_posterior_of_the_mean() -> None:
    """predict_std is the GP posterior's standard deviation of the mean, without the white
    noise (Rasmussen & Williams eq. 2.26): k(x, x) - s_n^2 - k*^T (K + s_n^2 I)^-1 k*, with
    K + s_n^2 I the fitted kernel on the training inputs; times the column's spread."""
    X, P = _data(25, 0.05)
    g = GPR(np.ones(2)).fit(X, P[:, :1])
    Xq = np.array([[0.1, -0.2], [2.0, 2.0]])
    k, Z, Zq = g.gp_.kernel_, g.gp_.X_train_, g._inputs(Xq)
    noise = k.k2.noise_level
    K = k(Z) + 1e-10 * np.eye(len(Z))        # the white term is on its diagonal
    Ks = k(Zq, Z)                             # no white term between different inputs
    var = k.diag(Zq) - noise - np.einsum("ij,ji->i", Ks, np.linalg.solve(K, Ks.T))
    np.testing.assert_allclose(g.predict_std(Xq)[:, 0], np.sqrt(var) * P[:, 0].std(),
                               rtol=1e-6)
