"""The simulated scene: a Kinova Jaco arm with the Jaco 3-finger hand, a table and a bottle.

Built in code with ``dm_control.mjcf`` from dm_control's own kinova entities
(``dm_control.entities.manipulators.kinova``; the meshes ship inside dm_control). The robot base
sits at the world origin on the table top (``z = 0``), so the world frame is ``robot_base``.

Actuation (see ``_control.py``): the kinova ``JacoArm`` entity comes with *velocity* actuators
(``kv = 500``, force-limited to the datasheet peak torques 30.5 / 6.8 N m). A velocity actuator
with ``ctrl = 0`` is a 500 N m s/rad damper, so for torque control they are replaced by ``motor``
actuators (gear 1, ctrl = joint torque in N m, clipped to the same peak torques): the torque the
controller computes is exactly the generalized force the plant receives, and it is what
``JointState.effort`` logs. ``control="velocity"`` keeps the entity's velocity actuators. The hand
keeps its velocity actuators (kv = 10, 1 N m: ~25 N grip, ~1.2 s to close, per the entity).

Obstacles (``SimulateParams.obstacles``): one static sphere geom ``obstacle_i`` each, in the
world (= ``robot_base``), colliding with the arm and the hand.

Physics for grasping: elliptic friction cones, noslip iterations (Todorov's post-processing of
the contact impulses that removes the creep of soft contacts), Euler at 500 Hz, the bottle's
friction used for every contact it is in (``priority``).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import mujoco
import numpy as np
from dm_control import mjcf
from dm_control.entities.manipulators import kinova

from imitate.stages.simulate._limits import MAX_TORQUE, MAX_VELOCITY
from imitate.stages.simulate._params import SimulateParams

__all__ = ["ARM_JOINTS", "FINGER_JOINTS", "HOME_Q", "MAX_TORQUE", "MAX_VELOCITY", "Scene",
           "bottle_pose", "build_scene", "reset", "tcp_pose"]

ARM_JOINTS = tuple(f"joint_{i}" for i in range(1, 7))
FINGER_JOINTS = ("finger_1", "finger_2", "finger_3")
# Peak torques and velocity limits of the Jaco's actuators: ``_limits`` (no MuJoCo needed).
# Home posture: the grip site at (0.35, -0.25, 0.30) m, pointing horizontally at the default
# bottle (yaw 39.8 deg), fingers closing horizontally, elbow up: the hand comes from the right
# like a human right hand, and the wrist stays away from the base (a horizontal side grasp
# pointing radially, straight ahead of the base, is out of reach below x = 0.55 m at the
# bottle's mid-height: the elbow would fold past joint 3's limit). Found with _ik.track.
HOME_Q = (4.41576, 3.92849, 1.12503, 2.66541, 4.18324, 0.40346)


#: the simulation's time step (s, 500 Hz) and MuJoCo's noslip iterations
TIMESTEP = 0.002
NOSLIP_ITERATIONS = 10
#: torsional and rolling friction of the bottle's contacts (the sliding one is a parameter)
FRICTION_TORSION_ROLL = (0.01, 0.0001)


@dataclass
class Scene:
    """A compiled scene: the MuJoCo model and data plus the indices the controller needs."""

    params: SimulateParams
    physics: mjcf.Physics
    model: mujoco.MjModel
    data: mujoco.MjData
    arm_qpos: np.ndarray  # qpos addresses of the 6 arm joints
    arm_dof: np.ndarray  # dof addresses of the 6 arm joints
    finger_qpos: np.ndarray
    finger_dof: np.ndarray
    arm_act: np.ndarray  # actuator ids of the arm
    finger_act: np.ndarray
    tcp_site: int  # the hand's grip site
    bottle_body: int
    bottle_qpos: int  # qpos address of the bottle's free joint (x y z qw qx qy qz)
    table_geom: int
    finger_geoms: np.ndarray
    finger_of_geom: np.ndarray  # (ngeom,) finger index 0..2 of a finger geom, else -1
    bottle_geom: int
    robot_geoms: np.ndarray = field(default_factory=lambda: np.zeros(0, int))  # arm and hand
    hand_geoms: np.ndarray = field(default_factory=lambda: np.zeros(0, int))
    obstacle_geoms: np.ndarray = field(default_factory=lambda: np.zeros(0, int))  # obstacle_i

    @property
    def joint_names(self) -> list[str]:
        """Names of the arm joints then the finger joints."""
        return [*ARM_JOINTS, *FINGER_JOINTS]


def _build_mjcf(p: SimulateParams) -> mjcf.RootElement:
    arm = kinova.JacoArm()
    hand = kinova.JacoHand()
    arm.attach(hand, arm.wrist_site)
    if p.control == "torque":
        for act, joint, tmax in zip(list(arm.actuators), arm.joints, MAX_TORQUE, strict=True):
            act.remove()
            arm.mjcf_model.actuator.add(
                "motor", name=joint.name, joint=joint, gear=[1.0], ctrllimited=True,
                ctrlrange=(-tmax, tmax))
    # "velocity" (SimulateParams checks the choice): the arm keeps dm_control's actuators

    root = mjcf.RootElement(model="imitate_jaco_bottle")
    root.option.timestep = TIMESTEP
    root.option.cone = "elliptic"
    root.option.noslip_iterations = NOSLIP_ITERATIONS
    root.option.integrator = "Euler"
    root.option.flag.nativeccd = "disable"
    getattr(root.visual, "global").offwidth = 640
    getattr(root.visual, "global").offheight = 480
    root.asset.add("texture", name="grid", type="2d", builtin="checker", width=256, height=256,
                   rgb1=[0.35, 0.4, 0.45], rgb2=[0.3, 0.35, 0.4])
    root.asset.add("material", name="grid", texture="grid", texrepeat=[8, 8])
    root.asset.add("material", name="wood", rgba=[0.6, 0.45, 0.3, 1])
    root.asset.add("material", name="bottle", rgba=[0.2, 0.5, 0.85, 1])
    wb = root.worldbody
    wb.add("light", pos=[0.4, -0.6, 1.5], dir=[0, 0.4, -1], directional=True)
    wb.add("geom", name="floor", type="plane", size=[2, 2, 0.1], pos=[0, 0, -0.75],
           material="grid", contype=1, conaffinity=1)  # a dropped bottle lands here
    # Table: top surface at z = 0, the robot base stands on it.
    wb.add("geom", name="table", type="box", size=[0.6, 0.7, 0.025], pos=[0.35, 0, -0.025],
           material="wood", contype=1, conaffinity=1, friction=[0.6, 0.005, 0.0001])
    wb.add("camera", name="side", pos=[0.35, -1.45, 0.75], xyaxes=[1, 0, 0, 0, 0.344, 0.939])
    wb.attach(arm.mjcf_model)
    bx, by = p.bottle
    bottle = wb.add("body", name="bottle", pos=[bx, by, p.bottle_height / 2])
    bottle.add("freejoint", name="bottle")
    bottle.add("geom", name="bottle", type="cylinder", size=[p.bottle_radius, p.bottle_height / 2],
               mass=p.bottle_mass, material="bottle", contype=1, conaffinity=1, condim=4,
               priority=1, friction=[p.friction, *FRICTION_TORSION_ROLL],
               solimp=[0.99, 0.999, 0.001],
               solref=[0.01, 1])
    for i, (x, y, z, r) in enumerate(p.obstacles):  # static spheres the arm collides with
        wb.add("geom", name=f"obstacle_{i}", type="sphere", size=[r], pos=[x, y, z],
               rgba=[0.85, 0.25, 0.2, 0.6], contype=1, conaffinity=1)
    return root


def build_scene(params: SimulateParams | None = None) -> Scene:
    """Compile the scene and put the arm in :data:`HOME_Q` with the hand open.

    Parameters
    ----------
    params : SimulateParams, optional
        The bottle, its friction and the control mode (default ``SimulateParams()``).

    Returns
    -------
    Scene
    """
    p = params or SimulateParams()
    root = _build_mjcf(p)
    physics = mjcf.Physics.from_mjcf_model(root)
    m, d = physics.model.ptr, physics.data.ptr

    def jid(name: str) -> int:
        return mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, name)

    def aid(name: str) -> int:
        return mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, name)

    arm_j = [jid(f"jaco_arm/{n}") for n in ARM_JOINTS]
    fin_j = [jid(f"jaco_arm/jaco_hand/{n}") for n in FINGER_JOINTS]
    bottle_j = jid("bottle")
    finger_of_geom = np.full(m.ngeom, -1)
    for i in range(m.ngeom):
        name = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, i) or ""
        if name.startswith("jaco_arm/jaco_hand/finger_"):  # finger_knuckle_N, finger_tip_N
            finger_of_geom[i] = int(name[-1]) - 1
    finger_geoms = np.flatnonzero(finger_of_geom >= 0)
    names = [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, i) or "" for i in range(m.ngeom)]
    body_names = [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, int(b)) or ""
                  for b in m.geom_bodyid]
    scene = Scene(
        params=p, physics=physics, model=m, data=d,
        arm_qpos=m.jnt_qposadr[arm_j].copy(), arm_dof=m.jnt_dofadr[arm_j].copy(),
        finger_qpos=m.jnt_qposadr[fin_j].copy(), finger_dof=m.jnt_dofadr[fin_j].copy(),
        arm_act=np.array([aid(f"jaco_arm/{n}") for n in ARM_JOINTS]),
        finger_act=np.array([aid(f"jaco_arm/jaco_hand/{n}") for n in FINGER_JOINTS]),
        tcp_site=mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, "jaco_arm/jaco_hand/gripsite"),
        bottle_body=mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "bottle"),
        bottle_qpos=int(m.jnt_qposadr[bottle_j]),
        table_geom=mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "table"),
        finger_geoms=finger_geoms, finger_of_geom=finger_of_geom,
        bottle_geom=mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "bottle"),
        robot_geoms=np.array([i for i, b in enumerate(body_names)
                              if b.startswith("jaco_arm/")], dtype=int),
        hand_geoms=np.array([i for i, b in enumerate(body_names)
                             if b.startswith("jaco_arm/jaco_hand/")], dtype=int),
        obstacle_geoms=np.array([names.index(f"obstacle_{i}")
                                 for i in range(len(p.obstacles))], dtype=int),
    )
    reset(scene)
    return scene


def reset(scene: Scene) -> None:
    """Arm at :data:`HOME_Q`, hand open, bottle upright on the table, everything at rest."""
    m, d, p = scene.model, scene.data, scene.params
    mujoco.mj_resetData(m, d)
    d.qpos[scene.arm_qpos] = np.asarray(HOME_Q, dtype=float)
    d.qpos[scene.finger_qpos] = m.jnt_range[m.dof_jntid[scene.finger_dof], 0]
    a = scene.bottle_qpos
    d.qpos[a:a + 3] = [p.bottle[0], p.bottle[1], p.bottle_height / 2]
    d.qpos[a + 3:a + 7] = [1, 0, 0, 0]
    mujoco.mj_forward(m, d)


def tcp_pose(scene: Scene, data: mujoco.MjData | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Position (3,) and rotation matrix (3, 3) of the grip site in ``robot_base``."""
    d = scene.data if data is None else data
    return d.site_xpos[scene.tcp_site].copy(), d.site_xmat[scene.tcp_site].reshape(3, 3).copy()


def bottle_pose(scene: Scene) -> tuple[np.ndarray, np.ndarray]:
    """Bottle position (3,) and quaternion (x, y, z, w)."""
    a = scene.bottle_qpos
    q = scene.data.qpos[a + 3:a + 7]
    return scene.data.qpos[a:a + 3].copy(), np.array([q[1], q[2], q[3], q[0]])
