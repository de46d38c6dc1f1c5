"""Run a fitted reach and lift on the simulated Jaco, save the episode and read it back.

A synthetic demonstration (``imitate synth``, into a temporary folder) is ingested and fitted;
simulate maps the reach onto a side grasp of the bottle and retargets the transport (the person's
lift, carried from the grasp), turns them into joint references by inverse kinematics and
executes them in MuJoCo by computed torque; the metrics say how high the robot lifted the bottle
against how high the person did, and how far its path stayed from the person's.
``imitate.save`` writes the episode as the simulate stage's MCAP log; ``imitate.load`` gives it
back as the same typed result.
"""

import tempfile
from pathlib import Path

import numpy as np

import imitate
from imitate.stages.synth import write_synthetic

with tempfile.TemporaryDirectory() as tmp:
    (f, *_) = write_synthetic(tmp, arms=("right",))
    demo = imitate.ingest(Path(tmp) / f"{f.name}.csv", imitate.IngestParams(body="RHAN"))
    prims = imitate.fit(imitate.mirror(demo), imitate.FitParams(segments=("reach", "lift")))
    result = imitate.simulate(prims, imitate.SimulateParams(bottle=(0.6, 0.0)))
    log = imitate.save(result, Path(tmp) / "sim.mcap")
    back = imitate.load(log)

m = result.metrics
print(f"{'lifted and held' if m['success'] == 1.0 else 'FAILED'}: lifted "
      f"{m['lifted_height_m']:.3f} m (the person {m['retargeted_lift_m']:.3f} m), held "
      f"{m['held_duration_s']:.2f} s, tracking RMS {m['tracking_rms_mm']:.2f} mm over "
      f"{result.t[-1]:.1f} s")
print(f"transport {m['fidelity_transport_mean_mm']:.1f} mm (mean) from the person's path, "
      f"{m['fidelity_transport_duration_ratio']:.2f}x the person's duration")
same = all(np.array_equal(getattr(result, k), getattr(back, k))
           for k in ("t", "q", "effort", "ee_position", "bottle_position"))
print(f"read back from the log: {type(back).__name__}, identical arrays: {same}")
