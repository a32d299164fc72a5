"""The local map for moving obstacles (Gupta & Jaiswal 2013, Section 6.2.3), and our
extensions of it, behind one protocol.

- :mod:`potplan.localmap.protocol`: :class:`~potplan.localmap.protocol.LocalPlanner`
  (``plan_global(start, goal)``, ``step(position, observations, t) -> Motion``, and the
  few attributes the execution loop reads) and :class:`~potplan.localmap.protocol.Motion`.
- :mod:`potplan.localmap.subgoals`: the sub-goal bookkeeping every method holds (the
  grown static map, the route of sub-goals and their relocation), 6.2.3.
- :mod:`potplan.localmap.snapshot`: the paper's method as written, on a snapshot of the
  obstacles each cycle (``potplan-paper``).
- :mod:`potplan.localmap.ours`: our extensions: motion prediction, the swept-region map
  (``potplan-swept``) and the space-time search (``potplan``).

:func:`local_map` builds the method a :class:`~potplan.config.PotentialAStarConfig`
names, from the table :data:`LOCAL_PLANNERS`: ``prediction_horizon_s = 0`` is the
paper's snapshot map; otherwise ``local_search`` picks ours.  The space-time search is
2D; a 3D workspace gets the swept-region map (stated in :func:`local_planner_class`).

Imports: :mod:`potplan.globalmap`, :mod:`potplan.config` and :mod:`potplan.problem`;
the paper's modules here (protocol, subgoals, snapshot) import nothing from ``ours``;
only this package's table does.
"""

from __future__ import annotations

import warnings

from ..config import LocalSearch, PotentialAStarConfig
from ..globalmap.pipeline import PlanningGeometry
from .ours.spacetime import SpaceTimeLocalMap
from .ours.swept import SweptRegionLocalMap
from .protocol import LocalPlanner, Motion, cycle_statistics
from .snapshot import SnapshotLocalMap
from .subgoals import SubGoalLocalPlanner, split_into_subgoals

__all__ = ["LOCAL_PLANNERS", "LocalPlanner", "LocalSearch", "Motion", "SnapshotLocalMap",
           "SpaceTimeLocalMap", "SubGoalLocalPlanner", "SweptRegionLocalMap",
           "cycle_statistics", "local_map", "local_planner_class", "split_into_subgoals"]

#: the local planner of each ``local_search`` when the config predicts motion
#: (``prediction_horizon_s > 0``); with no horizon the paper's :class:`SnapshotLocalMap`
LOCAL_PLANNERS: dict[LocalSearch, type[SubGoalLocalPlanner]] = {
    LocalSearch.SWEPT: SweptRegionLocalMap,
    LocalSearch.SPACETIME: SpaceTimeLocalMap,
}


def local_planner_class(config: PotentialAStarConfig, dim: int) -> type[SubGoalLocalPlanner]:
    """The class of the local planner ``config`` names for a ``dim``-D workspace.

    ``prediction_horizon_s == 0``: the paper's snapshot map.  Else
    ``LOCAL_PLANNERS[config.local_search]``, and where that method does not handle
    ``dim`` (the space-time search is 2D) the swept-region map, which does.
    """
    if config.prediction_horizon_s == 0:
        return SnapshotLocalMap
    cls = LOCAL_PLANNERS[config.local_search]
    return cls if dim in cls.dims else SweptRegionLocalMap


def local_map(geometry: PlanningGeometry, config: PotentialAStarConfig | None = None,
              **kwargs) -> SubGoalLocalPlanner:
    """The local planner ``config`` names (:func:`local_planner_class`) over the static
    map ``geometry``; ``kwargs`` as for :class:`SubGoalLocalPlanner`.

    Examples
    --------
    >>> import numpy as np
    >>> robot = np.array([[-0.1, -0.1], [0.1, -0.1], [0.1, 0.1], [-0.1, 0.1]])
    >>> geo = PlanningGeometry((), robot, (0.0, 0.0), (10.0, 10.0))
    >>> type(local_map(geo)).__name__
    'SpaceTimeLocalMap'
    >>> type(local_map(geo, PotentialAStarConfig(prediction_horizon_s=0))).__name__
    'SnapshotLocalMap'
    """
    config = config if config is not None else PotentialAStarConfig()
    return local_planner_class(config, geometry.dim)(geometry, config, **kwargs)


def __getattr__(name: str):
    if name == "LocalMap":  # potplan.local.LocalMap until 0.2
        warnings.warn("potplan.local.LocalMap is potplan.localmap.local_map (a factory of "
                      "the method the config names); the old name goes in the next release",
                      DeprecationWarning, stacklevel=2)
        return local_map
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
