"""One synthetic grasp-and-lift demonstration: the true motion and its noise-free markers.

Capture frame as in the UE ADL recordings (``../shared/data/ue_adl``): millimetres, z up, +y away
from the subject, the right hand at +x, the table top at z = 0, the subject's sagittal plane
x = 0. Phases (with the times drawn per demonstration):

rest
    hand on the table, fingers relaxed (aperture 30 mm);
reach
    minimum-jerk transport of the hand to the pre-grasp pose beside the bottle, with a small
    lift-off arc, the hand turning from palm-down to a thumb-up power grasp (a roll of 40-55 deg
    about the forearm plus the turn towards the bottle: roughly 40-60 deg in all) and the aperture
    opening to a peak at ~65 % of the reach (Jeannerod 1984);
grasp
    hand still, fingers close on the bottle (aperture = bottle diameter + marker offsets);
lift
    minimum-jerk lift of hand and bottle by 120-170 mm (or by the height asked for: a person
    who lifts less or more), slightly towards the body;
hold
    hand and bottle still.

The hand frame (x lateral, y along the fingers, z dorsal) has its origin at the centroid of the
4-marker cluster, so the true position equals the cluster centroid that ingest computes. A left-arm
demonstration is the mirror image (x -> -x) of a right-arm one: positions ``M p``, rotations
``M R M`` with ``M = diag(-1, 1, 1)``, marker names R <-> L.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.spatial.transform import Rotation, Slerp

from imitate.stages.synth._profiles import minimum_jerk, piecewise_minimum_jerk, tremor

__all__ = ["SynthDemo", "make_demo", "mirror_demo"]

# hand model (mm, hand frame): dorsal 4-marker plate, not coplanar, not symmetric
_CLUSTER = np.array(
    [[-22.0, -28.0, 4.0], [21.0, -25.0, -3.0], [24.0, 27.0, 5.0], [-17.0, 22.0, -6.0]]
)
_CLUSTER -= _CLUSTER.mean(axis=0)
_GRASP_POINT = np.array([0.0, 75.0, -45.0])  # between thumb and index tip at grasp
_REST = np.array([200.0, 0.0, 55.0])  # right hand resting on the table
_BOTTLE_HEIGHT = 200.0
_BOTTLE_RADIUS = 32.5
_GRASP_HEIGHT = 105.0
_STERNUM = np.array([0.0, -230.0, 320.0])
_SHOULDER = np.array([170.0, -300.0, 355.0])
_SHOULDER_CLUSTER = np.array([[-40, 25, 5], [-22, -33, 12], [30, -20, -20], [10, 38, -22.0]])


@dataclass
class SynthDemo:
    """A synthetic demonstration before noise (millimetres, capture frame).

    Attributes
    ----------
    t : ndarray (T,)
    hand_position : ndarray (T, 3)
        Cluster centroid (the hand frame's origin), tremor included.
    hand_orientation : ndarray (T, 4)
        Hand frame, quaternion (x, y, z, w), sign-continuous.
    aperture : ndarray (T,)
        Thumb-tip to index-tip marker distance.
    bottle_position, bottle_orientation : ndarray (T, 3), (T, 4)
        Bottle base centre and orientation.
    markers : dict of str to ndarray (T, 3)
        Noise-free marker positions (names without subject prefix).
    segments : list of (label, start frame index, end frame index)
        0-based sample indices, inclusive.
    arm : str
    bottle : ndarray (3,)
        Bottle base position before the lift.
    lift : ndarray (3,)
        The lift's displacement of hand and bottle.
    """

    t: np.ndarray
    hand_position: np.ndarray
    hand_orientation: np.ndarray
    aperture: np.ndarray
    bottle_position: np.ndarray
    bottle_orientation: np.ndarray
    markers: dict[str, np.ndarray]
    segments: list[tuple[str, int, int]]
    arm: str = "right"
    bottle: np.ndarray = field(default_factory=lambda: np.zeros(3))
    lift: np.ndarray = field(default_factory=lambda: np.zeros(3))


def _rigid(origin: np.ndarray, R: Rotation, offsets: np.ndarray) -> list[np.ndarray]:
    """World positions (T, 3) of each body-frame offset."""
    return [origin + R.apply(o) for o in offsets]


@dataclass
class _Timing:
    """Phase boundaries (s) of one demonstration and its sample times.

    Attributes
    ----------
    t_rest : float
        End of the rest, start of the reach.
    d_reach : float
        Duration of the reach.
    d_grasp : float
        Duration of the grasp.
    t_reach_end, t_lift, t_lift_end : float
        End of the reach, start and end of the lift (the hold follows).
    t : ndarray (T,)
        Sample times.
    """

    t_rest: float
    d_reach: float
    d_grasp: float
    t_reach_end: float
    t_lift: float
    t_lift_end: float
    t: np.ndarray


def _timing(distance: float, rng: np.random.Generator, rate: float) -> _Timing:
    """Phase durations drawn for a reach of ``distance`` mm (longer if farther, Fitts-like)."""
    t_rest = rng.uniform(0.25, 0.35)
    d_reach = 0.75 + 0.9e-3 * distance + rng.uniform(-0.05, 0.05)  # Fitts-like: longer if farther
    d_grasp = rng.uniform(0.25, 0.35)
    d_lift = rng.uniform(0.8, 1.0)
    d_hold = rng.uniform(0.6, 0.8)
    t_reach_end = t_rest + d_reach
    t_lift = t_reach_end + d_grasp
    t_lift_end = t_lift + d_lift
    n = int(np.floor((t_lift_end + d_hold) * rate)) + 1
    t = np.arange(n) / rate
    return _Timing(t_rest, d_reach, d_grasp, t_reach_end, t_lift, t_lift_end, t)


def _hand_rotation(
    bottle: np.ndarray, tm: _Timing, rng: np.random.Generator
) -> tuple[Rotation, Rotation, np.ndarray]:
    """Grasp orientation, hand orientation over time and the reach's minimum-jerk phase.

    Palm down, fingers ahead and a little inwards at rest -> a thumb-up grasp at the bottle.
    """
    to_bottle = bottle[:2] - _REST[:2]
    yaw_bottle = np.degrees(np.arctan2(-to_bottle[0], to_bottle[1]))  # 0 = straight ahead (+y)
    R_rest = Rotation.from_euler("z", rng.uniform(5, 15), degrees=True)
    roll = rng.uniform(40, 55)
    R_grasp = Rotation.from_euler("ZY", [yaw_bottle, roll], degrees=True)  # Rz(yaw) Ry(roll)
    s_reach = minimum_jerk(tm.t, tm.t_rest, tm.t_reach_end)
    slerp = Slerp([0.0, 1.0], Rotation.concatenate([R_rest, R_grasp]))
    return R_grasp, slerp(s_reach), s_reach


def _hand_path(
    bottle: np.ndarray, R_grasp: Rotation, s_reach: np.ndarray, tm: _Timing,
    rng: np.random.Generator, lift_height: float | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Hand position (reach with a lift-off arc, lift, tremor), the lift and its phase.

    ``lift_height`` (mm) replaces the drawn 120-170 mm (drawn all the same: the other draws
    stay those of the same seed)."""
    grasp_point = bottle + np.array([0.0, 0.0, _GRASP_HEIGHT])
    start = _REST
    pregrasp = grasp_point - R_grasp.apply(_GRASP_POINT)
    arc = rng.uniform(15, 30)
    P = start + s_reach[:, None] * (pregrasp - start)
    P[:, 2] += 4 * arc * s_reach * (1 - s_reach)
    lift = np.array([0.0, -rng.uniform(10, 40), rng.uniform(120, 170)])
    if lift_height is not None:
        lift[2] = lift_height
    s_lift = minimum_jerk(tm.t, tm.t_lift, tm.t_lift_end)
    P += s_lift[:, None] * lift
    P += tremor(tm.t, rng, amplitude=rng.uniform(0.05, 0.1))  # mm RMS per axis
    return P, lift, s_lift


def _aperture(tm: _Timing, rng: np.random.Generator) -> np.ndarray:
    """Grip aperture: relaxed, a peak at ~65 % of the reach, closed on the bottle."""
    grip = 2 * _BOTTLE_RADIUS + 12.0  # markers sit ~6 mm off the skin
    peak = grip + rng.uniform(25, 40)
    return piecewise_minimum_jerk(
        tm.t,
        [tm.t_rest, tm.t_rest + 0.65 * tm.d_reach, tm.t_reach_end + 0.8 * tm.d_grasp],
        [30.0 + rng.uniform(-3, 3), peak, grip],
    )


def _right_hand_markers(
    P: np.ndarray, R_hand: Rotation, aperture: np.ndarray
) -> dict[str, np.ndarray]:
    """The moving hand's cluster, index tip, thumb tip and thumb base."""
    markers: dict[str, np.ndarray] = {}
    for k, pt in enumerate(_rigid(P, R_hand, _CLUSTER), start=1):
        markers[f"RHAN{k}"] = pt
    half = np.zeros((len(P), 3))
    half[:, 0] = aperture / 2
    markers["RFTP"] = P + R_hand.apply(_GRASP_POINT + half)  # index tip: lateral side
    markers["RTHUM"] = P + R_hand.apply(_GRASP_POINT - half)  # thumb tip: medial side
    markers["RFB"] = P + R_hand.apply(np.array([-30.0, 40.0, -10.0]))  # thumb base
    return markers


def _torso_markers(
    t: np.ndarray, s_reach: np.ndarray, s_lift: np.ndarray, rng: np.random.Generator
) -> dict[str, np.ndarray]:
    """Sternum and both shoulder clusters; the torso leans forward a little during the reach."""
    lean = (12.0 * s_reach - 8.0 * s_lift)[:, None] * np.array([0.0, 1.0, 0.0])
    breath = 1.5 * np.sin(2 * np.pi * 0.25 * t + rng.uniform(0, 2 * np.pi))[:, None] * [0, 0, 1]
    torso = lean + breath
    markers = {"STRN": _STERNUM + torso}
    for side, sign in (("R", 1.0), ("L", -1.0)):
        mirror = np.array([sign, 1.0, 1.0])
        centre = _SHOULDER * mirror
        for k, off in enumerate(_SHOULDER_CLUSTER, start=1):
            markers[f"{side}SHO{k}"] = centre + off * mirror + torso
    return markers


def _left_hand_markers(n: int, rng: np.random.Generator) -> dict[str, np.ndarray]:
    """The other (left) hand, resting on the table: cluster, fingertips and thumb base."""
    R_left = Rotation.from_euler("z", -rng.uniform(5, 15), degrees=True)
    left = _REST * np.array([-1.0, 1.0, 1.0]) + np.array([0.0, rng.uniform(-20, 20), 0.0])
    m = np.array([-1.0, 1.0, 1.0])
    markers = {}
    for k, off in enumerate(_CLUSTER * m, start=1):
        markers[f"LHAN{k}"] = np.tile(left + R_left.apply(off), (n, 1))
    markers["LFTP"] = np.tile(
        left + R_left.apply((_GRASP_POINT + np.array([15.0, 0, 0])) * m), (n, 1)
    )
    markers["LTHUM"] = np.tile(
        left + R_left.apply((_GRASP_POINT - np.array([15.0, 0, 0])) * m), (n, 1)
    )
    markers["LFB"] = np.tile(left + R_left.apply(np.array([-30.0, 40.0, -10.0]) * m), (n, 1))
    return markers


def _bottle_markers(bottle_pos: np.ndarray) -> dict[str, np.ndarray]:
    """Three bottle markers: cap centre and two on the shoulder of the bottle."""
    return {
        "BTL1": bottle_pos + np.array([0.0, 0.0, _BOTTLE_HEIGHT + 8.0]),
        "BTL2": bottle_pos + np.array([_BOTTLE_RADIUS + 6.0, 0.0, _BOTTLE_HEIGHT - 40.0]),
        "BTL3": bottle_pos + np.array([0.0, -(_BOTTLE_RADIUS + 6.0), _BOTTLE_HEIGHT - 60.0]),
    }


def _segments(tm: _Timing, rate: float) -> list[tuple[str, int, int]]:
    """The phases reach, grasp, lift, hold as (label, first, last sample index)."""
    n = len(tm.t)

    def idx(time: float) -> int:
        """The sample index nearest to ``time``."""
        return int(np.clip(round(time * rate), 0, n - 1))

    return [
        ("reach", idx(tm.t_rest), idx(tm.t_reach_end)),
        ("grasp", idx(tm.t_reach_end), idx(tm.t_lift)),
        ("lift", idx(tm.t_lift), idx(tm.t_lift_end)),
        ("hold", idx(tm.t_lift_end), n - 1),
    ]


def make_demo(
    bottle_xy: tuple[float, float], rng: np.random.Generator, rate: float = 100.0,
    lift_height: float | None = None,
) -> SynthDemo:
    """A right-arm demonstration that grasps a bottle standing at ``bottle_xy`` (mm) and lifts it.

    Parameters
    ----------
    bottle_xy : (float, float)
        Bottle position on the table (mm, capture frame).
    rng : numpy.random.Generator
        Source of the per-demonstration variation (durations, angles, tremor).
    rate : float
        Sample rate (Hz).
    lift_height : float, optional
        How far the person lifts the bottle (mm); default drawn in 120-170 mm.
    """
    bottle = np.array([bottle_xy[0], bottle_xy[1], 0.0])
    distance = float(np.linalg.norm(bottle[:2] - _REST[:2]))
    tm = _timing(distance, rng, rate)
    t, n = tm.t, len(tm.t)
    R_grasp, R_hand, s_reach = _hand_rotation(bottle, tm, rng)
    P, lift, s_lift = _hand_path(bottle, R_grasp, s_reach, tm, rng, lift_height)
    # the bottle moves rigidly with the hand from the lift on (no rotation: hand orientation is
    # constant then)
    bottle_pos = bottle + s_lift[:, None] * lift
    bottle_q = np.tile([0.0, 0.0, 0.0, 1.0], (n, 1))
    aperture = _aperture(tm, rng)
    markers = {
        **_right_hand_markers(P, R_hand, aperture),
        **_torso_markers(t, s_reach, s_lift, rng),
        **_left_hand_markers(n, rng),
        **_bottle_markers(bottle_pos),
    }
    quat = R_hand.as_quat()
    quat *= np.where(quat[:, 3:] < 0, -1.0, 1.0)  # w >= 0 here: the rotation stays below 180 deg
    return SynthDemo(
        t=t,
        hand_position=P,
        hand_orientation=quat,
        aperture=aperture,
        bottle_position=bottle_pos,
        bottle_orientation=bottle_q,
        markers=markers,
        segments=_segments(tm, rate),
        arm="right",
        bottle=bottle,
        lift=lift,
    )


def mirror_demo(demo: SynthDemo) -> SynthDemo:
    """The left-arm mirror image (x -> -x) of a right-arm demonstration."""
    M = np.diag([-1.0, 1.0, 1.0])

    def mq(q: np.ndarray) -> np.ndarray:
        R = Rotation.from_quat(q).as_matrix()
        out = Rotation.from_matrix(M @ R @ M).as_quat()
        return out * np.where(out[:, 3:] < 0, -1.0, 1.0)

    markers = {}
    for name, pts in demo.markers.items():
        side = name[:1]
        new = ("L" + name[1:]) if side == "R" else ("R" + name[1:]) if side == "L" else name
        markers[new] = pts @ M
    return SynthDemo(
        t=demo.t,
        hand_position=demo.hand_position @ M,
        hand_orientation=mq(demo.hand_orientation),
        aperture=demo.aperture,
        bottle_position=demo.bottle_position @ M,
        bottle_orientation=mq(demo.bottle_orientation),
        markers=markers,
        segments=list(demo.segments),
        arm="left",
        bottle=demo.bottle @ M,
        lift=demo.lift @ M,
    )
