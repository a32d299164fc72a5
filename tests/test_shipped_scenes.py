"""The shipped scene sets: valid, round-trip, generated deterministically, documented."""

from __future__ import annotations

import subprocess
import sys

import pytest
import yaml

from benchmarks.world.loader import dump_scene, load_scene, parse_scene
from benchmarks.world.scenesets import resolve, set_description, set_names

from support import REPO, SCENES

SETS = ["basic", "cluttered", "maze", "narrow", "bugtrap", "thick", "dynamic", "3d", "movingai",
        "dynamic-families", "scale"]
#: the evidence issue: at least this many scenes in each set with a difficulty family
FAMILY_SETS = {"cluttered": 30, "narrow": 30, "bugtrap": 30, "thick": 30, "maze": 30, "3d": 30}
#: the hand-made scenes and each family's quick members round-trip one by one; the
#: generator test parses every generated scene (it validates each as a user's file)
YAML_FILES = sorted(p for p in SCENES.rglob("*.yaml")
                    if "family:" not in (text := p.read_text(encoding="utf-8"))
                    or "quick]" in text or "dynamic-families" in str(p))


def test_every_set_exists_with_enough_scenes_and_a_readme_line():
    assert set(SETS) <= set(set_names(SCENES))
    for name in SETS:
        assert len(resolve(name, SCENES)) >= FAMILY_SETS.get(name, 5), name
        assert set_description(name, SCENES), name


def test_family_scenes_carry_their_difficulty_parameter():
    from benchmarks.report.figures import family_parameters

    for name in FAMILY_SETS:
        scenes = [src.load() for src in resolve(name, SCENES)]
        members = [s for s in scenes if family_parameters(s)]
        assert len(members) >= 25, name
        values = {x for s in members for (_, _, x) in family_parameters(s)}
        assert len(values) >= 3, name  # a parameter that varies


@pytest.mark.parametrize("path", YAML_FILES, ids=lambda p: f"{p.parent.name}/{p.name}")
def test_shipped_scene_loads_and_round_trips(path):
    a = load_scene(path)
    assert parse_scene(yaml.safe_load(dump_scene(a)), "dump", base=path.parent) == a


def test_generator_reproduces_committed_files():
    out = subprocess.run([sys.executable, str(SCENES / "generate.py"), "--check"],
                         cwd=REPO, capture_output=True, text=True)
    assert out.returncode == 0, out.stdout + out.stderr


def test_set_contents_match_their_descriptions():
    thick = [load_scene(p) for p in sorted((SCENES / "thick").glob("*.yaml"))]
    assert all(s.sensor.max_range == 1.0 for s in thick)
    assert all(s.is_dynamic for s in (src.load() for src in resolve("dynamic", SCENES)))
    assert all(s.dim == 3 for s in (src.load() for src in resolve("3d", SCENES)))


def test_the_dynamic_families_carry_their_parameters():
    scenes = [src.load() for src in resolve("dynamic-families", SCENES)]
    assert len(scenes) >= 60 and all(s.is_dynamic for s in scenes)
    families = {}
    for s in scenes:
        (family,) = [t.split(":", 1)[1] for t in s.tags if t.startswith("family:")]
        params = [t for t in s.tags if ":" in t and not t.startswith("family:")]
        assert params, s.name  # every scene says where it sits in its family's sweep
        families.setdefault(family, []).append(s)
    assert set(families) == {"crossers", "head-on", "overtaking", "lanes", "crowd",
                             "circling", "door", "clutter", "stop-go", "zigzag", "ramp",
                             "turn-across"}


def test_a_shipped_dynamic_scene_needs_avoidance_or_is_tagged_a_control():
    # a blind robot on the static shortest path at 1 m/s: a scene it crosses unhit tests
    # nothing about avoidance; such controls are tagged and at most 10% of a set (in
    # social, the agents are simulated reacting to the blind robot: people who step
    # aside for it make a control too)
    from benchmarks.world.blind import blind_drive

    for name in ("dynamic", "dynamic-families", "social"):
        scenes = [src.load() for src in resolve(name, SCENES)]
        controls = {s.name for s in scenes if blind_drive(s).control}
        assert controls == {s.name for s in scenes if "control" in s.tags}, name
        assert len(controls) <= 0.1 * len(scenes), (name, sorted(controls))


def test_the_scripted_motion_is_not_all_constant_velocity():
    # each non-constant family changes an obstacle's velocity near the robot's line
    # (y = 5 +- 2 m) while the blind robot is on its way (t < 8.4 s)
    import numpy as np

    for family in ("stop-go", "zigzag", "ramp", "turn-across"):
        members = [src.load() for src in resolve("dynamic-families", SCENES)
                   if src.path.name.startswith(family.split("-")[0])]
        assert len(members) >= 4, family
        for s in members:
            (m,) = s.moving_obstacles
            ts = np.arange(0.0, 8.4, 0.1)
            p = m.trajectory.positions(ts)
            v = np.diff(p, axis=0) / 0.1
            # within 0.3 s or within 1 s its velocity changes by more than 0.3 m/s
            near = np.abs(p[1:, 1] - 5.0) < 2.0
            changes = [(np.linalg.norm(v[lag:] - v[:-lag], axis=1) > 0.3) & near[:-lag]
                       for lag in (3, 10)]
            assert any(c.any() for c in changes), s.name


def test_the_scenes_readme_counts_every_set_as_it_is():
    # the table users read (scenes/README.md, also the docs' scene page) against the sets
    table = {}
    for line in (SCENES / "README.md").read_text(encoding="utf-8").splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) >= 3 and cells[0].startswith("`") and cells[1].isdigit():
            table[cells[0].strip("`")] = int(cells[1])
    assert table == {name: len(resolve(name, SCENES)) for name in set_names(SCENES)}
