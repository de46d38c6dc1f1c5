"""How well mirrored demonstrations of one arm match the other arm's: the real-data check.

Each demonstration (already trimmed by ingest between movement onset and offset) is
time-normalized to ``n`` samples over [onset, offset] -- positions by linear interpolation,
orientations by slerp -- or, with ``align="dtw"``, each pair is aligned by dynamic time warping
on positions (Sakoe & Chiba 1978). The difference of two demonstrations is

    position:     mean_t || p_a(t) - p_b(t) ||
    orientation:  mean_t  angle(R_a(t) R_b(t)^T)        (geodesic distance on SO(3))

and, with ``relative=True``, of the motion since onset instead: p(t) - p(0) and R(t) R(0)^T
(what a DMP reproduces when it is given its own start). For a subject, the *cross* difference
(every mirrored-left trial against every right trial) is compared with the *repetition*
variability (every pair of right trials and every pair of left trials): ratio = cross / repetition.
A reflection is an isometry and the hand-frame flip a conjugation, so left-vs-left differences are
the same before and after mirroring.
"""

from __future__ import annotations

from collections.abc import Sequence
from itertools import combinations
from typing import Any

import numpy as np
from scipy.spatial.transform import Rotation, Slerp

from stages.demonstration import Demonstration


def time_normalized(demo: Demonstration, n: int = 101) -> tuple[np.ndarray, Rotation]:
    """Hand positions (n, 3) and orientations (n rotations) at n evenly spaced phases in [0, 1]."""
    if demo.position is None or demo.orientation is None:
        raise ValueError(f"{demo.source}: no hand pose")
    t = np.asarray(demo.t, dtype=float)
    s = (t - t[0]) / (t[-1] - t[0])
    u = np.linspace(0.0, 1.0, n)
    p = np.column_stack([np.interp(u, s, demo.position[:, k]) for k in range(3)])
    r = Slerp(s, Rotation.from_quat(demo.orientation))(u)
    return p, r


def dtw_path(a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Index pairs of the minimum-cost monotone alignment of two point sequences (Euclidean)."""
    cost = np.linalg.norm(a[:, None, :] - b[None, :, :], axis=2)
    n, m = cost.shape
    acc = np.full((n + 1, m + 1), np.inf)
    acc[0, 0] = 0.0
    for i in range(1, n + 1):
        row = acc[i]
        up = np.minimum(acc[i - 1, 1:], acc[i - 1, :-1])  # from (i-1, j) or (i-1, j-1)
        for j in range(1, m + 1):
            row[j] = cost[i - 1, j - 1] + min(up[j - 1], row[j - 1])
    i, j = n, m
    path = []
    while i > 0 and j > 0:
        path.append((i - 1, j - 1))
        k = int(np.argmin([acc[i - 1, j - 1], acc[i - 1, j], acc[i, j - 1]]))
        i, j = (i - 1, j - 1) if k == 0 else (i - 1, j) if k == 1 else (i, j - 1)
    ia, ib = np.array(path[::-1]).T
    return ia, ib


def difference(
    a: tuple[np.ndarray, Rotation],
    b: tuple[np.ndarray, Rotation],
    relative: bool = False,
    align: str = "linear",
) -> tuple[float, float]:
    """Mean position (m) and orientation (rad) difference of two time-normalized poses."""
    (pa, ra), (pb, rb) = a, b
    if relative:
        pa, pb = pa - pa[0], pb - pb[0]
        ra, rb = ra * ra[0].inv(), rb * rb[0].inv()
    if align == "dtw":
        ia, ib = dtw_path(pa, pb)
        pa, pb, ra, rb = pa[ia], pb[ib], ra[ia], rb[ib]
    elif align != "linear":
        raise ValueError(f"align must be 'linear' or 'dtw', not {align!r}")
    pos = float(np.mean(np.linalg.norm(pa - pb, axis=1)))
    ang = float(np.mean((ra * rb.inv()).magnitude()))
    return pos, ang


def symmetry_check(
    rights: Sequence[Demonstration],
    mirrored_lefts: Sequence[Demonstration],
    n: int = 101,
    relative: bool = False,
    align: str = "linear",
) -> dict[str, Any]:
    """Cross difference (mirrored left vs right) beside the repetition variability.

    Parameters
    ----------
    rights, mirrored_lefts : sequences of Demonstration
        One subject's right-arm trials and left-arm trials mirrored onto the right, in one frame.
    n : int
        Samples of the time normalization.
    relative : bool
        Compare the motion since onset (see the module docstring).
    align : {"linear", "dtw"}

    Returns
    -------
    dict
        ``cross``, ``right_right``, ``left_left``, ``repetition`` (each ``[position_m,
        orientation_deg]``, means over the pairs), ``ratio`` (cross / repetition, per component)
        and the pair counts.
    """
    r = [time_normalized(d, n) for d in rights]
    left = [time_normalized(d, n) for d in mirrored_lefts]

    def mean(pairs: list[tuple[float, float]]) -> np.ndarray:
        a = np.asarray(pairs, dtype=float)
        return np.array([a[:, 0].mean(), np.degrees(a[:, 1].mean())])

    cross = [difference(x, y, relative, align) for x in left for y in r]
    rr = [difference(x, y, relative, align) for x, y in combinations(r, 2)]
    ll = [difference(x, y, relative, align) for x, y in combinations(left, 2)]
    c, rep = mean(cross), mean(rr + ll)
    return {
        "cross": c.tolist(),
        "right_right": mean(rr).tolist(),
        "left_left": mean(ll).tolist(),
        "repetition": rep.tolist(),
        "ratio": (c / rep).tolist(),
        "pairs": {"cross": len(cross), "right_right": len(rr), "left_left": len(ll)},
    }
