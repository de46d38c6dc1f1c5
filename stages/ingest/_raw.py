"""What a reader returns before clean-up: raw samples as the file holds them.

Marker formats (Vicon CSV, Qualisys TSV, C3D, TRC) give a :class:`MarkerRecording`; formats that
hold a pose or joint angles directly (BVH joint, generic CSV, ROS bags / MCAP) give a
:class:`PoseRecording`. ``stages.ingest`` turns either into a clean
:class:`stages.demonstration.Demonstration` (units, gaps, filter, resampling, trimming, segments).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np


@dataclass
class MarkerRecording:
    """Marker trajectories as read.

    Attributes
    ----------
    path : str
        The file as the user named it (for error messages).
    t : ndarray, shape (T,)
        Sample times in seconds from the first sample (from the file's time column, else
        frame / rate).
    frames : ndarray of int, shape (T,)
        The file's own frame numbers (label files refer to these).
    markers : dict of str to ndarray, shape (T, 3)
        Positions in the file's units; NaN where the marker was not seen (a gap).
    units : str
        ``"mm"``, ``"cm"`` or ``"m"``: the unit of ``markers``.
    units_source : str
        ``"header"`` when the file says so, ``"inferred"`` when guessed from magnitudes.
    rate : float or None
        Nominal sample rate in Hz from the header.
    start_time_ns : int
        Absolute recording start when the header has one, else 0.
    warnings : list of str
        Things the reader noticed and worked around (e.g. header frame count != data).
    info : dict
        Reader-specific facts for provenance (header fields used, ...).
    """

    path: str
    t: np.ndarray
    frames: np.ndarray
    markers: dict[str, np.ndarray]
    units: str = "mm"
    units_source: str = "header"
    rate: float | None = None
    start_time_ns: int = 0
    warnings: list[str] = field(default_factory=list)
    info: dict[str, Any] = field(default_factory=dict)


@dataclass
class PoseRecording:
    """A pose (and/or joint angles) over time, as read.

    Attributes
    ----------
    path : str
        The file as the user named it.
    t : ndarray, shape (T,)
        Sample times in seconds from the first sample.
    position : ndarray, shape (T, 3) or None
        In ``units``; NaN rows are gaps.
    orientation : ndarray, shape (T, 4) or None
        Quaternions (x, y, z, w); NaN rows are gaps.
    joint_names : list of str
    joints : ndarray, shape (T, J) or None
        Joint angles in radians.
    markers : dict of str to ndarray, shape (T, 3)
        Other tracked points (e.g. BVH joint positions that mirror correction can use).
    units : str
        Length unit of ``position`` and ``markers``.
    units_source : str
        ``"header"``, ``"option"`` or ``"inferred"``.
    frames : ndarray of int, shape (T,) or None
        The file's frame numbers, when it has them.
    rate, start_time_ns, warnings, info
        As in :class:`MarkerRecording`.
    """

    path: str
    t: np.ndarray
    position: np.ndarray | None = None
    orientation: np.ndarray | None = None
    joint_names: list[str] = field(default_factory=list)
    joints: np.ndarray | None = None
    markers: dict[str, np.ndarray] = field(default_factory=dict)
    units: str = "m"
    units_source: str = "header"
    frames: np.ndarray | None = None
    rate: float | None = None
    start_time_ns: int = 0
    warnings: list[str] = field(default_factory=list)
    info: dict[str, Any] = field(default_factory=dict)
