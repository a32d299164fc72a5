"""The local map (paper 6.2.3): sub-goals, windowed replanning around sensed obstacles."""

from __future__ import annotations

import math

import numpy as np
import pytest

from potplan import PlanningGeometry, PotentialAStarConfig
from potplan.globalmap.geometry import path_length
from potplan.globalmap.pipeline import GeometryChecker, modify_obstacles
from potplan.localmap import SpaceTimeLocalMap, split_into_subgoals
from potplan.localmap import local_map as LocalMap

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
    assert isinstance(lm, SpaceTimeLocalMap) and lm.plan_global((1.05, 5.05), (9.05, 5.05))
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
    assert len(lm.subgoals) == math.ceil(path_length(lm.global_path) / spacing)
    gaps = np.diff(np.asarray([lm.global_path[0]] + lm.subgoals), axis=0)
    assert (np.linalg.norm(gaps, axis=1) <= spacing + 1e-9).all()


# -- one protocol, one class per method, the config's enum picks from a table ----------------
def test_the_config_picks_the_local_planner_from_the_table():
    from potplan.localmap import (
        LOCAL_PLANNERS,
        LocalPlanner,
        LocalSearch,
        SnapshotLocalMap,
        SweptRegionLocalMap,
        local_planner_class,
    )

    geo = PlanningGeometry((), ROBOT, (0, 0), (10, 10))
    picked = {name: type(LocalMap(geo, PotentialAStarConfig(resolution=0.1, **kw)))
              for name, kw in {"paper": PAPER, "swept": {"local_search": "swept"},
                               "spacetime": {}}.items()}
    assert picked == {"paper": SnapshotLocalMap, "swept": SweptRegionLocalMap,
                      "spacetime": SpaceTimeLocalMap}
    assert set(LOCAL_PLANNERS) == set(LocalSearch)
    # the space-time search is 2D: a 3D workspace gets the swept-region map
    assert local_planner_class(PotentialAStarConfig(), 3) is SweptRegionLocalMap
    assert local_planner_class(PotentialAStarConfig(**PAPER), 3) is SnapshotLocalMap
    for cls in picked.values():
        assert isinstance(cls(geo, PotentialAStarConfig(resolution=0.1)), LocalPlanner)
    cube = np.array([[x, y, z] for x in (-0.2, 0.2) for y in (-0.2, 0.2) for z in (-0.2, 0.2)])
    with pytest.raises(ValueError, match="not 3D"):
        SpaceTimeLocalMap(PlanningGeometry((), cube, (0, 0, 0), (4, 4, 4)),
                          PotentialAStarConfig(resolution=0.5))


def test_the_papers_snapshot_map_ignores_the_prediction_of_a_moving_obstacle():
    # the same crosser seen twice: the paper's map plans around where it is, the
    # swept-region map (ours) around where it may be over the horizon
    from potplan.localmap import SnapshotLocalMap, SweptRegionLocalMap

    geo = PlanningGeometry((), ROBOT, (0, 0), (10, 10))
    config = PotentialAStarConfig(resolution=0.1, subgoal_spacing=2.0)
    paths = {}
    for cls in (SnapshotLocalMap, SweptRegionLocalMap):
        lm = cls(geo, config)
        assert lm.plan_global((1.0, 5.0), (9.0, 5.0))
        lm.step((1.0, 5.0), [], 0.0)
        from potplan.problem import Observation
        lm.step((1.0, 5.0), [Observation(0, box(2.0, 6.1, 0.3))], 0.1)
        m = lm.step((1.0, 5.0), [Observation(0, box(2.0, 6.0, 0.3))], 0.2)  # 1 m/s down
        assert m.status == "move"
        paths[cls.__name__] = [(1.0, 5.0)] + m.local_path
    snapshot, swept = paths["SnapshotLocalMap"], paths["SweptRegionLocalMap"]
    # the crosser now (y 5.7 to 6.3) and where it may be within the 1 s horizon (down to
    # y 4.7): the paper's map keeps the straight line through that region, ours does not
    region = GeometryChecker(modify_obstacles(PlanningGeometry(
        (np.array([[1.7, 4.7], [2.3, 4.7], [2.3, 6.3], [1.7, 6.3]]),), ROBOT, (0, 0),
        (10, 10)))[0], (0, 0), (10, 10))
    assert not all(region.segment_free(a, b) for a, b in zip(snapshot, snapshot[1:]))
    assert all(region.segment_free(a, b) for a, b in zip(swept, swept[1:]))


def test_the_flat_names_of_0_1_still_import_for_one_release():
    import importlib
    import sys

    import potplan.globalmap.pipeline
    import potplan.localmap

    for old in ("potplan.pipeline", "potplan.local"):
        sys.modules.pop(old, None)
    with pytest.warns(DeprecationWarning, match="potplan.pipeline moved to"):
        old = importlib.import_module("potplan.pipeline")
    assert old is potplan.globalmap.pipeline
    assert old.__spec__.name == "potplan.globalmap.pipeline"  # its own spec is kept
    with pytest.warns(DeprecationWarning):
        from potplan.local import LocalMap as Old
    assert Old is potplan.localmap.local_map
