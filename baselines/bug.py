"""Hit-and-leave (bug) planners: Bug1 and Bug2 (Lumelsky & Stepanov 1987), and the
sensor-limited variant the paper criticises (Gupta & Jaiswal 2013, 3.1 and 6.1.4).

V. Lumelsky and A. Stepanov, "Path-planning strategies for a point mobile automaton
moving amidst unknown obstacles of arbitrary shape", Algorithmica 2, 1987.

All three alternate two behaviours:

- *motion to goal*: move straight toward the goal (Bug2 and the paper's variant: along
  the m-line from the start to the goal) until the range sensor reports an obstacle
  within the following distance ahead; that position is the hit point H;
- *boundary following*: keep the obstacle at ``robot radius + clearance`` on one side
  with a wall-following controller on the sensor readings (the heading is the tangent
  to the nearest echo, corrected toward or away from it by the distance error).

They differ in where they leave the boundary:

- **Bug2** leaves at a point L on the m-line that is closer to the goal than H, when the
  way toward the goal is free; if the robot comes back to H without such a point the
  goal is unreachable (failure).
- **Bug1** circumnavigates the whole obstacle back to H, remembering the boundary point
  closest to the goal, follows the boundary to that point again and leaves there; if
  the way toward the goal is blocked there, the goal is unreachable.
- **the paper's variant** (6.1.4) turns in a random direction at H and places the
  leave point on the far side of the obstacle along the m-line "as far as the sensor
  can see": it accepts only an m-line crossing within ``sensor max_range`` of H.  An
  obstacle thicker than the sensor range has its far side beyond that, so no leave point
  is found and the robot circles (the "vicious circle" of paper 3.1); coming back to H
  is detected and reported as a failure instead of running forever.

Deviation: the robot leaves from where it crosses the m-line (within one step of it)
rather than from the exact crossing point, since it moves in discrete steps.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from potplan.problem import FailureCode

from .reactive import (
    Act,
    Controller,
    ControllerFailure,
    DriveConfig,
    ReactivePlanner,
    angle_to,
    wrap,
)


@dataclass(frozen=True)
class BugConfig(DriveConfig):
    """Bug parameters (plus :class:`~baselines.reactive.DriveConfig`).

    variant : "bug2", "bug1", "sensor" (the paper's sensor-limited hit-and-leave) or
        "wall" (wall following, :class:`WallFollowController`).
    clearance : distance kept between the robot's circumscribed circle and the boundary.
    turn : "left" or "right" at a hit point (Bug1/Bug2); the paper's variant chooses at
        random from ``seed``.
    max_boundary_length : give up after following one obstacle this far (m), a guard
        behind the hit-point-revisited test.
    """

    variant: str = "bug2"
    clearance: float = 0.1
    turn: str = "left"
    max_boundary_length: float = 400.0

    def __post_init__(self):
        super().__post_init__()
        if self.variant not in ("bug1", "bug2", "sensor", "wall"):
            raise ValueError(f"variant must be bug1, bug2, sensor or wall, got "
                             f"{self.variant!r}")
        if self.turn not in ("left", "right"):
            raise ValueError(f"turn must be left or right, got {self.turn!r}")
        if not self.clearance > 0:
            raise ValueError("clearance must be > 0")


class BugController(Controller):
    """Motion to goal / boundary following with the variant's leave rule."""

    def __init__(self, start, goal, config: BugConfig, rng, robot_radius, sensor):
        super().__init__(start, goal, config, rng, robot_radius, sensor)
        self.d_follow = robot_radius + config.clearance
        self.mode = "to_goal"
        self.hit = None
        self.side = 1
        self.travelled = 0.0
        self.left_hit = False
        self.prev = tuple(start)
        self.best = None  # Bug1: closest boundary point to the goal
        self.returning = False
        self.counters = {"hits": 0}
        self._mline = (goal[0] - start[0], goal[1] - start[1])
        self._mlen = math.hypot(*self._mline)

    # -- geometry helpers -------------------------------------------------------------------
    def mline_side(self, q) -> float:
        if self._mlen == 0:
            return 0.0
        ux, uy = self._mline
        return (ux * (q[1] - self.start[1]) - uy * (q[0] - self.start[0])) / self._mlen

    def crossed_mline(self, q) -> bool:
        a, b = self.mline_side(self.prev), self.mline_side(q)
        return (a == 0 or b == 0 or (a > 0) != (b > 0)) and abs(b) <= self.config.step

    def goal_way_free(self, q, reading) -> bool:
        d = reading.range_towards(angle_to(q, self.goal), math.radians(50))
        return d > self.d_follow + self.config.step or d >= math.dist(q, self.goal)

    # -- behaviours ---------------------------------------------------------------------------
    def act(self, q, heading, reading) -> Act:
        step = self.config.step
        if self.mode == "to_goal":
            if self.goal_way_free(q, reading):
                self.prev = q
                return Act([angle_to(q, self.goal)], min(step, math.dist(q, self.goal)))
            self.start_following(q)
        else:
            self.travelled += math.dist(self.prev, q)
            if self.should_leave(q, reading):
                self.mode = "to_goal"
                self.prev = q
                return Act([angle_to(q, self.goal)], step)
            self.check_loop(q)
        self.prev = q
        return self.follow(q, heading, reading)

    def blocked(self, q, heading, reading):
        if self.mode == "to_goal":  # the body touched before the sensor warned: a hit
            self.start_following(q)
            return self.follow(q, heading, reading)
        return None

    def start_following(self, q) -> None:
        self.counters["hits"] += 1
        self.mode = "follow"
        self.hit = q
        self.travelled = 0.0
        self.left_hit = False
        self.returning = False
        self.best = (math.dist(q, self.goal), q)
        if self.config.variant == "sensor":
            self.side = 1 if self.rng.random() < 0.5 else -1
        else:
            self.side = 1 if self.config.turn == "left" else -1

    def follow(self, q, heading, reading) -> Act:
        """Wall following: tangent to the nearest echo, corrected by the distance error."""
        step = self.config.step
        s = self.side
        theta_c, r_c = reading.nearest()
        if r_c >= reading.max_range:  # lost the wall: turn back toward it
            base = heading - s * math.radians(30)
        else:
            err = r_c - self.d_follow
            phi = math.asin(max(-0.7, min(0.7, 0.5 * err / step)))
            base = theta_c + s * math.pi / 2 - s * phi
        # if blocked, rotate away from the obstacle side in 15 degree increments
        return Act([wrap(base + s * math.radians(15 * k)) for k in range(24)], step)

    # -- leave and failure rules ------------------------------------------------------------------
    def should_leave(self, q, reading) -> bool:
        v = self.config.variant
        if v == "bug1":
            return self.bug1_leave(q, reading)
        if not self.crossed_mline(q) or not self.left_hit:
            return False
        closer = math.dist(q, self.goal) < math.dist(self.hit, self.goal) - self.config.step
        if not (closer and self.goal_way_free(q, reading)):
            return False
        if v == "sensor":
            # the leave point lies on the m-line as far beyond H as the sensor sees
            return math.dist(q, self.hit) <= self.sensor.max_range + self.config.step
        return True

    def bug1_leave(self, q, reading) -> bool:
        d = math.dist(q, self.goal)
        if not self.returning:
            if d < self.best[0]:
                self.best = (d, q)
            return False
        if math.dist(q, self.best[1]) <= 2 * self.config.step:
            if self.goal_way_free(q, reading):
                return True
            raise ControllerFailure("Bug1: the way toward the goal is blocked at the boundary "
                                    "point closest to it; the goal is unreachable",
                                    FailureCode.GOAL_UNREACHABLE)
        return False

    def back_at_hit(self, q, what: str = "obstacle") -> bool:
        """Whether the robot, having left the hit point, is back at it; a failure once it
        followed one ``what`` for ``max_boundary_length``."""
        away = math.dist(q, self.hit)
        tol = max(3 * self.config.step, 0.5 * self.d_follow)
        if away > 2 * tol:
            self.left_hit = True
        if self.travelled > self.config.max_boundary_length:
            raise ControllerFailure(f"followed one {what} for {self.travelled:.1f} m "
                                    "without leaving it")
        return self.left_hit and away <= tol

    def check_loop(self, q) -> None:
        if self.back_at_hit(q):
            v = self.config.variant
            if v == "bug1" and not self.returning:
                self.returning = True  # circumnavigated: now go to the closest point
                self.left_hit = False
                return
            if v == "bug1":
                raise ControllerFailure("Bug1: went around the obstacle twice without "
                                        "reaching its closest point again", FailureCode.TRAPPED)
            if v == "sensor":
                raise ControllerFailure(
                    "back at the hit point without a leave point: the obstacle is thicker "
                    f"than the {self.sensor.max_range:g} m sensor range (paper 3.1)",
                    FailureCode.THICKER_THAN_SENSOR_RANGE)
            raise ControllerFailure("Bug2: back at the hit point without a leave point on "
                                    "the m-line; the goal is unreachable",
                                    FailureCode.GOAL_UNREACHABLE)


class BugPlanner(ReactivePlanner):
    """Bug1 / Bug2 (Lumelsky & Stepanov 1987), the paper's sensor-limited variant
    (Gupta & Jaiswal 2013, 6.1.4) and wall following as an OMPL planner: the config's
    ``variant`` picks the controller.  See the module docstring."""

    def make_controller(self, start, goal, rng) -> Controller:
        cls = WallFollowController if self.config.variant == "wall" else BugController
        return cls(start, goal, self.config, rng, self.robot_radius, self.sensor_config)


class WallFollowController(BugController):
    """Wall following (the paper's [3-5] as its Section 2 describes them): the robot
    first moves to the nearest wall (the nearest echo; straight for the goal when it
    senses none), then follows it with the bug planners' boundary follower
    (:meth:`BugController.follow`, the same controller) until the course to the goal is
    free again and it is closer to the goal than where it met this wall; then it heads
    for the goal, and an obstacle in its way is a new wall to follow.  Coming back to
    where it met a wall without leaving it is a failure (trapped), as is following one
    wall for ``max_boundary_length``.

    Deviation: the papers [3-5] are not in our library; the rule above is the paper's
    description of them.  "Closer than where it met the wall" is ours: without it the
    robot leaves the wall at once whenever the goal lies away from the wall and
    returns to it forever.
    """

    def __init__(self, start, goal, config: BugConfig, rng, robot_radius, sensor):
        super().__init__(start, goal, config, rng, robot_radius, sensor)
        self.mode = "to_wall"
        self.counters = {"hits": 0, "walls": 0}

    def act(self, q, heading, reading) -> Act:
        if self.mode == "to_wall":
            theta, r = reading.nearest()
            if r >= reading.max_range:  # no wall in sight: the course to the goal
                self.mode = "to_goal"
            elif r > self.d_follow + self.config.step:
                self.prev = q
                return Act([theta], min(self.config.step, r - self.d_follow))
            else:
                self.start_following(q)
                self.counters["walls"] += 1
                self.prev = q
                return self.follow(q, heading, reading)
        return super().act(q, heading, reading)

    def should_leave(self, q, reading) -> bool:
        closer = math.dist(q, self.goal) < math.dist(self.hit, self.goal) - self.config.step
        return self.left_hit and closer and self.goal_way_free(q, reading)

    def check_loop(self, q) -> None:
        if self.back_at_hit(q, "wall"):
            raise ControllerFailure("wall following: back where it met the wall without the "
                                    "course to the goal coming free", FailureCode.TRAPPED)

