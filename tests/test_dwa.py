"""The Dynamic Window Approach (Fox, Burgard & Thrun 1997) as the paper defines its steps."""

from __future__ import annotations

import numpy as np
from ompl import base as ob
from ompl import geometric as og

from baselines.dwa import DwaConfig, DwaController, DwaPlanner
from benchmarks.world.ompl_setup import OmplStatus
from potplan.problem import Observation

from support import iterations

SQUARE = np.array([[-0.3, -0.3], [0.3, -0.3], [0.3, 0.3], [-0.3, 0.3]])


def test_the_dynamic_window_respects_acceleration_and_speed():
    cfg = DwaConfig()
    ctrl = DwaController(cfg, (0.0, 0.0), (9.0, 0.0), [], 0.2)
    ctrl.v = np.array([0.9, 0.0])
    cand = ctrl.window(np.zeros(2))
    speed = np.linalg.norm(cand, axis=1)
    # the loop's robot model: a disc of velocity changes, |v - v_now| <= a_max * dt
    assert (np.linalg.norm(cand - ctrl.v, axis=1) <= cfg.a_max * cfg.dt + 1e-9).all()
    assert np.all(speed <= cfg.v_max + 1e-9)
    brake = ctrl.v * (1 - cfg.a_max * cfg.dt / 0.9)  # the hardest braking is a candidate
    assert np.isclose(cand, brake).all(axis=1).any()
    assert len(cand) >= cfg.samples  # the window is sampled, not just its centre


WALL = [[4.8, 0.0], [5.2, 0.0], [5.2, 8.0], [4.8, 8.0]]  # across a 10 m room, open above


def drive_room(cfg, steps=400):
    ctrl = DwaController(cfg, (2.0, 2.0), (8.0, 2.0), [WALL], 0.2,
                         bounds=((0.0, 0.0), (10.0, 10.0)))
    q, stalled = (2.0, 2.0), False
    for k in range(steps):
        q = ctrl.drive(q, [], 0.1 * k)
        stalled = not ctrl.progressing(np.asarray(q))
        if stalled or np.hypot(q[0] - 8.0, q[1] - 2.0) < 0.15:
            break  # DwaPlanner gives up at a stall (a local minimum)
    return ctrl, q, stalled


def test_it_follows_a_global_plan_around_a_wall_that_traps_the_goal_heading_method():
    ctrl, q, stalled = drive_room(DwaConfig())
    assert np.hypot(q[0] - 8.0, q[1] - 2.0) < 0.15 and not stalled
    # the plan: the 8-connected grid path around the wall's top end, clear of it by the
    # robot's radius; by hand, the taut string (2, 2) -> (4.8, 8.2) -> (5.2, 8.2) ->
    # (8, 2) is 2 * sqrt(2.8^2 + 6.2^2) + 0.4 = 14.01 m, the octile length of its legs
    # 2 * (6.2 - 2.8 + 2.8 * sqrt(2)) + 0.4 = 15.12 m, plus the 0.1 m cells' rounding
    plan = ctrl.plan
    length = float(np.linalg.norm(np.diff(plan, axis=0), axis=1).sum())
    assert 14.01 <= length <= 15.12 + 0.6
    import shapely
    assert shapely.LineString(plan).distance(shapely.Polygon(WALL)) >= 0.2 - 1e-9
    # Fox et al.'s method as written heads for the goal: in front of the wall it stalls
    _, q, stalled = drive_room(DwaConfig(follow_plan=False))
    assert stalled and q[0] < 4.8


def test_it_heads_for_the_goal_in_the_open_and_away_from_an_obstacle_coming_at_it():
    ctrl = DwaController(DwaConfig(), (0.0, 0.0), (9.0, 0.0), [], 0.2)
    free = ctrl.choose(np.zeros(2), [])[0]
    assert free[0] > 0 and abs(free[1]) < 1e-9  # straight at the goal
    # an obstacle 2.5 m ahead coming at 1 m/s: the chosen velocity keeps more clearance
    # over the horizon, where driving straight at it would leave none
    ctrl = DwaController(DwaConfig(), (0.0, 0.0), (9.0, 0.0), [], 0.2)
    ctrl.v = np.array([0.5, 0.0])
    seen = ctrl.observe([Observation(0, SQUARE + [2.5, 0.0], np.array([-1.0, 0.0]))], 0.0)
    best = ctrl.choose(np.zeros(2), seen)[0]
    straight = np.array([0.8, 0.0])
    clear = ctrl.clearance(np.zeros(2), np.array([best, straight]), seen)
    assert clear[0] > 0 == clear[1]  # it brakes or swerves; straight on would hit it


def test_it_drives_a_bare_ompl_problem_through_the_motion_validator():
    space = ob.RealVectorStateSpace(2)
    space.setBounds(0.0, 10.0)
    ss = og.SimpleSetup(space)
    ss.setStateValidityChecker(lambda s: not (4.0 <= s[0] <= 6.0 and 3.0 <= s[1] <= 4.0))
    si = ss.getSpaceInformation()
    a, b = si.allocState(), si.allocState()
    a[0], a[1], b[0], b[1] = 1.0, 5.0, 9.0, 5.0
    ss.setStartAndGoalStates(a, b)
    planner = DwaPlanner(si)
    ss.setPlanner(planner)
    budget = iterations(1_000_000)  # planner iterations, not seconds (a loaded machine)
    assert OmplStatus.of(ss.solve(budget)) is OmplStatus.EXACT_SOLUTION, planner.last_reason
    assert ss.getSolutionPath().check()


def test_the_workspace_boundary_is_an_obstacle():
    # the goal outside the room's right wall (x <= 5): a goal-seeking window would drive
    # through it; with the workspace's bounds no admissible velocity leaves the room: the
    # robot creeps toward the wall (clearance outweighs speed in G) and never crosses it
    ctrl = DwaController(DwaConfig(), (4.0, 2.0), (9.0, 2.0), [], 0.2,
                         bounds=((0.0, 0.0), (5.0, 4.0)))
    q = (4.0, 2.0)
    for k in range(300):
        q = ctrl.drive(q, [], 0.1 * k)
        assert 0.0 <= q[0] <= 5.0 and 0.0 <= q[1] <= 4.0, (k, q)
    assert 4.5 < q[0] < 5.0
    blind = DwaController(DwaConfig(), (4.0, 2.0), (9.0, 2.0), [], 0.2)  # no bounds given
    q = (4.0, 2.0)
    for k in range(40):
        q = blind.drive(q, [], 0.1 * k)
    assert q[0] > 5.0  # what it did before: out of the room


def test_it_backs_off_when_not_even_stopping_is_admissible():
    # a box 1 m ahead coming at 1 m/s: within the 1.5 s horizon it reaches the robot
    # wherever in the window the robot goes, stopping included, so no velocity is
    # admissible; the controller backs away (it used to stand and be hit)
    ctrl = DwaController(DwaConfig(), (0.0, 0.0), (9.0, 0.0), [], 0.2)
    seen = ctrl.observe([Observation(0, SQUARE + [1.0, 0.0], np.array([-1.0, 0.0]))], 0.0)
    cand = ctrl.window(np.zeros(2))
    assert (ctrl.clearance(np.zeros(2), cand, seen) == 0).all()
    best = ctrl.choose(np.zeros(2), seen)[0]
    assert best[0] < 0  # away from it
    per = ctrl.clearance(np.zeros(2), np.array([best, [0.0, 0.0]]), seen, per_step=True)
    first_contact = (per <= 0).argmax(axis=1)
    assert first_contact[0] > first_contact[1]  # clear for longer than standing
