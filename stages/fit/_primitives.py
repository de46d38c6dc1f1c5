"""What a fit produces: :class:`Primitive` (one model and where it belongs) and
:class:`Primitives` (all of a fit, with the reproduction and the fit's info)."""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from imitate.dmp import CartesianDMP, CartesianProMP, ProMP
from imitate.stages.errors import InputError
from imitate.stages.fit._params import FitParams
from imitate.stages.fit._rhythmic import RhythmicDMP

#: why a stage that runs DMPs refuses ProMPs
PROMP_REFUSED = ("the primitives are ProMPs (imitate fit --model promp), and this runs DMPs: fit "
                 "the same demonstrations without --model promp for one DMP learned from all "
                 "of them, or generalize their DMP fits with --method promp")
#: why a stage that runs discrete primitives refuses rhythmic ones
RHYTHMIC_REFUSED = ("the primitives are rhythmic (imitate fit --model rhythmic): simulate and "
                    "generalize take discrete pose primitives; roll a rhythmic one out with "
                    "RhythmicDMP.rollout")


@dataclass
class Primitive:
    """One fitted primitive and where it belongs.

    Attributes
    ----------
    label : str
        Segment label (``reach``, ``transport``, ``movement_1``, ...).
    index : int
        Position of the segment in execution order.
    group : str
        ``pose``, ``position``, ``orientation``, ``aperture`` or ``joints``.
    dof_names : list of str
        Names of the position coordinates (``x, y, z``, joint names, ``aperture``).
    model : DMP, OrientationDMP, CartesianDMP, RhythmicDMP, ProMP or CartesianProMP
    segment_start : float
        Segment start, s from the recording start.
    frame_id : str
        Frame of the demonstration (``capture`` or ``body``).
    reference : ndarray (4,) or None
        Rhythmic primitives with DOFs ``rx, ry, rz`` (``--model rhythmic``): the orientation
        (x, y, z, w) their rotation vector ``r`` is about, ``q = exp(r) reference``.
    """

    label: str
    index: int
    group: str
    dof_names: list[str]
    model: Any
    segment_start: float = 0.0
    frame_id: str = "capture"
    reference: np.ndarray | None = None

    @property
    def rhythmic(self) -> bool:
        """Whether the model is a rhythmic (periodic) DMP."""
        return isinstance(self.model, RhythmicDMP)


@dataclass
class Primitives:
    """The DMPs fitted to one demonstration (what ``imitate fit`` logs, what simulate runs).

    Attributes
    ----------
    items : list of Primitive
        One per segment and DOF group, in execution order (index, then group).
    reproduction : dict
        Per group the rollout of every primitive from its demonstrated start, back to back:
        ``{"pose": {"t": (N,), "position": (N, 3), "orientation": (N, 4)}, "aperture": ...}``
        (t in s from the recording start).
    info : dict
        What was fitted and the reproduction errors per segment (``errors``).
    frame_id : str
        The demonstration's frame.
    start_time_ns : int
        The recording start (log time of t = 0).
    joint_names : list of str
        Names of the joints of a ``joints`` group.
    params : FitParams or None
        How they were fitted (None when unknown).
    """

    items: list[Primitive]
    reproduction: dict[str, dict[str, np.ndarray]] = field(default_factory=dict)
    info: dict[str, Any] = field(default_factory=dict)
    frame_id: str = "capture"
    start_time_ns: int = 0
    joint_names: list[str] = field(default_factory=list)
    params: FitParams | None = None

    def __iter__(self) -> Iterator[Primitive]:
        return iter(self.items)

    def __len__(self) -> int:
        return len(self.items)

    @property
    def labels(self) -> list[str]:
        """Segment labels in execution order (each once)."""
        return list(dict.fromkeys(p.label for p in self.items))

    def pose(self) -> dict[str, Any]:
        """The Cartesian (pose) models by segment label, in execution order (for simulate).

        A label that names several segments (label files repeat ``*_part`` sub-segments) means
        its first one, as everywhere else.

        Raises
        ------
        InputError
            Rhythmic primitives only (``imitate fit --model rhythmic``): simulate and
            generalize run discrete pose primitives.
        """
        out: dict[str, Any] = {}
        for p in self.items:
            if isinstance(p.model, CartesianDMP):
                out.setdefault(p.label, p.model)
        if not out and self.rhythmic:
            raise InputError(None, RHYTHMIC_REFUSED)
        if not out and self.probabilistic:
            raise InputError(None, PROMP_REFUSED)
        return out

    @property
    def probabilistic(self) -> bool:
        """Whether the primitives are ProMPs (``imitate fit --model promp``)."""
        return any(isinstance(p.model, ProMP | CartesianProMP) for p in self.items)

    @property
    def rhythmic(self) -> bool:
        """Whether any primitive is rhythmic (``imitate fit --model rhythmic``)."""
        return any(p.rhythmic for p in self.items)

    def find(self, label: str, groups: Sequence[str] = ("pose", "position")) -> Primitive | None:
        """The primitive of segment ``label`` in the first of ``groups`` it has (None if none)."""
        for group in groups:
            for p in self.items:
                if p.label == label and p.group == group:
                    return p
        return None

    def get(self, label: str, group: str) -> Primitive:
        """The primitive of segment ``label`` and DOF group ``group`` (KeyError if none)."""
        p = self.find(label, (group,))
        if p is not None:
            return p
        raise KeyError(f"no {group} primitive for segment {label!r} "
                       f"(have: {', '.join(f'{p.label}/{p.group}' for p in self.items)})")


def increasing(t: np.ndarray) -> np.ndarray:
    """Mask keeping strictly increasing times (drops a segment's first sample at a junction)."""
    keep = np.ones(t.size, bool)
    last = -np.inf
    for i, v in enumerate(t):
        if v <= last + 1e-9:
            keep[i] = False
        else:
            last = v
    return keep
