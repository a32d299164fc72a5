"""A plugin file: planners of your own, benchmarked without editing the suite.

    benchmark list --plugin examples/my_planners.py
    benchmark run basic --planners straight-rrt,rrtconnect --plugin examples/my_planners.py
    benchmark plan scenes/basic/wall.yaml --planner straight-rrt --plugin examples/my_planners.py

The file is imported once by ``--plugin``; every ``register`` call in it adds a planner
(a built-in name is refused).  The factory gets OMPL's ``SpaceInformation``, the
task as a ``potplan.problem.Problem`` (None on a bare OMPL problem) and the config.
"""

from dataclasses import dataclass

from ompl import geometric as og

from baselines.registry import PlannerKind, register


@dataclass(frozen=True)
class StraightRRTConfig:
    """range_fraction : extension range as a fraction of the space's extent.
    goal_bias : probability of sampling the goal."""

    range_fraction: float = 0.5
    goal_bias: float = 0.3


class StraightRRT(og.RRT):
    """OMPL's RRT with a high goal bias, reporting the suite's protocol."""

    last_reason = ""  # a real planner says why it failed; RRT's status says it here

    @property
    def counters(self) -> dict:
        return {}


def make(si, problem, config: StraightRRTConfig):
    planner = StraightRRT(si)
    planner.setRange(config.range_fraction * si.getMaximumExtent())
    planner.setGoalBias(config.goal_bias)
    return planner


register("straight-rrt", make, StraightRRTConfig(), "RRT with goal bias 0.3 (example plugin)",
         kind=PlannerKind.SAMPLING, tags={"sampling"})
