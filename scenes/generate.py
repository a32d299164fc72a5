"""Generate the shipped scene sets (deterministic: every random choice comes from SEED).

Run from the repository root::

    python scenes/generate.py            # rewrite scenes/<set>/*.yaml
    python scenes/generate.py --check    # exit 1 if the committed files differ

The MovingAI set is not generated: its .map/.scen files are copied data (see
scenes/movingai/README.md).  Random scenes (cluttered) are redrawn, from the same
generator, until the start and goal are connected in C-space on a 0.05 m grid, so
every shipped 2D scene is solvable for the robot's reference point.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import sys
from pathlib import Path

import numpy as np
import shapely
from generate_rigid import se2_slots, se3_windows  # noqa: E402 (beside this file)

from benchmarks.world.loader import dump_scene, parse_scene
from benchmarks.world.scene import (
    Agent,
    BoxShape,
    CircleShape,
    ConvexShape,
    MovingObstacle,
    PolygonShape,
    RectangleShape,
    Robot,
    Scene,
    Sensor,
    Trajectory,
    Workspace,
    scene_to_dict,
    shape_points,
)
from potplan.globalmap.geometry import convex_hull_2d, grow_polygon
from potplan.problem import Perception

SEED = 20130501  # IJCA 70(5), May 2013
ROOT = Path(__file__).resolve().parent
WS = Workspace((0.0, 0.0), (10.0, 10.0))
SQUARE = Robot(PolygonShape(((-0.2, -0.2), (0.2, -0.2), (0.2, 0.2), (-0.2, 0.2))))
TRIANGLE = Robot(PolygonShape(((-0.25, -0.2), (0.3, 0.0), (-0.25, 0.2))))
L_ROBOT = Robot(PolygonShape(((-0.25, -0.25), (0.25, -0.25), (0.25, -0.05), (-0.05, -0.05),
                              (-0.05, 0.25), (-0.25, 0.25))))
SENSOR = Sensor(beams=16, max_range=2.0, beam_width_deg=15.0, noise_sigma=0.0)
# basic scenes carry a longer-range (4 m) sonar ring, so that every obstacle in them is
# thinner than the sensor range and even the paper's sensor-limited bug can solve them
BASIC_SENSOR = Sensor(beams=16, max_range=4.0, beam_width_deg=15.0, noise_sigma=0.0)


def rect(x0, y0, x1, y1) -> RectangleShape:
    return RectangleShape((float(x0), float(y0)), (float(x1), float(y1)))


def poly(pts) -> PolygonShape:
    out = []
    for x, y in pts:  # rounded to 0.1 mm; a vertex that rounds onto its predecessor goes
        q = (round(float(x), 4), round(float(y), 4))
        if not out or q != out[-1]:
            out.append(q)
    if len(out) > 1 and out[-1] == out[0]:
        out.pop()
    return PolygonShape(tuple(out))


def scene(set_name, name, description, obstacles=(), *, robot=SQUARE, start=(0.8, 5.0),
          goal=(9.2, 5.0), ws=WS, sensor=SENSOR, moving=(), tags=()) -> Scene:
    return Scene(name=f"{set_name}-{name}", description=description,
                 tags=(set_name,) + tuple(tags), workspace=ws, robot=robot,
                 start=tuple(map(float, start)), goal=tuple(map(float, goal)),
                 obstacles=tuple(obstacles), moving_obstacles=tuple(moving), sensor=sensor)


# -- solvability check used by the random generators ------------------------------------
def connected_2d(s: Scene, step: float = 0.05) -> bool:
    """Start and goal connected for the reference point on a grid of free C-space."""
    grown = [grow_polygon(shape_points(o), s.robot.points()) for o in s.obstacles]
    cobs = shapely.union_all(grown) if grown else shapely.Polygon()
    xs = np.arange(s.workspace.min[0], s.workspace.max[0] + 1e-9, step)
    ys = np.arange(s.workspace.min[1], s.workspace.max[1] + 1e-9, step)
    gx, gy = np.meshgrid(xs, ys, indexing="ij")
    free = ~shapely.intersects_xy(cobs, gx, gy)

    def cell(q):
        return (int(round((q[0] - xs[0]) / step)), int(round((q[1] - ys[0]) / step)))

    a, b = cell(s.start), cell(s.goal)
    if not (free[a] and free[b]):
        return False
    from scipy import ndimage

    labels, _ = ndimage.label(free)  # 4-connected components of the free cells
    return bool(labels[a] == labels[b])


# -- basic --------------------------------------------------------------------------------
def basic(rng) -> list[Scene]:
    del rng
    scenes = [
        scene("basic", "open", "open field, no obstacles"),
        scene("basic", "wall", "one wall across the straight line, gaps above and below",
              [rect(4.8, 2.0, 5.2, 8.0)]),
        scene("basic", "boxes", "three boxes between start and goal",
              [rect(3.0, 4.0, 4.0, 6.5), rect(5.5, 2.5, 6.5, 4.5), rect(6.0, 5.5, 7.0, 7.5)]),
        scene("basic", "discs", "discs (polygons at 1 cm tolerance) near the straight line",
              [CircleShape((3.5, 5.2), 0.9), CircleShape((6.5, 4.6), 1.1)]),
        scene("basic", "diagonal", "corner to corner past two boxes",
              [rect(2.5, 2.5, 4.0, 4.0), rect(6.0, 6.0, 7.5, 7.5)],
              start=(0.8, 0.8), goal=(9.2, 9.2)),
        scene("basic", "triangle-robot", "a triangular robot around a wall and a box",
              [rect(4.8, 0.0, 5.2, 7.0), rect(7.0, 3.0, 8.0, 6.0)], robot=TRIANGLE),
        scene("basic", "l-robot", "a non-convex (L-shaped) robot past a wall",
              [rect(4.7, 3.0, 5.3, 10.0)], robot=L_ROBOT),
    ]
    return [dataclasses.replace(s, sensor=BASIC_SENSOR) for s in scenes]


# -- cluttered ----------------------------------------------------------------------------
def random_polygon(rng, center, radius, convex: bool | None = None) -> PolygonShape:
    """A polygon of 5 to 9 vertices around ``center``: convex (on a circle) or star-shaped
    non-convex; ``convex=None`` draws which, half and half."""
    n = int(rng.integers(5, 10))
    ang = np.sort(rng.uniform(0, 2 * math.pi, n))
    if convex is None:
        convex = bool(rng.random() < 0.5)
    r = np.full(n, radius) if convex else radius * rng.uniform(0.35, 1.0, n)
    pts = np.c_[center[0] + r * np.cos(ang), center[1] + r * np.sin(ang)]
    return poly(convex_hull_2d(pts) if convex else pts)


def scatter_polygons(rng, count: int, radii: tuple, clearance: float,
                     convex: bool | None = None) -> list[PolygonShape]:
    """``count`` valid random polygons in the 10 m square, none centred within
    ``clearance`` of the corners (0.8, 0.8) and (9.2, 9.2) where start and goal lie."""
    obstacles: list = []
    while len(obstacles) < count:
        c = rng.uniform(0.5, 9.5, 2)
        if min(np.hypot(*(c - (0.8, 0.8))), np.hypot(*(c - (9.2, 9.2)))) < clearance:
            continue
        p = random_polygon(rng, c, float(rng.uniform(*radii)), convex)
        if shapely.Polygon(p.vertices).is_valid:
            obstacles.append(p)
    return obstacles


def cluttered(rng) -> list[Scene]:
    out = []
    for density, count in (("sparse", 10), ("medium", 20), ("dense", 32)):
        for k in range(2):
            while True:
                obstacles = scatter_polygons(rng, count, (0.35, 0.8), 1.3)
                s = scene("cluttered", f"{density}-{k + 1}",
                          f"{count} random polygons (convex and star-shaped), {density}",
                          obstacles, start=(0.8, 0.8), goal=(9.2, 9.2), tags=(density,))
                if connected_2d(s):
                    out.append(s)
                    break
    return out


# -- maze ---------------------------------------------------------------------------------
def maze_walls(rng, n: int, size: float = 10.0, t: float = 0.15) -> list[RectangleShape]:
    """A perfect maze (randomised depth-first search) on an n x n grid of cells."""
    c = size / n
    right = np.ones((n, n), bool)  # wall to the right of cell (i, j)
    up = np.ones((n, n), bool)
    seen = np.zeros((n, n), bool)
    stack = [(0, 0)]
    seen[0, 0] = True
    while stack:
        i, j = stack[-1]
        nbrs = [(i + di, j + dj) for di, dj in ((1, 0), (-1, 0), (0, 1), (0, -1))
                if 0 <= i + di < n and 0 <= j + dj < n and not seen[i + di, j + dj]]
        if not nbrs:
            stack.pop()
            continue
        a, b = nbrs[int(rng.integers(len(nbrs)))]
        if a != i:
            right[min(i, a), j] = False
        else:
            up[i, min(j, b)] = False
        seen[a, b] = True
        stack.append((a, b))
    walls = []
    for i in range(n):
        for j in range(n):
            if right[i, j] and i < n - 1:
                x = (i + 1) * c
                walls.append(rect(x - t / 2, j * c - t / 2, x + t / 2, (j + 1) * c + t / 2))
            if up[i, j] and j < n - 1:
                y = (j + 1) * c
                walls.append(rect(i * c - t / 2, y - t / 2, (i + 1) * c + t / 2, y + t / 2))
    return [RectangleShape(tuple(max(0.0, min(10.0, v)) for v in w.min),
                           tuple(max(0.0, min(10.0, v)) for v in w.max)) for w in walls]


def maze(rng) -> list[Scene]:
    out = []
    for n in (4, 5, 6, 7, 8):
        c = 10.0 / n
        out.append(scene("maze", f"{n}x{n}", f"perfect maze of {n}x{n} cells ({c:.2f} m), "
                         "walls 0.15 m", maze_walls(rng, n),
                         start=(c / 2, c / 2), goal=(10 - c / 2, 10 - c / 2)))
    return out


# -- narrow -------------------------------------------------------------------------------
def narrow(rng) -> list[Scene]:
    del rng
    out = []
    width = 0.4  # the square robot's width
    for factor in (3.0, 2.0, 1.5, 1.2, 1.05):
        gap = width * factor
        y0, y1 = 5.0 - gap / 2, 5.0 + gap / 2
        walls = [rect(4.0, 0.0, 6.0, y0), rect(4.0, y1, 6.0, 10.0)]
        out.append(scene("narrow", f"gap-{factor:.2f}",
                         f"a 2 m long passage {gap:.3f} m wide ({factor:.2f}x the robot's "
                         "width), offset from the straight line", walls,
                         start=(1.0, 2.0), goal=(9.0, 8.0), tags=(f"factor-{factor:.2f}",)))
    return out


# -- bugtrap ------------------------------------------------------------------------------
def u_shape(x0, y0, x1, y1, t, opening: str) -> PolygonShape:
    """A U of wall thickness t in box [x0,x1]x[y0,y1], open toward ``opening``."""
    if opening == "left":
        pts = [(x0, y0), (x1, y0), (x1, y1), (x0, y1), (x0, y1 - t), (x1 - t, y1 - t),
               (x1 - t, y0 + t), (x0, y0 + t)]
    elif opening == "right":
        pts = [(x1, y0), (x0, y0), (x0, y1), (x1, y1), (x1, y1 - t), (x0 + t, y1 - t),
               (x0 + t, y0 + t), (x1, y0 + t)]
    elif opening == "down":
        pts = [(x0, y0), (x0 + t, y0), (x0 + t, y1 - t), (x1 - t, y1 - t), (x1 - t, y0),
               (x1, y0), (x1, y1), (x0, y1)]
    else:
        raise ValueError(opening)
    return poly(pts)


def bugtrap(rng) -> list[Scene]:
    del rng
    trap = "concave trap; the convex hull of the grown obstacle closes it"
    return [
        scene("bugtrap", "u-facing", "U open toward the start: the straight line leads into "
              "it; " + trap, [u_shape(4.0, 3.0, 7.0, 7.0, 0.4, "left")]),
        scene("bugtrap", "u-around-start", "start inside a U that opens away from the goal",
              [u_shape(1.5, 3.5, 4.0, 6.5, 0.3, "left")], start=(3.0, 5.0)),
        scene("bugtrap", "u-around-goal", "goal inside a U that opens away from the start",
              [u_shape(6.0, 3.5, 8.5, 6.5, 0.3, "right")], goal=(7.0, 5.0)),
        scene("bugtrap", "deep-u", "a deep U (6 m) open toward the start",
              [u_shape(2.5, 2.0, 8.5, 8.0, 0.3, "left")]),
        scene("bugtrap", "cup-down", "a cup open downward over the start",
              [u_shape(3.0, 3.5, 7.0, 7.5, 0.3, "down")], start=(5.0, 5.5), goal=(5.0, 9.0)),
    ]


# -- thick --------------------------------------------------------------------------------
THICK_SENSOR = Sensor(beams=16, max_range=1.0, beam_width_deg=15.0, noise_sigma=0.0)


def thick(rng) -> list[Scene]:
    del rng
    d = "obstacles thicker than the 1 m sensor range across the straight line (paper 3.1)"
    mk = dict(sensor=THICK_SENSOR)
    return [
        scene("thick", "block", "one 4 m block; " + d, [rect(3.0, 3.0, 7.0, 7.0)], **mk),
        scene("thick", "wide-block", "a 3 m thick, 7 m tall block; " + d,
              [rect(3.5, 1.5, 6.5, 8.5)], **mk),
        scene("thick", "two-blocks", "two 2.5 m blocks in a row; " + d,
              [rect(2.0, 3.5, 4.5, 6.5), rect(5.5, 3.0, 8.0, 7.0)], **mk),
        scene("thick", "polygon", "a thick irregular polygon; " + d,
              [poly([(3.0, 2.0), (7.0, 1.5), (7.5, 6.0), (5.0, 8.5), (2.5, 6.5)])], **mk),
        scene("thick", "disc", "a disc of 2.5 m radius; " + d,
              [CircleShape((5.0, 5.0), 2.5, 0.01)], **mk),
    ]


# -- dynamic ------------------------------------------------------------------------------
def dynamic(rng) -> list[Scene]:
    def crosser(x, y0, y1, period, size=0.6, phase=0.0, mode="pingpong"):
        h = size / 2
        shape = rect(x - h, -h, x + h, h)
        t0 = phase
        return MovingObstacle(shape, Trajectory(((t0, (0.0, y0)), (t0 + period, (0.0, y1))),
                                                mode))

    def disc_loop(cx, cy, r, period):
        shape = CircleShape((0.0, 0.0), 0.35, 0.01)
        k = 8
        pts = [(period * i / k, (round(cx + r * math.cos(2 * math.pi * i / k), 4),
                                 round(cy + r * math.sin(2 * math.pi * i / k), 4)))
               for i in range(k + 1)]
        pts[-1] = (pts[-1][0], pts[0][1])
        return MovingObstacle(shape, Trajectory(tuple(pts), "loop"))

    phase = [round(float(p), 2) for p in rng.uniform(0, 2, 6)]
    return needing_avoidance([
        scene("dynamic", "one-crosser", "one box crossing the straight line (pingpong)",
              moving=[crosser(5.0, 1.0, 9.0, 8.0)]),
        scene("dynamic", "two-crossers", "two boxes crossing the straight line out of phase",
              moving=[crosser(3.5, 9.0, 1.0, 6.0, phase=phase[0]),
                      crosser(6.5, 1.0, 9.0, 5.0, phase=phase[1])]),
        scene("dynamic", "wall-and-crosser", "a box crossing the gap of a static wall",
              [rect(4.8, 0.0, 5.2, 4.0), rect(4.8, 6.0, 5.2, 10.0)],
              moving=[crosser(6.0, 3.0, 7.0, 4.0)]),
        scene("dynamic", "circling", "two discs circling across the straight line",
              moving=[disc_loop(3.5, 5.0, 1.5, 10.0), disc_loop(6.5, 5.0, 1.5, 8.0)]),
        scene("dynamic", "traffic", "four boxes crossing at different speeds",
              moving=[crosser(2.5 + 1.6 * i, 0.5 if i % 2 else 9.5, 9.5 if i % 2 else 0.5,
                              4.0 + i, 0.5, phase=phase[2 + i]) for i in range(4)]),
    ], np.random.default_rng([SEED, 98]))


# -- dynamic families ------------------------------------------------------------------------
def _box_mover(size, waypoints, mode):
    h = size / 2
    pts = tuple((round(float(tt), 3), (round(float(x), 3), round(float(y), 3)))
                for tt, (x, y) in waypoints)
    return MovingObstacle(rect(-h, -h, h, h), Trajectory(pts, mode))


def _disc_mover(radius, waypoints, mode):
    pts = tuple((round(float(tt), 3), (round(float(x), 3), round(float(y), 3)))
                for tt, (x, y) in waypoints)
    return MovingObstacle(CircleShape((0.0, 0.0), radius, 0.01), Trajectory(pts, mode))


def _fam(name, desc, family, params, obstacles=(), moving=()):
    tags = (f"family:{family}",) + tuple(f"{k}:{v}" for k, v in params.items())
    return scene("dynamic-families", name, desc, obstacles, moving=moving, tags=tags)


def _crossers(rng):
    out = []
    for n in (1, 2, 3, 4):
        for speed in (0.3, 0.6, 1.0, 1.5):
            period = 8.0 / speed  # 8 m of travel, y 1 -> 9
            movers = []
            for i in range(n):
                x = 2.0 + 6.0 * (i + 0.5) / n
                phase = float(rng.uniform(0, period))
                up = i % 2 == 0
                ys = (1.0, 9.0) if up else (9.0, 1.0)
                movers.append(_box_mover(0.6, [(phase, (x, ys[0])), (phase + period,
                                                                     (x, ys[1]))], "pingpong"))
            out.append(_fam(f"crossers-{n}-v{speed:g}", f"{n} boxes crossing the straight line "
                            f"at {speed:g} m/s (pingpong)", "crossers",
                            {"crossers": n, "speed": speed}, moving=movers))
    return out


def _head_on(rng):
    out = []
    for speed in (0.3, 0.6, 1.0, 1.5):
        for offset in (0.0, 0.5):
            y = 5.0 + offset
            dur = 7.0 / speed
            out.append(_fam(f"head-on-v{speed:g}-o{offset:g}", f"a box coming head-on at "
                            f"{speed:g} m/s, {offset:g} m off the line", "head-on",
                            {"speed": speed, "offset": offset},
                            moving=[_box_mover(0.6, [(0.0, (8.5, y)), (dur, (1.5, y))],
                                               "hold")]))
    return out


def _overtaking(rng):
    out = []
    for speed in (0.2, 0.4, 0.6):
        for gap in (1.5, 3.0):
            x0 = 0.8 + gap
            dur = (8.0 - x0) / speed  # along the line to x = 8, then off it, out of the way
            out.append(_fam(f"overtaking-v{speed:g}-g{gap:g}", f"a slower box ahead on the "
                            f"line ({speed:g} m/s, {gap:g} m ahead): overtake it",
                            "overtaking", {"speed": speed, "gap": gap},
                            moving=[_box_mover(0.6, [(0.0, (x0, 5.0)), (dur, (8.0, 5.0)),
                                                     (dur + 4.0 / speed, (8.0, 9.0))],
                                               "hold")]))
    return out


def _lanes(rng):
    out = []
    for lanes in (1, 2, 3):
        for speed in (0.5, 1.0):
            movers = []
            for k in range(lanes):
                x = 2.0 + 6.0 * (k + 0.5) / lanes
                period = 9.0 / speed  # y 0.5 -> 9.5 and back
                for j in range(3):  # three boxes per lane, a third of a cycle apart
                    phase = period * 2 * j / 3 + float(rng.uniform(0, 0.5))
                    movers.append(_box_mover(0.6, [(phase, (x, 0.5)),
                                                   (phase + period, (x, 9.5))], "pingpong"))
            out.append(_fam(f"lanes-{lanes}-v{speed:g}", f"{lanes} lane(s) of traffic, three "
                            f"boxes each at {speed:g} m/s", "lanes",
                            {"lanes": lanes, "speed": speed}, moving=movers))
    return out


def _crowd(rng):
    out = []
    for n in (5, 10, 15, 20):
        for rep in (1, 2):
            movers = []
            for _ in range(n):
                pts, tt = [], 0.0
                p = rng.uniform(1.5, 8.5, 2)
                first = p.copy()
                for _ in range(4):
                    pts.append((tt, tuple(p)))
                    q = np.clip(p + rng.normal(0, 2.0, 2), 1.0, 9.0)
                    speed = float(rng.uniform(0.3, 0.8))
                    tt += float(np.linalg.norm(q - p)) / speed + 0.1
                    p = q
                pts.append((tt, tuple(p)))
                # back where it started (a loop), the closing leg at the last leg's speed
                # for its own length (it once took the last leg's time: walkers jumped at
                # up to 25 m/s)
                tt += float(np.linalg.norm(first - p)) / speed + 0.1
                pts.append((tt, tuple(first)))
                movers.append(_disc_mover(0.25, pts, "loop"))
            out.append(_fam(f"crowd-{n}-{rep}", f"{n} random walkers (seeded)", "crowd",
                            {"walkers": n}, moving=movers))
    return out


def _circling(rng):
    out = []
    for n in (1, 2, 3):
        for period in (6.0, 10.0):
            movers = []
            for i in range(n):
                cx = 2.0 + 6.0 * (i + 0.5) / n
                start = float(rng.uniform(0, 2 * math.pi))
                pts = [(period * k / 8, (cx + 1.5 * math.cos(start + 2 * math.pi * k / 8),
                                         5.0 + 1.5 * math.sin(start + 2 * math.pi * k / 8)))
                       for k in range(9)]
                pts[-1] = (pts[-1][0], pts[0][1])
                movers.append(_disc_mover(0.35, pts, "loop"))
            out.append(_fam(f"circling-{n}-p{period:g}", f"{n} disc(s) circling across the "
                            f"line, one turn per {period:g} s", "circling",
                            {"circlers": n, "period": period}, moving=movers))
    return out


def _door(rng):
    out = []
    for period in (4.0, 6.0, 8.0, 10.0):
        wall = [rect(4.9, 0.0, 5.1, 4.2), rect(4.9, 5.8, 5.1, 10.0)]
        door = MovingObstacle(rect(4.85, -0.8, 5.15, 0.8), Trajectory(
            ((0.0, (0.0, 5.0)), (period / 2, (0.0, 6.7))), "pingpong"))
        out.append(_fam(f"door-p{period:g}", f"a door sliding open and shut across a gap "
                        f"every {period:g} s", "door", {"period": period}, wall,
                        moving=[door]))
    return out


def _clutter_movers(rng):
    out = []
    for density in (5, 10):
        for movers_n in (1, 2, 3):
            obstacles = []
            while len(obstacles) < density:
                c = rng.uniform(2.0, 8.0, 2)
                cand = random_polygon(rng, c, float(rng.uniform(0.3, 0.6)))
                if abs(c[1] - 5.0) < 0.1:
                    continue
                obstacles.append(cand)
            movers = [_box_mover(0.5, [(float(rng.uniform(0, 4)), (3.0 + 2.0 * i, 1.0)),
                                       (float(rng.uniform(0, 4)) + 10.0, (3.0 + 2.0 * i, 9.0))],
                                 "pingpong") for i in range(movers_n)]
            s = _fam(f"clutter-{density}-m{movers_n}", f"{density} static obstacles and "
                     f"{movers_n} crossing box(es)", "clutter",
                     {"obstacles": density, "movers": movers_n}, obstacles, moving=movers)
            out.append(s)
    return out


def _stop_and_go(rng):
    """A bar crossing toward the robot's lane stops just short of it and restarts as the
    robot passes (the motion a constant-velocity prediction gets wrong twice)."""
    out = []
    speed, half = 0.8, 0.6  # the bar: 0.3 m wide (x), 1.2 m long (y)
    for pause in (1.0, 2.0, 3.0):
        for offset in (0.2, 0.5):
            stop_t = 3.9 - pause  # restarts at 3.9 s, as the blind robot reaches x = 4.7
            y_stop = 5.0 - 0.2 - offset - half  # its top `offset` below the robot's side
            y0 = y_stop - speed * stop_t
            t_end = 3.9 + (9.0 - y_stop) / speed
            bar = MovingObstacle(rect(-0.15, -half, 0.15, half), Trajectory(
                ((0.0, (5.0, round(y0, 3))), (round(stop_t, 3), (5.0, round(y_stop, 3))),
                 (3.9, (5.0, round(y_stop, 3))), (round(t_end, 3), (5.0, 9.0))), "hold"))
            out.append(_fam(f"stop-go-p{pause:g}-o{offset:g}", f"a bar crossing at {speed:g} "
                            f"m/s stops {offset:g} m short of the robot's side for {pause:g} s "
                            f"and restarts", "stop-go", {"pause": pause, "offset": offset},
                            moving=[bar]))
    return out


def _zigzag(rng):
    """A disc coming head-on along the line in sharp 90-degree turns (legs at +-45
    degrees to the line)."""
    out = []
    for leg in (0.5, 1.0, 2.0):
        for speed in (0.6, 1.0):
            step = leg / math.sqrt(2)
            amp = step  # each leg moves it `step` across the line and back
            pts, x, y, t, k = [], 10.0, 5.0 - amp / 2, 0.0, 0
            while x > 1.0:
                pts.append((t, (x, y)))
                x, y, t = x - step, y + (amp if k % 2 == 0 else -amp), t + leg / speed
                k += 1
            pts.append((t, (x, y)))
            out.append(_fam(f"zigzag-l{leg:g}-v{speed:g}", f"a disc coming head-on at "
                            f"{speed:g} m/s in {leg:g} m legs with sharp turns", "zigzag",
                            {"leg": leg, "speed": speed},
                            moving=[_disc_mover(0.3, pts, "hold")]))
    return out


def _ramp(rng):
    """A box crossing the line that slows from 1.6 to 0.2 m/s as it reaches the robot's
    lane (and crawls on), or crawls at 0.2 m/s up to the lane and speeds up to 1.6 m/s
    through it, at a constant acceleration (sampled every 0.1 s); timed so that it is in
    the lane as the blind robot comes by."""
    out = []
    for accel in (0.5, 1.0):
        ramp_m = (1.6 ** 2 - 0.2 ** 2) / (2 * accel)
        for way in ("up", "down"):
            if way == "down":  # 1.6 m/s from y = 1, slowing to 0.2 m/s at y = 5
                legs = [(1.6, 0.0, 4.0 - ramp_m), (1.6, -accel, ramp_m), (0.2, 0.0, 4.0)]
                y0 = 1.0
            else:  # 0.2 m/s for 3 s up to y = 4.3, then speeding up to 1.6 m/s
                legs = [(0.2, 0.0, 0.6), (0.2, accel, ramp_m), (1.6, 0.0, 4.7 - ramp_m)]
                y0 = 3.7
            pts = _profile(y0, legs)
            word = "slowing down" if way == "down" else "speeding up"
            out.append(_fam(f"ramp-a{accel:g}-{way}", f"a box crossing the line {word} "
                            f"between 0.2 and 1.6 m/s at {accel:g} m/s^2 in the robot's lane",
                            "ramp", {"accel": accel if way == "up" else -accel},
                            moving=[_box_mover(0.6, pts, "hold")]))
    return out


def _profile(y0: float, legs, dt: float = 0.1) -> list:
    """Waypoints every ``dt`` of motion along +y from ``y0`` through legs of (initial
    speed, acceleration, distance)."""
    pts, t, y = [(0.0, (5.0, y0))], 0.0, y0
    for v0, a, dist in legs:
        if abs(a) < 1e-12:
            t, y = t + dist / v0, y + dist
            pts.append((t, (5.0, y)))
            continue
        v1 = math.sqrt(max(0.0, v0 * v0 + 2 * a * dist))
        dur = (v1 - v0) / a
        for k in range(1, math.ceil(dur / dt - 1e-9) + 1):
            tau = min(k * dt, dur)
            pts.append((t + tau, (5.0, y + v0 * tau + a * tau * tau / 2)))
        t, y = t + dur, y + dist
    return pts


def _turn_across(rng):
    """A disc coming the other way in the next lane (1.2 m to the robot's left) turns
    across the robot's path at ``x``."""
    out = []
    for x_turn in (4.0, 6.0):
        for speed in (0.6, 1.0):
            # it enters the robot's lane (centre at y = 5.5) as the blind robot reaches x
            t_turn = (x_turn - 0.8) - 0.7 / speed
            x0 = min(9.7, x_turn + speed * t_turn)
            t0 = t_turn - (x0 - x_turn) / speed  # > 0: it waits at x0 until then
            pts = [(round(t0, 3), (x0, 6.2)), (round(t_turn, 3), (x_turn, 6.2)),
                   (round(t_turn + 5.2 / speed, 3), (x_turn, 1.0))]
            out.append(_fam(f"turn-x{x_turn:g}-v{speed:g}", f"a disc coming the other way in "
                            f"the next lane at {speed:g} m/s turns across the robot's path at "
                            f"x = {x_turn:g}", "turn-across", {"turn_x": x_turn, "speed": speed},
                            moving=[_disc_mover(0.3, pts, "hold")]))
    return out


#: retimings tried per scene so that a blind robot is hit (see :func:`needing_avoidance`)
RETIME_TRIES = 40


def needing_avoidance(scenes, rng) -> list[Scene]:
    """Each dynamic scene as one that needs avoidance: if a blind robot driving the static
    shortest path at full speed arrives unhit (:mod:`benchmarks.world.blind`), every moving
    obstacle's timing is shifted by one common delay drawn from ``rng`` (up to
    :data:`RETIME_TRIES` draws, -6 to 6 s; the motion itself is unchanged) until the blind
    robot is hit, the start and goal are free at t = 0 and the space-time oracle still
    finds an arrival.  A scene no delay makes so is kept as it is and tagged ``control``.
    A delay may be negative (the obstacle is further along at t = 0); a looping or
    pingpong obstacle's delay is taken modulo its cycle, with its first waypoint at or
    before t = 0, so it is in its cycle from the start."""
    from benchmarks.world.oracle import earliest_arrival

    def retimed(s):
        delay = round(float(rng.uniform(-6.0, 6.0)), 2)
        return dataclasses.replace(
            s, moving_obstacles=tuple(_delayed(m, delay) for m in s.moving_obstacles),
            description=f"{s.description} (retimed by {delay:g} s: a blind robot is hit)")

    return [_until_blind_hit(s, retimed, lambda c: earliest_arrival(c).solvable)
            for s in scenes]


def _until_blind_hit(s: Scene, propose, valid=None) -> Scene:
    """``s`` if a blind robot driving its static shortest path is hit; else the first of
    up to :data:`RETIME_TRIES` proposals ``propose(s)`` that is valid at t = 0, has the
    blind robot hit and passes ``valid``; else ``s`` tagged ``control``."""
    from benchmarks.world.blind import blind_drive

    if not blind_drive(s).control:
        return s
    for _ in range(RETIME_TRIES):
        cand = propose(s)
        if _free_at_start(cand) and not blind_drive(cand).control and \
                (valid is None or valid(cand)):
            return cand
    return dataclasses.replace(s, tags=s.tags + ("control",))


def _delayed(m: MovingObstacle, delay: float) -> MovingObstacle:
    traj = m.trajectory
    first = traj.waypoints[0][0] + delay
    if traj.mode != "hold" and len(traj.waypoints) > 1:
        span = traj.waypoints[-1][0] - traj.waypoints[0][0]
        span *= 2 if traj.mode == "pingpong" else 1
        delay -= math.ceil(first / span) * span if first > 0 else 0.0
    wps = tuple((round(t + delay, 3), p) for t, p in traj.waypoints)
    return dataclasses.replace(m, trajectory=dataclasses.replace(traj, waypoints=wps))


def _free_at_start(s: Scene) -> bool:
    import yaml

    from benchmarks.errors import SceneError

    try:
        parse_scene(yaml.safe_load(dump_scene(s)), s.name)
    except SceneError:
        return False
    return True


def dynamic_families(rng) -> list[Scene]:
    """80 dynamic scenes in families, each with its parameters in the tags
    (``family:NAME``, ``speed:V``, ...): constant-velocity ones (crossers, head-on,
    overtaking, lanes, circling, door, clutter), random walkers, and motion a
    constant-velocity prediction gets wrong (stop-and-go, zig-zag, speeding up and
    slowing down, turning across the path); each retimed until it needs avoidance
    (:func:`needing_avoidance`)."""
    made = (_crossers(rng) + _head_on(rng) + _overtaking(rng) + _lanes(rng) + _crowd(rng)
            + _circling(rng) + _door(rng) + _clutter_movers(rng) + _stop_and_go(rng)
            + _zigzag(rng) + _ramp(rng) + _turn_across(rng))
    return needing_avoidance(made, np.random.default_rng([SEED, 99]))


# -- social: agents that react (the Social Force model) -----------------------------------
SOCIAL_SENSOR = Sensor(beams=16, max_range=5.0, beam_width_deg=15.0, noise_sigma=0.0,
                       perception=Perception.LIDAR)


#: the social scenes ``--preset quick`` runs (one per family)
SOCIAL_QUICK = {"crossing-8-1", "corridor-4-1", "group-3-o0", "toward-ahead-v0.6"}


def _social(name, desc, family, params, agents, obstacles=()):
    tags = (f"family:{family}",) + tuple(f"{k}:{v}" for k, v in params.items())
    tags += ("quick",) if name in SOCIAL_QUICK else ()
    return dataclasses.replace(scene("social", name, desc, obstacles, tags=tags,
                                     sensor=SOCIAL_SENSOR), agents=tuple(agents))


def _r(x) -> float:
    return round(float(x), 2)


def _crossing_flow(rng):
    """Pedestrians crossing the robot's line both ways (they leave at the far side)."""
    out = []
    for n in (4, 8, 12, 16):
        for rep in (1, 2):
            agents = []
            while len(agents) < n:
                up = len(agents) % 2 == 0
                x = _r(rng.uniform(2.5, 7.5))
                y0 = _r(rng.uniform(0.5, 2.0)) if up else _r(rng.uniform(8.0, 9.5))
                if any(math.dist((x, y0), a.start) < 0.7 for a in agents):
                    continue
                agents.append(Agent((x, y0), (_r(x + rng.uniform(-1, 1)), 9.7 if up else 0.3),
                                    _r(rng.uniform(0.9, 1.4))))
            out.append(_social(f"crossing-{n}-{rep}", f"{n} pedestrians crossing the line "
                               "both ways (Social Force, seeded)", "crossing", {"density": n},
                               agents))
    return out


def _corridor(rng):
    """A 3 m corridor along the robot's line with pedestrians walking both ways."""
    walls = [rect(0.0, 0.0, 10.0, 3.5), rect(0.0, 6.5, 10.0, 10.0)]
    out = []
    for n in (4, 8):
        for rep in (1, 2):
            agents = []
            while len(agents) < n:
                east = len(agents) % 2 == 0
                p = (_r(rng.uniform(2.0, 9.3)), _r(rng.uniform(4.2, 5.8)))
                if any(math.dist(p, a.start) < 0.7 for a in agents) or \
                        math.dist(p, (0.8, 5.0)) < 1.0 or math.dist(p, (9.2, 5.0)) < 0.8:
                    continue
                # goals 0.6 m or more from the walls (their repulsion keeps people off them)
                agents.append(Agent(p, (9.7 if east else 0.3, _r(rng.uniform(4.4, 5.6))),
                                    _r(rng.uniform(0.9, 1.4))))
            out.append(_social(f"corridor-{n}-{rep}", f"a 3 m corridor, {n} pedestrians "
                               "walking both ways (Social Force, seeded)", "corridor",
                               {"walkers": n}, agents, walls))
    return out


def _group(rng):
    """A group walking together toward the robot along its line."""
    out = []
    for size in (2, 3, 4):
        for offset in (0.0, 0.8):
            agents = [Agent((8.0 + 0.3 * (k % 2), _r(5.0 + offset + 0.7 * (k - (size - 1) / 2))),
                            (0.3, _r(5.0 + offset + 0.7 * (k - (size - 1) / 2))), 1.1, group=0)
                      for k in range(size)]
            out.append(_social(f"group-{size}-o{offset:g}", f"a group of {size} walking "
                               f"together toward the robot, {offset:g} m off its line",
                               "group", {"size": size, "offset": offset}, agents))
    return out


def _toward_robot(rng):
    """One pedestrian who walks toward the robot wherever it goes."""
    out = []
    for where, start in (("ahead", (8.0, 5.0)), ("side", (5.0, 8.5))):
        for speed in (0.6, 0.9):
            out.append(_social(f"toward-{where}-v{speed:g}", f"a pedestrian starting "
                               f"{where} walks toward the robot at {speed:g} m/s",
                               "toward-robot", {"speed": speed},
                               [Agent(start, start, speed, follows_robot=True)]))
    return out


def social(rng) -> list[Scene]:
    """22 scenes of pedestrians that react to each other, the walls and the robot, each
    moved until it needs avoidance (:func:`agents_needing_avoidance`)."""
    made = _crossing_flow(rng) + _corridor(rng) + _group(rng) + _toward_robot(rng)
    return agents_needing_avoidance(made, np.random.default_rng([SEED, 98]))


def agents_needing_avoidance(scenes, rng) -> list[Scene]:
    """The analogue of :func:`needing_avoidance` for agents, which have no timing to
    shift: if a blind robot driving the static shortest path at full speed arrives unhit
    (the agents simulated reacting to it, :mod:`benchmarks.world.blind`), every agent is
    moved by one common shift drawn from ``rng`` (up to :data:`RETIME_TRIES` draws, -3 to
    3 m along the robot's line, -1 to 1 m across it, starts within the room; a goal
    moves across with its start, and along too for an agent that follows the robot;
    an ``offset:`` tag follows) until the blind robot is hit and the scene is valid.  A
    scene no shift makes so is kept as it is and tagged ``control``."""
    def shifted(s):
        dx, dy = (round(float(rng.uniform(-w, w)), 2) for w in (3.0, 1.0))
        return dataclasses.replace(
            s, agents=tuple(_shifted(a, dx, dy) for a in s.agents),
            tags=tuple(_offset_tag(t, dy) for t in s.tags),
            description=f"{s.description} (agents moved by ({dx:g}, {dy:g}) m: a "
                        f"blind robot is hit)")

    return [_until_blind_hit(s, shifted) for s in scenes]


def _shifted(a: Agent, dx: float, dy: float) -> Agent:
    def inside(v):
        return _r(min(9.7, max(0.3, v)))

    start = (inside(a.start[0] + dx), inside(a.start[1] + dy))
    goal = start if a.follows_robot else (a.goal[0], inside(a.goal[1] + dy))
    return dataclasses.replace(a, start=start, goal=goal)


def _offset_tag(tag: str, dy: float) -> str:
    if not tag.startswith("offset:"):
        return tag
    return f"offset:{round(float(tag.split(':', 1)[1]) + dy, 2):g}"


# -- 3d -----------------------------------------------------------------------------------
WS3 = Workspace((0.0, 0.0, 0.0), (10.0, 10.0, 5.0))
ROBOT3 = Robot(BoxShape((-0.2, -0.2, -0.2), (0.2, 0.2, 0.2)))


def box(x0, y0, z0, x1, y1, z1) -> BoxShape:
    return BoxShape((float(x0), float(y0), float(z0)), (float(x1), float(y1), float(z1)))


def three_d(rng) -> list[Scene]:
    def s3(name, desc, obstacles, start=(0.8, 5.0, 2.5), goal=(9.2, 5.0, 2.5)):
        return scene("3d", name, desc, obstacles, robot=ROBOT3, start=start, goal=goal,
                     ws=WS3, sensor=None)

    pillars = []
    for i in range(4):
        for j in range(4):
            x, y = 2.0 + 2.0 * i, 2.0 + 2.0 * j
            pillars.append(box(x - 0.3, y - 0.3, 0.0, x + 0.3, y + 0.3, 5.0))
    floating = []
    while len(floating) < 12:
        c = rng.uniform([1.5, 0.5, 0.5], [8.5, 9.5, 4.5])
        h = rng.uniform(0.3, 0.9, 3)
        floating.append(box(*np.round(c - h, 3), *np.round(c + h, 3)))
    blobs = []
    for _ in range(8):
        c = rng.uniform([2.0, 2.0, 1.0], [8.0, 8.0, 4.0])
        pts = c + rng.normal(0, 0.5, (8, 3))
        blobs.append(ConvexShape(tuple(tuple(round(float(v), 4) for v in p) for p in pts)))
    big = Workspace((0.0, 0.0, 0.0), (20.0, 20.0, 10.0))
    start, goal = (0.8, 0.8, 0.8), (19.2, 19.2, 9.2)
    crowd = []
    while len(crowd) < 150:  # random boxes, none on the start or the goal
        c = rng.uniform([0.0, 0.0, 0.0], [20.0, 20.0, 10.0])
        h = rng.uniform(0.25, 1.0, 3)
        if any(np.all(np.abs(c - np.asarray(q)) < h + 0.6) for q in (start, goal)):
            continue
        lo, hi = np.maximum(c - h, 0.0), np.minimum(c + h, [20.0, 20.0, 10.0])
        crowd.append(box(*np.round(lo, 3), *np.round(hi, 3)))
    return [
        s3("open", "an empty volume", []),
        s3("wall-window", "a wall with a window near the ceiling",
           [box(4.8, 0.0, 0.0, 5.2, 10.0, 3.5), box(4.8, 0.0, 4.3, 5.2, 10.0, 5.0)]),
        s3("pillars", "a 4x4 forest of floor-to-ceiling pillars", pillars,
           start=(0.8, 0.8, 2.5), goal=(9.2, 9.2, 2.5)),
        s3("floating", "12 random floating boxes", floating),
        s3("blobs", "8 random convex point sets", blobs),
        scene("3d", "boxes150", "150 random boxes in a 20x20x10 m volume, corner to corner",
              crowd, robot=ROBOT3, start=start, goal=goal, ws=big, sensor=None),
    ]


# -- difficulty families (evidence issue): parameters in the tags ------------------------
#: the family members the quick preset runs (tag ``quick``): the first seed of each
#: parameter value, except in the clutter and bugtrap families (none: the quick sweep's
#: time budget; their hand-made scenes run); ``--preset full`` runs every member
QUICK = "quick"


def _member(set_name, family, params: dict, seed: int, desc, obstacles, quick=None,
            **kw) -> Scene:
    """A family scene, named and tagged by its parameters (``family:F``, ``name:value``);
    tagged ``quick`` when ``quick`` (default: the first seed)."""
    tags = [f"family:{family}"] + [f"{k}:{v}" for k, v in params.items()]
    if (seed == 0) if quick is None else quick:
        tags.append(QUICK)
    stem = "-".join(f"{k}{v}" for k, v in params.items())
    return scene(set_name, f"{family}-{stem}-s{seed}", desc, obstacles,
                 tags=tuple(tags) + tuple(kw.pop("tags", ())), **kw)


def clutter_family(rng) -> list[Scene]:
    """5 to 80 random polygons, 10 seeds each; even seeds convex, odd star-shaped."""
    out = []
    for count in (5, 10, 20, 40, 80):
        for seed in range(10):
            shape = "convex" if seed % 2 == 0 else "star"
            while True:
                obstacles = scatter_polygons(rng, count, (0.2, 0.5), 1.0, shape == "convex")
                s = _member("cluttered", "clutter", {"obstacles": count}, seed,
                            f"{count} random {shape} polygons", obstacles, quick=False,
                            start=(0.8, 0.8),
                            goal=(9.2, 9.2), tags=(shape,))
                if connected_2d(s):
                    out.append(s)
                    break
    return out


def narrow_family(rng) -> list[Scene]:
    """A passage through a wall, 1.05x to 3x the robot's width, square and L robots,
    5 seeds (the passage's height and the wall's thickness)."""
    out = []
    for robot_name, robot, width in (("square", SQUARE, 0.4), ("l", L_ROBOT, 0.5)):
        for factor in (1.05, 1.2, 1.5, 2.0, 3.0):
            for seed in range(5):
                gap, y = width * factor, float(rng.uniform(3.0, 7.0))
                t = float(rng.uniform(0.5, 2.5))
                walls = [rect(5 - t / 2, 0.0, 5 + t / 2, round(y - gap / 2, 4)),
                         rect(5 - t / 2, round(y + gap / 2, 4), 5 + t / 2, 10.0)]
                out.append(_member("narrow", "passage", {"width": factor, "robot": robot_name},
                                   seed,
                                   f"a {t:.2f} m long passage {gap:.3f} m wide ({factor}x the "
                                   f"{robot_name} robot's width)", walls, robot=robot,
                                   start=(1.0, 2.0), goal=(9.0, 8.0)))
    return out


def bugtrap_family(rng) -> list[Scene]:
    """A U open toward the start on the straight line: depth 1.5 to 6 m, mouth 0.6 to
    2.4 m, 2 seeds (the U's height on the line)."""
    out = []
    for depth in (1.5, 2.5, 3.5, 4.5, 6.0):
        for mouth in (0.6, 1.2, 2.4):
            for seed in range(2):
                t, y = 0.3, 5.0 + float(rng.uniform(-0.2, 0.2)) * mouth
                u = u_shape(8.0 - depth, y - mouth / 2 - t, 8.0, y + mouth / 2 + t, t, "left")
                out.append(_member("bugtrap", "trap", {"depth": depth, "mouth": mouth}, seed,
                                   f"a U {depth} m deep with a {mouth} m mouth toward the "
                                   "start", [u], quick=False))
    return out


#: what the hit-to-leave distance of a hit-and-leave planner adds to a block's thickness:
#: it hits at its following distance plus a step before the near face (the square robot's
#: circumradius 0.283 + clearance 0.1 + step 0.05) and crosses the m-line again at its
#: following distance (0.383) behind the far face: 0.816 m
_HIT_TO_LEAVE_EXTRA = 0.82


def thick_family(rng) -> list[Scene]:
    """One block across the line, 0.5x to 4x the 1 m sensor range thick, 6 seeds (its
    height and position across the line); and the control (0.05 and 0.1 m, drawn from
    their own generator so the others stay as they were): blocks whose hit-to-leave
    distance (thickness + :data:`_HIT_TO_LEAVE_EXTRA`) is below the sensor range, tagged
    ``below-range``, where a correct hit-and-leave planner must find its leave point."""
    out = []
    for ratio in (0.5, 1.0, 2.0, 3.0, 4.0):
        out += _thick_blocks(rng, ratio)
    control = np.random.default_rng([SEED, 5, 2])
    for ratio in (0.05, 0.1):
        assert ratio + _HIT_TO_LEAVE_EXTRA < THICK_SENSOR.max_range
        out += _thick_blocks(control, ratio, tags=("below-range",))
    return out


def _thick_blocks(rng, ratio: float, tags=()) -> list[Scene]:
    out = []
    for seed in range(6):
        h, y = float(rng.uniform(3.0, 7.0)), float(rng.uniform(4.0, 6.0))
        x0, x1 = 5.0 - ratio / 2, 5.0 + ratio / 2
        block = rect(x0, round(max(0.8, y - h / 2), 4), x1, round(min(9.2, y + h / 2), 4))
        out.append(_member("thick", "block", {"thickness": ratio}, seed,
                           f"a block {ratio}x the sensor range thick across the line",
                           [block], sensor=THICK_SENSOR, tags=tags))
    return out


def maze_family(rng) -> list[Scene]:
    """Perfect mazes of 4x4 to 16x16 cells, 5 seeds each."""
    out = []
    for n in (4, 6, 8, 10, 12, 14, 16):
        c = 10.0 / n
        for seed in range(5):
            out.append(_member("maze", "maze", {"cells": n}, seed, f"perfect maze of {n}x{n} "
                               f"cells ({c:.3f} m), walls 0.15 m", maze_walls(rng, n),
                               start=(c / 2, c / 2), goal=(10 - c / 2, 10 - c / 2)))
    return out


def scale_family(rng) -> list[Scene]:
    """The same density (20 convex polygons covering the same share of the area) in
    square workspaces of 10 m to 1 km, the robot's size fixed: how cost grows with size."""
    out = []
    for size in (10, 30, 100, 300, 1000):
        k = size / 10.0
        for seed in range(2):
            while True:  # a layout connected at 10 m stays connected scaled up (the gaps grow)
                base = scatter_polygons(rng, 20, (0.35, 0.8), 1.3, convex=True)
                if connected_2d(scene("scale", "probe", "", base, start=(0.8, 0.8),
                                      goal=(9.2, 9.2))):
                    break
            obstacles = [poly(np.asarray(p.vertices) * k) for p in base]
            out.append(_member("scale", "scale", {"size_m": size}, seed, f"20 convex polygons "
                               f"in a {size} m square", obstacles, start=(0.8 * k, 0.8 * k),
                               goal=(9.2 * k, 9.2 * k),
                               ws=Workspace((0.0, 0.0), (float(size), float(size)))))
    return out


def three_d_family(rng) -> list[Scene]:
    """5 to 80 random boxes in the 10x10x5 m volume, 6 seeds each, connected for the
    robot (checked on a 0.1 m grid of the analytically grown boxes)."""
    out = []
    start, goal = (0.8, 0.8, 0.8), (9.2, 9.2, 4.2)
    for count in (5, 10, 20, 40, 80):
        for seed in range(6):
            while True:
                boxes = []
                while len(boxes) < count:
                    c = rng.uniform([0.0, 0.0, 0.0], [10.0, 10.0, 5.0])
                    h = rng.uniform(0.2, 0.6, 3)
                    if any(np.all(np.abs(c - np.asarray(q)) < h + 0.5) for q in (start, goal)):
                        continue
                    lo = np.maximum(c - h, 0.0)
                    hi = np.minimum(c + h, [10.0, 10.0, 5.0])
                    boxes.append(box(*np.round(lo, 3), *np.round(hi, 3)))
                s = _member("3d", "boxes", {"boxes": count}, seed, f"{count} random boxes",
                            boxes, robot=ROBOT3, start=start, goal=goal, ws=WS3, sensor=None)
                if connected_3d(s):
                    out.append(s)
                    break
    return out


#: the noisy family's sensor levels: (misread probability per beam in all, noise sigma
#: m, dropout, specular, crosstalk rates); level 0 is the same unguarded robot with
#: faultless readings, the control (ours: the issue asks for three noisy levels)
NOISE_LEVELS = ((0.0, 0.0, 0.0, 0.0, 0.0), (0.05, 0.02, 0.02, 0.02, 0.01),
                (0.12, 0.05, 0.05, 0.05, 0.02), (0.3, 0.1, 0.15, 0.1, 0.05))
#: the layouts of the noisy family: (set, scene stem) from the generated sets; the
#: first of each source set is in the quick preset
NOISY_LAYOUTS = (("basic", ("wall", "open", "boxes", "diagonal", "discs", "l-robot",
                            "triangle-robot")),
                 ("cluttered", ("medium-1", "sparse-1", "sparse-2", "medium-2", "dense-1",
                                "dense-2")),
                 ("thick", ("block", "disc", "polygon", "two-blocks", "wide-block")),
                 ("dynamic", ("one-crosser", "wall-and-crosser", "two-crossers", "circling",
                              "traffic")))


def noisy_family(rng) -> list[Scene]:
    """The basic, cluttered, thick and dynamic layouts under an ultrasonic sensor that
    misreads (Gaussian noise, dropouts, specular reflections, crosstalk ghosts) and no
    bumper (``guard: false``: the robot drives on its readings, so a misreading can become
    a collision; paper 3.2 / 6.3.2), at four levels, the first faultless.  The map-based
    planners observe the moving obstacles through the same sonar (``perception:
    sonar``)."""
    del rng  # the layouts are the generated sets' own; the misreadings are per run
    index = {name: k for k, name in enumerate(SETS)}
    out = []
    for set_name, stems in NOISY_LAYOUTS:
        layouts = {sc.name.removeprefix(set_name + "-"): sc
                   for sc in SETS[set_name](np.random.default_rng([SEED, index[set_name]]))}
        for k, stem in enumerate(stems):
            base = layouts[stem]
            for level, (total, sigma, drop, spec, ghost) in enumerate(NOISE_LEVELS):
                # quick: the first layout of each set, faultless and at the highest level
                quick = k == 0 and level in (0, len(NOISE_LEVELS) - 1)
                sensor = dataclasses.replace(base.sensor, noise_sigma=sigma, dropout_rate=drop,
                                             specular_rate=spec, crosstalk_rate=ghost,
                                             guard=False, perception=Perception.SONAR)
                tags = ("family:noisy", f"misreads:{total}", f"layout:{set_name}-{stem}") + \
                    ((QUICK,) if quick else ())
                out.append(scene("noisy", f"{set_name}-{stem}-misreads{total}",
                                 f"{base.description}; a sonar that misreads {total:.0%} of "
                                 f"its beams (noise {sigma} m) and no bumper", base.obstacles,
                                 robot=base.robot, start=base.start, goal=base.goal,
                                 ws=base.workspace, sensor=sensor, tags=tags,
                                 moving=base.moving_obstacles))
    return out


def connected_3d(s: Scene, step: float = 0.1) -> bool:
    """Start and goal connected on a grid of free C-space (box obstacles, box robot)."""
    from scipy import ndimage

    lo, hi = np.asarray(s.workspace.min), np.asarray(s.workspace.max)
    axes = [np.arange(a, b + 1e-9, step) for a, b in zip(lo, hi)]
    free = np.ones([len(a) for a in axes], bool)
    r_lo, r_hi = np.asarray(s.robot.shape.min), np.asarray(s.robot.shape.max)
    for o in s.obstacles:
        a, b = np.asarray(o.min) - r_hi, np.asarray(o.max) - r_lo
        sl = tuple(slice(int(np.searchsorted(ax, x0, "left")),
                         int(np.searchsorted(ax, x1, "right"))) for ax, x0, x1 in zip(axes, a, b))
        free[sl] = False
    labels, _ = ndimage.label(free)
    cell = [tuple(int(round((q[d] - lo[d]) / step)) for d in range(3)) for q in (s.start, s.goal)]
    return bool(labels[cell[0]] and labels[cell[0]] == labels[cell[1]])


FAMILIES = {"cluttered": clutter_family, "narrow": narrow_family, "bugtrap": bugtrap_family,
            "thick": thick_family, "maze": maze_family, "3d": three_d_family,
            "scale": scale_family, "noisy": noisy_family}

SETS = {
    "basic": basic,
    "cluttered": cluttered,
    "maze": maze,
    "narrow": narrow,
    "bugtrap": bugtrap,
    "thick": thick,
    "dynamic": dynamic,
    "3d": three_d,
    "dynamic-families": dynamic_families,
    "scale": lambda rng: [],  # only its family
    "noisy": lambda rng: [],  # only its family (layouts of basic, cluttered and thick)
    "social": social,  # a set added later must not change the seeds of the others
    "se2": se2_slots,  # rigid bodies (scenes/generate_rigid.py)
    "se3": se3_windows,
}


def generate() -> dict[str, dict[str, str]]:
    """``{set: {file name: YAML text}}`` for every generated set."""
    out = {}
    for k, (set_name, make) in enumerate(SETS.items()):
        rng = np.random.default_rng([SEED, k])
        files = {}
        family = FAMILIES.get(set_name, lambda rng: [])
        for s in make(rng) + family(np.random.default_rng([SEED, k, 1])):
            text = "# generated by scenes/generate.py; edit the generator, not this file\n"
            text += dump_scene(s)
            # validate exactly as a user's file would be
            import yaml

            parse_scene(yaml.load(text, Loader=getattr(yaml, "CSafeLoader", yaml.SafeLoader)),
                        f"{set_name}/{s.name}.yaml")
            assert scene_to_dict(s)["name"] == s.name
            files[s.name.removeprefix(set_name + "-") + ".yaml"] = text
        out[set_name] = files
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true",
                    help="compare with the committed files instead of writing")
    args = ap.parse_args(argv)
    sets = generate()
    differ = []
    for set_name, files in sets.items():
        folder = ROOT / set_name
        folder.mkdir(exist_ok=True)
        for fname, text in files.items():
            f = folder / fname
            if args.check:
                if not f.exists() or f.read_text(encoding="utf-8") != text:
                    differ.append(str(f))
            else:
                f.write_text(text, encoding="utf-8")
        stale = {p.name for p in folder.glob("*.yaml")} - set(files)
        for name in sorted(stale):
            if args.check:
                differ.append(str(folder / name) + " (not generated)")
            else:
                (folder / name).unlink()
    if args.check:
        for d in differ:
            print(f"differs: {d}")
        return 1 if differ else 0
    print(f"wrote {sum(len(f) for f in sets.values())} scenes in {len(sets)} sets")
    return 0


if __name__ == "__main__":
    sys.exit(main())
