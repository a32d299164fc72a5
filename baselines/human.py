"""The ``human`` row: the person a crowd episode's robot replaces, as recorded.

Not a planner.  In a crowd episode (:mod:`benchmarks.world.pedestrians`) the robot takes
one pedestrian's place: its start and goal are that person's first and last positions.
The harness replays the person's own walk (the scene's ``human`` trajectory) among the
others and scores it with every metric of a dynamic run (collisions under the same disc
model, minimum distance, intimate-distance time, time to collision, irregularity, jerk):
the baseline of SocNavBench's and CrowdNav-style evaluations that shows what a person did
in the same situation.  The walk is not bound by the robot's model (1 m/s, the control
period): people walk up to about 2 m/s, and the row says so in the report.

Through OMPL (``ss.solve``) there is nothing to replay; the planner refuses with its
reason, and a sweep runs the ``human`` row only on scenes that have a recorded walk.
"""

from __future__ import annotations

from ompl import base as ob

from potplan.problem import FailureCode

NOT_APPLICABLE = ("human replays a recorded pedestrian's walk (a crowd episode's "
                  "'human'); it plans nothing, and this problem has no recorded walk")


class HumanReplay(ob.Planner):
    """Stands for the recorded person in the registry; its ``solve`` always refuses."""

    def __init__(self, si, name="Human"):
        super().__init__(si, name)
        self.last_reason = ""
        self.last_reason_code = FailureCode.NONE
        self.counters: dict[str, int] = {}

    def solve(self, ptc):
        self.last_reason, self.last_reason_code = NOT_APPLICABLE, FailureCode.INVALID_INPUT
        return ob.PlannerStatus(ob.PlannerStatus.ABORT)


def make_human(si, problem=None, config=None):
    return HumanReplay(si)
