"""A scene's reacting agents as moving obstacles whose motion is made while the robot drives.

:func:`live_crowd` turns a scene with ``agents`` (:class:`~benchmarks.world.moving.Agent`)
into a scene whose moving obstacles include one disc per agent, each following a
:class:`LiveTrajectory` that the execution loop extends every control cycle with the
Social Force model's step (:mod:`benchmarks.world.socialforce`).  Everything that reads
moving obstacles (the certifier, the perception models, the planners' sensors) reads
those trajectories as they grow, so the motion certified is exactly the motion simulated:
straight, at constant speed, within each cycle.  The agents react to the robot's position
and velocity at the start of each cycle.

Such a scene has no space-time oracle (its obstacles' motion depends on the robot); its
arrival time is scored against the static shortest path at full speed.  Its blind-robot
check simulates the agents reacting to the blind robot (:mod:`benchmarks.world.blind`).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from .scene import CircleShape, MovingObstacle, Scene, shape_points
from .socialforce import SocialForceCrowd, segments_of, speed_cap


class LiveTrajectory:
    """A trajectory known up to the last simulated time, extended one cycle at a time.

    It answers as a ``hold`` :class:`~benchmarks.world.moving.Trajectory` over the
    simulated times; beyond the last one it extrapolates at the last cycle's velocity (a
    guess that only an oracle perception's velocity estimate at the present reads:
    nothing is certified beyond the simulated time).  Times and positions are kept in
    arrays that double when full, so the certifier's queries every cycle cost a binary
    search, not a pass over the drive so far.
    """

    mode = "hold"

    def __init__(self, start, max_speed: float):
        self.until = math.inf  # when the agent arrived and left the scene
        self._t = np.zeros(64)
        self._p = np.zeros((64, 2))
        self._p[0] = np.asarray(start, dtype=float)[:2]
        self._n = 1
        self.max_speed = max_speed

    def extend(self, t: float, p) -> None:
        if self._n == len(self._t):
            self._t = np.concatenate([self._t, np.zeros(len(self._t))])
            self._p = np.vstack([self._p, np.zeros_like(self._p)])
        self._t[self._n] = t
        self._p[self._n] = np.asarray(p, dtype=float)[:2]
        self._n += 1

    @property
    def _times(self) -> np.ndarray:
        return self._t[:self._n]

    @property
    def waypoints(self) -> tuple:
        return tuple((float(t), tuple(map(float, p)))
                     for t, p in zip(self._times, self._p[:self._n]))

    @property
    def fastest(self) -> float:
        if self._n < 2:
            return 0.0
        steps = np.linalg.norm(np.diff(self._p[:self._n], axis=0), axis=1)
        return float((steps / np.diff(self._times)).max())

    def _velocity(self) -> np.ndarray:
        n = self._n
        if n < 2:
            return np.zeros(2)
        return (self._p[n - 1] - self._p[n - 2]) / (self._t[n - 1] - self._t[n - 2])

    def position(self, t: float) -> np.ndarray:
        return self.positions([t])[0]

    def positions(self, times) -> np.ndarray:
        ts = np.asarray(times, dtype=float)
        wt, pos = self._times, self._p[:self._n]
        out = np.stack([np.interp(ts, wt, pos[:, k]) for k in (0, 1)], axis=1)
        late = ts > wt[-1]
        if late.any():
            out[late] = pos[-1] + np.outer(ts[late] - wt[-1], self._velocity())
        return out

    def linear_pieces(self, t0: float, t1: float) -> list[tuple[float, float]]:
        wt = self._times
        inner = wt[np.searchsorted(wt, t0, side="right"):np.searchsorted(wt, t1, side="left")]
        cuts = [t0, *map(float, inner), t1]
        return [(a, b) for a, b in zip(cuts, cuts[1:]) if b > a] or [(t0, t1)]

    def to_dict(self) -> dict:
        return {"waypoints": [[t, *p] for t, p in self.waypoints], "mode": "hold",
                "max_speed": self.max_speed}


class LiveCrowd:
    """The agents of one drive: their simulator and their growing trajectories."""

    def __init__(self, scene: Scene):
        agents = scene.agents
        walls = segments_of(scene.planning_geometry(moving=False).polygons())
        self.sim = SocialForceCrowd([a.start for a in agents], [a.goal for a in agents],
                                    [a.speed for a in agents], [a.radius for a in agents],
                                    [a.group for a in agents],
                                    [a.follows_robot for a in agents], walls)
        self.trajectories = [LiveTrajectory(a.start, speed_cap(a.speed)) for a in agents]
        self.t = 0.0

    def advance(self, dt: float, robot_xy, robot_v) -> None:
        """Step every agent from the current time by ``dt``, reacting to the robot at
        ``robot_xy`` moving at ``robot_v``, and extend their trajectories."""
        self.sim.step(dt, robot_xy, robot_v)
        self.t += dt
        for traj, p, gone in zip(self.trajectories, self.sim.x, self.sim.gone):
            traj.extend(self.t, p)
            if gone and traj.until == math.inf:
                traj.until = self.t - dt  # it had arrived at the start of this cycle


    def positions(self, cycles: int, period_s: float) -> list[list[list[float]]]:
        """Per cycle start ``k * period_s`` (``k < cycles``), ``[x, y]`` (to the
        centimetre) of every agent still in the scene then: what a replay draws."""
        times = np.arange(cycles) * period_s
        tracks = [(np.round(traj.positions(times), 2).tolist(), traj.until)
                  for traj in self.trajectories]
        return [[p[k] for p, until in tracks if t <= until] for k, t in enumerate(times)]


class LeavingObstacle(MovingObstacle):
    """An agent's disc: present from t = 0 until it arrived at its goal and left."""

    def present_at(self, t: float) -> bool:
        return t <= self.trajectory.until

    def present_during(self, t0: float, t1: float):
        until = self.trajectory.until
        return (t0, min(t1, until)) if t0 <= until else None

    def present_mask(self, times) -> np.ndarray:
        return np.asarray(times, dtype=float) <= self.trajectory.until


def live_crowd(scene: Scene) -> tuple[Scene, LiveCrowd | None]:
    """The scene with its agents as moving obstacles (discs on live trajectories), and
    the crowd to advance; a scene without agents comes back as it is, with None."""
    if not scene.agents:
        return scene, None
    crowd = LiveCrowd(scene)
    discs = tuple(LeavingObstacle(CircleShape((0.0, 0.0), a.radius), traj)
                  for a, traj in zip(scene.agents, crowd.trajectories))
    return dataclasses.replace(scene, moving_obstacles=scene.moving_obstacles + discs), crowd


def agent_problems(scene: Scene) -> list[tuple[str, str]]:
    """(field, problem) for agents that start where they cannot: on the robot's start,
    on another agent, or in a static obstacle."""
    from shapely.geometry import Point, Polygon

    out = []
    robot_r = float(np.linalg.norm(shape_points(scene.robot.shape)[:, :2], axis=1).max())
    walls = [Polygon(p) for p in scene.planning_geometry(moving=False).polygons()
             if len(p) >= 3]
    for i, a in enumerate(scene.agents):
        f = f"agents[{i}].start"
        if math.dist(a.start, scene.start[:2]) < a.radius + robot_r:
            out.append((f, f"{list(a.start)} is within {a.radius + robot_r:.2f} m of the "
                           f"robot's start"))
            continue
        other = next((j for j, b in enumerate(scene.agents[:i])
                      if math.dist(a.start, b.start) < a.radius + b.radius), None)
        if other is not None:
            out.append((f, f"{list(a.start)} overlaps agents[{other}]"))
            continue
        if any(w.distance(Point(a.start)) < a.radius for w in walls):
            out.append((f, f"{list(a.start)} is within {a.radius:g} m of a static obstacle"))
    return out


__all__ = ["LiveCrowd", "LiveTrajectory", "agent_problems", "live_crowd"]
