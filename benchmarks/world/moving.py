"""Moving obstacles' motion: the piecewise-linear trajectory of a scene's moving
obstacle, its speed cap, and how a scene file gives both (the loader's parsers of the
``trajectory`` and ``present`` fields).  Shapes and the obstacle itself are in
:mod:`benchmarks.world.scene`.
"""

from __future__ import annotations

import difflib
import math
from dataclasses import dataclass

import numpy as np

from .fields import AXES, FieldReader, type_name

Vec = tuple[float, ...]

TRAJECTORY_MODES = ("hold", "loop", "pingpong")

#: the fastest a moving obstacle may move unless its trajectory declares ``max_speed``
#: (m/s): a brisk walk is 1.5-2 m/s, a run 3 m/s or more; a scene faster than this is
#: more likely a generator's mistake than a choice (the crowd family's closing legs once
#: moved walkers at 25 m/s)
MAX_SPEED_MPS = 3.0


@dataclass(frozen=True)
class Trajectory:
    """Piecewise-linear motion of an obstacle's reference point.

    ``waypoints`` are ``(t, position)`` with strictly increasing ``t``.  Before the
    first time the obstacle rests at the first position.  After the last time it:
    ``hold`` rests at the last position; ``loop`` restarts from the first waypoint
    (the last position must equal the first, so the motion is continuous);
    ``pingpong`` runs the waypoints backwards, then forwards again.

    ``max_speed`` is the speed the scene declares the obstacle may reach (m/s), when it
    moves faster than the loader's default cap (:data:`MAX_SPEED_MPS`); None: not declared.
    """

    waypoints: tuple[tuple[float, Vec], ...]
    mode: str = "hold"
    max_speed: float | None = None

    @property
    def fastest(self) -> float:
        """The highest speed along the waypoints (m/s): the longest step over its time
        (a loop's closing step and a pingpong's return are among the waypoints' own)."""
        return max((math.dist(a[1], b[1]) / (b[0] - a[0])
                    for a, b in zip(self.waypoints, self.waypoints[1:])), default=0.0)

    def position(self, t: float) -> np.ndarray:
        """Offset of the obstacle at time ``t`` (defined for every real ``t``)."""
        times = np.array([w[0] for w in self.waypoints])
        pos = np.array([w[1] for w in self.waypoints], dtype=float)
        if len(times) == 1:
            return pos[0].copy()
        t0, t1 = times[0], times[-1]
        period = t1 - t0
        if t > t1 and self.mode == "loop":
            t = t0 + math.fmod(t - t0, period)
        elif t > t1 and self.mode == "pingpong":
            phase = math.fmod(t - t0, 2 * period)
            t = t0 + (phase if phase <= period else 2 * period - phase)
        if t <= t0:
            return pos[0].copy()
        if t >= t1:
            return pos[-1].copy()
        return np.array([np.interp(t, times, pos[:, k]) for k in range(pos.shape[1])])

    def positions(self, times) -> np.ndarray:
        """Offsets at many times at once, shape ``(len(times), dim)`` (the same values as
        :meth:`position` at each)."""
        ts = np.asarray(times, dtype=float)
        wt = np.array([w[0] for w in self.waypoints])
        pos = np.array([w[1] for w in self.waypoints], dtype=float)
        if len(wt) == 1:
            return np.repeat(pos[:1], len(ts), axis=0)
        t0, t1 = wt[0], wt[-1]
        period = t1 - t0
        if self.mode == "loop":
            ts = np.where(ts > t1, t0 + np.fmod(ts - t0, period), ts)
        elif self.mode == "pingpong":
            phase = np.fmod(ts - t0, 2 * period)
            ts = np.where(ts > t1, t0 + np.where(phase <= period, phase, 2 * period - phase),
                          ts)
        return np.stack([np.interp(ts, wt, pos[:, k]) for k in range(pos.shape[1])], axis=1)

    def to_dict(self) -> dict:
        out = {
            "waypoints": [[w[0], *w[1]] for w in self.waypoints],
            "mode": self.mode,
        }
        if self.max_speed is not None:
            out["max_speed"] = self.max_speed
        return out

    def linear_pieces(self, t0: float, t1: float) -> list[tuple[float, float]]:
        """Split ``[t0, t1]`` where the trajectory's velocity may change."""
        times = [w[0] for w in self.waypoints]
        if len(times) < 2:
            return [(t0, t1)]
        start, end = times[0], times[-1]
        period = end - start
        cuts = {t0, t1}
        if self.mode == "hold":
            cuts.update(t for t in times if t0 < t < t1)
        else:
            span = period if self.mode == "loop" else 2 * period
            rel = [t - start for t in times]
            if self.mode == "pingpong":
                rel = rel + [2 * period - r for r in rel]
            k0 = math.floor((t0 - start) / span) if t0 > start else 0
            k = k0
            while start + k * span <= t1:
                cuts.update(start + k * span + r for r in rel if t0 < start + k * span + r < t1)
                k += 1
            cuts.update(t for t in times if t0 < t < t1)
        ordered = sorted(cuts)
        return [(a, b) for a, b in zip(ordered, ordered[1:])] or [(t0, t1)]


def parse_trajectory(r: FieldReader, value, field: str, dim: int) -> Trajectory | None:
    m = r.mapping(value, field, {"waypoints": True, "mode": False, "max_speed": False})
    if m is None:
        return None
    declared = None
    if "max_speed" in m:
        declared = r.number(m["max_speed"], field + ".max_speed")
        if declared is not None and not declared > 0:
            r.fail(field + ".max_speed", f"must be > 0 m/s, got {declared:g}")
            return None
    mode = r.string(m.get("mode", "hold"), field + ".mode")
    if mode is not None and mode not in TRAJECTORY_MODES:
        close = difflib.get_close_matches(mode, TRAJECTORY_MODES, n=1)
        hint = f" (did you mean '{close[0]}'?)" if close else ""
        r.fail(field + ".mode", f"must be one of {', '.join(TRAJECTORY_MODES)}{hint}")
        mode = None
    wps = m["waypoints"]
    f = field + ".waypoints"
    if not isinstance(wps, list) or not wps:
        r.fail(f, "expected a non-empty list of [t, x, y" + (", z]" if dim == 3 else "]"))
        return None
    out = []
    for i, w in enumerate(wps):
        if not isinstance(w, list) or len(w) != dim + 1:
            r.fail(f"{f}[{i}]", f"expected [t, {', '.join(AXES[:dim])}] "
                   f"({dim + 1} numbers) for a {dim}D scene")
            return None
        vals = [r.number(v, f"{f}[{i}][{k}]") for k, v in enumerate(w)]
        if any(v is None for v in vals):
            return None
        out.append((vals[0], tuple(vals[1:])))
    for i in range(1, len(out)):
        if out[i][0] <= out[i - 1][0]:
            r.fail(f"{f}[{i}]", f"time {out[i][0]} is not after {out[i - 1][0]} "
                   "(times must increase)")
            return None
    if mode == "loop" and out[0][1] != out[-1][1]:
        r.fail(f, "a loop must end where it starts (last position != first)")
        return None
    if mode is None:
        return None
    traj = Trajectory(tuple(out), mode, declared)
    cap = MAX_SPEED_MPS if declared is None else declared
    if traj.fastest > cap * (1 + 1e-9):
        why = (f"faster than its declared max_speed {declared:g} m/s" if declared is not None
               else f"faster than {MAX_SPEED_MPS:g} m/s; declare max_speed to allow it")
        r.fail(f, f"moves at {traj.fastest:.2f} m/s, {why}")
        return None
    return traj


def parse_present(r: FieldReader, value, field: str):
    """``[from, until]`` seconds, ``from <= until``; False when it is not one."""
    if not isinstance(value, list) or len(value) != 2:
        r.fail(field, "expected [from, until] (seconds)")
        return False
    a, b = (r.number(v, f"{field}[{k}]") for k, v in enumerate(value))
    if a is None or b is None:
        return False
    if a > b:
        r.fail(field, f"from {a:g} s is after until {b:g} s")
        return False
    return (a, b)


@dataclass(frozen=True)
class Agent:
    """A pedestrian that reacts (the Social Force model, :mod:`benchmarks.world.socialforce`):
    it walks from ``start`` toward ``goal`` at its preferred ``speed`` (m/s), a disc of
    ``radius``, with the other members of its ``group`` (-1: alone); one that
    ``follows_robot`` takes the robot's position as its goal every cycle."""

    start: Vec
    goal: Vec
    speed: float = 1.0
    radius: float = 0.3
    group: int = -1
    follows_robot: bool = False

    def to_dict(self) -> dict:
        out: dict = {"start": list(self.start), "goal": list(self.goal), "speed": self.speed}
        if self.radius != 0.3:
            out["radius"] = self.radius
        if self.group >= 0:
            out["group"] = self.group
        if self.follows_robot:
            out["follows"] = "robot"
        return out


#: an agent's fastest preferred speed: 1.3 times it (its cap) stays within 3 m/s
MAX_AGENT_SPEED_MPS = 2.3


def parse_agents(r: FieldReader, value, dim: int) -> tuple:
    """``agents: [{start, goal, speed, radius, group, follows}]`` (2D)."""
    if dim != 2:
        r.fail("agents", "agents walk in the plane; this scene is 3D")
        return ()
    if not isinstance(value, list):
        r.fail("agents", f"expected a list, got {type_name(value)}")
        return ()
    out = []
    keys = {"start": True, "goal": True, "speed": False, "radius": False, "group": False,
            "follows": False}
    for i, a in enumerate(value):
        f = f"agents[{i}]"
        m = r.mapping(a, f, keys)
        if m is None:
            continue
        start, goal = r.vector(m["start"], f + ".start", 2), r.vector(m["goal"], f + ".goal", 2)
        speed = r.number(m.get("speed", 1.0), f + ".speed", positive=True)
        if speed is not None and speed > MAX_AGENT_SPEED_MPS:
            r.fail(f + ".speed", f"at most {MAX_AGENT_SPEED_MPS:g} m/s (an agent walks up to "
                                 f"1.3 times its preferred speed), got {speed:g}")
            speed = None
        radius = r.number(m.get("radius", 0.3), f + ".radius", positive=True)
        group = r.integer(m["group"], f + ".group", minimum=0) if "group" in m else -1
        follows = m.get("follows")
        if follows is not None and follows != "robot":
            r.fail(f + ".follows", f"the only target is 'robot', got {follows!r}")
        if None in (start, goal, speed, radius, group):
            continue
        out.append(Agent(start, goal, speed, radius, group, follows == "robot"))
    return tuple(out)


def parse_human(r: FieldReader, value, dim: int, start, goal):
    """A person's recorded walk (``human: {waypoints: [[t, x, y], ...]}``): 2D, from the
    start at t = 0 to the goal, held there at its end."""
    if dim != 2:
        r.fail("human", "a recorded walk is 2D; this scene is 3D")
        return None
    traj = parse_trajectory(r, value, "human", dim)
    if traj is None:
        return None
    if traj.mode != "hold":
        r.fail("human.mode", "a recorded walk ends at the goal: mode must be hold")
        return None
    (t0, p0), (_, p1) = traj.waypoints[0], traj.waypoints[-1]
    if t0 != 0:
        r.fail("human.waypoints[0]", f"the walk starts at t = 0, not {t0:g}")
    elif start is not None and math.dist(p0, start) > 1e-6:
        r.fail("human.waypoints[0]", f"the walk starts at the scene's start {list(start)}, "
                                     f"not {list(p0)}")
    elif goal is not None and math.dist(p1, goal) > 1e-6:
        r.fail(f"human.waypoints[{len(traj.waypoints) - 1}]",
               f"the walk ends at the scene's goal {list(goal)}, not {list(p1)}")
    else:
        return traj
    return None
