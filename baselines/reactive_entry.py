"""Factories of the sensor-based baselines (bug, wall following, edge detection, HIMM,
APF) for the registry.

Each gets the task's static map and sensor from the :class:`potplan.problem.Problem`
(:func:`baselines.reactive.problem_inputs`); on a bare OMPL problem (no Problem) it
casts its sensor rays with ``si``'s validity checker.  The registrations are in
:mod:`baselines.builtin`.
"""

from __future__ import annotations

from .apf import ApfPlanner
from .bug import BugPlanner
from .edge import EdgePlanner
from .ga import GaPlanner
from .himm import HimmPlanner
from .reactive import problem_inputs


def _factory(cls, name):
    def make(si, problem, config):
        obstacles, radius, sensor = problem_inputs(problem)
        return cls(si, config, obstacles, radius, sensor, name=name)

    return make


make_bug2 = _factory(BugPlanner, "Bug2")
make_bug1 = _factory(BugPlanner, "Bug1")
make_bug_sensor = _factory(BugPlanner, "BugSensor")
make_himm_vfh = _factory(HimmPlanner, "HIMM-VFH")
make_himm_vff = _factory(HimmPlanner, "HIMM-VFF")
make_apf = _factory(ApfPlanner, "APF")
make_wall_follow = _factory(BugPlanner, "WallFollow")
make_edge_detect = _factory(EdgePlanner, "EdgeDetect")
make_ga = _factory(GaPlanner, "GA")
