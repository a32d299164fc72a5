"""The rigid-body scene sets (imported by scenes/generate.py, which writes them).

``se2``, family ``slot``: a robot longer than a wall's passage is wide must turn to pass
it.  A bar (1.6 x 0.3 m) or an L (arms 1.8 m, 0.3 m thick); the passage is the robot's
narrowest width (the least x-extent over its orientations) plus a ``slack`` of 0.05,
0.15 or 0.25 m, so always below the robot's length and above its width; the wall's
thickness, the passage's place, the start and the goal are seeded; start and goal hold
the robot across the passage (theta = 0 for the bar).

``se3``, family ``window``: a rod (a 2.0 x 0.2 x 0.2 m box) through a square window in a
wall of four boxes, the window's side the rod's thickness plus a ``slack`` of 0.1, 0.3 or
0.6 m; start and goal hold the rod along the wall (it must turn a quarter to pass).

Every member is shown solvable when it is made: a witness path built here (approach the
passage, turn in place, pass straight through, turn to the goal's orientation) is
certified by the judge's rotating-motion certifier (:class:`benchmarks.world.rigid.RigidWorld`),
and its reference-point travel is the scene's ``reference_length``, an upper bound (kind
``rigid-upper``).  The witness is the generator's, not a contestant's: the reference
favours no planner.  A draw whose witness fails is drawn again.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from benchmarks.world.poses import Space, place, quat_from_axis_angle, travelled
from benchmarks.world.rigid import RigidWorld
from benchmarks.world.scene import BoxShape, PolygonShape, RectangleShape, Robot, Scene, Workspace

WS2 = Workspace((0.0, 0.0), (10.0, 10.0))
WS3 = Workspace((0.0, 0.0, 0.0), (10.0, 10.0, 4.0))
BAR = Robot(PolygonShape(((-0.8, -0.15), (0.8, -0.15), (0.8, 0.15), (-0.8, 0.15))), True)
ELL = Robot(PolygonShape(((-0.9, -0.9), (0.9, -0.9), (0.9, -0.6), (-0.6, -0.6), (-0.6, 0.9),
                          (-0.9, 0.9))), True)
ROD = Robot(BoxShape((-1.0, -0.1, -0.1), (1.0, 0.1, 0.1)), True)


def _narrowest(robot: Robot) -> tuple[float, float, float]:
    """(the angle at which the robot's x-extent is least, that extent, the extent's
    middle relative to the reference point), to 0.1 degree."""
    best = (0.0, math.inf, 0.0)
    for a in np.radians(np.arange(0.0, 180.0, 0.1)):
        x = place(Space.SE2, robot.points(), (0.0, 0.0, float(a)))[:, 0]
        if float(np.ptp(x)) < best[1]:
            best = (float(a), float(np.ptp(x)), float(x.max() + x.min()) / 2)
    return best


def _witness_ok(s: Scene, path) -> float | None:
    world = RigidWorld(s)
    return travelled(s.space, path) if world.path_valid(path) else None


def _slot_member(rng, robot_name: str, robot: Robot, slack: float, seed: int):
    angle, extent, middle = _narrowest(robot)
    gap = round(extent + slack, 4)
    radius = float(np.linalg.norm(robot.points(), axis=1).max())
    for _ in range(100):
        t = round(float(rng.uniform(0.2, 0.6)), 3)
        xp = round(float(rng.uniform(3.0, 7.0)), 3)
        y0, y1 = 5 - t / 2, 5 + t / 2
        walls = (RectangleShape((0.0, y0), (round(xp - gap / 2, 4), y1)),
                 RectangleShape((round(xp + gap / 2, 4), y0), (10.0, y1)))
        start = (round(float(rng.uniform(1.5, 8.5)), 3), round(float(rng.uniform(1.2, 2.0)), 3),
                 0.0)
        goal = (round(float(rng.uniform(1.5, 8.5)), 3), round(float(rng.uniform(8.0, 8.8)), 3),
                round(float(rng.uniform(-math.pi, math.pi)), 3))
        below, above = (xp - middle, y0 - radius - 0.2), (xp - middle, y1 + radius + 0.2)
        path = [start, (*below, 0.0), (*below, angle), (*above, angle), (*above, goal[2]), goal]
        tags = ("se2", "family:slot", f"robot:{robot_name}", f"slack:{slack}")
        s = Scene(f"se2-slot-robot{robot_name}-slack{slack}-s{seed}",
                  WS2, robot, start, goal,
                  description=f"a {robot_name} robot through a {gap:.3f} m passage in a "
                              f"{t:.2f} m wall ({slack} m more than its narrowest width "
                              f"{extent:.3f} m): it must turn",
                  tags=tags + (("quick",) if seed == 0 else ()), obstacles=walls)
        length = _witness_ok(s, path)
        if length is not None:
            return dataclasses.replace(s, reference_length=round(length, 6))
    raise RuntimeError(f"no certified witness for {robot_name} slack {slack} in 100 draws")


def se2_slots(rng) -> list[Scene]:
    """Family ``slot``: 2 robots x 3 slacks x 4 seeds."""
    out = []
    for name, robot in (("bar", BAR), ("ell", ELL)):
        for slack in (0.05, 0.15, 0.25):
            for seed in range(4):
                out.append(_slot_member(rng, name, robot, slack, seed))
    return out


def _window_member(rng, slack: float, seed: int) -> Scene:
    side = round(0.2 + slack, 4)
    along = (0.0, 0.0, 0.0, 1.0)  # the rod along x, the wall's plane is y = const
    across = quat_from_axis_angle((0, 0, 1), math.pi / 2)  # along y: through the window
    for _ in range(100):
        t = round(float(rng.uniform(0.2, 0.5)), 3)
        cx, cz = round(float(rng.uniform(3.0, 7.0)), 3), round(float(rng.uniform(1.5, 2.5)), 3)
        y0, y1 = 5 - t / 2, 5 + t / 2
        h = side / 2
        wall = (BoxShape((0.0, y0, 0.0), (cx - h, y1, 4.0)),
                BoxShape((cx + h, y0, 0.0), (10.0, y1, 4.0)),
                BoxShape((cx - h, y0, 0.0), (cx + h, y1, cz - h)),
                BoxShape((cx - h, y0, cz + h), (cx + h, y1, 4.0)))
        wall = tuple(BoxShape(tuple(round(v, 4) for v in b.min), tuple(round(v, 4) for v in b.max))
                     for b in wall)
        start = (round(float(rng.uniform(2.0, 8.0)), 3), 1.5, cz, *along)
        goal = (round(float(rng.uniform(2.0, 8.0)), 3), 8.5, cz, *along)
        below, above = (cx, y0 - 1.3, cz), (cx, y1 + 1.3, cz)
        path = [start, (*below, *along), (*below, *across), (*above, *across),
                (*above, *along), goal]
        s = Scene(f"se3-window-slack{slack}-s{seed}", WS3, ROD, start, goal,
                  description=f"a 2 m rod through a {side:.2f} m square window in a {t:.2f} m "
                              "wall: it must turn a quarter",
                  tags=("se3", "family:window", f"slack:{slack}") + (("quick",) if seed == 0
                                                                    else ()),
                  obstacles=wall)
        length = _witness_ok(s, path)
        if length is not None:
            return dataclasses.replace(s, reference_length=round(length, 6))
    raise RuntimeError(f"no certified witness for the window of slack {slack} in 100 draws")


def se3_windows(rng) -> list[Scene]:
    """Family ``window``: 3 slacks x 3 seeds."""
    return [_window_member(rng, slack, seed) for slack in (0.1, 0.3, 0.6) for seed in range(3)]
