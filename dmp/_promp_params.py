"""A ProMP's parameters as a plain dict (``ProMP.get_params`` / ``ProMP.from_params``).

``get_params() -> dict`` returns plain values and numpy float64 arrays (``json``-able with
``.tolist()``; ``from_params`` takes lists back) that :meth:`ProMP.from_params` turns back into
an identical model (the same arrays bit for bit)::

    "kind":                      "promp"
    "n_dims", "n_basis":         int
    "overlap":                   float    basis crossing height (``dmp._promp_basis``)
    "regularization":            float    ridge of the per-demonstration least squares
    "covariance_regularization": float    added to the diagonal of weight_cov (units^2)
    "method":                    "least_squares" | "em"
    "n_iter", "min_delta":       the EM's iteration limit and stopping threshold
    "weight_mean":               ndarray (n_w,)        mu, dimension-major, n_w = n_dims n_basis
    "weight_cov":                ndarray (n_w, n_w)    Sigma (symmetric PSD)
    "weights":                   ndarray (n_demos, n_w)  per-demonstration weights
    "durations":                 ndarray (n_demos,)    s
    "duration":                  float    mean demonstration duration, s (rollout's default)
    "n_demos":                   int
    "noise_variance":            float    (``ProMP.noise_variance_``)
    "iterations":                int      EM iterations run (0 for least squares)

``from_params`` needs "n_dims", "n_basis", "weight_mean", "weight_cov" and "duration"; the
others default to the constructor's defaults and no demonstrations (a distribution predicted
elsewhere, e.g. by regression over task parameters). Shapes, finiteness and the covariance's
symmetry and positive semi-definiteness are checked (ValueError naming the entry).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from imitate.dmp._arguments import check_fitted, param_array, positive
from imitate.dmp._promp_basis import OVERLAP_DEFAULT
from imitate.dmp._promp_condition import psd_matrix


def get(m: Any, kind: str = "promp") -> dict[str, Any]:
    """The plain dict of a fitted :class:`~imitate.dmp.ProMP` (arrays are copies)."""
    check_fitted(m)
    return {
        "kind": kind,
        "n_dims": m.n_dims,
        "n_basis": m.n_basis,
        "overlap": m.overlap,
        "regularization": m.regularization,
        "covariance_regularization": m.covariance_regularization,
        "method": m.method,
        "n_iter": m.n_iter,
        "min_delta": m.min_delta,
        "weight_mean": m.weight_mean_.copy(),
        "weight_cov": m.weight_cov_.copy(),
        "weights": m.weights_.copy(),
        "durations": m.durations_.copy(),
        "duration": m.duration_,
        "n_demos": m.n_demos_,
        "noise_variance": m.noise_variance_,
        "iterations": m.n_iter_,
    }


def build(cls: type, p: dict[str, Any], kind: str = "promp") -> Any:
    """A fitted model of class ``cls`` from such a dict (ValueError for a bad entry)."""
    if p.get("kind", kind) != kind:
        raise ValueError(f"not a {cls.__name__}: kind {p.get('kind')!r}")
    for key in ("n_dims", "n_basis", "weight_mean", "weight_cov", "duration"):
        if key not in p:
            raise ValueError(f"{key} is required")
    m = cls(
        n_dims=int(p["n_dims"]),
        n_basis=int(p["n_basis"]),
        overlap=float(p.get("overlap", OVERLAP_DEFAULT)),
        regularization=float(p.get("regularization", 1e-12)),
        method=str(p.get("method", "least_squares")),
        covariance_regularization=float(p.get("covariance_regularization", 1e-10)),
        n_iter=int(p.get("n_iter", 1000)),
        min_delta=float(p.get("min_delta", 1e-5)),
    )
    nw = m.n_weights
    m.weight_mean_ = param_array(p, "weight_mean", (nw,))
    m.weight_cov_ = psd_matrix(param_array(p, "weight_cov", (nw, nw)), nw, "weight_cov")
    W = np.array(p.get("weights", np.zeros((0, nw))), dtype=float)
    if W.size % nw or not np.all(np.isfinite(W)):
        raise ValueError(f"weights must be finite, of shape (n_demos, {nw}), got {W.shape}")
    m.weights_ = W.reshape(-1, nw)
    m.durations_ = np.array(p.get("durations", []), dtype=float).reshape(-1)
    if m.durations_.size and not np.all(np.isfinite(m.durations_) & (m.durations_ > 0)):
        raise ValueError("durations must be finite and > 0")
    m.duration_ = positive(p["duration"], "duration")
    m.n_demos_ = int(p.get("n_demos", m.weights_.shape[0]))
    m.noise_variance_ = float(p.get("noise_variance", 0.0))
    m.n_iter_ = int(p.get("iterations", 0))
    m.fitted = True
    return m
