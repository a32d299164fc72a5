"""What crowd-navigation studies compare besides success: how close the robot came to the
people around it, how soon it would have hit one, and how it moved.

Every dynamic run (and the ``human`` row) is scored from its *timed trajectory*: the
robot's position as a piecewise-linear function of simulated time (the execution loop's
knots: each driven vertex at the time the robot reached it, and the end of each stand).
It is sampled every :data:`SAMPLE_S`; every moving obstacle that is present is taken at
the same times.

- ``min_distance_m`` : the least distance between the robot's outline and a moving
  obstacle's (0 when they overlap), exact for polygons (shapely), by branch and bound on
  the bounding discs' gaps, so only the pairs that can be nearest are measured exactly.
  CrowdNav's ``min_dist`` is the same quantity for discs.
- ``intimate_s`` : the time some moving obstacle is within :data:`INTIMATE_M` of the
  robot's outline (Hall's intimate distance, 0-45 cm: E. T. Hall, *The Hidden
  Dimension*, 1966), at the sampling's resolution.
- ``min_ttc_s`` : the least time to collision, each robot-obstacle pair extrapolated at
  its current velocities as bounding discs (conservative: discs enclose the outlines;
  exact for the disc-shaped pedestrians of crowd episodes up to the circle's polygon),
  capped at :data:`TTC_HORIZON_S` (no collision course within it).  0 means touching.
- ``path_irregularity`` : rad/m, the robot's heading changes (its first heading measured
  from the straight line to the goal) per metre driven: the "unnecessary turning per unit
  path length" of Guzzi, Giusti, Gambardella, Theraulaz & Di Caro, "Human-friendly robot
  navigation in dynamic environments", ICRA 2013 (there the minimal rotation is
  subtracted; for a robot that can move in any direction it is 0 on the straight line).
- ``jerk_mps3`` : the mean magnitude of the third finite difference of position sampled
  every :data:`JERK_STEP_S` (the pedestrian files' own sample period, so the recorded
  people and the robots are differenced alike), as SocNavBench's average jerk.

Ours: the choice of these five follows SocNavBench (Biswas et al., RA-L 2022) and
Arena-Rosnav (Kästner et al.); the definitions above are the ones this suite measures.
"""

from __future__ import annotations

import math

import numpy as np
import shapely

#: sampling of the timed trajectory (s)
SAMPLE_S = 0.02
#: Hall's intimate distance (m)
INTIMATE_M = 0.45
#: time to collision beyond this counts as none (s)
TTC_HORIZON_S = 10.0
#: the sample period the jerk is differenced over (s)
JERK_STEP_S = 0.4
#: pairs measured exactly per batch of the branch and bound
_BATCH = 512

FIELDS = ("min_distance_m", "intimate_s", "min_ttc_s", "path_irregularity", "jerk_mps3")


def timed_knots(pts, t: float, speed: float, until: float | None = None) -> list[tuple]:
    """``(t, x, y, ...)`` knots of driving ``pts`` from time ``t`` at ``speed``, standing
    at the last point until ``until`` (if later)."""
    out, tau = [(t, *map(float, pts[0]))], t
    for a, b in zip(pts, pts[1:]):
        d = math.dist(a, b)
        if d <= 1e-12:
            continue
        tau += d / speed
        out.append((tau, *map(float, b)))
    if until is not None and until > tau + 1e-12:
        out.append((until, *map(float, pts[-1])))
    return out


def crowd_metrics(scene, knots) -> dict:
    """The five quantities of the module docstring for a run of ``scene`` whose robot
    moved through ``knots`` (``(t, x, y)``, times non-decreasing)."""
    k = np.asarray(knots, dtype=float)
    if k.ndim != 2 or len(k) < 2 or scene.dim != 2:
        return dict.fromkeys(FIELDS, math.nan)
    times, where = _strictly_increasing(k[:, 0], k[:, 1:3])
    t_end = float(times[-1])
    grid = np.arange(times[0], t_end, SAMPLE_S)
    grid = np.append(grid[grid < t_end - 1e-9], t_end)
    robot = np.stack([np.interp(grid, times, where[:, j]) for j in (0, 1)], axis=1)
    out = {"path_irregularity": path_irregularity(where, scene.goal),
           "jerk_mps3": mean_jerk(times, where)}
    out.update(_proximity(scene, grid, robot))
    return out


def _strictly_increasing(times, where):
    """Knots with repeated times collapsed to their last position (a zero-time step)."""
    keep = np.append(np.diff(times) > 1e-12, True)
    times, where = times[keep], where[keep]
    if len(times) == 1:
        times, where = np.array([times[0], times[0] + SAMPLE_S]), np.vstack([where, where])
    return times, where


def path_irregularity(points, goal) -> float:
    """Heading changes per metre (rad/m), the first heading from the line to the goal."""
    p = np.asarray(points, dtype=float)
    d = np.diff(p, axis=0)
    d = d[np.linalg.norm(d, axis=1) > 1e-9]
    length = float(np.linalg.norm(d, axis=1).sum())
    if length <= 1e-9:
        return math.nan
    to_goal = np.asarray(goal, dtype=float)[:2] - p[0]
    heads = np.vstack([to_goal[None], d]) if np.linalg.norm(to_goal) > 1e-9 else d
    ang = np.arctan2(heads[:, 1], heads[:, 0])
    turn = np.abs((np.diff(ang) + math.pi) % (2 * math.pi) - math.pi)
    return float(turn.sum() / length)


def mean_jerk(times, points, step: float = JERK_STEP_S) -> float:
    """Mean |d³p/dt³| of the positions sampled every ``step`` (m/s³); NaN if the drive is
    shorter than four samples."""
    grid = np.arange(times[0], times[-1] + 1e-9, step)
    if len(grid) < 4:
        return math.nan
    p = np.stack([np.interp(grid, times, points[:, j]) for j in (0, 1)], axis=1)
    jerk = np.diff(p, n=3, axis=0) / step ** 3
    return float(np.linalg.norm(jerk, axis=1).mean())


def _disc(outline) -> tuple[np.ndarray, float]:
    """A disc enclosing the outline: centre its vertices' mean, radius the farthest one."""
    c = outline.mean(axis=0)
    return c, float(np.linalg.norm(outline - c, axis=1).max())


def _proximity(scene, grid, robot) -> dict:
    from ..world.scene import shape_points

    none = {"min_distance_m": math.nan, "intimate_s": 0.0, "min_ttc_s": TTC_HORIZON_S}
    movers = scene.moving_obstacles
    if not movers:
        return none
    r_outline = shape_points(scene.robot.shape)[:, :2]
    r_c, r_rad = _disc(r_outline)
    n = len(grid)
    dt = np.diff(grid, append=grid[-1] + SAMPLE_S)
    r_vel = np.diff(robot, axis=0, append=robot[-1:]) / dt[:, None]
    best, near, ttc = math.inf, np.zeros(n, dtype=bool), TTC_HORIZON_S
    pairs = []  # (lower bound, sample, obstacle index, offset)
    outlines = [shape_points(m.shape)[:, :2] for m in movers]
    for j, (m, o_outline) in enumerate(zip(movers, outlines)):
        o_c, o_rad = _disc(o_outline)
        centre = m.trajectory.positions(grid)[:, :2]
        here = m.present_mask(grid)
        rel = (centre + o_c) - (robot + r_c)
        gap = np.linalg.norm(rel, axis=1) - r_rad - o_rad
        o_vel = np.diff(centre, axis=0, append=centre[-1:]) / dt[:, None]
        both = here & np.append(here[1:], False)
        ttc = min(ttc, _min_ttc(rel[both], (o_vel - r_vel)[both], r_rad + o_rad))
        idx = np.flatnonzero(here)
        pairs.append((gap[idx], idx, np.full(len(idx), j), centre[idx] - robot[idx]))
    lb = np.concatenate([p[0] for p in pairs])
    if not len(lb):
        return none
    sample = np.concatenate([p[1] for p in pairs])
    which = np.concatenate([p[2] for p in pairs])
    offset = np.concatenate([p[3] for p in pairs])
    robot_poly = shapely.Polygon(r_outline)

    def exact(sel) -> np.ndarray:
        polys = [shapely.Polygon(outlines[w] + o) for w, o in zip(which[sel], offset[sel])]
        return shapely.distance(robot_poly, np.array(polys, dtype=object))

    # the pairs that can be within Hall's distance are measured exactly once, for both
    # measures; the others only while their bound can still beat the nearest so far
    close = np.flatnonzero(lb < INTIMATE_M)
    if len(close):
        d = exact(close)
        near[sample[close[d < INTIMATE_M]]] = True
        best = float(d.min())
    rest = np.flatnonzero(lb >= INTIMATE_M)
    rest = rest[np.argsort(lb[rest], kind="stable")]
    for s in range(0, len(rest), _BATCH):
        sel = rest[s:s + _BATCH]
        if lb[sel[0]] >= best:
            break
        best = min(best, float(exact(sel).min()))
    held = np.diff(grid, append=grid[-1])  # each sample stands for the time to the next
    return {"min_distance_m": max(0.0, best), "intimate_s": float(held[near].sum()),
            "min_ttc_s": float(ttc)}


def _min_ttc(p, v, radius: float) -> float:
    """Least τ >= 0 with |p + v τ| <= radius over the rows, capped at the horizon."""
    if not len(p):
        return TTC_HORIZON_S
    c = (p * p).sum(axis=1) - radius ** 2
    if (c <= 0).any():
        return 0.0
    a = (v * v).sum(axis=1)
    b = 2 * (p * v).sum(axis=1)
    disc = b * b - 4 * a * c
    ok = (a > 1e-12) & (disc >= 0) & (b < 0)
    if not ok.any():
        return TTC_HORIZON_S
    tau = (-b[ok] - np.sqrt(disc[ok])) / (2 * a[ok])
    return float(min(TTC_HORIZON_S, tau.min()))
