"""The OMPL problem builder: RRTConnect solves the basic set and every path certifies."""

from __future__ import annotations

import pytest
from ompl import geometric as og

from benchmarks.ompl_setup import make_setup, motion_step, path_states
from benchmarks.scenesets import resolve
from tests.conftest import SCENES

BASIC = resolve("basic", SCENES)


@pytest.mark.parametrize("source", BASIC, ids=lambda s: s.path.stem)
def test_rrtconnect_solves_every_basic_scene_with_certified_paths(source):
    scene = source.load()
    ss = make_setup(scene)
    ss.setPlanner(og.RRTConnect(ss.getSpaceInformation()))
    assert ss.solve(5.0)
    assert ss.haveExactSolutionPath()
    states = path_states(ss.getSolutionPath(), 2)
    assert states[0] == scene.start and states[-1] == scene.goal
    assert all(ss.world.segment_valid(a, b) for a, b in zip(states, states[1:]))


def test_motion_resolution_is_finer_than_the_thinnest_cspace_obstacle():
    scene = resolve(str(SCENES / "maze" / "8x8.yaml"))[0].load()
    ss = make_setup(scene)
    si = ss.getSpaceInformation()
    step = si.getStateValidityCheckingResolution() * si.getMaximumExtent()
    # walls are 0.15 m, the robot 0.4 m: C-space walls are at least 0.55 m thick
    assert ss.world.thinnest_feature() == pytest.approx(0.55)
    assert step <= motion_step(ss.world) <= 0.55 / 2 + 1e-12


def test_exact_motion_validator_gives_certified_paths_in_3d():
    scene = resolve(str(SCENES / "3d" / "wall-window.yaml"))[0].load()
    ss = make_setup(scene, motion="exact")
    assert ss.getSpaceInformation().getStateDimension() == 3
    ss.setPlanner(og.RRTConnect(ss.getSpaceInformation()))
    assert ss.solve(10.0) and ss.haveExactSolutionPath()
    states = path_states(ss.getSolutionPath(), 3)
    assert ss.world.path_valid(states)


def test_many_queries_in_one_process():
    # the Python validity checker must survive repeated setups and solves
    scene = BASIC[0].load()
    for _ in range(150):
        ss = make_setup(scene)
        ss.setPlanner(og.RRTConnect(ss.getSpaceInformation()))
        assert ss.solve(1.0)
        assert ss.getSolutionPath().getStateCount() >= 2


def test_bad_motion_mode():
    with pytest.raises(ValueError, match="motion must be"):
        make_setup(BASIC[0].load(), motion="sampled")
