"""Sweep presets (evidence issue): quick runs a documented subset, full runs everything,
and the expected duration is stated before a sweep starts."""

from __future__ import annotations

import math
import os
import subprocess
import sys

import pytest

from benchmarks.cli.presets import (
    FULL_RUNS,
    OVERHEAD_S,
    QUICK_SETS,
    TARGET_RUNS,
    Preset,
    SceneFilter,
    default_sets,
    expected_duration_s,
    runs_per_scene,
    uses_seed,
)
from benchmarks.cli.sweep import collect_scenes
from benchmarks.harness.records import RunSpec
from benchmarks.world.scenesets import resolve, set_names

from support import REPO, SCENES


def _keys(sources):
    return {src.key for src, _ in sources}


def test_quick_runs_the_hand_made_scenes_and_the_quick_family_members(monkeypatch):
    monkeypatch.setenv("POTPLAN_SCENES", str(SCENES))
    quick, problems = collect_scenes(["thick", "movingai"], Preset.QUICK)
    full, _ = collect_scenes(["thick", "movingai"], Preset.FULL)
    assert not problems
    keys = _keys(quick)
    assert "thick/block.yaml" in keys and "thick/block-thickness4.0-s0.yaml" in keys
    assert "thick/block-thickness4.0-s1.yaml" not in keys
    # 5 hand-made, 5 quick family members, and the 3.1 control's 2 quick members
    assert len([k for k in keys if k.startswith("thick/")]) == 12
    assert "thick/block-thickness0.05-s0.yaml" in keys
    # of MovingAI, the first scenario of each bucket of each map
    assert len([k for k in keys if k.startswith("movingai/")]) == 4
    assert _keys(full) > keys and len(full) == len(resolve("thick", SCENES)) + 40
    # a named file always runs, whatever the preset
    named, _ = collect_scenes([str(SCENES / "thick" / "block-thickness4.0-s1.yaml")])
    assert len(named) == 1


def test_presets_choose_sets_and_runs():
    everything = set_names(SCENES)
    assert default_sets(Preset.QUICK, everything) == list(QUICK_SETS)
    assert default_sets(Preset.FULL, everything) == everything
    # full: runs whose result depends on the seed are repeated up to TARGET_RUNS per set;
    # others once (a repeat of a seed-independent planner would only fake precision)
    assert runs_per_scene(Preset.QUICK, True, 7) == 1
    assert runs_per_scene(Preset.FULL, True, 7) == math.ceil(TARGET_RUNS / 7)
    assert runs_per_scene(Preset.FULL, True, 56) == FULL_RUNS
    assert runs_per_scene(Preset.FULL, False, 7) == 1
    from baselines import registry
    from benchmarks.world.loader import load_scene

    wall = load_scene(SCENES / "basic" / "wall.yaml")
    assert uses_seed(registry.get("rrt"), wall) and not uses_seed(registry.get("potplan"), wall)
    assert not uses_seed(registry.get("bug1"), wall)  # noise-free sensor: nothing drawn
    noisy = SCENES / "noisy"
    static, moving = (load_scene(noisy / f"{n}-misreads0.12.yaml")
                      for n in ("basic-wall", "dynamic-one-crosser"))
    assert uses_seed(registry.get("bug1"), static)  # its misreadings are seeded
    assert not uses_seed(registry.get("potplan"), static)  # on the map: reads no sonar
    assert uses_seed(registry.get("potplan"), moving)  # hears the movers through it
    faultless = load_scene(noisy / "dynamic-one-crosser-misreads0.0.yaml")
    assert not uses_seed(registry.get("potplan"), faultless)
    f = SceneFilter(Preset.FULL)
    src, scene = next(iter(resolve("thick", SCENES))), None
    assert f.keeps(src, scene, named_file=False)  # full keeps all without looking


def test_expected_duration_is_bounded_by_every_run_using_its_limit():
    specs = [RunSpec("a.yaml", "potplan", 0, 1, 0.5), RunSpec("a.yaml", "bug1", 0, 1, 0.5,
                                                              sim_limit_s=20.0)]
    typical, bound = expected_duration_s(specs, {"potplan": "grid", "bug1": "reactive"}, 2)
    assert 0 < typical < bound
    assert bound == pytest.approx((0.5 + 20.0 + 2 * OVERHEAD_S) / 2)  # wall limits, 2 workers


def test_a_sweep_states_its_preset_and_expected_duration_and_prints_no_warnings(tmp_path):
    env = {**os.environ, "POTPLAN_SCENES": str(SCENES)}
    res = subprocess.run(
        [sys.executable, "-m", "benchmarks", "run", str(SCENES / "maze" / "4x4.yaml"),
         str(SCENES / "narrow" / "gap-1.50.yaml"), str(SCENES / "3d" / "open.yaml"),
         "--planners", "potplan,rrtconnect,bug1", "--out", str(tmp_path / "r")],
        cwd=REPO, env=env, capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stderr
    assert "preset quick: 8 runs on 3 scenes, expected about" in res.stdout
    assert "Warning" not in res.stderr and "warning" not in res.stdout.lower(), res.stderr
