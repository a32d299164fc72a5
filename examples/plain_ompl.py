"""Use the paper's planner from plain OMPL code: no scene file, no potplan geometry.

    python examples/plain_ompl.py

The planner classifies grid cells with the problem's own validity checker and certifies
its path with the problem's own motion validator, so it drops into any R^2/R^3 OMPL
problem.  A second query to the same goal reuses the potential field.
"""

from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou

from potplan import PotentialAStar, PotentialAStarConfig

ou.setLogLevel(ou.LOG_WARN)

space = ob.RealVectorStateSpace(2)
space.setBounds(0.0, 10.0)
ss = og.SimpleSetup(space)
# a wall at 4 < x < 6 from the floor up to y = 8
ss.setStateValidityChecker(lambda s: not (4.0 < s[0] < 6.0 and s[1] < 8.0))
si = ss.getSpaceInformation()


def query(start, goal):
    a, b = si.allocState(), si.allocState()
    a[0], a[1] = start
    b[0], b[1] = goal
    ss.setStartAndGoalStates(a, b)


planner = PotentialAStar(si, PotentialAStarConfig(resolution=0.05, directions=8))
ss.setPlanner(planner)
ss.setup()  # loads the compiled kernels; not part of the query's time

for start in ((1.0, 1.0), (2.0, 6.0)):
    query(start, (9.0, 1.0))
    status = ss.solve(2.0)
    path = ss.getSolutionPath()
    print(f"from {start}: {status}, length {path.length():.3f}, {path.getStateCount()} states, "
          f"timings {', '.join(f'{k} {v * 1e3:.1f} ms' for k, v in planner.timings.items())}")

# the same planner inside OMPL's benchmarking tool, next to RRT-Connect
import os  # noqa: E402
import tempfile  # noqa: E402

from ompl import tools as ot  # noqa: E402

bench = ot.Benchmark(ss, "wall")
bench.addPlanner(PotentialAStar(si, PotentialAStarConfig(resolution=0.05)))
bench.addPlanner(og.RRTConnect(si))
req = ot.Request()
req.maxTime, req.runCount, req.displayProgress = 1.0, 5, False
here = os.getcwd()
with tempfile.TemporaryDirectory() as scratch:  # Benchmark writes ompl_<host>_<date>.console
    os.chdir(scratch)
    try:
        bench.benchmark(req)
    finally:
        os.chdir(here)
print("ot.Benchmark ran PotentialAStar and RRTConnect, 5 runs each")
