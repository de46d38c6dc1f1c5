"""ROS 1 / ROS 2 bags and MCAP files written with rosbags' own writers, read back."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest
from rosbags.rosbag1 import Writer as Writer1
from rosbags.rosbag2 import StoragePlugin
from rosbags.rosbag2 import Writer as Writer2
from rosbags.typesys import Stores, get_types_from_msg, get_typestore
from scipy.spatial.transform import Rotation

from imitate.stages.errors import InputError
from imitate.stages.ingest._bag import read_bag, sniff_bag

N = 40
T0_NS = 1_700_000_000_123_456_789
DT_NS = 10_000_000
TS1 = get_typestore(Stores.ROS1_NOETIC)
TS2 = get_typestore(Stores.ROS2_HUMBLE)
for _ts in (TS1, TS2):  # tf2_msgs is not in rosbags' stores: register it as ROS defines it
    _ts.register(
        get_types_from_msg("geometry_msgs/TransformStamped[] transforms", "tf2_msgs/msg/TFMessage")
    )


def _truth(seed: int) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    return rng.normal(size=(N, 3)), Rotation.random(N, random_state=seed).as_quat()


def _header(ts, stamp_ns: int, frame: str):
    H = ts.types["std_msgs/msg/Header"]
    T = ts.types["builtin_interfaces/msg/Time"]
    extra = {"seq": 0} if "seq" in H.__dataclass_fields__ else {}
    return H(**extra, stamp=T(sec=stamp_ns // 10**9, nanosec=stamp_ns % 10**9), frame_id=frame)


def _pose_stamped(ts, stamp, p, q):
    g = ts.types
    pose = g["geometry_msgs/msg/Pose"](
        position=g["geometry_msgs/msg/Point"](x=p[0], y=p[1], z=p[2]),
        orientation=g["geometry_msgs/msg/Quaternion"](x=q[0], y=q[1], z=q[2], w=q[3]),
    )
    return g["geometry_msgs/msg/PoseStamped"](header=_header(ts, stamp, "world"), pose=pose)


def _transform(ts, stamp, parent, child, p, q):
    g = ts.types
    tr = g["geometry_msgs/msg/Transform"](
        translation=g["geometry_msgs/msg/Vector3"](x=p[0], y=p[1], z=p[2]),
        rotation=g["geometry_msgs/msg/Quaternion"](x=q[0], y=q[1], z=q[2], w=q[3]),
    )
    return g["geometry_msgs/msg/TransformStamped"](
        header=_header(ts, stamp, parent), child_frame_id=child, transform=tr
    )


def _messages(ts):
    """(topic, msgtype, log_ns, msg) for a pose topic, a TransformStamped topic and /tf."""
    P, Q = _truth(1)
    P2, Q2 = _truth(2)
    out = []
    for k in range(N):
        stamp = T0_NS + k * DT_NS
        log = stamp + 3_000_000  # arrives 3 ms after the stamp
        out.append(
            (
                "/hand/pose",
                "geometry_msgs/msg/PoseStamped",
                log,
                _pose_stamped(ts, stamp, P[k], Q[k]),
            )
        )
        out.append(
            (
                "/hand/transform",
                "geometry_msgs/msg/TransformStamped",
                log,
                _transform(ts, stamp, "world", "hand", P2[k], Q2[k]),
            )
        )
        tfm = ts.types["tf2_msgs/msg/TFMessage"](
            transforms=[
                _transform(ts, stamp, "world", "elbow", P2[k] + 1, Q2[k]),
                _transform(ts, stamp, "world", "hand", P[k], Q[k]),
            ]
        )
        out.append(("/tf", "tf2_msgs/msg/TFMessage", log, tfm))
    return out


def _write_ros1(path: Path) -> Path:
    with Writer1(path) as w:
        conns = {}
        for topic, msgtype, log, msg in _messages(TS1):
            if topic not in conns:
                conns[topic] = w.add_connection(topic, msgtype, typestore=TS1)
            w.write(conns[topic], log, TS1.serialize_ros1(msg, msgtype))
    return path


def _write_ros2(path: Path, plugin: StoragePlugin) -> Path:
    with Writer2(path, version=9, storage_plugin=plugin) as w:
        conns = {}
        for topic, msgtype, log, msg in _messages(TS2):
            if topic not in conns:
                conns[topic] = w.add_connection(topic, msgtype, typestore=TS2)
            w.write(conns[topic], log, TS2.serialize_cdr(msg, msgtype))
    return path


@pytest.fixture(scope="module")
def bags(tmp_path_factory) -> dict[str, Path]:
    d = tmp_path_factory.mktemp("bags")
    out = {
        "ros1": _write_ros1(d / "demo.bag"),
        "ros2_sqlite3": _write_ros2(d / "demo_sqlite", StoragePlugin.SQLITE3),
        "ros2_mcap": _write_ros2(d / "demo_mcap", StoragePlugin.MCAP),
    }
    mcap = next((d / "demo_mcap").glob("*.mcap"))
    out["mcap_file"] = Path(shutil.copy(mcap, d / "alone.mcap"))
    out["mcap_odd_suffix"] = Path(shutil.copy(mcap, d / "alone.log"))
    out["db3_file"] = next((d / "demo_sqlite").glob("*.db3"))
    out["ros1_odd_suffix"] = Path(shutil.copy(d / "demo.bag", d / "renamed.dat"))
    return out


KINDS = [
    "ros1",
    "ros2_sqlite3",
    "ros2_mcap",
    "mcap_file",
    "mcap_odd_suffix",
    "db3_file",
    "ros1_odd_suffix",
]


@pytest.mark.parametrize("kind", KINDS)
def test_pose_topic(bags, kind):
    P, Q = _truth(1)
    rec = read_bag(bags[kind], body="/hand/pose")
    # CDR / ROS 1 serialisation stores float64 as is: exact
    np.testing.assert_array_equal(rec.position, P)
    np.testing.assert_allclose(rec.orientation, Q, atol=1e-15)
    assert rec.start_time_ns == T0_NS  # header stamp, not the (3 ms later) log time
    np.testing.assert_allclose(rec.t, np.arange(N) * DT_NS / 1e9, atol=1e-12)
    assert rec.rate == pytest.approx(100.0)
    assert rec.info["frame_id"] == ["world"] and rec.units == "m"


@pytest.mark.parametrize("kind", ["ros1", "ros2_mcap", "mcap_file"])
def test_transform_topic_and_tf_frame(bags, kind):
    P, Q = _truth(1)
    P2, _ = _truth(2)
    rec = read_bag(bags[kind], body="/hand/transform")
    np.testing.assert_array_equal(rec.position, P2)
    tf = read_bag(bags[kind], body="hand")
    np.testing.assert_array_equal(tf.position, P)
    np.testing.assert_allclose(tf.orientation, Q, atol=1e-15)
    assert tf.info["source"] == "tf" and tf.info["frame_id"] == ["world"]
    elbow = read_bag(bags[kind], body="/elbow")
    np.testing.assert_array_equal(elbow.position, P2 + 1)


def test_missing_topic_names_what_exists(bags):
    with pytest.raises(InputError) as e:
        read_bag(bags["ros2_mcap"], body="/wrist")
    line = e.value.line()
    assert "/wrist" in line and "/hand/pose" in line and "elbow" in line and "hand" in line
    assert "\n" not in line
    with pytest.raises(InputError, match="--body"):
        read_bag(bags["ros1"])  # several pose topics: ambiguous
    with pytest.raises(InputError, match="not a pose"):
        read_bag(bags["ros1"], body="/tf")


def test_unordered_and_duplicate_stamps(tmp_path):
    P, Q = _truth(3)
    path = tmp_path / "order.bag"
    with Writer1(path) as w:
        c = w.add_connection("/p", "geometry_msgs/msg/PoseStamped", typestore=TS1)
        for k in [0, 2, 1, 3, 3]:
            msg = _pose_stamped(TS1, T0_NS + k * DT_NS, P[k], Q[k])
            w.write(c, T0_NS + 1, TS1.serialize_ros1(msg, "geometry_msgs/msg/PoseStamped"))
    rec = read_bag(path)
    np.testing.assert_array_equal(rec.position, P[:4])
    assert len(rec.warnings) == 2

    def write(path, items):
        with Writer1(path) as w:
            c = w.add_connection("/p", "geometry_msgs/msg/PoseStamped", typestore=TS1)
            for stamp_k, pose_k in items:
                msg = _pose_stamped(TS1, T0_NS + stamp_k * DT_NS, P[pose_k], Q[pose_k])
                w.write(c, T0_NS + 1, TS1.serialize_ros1(msg, "geometry_msgs/msg/PoseStamped"))
        return path

    # the same message twice (same stamp, same pose): dropped with a warning
    path2 = write(tmp_path / "dup.bag", [(0, 0), (1, 1), (1, 1)])
    # two different poses with one stamp: an error
    path3 = write(tmp_path / "dup2.bag", [(0, 0), (1, 1), (1, 2)])
    assert read_bag(path2).t.size == 2
    with pytest.raises(InputError, match="stamp"):
        read_bag(path3)


def test_sniff(bags, data_dir):
    for kind in ("ros1", "mcap_file", "db3_file", "mcap_odd_suffix"):
        assert sniff_bag(bags[kind].read_bytes()[:64]), kind
    assert sniff_bag((bags["ros2_mcap"] / "metadata.yaml").read_bytes()[:64])
    assert not sniff_bag((data_dir / "ue_adl" / "ADL001DR1.csv").read_bytes()[:64])
    assert not sniff_bag(b"HIERARCHY\nROOT Hips")


def test_not_a_bag(tmp_path, data_dir):
    with pytest.raises(InputError, match="not a ROS bag"):
        read_bag(data_dir / "cmu_bvh" / "01_01.bvh")
    empty_dir = tmp_path / "nothing"
    empty_dir.mkdir()
    with pytest.raises(InputError, match=r"metadata\.yaml"):
        read_bag(empty_dir)
    with pytest.raises(InputError, match="no such file"):
        read_bag(tmp_path / "absent.bag")


def test_single_pose_topic_is_the_default(tmp_path):
    """An imitate log (one pose topic plus /tf): no --body needed; an MCAP says so."""
    P, Q = _truth(4)
    path = tmp_path / "log"
    with Writer2(path, version=9, storage_plugin=StoragePlugin.MCAP) as w:
        cp = w.add_connection("/demo/pose", "geometry_msgs/msg/PoseStamped", typestore=TS2)
        ct = w.add_connection("/tf", "tf2_msgs/msg/TFMessage", typestore=TS2)
        for k in range(N):
            stamp = T0_NS + k * DT_NS
            msg = _pose_stamped(TS2, stamp, P[k], Q[k])
            w.write(cp, stamp, TS2.serialize_cdr(msg, "geometry_msgs/msg/PoseStamped"))
            tf = TS2.types["tf2_msgs/msg/TFMessage"](
                transforms=[_transform(TS2, stamp, "capture", "hand", P[k], Q[k])]
            )
            w.write(ct, stamp, TS2.serialize_cdr(tf, "tf2_msgs/msg/TFMessage"))
    mcap = next(path.glob("*.mcap"))
    rec = read_bag(mcap)
    assert rec.info["body"] == "/demo/pose" and rec.info["format"] == "mcap"
    np.testing.assert_array_equal(rec.position, P)
    assert read_bag(path).info["format"] == "bag"  # a ROS 2 bag directory


def _rot_z(angle: np.ndarray) -> np.ndarray:
    return Rotation.from_rotvec(np.outer(angle, [0, 0, 1])).as_quat()


def test_tf_chain_composed(tmp_path):
    """world -> base (50 Hz, moving) -> hand (100 Hz) -> tool (static): tool in world.

    The base moves linearly and turns at a constant rate about z, so tf2-style interpolation
    (linear translation, slerp) between its 50 Hz stamps is exact at the 100 Hz hand stamps; the
    expected pose is a per-sample product of 4x4 matrices.
    """
    n = 41
    rng = np.random.default_rng(5)
    t_hand = T0_NS + np.arange(n) * DT_NS
    t_base = T0_NS + np.arange(0, n + 1, 2) * DT_NS  # every other hand stamp, spanning them
    base_p = lambda t: np.outer((t - T0_NS) / 1e9, [0.5, -0.2, 0.1]) + np.array([1.0, 2, 0])  # noqa: E731
    base_q = lambda t: _rot_z((t - T0_NS) / 1e9 * 1.3)  # noqa: E731
    hand_p = rng.normal(size=(n, 3))
    hand_q = Rotation.random(n, random_state=6).as_quat()
    tool_p = np.array([0.0, 0.1, 0.05])
    tool_q = Rotation.from_euler("x", 30, degrees=True).as_quat()
    path = tmp_path / "chain.bag"
    TF = "tf2_msgs/msg/TFMessage"
    with Writer1(path) as w:
        ctf = w.add_connection("/tf", TF, typestore=TS1)
        cst = w.add_connection("/tf_static", TF, typestore=TS1)
        static = TS1.types[TF](transforms=[_transform(TS1, T0_NS, "hand", "tool", tool_p, tool_q)])
        w.write(cst, T0_NS, TS1.serialize_ros1(static, TF))
        for k in range(n + 1):
            items = []
            if k % 2 == 0:
                tb = t_base[k // 2]
                items.append(_transform(TS1, tb, "/world", "base", base_p(tb)[0], base_q(tb)[0]))
            if k < n:
                items.append(_transform(TS1, t_hand[k], "base", "hand", hand_p[k], hand_q[k]))
            msg = TS1.types[TF](transforms=items)
            w.write(ctf, T0_NS + k * DT_NS, TS1.serialize_ros1(msg, TF))

    def matrix(p, q):
        m = np.eye(4)
        m[:3, :3] = Rotation.from_quat(q).as_matrix()
        m[:3, 3] = p
        return m

    rec = read_bag(path, body="tool", frame="world")
    assert rec.info["tf_chain"] == ["tool", "hand", "base"]
    assert rec.t.size == n  # the hand's stamps (the first moving edge above the tool)
    for k in range(n):
        T = (
            matrix(base_p(t_hand[k : k + 1])[0], base_q(t_hand[k : k + 1])[0])
            @ matrix(hand_p[k], hand_q[k])
            @ matrix(tool_p, tool_q)
        )
        np.testing.assert_allclose(rec.position[k], T[:3, 3], atol=1e-9)
        R = Rotation.from_quat(rec.orientation[k]).as_matrix()
        np.testing.assert_allclose(R, T[:3, :3], atol=1e-9)
    # a frame fixed to its parent (/tf_static: a tool on the hand) moves with what it hangs
    # on: without --frame it is composed up to the root of its tree, here the world
    direct = read_bag(path, body="tool")
    assert direct.info["tf_chain"] == ["tool", "hand", "base"]
    np.testing.assert_array_equal(direct.position, rec.position)
    np.testing.assert_array_equal(direct.orientation, rec.orientation)
    with pytest.raises(InputError, match="not above"):
        read_bag(path, body="base", frame="hand")
    with pytest.raises(InputError, match="tf frames"):
        read_bag(path, body="/tf", frame="world")


def test_cli_frame_option_composes_the_tf_chain(tmp_path, capsys):
    """``imitate ingest BAG --body hand --frame world``: the tf chain world -> base -> hand
    composed (a ROS 1 bag written by rosbags); without --frame, the pose in the parent (base)."""
    from imitate.pipeline.cli import main
    from imitate.pipeline.log import LogReader

    n = 30
    t = T0_NS + np.arange(n) * DT_NS
    base_p, base_q = np.array([1.0, -0.5, 0.2]), _rot_z(np.array([0.7]))[0]  # fixed
    hand_p = np.column_stack([np.linspace(0, 0.3, n), np.zeros(n), np.full(n, 0.1)])
    hand_q = _rot_z(np.linspace(0, 0.5, n))
    TF = "tf2_msgs/msg/TFMessage"
    bag = tmp_path / "tf.bag"
    with Writer1(bag) as w:
        c = w.add_connection("/tf", TF, typestore=TS1)
        for k in range(n):
            msg = TS1.types[TF](transforms=[
                _transform(TS1, int(t[k]), "world", "base", base_p, base_q),
                _transform(TS1, int(t[k]), "base", "hand", hand_p[k], hand_q[k]),
            ])  # fmt: skip
            w.write(c, int(t[k]), TS1.serialize_ros1(msg, TF))
    R_base = Rotation.from_quat(base_q)
    want_p = base_p + R_base.apply(hand_p)
    want_q = (R_base * Rotation.from_quat(hand_q)).as_matrix()

    def imitate(*args: str) -> tuple[int, str]:
        with pytest.raises(SystemExit) as e:
            main(["ingest", str(bag), "--body", "hand", "--trim", "0", "--lowpass", "0",
                  "--segments", "none", *args])
        return e.value.code, capsys.readouterr().err

    for extra, P, Rm in ((["--frame", "world"], want_p, want_q),
                         ([], hand_p, Rotation.from_quat(hand_q).as_matrix())):
        out = tmp_path / f"out{len(extra)}.mcap"
        code, err = imitate("-o", str(out), *extra)
        assert code == 0, err
        got = LogReader(out).poses("/demo/pose")
        np.testing.assert_array_equal(got.t_ns, t)
        np.testing.assert_allclose(got.position, P, atol=1e-9)
        np.testing.assert_allclose(Rotation.from_quat(got.orientation).as_matrix(), Rm, atol=1e-9)
    # an ancestor that is not above the body: exit 2, one line naming it, no output
    out = tmp_path / "bad.mcap"
    code, err = imitate("-o", str(out), "--frame", "hand2")
    assert code == 2 and not out.exists()
    assert "hand2" in err and err.count("\n") == 1, err
