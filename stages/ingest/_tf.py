"""A tf tree from recorded ``tf2_msgs/TFMessage`` transforms: a frame's pose in an ancestor frame.

Each edge parent -> child holds its transforms over time (``/tf``) or one constant transform
(``/tf_static``). The pose of ``child`` in ``root`` is the product along the chain

    T_root_child(t) = T_root_a(t) T_a_b(t) ... T_z_child(t),   T = [R p; 0 1]

evaluated at the stamps of the first time-varying edge above ``child`` (its own when it moves).
A time-varying edge is interpolated between its neighbouring stamps as tf2 does: translation
linearly, rotation by slerp; times outside an edge's recorded span are dropped (tf2 refuses to
extrapolate), with a warning.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.spatial.transform import Rotation, Slerp

from imitate.stages.errors import InputError, name_some

__all__ = ["MAX_CHAIN", "TfEdge", "chain", "compose"]

#: most frames composed in one chain: bounds the work a hostile file can ask for
MAX_CHAIN = 1000


@dataclass
class TfEdge:
    """Transforms of one parent -> child edge: stamps (ns) and (x, y, z, qx, qy, qz, qw) rows."""

    parent: str
    stamps: list[int] = field(default_factory=list)
    values: list[list[float]] = field(default_factory=list)
    static: bool = False


def chain(edges: dict[str, TfEdge], child: str, root: str, path: str) -> list[str]:
    """Frames from ``child`` up to (not including) ``root``: [child, parent, ..., below root]."""
    out = [child]
    seen = {child}  # a set: a chain of n frames is checked in O(n), not O(n^2)
    while True:
        edge = edges.get(out[-1])
        if edge is None:
            above = name_some(out, sep=" -> ")
            raise InputError(path, f"tf frame {root!r} is not above {child!r} (chain: {above})")
        if edge.parent == root:
            return out
        if edge.parent in seen:
            loop = name_some([*out, edge.parent], sep=" -> ")
            raise InputError(path, f"tf frames form a loop: {loop}")
        out.append(edge.parent)
        seen.add(edge.parent)
        if len(out) > MAX_CHAIN:
            raise InputError(path, f"tf chain from {child!r} is more than {MAX_CHAIN} frames "
                             f"long before reaching {root!r} (a robot or capture tf tree is a "
                             "few tens deep)")


def root(edges: dict[str, TfEdge], child: str, path: str) -> str:
    """The root of the tree ``child`` hangs in (the first ancestor that is nobody's child)."""
    frame, seen = child, {child}
    while frame in edges:
        frame = edges[frame].parent
        if frame in seen:
            loop = name_some([*seen, frame], sep=" -> ")
            raise InputError(path, f"tf frames form a loop: {loop}")
        seen.add(frame)
    return frame


def _sample(edge: TfEdge, t: np.ndarray) -> tuple[np.ndarray, Rotation, np.ndarray]:
    """Translation (N, 3), rotation and a validity mask of ``edge`` at times ``t`` (ns)."""
    v = np.asarray(edge.values, dtype=float)
    if edge.static:
        return (
            np.tile(v[-1, :3], (t.size, 1)),
            Rotation.from_quat(np.tile(v[-1, 3:], (t.size, 1))),
            np.ones(t.size, bool),
        )
    s = np.asarray(edge.stamps, dtype=np.int64)
    order = np.argsort(s, kind="stable")
    s, v = s[order], v[order]
    keep = np.concatenate([[True], np.diff(s) > 0])  # repeated stamps: the first one
    s, v = s[keep], v[keep]
    ok = (t >= s[0]) & (t <= s[-1])
    # relative to the first stamp: absolute ns (~1.7e18) as float64 would lose 256 ns
    tc = (np.clip(t, s[0], s[-1]) - s[0]).astype(float)
    sf = (s - s[0]).astype(float)
    p = np.stack([np.interp(tc, sf, v[:, k]) for k in range(3)], axis=1)
    if s.size == 1:
        return p, Rotation.from_quat(np.tile(v[0, 3:], (t.size, 1))), ok
    return p, Slerp(sf, Rotation.from_quat(v[:, 3:]))(tc), ok


def compose(
    edges: dict[str, TfEdge], child: str, root: str, path: str
) -> tuple[np.ndarray, np.ndarray, list[str], list[str]]:
    """The pose of ``child`` in ``root`` over time.

    Returns
    -------
    stamps : ndarray of int64 (N,)
    values : ndarray (N, 7)
        x, y, z, qx, qy, qz, qw.
    frames : list of str
        The chain, ``child`` first.
    warnings : list of str
    """
    frames = chain(edges, child, root, path)
    moving = [f for f in frames if not edges[f].static]
    if not moving:
        shown = name_some(frames, sep=" -> ")
        raise InputError(path, f"tf chain {shown} -> {root} is static: no motion")
    t = np.unique(np.asarray(edges[moving[0]].stamps, dtype=np.int64))
    p = np.zeros((t.size, 3))
    R = Rotation.identity(t.size)
    ok = np.ones(t.size, bool)
    for f in reversed(frames):  # from the root down: T = T_parent T_edge
        pe, Re, oke = _sample(edges[f], t)
        p = p + R.apply(pe)
        R = R * Re
        ok &= oke
    warnings = []
    if not ok.any():
        shown = name_some(frames, sep=" -> ")
        raise InputError(path, f"tf chain {shown} -> {root}: no common time span")
    if not ok.all():
        warnings.append(
            f"tf: dropped {int((~ok).sum())} samples outside the recorded span of the chain"
        )
    return t[ok], np.concatenate([p[ok], R.as_quat()[ok]], axis=1), frames, warnings
