"""potplan against external ground truth: every MovingAI scenario's optimal length."""

from __future__ import annotations

import pytest

from benchmarks.world.movingai import scenes_from_scen
from benchmarks.world.ompl_setup import make_setup, status_name
from potplan import PotentialAStar, PotentialAStarConfig

from support import SCENES


@pytest.mark.parametrize("scen", ["arena.map.scen", "rmtst01.map.scen"])
def test_octile_lengths_equal_every_scenario_optimum(scen):
    scenes = scenes_from_scen(SCENES / "movingai" / scen)
    first = scenes[0]
    ss = make_setup(first)
    si = ss.getSpaceInformation()
    planner = PotentialAStar(si, PotentialAStarConfig(resolution=1.0, directions=8),
                             geometry=first.planning_geometry())
    ss.setPlanner(planner)
    checked = unreachable = 0
    for scene in scenes:
        a, b = si.allocState(), si.allocState()
        a[0], a[1] = scene.start
        b[0], b[1] = scene.goal
        ss.setStartAndGoalStates(a, b)
        status = status_name(ss.solve(10.0))
        if scene.reference_length == 0 and scene.start != scene.goal:
            assert status == "infeasible", scene.name
            assert "infinite" in planner.last_result.reason
            unreachable += 1
            continue
        assert status == "exact_solution", (scene.name, planner.last_result.reason)
        length = ss.getSolutionPath().length()
        assert length == pytest.approx(scene.reference_length, rel=1e-5, abs=1e-9), scene.name
        checked += 1
    assert checked + unreachable == len(scenes)
    assert unreachable == (2 if scen.startswith("rmtst01") else 0)
