"""Registry entries for OMPL's sampling-based planners, used unchanged.

RRT (LaValle 1998), RRT-Connect (Kuffner & LaValle 2000), RRT* (Karaman & Frazzoli
2011), PRM (Kavraki et al. 1996) and BIT* (Gammell et al. 2015), as shipped in the
``ompl`` wheel.  Only the parameters that depend on the scene's size are set: the
extension range is a fraction of the state space's maximum extent (OMPL's own default
is 0.2 of it), recorded in the config, and the goal bias is OMPL's default 0.05.
Each also exists as ``<name>+simplify``: the same planner followed by OMPL's path
simplifier (``SimpleSetup.simplifySolution``), so raw and simplified results are both
reported.
"""

from __future__ import annotations

from dataclasses import dataclass

from ompl import geometric as og

from .registry import register


@dataclass(frozen=True)
class OmplPlannerConfig:
    """Parameters set on an OMPL planner.

    range_fraction : extension range as a fraction of the space's maximum extent
        (the workspace diagonal); OMPL's default is 0.2.  Ignored by PRM and BIT*.
    goal_bias : probability of sampling the goal (RRT, RRT*); OMPL's default 0.05.
    """

    range_fraction: float = 0.2
    goal_bias: float = 0.05

    def __post_init__(self):
        if not 0 < self.range_fraction <= 1:
            raise ValueError(f"range_fraction must be in (0, 1], got {self.range_fraction}")
        if not 0 <= self.goal_bias <= 1:
            raise ValueError(f"goal_bias must be in [0, 1], got {self.goal_bias}")


def _factory(cls, uses_range: bool, uses_bias: bool):
    def make(si, geometry, config: OmplPlannerConfig):
        planner = cls(si)
        if uses_range:
            planner.setRange(config.range_fraction * si.getMaximumExtent())
        if uses_bias:
            planner.setGoalBias(config.goal_bias)
        return planner

    return make


# (name, class, uses range, uses goal bias, repeatable under one seed, description).
# RRT* and BIT* are anytime: they refine until the time limit, so their path depends on
# how many iterations fit in it; OMPL's PRM grows its roadmap while a second thread looks
# for a solution.  Under one seed these three repeat only up to timing.
_FAMILY = [
    ("rrt", og.RRT, True, True, True, "RRT (LaValle 1998), OMPL"),
    ("rrtconnect", og.RRTConnect, True, False, True,
     "RRT-Connect (Kuffner & LaValle 2000), OMPL"),
    ("rrtstar", og.RRTstar, True, True, False,
     "RRT* (Karaman & Frazzoli 2011), OMPL, anytime"),
    ("prm", og.PRM, False, False, False, "PRM (Kavraki et al. 1996), OMPL, multi-query"),
    ("bitstar", og.BITstar, False, False, False, "BIT* (Gammell et al. 2015), OMPL, anytime"),
]

for _name, _cls, _r, _b, _det, _desc in _FAMILY:
    register(_name, _factory(_cls, _r, _b), OmplPlannerConfig(), _desc, deterministic=_det)
    register(f"{_name}+simplify", _factory(_cls, _r, _b), OmplPlannerConfig(),
             _desc + ", then OMPL's path simplifier", simplify=True, deterministic=_det)
