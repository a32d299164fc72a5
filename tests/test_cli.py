"""The ``benchmark`` command as a user runs it (subprocesses, real output)."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from support import REPO, SCENES, assert_clean, bench, cli_env


@pytest.mark.parametrize("cmd", [[], ["check"], ["show"], ["plan"]])
def test_help(cmd):
    out = bench(*cmd, "--help")
    assert out.returncode == 0 and "usage: benchmark" in out.stdout


def test_check_shipped_scenes():
    """Every shipped scene validates; of the 80 dynamic-family scenes, whose space-time
    oracle takes half a second each, the first member of each family (the others are
    the same generator with other parameters; `benchmark check scenes/dynamic-families`
    checks them all), and of the noisy set's dynamic layouts the faultless ones."""
    sets = [str(p) for p in sorted((REPO / "scenes").iterdir())
            if p.is_dir() and p.name not in ("dynamic-families", "noisy")]
    # the noisy set's dynamic layouts are the dynamic set's under another sensor, which
    # the oracle does not read: their faultless members stand for them
    sets += [str(f) for f in sorted((REPO / "scenes" / "noisy").glob("*.yaml"))
             if not f.name.startswith("dynamic-") or f.name.endswith("misreads0.0.yaml")]
    firsts = {}
    for f in sorted((REPO / "scenes" / "dynamic-families").glob("*.yaml")):
        firsts.setdefault(f.stem.split("-")[0], str(f))
    assert len(firsts) == 12
    out = bench("check", *sets, *firsts.values(), "--quiet")
    assert out.returncode == 0, out.stderr
    out = bench("check", "scenes/basic")
    assert out.returncode == 0 and "checked 7 file(s): 7 ok, 0 with problems" in out.stdout


def test_check_lists_every_problem_of_every_file(tmp_path):
    (tmp_path / "a.yaml").write_text("name: a\nworkspace: {min: [0, 0], max: [1, 1]}\n"
                                     "robot: {polygon: [[0, 0], [0.1, 0]]}\n"
                                     "start: [0.5, 0.5]\ngoal: [2, 0.5]\n")
    (tmp_path / "b.yaml").write_text("[1, 2")
    out = bench("check", str(tmp_path))
    assert out.returncode == 2
    lines = out.stderr.strip().splitlines()
    assert lines[:2] == [
        f"{tmp_path / 'a.yaml'}: robot.polygon: needs at least 3 vertices, got 2",
        f"{tmp_path / 'a.yaml'}: goal: [2.0, 0.5] is outside the workspace [0.0, 0.0]..[1.0, 1.0]",
    ], lines
    assert len(lines) == 3 and lines[2].startswith(f"{tmp_path / 'b.yaml'}: not valid YAML (line")
    assert_clean(out)


def test_check_prints_each_moving_obstacles_fastest_speed():
    out = bench("check", "scenes/dynamic/two-crossers.yaml")
    assert out.returncode == 0, out.stderr
    # two pingpong crossers: 8 m (y 9 -> 1) in 6 s, and 8 m (y 1 -> 9) in 5 s; the blind
    # robot's drive is held by tests/test_collision_queries.py
    assert out.stdout.splitlines()[0] == ("scenes/dynamic/two-crossers.yaml: ok; fastest "
                                          "moving obstacle speeds (m/s): 1.33 1.60; a blind "
                                          "robot on the static shortest path is hit at 3.0 s")


def test_show_writes_png(tmp_path):
    png = tmp_path / "s.png"
    out = bench("show", "scenes/dynamic/circling.yaml", "-o", str(png))
    assert out.returncode == 0, out.stderr
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert_clean(out)


def test_plan_prints_status_time_length_certified_and_draws(tmp_path):
    png = tmp_path / "p.png"
    out = bench("plan", "scenes/basic/wall.yaml", "--planner", "rrtconnect", "--time-limit",
                "10", "-o", str(png))  # RRT-Connect stops at its first path
    assert out.returncode == 0, out.stderr
    for key in ("status     exact_solution", "time       ", "length     ",
                "certified  yes"):
        assert key in out.stdout, out.stdout
    assert png.stat().st_size > 1000
    assert_clean(out)


def test_plan_movingai_scenario_prints_reference():
    out = bench("plan", "scenes/movingai/arena.map.scen#20", "--planner", "rrtconnect+simplify")
    assert out.returncode == 0, out.stdout + out.stderr
    assert "reference" in out.stdout and "certified  yes" in out.stdout


def test_verbose_shows_ompl_log():
    out = bench("--verbose", "plan", "scenes/basic/open.yaml")
    assert "RRTConnect" in out.stdout + out.stderr


@pytest.mark.parametrize("args,fragment", [
    (["plan", "scenes/basic/wall.yaml", "--planner", "rrtconect"],
     "unknown planner 'rrtconect' (did you mean 'rrtconnect'?)"),
    (["plan", "scenes/basic/nope.yaml"], "no such scene file, folder or set"),
    (["plan", "basik"], "(did you mean 'basic'?)"),
    (["plan", "basic"], "names 7 scenes; give one scene file"),
    (["show", "scenes/basic/wall.yaml", "-o", "/nonexistent/dir/x.png"], "does not exist"),
])
def test_bad_input_is_one_line_and_exit_2(args, fragment):
    out = bench(*args)
    assert out.returncode == 2
    assert fragment in out.stderr and len(out.stderr.strip().splitlines()) == 1, out.stderr
    assert_clean(out)


def test_a_folder_whose_scenes_are_in_sub_folders_is_refused_naming_them(tmp_path):
    # `benchmark run CORPUS` where the scene files sit one folder down ran 0 runs, wrote
    # an empty report and exited 0
    (tmp_path / "corpus" / "maps").mkdir(parents=True)
    (tmp_path / "corpus" / "maps" / "open.yaml").write_text(
        (SCENES / "basic" / "open.yaml").read_text())
    out = tmp_path / "out"
    res = bench("run", str(tmp_path / "corpus"), "--planners", "rrtconnect", "--out", str(out))
    assert res.returncode == 2, res.stdout + res.stderr
    assert len(res.stderr.strip().splitlines()) == 1, res.stderr
    assert "a folder without scene files" in res.stderr and "sub-folders with scenes: maps" \
        in res.stderr
    assert not (out / "runs.jsonl").exists() and not (out / "report.html").exists()
    assert_clean(res)


def test_malformed_scene_in_plan(tmp_path):
    f = tmp_path / "x.yaml"
    f.write_text("name: x\nworkspace: {min: [0, 0], max: [1, 1]}\nrobot: {polygon: "
                 "[[0, 0], [0.1, 0], [0, 0.1]]}\nstart: [0.2, 0.2]\ngoal: [0.8, .nan]\n")
    out = bench("plan", str(f))
    assert out.returncode == 2
    assert out.stderr.strip() == f"{f}: goal[1]: must be finite, got nan"


def test_bad_option_value():
    out = bench("plan", "scenes/basic/wall.yaml", "--time-limit", "-3")
    assert out.returncode == 2 and "must be a positive number" in out.stderr


HEAVY = ("numba", "ompl", "matplotlib", "scipy", "pandas", "fcl", "potplan.globalmap")


def test_the_parser_and_the_scene_readers_load_no_planner_kernel_or_plotting():
    """``benchmark --help``, ``check`` and bad input answer without importing numba,
    OMPL or matplotlib: what they need (the parser, the scene readers, the error types,
    the planner's seam) stays light, and the package's names load on first use."""
    probe = ("import json, sys\n"
             "import benchmarks.cli.main as m, benchmarks.world.loader, potplan.problem\n"
             "m.build_parser()\n"
             f"print(json.dumps([k for k in {HEAVY!r} if k in sys.modules]))\n"
             "import potplan\n"
             "print(potplan.PotentialAStar.__module__, sorted(potplan.__all__) == "
             "sorted(n for n in dir(potplan) if n in potplan.__all__))\n")
    out = subprocess.run([sys.executable, "-c", probe], cwd=REPO, env=cli_env(),
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    loaded, names = out.stdout.splitlines()
    assert json.loads(loaded) == []
    assert names == "potplan.planner True"
