"""Pedestrians that react (``benchmarks/world/socialforce.py``, ``benchmarks/world/agents.py``):
each force against its paper's formula, the model's behaviour a crowd study relies on
(relaxing to the preferred speed, passing without touching, keeping off walls, staying
together, leaving at the goal), and the agents as the certifier sees them in a run."""

from __future__ import annotations

import math

import numpy as np
import pytest

from benchmarks.world.agents import live_crowd
from benchmarks.world.loader import parse_scene
from benchmarks.world.socialforce import DEFAULT_PARAMS as P
from benchmarks.world.socialforce import SocialForceCrowd, segments_of

from support import BASE_2D, bench, records


def crowd(positions, goals, speeds=None, groups=None, walls=()):
    n = len(positions)
    edges = walls if isinstance(walls, np.ndarray) else segments_of(walls)
    return SocialForceCrowd(positions, goals, speeds or [1.0] * n, [0.3] * n,
                            groups or [-1] * n, [False] * n, edges)


def test_the_driving_force_relaxes_to_the_preferred_speed():
    c = crowd([(0.0, 0.0)], [(100.0, 0.0)], [1.2])
    c.step(0.1)  # from rest: (v0 e - v) / tau * dt
    assert c.v[0] == pytest.approx([1.2 / P.tau_s * 0.1, 0.0])
    assert c.x[0] == pytest.approx([1.2 / P.tau_s * 0.01, 0.0])
    for _ in range(100):
        c.step(0.1)
    assert np.linalg.norm(c.v[0]) == pytest.approx(1.2, rel=1e-6)


def test_the_pedestrian_interaction_is_moussaids():
    # two people standing d apart: D = e_ij, t = e_ij, theta = 0, B = gamma:
    # f = -A exp(-d / gamma) e_ij, pushing each away from the other
    d = 1.0
    c = crowd([(0.0, 0.0), (d, 0.0)], [(0.0, 0.0), (d, 0.0)])
    f = c.interaction(c.x, c.v)
    assert f[0] == pytest.approx([-P.a * math.exp(-d / P.gamma), 0.0])
    assert f[1] == pytest.approx(-f[0])
    # walking at j (v_i = (1, 0)): D = lambda v_i + e_ij is longer, so B and the force
    # reach further than for people at rest
    c.v[0] = (1.0, 0.0)
    assert abs(c.interaction(c.x, c.v)[0][0]) > P.a * math.exp(-d / P.gamma)


def test_people_walking_toward_each_other_pass_without_touching():
    c = crowd([(0.0, 0.05), (8.0, -0.05)], [(8.0, 0.05), (0.0, -0.05)], [1.2, 1.2])
    c.v[:] = [(1.2, 0.0), (-1.2, 0.0)]
    nearest = math.inf
    for _ in range(150):
        c.step(0.1)
        nearest = min(nearest, float(np.linalg.norm(c.x[0] - c.x[1])))
    assert nearest > 0.6  # two 0.3 m discs never overlap
    assert c.x[0][0] > 7.0 and c.x[1][0] < 1.0  # and both get where they were going


def test_walls_repel_as_helbing_and_molnar_wrote():
    wall = np.array([[-5.0, 1.0, 5.0, 1.0]])  # one edge along y = 1
    c = crowd([(0.0, 0.0)], [(0.0, 0.0)], walls=wall)
    gap = 1.0 - 0.3  # from the agent's edge to the nearest wall point
    assert c.walls_force()[0] == pytest.approx([0.0, -P.wall_u0 / P.wall_r
                                                * math.exp(-gap / P.wall_r)])
    # walking along the wall at 0.6 m it never touches it
    c = crowd([(-4.0, 0.4)], [(4.0, 0.4)], walls=wall)
    for _ in range(100):
        c.step(0.1)
        assert c.x[0][1] < 1.0 - 0.3


def test_a_group_keeps_together():
    c = crowd([(0.0, 0.0), (3.0, 0.0)], [(0.0, 10.0), (3.0, 10.0)], groups=[0, 0])
    # 1.5 m from the centre, beyond (N - 1) / 2 = 0.5 m: alpha toward it
    assert c.group_force() == pytest.approx(np.array([[P.group_alpha, 0.0],
                                                      [-P.group_alpha, 0.0]]))
    alone = crowd([(0.0, 0.0), (3.0, 0.0)], [(0.0, 10.0), (3.0, 10.0)])
    for _ in range(40):
        c.step(0.1)
        alone.step(0.1)
    gap = float(np.linalg.norm(c.x[0] - c.x[1]))
    assert gap < float(np.linalg.norm(alone.x[0] - alone.x[1])) - 0.5


def scene_with(agents, **extra):
    return parse_scene({**BASE_2D, "obstacles": [], "start": [1, 5], "goal": [9, 5],
                        "agents": agents, **extra}, "t")


def test_agents_react_to_the_robot_and_leave_at_their_goal():
    s = scene_with([{"start": [5, 1], "goal": [5, 9], "speed": 1.0}])
    paths = []
    for robot in ((5.0, 5.0), (1.0, 9.0)):  # in its way, or far off
        live, c = live_crowd(s)
        for _ in range(120):
            c.advance(0.1, robot, (0.0, 0.0))
        paths.append(c.trajectories[0].positions(np.arange(0, 12, 0.5)))
    assert np.abs(paths[0] - paths[1]).max() > 0.3  # it walked around the robot
    # it arrived (within 0.3 m of its goal), left, and from then on is nowhere
    live, c = live_crowd(s)
    for _ in range(150):
        c.advance(0.1, (1.0, 9.0), (0.0, 0.0))
    (disc,) = live.moving_obstacles
    gone = disc.trajectory.until
    assert gone < 15.0 and disc.present_at(gone) and not disc.present_at(gone + 0.1)


def test_the_motion_certified_is_the_motion_simulated():
    s = scene_with([{"start": [5, 1], "goal": [5, 9], "speed": 1.0}])
    live, c = live_crowd(s)
    for _ in range(30):
        c.advance(0.1, (1.0, 5.0), (0.0, 0.0))
    traj = live.moving_obstacles[0].trajectory
    # one waypoint per cycle, each the simulator's position then; straight in between
    assert len(traj.waypoints) == 31
    assert traj.waypoints[-1][1] == pytest.approx(tuple(c.sim.x[0]))
    mid = traj.position(2.95)
    assert mid == pytest.approx((np.asarray(traj.waypoints[29][1])
                                 + np.asarray(traj.waypoints[30][1])) / 2)


def test_a_scene_of_agents_runs_through_the_harness(tmp_path):
    f = tmp_path / "cross.yaml"
    import yaml

    f.write_text(yaml.safe_dump({**BASE_2D, "name": "cross", "obstacles": [],
                                 "start": [1, 5], "goal": [9, 5], "agents": [
                                     {"start": [5, 1], "goal": [5, 9.5], "speed": 1.0},
                                     {"start": [6, 9], "goal": [6, 0.5], "speed": 1.2}]}))
    out = bench("check", str(f))
    assert out.returncode == 0 and "2 agents react (Social Force)" in out.stdout
    res = tmp_path / "res"
    assert bench("run", str(f), "--planners", "potplan,dwa", "--runs", "1", "--out", res,
                 "-q").returncode == 0
    for r in records(res):
        assert r["dynamic"] and r["arrival_basis"] == "static path"
        assert r["free_arrival_s"] == pytest.approx(8.0) and math.isnan(r["oracle_arrival_s"])
        if r["status"] == "solved":
            assert r["arrival_ratio"] == pytest.approx(r["sim_time_s"] / 8.0)
        assert math.isfinite(r["min_distance_m"])
        # the run's own agents, kept for its replay: where each was at every cycle start
        agents = r["agent_positions"]
        assert len(agents) == len(r["cycle_positions"]) and agents[0] == [[5, 1], [6, 9]]
        assert all(len(a) <= 2 for a in agents) and r["accel_limit_mps2"] == 2.5
    # the blind robot's check simulates the agents reacting to it
    assert "a blind robot on the static shortest path" in out.stdout


def test_bad_agents_are_one_line_each():
    from benchmarks.errors import SceneError

    with pytest.raises(SceneError) as e:
        scene_with([{"start": [1.2, 5], "goal": [5, 9]},
                    {"start": [5, 1], "goal": [5, 9], "speed": 3.0},
                    {"start": [5, 1], "goal": [5, 9], "follows": "goal"}])
    text = [str(p) for p in e.value.problems]
    assert any("agents[1].speed: at most 2.3 m/s" in t for t in text), text
    assert any("agents[2].follows: the only target is 'robot'" in t for t in text), text
    with pytest.raises(SceneError) as e:
        scene_with([{"start": [1.2, 5], "goal": [5, 9]}])
    assert "agents[0].start: [1.2, 5.0] is within" in str(e.value.problems[0])
