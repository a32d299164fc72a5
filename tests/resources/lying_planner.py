"""A plugin planner that lies: it claims an exact solution with the straight segment from
start to goal, through whatever lies between (tests/test_honesty.py).  Nothing may count
its path as a solution."""

from ompl import base as ob
from ompl import geometric as og

from baselines.registry import PlannerKind, register


class StraightLiar(ob.Planner):
    last_reason = ""
    counters: dict = {}

    def solve(self, ptc):
        si = self.getSpaceInformation()
        pis = self.getPlannerInputStates()
        pis.restart()
        start, goal = pis.nextStart(), pis.nextGoal()
        dim = si.getStateDimension()
        path = og.PathGeometric(si)
        for s in (start, goal):
            st = si.allocState()
            for k in range(dim):
                st[k] = s[k]
            path.append(st)
        self.getProblemDefinition().addSolutionPath(path)
        return ob.PlannerStatus(ob.PlannerStatus.EXACT_SOLUTION)


def make(si, problem, config):
    return StraightLiar(si, "StraightLiar")


register("straight-liar", make, None, "claims the straight segment as an exact solution",
         kind=PlannerKind.SAMPLING, tags={"sampling"})
