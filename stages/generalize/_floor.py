"""The noise floor of generalization: how well any method could predict a held-out demonstration.

A person repeating a task never moves the same way twice.  Model demonstration k as
``y_k = f(x_k) + e_k``: a smooth function of its task parameter plus repetition noise.  No
method can predict the noise, so the leave-one-out error of even the ideal predictor ``f``
is ``E|e_k|``: the floor a method's error is to be read against.

It is estimated by the Gamma test (Stefansson, Koncar & Jones 1997, "A note on the Gamma test",
Neural Computing & Applications 5, 131-133; Evans & Jones 2002, Proc. R. Soc. A 458): predict
demonstration i by its p-th nearest neighbour j = N[i, p] in task space, transported the way
``nearest`` transports it (started at i's start, the goal moved by the task change when the goal
moves with the task), and let E_ip be that prediction's error (path or goal, as in the
leave-one-out).  For a smooth f, with delta_ip = |x_i - x_j|^2 in the standardized task metric,

    gamma(p) = 1/(2n) sum_i E_ip^2  =  A + B delta(p) + ...,    delta(p) = 1/n sum_i delta_ip,

because the error of a neighbour's repetition holds two independent noises (2 var e) plus the
change of f over the distance.  The intercept A of the line through (delta(p), gamma(p)),
p = 1 .. P, estimates var e, a mean square over the demonstrations; the leave-one-out table
reports mean errors, so the floor is sqrt(A) brought to that scale by the nearest neighbours' own
ratio of mean to root-mean-square error, ``mean_i E_i1 / sqrt(mean_i E_i1^2)`` (<= 1; 0 when
A < 0).  With n = 10 to 20
demonstrations the estimate is rough (P = 3 neighbours, a few tens of pairs): read it as "of this
order", and a method close to it as having explained what the data can explain.  The nearest
neighbour itself sits near sqrt(2) x floor, which bounds what any method can gain over it to about
1 - 1/sqrt(2) = 29 % when the library is dense.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from imitate.stages.generalize._model import flat_dict, nest_dict, roles_for

N_NEIGHBOURS = 3


def transported(params: dict[str, Any], dx: np.ndarray | None, start: dict[str, Any],
                relative_goal: bool) -> dict[str, Any]:
    """A demonstration's DMP parameters moved to another task: ``start`` (flat keys) set, the
    3-D goal shifted by ``dx`` (the task position change) when the goal moves with the task."""
    flat = flat_dict(params)
    roles = roles_for(params)
    if relative_goal and dx is not None and roles.goal_position is not None:
        flat[roles.goal_position] = np.asarray(flat[roles.goal_position], float) + dx
    for k, v in start.items():
        if k in flat:
            flat[k] = np.array(v, dtype=float, copy=True)
    return nest_dict(flat)


def gamma_floor(X: np.ndarray, inv_scale: np.ndarray, error: Callable[[int, int], np.ndarray],
                n_neighbours: int = N_NEIGHBOURS) -> np.ndarray:
    """Gamma-test noise floor of each error column (see the module docstring).

    Parameters
    ----------
    X : ndarray (n, d)
        Task parameters.
    inv_scale : ndarray (d,)
        1 / length unit per task column (the methods' base metric).
    error : callable
        ``error(i, j)`` -> error vector (k,) of predicting demonstration i by demonstration j.
    n_neighbours : int
        P, the neighbours per demonstration in the regression (at most n - 1).

    Returns
    -------
    ndarray (k,)
        The floor of each error column (same unit as ``error``).
    """
    X = np.asarray(X, float)
    n = X.shape[0]
    if n < 3:
        raise ValueError(f"the noise floor needs >= 3 demonstrations, got {n}")
    P = min(int(n_neighbours), n - 1)
    Z = X * np.asarray(inv_scale, float)
    D = ((Z[:, None] - Z[None]) ** 2).sum(axis=2)
    np.fill_diagonal(D, np.inf)
    order = np.argsort(D, axis=1, kind="stable")[:, :P]
    errors = [np.array([error(i, int(j)) for i, j in enumerate(order[:, p])])
              for p in range(P)]  # (n, k) per neighbour rank
    d = np.array([D[np.arange(n), order[:, p]].mean() for p in range(P)])  # (P,)
    g = np.array([(E**2).mean(axis=0) / 2.0 for E in errors])  # (P, k)
    first = errors[0]
    if P == 1 or np.ptp(d) <= 1e-12 * max(d.max(), 1.0):
        A = g.min(axis=0)  # no slope to fit: the closest pairs bound the noise from above
    else:
        B = np.polyfit(d, g, 1)
        A = B[1]
    rms = np.sqrt((first**2).mean(axis=0))
    ratio = np.where(rms > 0, first.mean(axis=0) / np.where(rms > 0, rms, 1.0), 1.0)
    return np.sqrt(np.clip(A, 0.0, None)) * ratio
