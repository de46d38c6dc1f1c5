"""Generalize: from a library of demonstrations to new task situations by LWR.

Task-specific generalization of DMPs (Ude, Gams, Asfour & Morimoto 2010, IEEE T-RO 26(5)):
every demonstration of a segment carries a task parameter (``_task``: the object's position,
the grasp location, the start pose, or values from the config) and its fitted DMP parameters;
locally weighted regression (:class:`imitate.dmp.LWR`) maps a new task parameter to new DMP
parameters (``_model.Generalizer``), which are rolled out from the query's own start.
:func:`generalize` (``_generalize``) runs it over a whole library and its queries.
``_methods`` holds LWR, GPR (``_gpr``) and the baselines (nearest demonstration / mean weights
with goal change, global linear regression), ``_promp_method`` the ProMP conditioned on the task
parameter; ``_evaluate`` the leave-one-out evaluation on real libraries and ``_floor`` the
repetition-noise floor it is read against.
"""

from imitate.stages.generalize._evaluate import Demo, compare, leave_one_out, noise_floor, table
from imitate.stages.generalize._generalize import Generalized, SegmentModel, generalize
from imitate.stages.generalize._methods import METHODS, Predictor
from imitate.stages.generalize._model import (
    CRITERIA,
    Generalizer,
    Roles,
    flat_dict,
    nest_dict,
    roles_for,
)
from imitate.stages.generalize._params import GeneralizeParams
from imitate.stages.generalize._task import KINDS, task_matrix, task_parameter, task_position_slice

__all__ = [
    "CRITERIA",
    "KINDS",
    "METHODS",
    "Demo",
    "GeneralizeParams",
    "Generalized",
    "Generalizer",
    "Predictor",
    "Roles",
    "SegmentModel",
    "compare",
    "flat_dict",
    "generalize",
    "leave_one_out",
    "nest_dict",
    "noise_floor",
    "roles_for",
    "table",
    "task_matrix",
    "task_parameter",
    "task_position_slice",
]
