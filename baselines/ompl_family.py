"""OMPL's sampling-based planners, used unchanged, behind the suite's planner protocol.

RRT (LaValle 1998), RRT-Connect (Kuffner & LaValle 2000), RRT* (Karaman & Frazzoli
2011), PRM (Kavraki et al. 1996) and BIT* (Gammell et al. 2015), as shipped in the
``ompl`` wheel.  Only the parameters that depend on the scene's size are set: the
extension range is a fraction of the state space's maximum extent (OMPL's own default
is 0.2 of it), recorded in the config, and the goal bias is OMPL's default 0.05.
Each also exists as ``<name>+simplify``: the same planner followed by OMPL's path
simplifier (``SimpleSetup.simplifySolution``), so raw and simplified results are both
reported.  The registrations are in :mod:`baselines.builtin`.

Each planner is OMPL's own class with two read-only properties added by a Python
subclass (no OMPL method is overridden, so the C++ planner runs exactly as in OMPL):
``last_reason`` reads the problem definition after a solve, ``counters`` the size of
the planner's graph (``PlannerData`` vertices).  A third, ``progress_properties``, names
the planner's progress properties as OMPL's ``Benchmark`` logs them (``"best cost REAL"``,
``"iterations INTEGER"``, ...) with a function reading each: the Python bindings cannot
return OMPL's own ``getPlannerProgressProperties`` map, so the same values are read
through the bound accessors (``bestCost``, ``numIterations``, ``milestoneCount``,
``edgeCount``).  OMPL 2.0.1's BIT* calls its cost ``best cost DOUBLE``; it is logged as
``REAL`` here so that every anytime planner's best cost is one Planner Arena column.
"""

from __future__ import annotations

from dataclasses import dataclass

from ompl import base as ob
from ompl import geometric as og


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


def _last_reason(self) -> str:
    """Why the last solve ended without an exact solution ("" if it found one)."""
    pdef = self.getProblemDefinition()
    if pdef is None or pdef.hasExactSolution():
        return ""
    if pdef.hasApproximateSolution():
        return (f"only an approximate solution ({pdef.getSolutionDifference():.3g} from the "
                "goal) when the termination condition fired")
    return "no solution when the termination condition fired"


def _counters(self) -> dict:
    """The size of the planner's graph after the last solve."""
    data = ob.PlannerData(self.getSpaceInformation())
    self.getPlannerData(data)
    return {"vertices": int(data.numVertices())}


def _best_cost(planner) -> float:
    return float(planner.bestCost().value())


#: progress properties per OMPL class: (OMPL's "name TYPE", reader)
_PROGRESS = {
    og.RRTstar: (("best cost REAL", _best_cost),
                 ("iterations INTEGER", lambda p: p.numIterations())),
    og.BITstar: (("best cost REAL", _best_cost),
                 ("iterations INTEGER", lambda p: p.numIterations())),
    og.PRM: (("milestone count INTEGER", lambda p: p.milestoneCount()),
             ("edge count INTEGER", lambda p: p.edgeCount())),
}


def _progress_properties_of(base):
    def progress_properties(self) -> dict:
        """OMPL's progress properties of this planner: ``"name TYPE"`` -> reader."""
        return {name: (lambda f=f: f(self)) for name, f in _PROGRESS.get(base, ())}

    return property(progress_properties)


def _reporting(cls):
    # nanobind types take one base: the protocol's properties go into the class dict
    return type(cls.__name__, (cls,), {
        "__doc__": f"OMPL's {cls.__name__} with the suite's last_reason, counters and "
                   "progress properties.",
        "last_reason": property(_last_reason), "counters": property(_counters),
        "progress_properties": _progress_properties_of(cls)})


RRT, RRTConnect, RRTstar, PRM, BITstar = (
    _reporting(c) for c in (og.RRT, og.RRTConnect, og.RRTstar, og.PRM, og.BITstar))


def _factory(cls, uses_range: bool, uses_bias: bool):
    def make(si, problem, config: OmplPlannerConfig):
        planner = cls(si)
        if uses_range:
            planner.setRange(config.range_fraction * si.getMaximumExtent())
        if uses_bias:
            planner.setGoalBias(config.goal_bias)
        return planner

    return make


# (name, factory, repeatable under one seed, description).  RRT* and BIT* are anytime:
# they refine until the time limit, so their path depends on how many iterations fit in
# it; OMPL's PRM grows its roadmap while a second thread looks for a solution.  Under
# one seed these three repeat only up to timing.
FAMILY = [
    ("rrt", _factory(RRT, True, True), True, "RRT (LaValle 1998), OMPL"),
    ("rrtconnect", _factory(RRTConnect, True, False), True,
     "RRT-Connect (Kuffner & LaValle 2000), OMPL"),
    ("rrtstar", _factory(RRTstar, True, True), False,
     "RRT* (Karaman & Frazzoli 2011), OMPL, anytime"),
    ("prm", _factory(PRM, False, False), False, "PRM (Kavraki et al. 1996), OMPL, multi-query"),
    ("bitstar", _factory(BITstar, False, False), False,
     "BIT* (Gammell et al. 2015), OMPL, anytime"),
]
