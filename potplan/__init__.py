"""potplan: the potential-field + A* planner of Gupta & Jaiswal (IJCA 70(5), 2013).

Laid out as the paper is:

- :mod:`potplan.globalmap`: the global map, Section 6.2.2 (grow, hull, scan-line fill,
  wavefront potentials, A*), step by step; our options of it in
  :mod:`potplan.globalmap.ours`.
- :mod:`potplan.localmap`: the sub-goal local map for moving obstacles, Section 6.2.3
  (:mod:`potplan.localmap.snapshot`, the paper's method as written), and our extensions
  in :mod:`potplan.localmap.ours` (motion prediction, swept regions, space-time search),
  all behind one protocol (``step(position, observations, t) -> Motion``).
- at the top: :class:`PotentialAStar`, the OMPL planner (:mod:`potplan.planner`);
  :mod:`potplan.problem`, the seam to the rest of the suite (the planner's view of a task,
  the reporting protocol, typed failure codes); :mod:`potplan.config`;
  :mod:`potplan.errors`, the suite's error base; :mod:`potplan.warm`, the numba warm-up.

The flat module names of 0.1 (``potplan.pipeline``, ``potplan.local``, ``potplan.grid``,
...) still import, with a DeprecationWarning, until the next release
(:mod:`potplan._moved`).

May import: numpy, numba, shapely, ompl.  Never imports :mod:`baselines` or
:mod:`benchmarks`.
"""

from . import _moved

_moved.install()

__version__ = "0.1.0"

from .config import PotentialAStarConfig  # noqa: E402
from .globalmap.findpath import FindPathResult, find_path  # noqa: E402
from .globalmap.pipeline import PlanningGeometry, PotentialField  # noqa: E402
from .planner import PotentialAStar  # noqa: E402

__all__ = [
    "FindPathResult",
    "PlanningGeometry",
    "PotentialAStar",
    "PotentialAStarConfig",
    "PotentialField",
    "find_path",
]
