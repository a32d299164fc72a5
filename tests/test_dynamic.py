"""The execution loop for moving obstacles: certification of every driven and standing
sub-step, the perception model, timeouts, and potplan's motion prediction."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from ompl import base as ob

from baselines import registry
from baselines.registry import PlannerKind
from benchmarks.harness.dynamic import DynamicConfig, DynamicEnd, certify_cycle, run_dynamic
from benchmarks.harness.perception import Observer, SonarObserver, make_observer
from benchmarks.world.collision import CollisionWorld
from benchmarks.world.loader import parse_scene
from benchmarks.world.problem import scene_problem
from potplan.localmap.ours.predict import MotionPredictor
from potplan.problem import Observation, Perception

from support import BASE_2D

SQUARE = [[-0.3, -0.3], [0.3, -0.3], [0.3, 0.3], [-0.3, 0.3]]


def crossing(**extra):
    """A box crossing the robot's start position at t = 1 s (from below, 1 m/s)."""
    mover = {"shape": {"polygon": SQUARE},
             "trajectory": {"waypoints": [[0.0, 1.0, -0.5], [4.0, 1.0, 3.5]], "mode": "hold"}}
    data = {**BASE_2D, "obstacles": [], "start": [1.0, 0.5], "goal": [9.0, 9.0],
            "moving_obstacles": [mover], **extra}
    return parse_scene(data, "crossing.yaml")


class Idle(ob.Planner):
    """Never finds a path: the robot waits where it is."""

    def __init__(self, si):
        super().__init__(si, "Idle")

    def solve(self, ptc):
        return ob.PlannerStatus(ob.PlannerStatus.TIMEOUT)


@pytest.fixture
def idle():
    spec = registry.register("t-idle", lambda si, problem, config: Idle(si), None,
                             kind=PlannerKind.SAMPLING)
    yield spec
    registry.unregister("t-idle")


def test_a_robot_hit_while_standing_still_is_a_collision(idle):
    scene = crossing()
    res = run_dynamic(scene, scene_problem(scene), idle, None, 0, 30.0,
                      DynamicConfig(max_sim_time_s=3.0))
    assert not res.reached and res.end is DynamicEnd.SIM_TIME
    assert res.collisions > 0  # the box ran over the waiting robot
    assert res.stopped_s == pytest.approx(3.0)


def test_every_sub_step_is_certified_not_the_chord():
    # a thin wall between two vertices driven in one cycle: the chord skips past its end
    data = {**BASE_2D, "obstacles": [{"rectangle": {"min": [2.0, 0.0], "max": [2.05, 2.0]}}],
            "start": [1.0, 1.0], "goal": [9.0, 9.0]}
    world = CollisionWorld(parse_scene(data, "wall.yaml"))
    through = [(1.0, 1.0), (3.0, 1.0)]  # through the wall
    around = [(1.0, 1.0), (2.0, 3.0), (3.0, 1.0)]  # over its top
    assert not certify_cycle(world, through, 0.0, 5.0, 1.0)[0]
    ok, stood = certify_cycle(world, around, 0.0, 5.0, 1.0)
    assert ok and stood == pytest.approx(5.0 - 2 * np.hypot(1.0, 2.0))


def test_perception_respects_range_and_line_of_sight():
    wall = {"rectangle": {"min": [3.0, 0.0], "max": [3.2, 10.0]}}
    scene = crossing(obstacles=[wall], sensor={"max_range": 2.0})
    sensor = Observer(scene, Perception.SENSOR, 2.0)
    oracle = Observer(scene, Perception.ORACLE, 2.0)
    # the box is at (1, 2.5) at t = 3 s: 2 m from (1, 0.5) minus its half size: in range
    assert [o.ident for o in sensor.observe((1.0, 0.5), 3.0)] == [0]
    assert sensor.observe((1.0, 0.5), 3.0)[0].velocity is None
    assert sensor.observe((5.0, 0.5), 3.0) == []  # in range of nothing, and behind a wall
    assert sensor.observe((1.0, 8.0), 0.0) == []  # 8.5 m away
    behind = Observer(crossing(obstacles=[{"rectangle": {"min": [0.0, 1.4], "max": [3.0, 1.6]}}]),
                      Perception.SENSOR, 2.0)
    assert behind.observe((1.0, 0.5), 2.6) == []  # 1.8 m away, hidden by a wall
    (seen,) = oracle.observe((5.0, 9.0), 2.0)  # oracle: everything, with its velocity
    assert np.allclose(seen.velocity, [0.0, 1.0], atol=1e-6)


def test_a_run_over_its_wall_limit_is_a_timeout():
    from benchmarks.harness.execute import execute
    from benchmarks.harness.records import RunSpec, RunStatus
    from benchmarks.world.scenesets import resolve

    from support import SCENES

    src = resolve("dynamic", SCENES)[0]
    rec = execute(RunSpec(src.id, "himm", 0, 1, 1e-3, 4096, "dynamic", src.key))
    assert rec.status is RunStatus.TIMEOUT and rec.reason_code == "timeout"
    assert rec.dynamic and "wall-time limit" in rec.message


def test_the_predictor_sweeps_what_moves_and_keeps_what_stands():
    sq = np.array(SQUARE)
    p = MotionPredictor(1.0)
    (first,) = p.regions([Observation(0, sq)], 0.0)
    assert np.array_equal(first, sq)  # first sight: no velocity yet
    (moved,) = p.regions([Observation(0, sq + [0.0, 0.5])], 0.5)  # 1 m/s upward
    assert moved[:, 1].max() == pytest.approx(0.8 + 1.0)
    (given,) = MotionPredictor(2.0).regions([Observation(3, sq, np.array([1.0, 0.0]))], 0.0)
    assert given[:, 0].max() == pytest.approx(2.3)


@pytest.mark.parametrize("name", ["potplan", "potplan-paper"])
def test_potplan_drives_through_a_dynamic_scene_with_both_local_maps(name):
    scene = crossing()
    spec = registry.get(name)
    res = run_dynamic(scene, scene_problem(scene), spec, spec.config, 0, 60.0)
    assert res.perception == "sensor" and len(res.cycles) > 0
    assert res.end in (DynamicEnd.REACHED, DynamicEnd.FAILED, DynamicEnd.SIM_TIME)
    if res.reached:
        assert res.trajectory[-1] == tuple(scene.goal)


def test_the_oracle_proves_a_crossing_solvable_with_a_certified_path():
    from benchmarks.world.oracle import earliest_arrival

    scene = crossing()
    a = earliest_arrival(scene)
    straight = np.hypot(8.0, 8.5)  # no faster than the straight line at 1 m/s
    assert a.solvable and straight <= a.time_s <= 1.2 * straight
    world = CollisionWorld(scene)
    assert all(world.segment_valid(p[1:], q[1:], p[0], q[0]) for p, q in zip(a.path, a.path[1:])
               if q[0] > p[0])
    steps = np.diff([p[0] for p in a.path])
    moves = np.linalg.norm(np.diff([p[1:] for p in a.path], axis=0), axis=1)
    assert np.all(moves <= steps * 1.0 + 1e-9)  # within the speed limit


def test_a_scene_no_robot_can_finish_is_flagged(tmp_path):
    import subprocess
    import sys

    import yaml

    from support import REPO

    parked = {"shape": {"polygon": SQUARE},  # parks on the goal at t = 1 s, for ever
              "trajectory": {"waypoints": [[0.0, 9.0, 5.0], [1.0, 9.0, 9.0]], "mode": "hold",
                             "max_speed": 4.0}}
    data = {**BASE_2D, "obstacles": [], "start": [1.0, 1.0], "goal": [9.0, 9.0],
            "moving_obstacles": [parked]}
    f = tmp_path / "parked.yaml"
    f.write_text(yaml.safe_dump(data))
    out = subprocess.run([sys.executable, "-m", "benchmarks", "check", str(f)], cwd=REPO,
                         capture_output=True, text=True, timeout=300)
    assert out.returncode == 2 and "not shown solvable" in out.stderr, out.stdout + out.stderr


def test_replay_animates_a_dynamic_run_one_frame_per_cycle(tmp_path):
    import json
    import os
    import subprocess
    import sys

    from PIL import Image

    from support import REPO, SCENES

    env = {**os.environ, "POTPLAN_SCENES": str(SCENES)}

    def bench(*args):
        return subprocess.run([sys.executable, "-m", "benchmarks", *args], cwd=REPO, env=env,
                              capture_output=True, text=True, timeout=300)

    out = tmp_path / "r"
    assert bench("run", "scenes/dynamic/one-crosser.yaml", "scenes/basic/open.yaml",
                 "--planners", "potplan", "--out", str(out), "-q").returncode == 0
    recs = {r["dynamic"]: r for r in map(json.loads, (out / "runs.jsonl").read_text().splitlines())}
    dyn = recs[True]
    assert len(dyn["cycle_positions"]) == round(dyn["sim_time_s"] / 0.1) + 1
    # potplan's local map: its sub-goals and a local path per cycle, for the replay
    assert dyn["subgoals"][-1] == [9.2, 5.0] and len(dyn["subgoals"]) >= 2
    assert len(dyn["cycle_plans"]) == len(dyn["cycle_positions"]) - 1
    assert all(1 <= len(p) <= 6 for p in dyn["cycle_plans"])
    gif = tmp_path / "a.gif"
    res = bench("replay", dyn["run_id"], "--out", str(out), "--animate", str(gif))
    assert res.returncode == 0 and "frames" in res.stdout, res.stdout + res.stderr
    with Image.open(gif) as im:
        assert im.n_frames == len(dyn["cycle_positions"])
    static = bench("replay", recs[False]["run_id"], "--out", str(out), "--animate", str(gif))
    assert static.returncode == 2 and "not a run among moving obstacles" in static.stderr


def sonar(**sensor):
    """A SONAR observer of ``crossing`` with a wall at x = 3 (the map knows the wall)."""
    wall = {"rectangle": {"min": [3.0, 0.0], "max": [3.2, 10.0]}}
    scene = crossing(obstacles=[wall], sensor={"max_range": 2.0, **sensor})
    return make_observer(scene, Perception.SONAR, scene_problem(scene).sensor, seed=5)


def test_the_sonar_shows_what_the_map_lacks_and_not_the_walls_it_has():
    eye = sonar()
    assert isinstance(eye, SonarObserver)
    assert eye.observe((2.0, 5.0), 0.0) == []  # only the known wall 1 m away echoes
    seen = eye.observe((1.0, 0.5), 1.7)  # the box's near face is at y = 0.9, 0.4 m ahead
    assert seen and all(o.velocity is None for o in seen)
    reach = np.linalg.norm(np.vstack([o.polygon for o in seen]) - [1.0, 0.5], axis=1)
    assert reach.min() == pytest.approx(0.4, abs=0.01)  # from the echo on, not before
    assert len({o.ident for o in eye.observe((1.0, 0.5), 1.8) + seen}) > len(seen)  # no ids


def test_the_sonars_misreadings_hide_obstacles_and_invent_them():
    assert sonar(dropout_rate=1.0).observe((1.0, 0.5), 1.7) == []  # no echo returns
    ghosts = sonar(crosstalk_rate=1.0)
    seen = ghosts.observe((7.0, 5.0), 0.0)  # nothing within 2 m, yet every beam echoes
    assert len(seen) == 16 and ghosts.misreads["ghosts"] == 16


def test_the_local_map_perceives_through_the_scenes_sonar():
    """potplan avoids a crossing box it hears; deaf (every echo dropped), it is hit."""
    from support import SCENES

    spec = registry.get("potplan")
    source = SCENES / "noisy" / "dynamic-one-crosser-misreads0.0.yaml"
    scene = parse_scene(__import__("yaml").safe_load(source.read_text()), str(source))
    assert scene.sensor.perception is Perception.SONAR
    deaf = dataclasses.replace(scene, sensor=dataclasses.replace(scene.sensor, dropout_rate=1.0))
    hears, blind = (run_dynamic(s, scene_problem(s), spec, spec.config, 1, 60.0)
                    for s in (scene, deaf))
    assert hears.perception == blind.perception == "sonar"
    assert hears.reached and hears.collisions == 0
    assert blind.collisions > 0 and blind.misreads["dropouts"] > 0
