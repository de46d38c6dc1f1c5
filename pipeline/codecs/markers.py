"""visualization_msgs/msg/Marker construction shared by the codecs (Foxglove's 3D panel).

One palette for every log, so that a user tells at a glance who moves: the human's
demonstration (orange), the DMP (purple), the robot (teal; its links keep the model's own
greys) and the object (blue). The layouts in ``data/foxglove_*.json`` use the same colours for the
poses they draw (:func:`hex_color`).

Geometry that does not change (the demonstrated path, the robot's links, the bottle) is written
once, at the first log time, with ``frame_locked = True`` and no lifetime: Foxglove keeps such a
marker for the whole log (seeking anywhere backfills the last message of the topic) and draws it
in its frame's pose at the current time, so a link's mesh moves with ``/tf``.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from imitate.pipeline.messages import header, msgclass

#: RGBA colours (0..1) of who moves: the human, the DMP, the robot, the object
PALETTE: dict[str, tuple[float, float, float, float]] = {
    "human": (1.0, 0.5, 0.05, 1.0),
    "dmp": (0.58, 0.4, 0.74, 1.0),
    "robot": (0.09, 0.66, 0.62, 1.0),
    "object": (0.2, 0.5, 0.85, 1.0),
}

#: width of the path line strips (m)
PATH_WIDTH = 0.006


def hex_color(rgba: tuple[float, float, float, float]) -> str:
    """``#rrggbbaa`` of an RGBA colour in 0..1 (the form Foxglove's layouts take)."""
    return "#" + "".join(f"{round(255 * min(max(float(c), 0.0), 1.0)):02x}" for c in rgba)


def marker(
    ns: str,
    marker_id: int,
    kind: str,
    frame_id: str,
    scale: tuple[float, float, float],
    color: tuple[float, float, float, float],
    n_points: int = 0,
    *,
    stamp_ns: int = 0,
    frame_locked: bool = False,
    position: Any = (0.0, 0.0, 0.0),
    orientation: Any = (0.0, 0.0, 0.0, 1.0),
    points: Any = None,
) -> Any:
    """A Marker (action ADD, no lifetime) of type ``kind`` (a Marker constant's name:
    ``"SPHERE"``, ``"LINE_STRIP"``, ``"CYLINDER"``, ``"TRIANGLE_LIST"``, ...) at ``position``
    and ``orientation`` (x, y, z, w) in ``frame_id``.

    ``points`` (an (N, 3) array) fills a strip or list; without it, ``n_points`` zero points
    are there to be filled in (bulk, through a FixedLayout) by the caller.
    """
    M = msgclass("visualization_msgs/msg/Marker")
    Pose = msgclass("geometry_msgs/msg/Pose")
    Point = msgclass("geometry_msgs/msg/Point")
    Quat = msgclass("geometry_msgs/msg/Quaternion")
    V3 = msgclass("geometry_msgs/msg/Vector3")
    Color = msgclass("std_msgs/msg/ColorRGBA")
    Dur = msgclass("builtin_interfaces/msg/Duration")
    Img = msgclass("sensor_msgs/msg/CompressedImage")
    Mesh = msgclass("visualization_msgs/msg/MeshFile")
    if points is None:
        pts = [Point(x=0.0, y=0.0, z=0.0) for _ in range(n_points)]
    else:
        xyz = np.asarray(points, dtype=float).reshape(-1, 3).tolist()
        pts = [Point(x=x, y=y, z=z) for x, y, z in xyz]
    px, py, pz = (float(v) for v in position)
    qx, qy, qz, qw = (float(v) for v in orientation)
    return M(
        header=header(int(stamp_ns), frame_id), ns=ns, id=int(marker_id),
        type=getattr(M, kind), action=M.ADD,
        pose=Pose(position=Point(x=px, y=py, z=pz), orientation=Quat(x=qx, y=qy, z=qz, w=qw)),
        scale=V3(x=float(scale[0]), y=float(scale[1]), z=float(scale[2])),
        color=Color(r=float(color[0]), g=float(color[1]), b=float(color[2]),
                    a=float(color[3])),
        lifetime=Dur(sec=0, nanosec=0), frame_locked=bool(frame_locked),
        points=pts, colors=[],
        texture_resource="",
        texture=Img(header=header(0, ""), format="", data=np.zeros(0, dtype=np.uint8)),
        uv_coordinates=[], text="", mesh_resource="",
        mesh_file=Mesh(filename="", data=np.zeros(0, dtype=np.uint8)),
        mesh_use_embedded_materials=False,
    )


def path_marker(ns: str, marker_id: int, frame_id: str, points: Any,
                color: tuple[float, float, float, float], stamp_ns: int = 0,
                width: float = PATH_WIDTH) -> Any:
    """A LINE_STRIP through ``points`` (N, 3) in ``frame_id`` (rows with NaN left out, as a
    strip cannot skip them), ``width`` m wide, frame-locked."""
    xyz = np.asarray(points, dtype=float).reshape(-1, 3)
    xyz = xyz[np.isfinite(xyz).all(axis=1)]
    return marker(ns, marker_id, "LINE_STRIP", frame_id, (width, 0.0, 0.0), color,
                  stamp_ns=stamp_ns, frame_locked=True, points=xyz)


def marker_array(markers: list[Any]) -> Any:
    """visualization_msgs/msg/MarkerArray of ``markers``."""
    return msgclass("visualization_msgs/msg/MarkerArray")(markers=markers)
