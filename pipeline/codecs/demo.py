"""A :class:`~stages.demonstration.Demonstration` as the ``/demo/*`` topics of DESIGN.md, and back.

- ``/demo/pose``: geometry_msgs/msg/PoseStamped (frame ``capture`` or ``body``)
- ``/demo/joints``: sensor_msgs/msg/JointState (rad), when joint angles are known
- ``/demo/aperture``: imitate_msgs/msg/ScalarStamped (m), when fingers are tracked
- ``/demo/object/pose``: PoseStamped, or geometry_msgs/msg/PointStamped without orientation
- ``/demo/markers``: visualization_msgs/msg/MarkerArray, one SPHERE per marker (``ns`` = name;
  the hand's markers orange, the object's blue, the others sand-coloured)
- ``/demo/segments``: imitate_msgs/msg/SegmentArray, once, stamped at the recording start
- ``/demo/path``: MarkerArray, once, at the recording start: the hand's path (and the object's)
  as frame-locked line strips in the human's (and the object's) colour, for Foxglove
- ``/tf``: tf2_msgs/msg/TFMessage: frame -> hand (and frame -> object)
- ``/tf_static``: frame -> ``path_centre``, once: a frame at the middle of the hand's path (the
  mean position, the frame's axes), which the Foxglove layouts look at, wherever the recording's
  origin is

log_time = recording start + sample time (ns). ``arm`` and ``info`` travel in the provenance
record's ``info`` (keys ``arm`` and ``demo``).
"""

from __future__ import annotations

from functools import lru_cache
from typing import Any

import numpy as np

from imitate.pipeline.codecs.markers import PALETTE, marker, marker_array, path_marker
from imitate.pipeline.log import LogReader, LogWriter, seconds_to_ns
from imitate.pipeline.log._cdr import FixedLayout
from imitate.pipeline.messages import header, msgclass, time_msg, time_ns
from imitate.stages.demonstration import Demonstration, Segment
from imitate.stages.errors import InputError

MARKER_SCALE = 0.014  # m, sphere diameter shown in Foxglove
#: the static frame at the middle of the hand's path
PATH_CENTRE = "path_centre"


#: colour of a tracked marker that is neither the hand's nor the object's (torso, arm)
BODY_MARKER = (0.78, 0.6, 0.45, 1.0)


@lru_cache(maxsize=16)
def _marker_layout(frame_id: str, names: tuple[str, ...],
                   colors: tuple[tuple[float, ...], ...]) -> FixedLayout:
    msg = marker_array([marker(name, i, "SPHERE", frame_id, (MARKER_SCALE,) * 3, color)
                        for i, (name, color) in enumerate(zip(names, colors, strict=True))])
    return FixedLayout("visualization_msgs/msg/MarkerArray", msg)


def _marker_colors(demo: Demonstration, names: tuple[str, ...]) -> tuple[tuple[float, ...], ...]:
    """The hand cluster's markers in the human's colour, the object's in the object's, the
    others (torso, arm) in :data:`BODY_MARKER` (by the markers ingest names in ``info``)."""
    def names_in(value: Any) -> set[str]:
        return set(value) if isinstance(value, (list, tuple)) else set()  # "none", or absent

    hand_info = demo.info.get("hand")
    hand = names_in(hand_info.get("markers") if isinstance(hand_info, dict) else None)
    obj = names_in(demo.info.get("object"))
    return tuple(PALETTE["object"] if n in obj else PALETTE["human"] if n in hand
                 else BODY_MARKER for n in names)


def write_demo(log: LogWriter, demo: Demonstration, prefix: str = "/demo") -> None:
    """Write every channel of ``demo`` as the ``prefix/*`` topics (and ``/tf``) of ``log``."""
    t_ns = seconds_to_ns(demo.t, demo.start_time_ns)
    frame = demo.frame_id
    if demo.position is not None:
        log.write_poses(f"{prefix}/pose", t_ns, demo.position, demo.orientation, frame)
    if demo.joints is not None:
        log.write_joint_states(f"{prefix}/joints", t_ns, demo.joint_names, demo.joints)
    if demo.aperture is not None:
        log.write_scalars(f"{prefix}/aperture", t_ns, demo.aperture, frame)
    if demo.object_position is not None:
        if demo.object_orientation is not None:
            log.write_poses(f"{prefix}/object/pose", t_ns, demo.object_position,
                            demo.object_orientation, frame)
        else:
            _write_points(log, f"{prefix}/object/pose", t_ns, demo.object_position, frame)
    if demo.markers:
        names = tuple(sorted(demo.markers))
        sec, nsec = np.divmod(t_ns, 1_000_000_000)
        cols: dict[str, Any] = {}
        for i, name in enumerate(names):
            xyz = np.asarray(demo.markers[name], dtype=float)
            cols[f"markers.{i}.header.stamp.sec"] = sec
            cols[f"markers.{i}.header.stamp.nanosec"] = nsec
            for k, axis in enumerate("xyz"):
                cols[f"markers.{i}.pose.position.{axis}"] = xyz[:, k]
        rows = _marker_layout(frame, names, _marker_colors(demo, names)).encode(t_ns.size, cols)
        log.write_raw(f"{prefix}/markers", "visualization_msgs/msg/MarkerArray", rows, t_ns)
    Seg = msgclass("imitate_msgs/msg/Segment")
    segs = [
        Seg(label=s.label,
            start=time_msg(int(seconds_to_ns(s.start, demo.start_time_ns))),
            end=time_msg(int(seconds_to_ns(s.end, demo.start_time_ns))))
        for s in demo.segments
    ]
    arr = msgclass("imitate_msgs/msg/SegmentArray")(
        header=header(demo.start_time_ns, frame), segments=segs
    )
    log.write(f"{prefix}/segments", "imitate_msgs/msg/SegmentArray", arr, demo.start_time_ns)
    _write_paths(log, f"{prefix}/path", demo)
    if demo.position is not None:
        tfs = [(frame, demo.child_frame_id, demo.position, demo.orientation)]
        if demo.object_position is not None:
            q = demo.object_orientation
            if q is None:
                q = np.tile([0.0, 0.0, 0.0, 1.0], (t_ns.size, 1))
            tfs.append((frame, "object", demo.object_position, q))
        log.write_tf(t_ns, tfs)
        centre = np.nanmean(np.asarray(demo.position, dtype=float), axis=0)
        log.write_tf([demo.start_time_ns], [(frame, PATH_CENTRE, centre, (0.0, 0.0, 0.0, 1.0))],
                     topic="/tf_static")
    log.add_info(arm=demo.arm, demo=demo.info, source=demo.source,
                 child_frame_id=demo.child_frame_id)


def _write_paths(log: LogWriter, topic: str, demo: Demonstration) -> None:
    """The hand's and the object's paths as line strips, once (nothing without a position)."""
    paths = [("hand", demo.position, PALETTE["human"]),
             ("object", demo.object_position, PALETTE["object"])]
    markers = [path_marker(ns, i, demo.frame_id, xyz, color, demo.start_time_ns)
               for i, (ns, xyz, color) in enumerate(paths) if xyz is not None]
    if markers:
        log.write(topic, "visualization_msgs/msg/MarkerArray", marker_array(markers),
                  demo.start_time_ns)


def _write_points(
    log: LogWriter, topic: str, t_ns: np.ndarray, xyz: np.ndarray, frame: str
) -> None:
    layout = _point_layout(frame)
    sec, nsec = np.divmod(t_ns, 1_000_000_000)
    xyz = np.asarray(xyz, dtype=float)
    rows = layout.encode(t_ns.size, {"header.stamp.sec": sec, "header.stamp.nanosec": nsec,
                                     "point.x": xyz[:, 0], "point.y": xyz[:, 1],
                                     "point.z": xyz[:, 2]})
    log.write_raw(topic, "geometry_msgs/msg/PointStamped", rows, t_ns)


@lru_cache(maxsize=16)
def _point_layout(frame: str) -> FixedLayout:
    PS = msgclass("geometry_msgs/msg/PointStamped")
    Point = msgclass("geometry_msgs/msg/Point")
    return FixedLayout("geometry_msgs/msg/PointStamped",
                       PS(header=header(0, frame), point=Point(x=0.0, y=0.0, z=0.0)))


def read_demo(reader: LogReader, prefix: str = "/demo") -> Demonstration:
    """The :class:`Demonstration` stored under ``prefix`` in ``reader``'s log.

    Raises
    ------
    InputError
        When the log has neither ``prefix/pose`` nor ``prefix/joints``.
    """
    topics = reader.topics
    pose_topic, joint_topic = f"{prefix}/pose", f"{prefix}/joints"
    if pose_topic not in topics and joint_topic not in topics:
        have = ", ".join(sorted(topics)) or "none"
        raise InputError(reader.name, f"no {pose_topic} or {joint_topic} topic (topics: {have})")
    reader.prefetch(f"{prefix}/{name}" for name in
                    ("pose", "joints", "aperture", "object/pose", "markers", "segments"))
    try:
        return _read_demo(reader, prefix)
    finally:
        reader.release()


def _read_demo(reader: LogReader, prefix: str) -> Demonstration:
    topics = reader.topics
    pose_topic, joint_topic = f"{prefix}/pose", f"{prefix}/joints"
    start_ns = 0
    segments: list[Segment] = []
    seg_topic = f"{prefix}/segments"
    if seg_topic in topics:
        for m in reader.messages(seg_topic):
            start_ns = time_ns(m.msg.header.stamp)
            segments = [
                Segment(s.label, (time_ns(s.start) - start_ns) / 1e9,
                        (time_ns(s.end) - start_ns) / 1e9)
                for s in m.msg.segments
            ]
            break
    fields: dict[str, Any] = {"segments": segments, "start_time_ns": start_ns}
    t_ns = None
    if pose_topic in topics:
        ps = reader.poses(pose_topic)
        t_ns = ps.t_ns
        fields.update(position=ps.position, orientation=ps.orientation, frame_id=ps.frame_id)
    if joint_topic in topics:
        js = reader.joint_states(joint_topic)
        t_ns = js.t_ns if t_ns is None else t_ns
        _same_times(reader, joint_topic, t_ns, js.t_ns)
        fields.update(joint_names=js.names, joints=js.position)
    ap_topic = f"{prefix}/aperture"
    if ap_topic in topics:
        ta, values = reader.scalars(ap_topic)
        _same_times(reader, ap_topic, t_ns, ta)
        fields["aperture"] = values
    obj_topic = f"{prefix}/object/pose"
    if obj_topic in topics:
        if topics[obj_topic].msgtype == "geometry_msgs/msg/PointStamped":
            msgs = list(reader.messages(obj_topic))
            _same_times(reader, obj_topic, t_ns, np.array([m.log_time_ns for m in msgs]))
            fields["object_position"] = np.array(
                [[m.msg.point.x, m.msg.point.y, m.msg.point.z] for m in msgs], dtype=float)
        else:
            op = reader.poses(obj_topic)
            _same_times(reader, obj_topic, t_ns, op.t_ns)
            fields.update(object_position=op.position, object_orientation=op.orientation)
    mk_topic = f"{prefix}/markers"
    if mk_topic in topics:
        fields["markers"] = _read_markers(reader, mk_topic, t_ns)
    prov = reader.provenance
    info = prov.info if prov is not None else {}
    fields["arm"] = info.get("arm")
    fields["info"] = dict(info.get("demo") or {})
    first_input = prov.inputs[0]["name"] if prov and prov.inputs else ""
    fields["source"] = info.get("source") or first_input
    fields["child_frame_id"] = info.get("child_frame_id") or "hand"
    t = (t_ns - start_ns) / 1e9
    try:
        return Demonstration(t=t, **fields)
    except ValueError as exc:
        raise InputError(reader.name, f"inconsistent demonstration topics ({exc})") from None


def _same_times(reader: LogReader, topic: str, ref: np.ndarray | None, t: np.ndarray) -> None:
    if ref is not None and (ref.shape != t.shape or not np.array_equal(ref, t)):
        raise InputError(reader.name, f"topic {topic} is not sampled at the pose's times")


def _read_markers(reader: LogReader, topic: str, t_ns: np.ndarray | None) -> dict[str, np.ndarray]:
    first = None
    payloads, times = [], []
    for _, _, t, data in reader.raw([topic]):
        payloads.append(bytes(data))
        times.append(t)
    if not payloads:
        return {}
    _same_times(reader, topic, t_ns, np.asarray(times, dtype=np.int64))
    first = reader.decode(payloads[0], "visualization_msgs/msg/MarkerArray", topic)
    names = tuple(m.ns for m in first.markers)
    colors = tuple((c.r, c.g, c.b, c.a) for c in (m.color for m in first.markers))
    frame = first.markers[0].header.frame_id if names else ""
    rec = _marker_layout(frame, names, colors).decode(payloads)
    out = {}
    if rec is not None:
        for i, name in enumerate(names):
            out[name] = np.stack([rec[f"markers.{i}.pose.position.{a}"] for a in "xyz"], axis=1)
        return out
    msgs = [reader.decode(d, "visualization_msgs/msg/MarkerArray", topic) for d in payloads]
    for i, name in enumerate(names):
        out[name] = np.array([[m.markers[i].pose.position.x, m.markers[i].pose.position.y,
                               m.markers[i].pose.position.z] for m in msgs], dtype=float)
    return out
