"""The Jaco's actuator limits (the kinova entity's values): what the controller clips to and
what the metrics compare with. Plain constants, so that the metrics (and evaluate, which computes
them from a log) need neither MuJoCo nor dm_control."""

from __future__ import annotations

import numpy as np

#: peak torques of the six arm actuators (N m)
MAX_TORQUE = np.array([30.5, 30.5, 30.5, 6.8, 6.8, 6.8])
#: joint velocity limits of the six arm joints (rad/s)
MAX_VELOCITY = np.deg2rad([36.0, 36.0, 36.0, 48.0, 48.0, 48.0])
