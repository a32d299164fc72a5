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

from typing import TYPE_CHECKING  # noqa: E402

if TYPE_CHECKING:  # the names as type checkers and the API reference see them
    from .config import PotentialAStarConfig
    from .globalmap.findpath import FindPathResult, find_path
    from .globalmap.pipeline import PlanningGeometry, PotentialField
    from .planner import PotentialAStar

#: the package's public names and the modules they live in: imported on first use (PEP 562),
#: so ``import potplan.errors`` or ``potplan.problem`` does not load numba and the kernels
_PUBLIC = {
    "FindPathResult": "potplan.globalmap.findpath",
    "PlanningGeometry": "potplan.globalmap.pipeline",
    "PotentialAStar": "potplan.planner",
    "PotentialAStarConfig": "potplan.config",
    "PotentialField": "potplan.globalmap.pipeline",
    "find_path": "potplan.globalmap.findpath",
}

__all__ = [
    "FindPathResult",
    "PlanningGeometry",
    "PotentialAStar",
    "PotentialAStarConfig",
    "PotentialField",
    "find_path",
]


def __getattr__(name: str):
    """A public name, its module imported on first use."""
    import importlib

    if name not in _PUBLIC:
        raise AttributeError(f"module 'potplan' has no attribute {name!r}")
    value = getattr(importlib.import_module(_PUBLIC[name]), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_PUBLIC))
