"""Replaying the ``human`` row (:mod:`baselines.human`): the recorded walk of the person a
crowd episode's robot replaces, scored as a dynamic run.

The walk is cut into the execution loop's control cycles; within a cycle it is straight
between the recorded samples (they are 0.4 s apart, a whole number of 0.1 s cycles, so a
cycle's motion is one straight piece at constant speed).  Each piece is certified with the
exact swept test against the static obstacles and the other pedestrians' motion over the
same interval, as a robot's drive is (:func:`benchmarks.harness.dynamic.certify_cycle`):
a cycle with a failing piece counts as one collision.  People walk close together (in
groups, shoulder to shoulder), so discs of the crowd radius can overlap where the people
did not touch: the human row's collisions measure the disc model as much as the person.
The person is not bound by the robot's model (its speed limit): the record's perception
is ``recorded`` and it has no compute.
"""

from __future__ import annotations

import math

from ..world.collision import CollisionWorld
from .dynamic import DynamicConfig, DynamicEnd, DynamicResult


def replay_human(scene, cfg: DynamicConfig | None = None) -> DynamicResult:
    """Score ``scene.human`` (required) as a drive of the execution loop's cycles."""
    cfg = cfg or DynamicConfig()
    walk = scene.human
    world = CollisionWorld(scene)
    dt = cfg.control_period_s
    end = float(walk.waypoints[-1][0])
    res = DynamicResult(trajectory=[tuple(scene.start)], cycle_positions=[tuple(scene.start)],
                        knots=[(0.0, *map(float, scene.start))], perception="recorded")
    n = max(1, math.ceil(end / dt - 1e-9))
    for k in range(n):
        t0, t1 = k * dt, min((k + 1) * dt, end)
        ok = True
        for a, b in walk.linear_pieces(t0, t1):
            p, q = walk.position(a), walk.position(b)
            ok = world.segment_valid(tuple(p), tuple(q), a, b) and ok
            if math.dist(p, q) <= 1e-12:
                res.stopped_s += b - a
            else:
                res.trajectory.append(tuple(map(float, q)))
            res.knots.append((b, *map(float, q)))
        if not ok:
            res.collisions += 1
            res.collision_cycles.append(k)
        res.cycle_positions.append(tuple(map(float, walk.position(t1))))
    res.sim_time_s = end
    res.reached, res.end = True, DynamicEnd.REACHED
    if res.collisions:
        res.message = (f"the recorded walk overlaps another pedestrian's disc in "
                       f"{res.collisions} control cycles")
    return res
