"""The in-memory demonstration that ingest produces and mirror and fit consume.

A :class:`Demonstration` is what one log of ``imitate ingest`` or ``imitate mirror`` holds, as
numpy arrays: the hand (end-effector) pose over time and whatever else was tracked. Stage cores
take and return these; ``pipeline.codecs.demo`` converts them to and from the MCAP topics of
DESIGN.md (``/demo/pose``, ``/demo/joints``, ``/demo/aperture``, ``/demo/object/pose``,
``/demo/markers``, ``/demo/segments``, ``/tf``).

Conventions: SI units (m, rad, s); quaternions in ROS order (x, y, z, w); ``t`` in seconds from
the recording start, strictly increasing; ``start_time_ns`` the recording start, so that
log_time = start_time_ns + t * 1e9.

Log time: a recording's own clock where it has one (a Qualisys ``TIME_STAMP``, a bag's stamps, a
CSV's absolute time column), else the fixed epoch :data:`LOG_EPOCH_NS`, 2000-01-01 00:00:00 UTC
(ingest sets it). A fixed epoch keeps outputs byte-identical (no wall clock), and Foxglove's
timeline then reads a plausible date, not 1970; a simulation (no recording clock) starts there too.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

#: log time (ns since the Unix epoch) of the start of a recording without a clock of its own, and
#: of every simulation: 2000-01-01 00:00:00 UTC
LOG_EPOCH_NS = 946_684_800 * 1_000_000_000


@dataclass(frozen=True)
class Segment:
    """A labelled sub-movement, ``start <= t <= end`` in the demonstration's time base (s)."""

    label: str
    start: float
    end: float

    def __post_init__(self) -> None:
        if not self.end >= self.start:
            raise ValueError(f"segment {self.label!r}: end {self.end} before start {self.start}")


@dataclass(frozen=True)
class Demonstration:
    """One demonstration: time, hand pose and optional extra channels.

    Attributes
    ----------
    t : ndarray, shape (T,)
        Sample times in seconds from the recording start, strictly increasing.
    position : ndarray, shape (T, 3) or None
        Hand (end-effector) position in metres, in frame ``frame_id``. None when the input holds
        only joint angles.
    orientation : ndarray, shape (T, 4) or None
        Hand orientation as unit quaternions (x, y, z, w), sign-continuous over time.
    frame_id : str
        ``"capture"`` after ingest, ``"body"`` after mirror correction.
    child_frame_id : str
        Name of the hand frame in ``/tf``.
    start_time_ns : int
        Recording start in nanoseconds since the Unix epoch (:data:`LOG_EPOCH_NS` after ingest
        when the file has no absolute time; 0 by default here).
    joint_names : list of str
        Names of the columns of ``joints``.
    joints : ndarray, shape (T, J) or None
        Joint angles in radians (``/demo/joints``).
    aperture : ndarray, shape (T,) or None
        Grasp aperture in metres (``/demo/aperture``).
    object_position, object_orientation : ndarray or None
        Tracked object pose, (T, 3) and (T, 4); orientation None when fewer than 3 markers.
    markers : dict of str to ndarray, shape (T, 3)
        Named marker trajectories used by later stages (torso, other arm, cluster).
    segments : list of Segment
        Labelled sub-movements (``/demo/segments``).
    arm : str or None
        ``"left"`` or ``"right"`` when known.
    source : str
        The input file's name (no directory: outputs never hold absolute paths).
    info : dict
        What the producing stage decided (units, gaps filled, trimming, ...): goes into provenance.
    """

    t: np.ndarray
    position: np.ndarray | None = None
    orientation: np.ndarray | None = None
    frame_id: str = "capture"
    child_frame_id: str = "hand"
    start_time_ns: int = 0
    joint_names: list[str] = field(default_factory=list)
    joints: np.ndarray | None = None
    aperture: np.ndarray | None = None
    object_position: np.ndarray | None = None
    object_orientation: np.ndarray | None = None
    markers: dict[str, np.ndarray] = field(default_factory=dict)
    segments: list[Segment] = field(default_factory=list)
    arm: str | None = None
    source: str = ""
    info: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        t = np.asarray(self.t, dtype=float)
        if t.ndim != 1 or t.size == 0:
            raise ValueError("t must be a non-empty 1-D array")
        if t.size > 1 and not np.all(np.diff(t) > 0):
            raise ValueError("t must be strictly increasing")
        n = t.size

        def check(name: str, value: np.ndarray | None, shape: tuple[int, ...]) -> None:
            if value is None:
                return
            a = np.asarray(value)
            if a.shape != (n, *shape):
                raise ValueError(f"{name} has shape {a.shape}, expected {(n, *shape)}")

        check("position", self.position, (3,))
        check("orientation", self.orientation, (4,))
        check("aperture", self.aperture, ())
        check("object_position", self.object_position, (3,))
        check("object_orientation", self.object_orientation, (4,))
        if self.joints is not None:
            check("joints", self.joints, (len(self.joint_names),))
        for name, m in self.markers.items():
            check(f"marker {name!r}", m, (3,))
        if (self.position is None) != (self.orientation is None):
            raise ValueError("position and orientation must be given together")
        if self.position is None and self.joints is None:
            raise ValueError("a demonstration needs a pose or joint angles")
        if self.arm not in (None, "left", "right"):
            raise ValueError(f"arm must be 'left', 'right' or None, not {self.arm!r}")

    @property
    def n_samples(self) -> int:
        """Number of samples T."""
        return int(np.asarray(self.t).size)

    @property
    def duration(self) -> float:
        """Duration t[-1] - t[0] in seconds."""
        t = np.asarray(self.t)
        return float(t[-1] - t[0])

    def replace(self, **changes: Any) -> Demonstration:
        """A copy with some fields changed (``dataclasses.replace``)."""
        return replace(self, **changes)

    def segment(self, label: str) -> Demonstration:
        """The part of the demonstration inside the first segment called ``label``.

        Raises
        ------
        KeyError
            If there is no such segment.
        """
        for s in self.segments:
            if s.label == label:
                return self.slice(s.start, s.end, segments=[s])
        raise KeyError(label)

    def slice(
        self, start: float, end: float, segments: list[Segment] | None = None
    ) -> Demonstration:
        """Samples with ``start <= t <= end``; channels cut the same way."""
        t = np.asarray(self.t)
        keep = (t >= start - 1e-12) & (t <= end + 1e-12)
        if not keep.any():
            raise ValueError(f"no samples in [{start}, {end}]")

        def cut(a: np.ndarray | None) -> np.ndarray | None:
            return None if a is None else np.asarray(a)[keep]

        kept = [s for s in self.segments if s.end >= start and s.start <= end]
        return replace(
            self,
            t=t[keep],
            position=cut(self.position),
            orientation=cut(self.orientation),
            joints=cut(self.joints),
            aperture=cut(self.aperture),
            object_position=cut(self.object_position),
            object_orientation=cut(self.object_orientation),
            markers={k: np.asarray(v)[keep] for k, v in self.markers.items()},
            segments=kept if segments is None else segments,
        )
