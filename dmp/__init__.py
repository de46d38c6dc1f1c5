"""The mathematics of imitate: DMPs, SO(3), trajectory utilities (numpy/scipy only, no I/O).

Public API (DESIGN.md, "Python API")::

    from dmp import DMP, CartesianDMP
    d = DMP(n_dims=7, n_basis=50)             # formulation="hoffmann2009" | "ijspeert2013"
    d.fit(t, Y); t2, Y2 = d.rollout(dt=0.001, start=None, goal=None, tau=1.0)
    c = CartesianDMP(n_basis=50); c.fit(t, P, Q)          # Q: (x, y, z, w)
    t2, P2, Q2 = c.rollout(dt=0.001, start=None, goal=None, tau=1.0)   # start/goal: 4x4 or (p, q)

Parameters of every model as a plain dict: ``model.get_params()`` / ``Class.from_params(d)``
(keys documented in ``dmp._dmp``, ``dmp._orientation_dmp`` and ``dmp._cartesian_dmp``).
"""

from dmp._canonical_system import ALPHA_X_DEFAULT, alpha_x_for_final_phase, phase
from dmp._derivatives import derivatives, local_polynomial
from dmp._dmp import DMP, FORMULATIONS, METHODS, DMPState
from dmp._forcing_term import basis_matrix, centers, widths

__all__ = [
    "ALPHA_X_DEFAULT",
    "DMP",
    "FORMULATIONS",
    "METHODS",
    "DMPState",
    "alpha_x_for_final_phase",
    "basis_matrix",
    "centers",
    "derivatives",
    "local_polynomial",
    "phase",
    "widths",
]
