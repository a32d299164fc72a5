"""What many test files share: repository paths, the ``benchmark`` command as a user runs
it, record readers, free ports, and small scene factories.

Imported as ``import support`` (pytest puts ``tests/`` on ``sys.path`` for the test
files in it, so ``pytest tests/test_metrics.py`` collects on its own); nothing here is a
fixture and nothing imports ``conftest``.  The package under test is the installed one
(``import potplan``); these helpers only locate the repository's data (scenes,
examples, the shipped results).
"""

from __future__ import annotations

import copy
import gzip
import json
import math
import os
import socket
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
SCENES = REPO / "scenes"
RESOURCES = Path(__file__).resolve().parent / "resources"

#: a valid 2D scene (a square robot, a box and a triangle) to break in error tests
BASE_2D = {
    "name": "t",
    "workspace": {"min": [0, 0], "max": [10, 10]},
    "robot": {"polygon": [[-0.2, -0.2], [0.2, -0.2], [0.2, 0.2], [-0.2, 0.2]]},
    "start": [1, 1],
    "goal": [9, 9],
    "obstacles": [
        {"rectangle": {"min": [4, 4], "max": [6, 6]}},
        {"polygon": [[1, 6], [3, 6], [2, 8]]},
    ],
}


def base_2d() -> dict:
    """A fresh copy of :data:`BASE_2D` to change."""
    return copy.deepcopy(BASE_2D)


def cli_env(**extra: str) -> dict[str, str]:
    """The environment a user's shell gives ``benchmark``: the shipped scenes found by
    name, plus ``extra``."""
    return {**os.environ, "POTPLAN_SCENES": str(SCENES), **extra}


def bench(*args, cwd: Path | str = REPO, timeout: float = 600, env: dict | None = None,
          **kw) -> subprocess.CompletedProcess:
    """``benchmark ARGS`` in a subprocess, as typed in a shell; output captured as text."""
    return subprocess.run([sys.executable, "-m", "benchmarks", *map(str, args)], cwd=cwd,
                          env=env or cli_env(), capture_output=True, text=True,
                          timeout=timeout, **kw)


def bench_background(*args, cwd: Path | str = REPO, env: dict | None = None,
                     **kw) -> subprocess.Popen:
    """``benchmark ARGS`` started and left running (the caller waits or kills it)."""
    kw.setdefault("stdout", subprocess.PIPE)
    kw.setdefault("stderr", subprocess.PIPE)
    return subprocess.Popen([sys.executable, "-m", "benchmarks", *map(str, args)], cwd=cwd,
                            env=env or cli_env(), text=True, **kw)


def assert_clean(out: subprocess.CompletedProcess) -> None:
    """No traceback, leak report or OMPL chatter reached the user."""
    for noise in ("Traceback", "leaked", "nanobind", "Info:", "Debug:"):
        assert noise not in out.stdout + out.stderr, out.stdout + out.stderr


def records(folder: Path) -> list[dict]:
    """Every record of a results folder (``runs.jsonl``, or the shipped
    ``runs.jsonl.gz``), in file order."""
    plain = Path(folder) / "runs.jsonl"
    text = (plain.read_text() if plain.exists()
            else gzip.decompress((Path(folder) / "runs.jsonl.gz").read_bytes()).decode())
    return [json.loads(line) for line in text.splitlines() if line.strip()]


def meta(folder: Path) -> dict:
    return json.loads((Path(folder) / "meta.json").read_text())


def free_port() -> int:
    """A TCP port free on 127.0.0.1 now (the OS picks it)."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def ompl_statistics_script() -> Path:
    """OMPL's ``ompl_benchmark_statistics`` as installed by the ``plannerarena``
    package, beside the interpreter."""
    return Path(sys.executable).parent / "ompl_benchmark_statistics"


def rec(planner: str, set_name: str, status: str = "solved", time_s: float = 0.01,
        ratio: float = 1.05, message: str = "", code: str = "", **kw):
    """A record as the harness writes it; a built-in planner carries its registry tags
    and kind.  ``index`` (default 0) is the run's index in its scene."""
    import math

    from baselines import registry
    from benchmarks.harness.records import RunRecord, RunStatus

    known = planner in registry.names()
    tags = sorted(registry.get(planner).tags) if known else []
    r = RunRecord(f"{planner}-{set_name}-{kw.get('index', 0)}-{time_s}-{status}",
                  str(SCENES / "basic" / "wall.yaml"), set_name, planner, kw.get("index", 0),
                  1, RunStatus(status), solved=status == "solved",
                  certified=status == "solved", time_s=time_s, tags=tags,
                  length_ratio=ratio if status == "solved" else math.nan,
                  message=message, reason_code=code)
    r.kind = registry.get(planner).kind.value if known else ""
    return r


def runs(planner: str, set_name: str, n: int, solved: int, time_s: float = 0.01, **kw):
    """n runs (indices 0..n-1), the first ``solved`` of them solved, times rising."""
    return [rec(planner, set_name, "solved" if i < solved else "failed",
                time_s=time_s * (1 + 0.01 * i), index=i, **kw) for i in range(n)]


def iterations(n: int):
    """An OMPL termination condition that fires on its ``n``-th evaluation: a budget of
    planner iterations (every OMPL planner evaluates its condition once per iteration),
    the same on a loaded machine as on an idle one.  Keep the returned object alive for
    the solve."""
    from ompl import base as ob

    count = [0]

    def spent() -> bool:
        count[0] += 1
        return count[0] > n

    return ob.PlannerTerminationCondition(spent)


GATE_PLUGIN = '''
import os
import time

from ompl import base as ob

from baselines.registry import PlannerKind, register

GATE = {gate!r}


class Gate(ob.Planner):
    """Returns at once (no path), except on the scene named {scene!r}: there it writes
    GATE/reached and waits until GATE/release exists."""

    def __init__(self, si, problem):
        super().__init__(si, "Gate")
        self.scene = problem.name

    def solve(self, ptc):
        if self.scene == {scene!r}:
            open(os.path.join(GATE, "reached"), "w").close()
            while not os.path.exists(os.path.join(GATE, "release")):
                time.sleep(0.01)
        return ob.PlannerStatus(ob.PlannerStatus.TIMEOUT)


register("t-gate", lambda si, problem, config: Gate(si, problem), kind=PlannerKind.SAMPLING,
         description="a test planner that holds a sweep at one scene until released")
'''


def gate_plugin(folder: Path, scene: str) -> Path:
    """A plugin file (in ``folder``) registering ``t-gate``: a planner that holds the
    sweep at the scene named ``scene`` until ``folder/release`` exists, after writing
    ``folder/reached``.  Kill tests wait for that event, then act on a sweep whose state
    no longer changes: what was stored before the kill is known exactly, not raced."""
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "gate_plugin.py"
    path.write_text(GATE_PLUGIN.format(gate=str(folder), scene=scene))
    return path


def wait_for(condition, what: str, limit_s: float = 300.0, proc=None) -> None:
    """Wait until ``condition()`` holds (an event the test caused, e.g. the gate reached),
    failing with ``what`` if a started process ends first or after ``limit_s`` (a
    safety net for a broken build, never the test's decision)."""
    import time

    deadline = time.monotonic() + limit_s
    while not condition():
        if proc is not None and proc.poll() is not None:
            raise AssertionError(f"{what}: the process ended first (exit {proc.returncode})")
        if time.monotonic() > deadline:
            raise AssertionError(f"{what}: not within {limit_s:.0f} s")
        time.sleep(0.02)


def noisy_runs(planner: str, level: float, n: int, collided: int = 0, solved: int | None = None,
               layout: str = "basic-wall", dynamic: bool = False, tags=None,
               scene_tags=("noisy",)):
    """n runs of the noisy set on ``layout`` under misread share ``level``: the first
    ``collided`` collide, the next ``solved`` solve (all the rest, by default), the
    others fail."""
    solved = n - collided if solved is None else solved
    out = []
    for i in range(n):
        status = "solved" if collided <= i < collided + solved else "failed"
        r = rec(planner, "noisy", status, index=i, code="collision" if i < collided else "")
        r.scene = f"/x/{layout}-{level}.yaml"
        r.scene_tags = [*scene_tags, f"misreads:{level}", f"layout:{layout}"]
        r.dynamic = dynamic
        if tags is not None:
            r.tags = tags
        out.append(r)
    return out


def dynamic_run(planner: str, i: int, status: str = "solved", collisions: int = 0,
                p95: float = 0.01, period: float = 0.1, stopped: float = 0.1,
                arrival: float = 1.0, tags=None):
    """Drive number ``i`` of ``planner`` through a dynamic scene: its colliding cycles, the
    95th percentile of its cycle time against its control period, the share of the drive
    it stood still and its arrival time over the oracle's (NaN unless solved)."""
    r = rec(planner, "dynamic", status, index=i)
    r.dynamic, r.collisions, r.cycle_p95_s, r.control_period_s = True, collisions, p95, period
    r.stopped_fraction, r.time_limit_s, r.compute_s = stopped, 20.0, 0.2
    r.arrival_ratio = arrival if status == "solved" else math.nan
    if tags is not None:
        r.tags = tags
    return r
