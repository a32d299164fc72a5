"""MovingAI .map/.scen import (copied data in scenes/movingai)."""

from __future__ import annotations

import pytest

from benchmarks.errors import SceneError
from benchmarks.world.collision import CollisionWorld
from benchmarks.world.movingai import read_map, read_scen, scenes_from_scen
from benchmarks.world.scenesets import resolve

from support import SCENES

MAI = SCENES / "movingai"


def test_maps_and_scenarios_parse():
    rows = read_map(MAI / "arena.map")
    assert len(rows) == 49 and all(len(r) == 49 for r in rows)
    assert len(read_scen(MAI / "arena.map.scen")) == 160
    rm = read_scen(MAI / "rmtst01.map.scen")
    assert len(rm) == 470
    assert sum(not s.reachable for s in rm) == 2


def test_scenes_carry_reference_length_and_cell_centres():
    scenes = scenes_from_scen(MAI / "arena.map.scen")
    first = scenes[0]  # "0 ... 1 11 1 12 1": start (1, 11), goal (1, 12), length 1
    assert first.reference_length == 1.0
    assert first.start == (1.5, 49 - 11 - 0.5) and first.goal == (1.5, 49 - 12 - 0.5)
    assert first.workspace.max == (49.0, 49.0)
    w = CollisionWorld(first)
    assert w.is_valid(first.start) and w.is_valid(first.goal)
    # map cell (0, 0) is 'T' (blocked): its centre is the world point (0.5, 48.5)
    assert not w.is_valid((0.5, 48.5))


def test_every_scenario_start_and_goal_is_free_for_the_robot():
    for scen in ("arena.map.scen", "rmtst01.map.scen"):
        scenes = scenes_from_scen(MAI / scen)
        w = CollisionWorld(scenes[0])
        assert all(w.is_valid(s.start) and w.is_valid(s.goal) for s in scenes)


def test_unreachable_scenarios_are_tagged():
    scenes = scenes_from_scen(MAI / "rmtst01.map.scen", buckets=[0])
    unreachable = [s for s in scenes if "unreachable" in s.tags]
    assert len(unreachable) == 2 and all(s.reference_length == 0 for s in unreachable)


def test_set_uses_buckets_file():
    sources = resolve("movingai")
    assert len(sources) == 40  # buckets 0 and 15 of both files
    assert resolve(f"{MAI / 'arena.map.scen'}#5")[0].load().name == "arena-b0-l5"


def test_malformed_map_rows(tmp_path):
    (tmp_path / "m.map").write_text("type octile\nheight 2\nwidth 3\nmap\n...\n..\n")
    with pytest.raises(SceneError) as e:
        read_map(tmp_path / "m.map")
    assert str(e.value) == f"{tmp_path / 'm.map'}: line 6: has 2 cells, the header says width 3"


def test_scen_without_its_map(tmp_path):
    (tmp_path / "lost.map.scen").write_text("version 1\n0\tlost.map\t3\t2\t0\t0\t1\t1\t1.4\n")
    with pytest.raises(SceneError) as e:
        scenes_from_scen(tmp_path / "lost.map.scen")
    assert "referenced map lost.map not found" in str(e.value)


def corpus(tmp_path):
    """A folder of MovingAI pairs outside the scenes folder, as a user's corpus is."""
    import shutil

    folder = tmp_path / "corpus"
    folder.mkdir(parents=True, exist_ok=True)
    for f in ("arena.map", "arena.map.scen", "rmtst01.map", "rmtst01.map.scen"):
        shutil.copy(MAI / f, folder / f)
    return folder


def test_a_corpus_is_sampled_per_map_and_bucket_from_the_seed(tmp_path):
    from benchmarks.world.scenesets import select_scenarios

    found = resolve(str(corpus(tmp_path)))
    assert len(found) == 160 + 470  # every scenario of both maps, no buckets.txt
    picked = select_scenarios(found, frozenset({0, 1, 2}), sample=3, seed=7)
    per = {}
    for s in picked:
        per.setdefault((s.path.name, s.bucket), []).append(s.line)
    assert set(per) == {(m, b) for m in ("arena.map.scen", "rmtst01.map.scen") for b in (0, 1, 2)}
    assert all(len(lines) == 3 and lines == sorted(lines) for lines in per.values())
    assert select_scenarios(found, frozenset({0, 1, 2}), 3, 7) == picked  # the same seed
    assert select_scenarios(found, frozenset({0, 1, 2}), 3, 8) != picked
    moved = resolve(str(corpus(tmp_path / "elsewhere")))  # the same corpus, another folder
    assert [(s.path.name, s.line) for s in select_scenarios(moved, frozenset({0, 1, 2}), 3, 7)] \
        == [(s.path.name, s.line) for s in picked]
    one = resolve(str(corpus(tmp_path) / "arena.map.scen"))  # a .scen file: its scenarios
    assert len(one) == 160 and one[5].load().name == f"arena-b{one[5].bucket}-l{one[5].line}"


def test_benchmark_run_on_a_corpus_folder_keeps_map_bucket_and_line(tmp_path):
    import json
    import subprocess
    import sys

    from support import REPO

    out = tmp_path / "r"
    res = subprocess.run([sys.executable, "-m", "benchmarks", "run", str(corpus(tmp_path)),
                          "--sample", "1", "--buckets", "0,1", "--planners", "potplan",
                          "--out", str(out), "-q"], cwd=REPO, capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    recs = [json.loads(line) for line in (out / "runs.jsonl").read_text().splitlines()]
    assert len(recs) == 4  # 2 maps x 2 buckets x 1
    for r in recs:
        tags = dict(t.split(":", 1) for t in r["scene_tags"] if ":" in t)
        assert tags["map"] in ("arena", "rmtst01") and tags["bucket"] in ("0", "1")
        assert r["scene"].endswith("#" + tags["line"])
    bad = subprocess.run([sys.executable, "-m", "benchmarks", "run", str(corpus(tmp_path)),
                          "--buckets", "4-1", "--out", str(out)], cwd=REPO,
                         capture_output=True, text=True)
    assert bad.returncode == 2 and "--buckets" in bad.stderr and "Traceback" not in bad.stderr
