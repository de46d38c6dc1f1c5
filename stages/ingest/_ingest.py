"""A raw recording -> a clean :class:`Demonstration`: the ingest stage's core.

Steps, in order, each configurable and each recorded in ``Demonstration.info`` (provenance):

1. units to metres (the reader's unit from the header, an override, or inferred and said);
2. channel selection (hand cluster, position marker, aperture pair, object, body markers);
3. rigid-body fill of hidden cluster markers where >= 3 are visible (:mod:`._cluster`);
4. edge gaps cut off; interior gaps <= ``max_gap`` s interpolated (:mod:`._gaps`); a longer gap
   is an error naming the marker and frames, unless ``long_gaps="cut"`` drops those frames;
5. zero-phase Butterworth low-pass (:mod:`._filter`);
6. a uniform time base at ``rate`` Hz (snapped to frame numbers when the data is uniform, else
   resampled);
7. Kabsch fit of the cluster -> hand pose, quaternion sign continuity;
8. onset/offset trimming by a hand-speed threshold held for a minimum duration (:mod:`._trim`);
   with a label file the kept range is widened to cover every labelled segment (the labels say
   what the demonstration is: a labelled final "hold", where the hand is still, is kept);
9. segments from a label file or the speed minima (:mod:`._segment`).

A :class:`PoseRecording` (BVH joint, generic CSV, bags) goes through the same steps 1, 4-6, 8, 9
on its pose (orientation interpolated by slerp, filtered component-wise and renormalised).

Facts for the mirror stage (read by :mod:`stages.mirror`): ``info["up_axis"]`` (``"z"``,
``"y"``, ``"-y"``, ...) where the reader knows the capture's vertical -- from the file (C3D
``POINT:Y_SCREEN``) or by the format's convention (Vicon, Qualisys, C3D without it, ROS: z; BVH:
y; ``info["up_axis_source"]`` says which; TRC and generic CSV: not set) -- and
``info["hand_frame_flip"]``, how the hand frame of the other arm relates to this one's mirror
image: ``"z"`` for a marker-cluster fit (x towards the first marker, z the normal of the first
three: a mirror-placed cluster has x and y mirrored and z negated), ``"conjugate"`` for BVH
joints (``M R M``: the joint frames are the world axes in the rest pose on both sides).
"""

from __future__ import annotations

import os
from typing import Any

import numpy as np

from imitate.dmp.rotations import quat_continuous, quat_from_matrix
from imitate.stages.demonstration import LOG_EPOCH_NS, Demonstration
from imitate.stages.errors import InputError
from imitate.stages.ingest import _cluster, _segment, _trim
from imitate.stages.ingest._params import SEGMENT_KEYWORDS, IngestParams
from imitate.stages.ingest._pieces import Channels, prepare_channels
from imitate.stages.ingest._raw import MarkerRecording, PoseRecording
from imitate.stages.ingest._units import to_metres


def clean(recording: MarkerRecording | PoseRecording, params: IngestParams) -> Demonstration:
    """Turn a raw recording into a clean demonstration.

    Parameters
    ----------
    recording : MarkerRecording or PoseRecording
        What a reader returned.
    params : IngestParams
        The clean-up parameters (the reader options were the reader's).

    Returns
    -------
    Demonstration
        Frame ``capture``, metres, uniform time base, ``info`` listing every decision.

    Raises
    ------
    InputError
        Unknown markers (the message lists those that exist), all-empty markers, gaps longer
        than ``max_gap``, bad parameters.
    """
    p = params
    info = _reader_facts(recording)
    warnings = list(recording.warnings)
    scale = _units(recording, p, info)
    ch: Channels = prepare_channels(recording, p, scale, info, warnings)
    position, orientation = _hand_pose(ch, info)
    labelled = _labelled(recording, ch, p.segments)
    trim_ref = ch.trim_track if ch.trim_track is not None else position
    lo, hi = _trim_range(ch.t, trim_ref, p, labelled, info)
    sl = slice(lo, hi + 1)

    def cut(a: np.ndarray | None) -> np.ndarray | None:
        return None if a is None else np.ascontiguousarray(a[sl])

    t_out = ch.t[sl]
    ref = position if position is not None else trim_ref
    segments = _segments(t_out, None if ref is None else ref[sl], p, labelled, info, warnings)
    info["warnings"] = warnings
    info["samples"] = len(t_out)
    info["duration_s"] = round(float(t_out[-1] - t_out[0]), 6)
    return Demonstration(
        t=t_out,
        position=cut(position),
        orientation=cut(orientation),
        frame_id="capture",
        child_frame_id="hand",
        # a recording without a clock of its own (start 0) starts at the fixed log epoch
        start_time_ns=int(recording.start_time_ns) or LOG_EPOCH_NS,
        joint_names=list(ch.joint_names),
        joints=cut(ch.joints),
        aperture=cut(ch.aperture),
        object_position=cut(ch.object_position),
        object_orientation=cut(ch.object_orientation),
        markers={k: cut(v) for k, v in ch.markers.items()},
        segments=segments,
        arm=ch.arm,
        source=os.path.basename(os.fspath(recording.path)),
        info=info,
    )


def _reader_facts(recording: MarkerRecording | PoseRecording) -> dict[str, Any]:
    """What the reader knows about the capture (format, vertical, hand frame convention)."""
    info: dict[str, Any] = {"source_format": recording.info.get("format", "")}
    if recording.info.get("up_axis"):
        info["up_axis"] = recording.info["up_axis"]
        info["up_axis_source"] = recording.info.get("up_axis_source", "reader")
    if recording.info.get("hand_frame_flip"):
        info["hand_frame_flip"] = recording.info["hand_frame_flip"]
    return info


def _units(recording: MarkerRecording | PoseRecording, p: IngestParams,
           info: dict[str, Any]) -> float:
    """Metres per unit of the recording (the option, else the file's unit)."""
    unit = p.units or recording.units
    try:
        scale = to_metres(unit)
    except ValueError as e:
        raise InputError(recording.path, str(e)) from None
    info["units"] = {"file_unit": unit, "source": "option" if p.units else
                     recording.units_source, "to_metres": scale}
    return scale


def _hand_pose(ch: Channels, info: dict[str, Any]
               ) -> tuple[np.ndarray | None, np.ndarray | None]:
    """The hand's position and orientation: a Kabsch fit of the cluster, or the reader's pose."""
    if ch.cluster is None:
        return ch.position, ch.orientation
    fit = _cluster.fit_cluster(ch.cluster, ch.ref)
    position = fit.p
    if ch.position_offset is not None:
        position = fit.p + np.einsum("tij,j->ti", fit.R, ch.position_offset)
    elif ch.position_track is not None:
        position = ch.position_track
    orientation = quat_continuous(quat_from_matrix(fit.R))
    res = fit.residual
    info["fit_residual_filtered_rms_mm"] = round(float(np.sqrt(np.mean(res**2))) * 1e3, 4)
    # a mirror-placed cluster on the other hand gives the same x, y mirrored and z negated
    # (z is the normal of the first three markers): the mirror stage's hand flip "z"
    info["hand_frame_flip"] = "z"
    return position, orientation


def _labelled(recording: MarkerRecording | PoseRecording, ch: Channels, seg: Any) -> list:
    """The labelled segments of a label file (read first: trimming keeps each one whole)."""
    if seg is None or seg in SEGMENT_KEYWORDS:
        return []
    labels = _segment.read_label_file(seg)
    if recording.frames is None:
        raise InputError(seg, "the recording has no frame numbers to match the label file")
    return _segment.segments_from_labels(seg, labels, ch.frame_numbers, ch.frame_times)


def _trim_range(t: np.ndarray, trim_ref: np.ndarray | None, p: IngestParams,
                labelled: list, info: dict[str, Any]) -> tuple[int, int]:
    """First and last sample kept: the onset/offset of the hand speed, widened to the labels."""
    lo, hi = 0, len(t) - 1
    thr = p.trim_threshold
    if not (thr and trim_ref is not None and len(t) > 2):
        info["trim"] = {"threshold": thr, "applied": False,
                        "why": "disabled" if not thr else "no hand position"}
        return lo, hi
    lo, hi = _trim.onset_offset(t, trim_ref, thr, p.trim_min_duration, p.trim_lowpass_hz)
    info["trim"] = {"threshold": thr, "min_duration_s": p.trim_min_duration,
                    "speed_lowpass_hz": p.trim_lowpass_hz or 0.0,
                    "rule": "first/last run of speed >= threshold x sustained peak lasting "
                    ">= min_duration",
                    "reference": p.trim_marker or "hand position",
                    "speed_onset_s": round(float(t[lo]), 6),
                    "speed_offset_s": round(float(t[hi]), 6)}
    if labelled:
        lo2 = min(lo, int(np.searchsorted(t, min(x.start for x in labelled) - 1e-9)))
        hi2 = max(hi, int(np.searchsorted(t, max(x.end for x in labelled) + 1e-9)) - 1)
        info["trim"]["widened_to_labels"] = bool(lo2 < lo or hi2 > hi)
        lo, hi = lo2, min(hi2, len(t) - 1)
    info["trim"].update(onset_s=round(float(t[lo]), 6), offset_s=round(float(t[hi]), 6),
                        samples_removed=int(lo + len(t) - 1 - hi))
    return lo, hi


def _segments(t_out: np.ndarray, ref_track: np.ndarray | None, p: IngestParams,
              labelled: list, info: dict[str, Any], warnings: list[str]) -> list:
    """The segments: none, the speed minima, or the label file's (clipped to the kept range)."""
    seg = p.segments
    if seg in (None, "none"):
        info["segments"] = {"source": "none"}
        return []
    if seg in ("auto", "speed"):
        if ref_track is None or len(t_out) <= 2:
            info["segments"] = {"source": "none", "why": "no hand position"}
            return []
        s = _trim.speed(t_out, ref_track)
        segments = _segment.segments_from_speed(
            t_out, s, p.segment_prominence, p.segment_min_duration, p.segment_stop)
        info["segments"] = {"source": "speed minima", "prominence": p.segment_prominence,
                            "min_duration_s": p.segment_min_duration,
                            "stop": p.segment_stop, "count": len(segments)}
        return segments
    segments, dropped = _segment.clip_segments(labelled, float(t_out[0]), float(t_out[-1]))
    info["segments"] = {"source": os.path.basename(os.fspath(seg)), "count": len(segments),
                        "outside_trimmed_range": dropped}
    if dropped:
        warnings.append(f"{dropped} labelled segments lie outside the recorded range")
    return segments
