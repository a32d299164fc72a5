"""potplan: the potential-field + A* planner of Gupta & Jaiswal (IJCA 70(5), 2013).

The paper's steps (Section 6.2) are named functions in :mod:`potplan.pipeline` (steps
1-5) and :mod:`potplan.findpath` (steps 6-7, "Procedure Find Path"); the OMPL planner is
:class:`PotentialAStar`; the sub-goal local map for moving obstacles (6.2.3) is
:mod:`potplan.local`.  :mod:`potplan.problem` is the seam to the rest of the suite: the
planner's view of a task (``Problem``), the reporting protocol and typed failure codes;
:mod:`potplan.errors` holds the suite's error base.

May import: numpy, numba, shapely, ompl.  Never imports :mod:`baselines` or
:mod:`benchmarks`.
"""

__version__ = "0.1.0"

from .config import PotentialAStarConfig  # noqa: E402
from .findpath import FindPathResult, find_path  # noqa: E402
from .pipeline import PlanningGeometry, PotentialField  # noqa: E402
from .planner import PotentialAStar  # noqa: E402

__all__ = [
    "FindPathResult",
    "PlanningGeometry",
    "PotentialAStar",
    "PotentialAStarConfig",
    "PotentialField",
    "find_path",
]
