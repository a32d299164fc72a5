"""The central promise, end to end: a planner that returns a colliding "exact solution"
is counted as a failure with reason ``collision`` by the harness, ``benchmark plan``, the
tables and the OMPL logs (Planner Arena's ``solved``)."""

from __future__ import annotations

import json

import pytest

from support import REPO, SCENES, bench, cli_env

#: a plugin file (written into each test's folder: a module under tests/ would be imported
#: by pytest's doctest collection and register the planner in the test process itself)
LIAR_SOURCE = """
# A plugin planner that lies: it claims an exact solution with the straight segment from
# start to goal, through whatever lies between.  Nothing may count its path as a solution.
from ompl import base as ob
from ompl import geometric as og

from baselines.registry import PlannerKind, register


class StraightLiar(ob.Planner):
    last_reason = ""
    counters: dict = {}

    def solve(self, ptc):
        si = self.getSpaceInformation()
        pis = self.getPlannerInputStates()
        pis.restart()
        start, goal = pis.nextStart(), pis.nextGoal()
        path = og.PathGeometric(si)
        for s in (start, goal):
            st = si.allocState()
            for k in range(si.getStateDimension()):
                st[k] = s[k]
            path.append(st)
        self.getProblemDefinition().addSolutionPath(path)
        return ob.PlannerStatus(ob.PlannerStatus.EXACT_SOLUTION)


def make(si, problem, config):
    return StraightLiar(si, "StraightLiar")


register("straight-liar", make, None, "claims the straight segment as an exact solution",
         kind=PlannerKind.SAMPLING, tags={"sampling"})
"""


_STATUSES = ["Unknown status", "Invalid start", "Invalid goal", "Unrecognized goal type",
             "Timeout", "Approximate solution", "Exact solution", "Crash", "Abort",
             "Infeasible"]


def _log_run(text: str) -> dict:
    """The one run of an OMPL benchmark log, by property name (the log's own header)."""
    lines = text.splitlines()
    k = next(i for i, line in enumerate(lines) if line.endswith("properties for each run"))
    n = int(lines[k].split()[0])
    names = [line.rsplit(" ", 1)[0] for line in lines[k + 1:k + 1 + n]]
    assert lines[k + 1 + n] == "1 runs"
    values = [v.strip() for v in lines[k + 2 + n].split(";")]
    assert any("Exact solution" in line for line in lines)  # the enum the status indexes
    return dict(zip(names, values))


@pytest.fixture
def liar(tmp_path):
    path = tmp_path / "lying_planner.py"
    path.write_text(LIAR_SOURCE)
    return path


def _bench(*args, cwd):
    return bench(*args, cwd=cwd, env=cli_env(PYTHONPATH=str(REPO)), timeout=300)


def test_a_colliding_exact_solution_is_a_failure_in_a_sweep(tmp_path, liar):
    out = tmp_path / "r"
    wall = SCENES / "basic" / "wall.yaml"  # a wall across the straight line
    open_ = SCENES / "basic" / "open.yaml"  # nothing in the way: the segment is free
    res = _bench("run", str(wall), str(open_), "--planners", "straight-liar", "--plugin",
                 str(liar), "--out", str(out), "-q", cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    recs = {json.loads(line)["scene_key"]: json.loads(line)
            for line in (out / "runs.jsonl").read_text().splitlines()}
    lie = recs["basic/wall.yaml"]
    assert lie["solved"] is True and lie["ompl_status"] == "exact_solution"  # it claimed
    assert lie["certified"] is False and lie["status"] == "failed"
    assert lie["reason_code"] == "collision" and "collides" in lie["message"]
    honest = recs["basic/open.yaml"]
    assert honest["status"] == "solved" and honest["certified"] is True
    # the OMPL log tells Planner Arena the same: solved is the certified success
    run = _log_run((out / "ompl" / "wall.log").read_text())
    assert (run["solved"], run["claimed solution"], run["certified"]) == ("0", "1", "0")
    assert run["status"] != str(_STATUSES.index("Exact solution"))
    md = (out / "report.md").read_text()
    assert "the planner's solution collides under the exact swept check" in md


def test_benchmark_plan_exits_non_zero_for_a_colliding_exact_solution(tmp_path, liar):
    res = _bench("plan", str(SCENES / "basic" / "wall.yaml"), "--planner", "straight-liar",
                 "--plugin", str(liar), "-o", str(tmp_path / "p.png"), cwd=tmp_path)
    assert res.returncode != 0
    assert "certified  NO: a segment collides" in res.stdout, res.stdout


def test_a_store_of_another_schema_version_is_refused_in_one_line(tmp_path):
    from benchmarks.harness.records import RunRecord, RunStatus

    out = tmp_path / "old"
    out.mkdir()
    rec = json.loads(RunRecord("x", "s", "basic", "rrt", 0, 1, RunStatus.SOLVED,
                                certified=True).to_json())
    rec["schema_version"] = 1
    (out / "runs.jsonl").write_text(json.dumps(rec) + "\n")
    for command in (["report", str(out)], ["replay", "x", "--out", str(out)]):
        res = _bench(*command, cwd=tmp_path)
        assert res.returncode == 2, (command, res.stderr)
        lines = res.stderr.strip().splitlines()
        assert len(lines) == 1 and "schema version 1" in lines[0], res.stderr
        assert "Traceback" not in res.stderr


def test_a_sweep_file_expands_its_grid_and_scenes_on_the_command_line_win(tmp_path):
    sweep = tmp_path / "sweep.yaml"
    sweep.write_text("planners:\n  potplan-paper: {directions: [4, 8]}\nscenes: [thick]\n")
    out = tmp_path / "r"
    res = _bench("run", str(SCENES / "basic" / "wall.yaml"), "--sweep", str(sweep),
                 "--out", str(out), "-q", cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    recs = [json.loads(line) for line in (out / "runs.jsonl").read_text().splitlines()]
    assert sorted(r["planner"] for r in recs) == ["potplan-paper[directions=4]",
                                                   "potplan-paper[directions=8]"]
    assert {r["scene_key"] for r in recs} == {"basic/wall.yaml"}  # not the file's thick set
    assert {r["config"]["directions"] for r in recs} == {4, 8}
    bad = tmp_path / "bad.yaml"
    bad.write_text("planners:\n  potplan-paper: {directoins: [4]}\n")
    res = _bench("run", "--sweep", str(bad), "--out", str(tmp_path / "b"), cwd=tmp_path)
    assert res.returncode == 2 and "planners.potplan-paper.directoins" in res.stderr
    assert "did you mean 'directions'" in res.stderr and "Traceback" not in res.stderr
