"""The execution loop for scenes with moving obstacles (the paper's "real time obstacle
avoidance", 6.2.3 and 6.3.4).

A fixed control period, one robot model for every planner (speed and acceleration
limits, :mod:`benchmarks.harness.motion`), obstacles moved along their trajectories.
Every cycle the planner is given what the perception model
(:class:`potplan.problem.Perception`, :mod:`benchmarks.harness.perception`) lets it
observe and answers with the polyline it wants driven during the cycle, which the loop
executes under the robot model (a command beyond its limits is clamped, the same way for
every planner); each planner is run by its registry ``kind``
(:class:`baselines.registry.PlannerKind`):

- ``GRID`` (potplan) runs its sub-goal local map (:func:`potplan.localmap.local_map`,
  paper 6.2.3) on the static map plus the observed obstacles;
- ``SAMPLING`` (the RRT family, any other OMPL planner) plans through the OMPL API on the
  static map plus the observed obstacles frozen where they were seen (the static fcl
  world is built once and shared), follows its path, and replans from the current
  position when the path ahead is blocked by what it observes;
- ``REACTIVE`` (bug, HIMM, APF) run their controllers on range-sensor readings taken at
  the current time, moving obstacles included (they see moving obstacles through their
  beams; perception ``range-sensor`` in the record).  A guarded sensor (the default)
  refuses a step into an obstacle where it is now; an unguarded one
  (``sensor.guard: false``) judges each step on the reading alone
  (:func:`baselines.reactive.sensed_free`), so a misreading can become a collision.

Certification: every sub-segment the robot drives is checked with the exact swept test
against the static obstacles and against the moving obstacles' own motion over that
sub-segment's time interval (the robot drives the cycle's polyline at constant speed over
the period), and a cycle it stands still is checked the same way: a robot hit while
standing still failed to evade.  A cycle with any failing check counts
as one collision.  A run succeeds when the robot reaches the goal without a collision.
Compute time is measured per control cycle (less the time the simulator spends producing
the perception model's observations, the sonar's included when map-based planners
perceive through it (``sonar``); the reactive planners' simulated range readings are
still inside it) and compared with the control period; the
time the robot stands still is recorded (``stopped_s``), since the paper claims the robot
need not stop.
"""

from __future__ import annotations

import dataclasses
import enum
import math
import time
from dataclasses import dataclass, field

import numpy as np

from baselines.registry import PlannerKind
from potplan.localmap import cycle_statistics
from potplan.problem import FailureCode, Perception, Problem

from ..world.collision import CollisionWorld
from ..world.problem import scene_perception
from ..world.scene import Scene
from ..world.shapes import hull_2d
from .follow import Follower, beyond, from_here
from .motion import DEFAULT_ACCEL, RobotModel, RobotMotion
from .perception import Observer, make_observer
from .proximity import timed_knots


@dataclass(frozen=True)
class DynamicConfig:
    """control_period_s : control cycle.  speed_mps : the robot's speed limit.
    max_accel_mps2 : the robot's acceleration limit (:mod:`benchmarks.harness.motion`).
    max_sim_time_s : simulated time before giving up.  replan_budget_s : planning time
    given to an OMPL planner per (re)plan.  lookahead_m : how far ahead the path is
    checked against what the planner observes.  perception : what map-based planners are
    told of moving obstacles (:class:`potplan.problem.Perception`)."""

    control_period_s: float = 0.1
    speed_mps: float = 1.0
    max_accel_mps2: float = DEFAULT_ACCEL
    max_sim_time_s: float = 60.0
    replan_budget_s: float = 0.2
    lookahead_m: float = 2.0
    perception: Perception = Perception.SENSOR


class DynamicEnd(enum.Enum):
    """How a drive ended."""

    REACHED = "reached"  #: at the goal (collisions are counted separately)
    FAILED = "failed"  #: the planner gave up (reason in the message)
    SIM_TIME = "sim_time"  #: not at the goal within ``max_sim_time_s`` of simulated time
    WALL_TIME = "wall_time"  #: the run's wall-time limit (a timeout)


@dataclass
class DynamicResult:
    reached: bool = False
    collisions: int = 0  # control cycles with a colliding sub-step (driving or standing)
    sim_time_s: float = 0.0
    stopped_s: float = 0.0  # simulated time the robot stood still
    replans: int = 0
    cycles: list = field(default_factory=list)  # compute time per control cycle (s)
    trajectory: list = field(default_factory=list)  # every point the robot drove through
    cycle_positions: list = field(default_factory=list)  # at t = 0, dt, 2 dt, ...
    knots: list = field(default_factory=list)  # (t, x, y, ...): the robot's timed motion
    collision_cycles: list = field(default_factory=list)  # indices of colliding cycles
    cycle_plans: list = field(default_factory=list)  # GRID: local path each cycle (thinned)
    subgoals: list = field(default_factory=list)  # GRID: the local map's sub-goals
    message: str = ""
    end: DynamicEnd = DynamicEnd.FAILED
    reason_code: FailureCode | None = None
    perception: str = ""
    misreads: dict = field(default_factory=dict)  # SONAR: the observer's sonar misreadings
    in_range: list = field(default_factory=list)  # moving obstacles within sensor range
    velocity: tuple = ()  # the robot's velocity over the last cycle driven
    clamped: int = 0  # cycles whose command was beyond the robot model (clamped)
    agent_positions: list = field(default_factory=list)  # agents: per cycle, those present

    def cycle_stats(self, period: float) -> dict:
        """Cycle compute statistics, and over the cycles with :data:`CROWDED` or more
        moving obstacles within the sensor's range the 95th percentile
        (``cycle_p95_crowded_s``, NaN without such cycles) and the most in range."""
        out = cycle_statistics(self.cycles, period)
        crowded = [c for c, n in zip(self.cycles, self.in_range) if n >= CROWDED]
        out["cycle_p95_crowded_s"] = float(np.percentile(crowded, 95)) if crowded else math.nan
        out["max_in_range"] = max(self.in_range, default=0)
        return out


#: "with 30 or more pedestrians in range": the crowded cycles' compute is reported apart
CROWDED = 30


def in_range(scene: Scene, q, t: float, max_range: float) -> int:
    """Moving obstacles present at ``t`` with some vertex within ``max_range`` of ``q``."""
    here = np.asarray(q, dtype=float)[:2]
    return sum(1 for m in scene.moving_obstacles if m.present_at(t) and
               float(np.linalg.norm(m.points_at(t)[:, :2] - here, axis=1).min()) <= max_range)


def certify_cycle(world: CollisionWorld, pts, t: float, dt: float, speed: float,
                  stand: bool = True) -> tuple[bool, float]:
    """Check one cycle's drive: each sub-segment of ``pts`` over its own time interval at
    ``speed``, then (with ``stand``) standing at the last point until ``t + dt``.

    Returns (no collision, seconds stood still).
    """
    ok, tau = True, t
    for a, b in zip(pts, pts[1:]):
        d = math.dist(a, b)
        if d <= 1e-12:
            continue
        ok = world.segment_valid(a, b, tau, tau + d / speed) and ok
        tau += d / speed
    stood = max(0.0, t + dt - tau) if stand else 0.0
    if stood > 1e-12:
        ok = world.segment_valid(pts[-1], pts[-1], tau, t + dt) and ok
    return ok, stood


def run_dynamic(scene: Scene, problem: Problem, planner_spec, config_obj, seed: int,
                wall_limit_s: float, cfg: DynamicConfig | None = None,
                crowd=None) -> DynamicResult:
    """Drive one planner through a dynamic scene; see the module docstring.  ``crowd``
    (:class:`benchmarks.world.agents.LiveCrowd`): the reacting agents of ``scene`` (made
    by :func:`benchmarks.world.agents.live_crowd`), stepped every cycle before it is
    certified."""
    cfg = cfg or DynamicConfig()
    world = CollisionWorld(scene)
    perception = scene_perception(scene, cfg.perception)
    observer = make_observer(scene, perception, problem.sensor, seed)
    res = DynamicResult(trajectory=[tuple(scene.start)], cycle_positions=[tuple(scene.start)],
                        knots=[(0.0, *map(float, scene.start))])
    motion = RobotMotion(RobotModel(cfg.speed_mps, cfg.max_accel_mps2),
                         cfg.control_period_s, scene.dim)
    res.velocity = tuple(motion.velocity)
    stepper, own_perception = _STEPPERS[planner_spec.kind]
    res.perception = own_perception or perception.value
    res.misreads = observer.misreads
    step = stepper(scene, problem, planner_spec, config_obj, seed, world, cfg, res, observer)
    q = tuple(scene.start)
    t = 0.0
    wall0 = time.perf_counter()
    dt = cfg.control_period_s
    while t < cfg.max_sim_time_s:
        if time.perf_counter() - wall0 > wall_limit_s:
            res.end, res.reason_code = DynamicEnd.WALL_TIME, FailureCode.TIMEOUT
            res.message = f"wall-time limit {wall_limit_s:g} s reached at t = {t:.1f} s"
            break
        res.in_range.append(in_range(scene, q, t, observer.max_range) if scene.dim == 2 else 0)
        c0, sensed0 = time.perf_counter(), observer.spent_s
        try:
            pts = [tuple(p) for p in step(q, t)]
        except _Failed as e:
            res.cycles.append(_compute(c0, observer, sensed0))
            res.message, res.reason_code = str(e), e.code
            break
        res.cycles.append(_compute(c0, observer, sensed0))
        if crowd is not None:  # the agents react to where the robot is now, how it moves
            crowd.advance(dt, q, np.asarray(res.velocity))
        pts = motion.execute(pts, scene.goal)
        res.velocity, res.clamped = tuple(map(float, motion.velocity)), motion.clamped
        arrived = math.dist(pts[-1], scene.goal) <= 1e-9
        speed = max(motion.cycle_speed(pts), 1e-9)
        ok, stood = certify_cycle(world, pts, t, dt, speed, stand=not arrived)
        if not ok:
            res.collisions += 1
            res.collision_cycles.append(len(res.cycles) - 1)
        res.stopped_s += stood
        res.knots += timed_knots(pts, t, speed, None if arrived else t + dt)[1:]
        res.cycle_positions.append(pts[-1])
        res.trajectory += [p for a, p in zip(pts, pts[1:]) if math.dist(a, p) > 1e-12]
        q = pts[-1]
        t += dt
        if arrived:
            res.reached, res.end = True, DynamicEnd.REACHED
            break
    else:
        res.end, res.reason_code = DynamicEnd.SIM_TIME, FailureCode.SIM_TIME
        res.message = f"did not reach the goal within {cfg.max_sim_time_s:g} s of simulated time"
    res.sim_time_s = t
    if crowd is not None:  # each run's agents moved as its robot made them: kept
        res.agent_positions = crowd.positions(len(res.cycle_positions), dt)
    if res.reached and res.collisions:
        res.message = f"reached the goal after {res.collisions} colliding control cycles"
    return res


def _thin(path, every: int = 4, most: int = 6) -> list:
    """A local path kept for replays: every ``every``-th point, at most ``most``, the
    last one always, rounded to the millimetre."""
    pts = list(path[::every][:most - 1]) + list(path[-1:])
    return [[round(float(x), 3) for x in p[:2]] for p in pts]


def _compute(c0: float, observer: Observer, sensed0: float) -> float:
    """The cycle's compute time: its wall time less the simulated perception's."""
    return max(0.0, time.perf_counter() - c0 - (observer.spent_s - sensed0))


class _Failed(Exception):
    def __init__(self, message: str, code: FailureCode = FailureCode.NOT_FOUND):
        super().__init__(message)
        self.code = code


def _local_map_stepper(scene, problem, spec, config, seed, world, cfg, res, observer):
    from potplan import PotentialAStarConfig
    from potplan.localmap import local_map

    if not isinstance(config, PotentialAStarConfig):
        raise TypeError(f"{spec.name}: a GRID planner runs potplan's local map in dynamic "
                        f"scenes and needs a PotentialAStarConfig, not {type(config).__name__}")
    lm = local_map(problem.geometry, config, speed_mps=cfg.speed_mps,
                   period_s=cfg.control_period_s, accel_mps2=cfg.max_accel_mps2)
    if not lm.plan_global(problem.start, problem.goal):
        reason = lm.global_reason

        def fail(q, t):
            raise _Failed(f"no global path: {reason}", FailureCode.NO_PATH)

        return fail
    dist = cfg.speed_mps * cfg.control_period_s

    res.subgoals = [tuple(map(float, g)) for g in lm.subgoals]

    def step(q, t):
        m = lm.step(q, observer.observe(q, t), t)
        res.replans = lm.replans
        res.cycle_plans.append(_thin(m.local_path))
        if m.status == "failed":
            raise _Failed(m.reason, FailureCode.TRAPPED)
        if m.status != "move":
            return [q]
        # follow the local path ahead (several vertices per cycle if they are close);
        # the space-time search plans per step: only its next cell is driven to
        if not lm.follows_local_path:
            return Follower([m.waypoint]).move(q, dist)
        ahead = from_here(q, [m.waypoint] + list(lm.local_path[1:]))
        return Follower(ahead + beyond(lm.route, ahead[-1])).move(q, dist)

    return step


def _reactive_stepper(scene, problem, spec, config, seed, world, cfg, res, observer):
    from baselines.reactive import (
        ControllerFailure,
        angle_to,
        control_step,
        problem_inputs,
        sensed_free,
    )
    from baselines.sensor import PolygonCaster, RangeSensor

    from ..world.ompl_setup import make_setup

    obstacles, _, _ = problem_inputs(problem)
    config = dataclasses.replace(config, seed=seed)
    rng = np.random.default_rng(seed)
    ss = make_setup(scene, world=world)
    planner = spec.make(ss.getSpaceInformation(), problem, config)
    sensor = RangeSensor(planner.sensor_config, PolygonCaster(*obstacles), rng)
    res.misreads = sensor.misreads
    guarded = planner.sensor_config.guard  # unguarded: steps judged on the reading alone
    ctrl = planner.make_controller(tuple(scene.start), tuple(scene.goal), rng)
    sub = max(1, round(cfg.speed_mps * cfg.control_period_s / config.step))
    state = {"heading": angle_to(scene.start, scene.goal)}

    def step(q, t):
        pts = [tuple(q)]
        for _ in range(sub):
            if math.dist(q, scene.goal) <= config.goal_tolerance and \
                    world.segment_valid_at(q, scene.goal, t):
                return pts + [tuple(scene.goal)]
            reading = sensor.read(q, state["heading"], t)
            free = (lambda a, b: world.segment_valid_at(a, b, t)) if guarded else \
                sensed_free(reading, q, planner.robot_radius)
            try:
                moved = control_step(ctrl, q, state["heading"], reading, free)
            except ControllerFailure as e:
                raise _Failed(str(e), e.code) from None
            if moved is None:
                return pts  # nothing free now: wait for the obstacles to move
            q, state["heading"] = moved
            pts.append(tuple(q))
        return pts

    return step


def _replanning_stepper(scene, problem, spec, config, seed, world, cfg, res, observer):
    from ompl import base as ob

    from ..world.ompl_setup import make_setup, path_states

    dist = cfg.speed_mps * cfg.control_period_s
    follower = Follower([])

    def plan(q, seen) -> bool:
        snap = dataclasses.replace(scene, start=tuple(q), moving_obstacles=())
        ss = make_setup(snap, world=seen)  # the static tree is shared, not rebuilt
        ss.setPlanner(spec.make(ss.getSpaceInformation(), problem.with_start(q), config))
        if not ss.getSpaceInformation().isValid(_state(ss, q)):
            return False
        ss.solve(ob.timedPlannerTerminationCondition(cfg.replan_budget_s))
        if not ss.haveExactSolutionPath():
            return False
        if spec.simplify:
            ss.simplifySolution()
        follower.path = path_states(ss.getSolutionPath(), scene.dim)[1:]
        return True

    def step(q, t):
        # each observation as its convex hull (as potplan's local map takes it, 6.2.2.3):
        # a lidar band's exact convex decomposition cost 0.3 s per observation
        seen = world.with_obstacles([_hull(o.polygon, scene.dim)
                                     for o in observer.observe(q, t)])
        ahead = follower.ahead(q, cfg.lookahead_m)
        blocked = not follower.path or not all(
            seen.segment_valid(a, b) for a, b in zip(ahead, ahead[1:]))
        if blocked:
            res.replans += 1
            if not plan(q, seen):
                follower.path = []
                return [q]  # wait in place and try again next cycle
        return follower.move(q, dist)

    return step


def _local_stepper(scene, problem, spec, config, seed, world, cfg, res, observer):
    from ..world.ompl_setup import make_setup

    ss = make_setup(scene, world=world)
    # the planner's own limits are the loop's robot model
    limits = {"v_max": cfg.speed_mps, "a_max": cfg.max_accel_mps2, "dt": cfg.control_period_s}
    if dataclasses.is_dataclass(config):
        config = dataclasses.replace(config, **{k: v for k, v in limits.items()
                                                if hasattr(config, k)})
    ctrl = spec.make(ss.getSpaceInformation(), problem, config).controller(
        problem.start, problem.goal)
    reach = cfg.speed_mps * cfg.control_period_s

    def step(q, t):
        ctrl.v = np.asarray(res.velocity[:2], dtype=float)  # what the robot really does
        if math.dist(q, scene.goal) <= reach:
            return [tuple(q), tuple(scene.goal)]
        return [tuple(q), ctrl.drive(q, observer.observe(q, t), t)]

    return step


def _hull(points, dim: int):
    """A 2D observation's convex hull (its points as they are in 3D, or when they are
    collinear)."""
    pts = np.asarray(points, dtype=float)
    if dim != 2:
        return pts
    hull = hull_2d(pts[:, :2])
    return hull if len(hull) >= 3 else pts


def _state(ss, q):
    si = ss.getSpaceInformation()
    s = si.allocState()
    for k, v in enumerate(q):
        s[k] = float(v)
    return s


#: kind -> (stepper, the perception it is given if not the loop's model)
_STEPPERS = {PlannerKind.GRID: (_local_map_stepper, ""),
             PlannerKind.REACTIVE: (_reactive_stepper, "range-sensor"),
             PlannerKind.SAMPLING: (_replanning_stepper, ""),
             PlannerKind.LOCAL: (_local_stepper, "")}
