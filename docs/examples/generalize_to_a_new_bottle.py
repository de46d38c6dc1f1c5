"""Learn from several demonstrations and generalize the reach to a bottle placed elsewhere.

Ten synthetic grasp-and-lift demonstrations, five bottle positions each shown with either arm
(``imitate synth`` writes them as Vicon CSV, into a temporary folder), each ingested, mirrored
and fitted; then generalize regresses the DMP parameters on the bottle's position (Gaussian
process regression here; locally weighted regression, Ude et al. 2010, is the default) and
predicts the DMPs for a bottle between the demonstrated ones. The leave-one-out errors compare
every method with the baselines and with the demonstrator's repetition-noise floor.
"""

import tempfile
from pathlib import Path

import numpy as np

import imitate
from imitate.stages.synth import write_synthetic

with tempfile.TemporaryDirectory() as tmp:
    files = write_synthetic(tmp)
    demos, prims = [], []
    for f in files:
        arm = "R" if "right" in f.name else "L"
        demo = imitate.ingest(Path(tmp) / f"{f.name}.csv",
                              imitate.IngestParams(body=f"{arm}HAN", object="BTL1,BTL2,BTL3"))
        demos.append(imitate.mirror(demo, imitate.MirrorParams(target_arm="right")))
        prims.append(imitate.fit(demos[-1], imitate.FitParams(segments=("reach", "lift"))))

tasks = np.array([d.object_position[0] for d in demos])   # where each bottle stood
query = tasks.mean(axis=0)                                # a bottle in between
params = imitate.GeneralizeParams(segments=("reach", "lift"), task="object_start",
                                  queries=(tuple(query),), method="gpr")
gen = imitate.generalize(prims, params, demos=demos)

reach = gen.queries[0].pose()["reach"]
print(f"{len(prims)} demonstrations; query bottle at {np.round(query, 3).tolist()} m")
print(f"generalized reach: {reach.duration:.2f} s, ends at "
      f"{np.round(reach.position.goal, 3).tolist()} m")
for method, e in [*gen.loo.items(), ("floor", gen.floor["mean"])]:
    print(f"  leave-one-out {method:>7s}: path error {e['path_error_m'] * 1e3:.1f} mm, "
          f"goal error {e['goal_error_m'] * 1e3:.1f} mm")
spread = gen.info["predictive_std"][0]["reach"]
print(f"GPR's predictive spread of the reach's goal: {spread['goal_m'] * 1e3:.1f} mm")
