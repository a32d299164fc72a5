"""The execution loop among moving obstacles driven by every kind of planner (the
paper's local map and ours, OMPL replanning, reactive controllers, DWA), through the
harness's ``execute`` as a sweep runs it, with figures worked out by hand.

Two scenes, both a 10 m room, a 0.4 m square robot from (1, 1) to (9, 1) at 1 m/s and
a 0.1 s control period:

- **far**: one box moving along y = 8, 7 m from the robot's line; nothing ever blocks
  the straight line, so the oracle's earliest arrival is 8 m / 1 m/s = 8.0 s (80
  cycles; it has no acceleration limit).  Under the loop's robot model (from rest,
  2.5 m/s^2: 0.25 m/s more per cycle) the straight line takes 82 cycles: 0.025 + 0.05 +
  0.075 = 0.15 m in the first three, then 1 m/s: 7.8 m in 78 more, and the last 0.05 m
  in the 82nd (a command beyond the model is clamped; the clamped drive passes through
  the goal and ends there).
- **bar**: a bar wider than the room (0.8 m thick) sweeping up from y = -9 to y = 11 in
  0.5 s (40 m/s).  The robot (half-size 0.2) overlaps it while the bar's centre is
  within 0.6 m of the robot's: with the robot at y = 1 + s*t for any speed |s| <= 1, the
  overlap begins at t = 9.4 / (40 - s), within [0.229, 0.241] s, and ends at
  t = 10.6 / (40 - s), within [0.258, 0.272] s: inside the cycle [0.2, 0.3] s whatever
  the planner does, so every planner collides in exactly 1 control cycle, and no
  collision-free arrival exists (the oracle finds none).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import yaml

from benchmarks.harness.execute import execute
from benchmarks.harness.records import RunSpec, RunStatus

ROOM = {
    "workspace": {"min": [0, 0], "max": [10, 10]},
    "robot": {"polygon": [[-0.2, -0.2], [0.2, -0.2], [0.2, 0.2], [-0.2, 0.2]]},
    "start": [1.0, 1.0],
    "goal": [9.0, 1.0],
    "obstacles": [],
    "sensor": {"beams": 16, "max_range": 2.0, "beam_width_deg": 15.0, "noise_sigma": 0.0},
}
FAR = {**ROOM, "name": "far-mover", "moving_obstacles": [
    {"shape": {"rectangle": {"min": [-0.3, -0.3], "max": [0.3, 0.3]}},
     "trajectory": {"waypoints": [[0.0, 1.0, 8.0], [8.0, 9.0, 8.0]], "mode": "hold"}}]}
BAR = {**ROOM, "name": "bar-sweep", "moving_obstacles": [
    {"shape": {"rectangle": {"min": [-1.0, -0.4], "max": [11.0, 0.4]}},
     "trajectory": {"waypoints": [[0.0, 0.0, -9.0], [0.5, 0.0, 11.0]], "mode": "hold",
                    "max_speed": 40.0}}]}

STRAIGHT_S = 8.0  # 8 m at 1 m/s
FROM_REST_S = 8.2  # the same under the robot model: 82 cycles (module docstring)
PERIOD_S = 0.1

#: one planner of each kind the loop dispatches on (and both potplan local maps)
KINDS = {
    "potplan-paper": "grid (the paper's snapshot sub-goal map, 6.2.3)",
    "potplan": "grid (our space-time local map)",
    "rrtconnect": "sampling (OMPL, replans when the path ahead is blocked)",
    "bug2": "reactive (range sensor)",
    "himm": "reactive (histogram grid)",
    "dwa": "local (Dynamic Window Approach)",
}
#: planners that drive the straight line at full speed when nothing is in the way
STRAIGHT = {"bug2", "himm"}


@pytest.fixture(scope="module")
def scenes(tmp_path_factory):
    folder = tmp_path_factory.mktemp("dynamic-kinds")
    paths = {}
    for data in (FAR, BAR):
        path = folder / f"{data['name']}.yaml"
        path.write_text(yaml.safe_dump(data))
        paths[data["name"]] = str(path)
    return paths


def drive(scenes, name, planner):
    return execute(RunSpec(scenes[name], planner, 0, 7, 60.0, 4096, "dynamic",
                           f"{name}.yaml"))


@pytest.mark.parametrize("planner", KINDS)
def test_every_kind_arrives_no_sooner_than_the_straight_line_and_no_later_than_it_stood(
        scenes, planner):
    r = drive(scenes, "far-mover", planner)
    assert r.dynamic and r.status is RunStatus.SOLVED and r.certified, r.message
    assert r.collisions == 0
    assert r.oracle_arrival_s == pytest.approx(STRAIGHT_S, abs=1e-9)  # the oracle's grid line
    arrival = r.sim_time_s
    assert r.arrival_ratio == pytest.approx(arrival / STRAIGHT_S)
    assert arrival >= STRAIGHT_S - 1e-9 and r.length_m >= STRAIGHT_S - 1e-9
    # at most 1 m/s while moving: the time driven plus the time stood is at most the
    # time it took (a robot slowing down, as DWA's does, drives slower than 1 m/s); to
    # 1e-5 s: the simulated clock is a sum of 0.1 s steps (7.999999999999988 after 80)
    assert r.length_m + r.stopped_s <= arrival + 1e-5
    assert r.stopped_fraction == pytest.approx(r.stopped_s / arrival)
    cycles = round(arrival / PERIOD_S)
    assert arrival == pytest.approx(cycles * PERIOD_S)  # whole control cycles
    assert len(r.cycle_positions) == cycles + 1  # where it was at each cycle's start and end
    assert r.cycle_positions[0] == [1.0, 1.0] and r.cycle_positions[-1] == [9.0, 1.0]
    assert 0 < r.cycle_p95_s <= r.cycle_max_s and r.control_period_s == PERIOD_S
    # one robot model for every kind: from rest, each cycle's velocity (its displacement
    # over the period) at most 1 m/s and within 2.5 m/s^2 * 0.1 s of the last one (the
    # arrival cycle ends at the goal: it is cut short there)
    v = np.diff(np.asarray(r.cycle_positions), axis=0) / PERIOD_S
    change = np.linalg.norm(np.diff(np.vstack([[0.0, 0.0], v[:-1]]), axis=0), axis=1)
    assert change.max() <= 0.25 + 1e-6 and np.linalg.norm(v, axis=1).max() <= 1.0 + 1e-6
    if planner in STRAIGHT:  # hand-computed: 82 cycles from rest, never standing
        assert cycles == 82 and r.arrival_ratio == pytest.approx(FROM_REST_S / STRAIGHT_S)
        assert r.length_m == pytest.approx(STRAIGHT_S) and r.stopped_s < 1e-5
    # nothing came near, and no planner here waits without cause: within 20% of the line
    # driven from rest (a grid path's corners and an RRT's detour are clamped turns)
    assert arrival <= 1.2 * FROM_REST_S + 1e-9, (planner, arrival)


@pytest.mark.parametrize("planner", KINDS)
def test_every_kind_collides_in_exactly_the_one_cycle_worked_out_by_hand(scenes, planner):
    r = drive(scenes, "bar-sweep", planner)
    assert r.dynamic and r.collisions == 1, (planner, r.collisions, r.message)
    # a run with a colliding cycle is a failure whatever it did after
    assert r.status is RunStatus.FAILED and r.reason_code == "collision"
    assert not r.certified and "1 colliding control cycles" in r.message
    assert math.isnan(r.oracle_arrival_s) and math.isnan(r.arrival_ratio)
