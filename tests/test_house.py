"""The house's contracts (issue 9): plugins, the leaf registry, the problem interface,
OMPL's goal contract, typed statuses, run identity, the sweep lock and resume refusal."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap

import pytest
from ompl import base as ob
from ompl import geometric as og

from baselines import registry
from baselines.registry import PlannerKind, RegistryError
from benchmarks.harness.records import RunRecord, RunSpec, RunStatus, SchemaError, run_seed
from benchmarks.harness.store import ResultStore, SweepLock
from benchmarks.world.loader import parse_scene
from benchmarks.world.ompl_setup import OmplStatus
from benchmarks.world.scene import content_hash
from benchmarks.world.scenesets import resolve, scene_key
from potplan import PotentialAStar, PotentialAStarConfig
from potplan.errors import PotplanError

from support import BASE_2D, REPO, SCENES, bench, iterations, records

PLUGIN = REPO / "examples" / "my_planners.py"


# -- plugins --------------------------------------------------------------------------------
def test_a_plugin_files_planner_is_listed_runs_isolated_and_is_recorded(tmp_path):
    listed = bench("list", "--plugin", str(PLUGIN))
    assert listed.returncode == 0, listed.stderr
    assert "straight-rrt" in listed.stdout and f"plugin {PLUGIN}" in listed.stdout
    out = tmp_path / "r"
    res = bench("run", "scenes/basic/wall.yaml", "scenes/basic/open.yaml", "--planners",
                "straight-rrt,potplan", "--plugin", str(PLUGIN), "--out", str(out), "-q")
    assert res.returncode == 0, res.stderr
    mine = [r for r in records(out) if r["planner"] == "straight-rrt"]
    assert len(mine) == 2 and all(r["status"] == "solved" and r["certified"] for r in mine)
    assert mine[0]["config"] == {"range_fraction": 0.5, "goal_bias": 0.3}
    assert mine[0]["kind"] == "sampling" and mine[0]["peak_memory_mb"] > 0  # in a child
    (plugin,) = json.loads((out / "meta.json").read_text())["plugins"]
    assert plugin["path"] == str(PLUGIN) and len(plugin["sha256"]) == 64
    plan = bench("plan", "scenes/basic/wall.yaml", "--planner", "straight-rrt", "--plugin",
                 str(PLUGIN))
    assert plan.returncode == 0 and "certified  yes" in plan.stdout


def test_an_entry_point_package_registers_planners(tmp_path):
    pkg = tmp_path / "site"
    (pkg / "ep_planners-1.0.dist-info").mkdir(parents=True)
    (pkg / "ep_planners-1.0.dist-info" / "METADATA").write_text(
        "Metadata-Version: 2.1\nName: ep-planners\nVersion: 1.0\n")
    (pkg / "ep_planners-1.0.dist-info" / "entry_points.txt").write_text(
        "[potplan.planners]\nep = ep_planners:register_all\n")
    (pkg / "ep_planners.py").write_text(textwrap.dedent('''
        from ompl import geometric as og
        from baselines.registry import PlannerKind, register

        def register_all():
            register("ep-rrtconnect", lambda si, problem, config: og.RRTConnect(si), None,
                     "RRT-Connect from an entry point", kind=PlannerKind.SAMPLING)
    '''))
    env_path = os.pathsep.join([str(pkg), os.environ.get("PYTHONPATH", "")])
    env = {**os.environ, "POTPLAN_SCENES": str(SCENES), "PYTHONPATH": env_path}
    run = subprocess.run([sys.executable, "-m", "benchmarks", "run", "scenes/basic/open.yaml",
                          "--planners", "ep-rrtconnect", "--out", str(tmp_path / "r"), "-q"],
                         cwd=REPO, env=env, capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    (rec,) = records(tmp_path / "r")
    assert rec["planner"] == "ep-rrtconnect" and rec["status"] == "solved"
    listed = subprocess.run([sys.executable, "-m", "benchmarks", "list"], cwd=REPO, env=env,
                            capture_output=True, text=True, timeout=120)
    assert "ep-rrtconnect" in listed.stdout and "[entry point ep]" in listed.stdout


def test_a_broken_plugin_is_one_line_exit_2_and_leaves_the_registry_as_it_was(tmp_path):
    bad = tmp_path / "bad.py"
    bad.write_text("from baselines.registry import register\n"
                   "register('half-registered', lambda si, p, c: None)\n"
                   "raise RuntimeError('boom')\n")
    res = bench("list", "--plugin", str(bad))
    assert res.returncode == 2 and "Traceback" not in res.stderr
    assert res.stderr.count("\n") == 1 and "boom" in res.stderr and str(bad) in res.stderr
    with pytest.raises(RegistryError, match="boom"):
        registry.load_plugin_file(bad)
    assert "half-registered" not in registry.names()
    empty = tmp_path / "empty.py"
    empty.write_text("x = 1\n")
    with pytest.raises(RegistryError, match="registered no planner"):
        registry.load_plugin_file(empty)


def test_a_built_in_name_cannot_be_taken_and_names_are_checked():
    with pytest.raises(RegistryError, match="built-in planner"):
        registry.register("potplan", lambda si, p, c: og.RRT(si))
    with pytest.raises(RegistryError, match="built-in planner"):
        registry.register("rrt", lambda si, p, c: og.RRT(si), replace=True)
    with pytest.raises(RegistryError, match="lower-case"):
        registry.register("My Planner", lambda si, p, c: og.RRT(si))
    with pytest.raises(RegistryError, match="PlannerKind"):
        registry.register("kindless", lambda si, p, c: og.RRT(si), kind="sampling")
    with pytest.raises(RegistryError, match="built in"):
        registry.unregister("potplan")
    assert issubclass(registry.UnknownPlannerError, PotplanError)  # the CLI's one error base


def test_a_string_entry_point_is_imported_when_the_planner_is_made():
    spec = registry.register("lazy-rrt", "ompl.geometric:RRTConnect.__call__", None)
    try:
        assert spec.factory == "ompl.geometric:RRTConnect.__call__"
        broken = registry.register("broken-ep", "no_such_module:make", None)
        with pytest.raises(RegistryError, match="no_such_module"):
            broken.make(None)
    finally:
        registry.unregister("lazy-rrt")
        registry.unregister("broken-ep")


def test_every_builtin_has_a_kind_and_roles_for_the_claims():
    kinds = {s.name: s.kind for s in registry.specs() if registry.is_builtin(s.name)}
    assert kinds["potplan"] is PlannerKind.GRID and kinds["apf"] is PlannerKind.REACTIVE
    assert kinds["rrtconnect+simplify"] is PlannerKind.SAMPLING
    assert registry.with_tag("paper") == ["potplan-paper"]
    assert registry.with_tag("ours") == ["potplan"]
    # the paper's method as written: the move-count wave and the snapshot local map
    paper = registry.get("potplan-paper").config
    assert paper.potentials.value == "wavefront" and paper.prediction_horizon_s == 0
    assert paper.hull == "convex" and paper.mode == "astar"
    # its old name still reaches it (stored results, --planners, replay)
    assert registry.get("potplan-local-paper") is registry.get("potplan-paper")
    assert registry.canonical("potplan-local-paper") == "potplan-paper"
    assert registry.with_tag("paper-hit-and-leave") == ["bug-sensor"]
    assert set(registry.with_tag("hit-and-leave")) == {"bug1", "bug2", "bug-sensor"}


# -- the problem interface and OMPL's contracts ---------------------------------------------
def _plain_setup(valid):
    space = ob.RealVectorStateSpace(2)
    space.setBounds(0.0, 10.0)
    ss = og.SimpleSetup(space)
    ss.setStateValidityChecker(valid)
    return ss


def _state(si, x, y):
    s = si.allocState()
    s[0], s[1] = x, y
    return s


def test_apf_in_a_plain_ompl_problem_returns_a_named_status_and_a_reason():
    ss = _plain_setup(lambda s: not (4.5 <= s[0] <= 5.5))  # a wall across the line
    si = ss.getSpaceInformation()
    ss.setStartAndGoalStates(_state(si, 1, 5), _state(si, 9, 5))
    planner = registry.get("apf").make(si)
    ss.setPlanner(planner)
    budget = iterations(1_000_000)  # planner iterations, not seconds: it stops long before
    status = OmplStatus.of(ss.solve(budget))
    assert status is OmplStatus.APPROXIMATE_SOLUTION and status.label != "Unknown status"
    assert not ss.haveExactSolutionPath() and "local minimum" in planner.last_reason


def test_apf_plan_prints_its_reason():
    res = bench("plan", "scenes/basic/wall.yaml", "--planner", "apf")
    assert res.returncode == 1, res.stdout + res.stderr
    assert "reason     local minimum" in res.stdout
    assert "approximate: it does not reach the goal, not a solution" in res.stdout


@pytest.mark.parametrize("order", [(0, 1), (1, 0)])
def test_potplan_answers_goal_states_with_an_enclosed_and_a_reachable_goal(order):
    # (8.5, 8.5) is boxed in by two walls and the workspace boundary
    ss = _plain_setup(lambda s: not ((7 <= s[0] <= 7.3 and s[1] >= 7) or
                                     (7 <= s[1] <= 7.3 and s[0] >= 7)))
    si = ss.getSpaceInformation()
    goals = [(8.5, 8.5), (9.0, 2.0)]
    gs = ob.GoalStates(si)
    for k in order:
        gs.addState(_state(si, *goals[k]))
    pdef = ss.getProblemDefinition()
    pdef.addStartState(_state(si, 1, 1))
    ss.setGoal(gs)
    planner = PotentialAStar(si, PotentialAStarConfig(resolution=0.1))
    ss.setPlanner(planner)
    budget = iterations(1_000_000)
    assert OmplStatus.of(ss.solve(budget)) is OmplStatus.EXACT_SOLUTION, planner.last_reason
    path = ss.getSolutionPath()
    end = path.getState(path.getStateCount() - 1)
    assert (end[0], end[1]) == (9.0, 2.0) and path.check()


def test_potplan_says_what_it_does_with_a_goal_it_cannot_sample():
    class Region(ob.GoalRegion):
        def __init__(self, si):
            super().__init__(si)
            self.setThreshold(0.1)

        def distanceGoal(self, s):  # noqa: N802 (OMPL's name)
            return abs(s[0] - 9) + abs(s[1] - 9)

    ss = _plain_setup(lambda s: True)
    si = ss.getSpaceInformation()
    ss.getProblemDefinition().addStartState(_state(si, 1, 1))
    ss.setGoal(Region(si))
    planner = PotentialAStar(si)
    ss.setPlanner(planner)
    assert OmplStatus.of(ss.solve(1.0)) is OmplStatus.UNRECOGNIZED_GOAL_TYPE
    assert "cannot be sampled" in planner.last_reason


# -- schema and run identity ---------------------------------------------------------------
def test_seeds_and_keys_do_not_depend_on_where_the_checkout_is():
    (src,) = resolve(str(SCENES / "basic" / "wall.yaml"))
    assert src.key == "basic/wall.yaml"
    assert scene_key(str(SCENES / "movingai" / "x.map.scen") + "#12") == "movingai/x.map.scen#12"
    assert run_seed(1, "basic/wall.yaml", "rrt", 0) != run_seed(1, "basic/wall.yaml", "rrt", 1)


def test_the_run_id_covers_what_changes_a_run():
    base = RunSpec("s.yaml", "rrt", 0, 7, 1.0, 4096, "basic", "basic/s.yaml", "aaaa", "cfg1")
    variants = [RunSpec("s.yaml", "rrt", 0, 7, 1.0, 4096, "basic", "basic/s.yaml", "bbbb",
                        "cfg1"),  # scene content
                RunSpec("s.yaml", "rrt", 0, 7, 1.0, 4096, "basic", "basic/s.yaml", "aaaa",
                        "cfg2"),  # config
                RunSpec("s.yaml", "rrt", 1, 7, 1.0, 4096, "basic", "basic/s.yaml", "aaaa",
                        "cfg1"),  # index
                RunSpec("s.yaml", "rrt", 0, 8, 1.0, 4096, "basic", "basic/s.yaml", "aaaa",
                        "cfg1"),  # seed
                RunSpec("s.yaml", "rrt", 0, 7, 2.0, 4096, "basic", "basic/s.yaml", "aaaa",
                        "cfg1"),  # time limit
                RunSpec("s.yaml", "rrt", 0, 7, 1.0, 2048, "basic", "basic/s.yaml", "aaaa",
                        "cfg1"),  # memory limit
                RunSpec("s.yaml", "rrt", 0, 7, 1.0, 4096, "basic", "basic/s.yaml", "aaaa",
                        "cfg1", "oracle")]  # perception
    ids = {base.run_id} | {v.run_id for v in variants}
    assert len(ids) == 1 + len(variants)
    moved = RunSpec("/elsewhere/s.yaml", "rrt", 0, 7, 1.0, 4096, "basic", "basic/s.yaml",
                    "aaaa", "cfg1")
    assert moved.run_id == base.run_id  # the same run wherever the checkout is


def test_scene_content_hash_ignores_the_name_and_sees_every_obstacle():
    a = parse_scene(BASE_2D, "a.yaml")
    renamed = parse_scene({**BASE_2D, "name": "other"}, "b.yaml")
    moved = parse_scene({**BASE_2D, "goal": [9, 8.5]}, "a.yaml")
    assert content_hash(a) == content_hash(renamed) != content_hash(moved)


def test_records_refuse_other_schemas_and_unknown_fields():
    rec = RunRecord("x", "s", "set", "rrt", 0, 1, RunStatus.SOLVED, certified=True)
    back = RunRecord.from_json(rec.to_json())
    assert back.to_json() == rec.to_json() and back.status is RunStatus.SOLVED
    old = json.loads(rec.to_json())
    old["schema_version"] = 1
    with pytest.raises(SchemaError, match="schema version 1"):
        RunRecord.from_json(json.dumps(old))
    extra = {**json.loads(rec.to_json()), "surprise": 1}
    with pytest.raises(SchemaError, match="unknown fields surprise"):
        RunRecord.from_json(json.dumps(extra))


# -- one writer per folder, de-duplicated reading, resume refusal -----------------------------
def test_a_second_sweep_on_a_locked_folder_says_who_holds_it(tmp_path):
    out = tmp_path / "r"
    out.mkdir()
    with SweepLock(out):
        res = bench("run", "scenes/basic/open.yaml", "--planners", "rrtconnect", "--out",
                    str(out), "-q")
    assert res.returncode == 2 and f"pid {os.getpid()}" in res.stderr, res.stderr
    assert not (out / "runs.jsonl").exists()
    again = bench("run", "scenes/basic/open.yaml", "--planners", "rrtconnect", "--out",
                  str(out), "-q")  # released: the lock dies with its holder
    assert again.returncode == 0, again.stderr


def test_records_stored_twice_are_read_once(tmp_path):
    store = ResultStore(tmp_path / "runs.jsonl")
    rec = RunRecord("same-id", "s", "set", "rrt", 0, 1, RunStatus.SOLVED, certified=True)
    store.append(rec)
    store.append(rec)
    assert len(store.records()) == 1 and store.done_ids() == {"same-id"}


def test_a_lite_read_drops_only_the_per_step_lists_and_only_reads_the_ids_asked(tmp_path):
    store = ResultStore(tmp_path / "runs.jsonl")
    for k in range(3):
        rec = RunRecord(f"id-{k}", "s", "set", "rrt", k, 1, RunStatus.SOLVED, length_m=2.5,
                        certified=True, path=[[0.0, 0.0], [1.0, 1.0]], cycle_positions=[[0.0, 0.0]],
                        progress=[{"time REAL": 0.1}])
        store.append(rec)
    lite = store.records(lite=True)
    assert [r.path for r in lite] == [[], [], []] and all(r.length_m == 2.5 for r in lite)
    assert all(r.cycle_positions == [] and r.progress for r in lite)  # the logs use progress
    (one,) = store.iter_records(only={"id-1"})
    assert one.run_id == "id-1" and one.path == [[0.0, 0.0], [1.0, 1.0]]
    cut = RunRecord("id-cut", "s", "set", "rrt", 9, 1, RunStatus.SOLVED, certified=True,
                    path=[[0.0, 0.0]] * 9)
    with open(store.path, "a") as f:
        f.write(cut.to_json()[:-30] + "\n")  # a harness killed while writing its path
    assert "id-cut" not in store.done_ids() and len(store.records(lite=True)) == 3


def test_resume_refuses_a_changed_config_and_fresh_starts_over(tmp_path):
    out = tmp_path / "r"
    changed = tmp_path / "changed.py"
    changed.write_text(PLUGIN.read_text().replace("goal_bias: float = 0.3",
                                                  "goal_bias: float = 0.1"))
    args = ["run", "scenes/basic/open.yaml", "--planners", "straight-rrt", "--out", str(out),
            "-q"]
    first = bench(*args, "--plugin", str(PLUGIN))
    assert first.returncode == 0, first.stderr
    refused = bench(*args, "--plugin", str(changed))
    assert refused.returncode == 2
    assert "config of planner straight-rrt" in refused.stderr and "--fresh" in refused.stderr
    assert len(records(out)) == 1  # nothing mixed in
    fresh = bench(*args, "--plugin", str(changed), "--fresh")
    assert fresh.returncode == 0, fresh.stderr
    (rec,) = records(out)
    assert rec["config"]["goal_bias"] == 0.1


def test_resume_refuses_changed_scene_content(tmp_path):
    scene = tmp_path / "s.yaml"
    scene.write_text((SCENES / "basic" / "open.yaml").read_text())
    args = ["run", str(scene), "--planners", "rrtconnect", "--out", str(tmp_path / "r"), "-q"]
    assert bench(*args).returncode == 0
    scene.write_text(scene.read_text().replace("goal: [9.2, 5.0]", "goal: [9.0, 5.0]"))
    refused = bench(*args)
    assert refused.returncode == 2 and "content of scene" in refused.stderr, refused.stderr


# -- scene files may not reach outside ----------------------------------------------------------
def test_a_grid_map_outside_the_scene_folders_is_refused_without_echoing_it(tmp_path):
    secret = tmp_path / "secret.txt"
    secret.write_text("root:x:0:0:the first line of a private file\n")
    inner = tmp_path / "scenes" / "mine"
    inner.mkdir(parents=True)
    data = {**BASE_2D, "obstacles": [],
            "grid": {"origin": [0, 0], "cell_size": 1.0, "map": "../../secret.txt"}}
    from benchmarks.errors import SceneError

    with pytest.raises(SceneError) as err:
        parse_scene(data, str(inner / "s.yaml"), base=inner)
    text = "\n".join(str(p) for p in err.value.problems)
    assert "grid.map" in text and "outside" in text and "root:x" not in text
    inside = inner / "m.map"
    inside.write_text(secret.read_text())  # inside the folder, but not a map
    with pytest.raises(SceneError) as err:
        parse_scene({**data, "grid": {**data["grid"], "map": "m.map"}}, str(inner / "s.yaml"),
                    base=inner)
    text = "\n".join(str(p) for p in err.value.problems)
    assert "grid.map" in text and "root:x" not in text and "private" not in text
