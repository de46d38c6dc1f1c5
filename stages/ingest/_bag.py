"""ROS 1 bags, ROS 2 bags (sqlite3 or mcap storage) and MCAP files, via ``rosbags``.

The hand pose comes from one of

- a topic of ``geometry_msgs/PoseStamped``, ``geometry_msgs/TransformStamped``,
  ``geometry_msgs/PoseWithCovarianceStamped`` or ``nav_msgs/Odometry`` (``body`` = topic name),
- a frame in ``tf2_msgs/TFMessage`` topics (``/tf``, ``/tf_static``): ``body`` = the transform's
  ``child_frame_id``; the pose is the transform from its parent frame as recorded, or, with
  ``frame``, the composed chain from any ancestor frame (:mod:`stages.ingest._tf`); a frame fixed
  to its parent (``/tf_static``, a tool or grip site on a link) is composed up to the root of
  its tree, where it moves.

Sample times are the message header stamps (the log time where a stamp is zero), sorted; ``t``
counts from the first stamp and ``start_time_ns`` is that stamp. ROS lengths are metres and
world frames z up (REP 103), so ``info["up_axis"] = "z"`` by that convention.

``rosbags.highlevel.AnyReader`` reads all of these: a ``.bag`` file is ROS 1, anything else
ROS 2 (a bag directory with ``metadata.yaml``, or a single ``.db3`` / ``.mcap`` file). A file whose
suffix does not match its content (``#ROSBAG V2.0``, ``\\x89MCAP0``, ``SQLite format 3``) is read
through a symbolic link with the right suffix in a temporary folder.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from imitate.stages.errors import InputError, name_some
from imitate.stages.ingest import _tf
from imitate.stages.ingest._plausible import MAX_QUATERNION_NORM
from imitate.stages.ingest._raw import PoseRecording

if TYPE_CHECKING:
    from rosbags.highlevel import AnyReader

__all__ = ["read_bag", "sniff_bag", "sniff_mcap"]

_MAGIC = {b"#ROSBAG V2.0": ".bag", b"\x89MCAP0\r\n": ".mcap", b"SQLite format 3\x00": ".db3"}
_POSE_TYPES = {
    "geometry_msgs/msg/PoseStamped": "pose",
    "geometry_msgs/msg/TransformStamped": "transform",
    "geometry_msgs/msg/PoseWithCovarianceStamped": "pose.pose",
    "nav_msgs/msg/Odometry": "pose.pose",
}
_TF_TYPE = "tf2_msgs/msg/TFMessage"


def sniff_mcap(head: bytes) -> bool:
    """True when ``head`` starts with the MCAP magic (an MCAP file, e.g. an imitate log)."""
    return head.startswith(b"\x89MCAP0\r\n")


def sniff_bag(head: bytes) -> bool:
    """True when ``head`` starts like a ROS 1 bag, an MCAP file, a ROS 2 sqlite3 bag or a ROS 2
    bag's ``metadata.yaml``."""
    return any(head.startswith(m) for m in _MAGIC) or head.lstrip().startswith(
        b"rosbag2_bagfile_information"
    )


def _suffix_for(path: Path) -> str | None:
    """The suffix that rosbags needs for this file's content (None for a directory)."""
    if path.is_dir():
        return None
    with open(path, "rb") as f:
        head = f.read(16)
    for magic, suffix in _MAGIC.items():
        if head.startswith(magic):
            return suffix
    return ""


def _stamp_ns(stamp: Any) -> int:
    return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)


def _pose_of(msg: Any, kind: str) -> tuple[int, str, list[float]]:
    header = msg.header
    if kind == "transform":
        tr = msg.transform
        p, q = tr.translation, tr.rotation
    else:
        pose = msg.pose if kind == "pose" else msg.pose.pose
        p, q = pose.position, pose.orientation
    return _stamp_ns(header.stamp), header.frame_id, [p.x, p.y, p.z, q.x, q.y, q.z, q.w]


def _bulk_pose_stamped(raws: list[bytes], ros2: bool
                       ) -> tuple[np.ndarray, str, np.ndarray] | None:
    """Stamps (ns), the frame id and (n, 7) pose values of serialized PoseStamped messages that
    all share one frame id, decoded at once from their fixed layout (numpy, no per-message
    deserializer: that was 2/3 of reading a large bag); None when they do not share it (the
    caller then deserializes message by message).

    ROS 2 (little-endian CDR): 4-byte encapsulation, stamp (int32 sec, uint32 nanosec),
    frame_id (uint32 length with the NUL, bytes), padding to 8, 7 float64. ROS 1: uint32 seq,
    stamp (uint32 secs, nsecs), frame_id (uint32 length, bytes), 7 float64.
    """
    first = bytes(raws[0])
    size = len(first)
    if any(len(r) != size for r in raws):
        return None
    if size < 16 or (ros2 and first[:2] != b"\x00\x01"):  # CDR: little-endian only
        return None
    n_str = int.from_bytes(first[12:16], "little")  # both: the stamp at 4, the name at 16
    head, stamp_at = 16 + n_str, 4
    name = first[16:head]
    if ros2:  # the string carries its NUL, and the doubles are aligned to 8
        start, name = 4 + -(-(12 + n_str) // 8) * 8, name.rstrip(b"\x00")
    else:
        start = head
    if start + 56 != size:
        return None
    block = np.frombuffer(b"".join(raws), dtype=np.uint8).reshape(len(raws), size)
    if not (block[:, 12:head] == block[0, 12:head]).all():  # one frame id for all
        return None
    sec = block[:, stamp_at:stamp_at + 4].copy().view("<i4" if ros2 else "<u4")[:, 0]
    nsec = block[:, stamp_at + 4:stamp_at + 8].copy().view("<u4")[:, 0]
    values = block[:, start:].copy().view("<f8")
    try:
        frame = name.decode("utf-8")
    except UnicodeDecodeError:
        return None
    return sec.astype(np.int64) * 1_000_000_000 + nsec.astype(np.int64), frame, values


def _collect(
    reader: AnyReader, body: str | None, frame: str | None, shown: str
) -> tuple[list, dict, list[str]]:
    """Samples (stamp_ns, log_ns, values) for ``body``, facts about where they came from, and
    the warnings of composing a tf chain."""
    topics = {c.topic: c.msgtype for c in reader.connections}
    pose_topics = sorted(t for t, m in topics.items() if m in _POSE_TYPES)
    tf_topics = sorted(t for t, m in topics.items() if m == _TF_TYPE)
    if body is None:
        if len(pose_topics) == 1:  # the one pose topic (tf frames are the alternatives)
            body = pose_topics[0]
        else:
            raise InputError(shown, f"say which pose with --body; {_available(reader, topics)}")
    samples: list[tuple[int, int, list[float]]] = []
    facts: dict = {"body": body}
    if body in topics:
        if frame is not None:
            raise InputError(shown, f"--frame applies to tf frames, not to the topic {body!r}")
        kind = _POSE_TYPES.get(topics[body])
        if kind is None:
            raise InputError(
                shown,
                f"topic {body!r} is {topics[body]}, not a pose; {_available(reader, topics)}",
            )
        conns = [c for c in reader.connections if c.topic == body]
        frames = set()
        items = [(con.msgtype, log_ns, raw) for con, log_ns, raw in
                 reader.messages(connections=conns)]
        bulk = _bulk_pose_stamped([r for _, _, r in items], reader.is2) if kind == "pose" \
            and items else None
        if bulk is not None:
            stamps, frame, values = bulk
            frames.add(frame)
            samples = [(int(st), int(lg), v) for st, (_, lg, _), v in
                       zip(stamps, items, values.tolist(), strict=True)]
        else:
            for msgtype, log_ns, raw in items:
                stamp, frame, values = _pose_of(reader.deserialize(raw, msgtype), kind)
                frames.add(frame)
                samples.append((stamp, log_ns, values))
        facts.update(source="topic", msgtype=topics[body], frame_id=sorted(frames))
        return samples, facts, []
    child = body.lstrip("/")
    edges = _tf_edges(reader, tf_topics, shown)
    if child not in edges:
        raise InputError(shown, f"no topic or tf frame {body!r}; {_available(reader, topics)}")
    if frame is None and edges[child].static:
        frame = _tf.root(edges, child, shown)  # a fixed link moves with what it hangs on
    if frame is None or frame.lstrip("/") == edges[child].parent:
        edge = edges[child]
        samples = [(s, s, v) for s, v in zip(edge.stamps, edge.values, strict=True)]
        facts.update(source="tf", msgtype=_TF_TYPE, frame_id=[edge.parent])
        return samples, facts, []
    stamps, values, chain, warnings = _tf.compose(edges, child, frame.lstrip("/"), shown)
    facts.update(source="tf", msgtype=_TF_TYPE, frame_id=[frame.lstrip("/")], tf_chain=chain)
    samples = [(int(s), int(s), list(v)) for s, v in zip(stamps, values, strict=True)]
    return samples, facts, list(warnings)


def _tf_edges(reader: AnyReader, tf_topics: list[str], shown: str) -> dict[str, _tf.TfEdge]:
    """Every tf edge by child frame (leading '/' dropped); a child with two parents is an error."""
    edges: dict[str, _tf.TfEdge] = {}
    conns = [c for c in reader.connections if c.topic in tf_topics]
    # (an empty connection list would make AnyReader yield every message)
    for con, log_ns, raw in reader.messages(connections=conns) if conns else ():
        static = con.topic.endswith("tf_static")
        for tf in reader.deserialize(raw, con.msgtype).transforms:
            stamp, parent, values = _pose_of(tf, "transform")
            child, parent = tf.child_frame_id.lstrip("/"), parent.lstrip("/")
            edge = edges.setdefault(child, _tf.TfEdge(parent, static=static))
            if edge.parent != parent:
                raise InputError(
                    shown, f"tf frame {child!r} has several parents: {edge.parent!r}, {parent!r}"
                )
            edge.static = edge.static and static
            edge.stamps.append(stamp if stamp > 0 else log_ns)
            edge.values.append(values)
    return edges


def _available(reader: AnyReader, topics: dict[str, str]) -> str:
    """'topics: /a (type), ...; tf frames: ...' for error messages."""
    listed = name_some([f"{t} ({m.replace('/msg/', '/')})" for t, m in sorted(topics.items())],
                       limit=20, width=600) if topics else ""
    frames: set[str] = set()
    tf = [c for c in reader.connections if c.msgtype == _TF_TYPE]
    if tf:
        for con, _, raw in reader.messages(connections=tf):
            for t in reader.deserialize(raw, con.msgtype).transforms:
                frames.add(t.child_frame_id)
            if len(frames) > 50:
                break
    out = f"topics: {listed or 'none'}"
    if frames:
        out += f"; tf frames: {name_some(sorted(frames), limit=20, width=400)}"
    return out


def _raised_in_library(err: BaseException) -> bool:
    """True unless the innermost frame of ``err``'s traceback is in this package (a bug)."""
    tb = err.__traceback__
    while tb is not None and tb.tb_next is not None:
        tb = tb.tb_next
    if tb is None:
        return True
    return not tb.tb_frame.f_code.co_filename.startswith(os.path.dirname(__file__))


def _bag_target(path: str | os.PathLike[str], shown: str) -> tuple[Path, str | None]:
    """The bag file or folder to open and the suffix its content needs (None: a folder).

    Raises
    ------
    InputError
        No such path, an unreadable file, unknown content, or a folder without metadata.yaml.
    """
    p = Path(path)
    if p.name == "metadata.yaml":
        p = p.parent
    if not p.exists():
        raise InputError(shown, "no such file or directory")
    try:
        suffix = _suffix_for(p)
    except OSError as err:
        raise InputError(shown, f"cannot read: {err.strerror or err}") from None
    if suffix == "":
        raise InputError(shown, "not a ROS bag or MCAP file (unknown content)")
    if p.is_dir() and not (p / "metadata.yaml").exists():
        raise InputError(shown, "a directory without metadata.yaml is not a ROS 2 bag")
    return p, suffix


def _read_samples(
    p: Path, suffix: str | None, shown: str, open_reader: Callable[[Path], AnyReader],
    body: str | None, frame: str | None,
) -> tuple[list, dict, list[str]]:
    """:func:`_collect` on the bag opened by ``open_reader`` (through a symbolic link with the
    right suffix when the file's own suffix does not match its content).

    A failure inside rosbags (a damaged file) becomes an InputError; one in this package (a
    bug) is raised as it is.
    """
    with tempfile.TemporaryDirectory(prefix="imitate-bag-") as tmp:
        target = p
        if suffix is not None and p.suffix != suffix:
            target = Path(tmp) / f"input{suffix}"
            target.symlink_to(p.resolve())
        try:
            with open_reader(target) as reader:
                return _collect(reader, body, frame, shown)
        except InputError:
            raise
        except Exception as err:  # a damaged file can fail anywhere inside rosbags
            if not _raised_in_library(err):
                raise  # a bug here, not a bad file
            detail = " ".join(str(err).split()) or type(err).__name__
            detail = detail.replace(str(target), shown).replace(tmp, "")
            raise InputError(shown, f"cannot read as a ROS bag / MCAP: {detail[:200]}") from None


def _sorted_unique(
    samples: list, name: str, shown: str
) -> tuple[np.ndarray, np.ndarray, list[str]]:
    """Stamps (ns) and pose values sorted by stamp, repeated messages dropped, and warnings.

    Raises
    ------
    InputError
        Two different poses with the same stamp.
    """
    stamps = np.array([s if s > 0 else log for s, log, _ in samples], dtype=np.int64)
    values = np.array([v for _, _, v in samples], dtype=float)
    order = np.argsort(stamps, kind="stable")
    stamps, values = stamps[order], values[order]
    warnings = []
    if (order != np.arange(order.size)).any():
        warnings.append("messages were not in stamp order: sorted by header stamp")
    dup = np.diff(stamps) == 0
    if dup.any():
        same = np.all(values[1:][dup] == values[:-1][dup])
        if not same:
            k = int(np.argmax(dup))
            raise InputError(
                shown, f"{name}: two different poses with the stamp {stamps[k + 1]} ns"
            )
        keep = np.concatenate([[True], ~dup])
        stamps, values = stamps[keep], values[keep]
        warnings.append(f"dropped {int(dup.sum())} repeated messages (same stamp and pose)")
    return stamps, values, warnings


def _quaternion_norms(values: np.ndarray, name: str, shown: str) -> tuple[np.ndarray, list[str]]:
    """Norms of the quaternions in ``values`` (rows x, y, z, qx, qy, qz, qw), and warnings.

    Raises
    ------
    InputError
        Non-finite or out-of-range values, or a zero quaternion.
    """
    if not np.isfinite(values).all():
        raise InputError(shown, f"{name}: non-finite pose values")
    with np.errstate(over="ignore"):
        norm = np.linalg.norm(values[:, 3:], axis=1)
    if not np.isfinite(norm).all() or (norm > MAX_QUATERNION_NORM).any():
        raise InputError(shown, f"{name}: quaternion out of range (norm above "
                         f"{MAX_QUATERNION_NORM:g}: not an orientation)")
    if (norm < 1e-6).any():
        raise InputError(shown, f"{name}: a zero quaternion (orientation not set?)")
    warnings = []
    if (np.abs(norm - 1) > 1e-3).any():
        warnings.append("quaternions were not unit length: normalised")
    return norm, warnings


def read_bag(
    path: str | os.PathLike[str], body: str | None = None, frame: str | None = None
) -> PoseRecording:
    """Read a pose trajectory from a ROS 1 / ROS 2 bag or an MCAP file.

    Parameters
    ----------
    path : str or PathLike
        A ``.bag`` file, a ROS 2 bag directory (or its ``metadata.yaml``), a ``.db3`` or an
        ``.mcap`` file.
    body : str, optional
        A pose topic (``/hand/pose``) or a tf child frame (``hand``). None: the only pose topic
        (an error listing the topics and frames when there are several or none).
    frame : str, optional
        For a tf ``body``: the frame to express it in, any ancestor in the tf tree (the chain is
        composed, see :mod:`stages.ingest._tf`). None: the frame's own parent.

    Returns
    -------
    PoseRecording
        Metres, quaternions (x, y, z, w); ``info`` names the topic / tf parent frame.

    Raises
    ------
    InputError
        Not a readable bag / MCAP, no such topic or frame (the message lists those that exist),
        or repeated stamps.
    """
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_typestore

    shown = os.fspath(path)
    p, suffix = _bag_target(path, shown)
    store = Stores.ROS1_NOETIC if suffix == ".bag" else Stores.ROS2_HUMBLE

    def open_reader(target: Path) -> AnyReader:
        """The rosbags reader of ``target`` with the type store of its ROS version."""
        return AnyReader([target], default_typestore=get_typestore(store))

    samples, facts, warnings = _read_samples(p, suffix, shown, open_reader, body, frame)
    if not samples:
        raise InputError(shown, f"topic {facts['body']!r} has no messages")
    stamps, values, notes = _sorted_unique(samples, facts["body"], shown)
    warnings += notes
    norm, notes = _quaternion_norms(values, facts["body"], shown)
    warnings += notes
    t = (stamps - stamps[0]) / 1e9
    rate = (len(t) - 1) / t[-1] if len(t) > 1 and t[-1] > 0 else None
    return PoseRecording(
        path=shown,
        t=t,
        position=values[:, :3],
        orientation=values[:, 3:] / norm[:, None],
        units="m",
        units_source="header",
        rate=rate,
        start_time_ns=int(stamps[0]),
        warnings=warnings,
        info={"format": "mcap" if suffix == ".mcap" else "bag", **facts,
              "up_axis": "z", "up_axis_source": "convention (ROS REP 103: z up)"},
    )
