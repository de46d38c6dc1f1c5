"""A kinematic tf tree: each frame's pose relative to its parent, static ones once.

ROS (and Foxglove) expect ``/tf`` to hold a tree: every frame has one parent, and the pose of a
frame in another is the product of the transforms along the path between them. Transforms that
never change go to ``/tf_static`` (one ``tf2_msgs/msg/TFMessage`` at the first log time, which
Foxglove's 3D panel preloads like ``/tf``, so they are found wherever the scrubber is); the
moving ones go to ``/tf``, one message per sample time.

Poses compose as ``T_a^c = T_a^b T_b^c``: ``p = p_ab + R(q_ab) p_bc``, ``q = q_ab q_bc``
(quaternions x, y, z, w; :mod:`imitate.dmp.rotations`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from imitate.dmp.rotations import matrix_from_quat, quat_conj, quat_mul

STATIC_TOPIC = "/tf_static"
TOPIC = "/tf"


@dataclass(frozen=True)
class Transform:
    """The pose of ``child`` in ``parent``: ``position`` (3,) and ``orientation`` (4,) x, y, z,
    w when static, (M, 3) and (M, 4) (one row per sample time) when moving."""

    parent: str
    child: str
    position: np.ndarray
    orientation: np.ndarray

    @property
    def static(self) -> bool:
        """True when the transform does not change (one pose)."""
        return np.asarray(self.position).ndim == 1


def rotate(q: Any, v: Any) -> np.ndarray:
    """``R(q) v``, broadcast over rows."""
    R = matrix_from_quat(np.asarray(q, dtype=float))
    return np.einsum("...ij,...j->...i", R, np.asarray(v, dtype=float))


def compose(p_ab: Any, q_ab: Any, p_bc: Any, q_bc: Any) -> tuple[np.ndarray, np.ndarray]:
    """``T_a^c = T_a^b T_b^c``: ``(p_ab + R(q_ab) p_bc, q_ab q_bc)``, broadcast over rows."""
    return np.asarray(p_ab, dtype=float) + rotate(q_ab, p_bc), quat_mul(q_ab, q_bc)


def relative(p_a: Any, q_a: Any, p_b: Any, q_b: Any) -> tuple[np.ndarray, np.ndarray]:
    """``T_a^b = (T_w^a)^-1 T_w^b`` of two poses in one frame ``w``."""
    p_a, p_b = np.asarray(p_a, dtype=float), np.asarray(p_b, dtype=float)
    R = matrix_from_quat(np.asarray(q_a, dtype=float))
    return (np.einsum("...ji,...j->...i", R, p_b - p_a),
            quat_mul(quat_conj(np.asarray(q_a, dtype=float)), q_b))


class FrameTree:
    """Transforms that form a tree (one root, every other frame has exactly one parent).

    Parameters
    ----------
    transforms : sequence of Transform

    Raises
    ------
    ValueError
        When ``transforms`` name a frame twice as a child, or a frame is its own ancestor, or
        there is more than one root.
    """

    def __init__(self, transforms: Sequence[Transform]) -> None:
        self.transforms = list(transforms)
        self.parent: dict[str, str] = {}
        for tr in self.transforms:
            if tr.child in self.parent:
                raise ValueError(f"transforms: frame {tr.child!r} has two parents "
                                 f"({self.parent[tr.child]!r} and {tr.parent!r})")
            if tr.child == tr.parent:
                raise ValueError(f"transforms: frame {tr.child!r} is its own parent")
            self.parent[tr.child] = tr.parent
        roots = sorted({p for p in self.parent.values() if p not in self.parent})
        if len(roots) > 1:
            raise ValueError(f"transforms: more than one root frame ({', '.join(roots)})")
        self.root = roots[0] if roots else ""
        for frame in self.parent:
            self.chain(frame)  # raises on a cycle
        self._by_child = {tr.child: tr for tr in self.transforms}

    @property
    def frames(self) -> list[str]:
        """Every frame, the root first, then in the order of the transforms."""
        return [self.root, *self.parent] if self.root else []

    def chain(self, frame: str) -> list[str]:
        """The frames from the root down to ``frame`` (both included)."""
        out = [frame]
        while out[-1] in self.parent:
            out.append(self.parent[out[-1]])
            if len(out) > len(self.parent) + 1:
                raise ValueError(f"transforms: frame {frame!r} is its own ancestor")
        return out[::-1]

    def pose(self, frame: str, n: int) -> tuple[np.ndarray, np.ndarray]:
        """The pose of ``frame`` in the root frame at each of ``n`` sample times, (n, 3) and
        (n, 4), the product of the transforms along :meth:`chain`."""
        if frame != self.root and frame not in self.parent:
            raise ValueError(f"frame: {frame!r} is not in the tree")
        p = np.zeros((n, 3))
        q = np.tile([0.0, 0.0, 0.0, 1.0], (n, 1))
        for child in self.chain(frame)[1:]:
            tr = self._by_child[child]
            p, q = compose(p, q, np.broadcast_to(tr.position, (n, 3)),
                           np.broadcast_to(tr.orientation, (n, 4)))
        return p, q


def write_tree(log: Any, t_ns: np.ndarray, tree: FrameTree) -> None:
    """``/tf_static`` (every static transform, once, at ``t_ns[0]``) and ``/tf`` (the moving
    ones, at every ``t_ns``) of ``tree`` into ``log`` (a :class:`~pipeline.log.LogWriter`)."""
    static = [tr for tr in tree.transforms if tr.static]
    moving = [tr for tr in tree.transforms if not tr.static]
    if static:
        log.write_tf(t_ns[:1], [(tr.parent, tr.child, tr.position, tr.orientation)
                                for tr in static], topic=STATIC_TOPIC)
    if moving:
        log.write_tf(t_ns, [(tr.parent, tr.child, tr.position, tr.orientation)
                            for tr in moving], topic=TOPIC)


def read_tree(reader: Any) -> tuple[np.ndarray, FrameTree]:
    """The sample times (ns, of ``/tf``) and the tree of a log's ``/tf_static`` and ``/tf``
    (a :class:`~pipeline.log.LogReader`); a static transform's last message counts."""
    transforms: list[Transform] = []
    t = np.zeros(0, dtype=np.int64)
    if STATIC_TOPIC in reader.topics:
        for (parent, child), ps in reader.transforms(STATIC_TOPIC).items():
            transforms.append(Transform(parent, child, ps.position[-1], ps.orientation[-1]))
    if TOPIC in reader.topics:
        for (parent, child), ps in reader.transforms(TOPIC).items():
            t = ps.t_ns
            transforms.append(Transform(parent, child, ps.position, ps.orientation))
    return t, FrameTree(transforms)
