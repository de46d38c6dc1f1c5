"""The fit stage's parameters: the single definition of each (type, default, bounds, help)."""

from __future__ import annotations

import dataclasses
import inspect
from dataclasses import dataclass
from typing import Any, ClassVar

from imitate.dmp import DMP, FORMULATIONS, METHODS, OrientationDMP
from imitate.stages.params import ParamError, StageParams, param


def _defaults(cls: type) -> dict[str, Any]:
    """The constructor defaults of ``cls``: the models' defaults are the fit's defaults."""
    return {name: p.default for name, p in inspect.signature(cls).parameters.items()}


_POSITION = _defaults(DMP)
_ORIENTATION = _defaults(OrientationDMP)

#: the groups of degrees of freedom a demonstration can have, in fitting order
DOF_GROUPS = ("position", "orientation", "aperture", "joints")
#: the kinds of model a fit makes (``FitParams.model``)
MODELS = ("discrete", "rhythmic", "promp")
#: the primitives' groups, in the order a fit lists them per segment (pose = position +
#: orientation on one phase)
GROUP_ORDER = ("pose", "position", "orientation", "aperture", "joints")


@dataclass(frozen=True)
class FitParams(StageParams):
    """How DMPs are fitted to a demonstration (``imitate fit``; ``[fit]`` in a config)."""

    stage: ClassVar[str] = "fit"

    n_basis: int = param(_POSITION["n_basis"], "Basis functions per degree of freedom.", ge=2,
                         le=1000, option="--basis")
    formulation: str = param(
        _POSITION["formulation"], "gated: reaches any new goal at the end, stable for g = y0 "
        "(orientation in error space, Koutras & Doulgeri 2020); hoffmann2009: its exponential "
        "gate misses a new goal by 2.5 % of the change; ijspeert2013: the seed's (g - y0) "
        "scaling.", choices=FORMULATIONS)
    widths: str = param(_POSITION["width_rule"], "Basis widths: constant overlap, or the "
                        "seed's h_i = N^1.5 / (alpha_x c_i).", choices=("overlap", "seed"))
    overlap: float = param(_POSITION["overlap"], "Height at which neighbouring basis functions "
                           "cross (widths=overlap).", gt=0.0, lt=1.0)
    alpha_y: float = param(_POSITION["alpha_y"], "Transformation-system gain (beta_y = "
                           "alpha_y / 4: critical damping).", gt=0.0, le=1e3)
    alpha_x: float = param(_POSITION["alpha_x"], "Phase decay (ln 100: the phase is 0.01 at "
                           "the end).", gt=0.0, le=100.0)
    method: str = param(_POSITION["method"], "Weights: least squares on the trajectory, ridge "
                        "on the forcing term, or the seed's per-basis LWR.", choices=METHODS)
    orientation_method: str = param(_ORIENTATION["method"], "Orientation weights (trajectory: "
                                    "against the demonstrated rotations).", choices=METHODS)
    regularization: float = param(_POSITION["regularization"], "Relative ridge parameter.",
                                  ge=0.0, le=1e3)
    refine: int = param(_ORIENTATION["refine"], "Gauss-Newton passes of the orientation "
                        "trajectory fit (hoffmann2009 and ijspeert2013 only).", ge=0, le=100)
    segments: tuple[str, ...] = param((), "Fit only these segments (repeatable; default: "
                                      "all).", option="--segment", metavar="LABEL")
    dofs: tuple[str, ...] = param((), "Degree-of-freedom groups to fit (default: all "
                                  "present).", choices=DOF_GROUPS,
                                  metavar="position,orientation,aperture,joints")
    model: str = param("discrete", "discrete: point-to-point DMPs (of several demonstrations: "
                       "one DMP learned from all); rhythmic: periodic DMPs (Ijspeert et al. "
                       "2013, von Mises basis) of a periodic motion, one per segment and DOF "
                       "group (pose: position and orientation as a rotation vector about the "
                       "mean orientation, on one phase); promp: a ProMP (Paraschos et al. 2013) "
                       "per segment and DOF group from several demonstrations.",
                       choices=MODELS)
    period: float | None = param(None, "Period of a rhythmic fit (default: estimated from "
                                 "each segment by autocorrelation, which needs >= 1.5 periods).",
                                 unit="s", gt=0.0, le=3600.0)

    def check(self) -> None:
        """A period only makes sense for a rhythmic fit; a ProMP takes only ``n_basis`` (and
        the segments and groups), so a DMP setting given with ``--model promp`` is refused
        instead of being recorded and ignored."""
        if self.period is not None and self.model != "rhythmic":
            raise ParamError("period", "applies to --model rhythmic only")
        if self.model == "promp":
            for name in ("formulation", "widths", "overlap", "alpha_y", "alpha_x", "method",
                         "orientation_method", "regularization", "refine"):
                if getattr(self, name) != _FIELD_DEFAULTS[name]:
                    raise ParamError(name, "applies to DMP fits, not --model promp (a ProMP "
                                     "takes --basis)")


_FIELD_DEFAULTS = {f.name: f.default for f in dataclasses.fields(FitParams)}


def fit_kwargs(p: FitParams) -> dict[str, Any]:
    """The model constructor arguments the parameters set (one definition each)."""
    return {
        "n_basis": p.n_basis,
        "formulation": p.formulation,
        "alpha_y": p.alpha_y,
        "alpha_x": p.alpha_x,
        "width_rule": p.widths,
        "overlap": p.overlap,
        "regularization": p.regularization,
    }
