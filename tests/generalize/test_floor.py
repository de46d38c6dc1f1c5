"""The repetition-noise floor (Gamma test, ``stages.generalize._floor``)."""

from __future__ import annotations

import numpy as np
import pytest

from imitate.stages.generalize._floor import gamma_floor


def _library(n: int, sigma: float, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """n "trajectories" of 50 samples: a smooth function of a 1-D task plus i.i.d. noise."""
    rng = np.random.default_rng(seed)
    x = np.sort(rng.uniform(0.0, 1.0, n))
    u = np.linspace(0, 1, 50)
    Y = np.sin(np.pi * u)[None] * (0.2 + 0.1 * x[:, None]) + sigma * rng.standard_normal((n, 50))
    return x[:, None], Y


@pytest.mark.parametrize("sigma", [0.002, 0.01])
def test_estimates_the_noise(sigma: float) -> None:
    """E|y_i - y_j|^2 / 2 = sigma^2 + |f_i - f_j|^2 / 2 for the RMS error: the intercept is
    sigma^2 (within the sampling error of a few hundred pairs)."""
    X, Y = _library(300, sigma)

    def rms(i: int, j: int) -> np.ndarray:
        return np.array([np.sqrt(np.mean((Y[i] - Y[j]) ** 2))])

    (floor,) = gamma_floor(X, np.array([1.0 / X.std()]), rms)
    assert floor == pytest.approx(sigma, rel=0.1)


def test_no_noise_no_floor() -> None:
    X, Y = _library(100, 0.0)

    def rms(i: int, j: int) -> np.ndarray:
        return np.array([np.sqrt(np.mean((Y[i] - Y[j]) ** 2))])

    (floor,) = gamma_floor(X, np.array([1.0 / X.std()]), rms)
    assert floor < 1e-3 * Y.std()


def test_needs_three_demonstrations() -> None:
    with pytest.raises(ValueError, match=">= 3"):
        gamma_floor(np.zeros((2, 1)), np.ones(1), lambda i, j: np.zeros(1))
