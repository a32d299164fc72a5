"""Build OMPL problems from scenes: ``make_setup(scene) -> og.SimpleSetup``.

The state space is ``RealVectorStateSpace(2 or 3)`` bounded by the workspace; the
validity checker (:class:`SceneValidityChecker`) asks the scene's
:class:`~benchmarks.world.collision.CollisionWorld`, and offers a batch ``valid_many``; the
state-validity-checking resolution is set so that sampling a segment steps more finely
than the thinnest C-space obstacle of the scene (so no obstacle can be stepped over).

Motion checking is exact by default (``motion="exact"``): a motion validator sweeps the
robot along the segment (``CollisionWorld.segment_valid``).  Sampling at any resolution
can still clip the corner of a C-space obstacle, which the harness's certification then
rejects (seen with RRT-Connect on ``basic/diagonal``), so the sampled check is available
as ``motion="resolution"`` for studying exactly that, not as the default.
"""

from __future__ import annotations

import enum
import math

from ompl import base as ob
from ompl import geometric as og
from ompl import util as ou

from .collision import CollisionWorld
from .poses import Space
from .scene import Scene

#: Fraction of the thinnest C-space obstacle used as the motion-sampling step.
STEP_SAFETY = 0.5


def set_ompl_verbosity(verbose: bool) -> None:
    """OMPL prints info and debug lines by default; keep only errors unless verbose."""
    ou.setLogLevel(ou.LOG_DEBUG if verbose else ou.LOG_NONE)


class SceneSetup(og.SimpleSetup):
    """An ``og.SimpleSetup`` that also holds the scene and its collision world.

    Holding them here keeps the Python validity checker and motion validator alive
    as long as OMPL may call them.
    """

    scene: Scene
    world: CollisionWorld
    motion_step: float


class ExactMotionValidator(ob.MotionValidator):
    """OMPL motion validator answering with the exact swept check of the robot, against
    the static obstacles and the moving ones frozen at time ``t`` (as the validity
    checker sees them)."""

    def __init__(self, si, world: CollisionWorld, t: float = 0.0):
        super().__init__(si)
        self._world = world
        self._dim = world.scene.space if world.scene.rotates else world.dim
        self._t = float(t)

    def checkMotion(self, s1, s2, *last_valid):  # noqa: N802 (OMPL's name)
        return self._world.segment_valid_at(state_to_tuple(s1, self._dim),
                                            state_to_tuple(s2, self._dim), self._t)


class SceneValidityChecker(ob.StateValidityChecker):
    """OMPL validity checker of a scene: the robot at the state is free in the collision
    world, moving obstacles frozen at time ``t``.

    Besides OMPL's ``isValid`` it offers the batch method planners may look for,
    ``valid_many(points) -> bool array`` over an (n, dim) array of states
    (:meth:`CollisionWorld.valid_many`); potplan's generic mode fills its grid with one
    such call.
    """

    def __init__(self, si, world: CollisionWorld, t: float = 0.0):
        super().__init__(si)
        self._world = world
        self._dim = world.scene.space if world.scene.rotates else world.dim
        self._t = float(t)

    def isValid(self, state) -> bool:  # noqa: N802 (OMPL's name)
        return self._world.is_valid(state_to_tuple(state, self._dim), self._t)

    def valid_many(self, points):
        return self._world.valid_many(points, self._t)


def state_to_tuple(state, dim) -> tuple[float, ...]:
    """An OMPL state as a tuple: ``dim`` numbers of an R^n state, or the pose of a
    :class:`~benchmarks.world.poses.Space` (SE(2): x, y, yaw; SE(3): x, y, z, qx, qy,
    qz, qw)."""
    if dim is Space.SE2:
        return float(state.getX()), float(state.getY()), float(state.getYaw())
    if dim is Space.SE3:
        r = state.rotation()
        return (float(state.getX()), float(state.getY()), float(state.getZ()),
                float(r.x), float(r.y), float(r.z), float(r.w))
    n = dim.state_len if isinstance(dim, Space) else dim
    return tuple(float(state[i]) for i in range(n))


def set_state(state, q, space: Space) -> None:
    """Write the tuple ``q`` into an OMPL state of ``space``."""
    if space is Space.SE2:
        state.setX(float(q[0]))
        state.setY(float(q[1]))
        state.setYaw(float(q[2]))
    elif space is Space.SE3:
        state.setXYZ(float(q[0]), float(q[1]), float(q[2]))
        r = state.rotation()
        r.x, r.y, r.z, r.w = (float(v) for v in q[3:7])
    else:
        for k in range(space.state_len):
            state[k] = float(q[k])


def state_space(scene: Scene):
    """OMPL's state space of the scene's robot, bounded by the workspace:
    ``RealVectorStateSpace(2|3)``, ``SE2StateSpace`` or ``SE3StateSpace``."""
    dim = scene.dim
    bounds = ob.RealVectorBounds(dim)
    for k in range(dim):
        bounds.setLow(k, float(scene.workspace.min[k]))
        bounds.setHigh(k, float(scene.workspace.max[k]))
    space = {Space.SE2: ob.SE2StateSpace, Space.SE3: ob.SE3StateSpace}.get(scene.space)
    space = space() if space is not None else ob.RealVectorStateSpace(dim)
    space.setBounds(bounds)
    return space


def motion_step(world: CollisionWorld) -> float:
    """The sampling step used for motion checks (world units)."""
    return STEP_SAFETY * world.thinnest_feature()


def make_setup(scene: Scene, t: float = 0.0, *, motion: str = "exact",
               world: CollisionWorld | None = None) -> SceneSetup:
    """An OMPL SimpleSetup for the scene, start and goal set, ready for a planner.

    Parameters
    ----------
    scene : Scene
    t : float
        Time at which moving obstacles are frozen for the validity checker.
    motion : {"exact", "resolution"}
        ``"exact"`` (default): the swept-volume check.  ``"resolution"``: OMPL's
        discrete motion validator at a resolution finer than the thinnest C-space
        obstacle (can clip corners).
    world : CollisionWorld, optional
        Reuse an existing collision world.

    Examples
    --------
    >>> from benchmarks.world.scene import Scene, Workspace, Robot, PolygonShape
    >>> sq = PolygonShape(((-0.1, -0.1), (0.1, -0.1), (0.1, 0.1), (-0.1, 0.1)))
    >>> ss = make_setup(Scene("doc", Workspace((0, 0), (1, 1)), Robot(sq), (0.2, 0.2), (0.8, 0.8)))
    >>> ss.getSpaceInformation().getStateDimension()
    2
    """
    if motion not in ("resolution", "exact"):
        raise ValueError(f"motion must be 'resolution' or 'exact', got {motion!r}")
    from .rigid import world_for

    ss = SceneSetup(state_space(scene))
    world = world if world is not None else world_for(scene)
    ss.scene, ss.world = scene, world

    si = ss.getSpaceInformation()
    ss.validity_checker = SceneValidityChecker(si, world, t)
    ss.setStateValidityChecker(ss.validity_checker)
    step = motion_step(world)
    extent = si.getMaximumExtent()
    if math.isfinite(step) and step > 0:
        si.setStateValidityCheckingResolution(min(0.01, step / extent))
    ss.motion_step = min(step, 0.01 * extent)
    if motion == "exact":
        ss.motion_validator = ExactMotionValidator(si, world, t)
        si.setMotionValidator(ss.motion_validator)
    start, goal = si.allocState(), si.allocState()
    set_state(start, scene.start, scene.space)
    set_state(goal, scene.goal, scene.space)
    ss.setStartAndGoalStates(start, goal)
    return ss


class OmplStatus(str, enum.Enum):
    """OMPL's ``PlannerStatus::StatusType``, by value, with OMPL's names.

    The value is the lower-case name stored in run records (``exact_solution``); ``code``
    is OMPL's integer (the index in Planner Arena's ``status`` enum) and ``label`` the
    display name.  OMPL 2.0.1's own ``asString`` calls ABORT and INFEASIBLE
    "Unknown status"; the labels here name them.
    """

    UNKNOWN = "unknown"
    INVALID_START = "invalid_start"
    INVALID_GOAL = "invalid_goal"
    UNRECOGNIZED_GOAL_TYPE = "unrecognized_goal_type"
    TIMEOUT = "timeout"
    APPROXIMATE_SOLUTION = "approximate_solution"
    EXACT_SOLUTION = "exact_solution"
    CRASH = "crash"
    ABORT = "abort"
    INFEASIBLE = "infeasible"

    @property
    def code(self) -> int:
        return list(OmplStatus).index(self)

    @property
    def label(self) -> str:
        return "Unknown status" if self is OmplStatus.UNKNOWN else \
            self.value.replace("_", " ").capitalize()

    @classmethod
    def of(cls, status) -> OmplStatus:
        """The member for an ``ob.PlannerStatus`` (or its status type, or its code)."""
        code = status.getStatus() if hasattr(status, "getStatus") else status
        value = int(getattr(code, "value", code))
        members = list(cls)
        return members[value] if 0 <= value < len(members) else cls.UNKNOWN


def status_name(status) -> str:
    """``exact_solution``, ``timeout``, ``infeasible``, ... for an ``ob.PlannerStatus``."""
    return OmplStatus.of(status).value


def path_states(path, dim: int) -> list[tuple[float, ...]]:
    """The states of an ``og.PathGeometric`` as tuples."""
    return [state_to_tuple(path.getState(i), dim) for i in range(path.getStateCount())]
