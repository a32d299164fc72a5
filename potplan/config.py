"""The configuration of the paper's planner, :class:`PotentialAStarConfig` (frozen,
validated), shared by the OMPL planner (:mod:`potplan.planner`) and the local map
(:mod:`potplan.localmap`)."""

from __future__ import annotations

import enum
import math
from dataclasses import asdict, dataclass

from .globalmap.grid import directions_for_angle
from .globalmap.pipeline import HULLS, MODES
from .globalmap.potentials import Potentials, WaveOrder


class LocalSearch(enum.Enum):
    """How the local map (:mod:`potplan.localmap`) plans around predicted moving obstacles when
    ``prediction_horizon_s > 0`` (both are our extensions; the paper's local map is
    ``prediction_horizon_s = 0``)."""

    SWEPT = "swept"  #: A* with each obstacle's swept region over the horizon occupied
    SPACETIME = "spacetime"  #: search over (cell, time step) (localmap.ours.spacetime)


@dataclass(frozen=True)
class PotentialAStarConfig:
    """Parameters of :class:`PotentialAStar` (all recorded with every benchmark result).

    resolution : cell side in world units; None picks it: the cell size of the scene's
        occupancy grid if it has one, else 1/200 (2D) or 1/100 (3D) of the longest
        workspace side.
    directions : neighbour set, 4, 8, 16, 32 or 48 in 2D, 6 (the paper's matrix), 18 or
        26 in 3D.  Ignored when ``angle_resolution_deg`` is given.
    angle_resolution_deg : the paper's input (iv); 90 -> 4, 45 -> 8, 22.5 -> 16 (2D).
    hull : "convex" (paper 6.2.2.3) or "exact" (true Minkowski sum; keeps concave gaps).
    mode : "astar" (shortest path for the neighbour set) or "descent" (the paper's
        lower-potential motion rule with F_P and F_S repulsion).
    potentials : :class:`potplan.globalmap.potentials.Potentials`: "exact" (default, our
        extension: the exact length of the shortest allowed path to the goal, so A*
        expands essentially only the path, and the wave stops once the start is
        settled) or "wavefront" (the paper's 6.2.2.1: the number of moves).  Both give
        A* the same shortest path length.
    wave_order : :class:`potplan.globalmap.potentials.WaveOrder` of the exact wave:
        "auto" (default: "toward" in 3D and with the 2D 8 moves, "distance" with other
        2D neighbour sets), "distance" (every cell
        nearer the goal than the start is settled) or "toward" (our extension: A* from
        the goal toward the start, the same potentials on the cells it settles), for
        the global map of a solve (the local map of 6.2.3 keeps the distance order).
    read_off : with exact potentials, read the shortest path off them instead of
        searching (our extension, :mod:`potplan.globalmap.ours.readoff`: from the start,
        moves whose cost is exactly the drop in potential; A* when path repair leaves
        none).  The same length as A*'s path, another shortest path (the wave's, not
        the one along the start-goal line).  Not with ``smooth`` (A*'s path shortcuts
        better) nor the move-count wavefront (it counts moves, not lengths): see
        :attr:`reads_off`.  False: A* always (the paper's 6.2.2.5).
    smooth : shortcut the grid path with certified straight segments (any-angle).
    direct : before building the map, try the neighbour set's shortest moves from the
        start to the goal (one straight segment with ``smooth``), certified by the exact
        checker (our extension, :mod:`potplan.globalmap.ours.direct`; the paper always
        builds and waves its map, ``potplan-paper`` keeps that).  ``astar`` mode only.
    max_repairs : moves that may be forbidden after failing the exact check.
    max_cells : refuse grids with more cells (memory: about 15 bytes a cell; the default
        2**26 is an 8192 x 8192 grid, about 1 GB).
    descent_visited_weight, descent_surround_weight : F_P and F_S weights of ``descent``.
    subgoal_spacing : distance between sub-goals of the local map (:mod:`potplan.localmap`); None:
        one fifth of the square root of the workspace area.
    prediction_horizon_s : the local map's motion prediction (potplan.localmap.ours.predict, our
        extension): moving obstacles are replaced by the region they sweep over this
        horizon; 0 plans on the current snapshot as the paper does.  Default 1 s: ten
        control periods of the execution loop, 1 m of travel at its 1 m/s, about half the
        sub-goal spacing on the 10 m scenes.
    local_search : with a horizon, :class:`LocalSearch`: "spacetime" (default: the
        local potentials plus a search over (cell, time step) against predicted motion)
        or "swept" (the swept regions are occupied and the paper's local A* plans around
        them).
    prediction_max_accel_mps2 : cap on the acceleration estimated from the observations
        that grows the space-time prediction (0.5 a t^2); a trajectory's corner shows as
        a large one-cycle acceleration that would otherwise block the window.
    prediction_max_margin_m : cap on that growth (and on the growth of an obstacle seen
        for the first time, whose velocity is not known yet).
    max_goal_samples : goal states taken from a goal region that holds several (OMPL's
        ``GoalStates``, any ``GoalSampleableRegion``); the wavefront is seeded from all
        of them and the path ends at whichever A* reaches first.
    """

    resolution: float | None = None
    directions: int = 8
    angle_resolution_deg: float | None = None
    hull: str = "convex"
    mode: str = "astar"
    potentials: Potentials = Potentials.EXACT
    wave_order: WaveOrder = WaveOrder.AUTO
    read_off: bool = True
    smooth: bool = False
    direct: bool = True
    max_repairs: int = 200
    max_cells: int = 2**26
    descent_visited_weight: float = 0.5
    descent_surround_weight: float = 0.25
    subgoal_spacing: float | None = None
    max_goal_samples: int = 64
    prediction_horizon_s: float = 1.0
    local_search: LocalSearch = LocalSearch.SPACETIME
    prediction_max_accel_mps2: float = 2.0
    prediction_max_margin_m: float = 0.5

    def __post_init__(self):
        if self.resolution is not None and not (self.resolution > 0 and
                                                math.isfinite(self.resolution)):
            raise ValueError(f"resolution must be a positive number, got {self.resolution}")
        if self.hull not in HULLS:
            raise ValueError(f"hull must be one of {HULLS}, got {self.hull!r}")
        if self.mode not in MODES:
            raise ValueError(f"mode must be one of {MODES}, got {self.mode!r}")
        if self.angle_resolution_deg is not None:
            directions_for_angle(self.angle_resolution_deg)
        if self.directions not in (4, 6, 8, 16, 18, 26, 32, 48):
            raise ValueError(f"directions must be 4, 8, 16, 32, 48 (2D) or 6, 18, 26 (3D), "
                             f"got {self.directions}")
        if self.max_repairs < 0 or self.max_cells < 1:
            raise ValueError("max_repairs must be >= 0 and max_cells >= 1")
        if self.subgoal_spacing is not None and not self.subgoal_spacing > 0:
            raise ValueError("subgoal_spacing must be > 0")
        if self.max_goal_samples < 1:
            raise ValueError("max_goal_samples must be >= 1")
        if isinstance(self.potentials, str):
            object.__setattr__(self, "potentials", Potentials(self.potentials))
        if isinstance(self.wave_order, str):
            object.__setattr__(self, "wave_order", WaveOrder(self.wave_order))
        if isinstance(self.local_search, str):
            object.__setattr__(self, "local_search", LocalSearch(self.local_search))
        if not (self.prediction_max_accel_mps2 >= 0 and self.prediction_max_margin_m >= 0):
            raise ValueError("prediction_max_accel_mps2 and prediction_max_margin_m must "
                             "be >= 0")
        if not self.prediction_horizon_s >= 0:
            raise ValueError("prediction_horizon_s must be >= 0")

    @property
    def reads_off(self) -> bool:
        """Whether the global and local maps read their paths off the potentials
        (``read_off`` with exact potentials and without ``smooth``) instead of A*."""
        return self.read_off and not self.smooth and self.potentials is Potentials.EXACT

    def directions_for(self, dim: int) -> int:
        if self.angle_resolution_deg is not None:
            return directions_for_angle(self.angle_resolution_deg, dim)
        if dim == 3 and self.directions in (4, 8, 16, 32, 48):
            return {4: 6, 8: 26, 16: 26, 32: 26, 48: 26}[self.directions]
        if dim == 2 and self.directions in (6, 18, 26):
            raise ValueError(f"{self.directions} directions are a 3D neighbour set")
        return self.directions

    def to_dict(self) -> dict:
        out = asdict(self)
        out["local_search"] = self.local_search.value
        out["potentials"] = self.potentials.value
        out["wave_order"] = self.wave_order.value
        return out
