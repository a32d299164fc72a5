"""The certifier's queries one by one, each against figures worked out by hand: the
obstacle a message names, the counters a record reports, the batch path against fcl's,
snapshots, clearance, moving obstacles in 3D and the linear pieces of a trajectory
(``benchmarks/world/collision.py``, the judge every path passes through)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from benchmarks.world import collision
from benchmarks.world.collision import CollisionWorld
from benchmarks.world.loader import parse_scene

SQUARE = [[-0.2, -0.2], [0.2, -0.2], [0.2, 0.2], [-0.2, 0.2]]


def room(**extra) -> CollisionWorld:
    data = {"name": "q", "workspace": {"min": [0, 0], "max": [10, 10]},
            "robot": {"polygon": SQUARE}, "start": [1, 1], "goal": [9, 9],
            "obstacles": [{"rectangle": {"min": [4, 4], "max": [6, 6]}},
                          {"polygon": [[1, 6], [3, 6], [2, 8]]}], **extra}
    return CollisionWorld(parse_scene(data, "q.yaml"))


#: a 0.6 m box moving along y = 2 from x = 0 (t = 0) to x = 10 (t = 10), 1 m/s
MOVER = {"shape": {"rectangle": {"min": [-0.3, -0.3], "max": [0.3, 0.3]}},
         "trajectory": {"waypoints": [[0.0, 0.0, 2.0], [10.0, 10.0, 2.0]], "mode": "hold"}}


# -- what a failure message names -----------------------------------------------------------
def test_first_collision_names_the_obstacle_hit():
    w = room(moving_obstacles=[MOVER])
    assert w.first_collision((1.0, 1.0)) is None  # free
    assert w.first_collision((4.1, 5.0)) == "obstacles[0]"
    assert w.first_collision((2.0, 6.5)) == "obstacles[1]"
    # the mover is at (3, 2) at t = 3: a robot there is hit by it, and only then
    assert w.first_collision((3.0, 2.0), 3.0) == "moving_obstacles[0] at t=3"
    assert w.first_collision((3.0, 2.0), 8.0) is None
    assert w.first_collision((-1.0, 1.0)) is None  # out of bounds, but nothing overlapped


def test_first_collision_names_the_grid_layer():
    grid = {"cell_size": 1.0, "origin": [0, 0], "rows": ["..........", "....@....."]}
    w = room(obstacles=[], grid=grid)
    # one blocked cell of a 2-row grid over y in [0, 2]: its second row, whichever way up
    blocked = [q for q in ((4.5, 0.5), (4.5, 1.5)) if not w.is_valid(q)]
    assert len(blocked) == 1
    assert w.first_collision(blocked[0]) == "the grid layer"
    assert w.clearance(blocked[0]) == 0.0
    assert w.clearance((blocked[0][0] + 2.0, blocked[0][1])) == pytest.approx(1.3)


# -- the counters a record reports ----------------------------------------------------------
def test_every_query_counts_once_and_a_batch_counts_its_states():
    w = room()
    assert (w.state_checks, w.segment_checks) == (0, 0)
    w.is_valid((1.0, 1.0))
    w.is_valid((5.0, 5.0))
    assert w.state_checks == 2
    w.segment_valid((1.0, 1.0), (2.0, 1.0))
    assert w.segment_checks == 1
    w.valid_many(np.array([[1.0, 1.0], [2.0, 2.0], [5.0, 5.0]]))
    assert w.state_checks == 5
    view = w.with_obstacles([np.array([[7.0, 7.0], [8.0, 7.0], [8.0, 8.0]])])
    assert (view.state_checks, view.segment_checks) == (0, 0)  # a view counts its own


# -- the batch path agrees with fcl and is never used where it cannot see ---------------
def test_valid_many_takes_moving_obstacles_and_snapshots_into_account():
    w = room(moving_obstacles=[MOVER])
    on_mover = np.array([[3.0, 2.0], [1.0, 1.0], [5.0, 5.0], [8.0, 2.0]])
    assert w.valid_many(on_mover, 3.0).tolist() == [False, True, False, True]
    assert w.valid_many(on_mover, 8.0).tolist() == [True, True, False, False]
    static = room()
    snap = static.with_obstacles([np.array([[0.5, 0.5], [1.5, 0.5], [1.5, 1.5], [0.5, 1.5]])])
    assert snap.valid_many(on_mover).tolist() == [True, False, False, True]
    assert static.valid_many(on_mover).tolist() == [True, True, False, True]
    flat = static.valid_many([1.0, 1.0, 5.0, 5.0])  # a flat list is rows of dim values
    assert flat.tolist() == [True, False]


def test_valid_many_in_3d_asks_fcl():
    data = {"name": "b", "workspace": {"min": [0, 0, 0], "max": [4, 4, 4]},
            "robot": {"box": [0.2, 0.2, 0.2]},
            "start": [0.5, 0.5, 0.5], "goal": [3.5, 3.5, 3.5],
            "obstacles": [{"box": {"min": [1, 1, 1], "max": [2, 2, 2]}}]}
    w = CollisionWorld(parse_scene(data, "b.yaml"))
    got = w.valid_many(np.array([[0.5, 0.5, 0.5], [1.5, 1.5, 1.5], [1.5, 1.5, 2.15]]))
    assert got.tolist() == [True, False, True]


# -- snapshots: moving obstacles frozen at one time ---------------------------------------
def test_a_snapshot_check_freezes_the_movers_at_that_time():
    w = room(moving_obstacles=[MOVER])
    across = [(3.0, 1.0), (3.0, 3.0)]  # crosses y = 2 at x = 3
    assert not w.segment_valid_at(*across, 3.0)  # the mover stands at x = 3 then
    assert w.segment_valid_at(*across, 6.0)  # at x = 6 by then
    assert not w.segment_valid_at((1.0, 1.0), (5.0, 5.0), 6.0)  # the static box
    assert not w.path_valid_at([(1.0, 1.0), *across], 3.0)
    assert w.path_valid_at([(1.0, 1.0), *across], 6.0)
    assert not w.path_valid_at([(3.0, 2.0)], 3.0) and w.path_valid_at([(3.0, 2.0)], 6.0)


def test_path_valid_of_one_state_is_that_state_at_its_time():
    w = room(moving_obstacles=[MOVER])
    assert not w.path_valid([(3.0, 2.0)], [3.0])
    assert w.path_valid([(3.0, 2.0)], [6.0])
    assert w.path_valid([(3.0, 2.0)])  # no time: t = 0, the mover at x = 0
    assert not w.path_valid([(0.2, 2.0)])
    # a segment through where the mover is at its time, timed and untimed
    assert not w.path_valid([(3.0, 1.0), (3.0, 3.0)], [2.0, 4.0])
    assert w.path_valid([(3.0, 1.0), (3.0, 3.0)])  # untimed: static obstacles only
    with pytest.raises(ValueError, match="t0 <= t1"):
        w.segment_valid((3.0, 1.0), (3.0, 3.0), 4.0, 2.0)
    with pytest.raises(ValueError, match="t0 <= t1"):
        w.segment_valid((3.0, 1.0), (3.0, 3.0), 4.0, None)


def test_a_robot_standing_still_over_an_interval_is_checked_over_it():
    w = room(moving_obstacles=[MOVER])
    # standing at (5, 2) from t = 3 to t = 4: the mover's front reaches x = 4.5 at t = 4
    # (centre 4, half 0.3, robot half 0.2): touching only at t = 4.5
    assert w.segment_valid((5.0, 2.0), (5.0, 2.0), 3.0, 4.0)
    assert not w.segment_valid((5.0, 2.0), (5.0, 2.0), 3.0, 4.6)
    assert w.segment_valid((5.0, 2.0), (5.0, 2.0), 4.0, 4.0) is True  # an instant: free


# -- clearance ------------------------------------------------------------------------------
def test_clearance_is_the_distance_between_the_shapes():
    w = room(moving_obstacles=[MOVER])
    # the robot at (1, 4): static box at x >= 4 is 4 - 1.2 = 2.8 away; the triangle's
    # base (y = 6) 6 - 4.2 = 1.8 away; the mover at t = 1 (centre (1, 2), top 2.3):
    # 3.8 - 2.3 = 1.5 away
    assert w.clearance((1.0, 4.0), 1.0) == pytest.approx(1.5, abs=1e-6)
    assert w.clearance((1.0, 4.0), 9.0) == pytest.approx(1.8, abs=1e-6)
    assert w.clearance((4.5, 5.0)) == 0.0  # overlapping: 0, never negative
    empty = room(obstacles=[])
    assert empty.clearance((1.0, 1.0)) == math.inf
    moving_only = room(obstacles=[], moving_obstacles=[MOVER])
    assert moving_only.clearance((0.0 + 1.0, 2.0), 0.0) == pytest.approx(0.5, abs=1e-6)


# -- feature sizes --------------------------------------------------------------------------
def test_thinnest_feature_is_the_thinnest_piece_plus_the_robot():
    w = room(obstacles=[{"rectangle": {"min": [4, 4], "max": [6, 4.3]}}],
             moving_obstacles=[MOVER])
    assert w.robot_width == pytest.approx(0.4)
    assert w.thinnest_feature() == pytest.approx(0.3 + 0.4)
    only_mover = room(obstacles=[], moving_obstacles=[
        {**MOVER, "shape": {"rectangle": {"min": [-0.05, -0.3], "max": [0.05, 0.3]}}}])
    assert only_mover.thinnest_feature() == pytest.approx(0.1 + 0.4)
    assert room(obstacles=[]).thinnest_feature() == math.inf
    grid = {"cell_size": 0.25, "origin": [0, 0], "rows": ["@..."]}
    assert room(obstacles=[], grid=grid).thinnest_feature() == pytest.approx(0.25 + 0.4)


def test_moving_obstacles_in_3d_are_certified():
    data = {"name": "m3", "workspace": {"min": [0, 0, 0], "max": [10, 4, 4]},
            "robot": {"box": [0.4, 0.4, 0.4]},
            "start": [1, 2, 2], "goal": [9, 2, 2], "obstacles": [],
            "moving_obstacles": [{"shape": {"box": {"min": [-0.3, -0.3, -0.3],
                                                    "max": [0.3, 0.3, 0.3]}},
                                  "trajectory": {"waypoints": [[0, 5, 2, 0], [4, 5, 2, 4]],
                                                 "mode": "hold"}}]}
    w = CollisionWorld(parse_scene(data, "m3.yaml"))
    # the box rises through (5, 2, 2) at t = 2
    assert not w.is_valid((5.0, 2.0, 2.0), 2.0) and w.is_valid((5.0, 2.0, 2.0), 0.0)
    assert w.first_collision((5.0, 2.0, 2.0), 2.0) == "moving_obstacles[0] at t=2"
    assert not w.segment_valid((1.0, 2.0, 2.0), (9.0, 2.0, 2.0), 0.0, 4.0)  # meets it
    assert w.segment_valid((1.0, 2.0, 2.0), (3.0, 2.0, 2.0), 0.0, 4.0)  # never near
    assert w.thinnest_feature() == pytest.approx(0.6 + 0.4)
    assert w.clearance((1.0, 2.0, 2.0), 2.0) == pytest.approx(5.0 - 0.3 - 1.2, abs=1e-6)


# -- where a trajectory's velocity may change ----------------------------------------------
def traj(mode, times):
    from benchmarks.world.moving import Trajectory

    return Trajectory(tuple((float(t), (0.0, 0.0)) for t in times), mode)


@pytest.mark.parametrize("mode,times,t0,t1,cuts", [
    ("hold", [0, 1, 3], 0.5, 2.5, [0.5, 1, 2.5]),
    ("hold", [0, 1, 3], -1, 4, [-1, 0, 1, 3, 4]),
    ("hold", [0, 1, 3], 1.2, 1.8, [1.2, 1.8]),
    ("loop", [0, 1, 3], 2.5, 7.5, [2.5, 3, 4, 6, 7, 7.5]),
    ("loop", [2, 4], 0, 10, [0, 2, 4, 6, 8, 10]),
    ("pingpong", [0, 1, 3], 2, 13, [2, 3, 5, 6, 7, 9, 11, 12, 13]),
    ("pingpong", [0, 2], 5, 9, [5, 6, 8, 9]),
    ("loop", [5], 0, 3, [0, 3]),
])
def test_linear_pieces_cut_where_the_velocity_may_change(mode, times, t0, t1, cuts):
    pieces = traj(mode, times).linear_pieces(t0, t1)
    assert pieces == list(zip(cuts, cuts[1:]))


def test_an_instant_is_one_piece():
    assert traj("loop", [0, 1]).linear_pieces(2.0, 2.0) == [(2.0, 2.0)]


def test_prism_faces_close_the_prism():
    flat = collision._prism_faces(4).tolist()
    faces, k = [], 0
    while k < len(flat):
        faces.append(flat[k + 1:k + 1 + flat[k]])
        k += 1 + flat[k]
    assert faces[:2] == [[3, 2, 1, 0], [4, 5, 6, 7]]  # bottom (reversed), top
    assert faces[2:] == [[0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6], [3, 0, 4, 7]]
    # every edge of a closed surface is used by exactly two faces, once each way
    edges = [(f[i], f[(i + 1) % len(f)]) for f in faces for i in range(len(f))]
    assert len(edges) == len(set(edges)) and all((b, a) in edges for a, b in edges)
    assert collision._prism_faces(4) is collision._prism_faces(4)  # cached


# -- an obstacle that exists only for a while (a recorded pedestrian) -------------------------
def test_an_obstacle_is_nowhere_outside_its_presence_interval():
    # the mover of MOVER, but present only from t = 4 to t = 6 (x from 4 to 6 then)
    w = room(moving_obstacles=[{**MOVER, "present": [4.0, 6.0]}])
    assert w.is_valid((3.0, 2.0), 3.0)  # where it would be at t = 3: it is not there yet
    assert w.first_collision((3.0, 2.0), 3.0) is None
    assert not w.is_valid((5.0, 2.0), 5.0)
    assert w.first_collision((5.0, 2.0), 5.0) == "moving_obstacles[0] at t=5"
    assert w.is_valid((7.0, 2.0), 7.0) and w.is_valid((5.0, 2.0), 6.5)  # gone after t = 6
    # standing at (3, 2) from t = 2 to 3.9: absent all the while; at x = 4.5 until t = 4.2:
    # it appears at t = 4 at x = 4, 0.5 m away, and reaches the robot (0.5 m of overlap
    # distance: half-widths 0.3 + 0.2) at once
    assert w.segment_valid((3.0, 2.0), (3.0, 2.0), 2.0, 3.9)
    assert not w.segment_valid((4.5, 2.0), (4.5, 2.0), 3.0, 4.2)
    # a robot crossing its line at x = 2 between t = 1 and 3: the obstacle passes x = 2 at
    # t = 2, before it exists
    assert w.segment_valid((2.0, 0.5), (2.0, 3.5), 1.0, 3.0)
    always = room(moving_obstacles=[MOVER])
    assert not always.segment_valid((2.0, 0.5), (2.0, 3.5), 1.0, 3.0)
    assert w.segment_valid_at((4.5, 1.0), (4.5, 3.0), 3.0)  # a snapshot before it exists
    assert not w.segment_valid_at((4.5, 1.0), (4.5, 3.0), 4.5)
    # clearance counts it only while it exists: at t = 3 the static map's alone
    assert w.clearance((3.0, 2.0), 3.0) == pytest.approx(room().clearance((3.0, 2.0)))
    assert w.clearance((3.0, 2.0), 4.0) == pytest.approx(0.5)  # x 3.2 to 3.7 at t = 4


def test_an_obstacles_presence_loads_round_trips_and_is_checked(tmp_path):
    from benchmarks.errors import SceneError
    from benchmarks.world.loader import dump_scene, load_scene

    w = room(moving_obstacles=[{**MOVER, "present": [4.0, 6.0]}])
    assert w.scene.moving_obstacles[0].present == (4.0, 6.0)
    f = tmp_path / "a.yaml"
    f.write_text(dump_scene(w.scene))
    assert load_scene(f) == w.scene
    with pytest.raises(SceneError, match=r"moving_obstacles\[0\].present: from 6 s is after "
                                         r"until 4 s"):
        room(moving_obstacles=[{**MOVER, "present": [6.0, 4.0]}])
    with pytest.raises(SceneError, match=r"present: expected \[from, until\]"):
        room(moving_obstacles=[{**MOVER, "present": 4.0}])


def test_a_blind_robot_on_the_static_shortest_path_tells_a_control_from_a_test():
    from benchmarks.world.blind import blind_drive
    from benchmarks.world.reference import reference

    # a box resting on the static shortest path 3 m from the start: present from t = 2.5 s
    # to 3.5 s it meets the blind robot (1 m/s: there at t = 3 s, the two touching from
    # 0.5 m before, so hit in the step that starts at 2.5 s); present only after the robot
    # arrived (11.8 s), it never does
    path = np.asarray(reference(room().scene).path)
    seg = np.linalg.norm(np.diff(path, axis=0), axis=1)
    k = int(np.searchsorted(np.cumsum(seg), 3.0))
    before = float(np.sum(seg[:k]))
    spot = path[k] + (path[k + 1] - path[k]) * (3.0 - before) / seg[k]

    def resting(present):
        return {"shape": MOVER["shape"], "present": present,
                "trajectory": {"waypoints": [[0.0, *map(float, spot)]], "mode": "hold"}}

    hit = blind_drive(room(moving_obstacles=[resting([2.5, 3.5])]).scene)
    assert hit.hit_s == pytest.approx(2.5, abs=0.1 + 1e-9) and not hit.control
    assert hit.describe() == ("a blind robot on the static shortest path is hit at "
                              f"{hit.hit_s:.1f} s")
    quiet = blind_drive(room(moving_obstacles=[resting([20.0, 30.0])]).scene)
    assert quiet.control and quiet.arrival_s == pytest.approx(float(seg.sum()))
    assert quiet.describe() == (f"a blind robot on the static shortest path arrives unhit "
                                f"at {quiet.arrival_s:.1f} s (a control: no avoidance needed)")
