"""fit: a demonstration in, DMPs out -- one per labelled segment and group of degrees of freedom.

>>> from imitate.stages.fit import FitParams, fit
>>> prims = fit(demo, FitParams(n_basis=50))                  # doctest: +SKIP
>>> prims.items[0].label, prims.items[0].group                # doctest: +SKIP
('reach', 'pose')

Groups: ``pose`` (hand position and orientation on one phase, :class:`imitate.dmp.CartesianDMP`;
or ``position`` / ``orientation`` alone when only one is asked for), ``aperture`` (1-D
:class:`imitate.dmp.DMP`), ``joints`` (n-D :class:`imitate.dmp.DMP`). The reproduction (every
primitive rolled out from its demonstrated start, at the demonstration's sample interval) and
its errors come with the models.

``FitParams(model="rhythmic")`` (``imitate fit --model rhythmic``) fits rhythmic DMPs to a
periodic motion instead (:mod:`imitate.stages.fit._rhythmic`): one period per segment, pose as
position + rotation vector about the mean orientation on one phase;
:func:`rollout_primitive` rolls one out at a new frequency or amplitude.
"""

from imitate.stages.fit._fit import fit
from imitate.stages.fit._params import DOF_GROUPS, GROUP_ORDER, MODELS, FitParams
from imitate.stages.fit._primitives import PROMP_REFUSED, Primitive, Primitives
from imitate.stages.fit._rhythmic import mean_orientation, rollout_primitive

__all__ = ["DOF_GROUPS", "GROUP_ORDER", "MODELS", "PROMP_REFUSED", "FitParams", "Primitive",
           "Primitives", "fit", "mean_orientation", "rollout_primitive"]
