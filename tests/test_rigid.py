"""Rotating robots: pose math against OMPL's state spaces, the rotating-motion certifier
against a brute-force oracle (independent of fcl: shapely on densely sub-sampled
rotations, with the bound that sub-sampling implies), and the registry's refusals."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from ompl import base as ob

from benchmarks.world.collision import CollisionWorld
from benchmarks.world.ompl_setup import make_setup, set_state, state_to_tuple
from benchmarks.world.poses import Space, distance, interpolate, place, turn_angle
from benchmarks.world.rigid import RigidWorld, world_for
from benchmarks.world.scene import PolygonShape, RectangleShape, Robot, Scene, Workspace


def _scene(robot_pts, obstacles, start=(2, 2, 0), goal=(8, 8, 1.0), size=10.0,
           rotates=True) -> Scene:
    return Scene("t", Workspace((0, 0), (size, size)),
                 Robot(PolygonShape(tuple(map(tuple, robot_pts))), rotates), tuple(start),
                 tuple(goal), obstacles=tuple(obstacles))


def _bar(half_len=1.0, half_w=0.025):
    return [(-half_len, -half_w), (half_len, -half_w), (half_len, half_w), (-half_len, half_w)]


# -- pose math is OMPL's -------------------------------------------------------------------

def _se2_space():
    sp = ob.SE2StateSpace()
    b = ob.RealVectorBounds(2)
    b.setLow(-10)
    b.setHigh(10)
    sp.setBounds(b)
    return sp


def test_se2_interpolation_and_distance_are_omplS():
    sp = _se2_space()
    rng = np.random.default_rng(3)
    a, b, c = sp.allocState(), sp.allocState(), sp.allocState()
    for _ in range(50):
        qa = (*rng.uniform(-5, 5, 2), rng.uniform(-math.pi, math.pi))
        qb = (*rng.uniform(-5, 5, 2), rng.uniform(-math.pi, math.pi))
        set_state(a, qa, Space.SE2)
        set_state(b, qb, Space.SE2)
        t = float(rng.uniform())
        sp.interpolate(a, b, t, c)
        ours = interpolate(Space.SE2, qa, qb, t)
        theirs = state_to_tuple(c, Space.SE2)
        assert np.allclose(ours[:2], theirs[:2])
        assert abs(math.remainder(ours[2] - theirs[2], 2 * math.pi)) < 1e-9
        assert distance(Space.SE2, qa, qb) == pytest.approx(sp.distance(a, b))


def test_se3_interpolation_and_distance_are_omplS():
    sp = ob.SE3StateSpace()
    b3 = ob.RealVectorBounds(3)
    b3.setLow(-10)
    b3.setHigh(10)
    sp.setBounds(b3)
    rng = np.random.default_rng(4)
    a, b, c = sp.allocState(), sp.allocState(), sp.allocState()
    for _ in range(50):
        qa = (*rng.uniform(-5, 5, 3), *(v / np.linalg.norm(v) for v in [rng.normal(size=4)]))
        qa = (*qa[:3], *qa[3])
        qb = (*rng.uniform(-5, 5, 3), *(rng.normal(size=4)))
        qb = (*qb[:3], *(np.asarray(qb[3:]) / np.linalg.norm(qb[3:])))
        set_state(a, qa, Space.SE3)
        set_state(b, qb, Space.SE3)
        t = float(rng.uniform())
        sp.interpolate(a, b, t, c)
        ours, theirs = interpolate(Space.SE3, qa, qb, t), state_to_tuple(c, Space.SE3)
        assert np.allclose(ours[:3], theirs[:3])
        # q and -q are one rotation
        assert min(np.abs(np.subtract(ours[3:], theirs[3:])).max(),
                   np.abs(np.add(ours[3:], theirs[3:])).max()) < 1e-7
        assert distance(Space.SE3, qa, qb) == pytest.approx(sp.distance(a, b))


# -- the certifier against a brute-force oracle -------------------------------------------

def _oracle(scene: Scene, a, b, n: int = 4000):
    """'hit' if a densely sampled pose overlaps an obstacle, 'free' if every sample clears
    the obstacles by more than the sampling bound (no point moves more than
    mu / (2n) away from its nearest sample), else None (undecided)."""
    space = scene.space
    obstacles = shapely.union_all([shapely.Polygon(o.outline()) for o in scene.obstacles])
    shapely.prepare(obstacles)
    pts = scene.robot.points()
    radius = float(np.linalg.norm(pts, axis=1).max())
    mu = math.dist(a[:2], b[:2]) + radius * turn_angle(space, a, b)
    bound = mu / (2 * n)
    least = math.inf
    for k in range(n + 1):
        robot = shapely.Polygon(place(space, pts, interpolate(space, a, b, k / n)))
        if obstacles.intersects(robot) and obstacles.intersection(robot).area > 1e-12:
            return "hit"
        least = min(least, obstacles.distance(robot))
    return "free" if least > bound + 1e-6 else None


def test_certifier_agrees_with_the_dense_oracle_on_random_rotations():
    rng = np.random.default_rng(11)
    decided = {"hit": 0, "free": 0}
    for _ in range(60):
        obstacles = []
        for _ in range(6):
            x, y = rng.uniform(1, 9, 2)
            w, h = rng.uniform(0.1, 1.2, 2)
            obstacles.append(RectangleShape((x, y), (x + w, y + h)))
        half = float(rng.uniform(0.3, 1.2))
        scene = _scene(_bar(half, 0.1), obstacles, start=(1, 1, 0), goal=(2, 2, 0))
        world = RigidWorld(scene)
        a = (*rng.uniform(1, 9, 2), rng.uniform(-math.pi, math.pi))
        b = (a[0] + rng.uniform(-2, 2), a[1] + rng.uniform(-2, 2),
             rng.uniform(-math.pi, math.pi))
        b = (min(max(b[0], 0), 10), min(max(b[1], 0), 10), b[2])
        verdict = _oracle(scene, a, b)
        if verdict is None:
            continue
        decided[verdict] += 1
        assert world.segment_valid(a, b) == (verdict == "free"), (a, b, verdict)
    assert decided["hit"] >= 10 and decided["free"] >= 10, decided


def _grazing_scene():
    """A 2 cm wide, 2 m long bar turning 0.5 rad in place about (5, 5); a sliver of an
    obstacle reaches 5 mm into the circle its tips sweep, midway between two of the
    poses OMPL's default resolution samples (SE(2)'s SO(2) part: 1% of pi, so 16 steps
    of 0.03125 rad; the bar covers 0.02 rad of the circle around each)."""
    phi, r0 = 4.5 * 0.5 / 16, 0.995
    tip = (5 + r0 * math.cos(phi), 5 + r0 * math.sin(phi))
    out = (5 + 1.2 * math.cos(phi), 5 + 1.2 * math.sin(phi))
    side = (-math.sin(phi) * 0.004, math.cos(phi) * 0.004)
    sliver = PolygonShape((tip, (out[0] + side[0], out[1] + side[1]),
                           (out[0] - side[0], out[1] - side[1])))
    return _scene(_bar(1.0, 0.01), [sliver], start=(5, 5, 0.0), goal=(5, 5, 0.5))


def test_a_grazing_rotation_default_sampling_misses_is_refused():
    scene = _grazing_scene()
    a, b = (5.0, 5.0, 0.0), (5.0, 5.0, 0.5)
    assert _oracle(scene, a, b, n=20000) == "hit"
    world = RigidWorld(scene)
    assert world.is_valid(a) and world.is_valid(b)
    assert not world.segment_valid(a, b)
    # OMPL's own sampled check at its default resolution passes the same motion
    ss = make_setup(scene, motion="resolution")
    si = ss.getSpaceInformation()
    si.setStateValidityCheckingResolution(0.01)  # OMPL's default
    si.setup()
    s1, s2 = si.allocState(), si.allocState()
    set_state(s1, a, Space.SE2)
    set_state(s2, b, Space.SE2)
    assert si.checkMotion(s1, s2)


def test_translations_are_certified_as_the_translating_robot_s_world():
    rng = np.random.default_rng(5)
    obstacles = [RectangleShape((4, 0), (4.5, 7)), RectangleShape((6, 3), (6.5, 10))]
    robot = [(-0.3, -0.2), (0.3, -0.2), (0.0, 0.4)]
    rotating = RigidWorld(_scene(robot, obstacles, (1, 1, 0.7), (9, 9, 0.7)))
    fixed = CollisionWorld(_scene(place(Space.SE2, robot, (0, 0, 0.7)), obstacles, (1, 1),
                                  (9, 9), rotates=False))
    for _ in range(80):
        p, q = rng.uniform(0, 10, 2), rng.uniform(0, 10, 2)
        assert rotating.segment_valid((*p, 0.7), (*q, 0.7)) == fixed.segment_valid(p, q)


def test_a_rotating_scene_gets_the_rigid_world_and_an_se2_setup():
    scene = _scene(_bar(1.0, 0.2), [RectangleShape((0, 4.8), (4.6, 5.2)),
                                    RectangleShape((5.4, 4.8), (10, 5.2))])
    assert isinstance(world_for(scene), RigidWorld)
    ss = make_setup(scene)
    assert ss.getStateSpace().getName().startswith("SE2")
    world = ss.world
    assert world.is_valid((5, 5, math.pi / 2)) and not world.is_valid((5, 5, 0))
    assert world.segment_valid((5, 3, math.pi / 2), (5, 7, math.pi / 2))
    assert not world.segment_valid((5, 3, 0), (5, 7, math.pi / 2))


def test_translating_only_planners_are_not_applicable_to_rotating_robots():
    from baselines import registry

    assert registry.get("rrtconnect").not_applicable(2, True, False) == ""
    assert registry.get("rrtconnect").not_applicable(3, True, True) == ""
    for name in ("bug2", "dwa", "himm", "potplan-paper", "potplan"):
        why = registry.get(name).not_applicable(2, True, False)
        assert "translating robot only" in why, (name, why)
    assert "mesh" in registry.get("potplan").not_applicable(3, False, True)
    se2 = registry.get("potplan-se2")
    assert se2.not_applicable(2, True, False) == ""
    assert "rotating robot only" in se2.not_applicable(2, False, False)
    assert "3D" in se2.not_applicable(3, True, False)  # SE(3): refused with that reason


# -- potplan over (x, y, theta), our extension ------------------------------------------

def test_the_swept_robot_contains_the_robot_at_every_angle_of_its_slice():
    from potplan.globalmap.ours.slices import swept_robot

    robot = np.array([[-1.0, -0.1], [1.0, -0.1], [1.0, 0.1], [0.2, 0.1], [0.2, 0.6],
                      [-0.2, 0.6], [-0.2, 0.1], [-1.0, 0.1]])  # a T: not convex
    for lo, hi in ((0.0, 0.2), (1.0, 1.8), (-3.0, -2.9)):
        enclosure = shapely.Polygon(swept_robot(robot, lo, hi)).buffer(1e-9)
        for a in np.linspace(lo, hi, 41):
            turned = shapely.Polygon(place(Space.SE2, robot, (0, 0, a)))
            assert enclosure.contains(turned), (lo, hi, a)
        # and not much more: within the sagitta of the chord hull
        assert enclosure.area < shapely.Polygon(robot).convex_hull.buffer(
            1.1 * (hi - lo)).area


def _slot_scene():
    return _scene(_bar(1.5, 0.2), [RectangleShape((0, 4.8), (4.6, 5.2)),
                                   RectangleShape((5.4, 4.8), (10, 5.2))],
                  start=(2, 2, 0), goal=(8, 8, 1.5707963))


def test_potplan_se2_turns_the_bar_through_the_slot_on_a_certified_path():
    from ompl import base as ob

    from benchmarks.world.problem import scene_problem
    from potplan.sliced import SlicedConfig, SlicedPotentialAStar

    scene = _slot_scene()
    ss = make_setup(scene)
    planner = SlicedPotentialAStar(ss.getSpaceInformation(), SlicedConfig(resolution=0.05),
                                   scene_problem(scene).geometry)
    ss.setPlanner(planner)
    assert ss.solve(ob.plannerNonTerminatingCondition()) == ob.PlannerStatus.EXACT_SOLUTION
    from benchmarks.world.ompl_setup import path_states

    path = path_states(ss.getSolutionPath(), Space.SE2)
    assert path[0] == scene.start and path[-1] == pytest.approx(scene.goal)
    assert RigidWorld(scene).path_valid(path)  # the judge agrees
    crossing = [q for q in path if 4.8 <= q[1] <= 5.2]
    # it passes the slot turned across it (the bar is 3 m long, the slot 0.8 m wide)
    assert all(abs(math.cos(q[2])) < 0.2 for q in crossing)


def test_potplan_se2_says_why_it_cannot_plan():
    from ompl import base as ob

    from potplan.sliced import SlicedConfig, SlicedPotentialAStar

    scene = _slot_scene()
    ss = make_setup(scene)
    bare = SlicedPotentialAStar(ss.getSpaceInformation(), SlicedConfig())
    ss.setPlanner(bare)
    assert ss.solve(1.0) == ob.PlannerStatus.ABORT
    assert "needs the robot and obstacle geometry" in bare.last_reason
    from benchmarks.world.problem import scene_problem

    coarse = SlicedPotentialAStar(ss.getSpaceInformation(), SlicedConfig(orientations=8),
                                  scene_problem(scene).geometry)
    ss.setPlanner(coarse)  # 45-degree slices sweep the bar wider than the slot
    assert ss.solve(10.0) == ob.PlannerStatus.INFEASIBLE
    assert "infinite" in coarse.last_reason
    with pytest.raises(ValueError):
        SlicedConfig(directions=16)
