"""potplan: the potential-field + A* planner of Gupta & Jaiswal (IJCA 70(5), 2013).

The paper's steps (Section 6.2) are named functions in :mod:`potplan.pipeline`; the
OMPL planner is :class:`PotentialAStar`; the sub-goal local map for moving obstacles
(6.2.3) is :mod:`potplan.local`.
"""

__version__ = "0.1.0"

from .pipeline import FindPathResult, PlanningGeometry, PotentialField, find_path  # noqa: E402
from .planner import PotentialAStar, PotentialAStarConfig  # noqa: E402

__all__ = [
    "FindPathResult",
    "PlanningGeometry",
    "PotentialAStar",
    "PotentialAStarConfig",
    "PotentialField",
    "find_path",
]
