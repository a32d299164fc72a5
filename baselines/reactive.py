"""The shared machinery of the sensor-based (reactive) baselines behind ``ob.Planner``.

A reactive planner here is a *controller* driving a simulated robot: each control step
the robot reads its range sensor (:mod:`baselines.sensor`), the controller proposes
headings in order of preference, and the robot moves one step along the first heading
whose motion OMPL's motion validator accepts (the exact swept check in the benchmark),
so the driven trajectory is collision-free by construction.  With an unguarded sensor
(``SensorConfig.guard`` False) the robot instead takes the first heading its own
readings show free (:func:`sensed_free`: the robot's disc swept along the step comes
near no echo it approaches), and the simulator then checks the step it took: a step into an
obstacle the readings missed is a collision that ends the run (FailureCode.COLLISION),
which is how a misreading becomes a collision (paper 3.2, 6.3.2).  ``solve`` returns that
trajectory as a ``PathGeometric`` only when the robot reached the goal; a controller
that is stuck, loops or runs out of steps ends the run with APPROXIMATE_SOLUTION (OMPL's
status for a best path that does not reach the goal; the driven trajectory is added to
the problem definition as an approximate solution) and the reason in ``last_reason``;
the trajectory driven so far also stays in ``trajectory``.

OMPL contract: ``solve(ptc)`` checks ``ptc`` before every control step (TIMEOUT when it
fires); every ``solve`` is a fresh run from the current start (nothing is cached, so
``clear`` has nothing to drop); randomness comes only from ``config.seed``.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np
from ompl import base as ob
from ompl import geometric as og

from potplan.problem import FailureCode

from .sensor import PolygonCaster, RangeSensor, Reading, SensorConfig, ValidityCaster


class ControllerFailure(Exception):
    """A controller's honest verdict that it cannot reach the goal: the reason in words
    and as a :class:`potplan.problem.FailureCode`."""

    def __init__(self, message: str, code: FailureCode = FailureCode.TRAPPED):
        super().__init__(message)
        self.code = code


@dataclass(frozen=True)
class DriveConfig:
    """Parameters shared by every reactive baseline.

    step : distance moved per control step (m).
    goal_tolerance : within this distance the robot drives straight onto the goal if
        that segment is free.
    max_steps : control steps before giving up ("out of steps").
    seed : seed of the planner's own generator (sensor noise, random choices).
    sensor : range sensor; None uses the scene's sensor block, else SensorConfig().
    """

    step: float = 0.05
    goal_tolerance: float = 0.15
    max_steps: int = 20000
    seed: int = 0
    sensor: SensorConfig | None = None

    def __post_init__(self):
        if not self.step > 0 or not self.goal_tolerance > 0 or self.max_steps < 1:
            raise ValueError("step and goal_tolerance must be > 0 and max_steps >= 1")


@dataclass
class Act:
    """A controller's proposal: headings (radians) in order of preference, step length."""

    headings: list[float]
    step: float


def angle_to(a, b) -> float:
    return math.atan2(b[1] - a[1], b[0] - a[0])


def wrap(a: float) -> float:
    return (a + math.pi) % (2 * math.pi) - math.pi


class DriveBudget:
    """The two budgets of a simulated drive (:class:`ReactivePlanner`, DWA).

    ``ptc`` bounds the whole drive's wall time, the simulator's sensing and motion checks
    included; ``compute_limit_s`` (our harness sets it with
    ``planner.set_compute_limit``; unlimited by default, so plain OMPL code sees only its
    ptc) bounds the controller's own deciding, the loop's time without the simulator's
    share.  A benchmark compares planners on compute, so a slow simulator must not end a
    reactive planner's run at the planning time limit: the harness gives the ptc a
    separate, larger simulation budget, and a drive the ptc stops is marked
    ``FailureCode.SIM_BUDGET`` (the simulator ran out, not the planner).
    """

    def __init__(self, compute_limit_s: float = math.inf):
        self.compute_limit_s = compute_limit_s
        self.world_s = 0.0
        self._t0 = time.perf_counter()

    def world(self, fn, *args):
        """Call the simulator's ``fn(*args)``, its time counted as the world's."""
        t = time.perf_counter()
        try:
            return fn(*args)
        finally:
            self.world_s += time.perf_counter() - t

    def motion_check(self, si):
        """``free(p, r)``: the simulator's check of a step from ``p`` to ``r`` (in bounds,
        and ``si``'s motion validator), its time counted as the world's."""
        a, b = si.allocState(), si.allocState()

        def free(p, r) -> bool:
            a[0], a[1], b[0], b[1] = p[0], p[1], r[0], r[1]
            return bool(self.world(si.satisfiesBounds, b) and self.world(si.checkMotion, a, b))

        return free

    @property
    def compute_s(self) -> float:
        return max(0.0, time.perf_counter() - self._t0 - self.world_s)

    def stop(self, ptc) -> tuple[str, FailureCode] | None:
        """Why the drive must stop now, or None."""
        if self.compute_s > self.compute_limit_s:
            return (f"compute budget of {self.compute_limit_s:g} s spent before reaching "
                    f"the goal", FailureCode.TIMEOUT)
        if ptc():
            if math.isfinite(self.compute_limit_s):
                return ("simulation budget spent (the termination condition fired) with "
                        f"{self.compute_s:.3g} s of compute used", FailureCode.SIM_BUDGET)
            return "stopped by the termination condition", FailureCode.TIMEOUT
        return None

    def counters(self) -> dict[str, float]:
        return {"compute_s": self.compute_s, "world_s": self.world_s}


class Controller:
    """Interface of a reactive controller (one instance per run)."""

    def __init__(self, start, goal, config, rng: np.random.Generator, robot_radius: float,
                 sensor: SensorConfig):
        self.start, self.goal = tuple(start), tuple(goal)
        self.config = config
        self.rng = rng
        self.robot_radius = robot_radius
        self.sensor = sensor
        self.counters: dict[str, int] = {}

    def act(self, q, heading: float, reading: Reading) -> Act:
        raise NotImplementedError

    def blocked(self, q, heading: float, reading: Reading) -> Act | None:
        """Called when no proposed heading was free; return another proposal or None."""
        return None


@dataclass
class Run:
    trajectory: list = field(default_factory=list)
    reason: str = ""
    code: FailureCode = FailureCode.NONE
    steps: int = 0


class ReactivePlanner(ob.Planner):
    """Drive a :class:`Controller` with a simulated range sensor (see module docstring).

    Parameters
    ----------
    si : ob.SpaceInformation (R^2)
    config : the controller's frozen config (a :class:`DriveConfig` subclass)
    obstacles : (static polygons, callable t -> moving polygons or None), or None to
        cast with si's validity checker
    robot_radius : circumradius of the robot around its reference point
    sensor : the scene's sensor (used when ``config.sensor`` is None)
    """

    controller_class: type[Controller] = Controller

    def __init__(self, si, config, obstacles=None, robot_radius: float = 0.2,
                 sensor: SensorConfig | None = None, name: str | None = None):
        super().__init__(si, name or type(self).__name__)
        self.config = config
        self.robot_radius = robot_radius
        self.sensor_config = config.sensor or sensor or SensorConfig()
        self._obstacles = obstacles
        self.trajectory: list = []
        self.last_reason = ""
        self.last_reason_code = FailureCode.NONE
        self.counters: dict[str, int] = {}
        self.compute_limit_s = math.inf

    def set_compute_limit(self, seconds: float) -> None:
        """Bound the controller's own compute (see :class:`DriveBudget`)."""
        self.compute_limit_s = float(seconds)

    def clear(self):
        super().clear()
        self.trajectory = []

    def make_controller(self, start, goal, rng) -> Controller:
        return self.controller_class(start, goal, self.config, rng, self.robot_radius,
                                     self.sensor_config)

    def _caster(self, si):
        if self._obstacles is not None:
            return PolygonCaster(*self._obstacles)
        return ValidityCaster(si, self.config.step / 2, self.robot_radius)

    def solve(self, ptc):
        si = self.getSpaceInformation()
        if si.getStateDimension() != 2:
            self.last_reason = "reactive baselines drive a planar robot (R^2 only)"
            self.last_reason_code = FailureCode.INVALID_INPUT
            return ob.PlannerStatus(ob.PlannerStatus.ABORT)
        pis = self.getPlannerInputStates()
        pis.restart()
        s = pis.nextStart()
        if s is None:
            self.last_reason = "no valid start state"
            self.last_reason_code = FailureCode.INVALID_START
            return ob.PlannerStatus(ob.PlannerStatus.INVALID_START)
        g = pis.nextGoal(ptc)
        if g is None:
            self.last_reason = "no valid goal state"
            self.last_reason_code = FailureCode.INVALID_GOAL
            return ob.PlannerStatus(ob.PlannerStatus.INVALID_GOAL)
        start, goal = (float(s[0]), float(s[1])), (float(g[0]), float(g[1]))
        rng = np.random.default_rng(self.config.seed)
        sensor = RangeSensor(self.sensor_config, self._caster(si), rng)
        budget = DriveBudget(self.compute_limit_s)  # the controller's set-up is compute
        ctrl = self.make_controller(start, goal, rng)
        free = budget.motion_check(si)

        run = Run([start])
        q, heading = start, angle_to(start, goal)
        status = None
        guarded = self.sensor_config.guard
        reading, read_at = None, q  # the last reading and where it was taken
        for run.steps in range(1, self.config.max_steps + 1):
            stop = budget.stop(ptc)
            if stop is not None:
                (run.reason, run.code), status = stop, ob.PlannerStatus.TIMEOUT
                break
            ok = free if guarded or reading is None else \
                sensed_free(reading, read_at, self.robot_radius)
            if math.dist(q, goal) <= self.config.goal_tolerance and ok(q, goal):
                if not guarded and not free(q, goal):
                    status = _collided(run, q, goal)
                    break
                run.trajectory.append(goal)
                status = ob.PlannerStatus.EXACT_SOLUTION
                break
            reading, read_at = budget.world(sensor.read, q, heading), q
            ok = free if guarded else sensed_free(reading, q, self.robot_radius)
            try:
                moved = control_step(ctrl, q, heading, reading, ok)
                if moved is None:
                    raise ControllerFailure("stuck: no collision-free step in any proposed "
                                            "direction")
            except ControllerFailure as e:
                run.reason, run.code = str(e), e.code
                status = ob.PlannerStatus.ABORT
                break
            if not guarded and not free(q, moved[0]):
                status = _collided(run, q, moved[0])
                break
            q, heading = moved
            run.trajectory.append(q)
        if status is None:
            run.reason = f"out of steps ({self.config.max_steps}) before reaching the goal"
            run.code = FailureCode.OUT_OF_STEPS
            status = ob.PlannerStatus.ABORT
        self.trajectory = run.trajectory
        self.last_reason, self.last_reason_code = run.reason, run.code
        # compute_s: the controller's own deciding (the loop without the simulator's
        # sensing and motion checks); world_s: the simulator's cost
        self.counters = {"steps": run.steps, "sensor_reads": sensor.reads, **sensor.misreads,
                         **ctrl.counters, **budget.counters()}
        return report_drive(self, si, status, run.trajectory, goal)


def sensed_free(reading: Reading, q, radius: float, margin: float = 0.02):
    """``free(p, r)`` judged on one reading alone (taken at ``q``): the step is blocked by
    an echo point that the robot's disc (``radius`` plus a ``margin``) swept from ``p``
    to ``r`` comes within, and that the step approaches (an echo already that near,
    which a robot in free space cannot have unless it is a misreading such as a
    crosstalk ghost, does not forbid moving away from it).  A beam that missed an
    obstacle (a dropout, a specular reflection, a gap between beams) leaves that
    obstacle out."""
    pts = reading.points(q)
    need = radius + margin

    def free(p, r) -> bool:
        if not len(pts):
            return True
        a, b = np.asarray(p, dtype=float)[:2], np.asarray(r, dtype=float)[:2]
        ab = b - a
        L = float(ab @ ab)
        t = np.clip(((pts - a) @ ab) / L, 0.0, 1.0) if L > 0 else np.zeros(len(pts))
        near = np.linalg.norm(pts - (a + t[:, None] * ab), axis=1) <= need
        closer = np.linalg.norm(pts - b, axis=1) < np.linalg.norm(pts - a, axis=1)
        return not bool((near & closer).any())

    return free


def _collided(run: Run, q, n):
    """End an unguarded drive whose step from ``q`` to ``n`` hit an obstacle."""
    run.trajectory.append(tuple(n))
    run.reason = (f"collision: the step from ({q[0]:.2f}, {q[1]:.2f}) hit an obstacle its "
                  "readings did not show")
    run.code = FailureCode.COLLISION
    return ob.PlannerStatus.ABORT


def report_drive(planner, si, status, trajectory, goal):
    """Hand a driven trajectory to OMPL: the solution when it reached the goal; for a drive
    that gave up (ABORT) an approximate solution, OMPL's meaning of the best path found
    that does not reach the goal (never counted as solved by the harness).  Returns the
    status to answer with."""
    pdef = planner.getProblemDefinition()
    if status == ob.PlannerStatus.EXACT_SOLUTION:
        pdef.addSolutionPath(_path(si, trajectory))
    elif status == ob.PlannerStatus.ABORT and len(trajectory) > 1:
        pdef.addSolutionPath(_path(si, trajectory), True, math.dist(trajectory[-1], goal),
                             planner.getName())
        status = ob.PlannerStatus.APPROXIMATE_SOLUTION
    return ob.PlannerStatus(status)


def _path(si, trajectory):
    path = og.PathGeometric(si)
    st = si.allocState()
    for x, y in trajectory:
        st[0], st[1] = x, y
        path.append(st)
    return path


def _move(act: Act | None, q, free):
    """The first proposed heading whose step ``free(q, n)`` accepts: (n, heading) or None."""
    if act is None:
        return None
    for h in act.headings:
        n = (q[0] + act.step * math.cos(h), q[1] + act.step * math.sin(h))
        if free(q, n):
            return n, h
    return None


def control_step(ctrl: Controller, q, heading: float, reading: Reading, free):
    """One control step: the controller's proposal, or its fallback when every proposed
    heading is blocked.  Returns (new position, heading), or None if nothing is free;
    raises :class:`ControllerFailure` when the controller gives up."""
    moved = _move(ctrl.act(q, heading, reading), q, free)
    if moved is None:
        alt = ctrl.blocked(q, heading, reading)
        moved = _move(alt, q, free) if alt is not None else None
    return moved


class ProgressMonitor:
    """Detects a robot that stops approaching the goal (trap, local minimum, cycling).

    Fails when the best distance to the goal has not improved by ``min_gain`` within
    ``window`` steps.
    """

    def __init__(self, goal, window: int, min_gain: float):
        self.goal = goal
        self.window = window
        self.min_gain = min_gain
        self.best = math.inf
        self.since = 0

    def update(self, q) -> bool:
        """True while progressing; False once the window passed without progress."""
        d = math.dist(q, self.goal)
        if d < self.best - self.min_gain:
            self.best = d
            self.since = 0
        else:
            self.since += 1
        return self.since < self.window


def problem_inputs(problem):
    """(obstacles, robot_radius, sensor) of a :class:`potplan.problem.Problem`.

    The sensor sees the static obstacles, the workspace's boundary (the arena's walls:
    the robot cannot leave the workspace, so the boundary is an obstacle to it) and the
    moving obstacles through ``problem.moving_at`` (the simulated world its rays are
    cast in).  Without a problem (a bare OMPL problem) rays are cast with the validity
    checker instead.
    """
    if problem is None:
        return None, 0.2, None
    (x0, y0), (x1, y1) = problem.bounds[0][:2], problem.bounds[1][:2]
    arena = np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], dtype=float)
    static = problem.obstacles + (arena,)
    return (static, problem.moving_at), problem.robot_radius, problem.sensor
