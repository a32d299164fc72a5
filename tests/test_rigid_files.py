"""Rigid-body scene files: poses and meshes in the scene format, bad mesh files as one
line naming file and field, and OMPL.app problems (files the test writes itself:
trimesh primitives exported to COLLADA and STL; OMPL.app's own are never shipped)."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import numpy as np
import pytest
import trimesh

from benchmarks.errors import SceneError
from benchmarks.world.loader import load_scene
from benchmarks.world.meshes import MeshShape
from benchmarks.world.omplapp import load_cfg

ROBOT = "{polygon: [[-1.5, -0.2], [1.5, -0.2], [1.5, 0.2], [-1.5, 0.2]], rotates: true}"
WALLS = ("  - rectangle: {min: [0, 4.8], max: [4.6, 5.2]}\n"
         "  - rectangle: {min: [5.4, 4.8], max: [10, 5.2]}\n")


def _write(tmp_path, name, text):
    f = tmp_path / name
    f.write_text(text)
    return f


def _problems(path) -> list[str]:
    with pytest.raises(SceneError) as e:
        load_scene(path)
    return [str(p) for p in e.value.problems]


def test_a_rotating_robot_s_poses_are_read_and_checked(tmp_path):
    ok = _write(tmp_path, "ok.yaml", f"name: ok\nworkspace: {{min: [0, 0], max: [10, 10]}}\n"
                f"robot: {ROBOT}\nstart: [2, 2, 0]\ngoal: [8, 8, 1.5]\nobstacles:\n{WALLS}")
    scene = load_scene(ok)
    assert scene.rotates and scene.space.value == "SE2" and scene.goal == (8, 8, 1.5)
    short = _write(tmp_path, "short.yaml", ok.read_text().replace("goal: [8, 8, 1.5]",
                                                                  "goal: [8, 8]"))
    assert any("goal: a rotating robot's pose is 3 numbers [x, y, theta], got 2" in p
               for p in _problems(short))
    hit = _write(tmp_path, "hit.yaml", ok.read_text().replace("start: [2, 2, 0]",
                                                              "start: [5, 5, 0]"))
    assert any(p.endswith("start: the robot at [5.0, 5.0, 0.0] collides with obstacles[0]")
               for p in _problems(hit))
    moving = _write(tmp_path, "moving.yaml", ok.read_text() + (
        "moving_obstacles:\n  - shape: {circle: {center: [0, 0], radius: 0.2}}\n"
        "    trajectory: {waypoints: [[0, 1, 1], [10, 9, 1]], speed: 0.5}\n"))
    assert any("moving_obstacles: not supported with a rotating robot" in p
               for p in _problems(moving))


def test_an_se3_pose_needs_a_unit_quaternion(tmp_path):
    text = ("name: q\nworkspace: {min: [0, 0, 0], max: [10, 10, 10]}\n"
            "robot: {box: [1, 0.2, 0.2], rotates: true}\n"
            "start: [2, 2, 2, 0, 0, 0, 1]\ngoal: [8, 8, 8, 0, 0, 0.7071068, 0.7071068]\n")
    scene = load_scene(_write(tmp_path, "q.yaml", text))
    assert scene.space.value == "SE3" and math.isclose(np.linalg.norm(scene.goal[3:]), 1.0)
    bad = _write(tmp_path, "bad.yaml", text.replace("0, 0, 0.7071068, 0.7071068", "0, 0, 0.5, 0.5"))
    assert any("goal: (qx, qy, qz, qw) is not a unit quaternion (norm 0.707107)" in p
               for p in _problems(bad))


def _box_dae(path, extents, center=(0, 0, 0), up=None):
    box = trimesh.creation.box(extents=extents)
    box.apply_translation(center)
    data = trimesh.exchange.dae.export_collada(box)
    if up is not None:
        data = data.replace(b"<up_axis>Y_UP</up_axis>", f"<up_axis>{up}</up_axis>".encode())
    path.write_bytes(data)


def test_mesh_obstacles_in_3d_and_their_footprint_in_the_plane(tmp_path):
    _box_dae(tmp_path / "wall.dae", (0.4, 10, 2), center=(5, 5, 0))
    trimesh.creation.box(extents=(0.4, 10, 2)).export(tmp_path / "wall.stl")
    three = _write(tmp_path, "three.yaml",
                   "name: m3\nworkspace: {min: [0, 0, -1], max: [10, 10, 1]}\n"
                   "robot: {box: [0.2, 0.2, 0.2]}\nstart: [1, 5, 0]\ngoal: [9, 5, 0]\n"
                   "obstacles:\n  - mesh: {file: wall.dae}\n")
    scene = load_scene(three)
    assert isinstance(scene.obstacles[0], MeshShape) and scene.has_meshes
    from benchmarks.world.rigid import world_for

    world = world_for(scene)
    assert not world.segment_valid((1, 5, 0), (9, 5, 0))  # through the wall
    assert world.segment_valid((1, 5, 0), (1, 9, 0))
    planar = _write(tmp_path, "planar.yaml", "name: m2\nworkspace: {min: [0, 0], max: [10, 10]}\n"
                    "robot: {polygon: [[-0.1, -0.1], [0.1, -0.1], [0.1, 0.1], [-0.1, 0.1]]}\n"
                    "start: [1, 5]\ngoal: [9, 5]\nobstacles:\n  - mesh: {file: wall.dae}\n")
    flat = load_scene(planar)
    xs = np.vstack([o.outline() for o in flat.obstacles])
    # the wall's footprint (edge-on faces thickened by a millionth of the size)
    assert np.allclose([xs[:, 0].min(), xs[:, 0].max()], [4.8, 5.2], atol=1e-4)
    assert np.allclose([xs[:, 1].min(), xs[:, 1].max()], [0, 10], atol=1e-4)


def test_assimp_frame_turns_a_z_up_document_to_y_up(tmp_path):
    from benchmarks.world.meshes import MeshFrame, load_mesh

    _box_dae(tmp_path / "z.dae", (1, 2, 3), up="Z_UP")
    as_file = load_mesh(tmp_path, "z.dae", "x.yaml", "f")
    turned = load_mesh(tmp_path, "z.dae", "x.yaml", "f", MeshFrame.ASSIMP)
    assert np.allclose(np.ptp(as_file.vertices, axis=0), [1, 2, 3])
    assert np.allclose(np.ptp(turned.vertices, axis=0), [1, 3, 2])  # (x, y, z) -> (x, z, -y)


@pytest.mark.parametrize("case, content, fragment", [
    ("missing", None, "mesh file not found"),
    ("broken", b"<COLLADA><library_geometries><geometry>", "not a readable dae mesh"),
    ("entity", b'<?xml version="1.0"?><!DOCTYPE x [<!ENTITY a "aaaa">]><COLLADA/>',
     "COLLADA with XML entity declarations is refused"),
    ("nan", "stl-nan", "a vertex coordinate is not a finite number"),
    ("outside", "../elsewhere.dae", "is outside the scene's folder"),
])
def test_a_bad_mesh_is_one_line_naming_file_and_field(tmp_path, case, content, fragment):
    name = f"{case}.dae"
    if content == "stl-nan":
        name = "nan.stl"
        box = trimesh.creation.box()
        box.vertices[0] = [np.nan, 0, 0]
        (tmp_path / name).write_bytes(trimesh.exchange.stl.export_stl_ascii(box).encode())
    elif isinstance(content, str):
        name = content
    elif content is not None:
        (tmp_path / name).write_bytes(content)
    f = _write(tmp_path, f"{case}.yaml", "name: b\nworkspace: {min: [0, 0, 0], max: [1, 1, 1]}\n"
               "robot: {box: [0.1, 0.1, 0.1]}\nstart: [0.2, 0.2, 0.2]\ngoal: [0.8, 0.8, 0.8]\n"
               f"obstacles:\n  - mesh: {{file: {name}}}\n")
    problems = _problems(f)
    assert len(problems) == 1 and fragment in problems[0], problems
    assert "obstacles[0].mesh" in problems[0]


def test_a_mesh_over_the_face_limit_is_refused(tmp_path):
    from benchmarks.world.limits import LoadLimits

    trimesh.creation.icosphere(subdivisions=3).export(tmp_path / "ball.stl")  # 1280 faces
    f = _write(tmp_path, "ball.yaml", "name: b\nworkspace: {min: [0, 0, 0], max: [9, 9, 9]}\n"
               "robot: {box: [0.1, 0.1, 0.1]}\nstart: [3, 3, 3]\ngoal: [8, 8, 8]\n"
               "obstacles:\n  - mesh: {file: ball.stl}\n")
    with pytest.raises(SceneError) as e:
        load_scene(f, LoadLimits(max_mesh_faces=1000))
    assert "1,280 triangles is over the limit of 1,000" in str(e.value)


def _omplapp_problem(folder):
    """A planar OMPL.app-style problem: a wall with a slot 10 wide, narrower than the bar
    robot is long (12), its meshes COLLADA (Z_UP, as OMPL.app's), with a [planner] and a
    .path. (With an 8-wide slot RRTConnect's solve times had a tail: 5.7 s in 200 runs,
    and CI under coverage once passed the 7.5 s limit; at 10 wide 1.0 s in 200.)"""
    walls = trimesh.util.concatenate([
        trimesh.creation.box(extents=(46, 2, 4)).apply_translation((-28, 0, 0)),
        trimesh.creation.box(extents=(46, 2, 4)).apply_translation((28, 0, 0))])
    # written Y-up by trimesh: declare Z_UP as OMPL.app's files do and store it turned,
    # so Assimp's turn (x, y, z) -> (x, z, -y) brings the plane back to x-y
    walls.apply_transform(trimesh.transformations.rotation_matrix(math.pi / 2, (1, 0, 0)))
    data = trimesh.exchange.dae.export_collada(walls).replace(b"Y_UP", b"Z_UP")
    (folder / "slot_env.dae").write_bytes(data)
    bar = trimesh.creation.box(extents=(12, 1.6, 2)).apply_translation((3, 3, 1))
    bar.apply_transform(trimesh.transformations.rotation_matrix(math.pi / 2, (1, 0, 0)))
    data = trimesh.exchange.dae.export_collada(bar).replace(b"Y_UP", b"Z_UP")
    (folder / "bar_robot.dae").write_bytes(data)
    (folder / "slot.cfg").write_text(
        "[problem]\nname = Slot\nrobot = bar_robot.dae\nworld = slot_env.dae\n"
        "start.x = 0.0\nstart.y = -20.0\nstart.theta = 0.0\n"
        "goal.x = 0.0\ngoal.y = 20.0\ngoal.theta = 0.0\n"
        "volume.min.x = -50.0\nvolume.min.y = -50.0\nvolume.max.x = 50.0\nvolume.max.y = 50.0\n"
        "[benchmark]\ntime_limit=7.5\nmem_limit=1000.0\nrun_count=2\n"
        "[planner]\nrrtconnect=\nkpiece=\nrrtconnect=\nrrtconnect.range=5\n")
    (folder / "slot.path").write_text("0 -20 0\n0 -10 1.5707963\n0 10 1.5707963\n0 20 0\n")
    return folder / "slot.cfg"


def test_an_omplapp_problem_imports_with_its_path_as_reference(tmp_path):
    cfg = _omplapp_problem(tmp_path)
    scene = load_cfg(cfg)
    assert scene.space.value == "SE2" and scene.start == (0.0, -20.0, 0.0)
    assert np.allclose(np.ptp(scene.robot.points(), axis=0), [12, 1.6], atol=1e-4)
    assert np.allclose(scene.robot.points().mean(axis=0), 0, atol=1e-4)  # about its centre
    assert scene.reference_length == pytest.approx(40.0)  # the .path certified
    assert scene.benchmark.time_limit_s == 7.5 and scene.benchmark.run_count == 2
    assert scene.benchmark.planners == ("rrtconnect", "kpiece")
    (tmp_path / "slot.path").write_text("0 -20 0\n0 20 0\n")  # through the wall: refused
    assert load_cfg(cfg).reference_length is None


def test_benchmark_run_on_an_omplapp_problem_uses_its_settings(tmp_path):
    cfg = _omplapp_problem(tmp_path)
    out = tmp_path / "res"
    res = subprocess.run([sys.executable, "-m", "benchmarks", "run", str(cfg), "--out", str(out),
                          "-q"], capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr
    assert "[planner] names without a planner in the registry (not run): kpiece" in res.stderr
    records = [json.loads(line) for line in (out / "runs.jsonl").read_text().splitlines()]
    assert [r["planner"] for r in records] == ["rrtconnect", "rrtconnect"]  # run_count=2
    for r in records:
        assert r["time_limit_s"] == 7.5 and r["space"] == "SE2"
        assert r["status"] == "solved" and r["certified"], r["message"]
        assert r["reference_kind"] == "rigid-upper" and r["state_length"] >= r["length_m"]
        assert len(r["path"][0]) == 3


def test_benchmark_check_names_a_bad_problem_and_checks_the_rest(tmp_path):
    _omplapp_problem(tmp_path)
    (tmp_path / "car.cfg").write_text((tmp_path / "slot.cfg").read_text().replace(
        "[problem]\n", "[problem]\ncontrol = kinematic_car\n"))
    (tmp_path / "gone.cfg").write_text((tmp_path / "slot.cfg").read_text().replace(
        "slot_env.dae", "absent.dae"))
    res = subprocess.run([sys.executable, "-m", "benchmarks", "check", str(tmp_path)],
                         capture_output=True, text=True, timeout=300)
    assert res.returncode == 2
    lines = (res.stdout + res.stderr).splitlines()
    assert any("car.cfg: [problem] control: 'kinematic_car': kinodynamic" in x for x in lines)
    assert any("absent.dae: obstacles[0].mesh.file: mesh file not found" in x for x in lines)
    assert any("slot.cfg: ok; SE2" in x and "its .path certified" in x for x in lines), lines
    assert not any("Traceback" in x for x in lines)
