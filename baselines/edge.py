"""Edge detection with ultrasonic sensors (the paper's [6, 7]; Borenstein & Koren 1988).

J. Borenstein and Y. Koren, "Obstacle avoidance with ultrasonic sensors", IEEE Journal
of Robotics and Automation 4(2), 1988; the paper (Gupta & Jaiswal 2013, Section 2 and
3.2) describes the family: "the robot takes into consideration the vertical edges of
the obstacle ... and tries to move along that boundary", with the drawbacks that "the
robot [must] stop in front of the obstacle for some accurate measurements" and that "a
lot of sensor accuracy is needed".

The method as implemented, step by step:

1. *Go*: head for the goal while the sector ahead (``sector_deg`` around the goal
   direction) shows no echo within ``detect_range``.
2. *Stop and scan*: an obstacle ahead stops the robot, which takes ``scans`` full sonar
   scans where it stands (``scan_s`` seconds each, counted as stopped time) and keeps,
   per beam, the median of its readings (the accurate measurement the method needs).
3. *Find the edges*: the beams whose echoes are joined to the beam nearest the goal
   direction (neighbouring ranges differing by less than ``jump``) are the obstacle;
   its two outermost beams are its left and right edges (a range discontinuity, or the
   end of the echoes).
4. *Pass the nearer edge*: of the two, the edge needing the smaller turn from the goal
   direction (ties: the closer one); the robot heads for a point beyond it, offset
   sideways by the robot's radius plus ``safety``, and drives there; then goes on (1).
   Once it chose a side of an obstacle it keeps passing on that side until the way to
   the goal is free again (else it swings between the two ends of a long wall, whose
   nearer end changes as it moves).

No edge (echoes all around) is a failure (trapped); a robot that stops approaching the
goal for ``stall_window`` steps fails as trapped.  The robot acts on its readings:
run with an unguarded sensor (``SensorConfig.guard`` False), a misreading that hides an
edge or an obstacle becomes a collision, which is the paper's point in 3.2.

Deviations: B&K 1988 steer with a certainty grid after the stop (later their VFF);
here the robot drives straight to the offset point, the edge method as the paper
describes it.  Stopped time is simulated (``scan_s`` per scan) and added to the run's
travel time by the harness.  Counters: ``stops``, ``stopped_s``, ``edges_found``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from potplan.problem import FailureCode

from .reactive import (
    Act,
    Controller,
    ControllerFailure,
    DriveConfig,
    ProgressMonitor,
    ReactivePlanner,
    angle_to,
    wrap,
)


@dataclass(frozen=True)
class EdgeConfig(DriveConfig):
    """Edge-detection parameters (plus :class:`~baselines.reactive.DriveConfig`).

    detect_range : an echo this near (m) in the sector ahead stops the robot.
    sector_deg : full width of that sector around the goal direction.
    scans : full scans taken at each stop (their per-beam median is used).
    scan_s : simulated seconds one full scan takes (a ring of sonars firing in turn).
    jump : a range difference (m) between neighbouring beams that separates obstacles.
    safety : sideways offset (m) beyond the robot's radius when passing an edge.
    stall_window : steps without progress toward the goal before failing.
    """

    detect_range: float = 0.8
    sector_deg: float = 60.0
    scans: int = 3
    scan_s: float = 0.5
    jump: float = 0.5
    safety: float = 0.15
    stall_window: int = 600

    def __post_init__(self):
        super().__post_init__()
        if min(self.detect_range, self.sector_deg, self.jump, self.safety) <= 0:
            raise ValueError("detect_range, sector_deg, jump and safety must be > 0")
        if self.scans < 1 or self.scan_s < 0:
            raise ValueError("scans must be >= 1 and scan_s >= 0")


class EdgeController(Controller):
    """Go / stop and scan / pass the nearer edge (module docstring)."""

    def __init__(self, start, goal, config: EdgeConfig, rng, robot_radius, sensor):
        super().__init__(start, goal, config, rng, robot_radius, sensor)
        self.monitor = ProgressMonitor(goal, config.stall_window, config.step / 2)
        self.target = None  # the point beyond an edge being driven to
        self.scan = []  # readings of the current stop
        self.side = None  # the side chosen for the obstacle in the way (1 left, -1 right)
        self.counters = {"stops": 0, "stopped_s": 0.0, "edges_found": 0}

    def act(self, q, heading, reading) -> Act:
        cfg = self.config
        if not self.monitor.update(q):
            raise ControllerFailure(f"trapped: no progress toward the goal in "
                                    f"{cfg.stall_window} steps (edge detection)")
        if self.target is not None:
            if math.dist(q, self.target) > cfg.step:
                return Act(self._fan(angle_to(q, self.target)), cfg.step)
            self.target = None
        to_goal = angle_to(q, self.goal)
        ahead = reading.range_towards(to_goal, math.radians(cfg.sector_deg) / 2)
        if ahead > cfg.detect_range or ahead >= math.dist(q, self.goal):
            self.scan, self.side = [], None
            return Act(self._fan(to_goal), min(cfg.step, math.dist(q, self.goal)))
        return self._stop_and_scan(q, reading, to_goal)

    def blocked(self, q, heading, reading):
        """Every fanned heading blocked: stop here and scan again."""
        self.target = None
        return self._stop_and_scan(q, reading, angle_to(q, self.goal))

    def _fan(self, h: float) -> list[float]:
        """The heading, then small deviations either side (the robot's steering slack)."""
        return [h] + [wrap(h + s * math.radians(10 * k)) for k in (1, 2) for s in (1, -1)]

    def _stop_and_scan(self, q, reading, to_goal: float) -> Act:
        cfg = self.config
        if not self.scan:
            self.counters["stops"] += 1
        self.scan.append(reading)
        self.counters["stopped_s"] += cfg.scan_s
        if len(self.scan) < cfg.scans:  # stand still: the step length is zero
            return Act([to_goal], 0.0)
        ranges = np.median(np.stack([r.ranges for r in self.scan]), axis=0)
        angles, max_range = self.scan[-1].angles, self.scan[-1].max_range
        self.scan = []
        edges = find_edges(angles, ranges, max_range, to_goal, cfg.jump)
        if edges is None:
            raise ControllerFailure("edge detection: echoes all around, no edge to pass",
                                    FailureCode.TRAPPED)
        self.counters["edges_found"] += 1
        self.target = self._beyond(q, edges, to_goal)
        return Act(self._fan(angle_to(q, self.target)), cfg.step)

    def _beyond(self, q, edges, to_goal: float):
        """The point past the nearer edge, offset sideways away from the obstacle."""
        clear = self.robot_radius + self.config.safety
        best = None
        for (a, r), side in zip(edges, (1, -1)):  # left edge: pass it on its left
            if self.side is not None and side != self.side:
                continue
            d = max(r, clear * 1.01)
            h = wrap(a + side * math.asin(min(1.0, clear / d)))
            key = (abs(wrap(h - to_goal)), r)
            if best is None or key < best[0]:
                best = (key, h, d, side)
        _, h, d, self.side = best
        reach = math.hypot(d, clear) + clear
        return (q[0] + reach * math.cos(h), q[1] + reach * math.sin(h))


def find_edges(angles: np.ndarray, ranges: np.ndarray, max_range: float, towards: float,
               jump: float):
    """The obstacle's two edges seen from the robot: ((angle, range) of its left edge,
    (angle, range) of its right edge), or None when its echoes close the circle.

    The obstacle is the run of echoing beams joined to the beam nearest ``towards``
    (neighbours differing by less than ``jump``); the left edge is its last beam
    counter-clockwise, the right edge its last clockwise.

    Examples
    --------
    >>> a = np.radians(np.arange(0, 360, 45.0))
    >>> r = np.array([1.0, 1.1, 9.0, 9.0, 9.0, 9.0, 9.0, 1.1])  # a wall ahead, 3 beams
    >>> (la, lr), (ra, rr) = find_edges(a, r, 9.0, 0.0, 0.5)
    >>> round(math.degrees(la)), lr, round(math.degrees(ra)) % 360, rr
    (45, 1.1, 315, 1.1)
    """
    n = len(ranges)
    order = np.argsort(angles % (2 * math.pi))
    a, r = angles[order], ranges[order]
    k = int(np.argmin(np.abs((a - towards + math.pi) % (2 * math.pi) - math.pi)))
    if r[k] >= max_range:  # no echo toward it: the way past is that beam itself
        return (a[k], r[k]), (a[k], r[k])

    def end(step: int) -> int | None:
        """The last beam joined to k going ``step`` (+1 counter-clockwise), None when
        the joined beams close the circle."""
        i = k
        for _ in range(n - 1):
            nxt = (i + step) % n
            if not (r[nxt] < max_range and abs(r[i] - r[nxt]) < jump):
                return i
            i = nxt
        return None

    left = end(1)
    if left is None:
        return None
    right = end(-1)
    return (float(a[left]), float(r[left])), (float(a[right]), float(r[right]))


class EdgePlanner(ReactivePlanner):
    """Edge detection (Borenstein & Koren 1988) as an OMPL planner; module docstring."""

    controller_class = EdgeController
