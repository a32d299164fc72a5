"""The crowd measures of a dynamic run (``benchmarks/harness/proximity.py``) from their
definitions, on motions whose values are worked out by hand, and the ``human`` row: a
recorded walk replayed and certified cycle by cycle (``benchmarks/harness/human.py``)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from benchmarks.harness.human import replay_human
from benchmarks.harness.proximity import (
    INTIMATE_M,
    TTC_HORIZON_S,
    _min_ttc,
    crowd_metrics,
    mean_jerk,
    path_irregularity,
    timed_knots,
)
from benchmarks.world.scene import (
    MovingObstacle,
    PolygonShape,
    RectangleShape,
    Robot,
    Scene,
    Trajectory,
    Workspace,
)

SQUARE = PolygonShape(((-0.25, -0.25), (0.25, -0.25), (0.25, 0.25), (-0.25, 0.25)))


def scene_with(movers, human=None) -> Scene:
    return Scene("t", Workspace((-1.0, -3.0), (12.0, 3.0)), Robot(SQUARE), (0.0, 0.0),
                 (10.0, 0.0), moving_obstacles=tuple(movers), human=human)


def standing(x: float, y: float, present=None) -> MovingObstacle:
    box = RectangleShape((-0.25, -0.25), (0.25, 0.25))
    return MovingObstacle(box, Trajectory(((0.0, (x, y)),), "hold"), present)


def straight_drive(speed: float = 1.0):
    """The robot from (0, 0) to (10, 0) at ``speed``, as the loop's knots."""
    return timed_knots([(0.0, 0.0), (10.0, 0.0)], 0.0, speed)


def test_minimum_distance_is_between_outlines():
    # squares of side 0.5 passing 1 m apart: 1 - 0.25 - 0.25
    m = crowd_metrics(scene_with([standing(5.0, 1.0)]), straight_drive())
    assert m["min_distance_m"] == pytest.approx(0.5, abs=1e-9)
    assert m["intimate_s"] == 0.0  # 0.5 m is outside Hall's 0.45 m
    # overlapping at some time: 0
    m = crowd_metrics(scene_with([standing(5.0, 0.3)]), straight_drive())
    assert m["min_distance_m"] == 0.0


def test_intimate_time_is_how_long_an_outline_is_within_45_cm():
    # 0.4 m apart vertically while the squares overlap in x (|dx| <= 0.5); beyond, the
    # corner distance sqrt((|dx| - 0.5)^2 + 0.4^2) stays under 0.45 while
    # |dx| < 0.5 + sqrt(0.45^2 - 0.4^2): at 1 m/s, twice that many seconds
    m = crowd_metrics(scene_with([standing(5.0, 0.9)]), straight_drive())
    expected = 2 * (0.5 + math.sqrt(INTIMATE_M ** 2 - 0.4 ** 2))
    assert m["intimate_s"] == pytest.approx(expected, abs=0.05)
    assert m["min_distance_m"] == pytest.approx(0.4, abs=1e-9)
    # an obstacle present only while the robot is far from it is near nobody
    m = crowd_metrics(scene_with([standing(5.0, 0.9, present=(0.0, 2.0))]), straight_drive())
    assert m["intimate_s"] == 0.0 and m["min_distance_m"] == pytest.approx(
        math.hypot(5.0 - 2.0 - 0.5, 0.4), abs=0.03)


def test_time_to_collision_of_discs_at_their_velocities():
    # 5 m apart closing at 2 m/s, radii summing to 1: they touch after 2 s
    assert _min_ttc(np.array([[5.0, 0.0]]), np.array([[-2.0, 0.0]]), 1.0) == pytest.approx(2.0)
    # moving apart, or passing wide: none within the horizon
    assert _min_ttc(np.array([[5.0, 0.0]]), np.array([[2.0, 0.0]]), 1.0) == TTC_HORIZON_S
    assert _min_ttc(np.array([[5.0, 3.0]]), np.array([[-2.0, 0.0]]), 1.0) == TTC_HORIZON_S
    # touching now: 0
    assert _min_ttc(np.array([[0.5, 0.0]]), np.array([[0.0, 0.0]]), 1.0) == 0.0
    # through a drive: a standing square 5 m ahead on the line is hit at t = 4.5 s, so
    # from t = 0 its time to collision is 5 - 0.25*sqrt(2)*2 (the discs' radii)
    m = crowd_metrics(scene_with([standing(5.0, 0.0)]), straight_drive())
    assert m["min_ttc_s"] == 0.0
    m = crowd_metrics(scene_with([standing(5.0, 2.0)]), straight_drive())
    assert m["min_ttc_s"] == TTC_HORIZON_S


def test_path_irregularity_counts_every_heading_change_per_metre():
    # goal (1, 1): the first heading (along x) is 45 degrees off the line to the goal,
    # then a 90-degree turn; 2 m driven
    assert path_irregularity([(0, 0), (1, 0), (1, 1)], (1, 1)) == pytest.approx(
        (math.pi / 4 + math.pi / 2) / 2)
    assert path_irregularity([(0, 0), (2, 0), (5, 0)], (5, 0)) == 0.0


def test_jerk_is_the_third_derivative():
    t = np.arange(0.0, 4.01, 0.1)
    line = np.stack([2 * t, 0 * t], axis=1)
    assert mean_jerk(t, line) == pytest.approx(0.0, abs=1e-9)
    cubic = np.stack([t ** 3, 0 * t], axis=1)  # third differences of t^3 are exact: 6
    assert mean_jerk(t, cubic) == pytest.approx(6.0, rel=0.05)


def test_standing_still_is_part_of_the_timed_drive():
    knots = timed_knots([(0.0, 0.0), (0.05, 0.0)], 1.0, 1.0, until=1.1)
    assert knots == [(1.0, 0.0, 0.0), (1.05, 0.05, 0.0), (1.1, 0.05, 0.0)]


def test_the_human_row_replays_its_walk_and_counts_colliding_cycles():
    # the walk along y = 0 at 1 m/s over a square standing at x = 2.05: the squares
    # overlap while 1.55 < t < 2.55, i.e. in the cycles [1.5, 1.6] ... [2.5, 2.6]
    walk = Trajectory(((0.0, (0.0, 0.0)), (4.0, (4.0, 0.0)), (6.0, (10.0, 0.0))), "hold")
    s = scene_with([standing(2.05, 0.0)], human=walk)
    res = replay_human(s)
    assert res.collisions == 11 and res.collision_cycles == list(range(15, 26))
    assert res.reached and res.sim_time_s == 6.0 and res.perception == "recorded"
    assert res.stopped_s == 0.0
    # the same walk past a square 1 m off its line: no collision, 0.5 m at the closest
    clear = scene_with([standing(2.05, 1.0)], human=walk)
    res = replay_human(clear)
    assert res.collisions == 0
    assert crowd_metrics(clear, res.knots)["min_distance_m"] == pytest.approx(0.5)


def test_the_crowded_cycles_are_timed_apart():
    from benchmarks.harness.dynamic import CROWDED, DynamicResult

    res = DynamicResult(cycles=[0.01] * 90 + [0.05] * 10, in_range=[5] * 90 + [CROWDED] * 10)
    stats = res.cycle_stats(0.1)
    assert stats["cycle_p95_crowded_s"] == pytest.approx(0.05) and stats["max_in_range"] == 30
    assert stats["cycle_p95_s"] == pytest.approx(0.05)  # 10 of 100 cycles: within the 5%
    quiet = DynamicResult(cycles=[0.01] * 10, in_range=[CROWDED - 1] * 10).cycle_stats(0.1)
    assert math.isnan(quiet["cycle_p95_crowded_s"]) and quiet["max_in_range"] == CROWDED - 1


def test_the_crowd_table_counts_every_drive_a_killed_one_included():
    from benchmarks.harness.records import RunStatus
    from benchmarks.report.crowds import crowd_rows

    from support import dynamic_run, rec

    drove = dynamic_run("dwa", 0, "failed", collisions=2)
    drove.min_distance_m, drove.min_ttc_s = 0.0, 0.0
    killed = rec("dwa", "dynamic", "timeout", index=1)  # no drive recorded: not dynamic
    assert not killed.dynamic and killed.status is RunStatus.TIMEOUT
    (row,) = crowd_rows([drove, killed], ["dwa"])
    assert row[:4] == ["dwa", 2, "0%", 1]
