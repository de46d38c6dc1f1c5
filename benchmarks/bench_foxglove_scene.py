"""What drawing the scene for Foxglove costs a simulate log: time and bytes, and the tf tree
against MuJoCo's own kinematics.

Run: ``.venv/bin/python benchmarks/bench_foxglove_scene.py`` (no arguments; ~20 s).

One synthetic demonstration (``imitate synth``, seed 0, right arm) through ingest, mirror and
fit, simulated once (``simulate()``, the stage, for scale), then:

(a) writing the log: ``pipeline.steps.simulate.write_log`` into a file, cold (the scene compiled
    again and its geometry encoded, once per process and scene) and warm (cached), and what
    the parts cost: the tf tree from the joint angles (``robot_geometry.frame_tree``), the
    geometry markers (``geometry_markers`` + rosbags' CDR serializer);
(b) bytes: the file, each topic's share (zstd chunks, as the log writes them: the topic's
    payloads alone through the same compressor), the triangle count of the meshes;
(c) the tree against the peer, MuJoCo: every body's world pose at every sample composed from
    the tree (``FrameTree.pose``) vs ``mujoco.mj_kinematics`` on the same joint angles, one call
    per sample (what a reader without the tree does): time, ratio and the largest difference.

Times are the best of repeated runs (``time.perf_counter``); cold is one run.
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("MUJOCO_GL", "egl")

import collections
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import zstandard

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from _timing import best_time

from imitate.pipeline.log import LogReader, LogWriter
from imitate.pipeline.steps import run_step


def _result(tmp: Path):
    from imitate.pipeline.steps.simulate import read_primitives
    from imitate.stages.simulate import SimulateParams, simulate
    from imitate.stages.synth import write_synthetic

    f = write_synthetic(tmp / "synth", seed=0, arms=("right",))[0]
    ing, mir, fit = tmp / "ingest.mcap", tmp / "mirror.mcap", tmp / "fit.mcap"
    run_step("ingest", [tmp / "synth" / f"{f.name}.csv"], ing, {"body": "RHAN"})
    run_step("mirror", [ing], mir, {})
    run_step("fit", [mir], fit, {"segments": ["reach", "lift"]})
    prims = read_primitives(fit)
    params = SimulateParams(reach_segment="reach", transport_segment="lift")
    t0 = time.perf_counter()
    r = simulate(prims, params)
    return r, time.perf_counter() - t0


def case_write(r, stage_s: float, tmp: Path) -> Path:
    from imitate.pipeline.codecs.markers import marker_array
    from imitate.pipeline.codecs.robot_geometry import frame_tree, geometry_markers
    from imitate.pipeline.messages import typestore
    from imitate.pipeline.steps import simulate as step
    from imitate.stages.simulate import SimulateParams, build_scene

    print(f"(a) writing the simulate log: {len(r.t)} samples, {r.t[-1]:.2f} s simulated "
          f"(simulate() itself: {stage_s:.2f} s)")
    path = tmp / "sim.mcap"

    def write() -> None:
        with LogWriter(path, None) as log:
            step.write_log(log, r)

    t0 = time.perf_counter()
    write()
    cold = time.perf_counter() - t0
    warm = best_time(write)
    scene = build_scene(SimulateParams())
    compile_s = best_time(lambda: build_scene(SimulateParams()))
    free = {"bottle": (r.bottle_position, r.bottle_orientation)}
    tree_s = best_time(lambda: frame_tree(scene.model, scene.tcp_site, r.joint_names, r.q, free))
    geo_s = best_time(lambda: typestore().serialize_cdr(
        marker_array(geometry_markers(scene.model, scene.tcp_site)),
        "visualization_msgs/msg/MarkerArray"))
    print(f"    write_log   cold {cold * 1e3:7.1f} ms   warm {warm * 1e3:7.1f} ms")
    print(f"    of which    scene compiled again {compile_s * 1e3:6.1f} ms (cold only), "
          f"geometry markers encoded {geo_s * 1e3:6.1f} ms (cold only), "
          f"tf tree {tree_s * 1e3:5.1f} ms")
    return path


def case_bytes(path: Path) -> None:
    reader = LogReader(path)
    by_topic: dict[str, list[bytes]] = collections.defaultdict(list)
    for topic, _, _, data in reader.raw():
        by_topic[topic].append(bytes(data))
    z = zstandard.ZstdCompressor()
    print(f"(b) bytes: the file {path.stat().st_size:,} B; per topic, zstd of its payloads:")
    rows = sorted(((len(z.compress(b"".join(v))), t, len(v)) for t, v in by_topic.items()),
                  reverse=True)
    for size, topic, n in rows:
        print(f"    {topic:28s} {n:5d} msgs  {size:9,d} B")
    (msg,) = [m.msg for m in reader.messages("/sim/robot/markers")]
    tri = sum(len(mk.points) for mk in msg.markers if mk.type == 11) // 3
    print(f"    geometry: {len(msg.markers)} markers, {tri:,} triangles")


def case_tree(r) -> None:
    import mujoco

    from imitate.pipeline.codecs.robot_geometry import body_frames, frame_tree
    from imitate.stages.simulate import SimulateParams, build_scene

    scene = build_scene(SimulateParams())
    m, d = scene.model, scene.data
    free = {"bottle": (r.bottle_position, r.bottle_orientation)}
    tree = frame_tree(m, scene.tcp_site, r.joint_names, r.q, free)
    names = body_frames(m, scene.tcp_site)
    bodies = [b for b in names if b]
    n = len(r.t)

    def ours() -> list:
        return [tree.pose(names[b], n) for b in bodies]

    adr = [m.jnt_qposadr[m.joint(f"jaco_arm/{j}" if j.startswith("joint") else
                                 f"jaco_arm/jaco_hand/{j}").id] for j in r.joint_names]
    a = scene.bottle_qpos
    P, Q = r.bottle_position, r.bottle_orientation

    def peer() -> list:
        out = []
        for k in range(n):
            d.qpos[adr] = r.q[k]
            d.qpos[a:a + 3], d.qpos[a + 3:a + 7] = P[k], Q[k, [3, 0, 1, 2]]
            mujoco.mj_kinematics(m, d)
            out.append(d.xpos[bodies].copy())
        return out

    t_ours, t_peer = best_time(ours), best_time(peer)
    mine = np.stack([p for p, _ in ours()], axis=1)
    theirs = np.stack(peer(), axis=0)
    err = np.abs(mine - theirs).max()
    print(f"(c) every body's world pose, {len(bodies)} bodies x {n} samples")
    print(f"    imitate FrameTree.pose        {t_ours * 1e3:7.1f} ms")
    print(f"    MuJoCo mj_kinematics/sample   {t_peer * 1e3:7.1f} ms   ratio (imitate / "
          f"MuJoCo) {t_ours / t_peer:.2f}   max |dp| {err:.1e} m")


def main() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        r, stage_s = _result(Path(tmp))
        path = case_write(r, stage_s, Path(tmp))
        case_bytes(path)
        case_tree(r)


if __name__ == "__main__":
    main()
