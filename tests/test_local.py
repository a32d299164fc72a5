"""The local map (paper 6.2.3): sub-goals, windowed replanning around sensed obstacles."""

from __future__ import annotations

import math

import numpy as np
import pytest

from potplan import PlanningGeometry, PotentialAStarConfig
from potplan.local import LocalMap, split_into_subgoals
from potplan.pipeline import GeometryChecker, modify_obstacles

ROBOT = np.array([[-0.2, -0.2], [0.2, -0.2], [0.2, 0.2], [-0.2, 0.2]])
WALL = np.array([[4.0, 0.0], [6.0, 0.0], [6.0, 6.0], [4.0, 6.0]])


def box(cx, cy, h=0.5):
    return np.array([[cx - h, cy - h], [cx + h, cy - h], [cx + h, cy + h], [cx - h, cy + h]])


def test_subgoals_are_spaced_along_the_path_and_end_at_the_goal():
    pts = [(0.0, 0.0), (6.0, 0.0), (6.0, 4.0)]
    sg = split_into_subgoals(pts, 3.0)
    assert len(sg) == 4 and sg[-1] == (6.0, 4.0)
    assert sg[0] == (2.5, 0.0)


def run(lm, start, obstacles_at, speed=1.0, dt=0.1, steps=600):
    """A minimal execution loop: move toward the waypoint at the speed limit."""
    q = tuple(start)
    trace = [q]
    for k in range(steps):
        m = lm.step(q, obstacles_at(k * dt), k * dt)
        if m.status == "arrived":
            return trace, True
        if m.status == "failed":
            return trace, False
        w = np.asarray(m.waypoint)
        d = w - np.asarray(q)
        dist = float(np.linalg.norm(d))
        step = min(dist, speed * dt)
        q = tuple(np.asarray(q) + (d / dist * step if dist > 0 else 0))
        if dist <= speed * dt:
            q = tuple(w)
        trace.append(q)
    return trace, False


def test_static_run_reaches_the_goal_along_subgoals():
    lm = LocalMap(PlanningGeometry((WALL,), ROBOT, (0, 0), (10, 10)),
                  PotentialAStarConfig(resolution=0.1))
    assert lm.plan_global((1.0, 1.0), (9.0, 1.0))
    assert len(lm.subgoals) >= 3
    trace, ok = run(lm, (1.0, 1.0), lambda t: [])
    assert ok and trace[-1] == (9.0, 1.0)
    checker = GeometryChecker([p for ps in modify_obstacles(lm.geometry) for p in ps],
                              (0, 0), (10, 10))
    assert all(checker.segment_free(a, b) for a, b in zip(trace, trace[1:]))
    timing = lm.timing()
    assert timing["cycles"] == len(trace) and timing["max_s"] > 0


PAPER = {"prediction_horizon_s": 0.0}  # the paper's local map as written (6.2.3)


def test_sensed_obstacle_on_the_path_triggers_a_replan_around_it():
    lm = LocalMap(PlanningGeometry((), ROBOT, (0, 0), (10, 10)),
                  PotentialAStarConfig(resolution=0.1, subgoal_spacing=2.0, **PAPER))
    assert lm.plan_global((1.0, 5.0), (9.0, 5.0))
    first = lm.step((1.0, 5.0), [], 0.0)
    assert first.replanned
    blocker = box(2.5, 5.0)  # appears across the straight local path
    m = lm.step((1.0, 5.0), [blocker], 0.1)
    assert m.replanned and m.status == "move"
    grown = GeometryChecker(modify_obstacles(PlanningGeometry((blocker,), ROBOT, (0, 0),
                                                              (10, 10)))[0], (0, 0), (10, 10))
    pts = [(1.0, 5.0)] + m.local_path
    assert all(grown.segment_free(a, b) for a, b in zip(pts, pts[1:]))
    # unchanged surroundings: the local path is kept, no replan
    again = lm.step((1.0, 5.0), [blocker], 0.2)
    assert not again.replanned


def test_the_space_time_plan_is_kept_while_the_robot_follows_it():
    lm = LocalMap(PlanningGeometry((), ROBOT, (0, 0), (10, 10)),
                  PotentialAStarConfig(resolution=0.1, subgoal_spacing=2.0))
    assert lm.spacetime and lm.plan_global((1.05, 5.05), (9.05, 5.05))
    first = lm.step((1.05, 5.05), [], 0.0)
    assert first.replanned and first.status == "move"
    followed = lm.step(first.waypoint, [], 0.1)
    assert not followed.replanned
    blocker = box(first.waypoint[0] + 0.9, 5.05)  # appears across the way
    moved = lm.step(followed.waypoint, [blocker], 0.2)
    assert moved.replanned


@pytest.mark.parametrize("extra", [PAPER, {}], ids=["paper", "spacetime"])
def test_occupied_subgoal_is_moved_between_previous_and_next(extra):
    lm = LocalMap(PlanningGeometry((), ROBOT, (0, 0), (10, 10)),
                  PotentialAStarConfig(resolution=0.1, subgoal_spacing=2.0, **extra))
    lm.plan_global((1.0, 5.0), (9.0, 5.0))
    target = lm.subgoals[0]
    m = lm.step((1.0, 5.0), [box(*target, h=0.3)], 0.0)
    assert m.status == "move"
    new = lm.subgoals[0]
    assert new != target and math.dist(new, target) < 2.5
    assert 1.0 <= new[0] <= lm.subgoals[1][0]


def test_moving_obstacle_crossing_the_path_is_avoided():
    lm = LocalMap(PlanningGeometry((), ROBOT, (0, 0), (10, 10)),
                  PotentialAStarConfig(resolution=0.1, subgoal_spacing=2.0))
    lm.plan_global((1.0, 5.0), (9.0, 5.0))

    def obstacles_at(t):  # a box sweeping down across the straight line at x = 5
        return [box(5.0, 9.0 - 0.5 * t, 0.4)]

    trace, ok = run(lm, (1.0, 5.0), obstacles_at, speed=1.0, dt=0.1)
    assert ok
    assert lm.replans >= 2
    for k, q in enumerate(trace):  # the robot never overlapped the box when it was there
        b = obstacles_at(k * 0.1)[0]
        r = ROBOT + np.asarray(q)
        overlap = (r[:, 0].max() > b[:, 0].min() and r[:, 0].min() < b[:, 0].max() and
                   r[:, 1].max() > b[:, 1].min() and r[:, 1].min() < b[:, 1].max())
        assert not overlap, (k, q)


def test_no_global_path_fails_honestly():
    closed = np.array([[4.0, 0.0], [6.0, 0.0], [6.0, 10.0], [4.0, 10.0]])
    lm = LocalMap(PlanningGeometry((closed,), ROBOT, (0, 0), (10, 10)))
    assert not lm.plan_global((1.0, 5.0), (9.0, 5.0))
    assert lm.step((1.0, 5.0), [], 0.0).status == "failed"


@pytest.mark.parametrize("spacing", [1.0, 3.0])
def test_subgoal_count_follows_the_spacing(spacing):
    lm = LocalMap(PlanningGeometry((), ROBOT, (0, 0), (10, 10)),
                  PotentialAStarConfig(resolution=0.1, subgoal_spacing=spacing))
    lm.plan_global((1.0, 5.0), (9.0, 5.0))
    from potplan.local import path_length

    assert len(lm.subgoals) == math.ceil(path_length(lm.global_path) / spacing)
    gaps = np.diff(np.asarray([lm.global_path[0]] + lm.subgoals), axis=0)
    assert (np.linalg.norm(gaps, axis=1) <= spacing + 1e-9).all()
