"""The OMPL problem builder: RRTConnect solves the basic set and every path certifies."""

from __future__ import annotations

import pytest
from ompl import geometric as og

from benchmarks.world.ompl_setup import make_setup, motion_step, path_states
from benchmarks.world.scenesets import resolve

from support import SCENES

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
        assert ss.solve(10.0)  # stops at its first path; the limit is only a bound
        assert ss.getSolutionPath().getStateCount() >= 2


def test_sampled_motion_checking_can_clip_corners_that_exact_checking_rejects():
    # why make_setup defaults to the exact validator: a segment whose samples are all
    # valid at the configured resolution, but that clips an obstacle's corner
    scene = resolve(str(SCENES / "basic" / "boxes.yaml"))[0].load()
    ss = make_setup(scene, motion="resolution")
    si = ss.getSpaceInformation()
    exact_si = make_setup(scene).getSpaceInformation()
    a, b = si.allocState(), si.allocState()
    # box [3, 4] x [4, 6.5] grown by the 0.2 m robot has a corner at (2.8, 3.8); diagonal
    # segments x + y = 6.6 + eps cut that corner over a chord of about 1.4 * eps
    clipped = 0
    for eps in (0.002, 0.004, 0.006):
        for half in (0.7, 0.9, 1.1, 1.3):
            p0 = (2.8 + eps / 2 - half, 3.8 + eps / 2 + half)
            p1 = (2.8 + eps / 2 + half, 3.8 + eps / 2 - half)
            a[0], a[1], b[0], b[1] = *p0, *p1
            assert not ss.world.segment_valid(p0, p1)
            assert not exact_si.checkMotion(a, b)
            clipped += si.checkMotion(a, b)
    assert clipped > 0  # sampling missed at least one of these corner cuts


def test_bad_motion_mode():
    with pytest.raises(ValueError, match="motion must be"):
        make_setup(BASIC[0].load(), motion="sampled")
