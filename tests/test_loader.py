"""Scene loading: every malformed file gets one line naming the file, field and problem."""

from __future__ import annotations

import copy
from pathlib import Path

import pytest
import yaml

from benchmarks.errors import SceneError
from benchmarks.world.loader import LoadLimits, dump_scene, load_scene, parse_scene

from support import BASE_2D


def write(tmp_path: Path, data, name="x.yaml") -> Path:
    f = tmp_path / name
    f.write_text(data if isinstance(data, str) else yaml.safe_dump(data), encoding="utf-8")
    return f


def problems_of(path, **kw) -> list[str]:
    with pytest.raises(SceneError) as e:
        load_scene(path, **kw)
    return [str(p) for p in e.value.problems]


def mutate(fn):
    d = copy.deepcopy(BASE_2D)
    fn(d)
    return d


CASES = [
    # (id, mutation, expected field, expected message fragment)
    ("unknown key", lambda d: d.update(obstacels=[]), "obstacels", "did you mean 'obstacles'"),
    ("unknown nested key", lambda d: d["workspace"].update(mx=[1, 1]), "workspace.mx",
     "unknown key"),
    ("missing required", lambda d: d.pop("goal"), "goal", "missing required field"),
    ("wrong type", lambda d: d.update(start="here"), "start", "expected a list"),
    ("wrong element type", lambda d: d.update(start=[1, "a"]), "start[1]", "expected a number"),
    ("bool is not a number", lambda d: d.update(start=[1, True]), "start[1]",
     "expected a number"),
    ("nan", lambda d: d.update(start=[1, float("nan")]), "start[1]", "must be finite"),
    ("inf", lambda d: d["obstacles"][0]["rectangle"].update(max=[float("inf"), 6]),
     "obstacles[0].rectangle.max[0]", "must be finite"),
    ("2D/3D mismatch point", lambda d: d.update(goal=[9, 9, 1]), "goal",
     "has 3 coordinates, the scene is 2D"),
    ("2D/3D mismatch shape", lambda d: d["obstacles"].append({"box": {"min": [0, 0, 0],
                                                                      "max": [1, 1, 1]}}),
     "obstacles[2].box", "3D shape in a 2D scene"),
    ("2D/3D mismatch workspace", lambda d: d["workspace"].update(max=[10, 10, 10]),
     "workspace", "2D/3D mismatch"),
    ("fewer than 3 vertices", lambda d: d["obstacles"][1].update(polygon=[[0, 0], [1, 1]]),
     "obstacles[1].polygon", "at least 3 vertices"),
    ("zero area", lambda d: d["obstacles"][1].update(polygon=[[0, 0], [1, 1], [2, 2]]),
     "obstacles[1].polygon", "zero area"),
    ("zero area rectangle", lambda d: d["obstacles"][0]["rectangle"].update(max=[4, 6]),
     "obstacles[0].rectangle", "zero area"),
    ("self-intersection", lambda d: d["obstacles"][1].update(
        polygon=[[6, 1], [8, 3], [8, 1], [6, 3]]), "obstacles[1].polygon", "self-intersecting"),
    ("duplicate consecutive", lambda d: d["obstacles"][1].update(
        polygon=[[1, 6], [3, 6], [3, 6], [2, 8]]), "obstacles[1].polygon",
     "duplicate consecutive vertex"),
    ("repeated closing vertex", lambda d: d["obstacles"][1].update(
        polygon=[[1, 6], [3, 6], [2, 8], [1, 6]]), "obstacles[1].polygon", "repeats the first"),
    ("empty workspace", lambda d: d["workspace"].update(max=[10, 0]), "workspace",
     "empty: max.y <= min.y"),
    ("start outside", lambda d: d.update(start=[-1, 1]), "start", "outside the workspace"),
    ("goal outside", lambda d: d.update(goal=[9, 11]), "goal", "outside the workspace"),
    ("start in collision with the inflated robot", lambda d: d.update(start=[3.85, 5]),
     "start", "collides with obstacles[0]"),
    ("goal in collision", lambda d: d.update(goal=[2, 7]), "goal", "collides with obstacles[1]"),
    ("start hit by a moving obstacle at t=0", lambda d: d.update(moving_obstacles=[
        {"shape": {"circle": {"center": [0, 0], "radius": 0.3}},
         "trajectory": {"waypoints": [[0, 1.2, 1], [5, 1.2, 3]]}}]),
     "start", "moving_obstacles[0] at t=0"),
    ("trajectory times not increasing", lambda d: d.update(moving_obstacles=[
        {"shape": {"circle": {"center": [0, 0], "radius": 0.3}},
         "trajectory": {"waypoints": [[0, 5, 1], [2, 5, 3], [2, 5, 4]]}}]),
     "moving_obstacles[0].trajectory.waypoints[2]", "times must increase"),
    ("unknown trajectory mode", lambda d: d.update(moving_obstacles=[
        {"shape": {"circle": {"center": [0, 0], "radius": 0.3}},
         "trajectory": {"waypoints": [[0, 5, 1]], "mode": "lop"}}]),
     "moving_obstacles[0].trajectory.mode", "did you mean 'loop'"),
    ("loop not closed", lambda d: d.update(moving_obstacles=[
        {"shape": {"circle": {"center": [0, 0], "radius": 0.3}},
         "trajectory": {"waypoints": [[0, 5, 1], [2, 5, 3]], "mode": "loop"}}]),
     "moving_obstacles[0].trajectory.waypoints", "loop must end where it starts"),
    ("grid rows unequal", lambda d: d.update(grid={"origin": [0, 0], "cell_size": 1,
                                                   "rows": ["....", "..."]}),
     "grid.rows[1]", "rows of unequal length"),
    ("grid unknown char", lambda d: d.update(grid={"origin": [0, 0], "cell_size": 1,
                                                   "rows": ["..x."]}),
     "grid.rows[0]", "unknown cell character 'x'"),
    ("referenced map missing", lambda d: d.update(grid={"origin": [0, 0], "cell_size": 1,
                                                        "map": "nowhere.map"}),
     "grid.map", "not found"),
    ("unknown shape", lambda d: d["obstacles"].append({"polgon": [[0, 0], [1, 0], [0, 1]]}),
     "obstacles[2].polgon", "did you mean 'polygon'"),
    ("negative radius", lambda d: d["obstacles"].append(
        {"circle": {"center": [8, 2], "radius": -1}}), "obstacles[2].circle.radius", "> 0"),
    ("sensor beams not integer", lambda d: d.update(sensor={"beams": 2.5}), "sensor.beams",
     "expected an integer"),
    ("unknown perception", lambda d: d.update(sensor={"perception": "radar"}),
     "sensor.perception", "expected one of sensor, oracle, sonar"),
    ("3D robot in a 2D scene", lambda d: d.update(robot={"box": [1, 1, 1]}), "robot.box",
     "3D robot in a 2D scene"),
]


@pytest.mark.parametrize("mutation,field,fragment", [c[1:] for c in CASES],
                         ids=[c[0] for c in CASES])
def test_malformed_scene_reports_file_field_and_problem(tmp_path, mutation, field, fragment):
    f = write(tmp_path, mutate(mutation))
    lines = problems_of(f)
    assert any(line.startswith(f"{f}: {field}: ") and fragment in line for line in lines), lines
    assert all("\n" not in line for line in lines)


def test_not_yaml(tmp_path):
    f = write(tmp_path, "name: [unclosed\nworkspace: {")
    (line,) = problems_of(f)
    assert line.startswith(f"{f}: not valid YAML (line")


def test_not_a_mapping(tmp_path):
    f = write(tmp_path, "- 1\n- 2\n")
    assert problems_of(f) == [f"{f}: expected a mapping at the top level, got a list"]


def test_empty_file_is_not_a_mapping(tmp_path):
    f = write(tmp_path, "")
    assert "expected a mapping at the top level" in problems_of(f)[0]


def test_unsafe_yaml_tags_are_refused(tmp_path):
    f = write(tmp_path, "name: !!python/object/apply:os.system ['echo hi']\n")
    assert "not valid YAML" in problems_of(f)[0]


def test_file_over_size_limit_is_refused_unread(tmp_path):
    f = write(tmp_path, "name: x\n" + "#" * 2000)
    (line,) = problems_of(f, limits=LoadLimits(max_file_bytes=1000))
    assert line.startswith(f"{f}: ") and "over the limit of 1,000 bytes" in line


def test_grid_over_memory_limit_is_refused(tmp_path):
    d = mutate(lambda d: d.update(grid={"origin": [0, 0], "cell_size": 0.1,
                                        "rows": ["." * 100] * 100}))
    f = write(tmp_path, d)
    lines = problems_of(f, limits=LoadLimits(max_grid_cells=5000))
    assert any("grid.rows: 100x100 cells exceed the limit of 5,000 cells" in x for x in lines)


def test_referenced_map_over_limit_is_refused_from_its_header(tmp_path):
    (tmp_path / "big.map").write_text("type octile\nheight 100000\nwidth 100000\nmap\n")
    d = mutate(lambda d: d.update(grid={"origin": [0, 0], "cell_size": 1, "map": "big.map"}))
    f = write(tmp_path, d)
    lines = problems_of(f)
    assert any(x.startswith(f"{f}: grid.map: ") and "exceed the limit" in x for x in lines)


def test_missing_file():
    (line,) = problems_of(Path("/nonexistent/scene.yaml"))
    assert line == "/nonexistent/scene.yaml: scene file not found"


def test_every_problem_is_listed(tmp_path):
    d = mutate(lambda d: (d.update(start=[1, float("nan")], goal="x"),
                          d["obstacles"][1].update(polygon=[[0, 0]])))
    lines = problems_of(write(tmp_path, d))
    assert len(lines) == 3
    assert [x.split(": ")[1] for x in lines] == ["start[1]", "goal", "obstacles[1].polygon"]


def test_valid_grid_and_moving_obstacles_load(tmp_path):
    d = mutate(lambda d: d.update(
        grid={"origin": [0, 0], "cell_size": 0.5, "rows": ["@...", "...."]},
        moving_obstacles=[{"shape": {"rectangle": {"min": [-0.2, -0.2], "max": [0.2, 0.2]}},
                           "trajectory": {"waypoints": [[0, 7, 2], [4, 7, 8]],
                                          "mode": "pingpong"}}],
        sensor={"beams": 8, "max_range": 1.5}))
    s = load_scene(write(tmp_path, d))
    assert s.grid.shape == (2, 4) and s.grid.blocked()[0, 0]
    traj = s.moving_obstacles[0].trajectory
    assert list(traj.position(2.0)) == [7.0, 5.0]
    assert list(traj.position(6.0)) == [7.0, 5.0]  # on the way back
    assert list(traj.position(8.0)) == [7.0, 2.0]
    assert s.sensor.beams == 8 and s.sensor.max_range == 1.5


def test_round_trip_equal(tmp_path):
    d = mutate(lambda d: d.update(
        moving_obstacles=[{"shape": {"circle": {"center": [0, 0], "radius": 0.3}},
                           "trajectory": {"waypoints": [[0, 5, 1], [3, 5, 2], [6, 5, 1]],
                                          "mode": "loop"}}],
        grid={"origin": [0, 0], "cell_size": 0.5, "rows": ["....", "...@"]},
        tags=["a", "b"], description="round trip",
        sensor={"beams": 4, "perception": "sonar", "guard": False}))
    a = load_scene(write(tmp_path, d, "a.yaml"))
    b = load_scene(write(tmp_path, dump_scene(a), "b.yaml"))
    assert a == b
    assert parse_scene(yaml.safe_load(dump_scene(b)), "c") == a


def test_3d_scene_loads(tmp_path):
    d = {"name": "v", "workspace": {"min": [0, 0, 0], "max": [4, 4, 4]},
         "robot": {"box": [0.2, 0.2, 0.2]}, "start": [0.5, 0.5, 0.5], "goal": [3.5, 3.5, 3.5],
         "obstacles": [{"box": {"min": [1, 1, 0], "max": [2, 2, 4]}},
                       {"convex": [[3, 0, 0], [4, 0, 0], [3, 1, 0], [3, 0, 1]]}]}
    s = load_scene(write(tmp_path, d))
    assert s.dim == 3 and len(s.obstacles) == 2
    d["obstacles"].append({"convex": [[0, 0, 2], [1, 0, 2], [0, 1, 2], [1, 1, 2]]})
    lines = problems_of(write(tmp_path, d))
    assert any("obstacles[2].convex: zero volume" in x for x in lines)


def _mover(waypoints, **traj):
    return {"shape": {"circle": {"center": [0, 0], "radius": 0.2}},
            "trajectory": {"waypoints": waypoints, **traj}}


def test_a_moving_obstacle_faster_than_3_m_s_must_declare_it(tmp_path):
    # 4 m in 1 s on the second leg: 4 m/s
    fast = [[0, 7, 2], [2, 7, 4], [3, 7, 8]]
    lines = problems_of(write(tmp_path, mutate(lambda d: d.update(
        moving_obstacles=[_mover([[0, 7, 2], [4, 7, 8]]), _mover(fast)]))))
    assert lines == [f"{tmp_path / 'x.yaml'}: moving_obstacles[1].trajectory.waypoints: "
                     "moves at 4.00 m/s, faster than 3 m/s; declare max_speed to allow it"]
    s = load_scene(write(tmp_path, mutate(lambda d: d.update(
        moving_obstacles=[_mover(fast, max_speed=4.0)]))))
    assert s.moving_obstacles[0].trajectory.fastest == pytest.approx(4.0)
    assert s.moving_obstacles[0].trajectory.max_speed == 4.0
    lines = problems_of(write(tmp_path, mutate(lambda d: d.update(
        moving_obstacles=[_mover(fast, max_speed=3.5)]))))
    assert lines[0].endswith("moves at 4.00 m/s, faster than its declared max_speed 3.5 m/s")
    lines = problems_of(write(tmp_path, mutate(lambda d: d.update(
        moving_obstacles=[_mover(fast, max_speed=0)]))))
    assert lines[0].endswith("moving_obstacles[0].trajectory.max_speed: must be > 0 m/s, got 0")


def test_a_declared_speed_survives_the_round_trip_and_no_declaration_keeps_the_hash(tmp_path):
    from benchmarks.world.scene import content_hash

    plain = load_scene(write(tmp_path, mutate(lambda d: d.update(
        moving_obstacles=[_mover([[0, 7, 2], [4, 7, 8]])])), "a.yaml"))
    assert "max_speed" not in dump_scene(plain)  # scenes that declare nothing are unchanged
    fast = load_scene(write(tmp_path, mutate(lambda d: d.update(
        moving_obstacles=[_mover([[0, 7, 2], [1, 7, 6]], max_speed=4.0)])), "b.yaml"))
    assert load_scene(write(tmp_path, dump_scene(fast), "c.yaml")) == fast
    assert content_hash(fast) != content_hash(plain)


def test_a_recorded_walk_runs_from_start_to_goal_and_survives_the_round_trip(tmp_path):
    walk = {"waypoints": [[0, 1, 1], [4, 5, 5], [8, 9, 9]]}
    a = load_scene(write(tmp_path, mutate(lambda d: d.update(human=walk)), "a.yaml"))
    assert a.human.waypoints[-1] == (8.0, (9.0, 9.0))
    assert load_scene(write(tmp_path, dump_scene(a), "b.yaml")) == a
    for bad, field, fragment in (
            ({"waypoints": [[0, 2, 1], [8, 9, 9]]}, "human.waypoints[0]", "starts at the scene's"),
            ({"waypoints": [[1, 1, 1], [8, 9, 9]]}, "human.waypoints[0]", "starts at t = 0"),
            ({"waypoints": [[0, 1, 1], [8, 9, 8]]}, "human.waypoints[1]", "ends at the scene's"),
            ({"waypoints": [[0, 1, 1], [8, 9, 9]], "mode": "loop"}, "human.waypoints",
             "loop must end where it starts"),
            ({"waypoints": [[0, 1, 1], [1, 9, 9]]}, "human.waypoints", "faster than 3 m/s")):
        (problem,) = problems_of(write(tmp_path, mutate(lambda d, b=bad: d.update(human=b))))
        assert f": {field}: " in problem and fragment in problem, problem


def test_content_hash_is_the_sha256_of_the_scene_with_its_grid_rows_inline():
    # stored sweeps are resumed by these hashes: the text hashed is the scene's dict with
    # the grid's rows written inline, however content_hash builds it
    import hashlib
    import json

    from benchmarks.world.scene import content_hash, scene_to_dict
    from benchmarks.world.scenesets import resolve

    from support import SCENES

    def spelled_out(scene) -> str:
        d = scene_to_dict(scene)
        d.pop("name", None)
        if scene.grid is not None:
            d["grid"] = {**scene.grid.to_dict(), "rows": list(scene.grid.rows)}
            d["grid"].pop("map", None)
        text = json.dumps(d, sort_keys=True, separators=(",", ":"), default=float)
        return hashlib.sha256(text.encode()).hexdigest()[:12]

    grids = [src.load() for src in resolve(str(SCENES / "movingai" / "arena.map.scen"))][:3]
    assert grids and all(s.grid is not None for s in grids)
    assert grids[0].grid is grids[1].grid  # a map's scenarios share the grid (and its text)
    for scene in grids + [load_scene(SCENES / "basic" / "wall.yaml")]:
        assert content_hash(scene) == spelled_out(scene)
        assert content_hash(scene) == content_hash(scene)  # once cached, the same


def test_a_sweeps_scene_hashes_on_threads_are_each_scenes_own_in_order():
    # a sweep's identity hashes its scenes on a thread per core: every hash must be the
    # scene's own, in the scenes' order, however the scenes share maps
    from benchmarks.harness.folder import content_hashes
    from benchmarks.world.scene import content_hash
    from benchmarks.world.scenesets import resolve

    from support import SCENES

    grids = [src.load() for src in resolve(str(SCENES / "movingai" / "arena.map.scen"))][:40]
    plain = [load_scene(SCENES / "basic" / name) for name in ("wall.yaml", "open.yaml")]
    scenes = plain[:1] + grids[:20] + plain[1:] + grids[20:]
    for scene in scenes:
        if scene.grid is not None:
            scene.grid.__dict__.pop("_rows", None)  # the rows' text built anew
    want = [content_hash(s) for s in scenes]
    assert len(set(want)) == len(scenes)  # every scenario differs
    assert content_hashes(scenes, threads=3) == want
    assert content_hashes(scenes, threads=1) == want
