"""What Foxglove's 3D panel is given: a kinematic tf tree, the scene's geometry, paths, metrics.

On a real chain (a synthetic demonstration through ingest, mirror, fit and simulate): the
simulate log's ``/tf_static`` + ``/tf`` form one tree rooted at ``world`` whose chain down the
arm is the model's body tree, and composing it gives back MuJoCo's own world poses of the links
(to rounding: ~12 compositions of unit quaternions and metre-sized offsets, each exact to a few
ulp, so 1e-12 m / 1e-12); every marker of every log sits in a frame of its log's tree; the
geometry is every visible geom of the model, once, frame-locked; the per-step metrics end at the
logged summary; logs start at the fixed epoch. A small hand-written MJCF model checks the tree
against ``mj_kinematics`` for the joints the Jaco does not have (slide, an off-centre hinge with a
reference angle, two joints on one body, a free body) and the primitive geoms.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from imitate.pipeline.codecs.tf_tree import FrameTree, Transform, read_tree
from imitate.pipeline.log import LogReader, LogWriter
from imitate.stages.demonstration import LOG_EPOCH_NS

MARKER_TOPICS = ("/sim/robot/markers", "/sim/path", "/demo/path", "/demo/markers")
ARM = ["world", "robot_base", "b_base", "b_1", "b_2", "b_3", "b_4", "b_5", "b_6", "hand"]
TOL = 1e-12


@pytest.fixture(scope="module")
def chain(tmp_path_factory) -> dict:
    """ingest (with the bottle's markers), mirror, fit logs and a simulation of the fit, both
    as the in-memory result and as its log."""
    import os

    from imitate.pipeline.steps import run_step
    from imitate.pipeline.steps.simulate import read_primitives, write
    from imitate.stages.simulate import SimulateParams, simulate
    from imitate.stages.synth import write_synthetic

    os.environ.setdefault("MUJOCO_GL", "egl")
    d = tmp_path_factory.mktemp("scene")
    f = write_synthetic(d / "synth", seed=4, arms=("right",))[0]
    out = {s: d / f"{s}.mcap" for s in ("ingest", "mirror", "fit", "sim", "sim2")}
    run_step("ingest", [d / "synth" / f"{f.name}.csv"], out["ingest"],
             {"body": "RHAN", "object": "BTL1,BTL2,BTL3"})
    run_step("mirror", [out["ingest"]], out["mirror"], {})
    run_step("fit", [out["mirror"]], out["fit"], {"segments": ["reach", "lift"]})
    r = simulate(read_primitives(out["fit"]),
                 SimulateParams(reach_segment="reach", transport_segment="lift"))
    for name in ("sim", "sim2"):
        with LogWriter(out[name], None) as log:
            write(log, r)
    return {**out, "result": r}


def _tree(path: Path) -> tuple[np.ndarray, FrameTree]:
    return read_tree(LogReader(path))


def test_the_simulate_tf_is_the_kinematic_chain(chain) -> None:
    _, tree = _tree(chain["sim"])
    assert tree.root == "world"
    for i in (1, 2, 3):
        assert tree.chain(f"b_finger_tip_{i}") == [*ARM, f"b_finger_{i}", f"b_finger_tip_{i}"]
    assert tree.chain("grip_site") == [*ARM, "grip_site"]
    assert tree.parent["bottle"] == "world" and tree.parent["side_camera"] == "world"


def test_static_transforms_are_latched_once_on_tf_static(chain) -> None:
    r = LogReader(chain["sim"])
    assert [m.log_time_ns for m in r.messages("/tf_static")] == [LOG_EPOCH_NS]
    static = {(p, c) for p, c in r.transforms("/tf_static")}
    moving = {(p, c) for p, c in r.transforms("/tf")}
    assert not {c for _, c in static} & {c for _, c in moving}
    assert {("world", "robot_base"), ("robot_base", "b_base"), ("b_6", "hand"),
            ("hand", "grip_site"), ("world", "side_camera")} <= static
    # exactly the bodies with a joint move: six arm links, three fingers, the free bottle
    assert {c for _, c in moving} == {*ARM[3:9], "b_finger_1", "b_finger_2", "b_finger_3",
                                      "bottle"}
    assert r.topics["/tf"].count == len(chain["result"].t)


def test_the_composed_tree_gives_back_mujocos_world_poses(chain) -> None:
    from imitate.dmp.rotations import angle_between

    r = chain["result"]
    t, tree = _tree(chain["sim"])
    assert t.size == len(r.t)
    for i, body in enumerate(r.link_names):
        p, q = tree.pose(body.rsplit("/", 1)[-1], t.size)
        np.testing.assert_allclose(p, r.link_position[:, i], rtol=0, atol=TOL, err_msg=body)
        assert angle_between(q, r.link_orientation[:, i]).max() < TOL, body
    p, q = tree.pose("grip_site", t.size)
    np.testing.assert_allclose(p, r.ee_position, rtol=0, atol=TOL)
    assert angle_between(q, r.ee_orientation).max() < 1e-9  # ee_q went through a matrix
    p, q = tree.pose("bottle", t.size)  # a child of world: its logged pose as it is
    np.testing.assert_array_equal(p, r.bottle_position)


def test_read_composes_the_links_back_in_robot_base(chain) -> None:
    from imitate.pipeline.steps.simulate import read

    r, back = chain["result"], read(LogReader(chain["sim"]))
    names = [n.rsplit("/", 1)[-1] for n in r.link_names]
    assert set(names) <= set(back.link_names)
    for i, name in enumerate(names):
        j = back.link_names.index(name)
        np.testing.assert_allclose(back.link_position[:, j], r.link_position[:, i], rtol=0,
                                   atol=TOL, err_msg=name)
    np.testing.assert_array_equal(back.t, r.t)  # times count from the episode's start


@pytest.mark.parametrize("log", ["sim", "ingest", "mirror"])
def test_every_marker_is_in_a_frame_of_its_logs_tree(chain, log: str) -> None:
    reader = LogReader(chain[log])
    _, tree = _tree(chain[log])
    frames = set(tree.frames)
    seen = 0
    arrays = [t for t, i in reader.topics.items()
              if i.msgtype == "visualization_msgs/msg/MarkerArray"]
    assert set(arrays) >= {t for t in MARKER_TOPICS if t in reader.topics}
    if log == "sim":
        assert "/sim/human/path" in arrays  # the person's retargeted path too
    for topic in arrays:
        for m in reader.messages(topic):
            for mk in m.msg.markers:
                assert mk.header.frame_id in frames, (topic, mk.ns, mk.header.frame_id)
                seen += 1
    assert seen


def test_the_scene_geometry_is_every_visible_geom_once_frame_locked(chain) -> None:
    from imitate.stages.simulate import SimulateParams, build_scene

    reader = LogReader(chain["sim"])
    (msg,) = [m for m in reader.messages("/sim/robot/markers")]
    assert msg.log_time_ns == LOG_EPOCH_NS
    markers = msg.msg.markers
    for mk in markers:
        assert mk.frame_locked and mk.action == 0 and (mk.lifetime.sec, mk.lifetime.nanosec) == (
            0, 0)
        assert mk.header.stamp.sec * 10**9 + mk.header.stamp.nanosec == LOG_EPOCH_NS
    model = build_scene(SimulateParams()).model
    robot_meshes = [g for g in range(model.ngeom) if model.geom_type[g] == 7
                    and model.geom(g).name.startswith("jaco_arm/")]
    tri = [mk for mk in markers if mk.type == 11]  # TRIANGLE_LIST, one per mesh geom
    assert len(tri) == len(robot_meshes)
    assert sum(len(mk.points) for mk in tri) == 3 * sum(
        int(model.mesh_facenum[model.geom_dataid[g]]) for g in robot_meshes)
    assert {mk.ns for mk in markers} == {"robot", "table", "bottle"}
    (bottle,) = [mk for mk in markers if mk.ns == "bottle"]
    info = chain["result"].info
    assert bottle.type == 3 and bottle.header.frame_id == "bottle"  # CYLINDER on the bottle
    assert (bottle.scale.x, bottle.scale.z) == (2 * info["bottle_radius"],
                                                info["bottle_height"])
    (table,) = [mk for mk in markers if mk.ns == "table"]
    tid = model.geom("table").id
    assert table.type == 1 and table.header.frame_id == "world"  # CUBE
    np.testing.assert_array_equal([table.scale.x, table.scale.y, table.scale.z],
                                  2 * model.geom_size[tid])


def test_the_dmp_path_is_the_target(chain) -> None:
    (m,) = [m.msg for m in LogReader(chain["sim"]).messages("/sim/path")]
    (strip,) = m.markers
    assert strip.type == 4 and strip.frame_locked  # LINE_STRIP
    np.testing.assert_array_equal([[p.x, p.y, p.z] for p in strip.points],
                                  chain["result"].target_position)


def test_per_step_metrics_end_at_the_summary(chain) -> None:
    r = chain["result"]
    reader = LogReader(chain["sim"])
    m = r.metrics
    _, lift = reader.scalars("/sim/lift_height")
    assert lift[-1] == m["lifted_height_m"] and lift.max() == m["max_lifted_height_m"]
    moving = np.isin(r.phase, [r.phases.index("reach"), r.phases.index("transport")])
    _, err = reader.scalars("/sim/tracking_error")
    assert np.sqrt(np.mean(err[moving] ** 2)) * 1e3 == pytest.approx(m["tracking_rms_mm"],
                                                                     rel=1e-12)
    _, ang = reader.scalars("/sim/tracking_error_angle")
    assert np.rad2deg(np.sqrt(np.mean(ang[moving] ** 2))) == pytest.approx(
        m["tracking_rms_deg"], rel=1e-6)  # two formulas for a milliradian angle
    (summary,) = list(reader.messages("/sim/metrics"))  # latched at the start
    assert summary.log_time_ns == reader.start_ns == LOG_EPOCH_NS


def test_same_result_same_bytes(chain) -> None:
    assert chain["sim"].read_bytes() == chain["sim2"].read_bytes()


def test_logs_start_at_the_epoch_without_a_recording_clock(chain) -> None:
    from imitate.pipeline.codecs.demo import read_demo

    for log in ("ingest", "mirror", "sim"):
        assert LogReader(chain[log]).start_ns == LOG_EPOCH_NS, log
    demo = read_demo(LogReader(chain["ingest"]))
    assert demo.start_time_ns == LOG_EPOCH_NS
    # the fit's rollout is on the demonstration's clock, from its first segment on
    first = min(s.start for s in demo.segments if s.label in ("reach", "lift"))
    assert LogReader(chain["fit"]).start_ns == LOG_EPOCH_NS + round(first * 1e9)


@pytest.mark.parametrize("log", ["ingest", "mirror"])
def test_the_demonstration_path_and_its_centre(chain, log: str) -> None:
    from imitate.pipeline.codecs.demo import PATH_CENTRE, read_demo

    reader = LogReader(chain[log])
    demo = read_demo(reader)
    (m,) = list(reader.messages("/demo/path"))
    assert m.log_time_ns == demo.start_time_ns
    strips = {mk.ns: mk for mk in m.msg.markers}
    assert set(strips) == {"hand", "object"}
    for ns, xyz in (("hand", demo.position), ("object", demo.object_position)):
        assert strips[ns].type == 4 and strips[ns].header.frame_id == demo.frame_id
        np.testing.assert_array_equal([[p.x, p.y, p.z] for p in strips[ns].points], xyz)
    (centre,) = reader.transforms("/tf_static").items()
    assert centre[0] == (demo.frame_id, PATH_CENTRE)
    np.testing.assert_allclose(centre[1].position[0], demo.position.mean(axis=0), rtol=0,
                               atol=1e-15)


# -- the tree against MuJoCo on joints and geoms the Jaco does not have --------------------------

MJCF = """<mujoco>
  <worldbody>
    <geom name="floor" type="plane" size="1 1 0.1"/>
    <camera name="top" pos="0 0 2" xyaxes="1 0 0 0 1 0"/>
    <body name="arm/" pos="0.1 0.2 0" quat="0.9238795 0 0 0.3826834">
      <body name="arm/base" pos="0 0 0.05">
        <geom type="box" size=".05 .04 .03"/>
        <body name="arm/link1" pos="0 0 0.1" quat="0.7071068 0.7071068 0 0">
          <joint name="arm/j1" type="hinge" axis="0 1 0" pos="0 0 -0.05" ref="0.3"/>
          <geom type="capsule" size=".02 .05"/>
          <body name="arm/link2" pos="0.1 0 0">
            <joint name="arm/j2" type="slide" axis="1 0 0"/>
            <joint name="arm/j3" type="hinge" axis="0 0.6 0.8" pos="0.01 0.02 0"/>
            <geom type="ellipsoid" size=".02 .03 .04" rgba="0.9 0.1 0.1 1"/>
            <body name="arm/tool/">
              <body name="arm/tool/tip" pos="0 0 0.05">
                <geom type="sphere" size="0.01"/>
                <site name="arm/tool/grip" pos="0 0 0.02"/>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
    <body name="box" pos="0.4 0 0.1">
      <freejoint/>
      <geom type="cylinder" size="0.03 0.05"/>
    </body>
  </worldbody>
</mujoco>"""


def test_frame_tree_follows_mj_kinematics() -> None:
    import mujoco

    from imitate.pipeline.codecs.robot_geometry import frame_tree

    m = mujoco.MjModel.from_xml_string(MJCF)
    d = mujoco.MjData(m)
    rng = np.random.default_rng(3)
    n = 7
    q = rng.uniform(-1.5, 1.5, (n, 3))
    box_p = rng.normal(size=(n, 3))
    box_q = rng.normal(size=(n, 4))
    box_q /= np.linalg.norm(box_q, axis=1, keepdims=True)
    site = m.site("arm/tool/grip").id
    tree = frame_tree(m, site, ["j1", "j2", "j3"], q, {"box": (box_p, box_q)})
    assert tree.chain("grip_site") == ["world", "robot_base", "base", "link1", "link2", "tip",
                                       "grip_site"]  # the attachment body arm/tool/ folded in
    assert {tr.child for tr in tree.transforms if not tr.static} == {"link1", "link2", "box"}
    for k in range(n):
        for j, name in enumerate(("arm/j1", "arm/j2", "arm/j3")):
            d.qpos[m.joint(name).qposadr[0]] = q[k, j]
        a = m.joint(m.body("box").jntadr[0]).qposadr[0]
        d.qpos[a:a + 7] = [*box_p[k], box_q[k, 3], *box_q[k, :3]]
        mujoco.mj_kinematics(m, d)
        for body, frame in (("arm/base", "base"), ("arm/link1", "link1"),
                            ("arm/link2", "link2"), ("arm/tool/tip", "tip"), ("box", "box")):
            p, qq = tree.pose(frame, n)
            np.testing.assert_allclose(p[k], d.xpos[m.body(body).id], rtol=0, atol=TOL)
            w = d.xquat[m.body(body).id]
            assert min(np.abs(qq[k] - [*w[1:], w[0]]).max(),
                       np.abs(qq[k] + [*w[1:], w[0]]).max()) < TOL
        p, _ = tree.pose("grip_site", n)
        np.testing.assert_allclose(p[k], d.site_xpos[site], rtol=0, atol=TOL)
    # the camera as an optical frame: its z axis is the MuJoCo camera's viewing direction -z
    from imitate.dmp.rotations import matrix_from_quat

    _, qc = tree.pose("top_camera", 1)
    np.testing.assert_allclose(matrix_from_quat(qc[0])[:, 2], [0, 0, -1], atol=1e-12)


def test_geometry_markers_of_the_primitive_geoms() -> None:
    import mujoco

    from imitate.pipeline.codecs.robot_geometry import MIN_GREY, geometry_markers

    m = mujoco.MjModel.from_xml_string(MJCF)
    markers = geometry_markers(m, m.site("arm/tool/grip").id, stamp_ns=5)
    kinds = [(mk.ns, mk.type, mk.header.frame_id) for mk in markers]
    # no plane; the capsule as a cylinder and two spheres; the ellipsoid as a scaled sphere
    assert kinds == [("robot", 1, "base"), ("robot", 3, "link1"), ("robot", 2, "link1"),
                     ("robot", 2, "link1"), ("robot", 2, "link2"), ("robot", 2, "tip"),
                     ("box", 3, "box")]
    assert [mk.id for mk in markers] == list(range(len(markers)))
    cyl, end_a, end_b = markers[1:4]
    assert (cyl.scale.x, cyl.scale.z) == pytest.approx((0.04, 0.1))
    assert sorted([end_a.pose.position.z, end_b.pose.position.z]) == pytest.approx([-0.05, 0.05])
    ell = markers[4]
    assert (ell.scale.x, ell.scale.y, ell.scale.z) == pytest.approx((0.04, 0.06, 0.08))
    assert (ell.color.r, ell.color.g) == pytest.approx((0.9, MIN_GREY))  # lifted to MIN_GREY
    assert all(mk.frame_locked and mk.header.stamp.nanosec == 5 for mk in markers)


def test_frame_tree_refuses_a_joint_it_has_no_angle_of() -> None:
    import mujoco

    from imitate.pipeline.codecs.robot_geometry import frame_tree

    m = mujoco.MjModel.from_xml_string(MJCF)
    with pytest.raises(ValueError, match="joint_names: no column for joint 'arm/j3'"):
        frame_tree(m, 0, ["j1", "j2"], np.zeros((2, 2)), {"box": (np.zeros((2, 3)),
                                                                   np.tile([0, 0, 0, 1.0],
                                                                           (2, 1)))})
    with pytest.raises(ValueError, match="free: no pose of 'box'"):
        frame_tree(m, 0, ["j1", "j2", "j3"], np.zeros((2, 3)), {})


def test_a_frame_tree_is_a_tree() -> None:
    one = (np.zeros(3), np.array([0, 0, 0, 1.0]))
    with pytest.raises(ValueError, match="two parents"):
        FrameTree([Transform("a", "b", *one), Transform("c", "b", *one)])
    with pytest.raises(ValueError, match="more than one root"):
        FrameTree([Transform("a", "b", *one), Transform("c", "d", *one)])
    with pytest.raises(ValueError, match="own ancestor"):
        FrameTree([Transform("r", "a", *one), Transform("b", "c", *one),
                   Transform("c", "b", *one)])
