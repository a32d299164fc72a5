"""Recorded pedestrians (the ETH/UCY format) as episodes: the file read and checked line
by line, one pedestrian replaced by the robot, the others replayed only while recorded
(``benchmarks/world/pedestrians.py``), on a file written here and on the shipped ones."""

from __future__ import annotations

import math

import pytest

from benchmarks.errors import SceneError
from benchmarks.world.collision import CollisionWorld
from benchmarks.world.pedestrians import FRAME_S, episode_scene, episodes, read_tracks
from benchmarks.world.scenesets import resolve, select_scenarios, set_names

from support import SCENES, bench, records

# frame pedestrian x y: pedestrian 1 walks 4 m along y = 0 in 1.6 s (frames 100..140);
# pedestrian 2 crosses x = 2 downward from frame 110 to 130; pedestrian 3 stands by
# pedestrian 1's start (0.4 m away) and barely moves; pedestrian 4 appears later
SEQUENCE = """\
100\t1\t0.0\t0.0
110\t1\t1.0\t0.0
120\t1\t2.0\t0.0
130\t1\t3.0\t0.0
140\t1\t4.0\t0.0
110\t2\t2.0\t3.0
120\t2\t2.0\t2.0
130\t2\t2.0\t1.0
100\t3\t0.0\t0.4
140\t3\t0.1\t0.4
150\t4\t-2.0\t5.0
160\t4\t-2.0\t8.0
"""


@pytest.fixture
def seq(tmp_path):
    f = tmp_path / "walk.txt"
    f.write_text(SEQUENCE)
    return f


def test_tracks_and_the_pedestrians_that_make_an_episode(seq):
    tracks = read_tracks(seq)
    assert sorted(tracks) == [1, 2, 3, 4]
    assert list(tracks[1].frames) == [100, 110, 120, 130, 140]
    ok, skipped = episodes(seq)
    # 3 barely moves, 1 starts 0.4 m from 3 (discs of 0.3 m overlap): neither is one;
    # 2 travels 2 m exactly, 4 travels 3 m
    assert ok == [2, 4]
    assert skipped[3] == "travels 0.10 m (< 2 m)"
    assert skipped[1] == "starts within 0.6 m of pedestrian 3"


def test_an_episode_starts_at_its_pedestrians_first_frame_and_replays_the_others(seq):
    s = episode_scene(seq, 2)
    assert s.start == (2.0, 3.0) and s.goal == (2.0, 1.0)
    assert s.name == "walk-ped2" and "sequence:walk" in s.tags and "human_time_s:0.8" in s.tags
    assert (s.workspace.min, s.workspace.max) == ((-3.0, -1.0), (5.0, 9.0))  # samples + 1 m
    movers = {m.trajectory.waypoints[0][1]: m for m in s.moving_obstacles}
    assert len(movers) == 3  # pedestrians 1, 3 and 4
    one, four = movers[(0.0, 0.0)], movers[(-2.0, 5.0)]
    # pedestrian 1 is seen from frame 100, 10 frames (0.4 s) before pedestrian 2's t = 0
    assert one.present == pytest.approx((-10 * FRAME_S, 30 * FRAME_S))
    assert one.trajectory.position(0.2).tolist() == pytest.approx([1.5, 0.0])  # interpolated
    assert four.present == pytest.approx((40 * FRAME_S, 50 * FRAME_S))
    assert s.sensor.max_range == 5.0
    world = CollisionWorld(s)
    assert not world.is_valid((1.5, 0.0), 0.2)  # pedestrian 1 is there then
    assert world.is_valid((-2.0, 5.0), 1.0)  # pedestrian 4 is not there yet at t = 1 s
    assert not world.is_valid((-2.0, 5.0), 1.6)
    assert world.is_valid((-2.0, 8.0), 2.5)  # and gone after its last frame (t = 2 s)


def test_a_pedestrian_that_is_no_episode_is_refused_with_its_reason(seq):
    with pytest.raises(SceneError, match=r"walk.txt: pedestrian 3: not an episode: travels"):
        episode_scene(seq, 3)
    with pytest.raises(SceneError, match="pedestrian 9: not an episode: no such pedestrian"):
        episode_scene(seq, 9)


def test_a_bad_file_names_every_bad_line(tmp_path):
    f = tmp_path / "bad.txt"
    f.write_text("0 1 1.0 2.0\n10 1 x 2.5\n10 2 1 2 3\n20 1 nan 1\n"
                 "30 1 2 2\n30 1 3 3\n-10 5 0 0\n\n")
    with pytest.raises(SceneError) as e:
        read_tracks(f)
    assert [str(p) for p in e.value.problems] == [
        f"{f}: line 2: not a number: 'x'",
        f"{f}: line 3: expected 'frame pedestrian_id x y' (4 numbers), got 5 fields",
        f"{f}: line 4: numbers must be finite",
        f"{f}: line 7: frame and pedestrian_id must be whole numbers >= 0",
        f"{f}: line 6: pedestrian 1: frame 30 is not after its frame 30"]
    empty = tmp_path / "empty.txt"
    empty.write_text("\n")
    with pytest.raises(SceneError, match="no samples"):
        read_tracks(empty)


def test_a_pedestrian_file_is_a_set_of_episodes_on_the_command_line(seq):
    assert [s.line for s in resolve(str(seq))] == [2, 4]
    (one,) = resolve(f"{seq}#4")
    assert one.load().start == (-2.0, 5.0)
    assert len(select_scenarios(resolve(str(seq)), sample=1, seed=3)) == 1
    assert "crowds" in set_names(SCENES)
    # a MovingAI set's buckets.txt is no pedestrian file
    assert (SCENES / "movingai" / "buckets.txt").is_file()
    assert not any(s.path.suffix == ".txt" for s in resolve("movingai", SCENES))
    out = bench("check", str(seq))
    assert out.returncode == 0, out.stderr
    assert out.stdout.splitlines()[0] == (f"{seq}: ok; 4 pedestrians, 2 episodes (left out: "
                                          "1 starts within 0.6 m; 1 too short)")
    bad = seq.with_name("bad.txt")
    bad.write_text("0 1 1 1\n10 1 1\n")
    out = bench("check", str(bad))
    assert out.returncode == 2
    assert out.stderr.strip() == (f"{bad}: line 2: expected 'frame pedestrian_id x y' "
                                  "(4 numbers), got 3 fields")


def test_an_episode_runs_through_the_harness_certified(seq, tmp_path):
    out = tmp_path / "res"
    res = bench("run", f"{seq}#2", str(SCENES / "basic" / "open.yaml"), "--planners",
                "potplan-paper,bug2,human", "--runs", "1", "--out", out, "-q")
    assert res.returncode == 0, res.stderr
    recs = records(out)
    by = {r["planner"]: r for r in recs if r["set_name"] != "basic"}
    assert by["potplan-paper"]["scene_key"].endswith("walk.txt#2")
    assert by["potplan-paper"]["dynamic"] and by["potplan-paper"]["status"] == "solved"
    assert by["potplan-paper"]["collisions"] == 0
    # the human row: pedestrian 2's own walk (2 m in 0.8 s), nearest to pedestrian 1 at
    # its end, (2, 1) against (3, 0): sqrt(2) less the two discs (polygons up to 1 cm wider)
    human = by["human"]
    assert human["kind"] == "replay" and human["status"] == "solved"
    assert human["sim_time_s"] == pytest.approx(0.8) and human["perception"] == "recorded"
    assert math.isnan(human["compute_s"]) and math.isnan(human["cycle_p95_s"])
    assert 2 ** 0.5 - 0.62 - 1e-6 <= human["min_distance_m"] <= 2 ** 0.5 - 0.6
    assert human["intimate_s"] == 0.0
    # not on a scene without a recorded walk, and never in Planner Arena's logs
    assert not [r for r in recs if r["set_name"] == "basic" and r["planner"] == "human"]
    logs = "".join(p.read_text() for p in (out / "ompl").glob("*.log"))
    assert "human" not in logs.lower() and "potplan-paper" in logs
    report = (out / "report.md").read_text(encoding="utf-8")
    assert "| human | 1 | 100% | 0 |" in report  # the crowd table's row


def test_the_shipped_sequences_load_as_their_readme_says():
    readme = (SCENES / "crowds" / "README.md").read_text(encoding="utf-8")
    for name, pedestrians, count in (("biwi_eth", 360, 321), ("biwi_hotel", 389, 250),
                                     ("crowds_zara01", 148, 134)):
        f = SCENES / "crowds" / f"{name}.txt"
        assert len(read_tracks(f)) == pedestrians and len(episodes(f)[0]) == count
        assert f"| `{name}.txt` |" in readme and f"| {pedestrians} | {count} |" in readme
