"""The planner's view of a task, and the small protocol every registered planner meets.

This module is the seam between the planners (:mod:`potplan`, :mod:`baselines`) and the
benchmark harness (:mod:`benchmarks`): the harness builds a :class:`Problem` from a scene
and hands it to a planner factory together with OMPL's ``SpaceInformation``; planners
read it and never import the harness.  It imports nothing of the suite but
:mod:`potplan.globalmap.pipeline`'s :class:`~potplan.globalmap.pipeline.PlanningGeometry` (the
paper's inputs,
Section 6.2.1).

A :class:`Problem` holds only what a planner may know:

- the static map as the paper's planner takes it (``geometry``: obstacle point sets,
  robot polygon, workspace rectangle, grid cell hint), which is the global map of a
  map-based planner (paper 6.2.3) and the world a reactive planner senses;
- the robot, the bounds, the start and the goal;
- the range sensor's configuration (``sensor``), when the scene states one;
- ``moving_at``: a callable giving the moving obstacles' polygons at time ``t``.  It is
  the *truth* of the simulated world: only what is allowed to see it uses it (the
  simulated sensor that casts rays through it, the execution loop that moves the
  obstacles).  A planner that plans on it directly is given more than its sensors
  would tell it, and the harness states so in the run record.
"""

from __future__ import annotations

import enum
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Protocol, runtime_checkable

import numpy as np

if TYPE_CHECKING:  # the seam loads no kernels: scene readers and reports import it
    from .globalmap.pipeline import PlanningGeometry


@dataclass(frozen=True)
class SensorConfig:
    """Range sensor parameters (defaults: a ring of 16 sonars, 2 m, 15 degree cones).

    Besides Gaussian range noise (``noise_sigma``), the misreadings ultrasonic sensors
    are known for, each per beam and reading with its rate (Borenstein & Koren 1988;
    Kuc & Siegel 1987 on specular reflection):

    dropout_rate : no echo returns: the beam reads ``max_range`` (the obstacle is unseen).
    specular_rate : a beam that echoes is reflected away at a smooth surface and reads
        far longer than the true range (up to ``max_range``).
    crosstalk_rate : another sonar's ping returns early: a short reading (a ghost
        obstacle) where the beam may see nothing.
    guard : True (default): the simulator refuses a step that would collide (a bumper;
        a reactive planner's drive is collision-free by construction and it tries its
        next heading).  False: the robot moves on its readings alone, and a step into an
        obstacle its readings did not show is a collision that ends the run (how a
        misreading becomes a collision, paper 3.2 / 6.3.2).
    """

    beams: int = 16
    max_range: float = 2.0
    beam_width_deg: float = 15.0
    noise_sigma: float = 0.0
    rays_per_beam: int = 5
    dropout_rate: float = 0.0
    specular_rate: float = 0.0
    crosstalk_rate: float = 0.0
    guard: bool = True

    def __post_init__(self):
        if self.beams < 1 or self.rays_per_beam < 1:
            raise ValueError("beams and rays_per_beam must be >= 1")
        if not self.max_range > 0 or not self.beam_width_deg > 0 or self.noise_sigma < 0:
            raise ValueError("max_range and beam_width_deg must be > 0, noise_sigma >= 0")
        rates = (self.dropout_rate, self.specular_rate, self.crosstalk_rate)
        if not all(0 <= r <= 1 for r in rates):
            raise ValueError("dropout_rate, specular_rate and crosstalk_rate must be in [0, 1]")

    @property
    def misreads(self) -> bool:
        """Whether any misreading has a rate (noise aside)."""
        return bool(self.dropout_rate or self.specular_rate or self.crosstalk_rate)


MovingShapes = Callable[[float], Sequence[np.ndarray]]


@dataclass(frozen=True)
class Problem:
    """One planning task as a planner sees it (frozen; nothing from the scene loader).

    Parameters
    ----------
    name : the task's name (for messages).
    geometry : the static map as the paper's inputs (:class:`PlanningGeometry`).
    start, goal : the query.
    sensor : the range sensor the scene states, or None (planners use their default).
    moving_at : ``t -> [polygon, ...]`` of the moving obstacles, or None for a static
        task; see the module docstring for who may call it.

    Examples
    --------
    >>> import numpy as np
    >>> from potplan.globalmap.pipeline import PlanningGeometry
    >>> geo = PlanningGeometry((np.array([[4.0, 0], [6, 0], [6, 8], [4, 8]]),),
    ...                        np.array([[-0.2, -0.2], [0.2, -0.2], [0.2, 0.2], [-0.2, 0.2]]),
    ...                        (0.0, 0.0), (10.0, 10.0))
    >>> p = Problem("wall", geo, (1.0, 1.0), (9.0, 1.0))
    >>> p.dim, round(p.robot_radius, 3), p.is_dynamic
    (2, 0.283, False)
    """

    name: str
    geometry: PlanningGeometry
    start: tuple[float, ...]
    goal: tuple[float, ...]
    sensor: SensorConfig | None = None
    moving_at: MovingShapes | None = field(default=None, compare=False)

    @property
    def dim(self) -> int:
        return len(self.geometry.lo)

    @property
    def obstacles(self) -> tuple[np.ndarray, ...]:
        """The static obstacles' point sets (grid layers as their blocked rectangles)."""
        return tuple(self.geometry.polygons())

    @property
    def robot(self) -> np.ndarray:
        """The robot's polygon (2D) or point set (3D) around its reference point."""
        return np.asarray(self.geometry.robot, dtype=float)

    @property
    def bounds(self) -> tuple[tuple[float, ...], tuple[float, ...]]:
        """The workspace rectangle (bounds of the robot's reference point)."""
        return tuple(self.geometry.lo), tuple(self.geometry.hi)

    @property
    def robot_radius(self) -> float:
        """Circumradius of the robot around its reference point."""
        r = self.robot
        return float(np.linalg.norm(r, axis=1).max()) if len(r) else 0.0

    @property
    def is_dynamic(self) -> bool:
        return self.moving_at is not None

    def with_start(self, start) -> Problem:
        """The same task from another start (replanning from the current position)."""
        return Problem(self.name, self.geometry, tuple(float(v) for v in start), self.goal,
                       self.sensor, self.moving_at)


@runtime_checkable
class ReportingPlanner(Protocol):
    """What every registered planner tells after a ``solve``, besides its OMPL status.

    ``last_reason`` : why the last solve did not end in an exact solution ("" when it
    did), in words for people; ``counters`` : the work it did (cells, expansions, steps,
    ...), name -> number.  The harness records both in every run and ``benchmark plan``
    prints the reason of every failing planner.
    """

    @property
    def last_reason(self) -> str: ...

    @property
    def counters(self) -> dict: ...


@dataclass(frozen=True)
class PlannerReport:
    """What a planner told about its last solve: the protocol's two members, and the
    optional ``last_reason_code`` (None for planners that do not state one)."""

    reason: str
    counters: dict
    code: FailureCode | None


def report_of(planner) -> PlannerReport | None:
    """The planner's report, each member read once; None for a planner that does not meet
    :class:`ReportingPlanner` (the harness then falls back on the run's status)."""
    reason = getattr(planner, "last_reason", None)
    counters = getattr(planner, "counters", None)
    if reason is None or counters is None:
        return None
    code = getattr(planner, "last_reason_code", None)
    return PlannerReport(str(reason), dict(counters),
                         FailureCode(code) if code is not None else None)



class FailureCode(str, enum.Enum):
    """Why a run did not end in a certified solution: typed, for code to select on.

    The words for people stay in ``last_reason`` / the record's ``message``; code (the
    report's claim rules) selects on these values and never parses a message.
    """

    NONE = ""  #: not a failure
    INVALID_START = "invalid_start"
    INVALID_GOAL = "invalid_goal"
    UNSUPPORTED_GOAL = "unsupported_goal"  #: a goal the planner cannot sample
    NO_PATH = "no_path"  #: the planner's own model has no path (infinite potential, ...)
    NOT_FOUND = "not_found"  #: the termination condition fired before a solution
    UNCERTIFIED = "uncertified"  #: no path the planner found passed its exact checks
    LOCAL_MINIMUM = "local_minimum"  #: a potential field's forces cancel or oscillate
    TRAPPED = "trapped"  #: no progress toward the goal, or no free step
    THICKER_THAN_SENSOR_RANGE = "thicker_than_sensor_range"  #: paper 3.1's failure
    GOAL_UNREACHABLE = "goal_unreachable"  #: a complete method's verdict (Bug1, Bug2)
    OUT_OF_STEPS = "out_of_steps"
    TIMEOUT = "timeout"  #: the run's time limit
    SIM_BUDGET = "sim_budget"  #: a simulated drive's wall budget ran out, not its compute
    COLLISION = "collision"  #: the path collides under the harness's exact swept check
    SIM_TIME = "sim_time"  #: dynamic: not at the goal within the simulated time
    ERROR = "error"  #: the planner raised
    CRASH = "crash"  #: the run's process died
    MEMORY = "memory"  #: the run met its memory limit
    INVALID_INPUT = "invalid_input"  #: the scene or the planner's dimensions do not fit


class Perception(str, enum.Enum):
    """What a planner is told about moving obstacles in an execution (the harness's model,
    named in every dynamic run record).

    SENSOR : an obstacle is observed only while some part of it lies within the sensor's
        ``max_range`` and in line of sight (static obstacles block the view), as its
        current polygon with an identity (perfect data association) but no velocity.
    ORACLE : every moving obstacle's current polygon and velocity, at any distance.
    SONAR : through the scene's range sensor (:class:`SensorConfig`: its beams, noise
        and misreadings, seeded per run), as ultrasonic sonars perceive: each echo the
        static map does not explain becomes a small obstacle (the part of the beam's cone
        just behind the echo), with no identity across readings and no velocity; a
        dropout or a specular reflection hides an obstacle, a crosstalk ghost shows one
        where there is none (:mod:`benchmarks.harness.perception`).
    LIDAR : as a planar laser scanner sees (:mod:`benchmarks.harness.lidar`): 360 rays
        within the sensor's range, each stopped by the nearest static or moving obstacle,
        so moving obstacles hide each other; only the parts of outlines the rays hit,
        clustered into observations without identities or velocities; optional range
        noise (the sensor's ``noise_sigma``) and latency (``latency_s``) from the run's
        seed.
    """

    SENSOR = "sensor"
    ORACLE = "oracle"
    SONAR = "sonar"
    LIDAR = "lidar"


@dataclass(frozen=True)
class Observation:
    """One moving obstacle as observed at one time.

    ident : the obstacle's identity (the same across observations); None when the
        perception model does not tell it (``lidar``: the planner associates them).
    polygon : its current outline in world coordinates (2D: vertices; 3D: points).
    velocity : its velocity when the perception model tells it (ORACLE), else None.
    """

    ident: int | None
    polygon: np.ndarray = field(compare=False)
    velocity: np.ndarray | None = field(default=None, compare=False)
