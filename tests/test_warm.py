"""A fresh install gives the same results as a warm one: :func:`potplan.warm.warm_up`
compiles every numba signature a potplan planner meets on the shipped scene kinds, so no
timed run compiles (a run killed while compiling never writes numba's cache, and a fresh
install then times out where a warm one solves)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap

from support import REPO, SCENES

GRID_SCENE = """\
name: grid-layer
workspace: {min: [0, 0], max: [6, 4]}
robot: {polygon: [[-0.2, -0.2], [0.2, -0.2], [0.2, 0.2], [-0.2, 0.2]]}
start: [0.5, 0.5]
goal: [5.5, 3.5]
grid:
  origin: [0, 0]
  cell_size: 0.25
  rows:
""" + "".join(f"  - '{row}'\n" for row in
              ["." * 24] * 6 + ["." * 8 + "@" * 8 + "." * 8] * 4 + ["." * 24] * 6)

PROBE = textwrap.dedent("""
    import importlib, json, pkgutil, sys
    from numba.core.registry import CPUDispatcher
    import potplan
    mods = [importlib.import_module(m.name)
            for m in pkgutil.walk_packages(potplan.__path__, "potplan.")]

    def signatures():
        out = {}
        for mod in mods:
            for value in vars(mod).values():
                if isinstance(value, CPUDispatcher):
                    name = f"{value.py_func.__module__}.{value.py_func.__name__}"
                    out[name] = sorted(map(str, value.signatures))
        return out

    import subprocess
    from potplan.warm import cache_is_warm, start_warm_up, warm_up
    cold = cache_is_warm()  # an empty cache: no stamp
    warm_up()
    warm = cache_is_warm()
    handle = start_warm_up()  # warm: no process started
    started = isinstance(handle, subprocess.Popen)
    before = signatures()
    from baselines import registry
    from benchmarks.harness.execute import execute
    from benchmarks.harness.records import RunSpec
    grid = [n for n in registry.names() if registry.get(n).kind.value == "grid"]
    statuses, added = {}, {}
    for scene in sys.argv[1:]:
        for planner in grid:
            rec = execute(RunSpec(scene=scene, planner=planner, index=0, seed=1,
                                  time_limit_s=60, scene_key=scene))
            if rec.status.value == "invalid":  # not applicable (potplan-se2 translating)
                continue
            # a drive that reached the goal through a collision met every kernel too
            statuses[f"{scene} {planner}"] = ("solved" if rec.message.startswith(
                "reached the goal after") else rec.status.value)
            after = signatures()
            new = {k: sorted(set(v) - set(before.get(k, []))) for k, v in after.items()}
            new = {k: v for k, v in new.items() if v}
            if new:
                added[f"{scene} {planner}"] = new
            before = after
    print(json.dumps({"planners": grid, "statuses": statuses, "added": added,
                      "stamp": [cold, warm, started, handle.wait()]}))
""")


def test_warm_up_compiles_every_signature_the_scene_kinds_meet(tmp_path):
    grid = tmp_path / "grid-layer.yaml"
    grid.write_text(GRID_SCENE)
    scenes = [str(SCENES / "basic" / "boxes.yaml"),           # polygons
              str(grid),                                        # a grid layer
              str(SCENES / "movingai" / "arena.map.scen") + "#2",  # MovingAI
              str(SCENES / "3d" / "blobs.yaml"),                # 3D, not boxes
              str(SCENES / "dynamic" / "one-crosser.yaml"),     # moving obstacles
              str(SCENES / "se2" / "slot-robotell-slack0.25-s0.yaml")]  # a rotating robot
    cache = tmp_path / "numba-cache"
    cache.mkdir()
    env = {**os.environ, "NUMBA_CACHE_DIR": str(cache), "PYTHONPATH": str(REPO)}
    out = subprocess.run([sys.executable, "-c", PROBE, *scenes], env=env, cwd=tmp_path,
                         capture_output=True, text=True, timeout=240)
    assert out.returncode == 0, out.stderr[-3000:]
    result = json.loads(out.stdout.strip().splitlines()[-1])
    assert {"potplan", "potplan-paper"} <= set(result["planners"])
    # every planner on every scene it applies to: potplan-se2 on the rotating robot only,
    # the others on the rest
    assert len(result["statuses"]) == (len(scenes) - 1) * (len(result["planners"]) - 1) + 1
    # the complete warm-up stamped the empty cache, and a sweep's warm-up then starts no
    # process
    assert result["stamp"] == [False, True, False, 0]
    assert result["added"] == {}, "compiled inside a timed run: " + json.dumps(
        result["added"], indent=1)[:3000]
    # the probe really drove them to the goal (a run that fails early meets few kernels;
    # under the loop's robot model the paper's local map collides on the way in
    # one-crosser: it counts, it drove all the way)
    assert all(s == "solved" for s in result["statuses"].values()), result["statuses"]


def test_the_warm_up_stamp_changes_with_any_source_and_only_with_sources(tmp_path):
    from potplan.warm import sources_stamp

    (tmp_path / "pkg").mkdir()
    (tmp_path / "pkg" / "a.py").write_text("x = 1\n")
    (tmp_path / "b.py").write_text("y = 2\n")
    first = sources_stamp(tmp_path)
    assert sources_stamp(tmp_path) == first
    (tmp_path / "notes.txt").write_text("not a source")
    assert sources_stamp(tmp_path) == first
    (tmp_path / "pkg" / "a.py").write_text("x = 10\n")  # an edited kernel module
    edited = sources_stamp(tmp_path)
    assert edited != first
    (tmp_path / "pkg" / "c.py").write_text("")  # a new module
    assert sources_stamp(tmp_path) not in (first, edited)
