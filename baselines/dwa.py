"""The Dynamic Window Approach (Fox, Burgard & Thrun, "The Dynamic Window Approach to
Collision Avoidance", IEEE Robotics & Automation Magazine 4(1), 1997), for the suite's
holonomic, translating robot: the local planner most navigation stacks ship, here the
real-time anchor for the dynamic scenes.

The paper's steps, for a robot that translates in the plane (velocity ``(vx, vy)``
instead of the paper's ``(v, omega)`` of a synchro-drive; its trajectories are then
straight lines instead of circular arcs):

1. Search space (Sec. 2): velocities ``v`` with ``|v| <= v_max`` sampled on a grid.
2. Admissible velocities (Sec. 2.2): ``v`` is admissible when the robot can stop before
   the nearest obstacle on its trajectory: ``|v| <= sqrt(2 * dist(v) * a_max)``.
3. Dynamic window (Sec. 2.3): velocities reachable within one control period from the
   current one, ``|v - v_now| <= a_max * dt`` (a disc of velocity changes, the execution
   loop's robot model, :mod:`benchmarks.harness.motion`), the hardest braking always
   among them.
4. Objective (Sec. 3): ``G(v) = alpha * heading(v) + beta * dist(v) + gamma * velocity(v)
   + delta * path(v)`` with each term normalised to [0, 1] over the candidates:
   ``heading`` = 1 - (angle between ``v`` and the direction to the local goal) / pi;
   ``dist`` = clearance along the trajectory over ``horizon_s`` (capped at
   ``clearance_cap``); ``velocity`` = |v| / v_max; ``path`` = 1 - (distance of the
   trajectory's end to the global plan, capped at ``clearance_cap``) / ``clearance_cap``.
   The best admissible velocity is driven for one period.

The global plan (as navigation stacks run DWA; ``follow_plan``): a shortest path on an
occupancy grid of the static map (:mod:`baselines.dwa_global`, NavFn's Dijkstra), with
the local goal the point 1 m along it from the point nearest the robot -- the heading
term steers for it and the ``path`` term keeps the trajectory on the plan (ROS DWB's
path-following critics, GoalAlign/PathDist; Marder-Eppstein et al., ICRA 2010).  Without
a plan (``follow_plan: false``, a bare OMPL problem, a goal the grid cannot reach) the
heading is to the goal itself and ``delta`` is unused: Fox et al.'s method as written.

Deviations, stated: the trajectory is forward-simulated over ``horizon_s`` (the paper
uses the arc up to the first obstacle), or until it has come as far as the goal is (the
robot stops there), its clearance to the static map measured along
the whole straight segment, to moving obstacles at every control period of it; obstacles
that move are predicted at constant velocity (the perception model's velocity, else
estimated from successive observations, as potplan's local map does); the paper's
smoothing of G over the velocity space is not applied; near the goal the speed is capped so
the robot does not overshoot it; when no velocity is admissible (something will reach the
robot even if it stops) it backs off along the velocity of the window that stays clear
longest (:meth:`DwaController.back_off`, ours) instead of freezing.

Obstacles: the static map (the task's ``Problem``: a map-based local planner, like a
navigation stack's costmap), the workspace's boundary (the reference point must stay in
the workspace box, as costmaps mark their bounds lethal: a trajectory that leaves it is
inadmissible) and, in the execution loop, the moving obstacles the perception model
reports.  On a bare OMPL problem (no ``Problem``) the clearance term is
1 for every velocity whose trajectory OMPL's motion validator accepts and the velocity is
inadmissible otherwise.

OMPL contract: ``solve(ptc)`` drives from the start, checks ``ptc`` before every cycle
(TIMEOUT), returns EXACT_SOLUTION with the driven trajectory when the goal is reached and
APPROXIMATE_SOLUTION with the reason in ``last_reason`` when it stops making progress
(a local minimum, in front of a wall across the way); every driven step passes OMPL's
motion validator.  Nothing is cached between solves.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
import shapely
import shapely.affinity
from ompl import base as ob

from potplan.localmap.ours.predict import MotionPredictor
from potplan.problem import FailureCode

from .dwa_global import distance_to_plan, grid_plan, local_goal, nearest_on, remaining
from .reactive import DriveBudget, report_drive


@dataclass(frozen=True)
class DwaConfig:
    """Parameters of :class:`DwaPlanner` (the paper's weights are for its robot; these
    were set on the ``basic`` scenes).

    v_max : speed limit (m/s).  a_max : acceleration limit (m/s^2) (in the execution
    loop both are the loop's robot model's).
    dt : control period (s).  horizon_s : forward simulation of each velocity (s).
    samples : velocity samples per axis of the dynamic window.
    alpha, beta, gamma, delta : weights of heading, clearance, velocity and distance to
    the global plan (delta is ours, not tuned: with the heading to the local goal it
    plays DWB's PathDist against GoalAlign, whose default weights are 32 and 24).
    follow_plan : steer along a global plan of the static map.
    clearance_cap : clearance counted at most (m).
    goal_tolerance : within this distance the robot drives onto the goal if free.
    max_steps : control cycles before giving up.  stall_window : cycles without 0.05 m of
    progress toward the goal before declaring a local minimum.
    """

    v_max: float = 1.0
    a_max: float = 2.5
    dt: float = 0.1
    horizon_s: float = 1.5
    samples: int = 9
    alpha: float = 1.0
    beta: float = 0.6
    gamma: float = 0.3
    delta: float = 0.5
    follow_plan: bool = True
    clearance_cap: float = 1.0
    goal_tolerance: float = 0.15
    max_steps: int = 3000
    stall_window: int = 60

    def __post_init__(self):
        if min(self.v_max, self.a_max, self.dt, self.horizon_s, self.clearance_cap) <= 0:
            raise ValueError("v_max, a_max, dt, horizon_s and clearance_cap must be > 0")
        if self.samples < 3 or self.max_steps < 1 or self.stall_window < 1:
            raise ValueError("samples must be >= 3, max_steps and stall_window >= 1")


@functools.lru_cache(maxsize=16)
def _disc_samples(reach: float, samples: int) -> np.ndarray:
    """The velocity changes of the window: a ``samples`` x ``samples`` grid over the
    square of side ``2 reach``, those within the disc of radius ``reach``."""
    axis = np.linspace(-reach, reach, samples)
    step = np.stack(np.meshgrid(axis, axis), -1).reshape(-1, 2)
    out = step[np.linalg.norm(step, axis=1) <= reach * (1 + 1e-9)]
    out.setflags(write=False)
    return out


class DwaController:
    """One drive: the current velocity, the static map, a motion predictor."""

    def __init__(self, config: DwaConfig, start, goal, static_polygons, robot_radius: float,
                 free_motion=None, bounds=None):
        self.config = config
        # the reference point's box (lo, hi), or None (a bare OMPL problem: its validator)
        self.bounds = None if bounds is None else tuple(np.asarray(b, float)[:2]
                                                        for b in bounds)
        self.goal = np.asarray(goal[:2], dtype=float)
        self.v = np.zeros(2)
        self.radius = float(robot_radius)
        polys = [shapely.Polygon(p) for p in static_polygons]
        self.static = shapely.union_all(polys) if polys else None
        # the static map's pieces in a tree: a cycle measures only those within reach
        self.pieces = np.asarray(polys, dtype=object)
        self.tree = shapely.STRtree(self.pieces) if polys else None
        self.free_motion = free_motion
        self.predictor = MotionPredictor(0.0)
        self.plan = None
        self._near = None
        if config.follow_plan and self.bounds is not None:
            self.plan = grid_plan(self.static, self.radius, *self.bounds, start, goal)
        self.best = self.to_go(np.asarray(start[:2], dtype=float))
        self.since = 0

    def to_go(self, q) -> float:
        """What is left of the way: along the global plan if there is one."""
        if self.plan is None:
            return float(np.linalg.norm(self.goal - q))
        return remaining(self.plan, q, self.on_plan(q))

    def target(self, q) -> np.ndarray:
        """Where the heading term steers: the plan's local goal, else the goal."""
        return self.goal if self.plan is None else local_goal(self.plan, q, at=self.on_plan(q))

    def on_plan(self, q) -> tuple:
        """The point of the plan nearest ``q`` (segment index, point), kept for the
        cycle: the heading, path and progress terms all ask for it."""
        key = (float(q[0]), float(q[1]))
        if self._near is None or self._near[0] != key:
            self._near = (key, nearest_on(self.plan, q))
        return self._near[1]

    # -- step 1 and 3: the candidates -------------------------------------------------------
    def window(self, q) -> np.ndarray:
        """Velocities of the dynamic window inside the speed limit (Sec. 2.3)."""
        c = self.config
        reach = c.a_max * c.dt
        step = _disc_samples(reach, c.samples)
        now = float(np.linalg.norm(self.v))
        brake = self.v * (1 - min(1.0, reach / now)) if now > 0 else np.zeros(2)
        cand = np.vstack([self.v[None, :] + step, brake[None, :]])  # braking always
        speed = np.linalg.norm(cand, axis=1)
        limit = min(c.v_max, float(np.linalg.norm(self.goal - q)) / c.dt)
        too_fast = speed > limit
        cand[too_fast] *= (limit / speed[too_fast])[:, None]
        inside = np.linalg.norm(cand - self.v, axis=1) <= reach * (1 + 1e-9) + 1e-12
        inside[-1] = True
        return np.unique(np.round(cand[inside], 9), axis=0)

    # -- step 2 and 4: clearance, admissibility, objective ---------------------------------
    def clearance(self, q, cand, observed, per_step: bool = False) -> np.ndarray:
        """Least clearance along each candidate's trajectory over the horizon (Sec. 3)
        (with ``per_step``: at each control period of it, shape (candidates, steps)):
        to the static map, the distance of the whole straight trajectory (a holonomic
        robot's is a segment; GEOS); to each observed obstacle, at every control period
        of the horizon, where it is predicted to be."""
        c = self.config
        steps = max(1, int(round(c.horizon_s / c.dt)))
        times = c.dt * np.arange(1, steps + 1)
        driven = np.minimum(times[None, :], self.driven(q, cand)[:, None])  # (n, k)
        pts = q[None, None, :] + cand[:, None, :] * driven[:, :, None]  # (n, k, 2)
        dist = np.full(pts.shape[:2], c.clearance_cap + self.radius)
        if self.static is not None:
            ends = np.stack([np.broadcast_to(q, cand.shape), pts[:, -1]], axis=1)
            moved = np.linalg.norm(cand, axis=1) > 0
            paths = np.empty(len(cand), dtype=object)
            paths[moved] = shapely.linestrings(ends[moved])
            paths[~moved] = shapely.points(ends[~moved, 0])
            dist = np.minimum(dist, self._static_distance(paths)[:, None])
        if self.bounds is not None:  # the reference point's room to the workspace's edge
            lo, hi = self.bounds
            margin = np.minimum(pts - lo, hi - pts).min(axis=2)  # (n, k), < 0 outside
            dist = np.minimum(dist, margin + self.radius)
        for o, vel in observed:
            moved = [shapely.affinity.translate(o, *(vel * tk)) for tk in times]
            dist = np.minimum(dist, shapely.distance(np.asarray(moved)[None, :],
                                                      shapely.points(pts)))
        if self.free_motion is not None:  # a bare OMPL problem: its motion validator
            ok = np.array([self.free_motion(q, p[-1]) for p in pts])
            dist = np.where(ok[:, None], dist, 0.0)
        if per_step:
            return np.clip(dist - self.radius, 0.0, c.clearance_cap)
        return np.clip(dist.min(axis=1) - self.radius, 0.0, c.clearance_cap)

    def driven(self, q, cand) -> np.ndarray:
        """How long each candidate's trajectory is driven: the horizon, or until it has
        come as far as the goal is (the robot stops there: what lies beyond the goal
        does not make a velocity toward it worse)."""
        speed = np.linalg.norm(cand, axis=1)
        reach = float(np.linalg.norm(self.goal - q))
        stop = np.where(speed > 1e-12, reach / np.maximum(speed, 1e-12), np.inf)
        return np.minimum(stop, self.config.horizon_s)

    def _static_distance(self, paths) -> np.ndarray:
        """Each trajectory's distance to the static map, exact up to the cap (pieces
        farther than ``clearance_cap + radius`` are not measured: the clearance is
        capped there anyway)."""
        far = self.config.clearance_cap + self.radius
        out = np.full(len(paths), np.inf)
        which, piece = self.tree.query(paths, predicate="dwithin", distance=far)
        if len(which):
            d = shapely.distance(paths[which], self.pieces[piece])
            np.minimum.at(out, which, d)
        return out

    def choose(self, q, observed) -> list[np.ndarray]:
        """Admissible velocities of the window, best first by the objective G."""
        c = self.config
        cand = self.window(q)
        clear = self.clearance(q, cand, observed)
        speed = np.linalg.norm(cand, axis=1)
        admissible = (speed <= np.sqrt(2 * clear * c.a_max) + 1e-9) & (clear > 0)
        to_goal = self.target(q) - q
        ang = np.arccos(np.clip(cand @ to_goal / np.maximum(speed * np.linalg.norm(to_goal),
                                                            1e-12), -1, 1))
        heading = np.where(speed > 1e-9, 1.0 - ang / math.pi, 0.0)
        terms = [heading, clear / c.clearance_cap, speed / c.v_max]
        weights = [c.alpha, c.beta, c.gamma]
        if self.plan is not None:  # DWB's PathDist: the trajectory's end near the plan
            off = distance_to_plan(self.plan, q + cand * self.driven(q, cand)[:, None],
                                   self.on_plan(q), c.v_max * c.horizon_s + c.clearance_cap)
            terms.append(1.0 - np.minimum(off, c.clearance_cap) / c.clearance_cap)
            weights.append(c.delta)
        score = sum(w * t / max(float(t[admissible].max()) if admissible.any() else 1.0, 1e-12)
                    for w, t in zip(weights, terms))
        order = [k for k in np.argsort(-score) if admissible[k]]
        if not order:  # nothing admissible, not even stopping: back off instead of freezing
            return self.back_off(q, cand, observed)
        return [cand[k] for k in order]

    def back_off(self, q, cand, observed) -> list[np.ndarray]:
        """Ours (after the back-up recovery of navigation stacks, e.g. Nav2's BackUp):
        when no velocity is admissible (an obstacle will reach the robot even if it
        stops), the window's velocities ordered by how long their trajectory stays clear
        of every obstacle, then by the clearance left at its end; none clear even at the
        first step: stopping only."""
        per = self.clearance(q, cand, observed, per_step=True)  # (candidates, steps)
        touching = per <= 0
        clear_for = np.where(touching.any(axis=1), touching.argmax(axis=1), per.shape[1])
        if not clear_for.any():
            return []
        order = np.lexsort((-per[:, -1], -clear_for))
        return [cand[k] for k in order if clear_for[k] > 0]

    def observe(self, observations, t: float):
        """(polygon, velocity) of each observed obstacle, moving ones predicted."""
        out = []
        for o in self.predictor.associate(observations, t):
            poly = np.asarray(o.polygon, dtype=float)[:, :2]
            v = self.predictor.velocity(o.ident, poly.mean(axis=0), t, o.velocity)
            out.append((shapely.Polygon(poly), np.asarray(v, dtype=float)[:2]))
        return out

    def progressing(self, q) -> bool:
        d = self.to_go(q)
        if d < self.best - 0.05:
            self.best, self.since = d, 0
        else:
            self.since += 1
        return self.since < self.config.stall_window

    def drive(self, q, observations, t: float, free=None) -> tuple:
        """One control cycle from ``q``: the position after driving the best admissible
        velocity (``free(a, b)``, if given, must accept the step), or ``q`` to stop."""
        q = np.asarray(q[:2], dtype=float)
        for v in self.choose(q, self.observe(observations, t)):
            nxt = q + v * self.config.dt
            if free is None or free(tuple(q), tuple(nxt)):
                self.v = v
                return tuple(nxt)
        self.v = np.zeros(2)
        return tuple(q)


class DwaPlanner(ob.Planner):
    """The Dynamic Window Approach (Fox, Burgard & Thrun 1997) as an OMPL planner.

    See the module docstring for the method, its deviations and the OMPL contract.
    """

    def __init__(self, si, config: DwaConfig | None = None, problem=None, name="DWA"):
        super().__init__(si, name)
        self.config = config if config is not None else DwaConfig()
        self.problem = problem
        self.trajectory: list = []
        self.last_reason = ""
        self.last_reason_code = FailureCode.NONE
        self.counters: dict[str, int] = {}
        self.compute_limit_s = math.inf

    def set_compute_limit(self, seconds: float) -> None:
        """Bound the controller's own compute (see :class:`baselines.reactive.DriveBudget`)."""
        self.compute_limit_s = float(seconds)

    def controller(self, start, goal, free_motion=None) -> DwaController:
        p = self.problem
        if p is None:
            return DwaController(self.config, start, goal, [], 0.0, free_motion)
        g = p.geometry
        return DwaController(self.config, start, goal, p.obstacles, p.robot_radius,
                             bounds=(g.lo, g.hi))

    def solve(self, ptc):
        si = self.getSpaceInformation()
        pis = self.getPlannerInputStates()
        pis.restart()
        s, g = pis.nextStart(), pis.nextGoal(ptc)
        if si.getStateDimension() != 2:
            self.last_reason = "DWA drives a planar robot (R^2 only)"
            self.last_reason_code = FailureCode.INVALID_INPUT
            return ob.PlannerStatus(ob.PlannerStatus.ABORT)
        if s is None or g is None:
            code = FailureCode.INVALID_START if s is None else FailureCode.INVALID_GOAL
            self.last_reason, self.last_reason_code = "no valid start or goal state", code
            return ob.PlannerStatus(ob.PlannerStatus.INVALID_START if s is None
                                    else ob.PlannerStatus.INVALID_GOAL)
        start, goal = (float(s[0]), float(s[1])), (float(g[0]), float(g[1]))
        budget = DriveBudget(self.compute_limit_s)
        free = budget.motion_check(si)  # the simulator's motion check: the world's time

        ctrl = self.controller(start, goal, free if self.problem is None else None)
        q, traj, status = start, [start], None
        self.last_reason, self.last_reason_code = "", FailureCode.NONE
        steps = 0
        while steps < self.config.max_steps:
            steps += 1
            stop = budget.stop(ptc)
            if stop is not None:
                status, (self.last_reason, self.last_reason_code) = ob.PlannerStatus.TIMEOUT, stop
                break
            if math.dist(q, goal) <= self.config.goal_tolerance and free(q, goal):
                traj.append(goal)
                status = ob.PlannerStatus.EXACT_SOLUTION
                break
            nxt = ctrl.drive(q, [], 0.0, free)
            if nxt != q:
                traj.append(nxt)
            q = nxt
            if not ctrl.progressing(np.asarray(q)):
                status = ob.PlannerStatus.ABORT
                self.last_reason = (f"local minimum: no progress toward the goal in "
                                    f"{self.config.stall_window} cycles")
                self.last_reason_code = FailureCode.LOCAL_MINIMUM
                break
        if status is None:
            status, self.last_reason = ob.PlannerStatus.ABORT, "out of steps"
            self.last_reason_code = FailureCode.OUT_OF_STEPS
        self.trajectory = traj
        self.counters = {"steps": steps, **budget.counters()}
        return report_drive(self, si, status, traj, goal)


def make_dwa(si, problem, config: DwaConfig):
    return DwaPlanner(si, config, problem)
