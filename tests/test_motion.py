"""The execution loop's one robot model (benchmarks.harness.motion): a speed limit and an
acceleration limit on the cycle's velocity, clamped the same way whatever planner asked."""

from __future__ import annotations

import math

import numpy as np
import pytest

from benchmarks.harness.motion import RobotModel, RobotMotion, cut_to_length

DT = 0.1


def motion(velocity=(0.0, 0.0), accel=2.5):
    m = RobotMotion(RobotModel(1.0, accel), DT, 2)
    m.velocity = np.array(velocity, dtype=float)
    return m


def test_from_rest_a_full_speed_command_is_clamped_to_one_cycles_acceleration():
    m = motion()
    driven = m.execute([(0.0, 0.0), (0.1, 0.0)], goal=(9.0, 0.0))
    # 2.5 m/s^2 over 0.1 s: 0.25 m/s, 0.025 m in the cycle
    assert driven == [(0.0, 0.0), pytest.approx((0.025, 0.0))]
    assert m.velocity == pytest.approx([0.25, 0.0]) and m.clamped == 1
    assert m.cycle_speed(driven) == pytest.approx(0.25)


def test_a_command_within_the_model_is_driven_as_given_bends_included():
    m = motion((1.0, 0.0))
    bend = [(0.0, 0.0), (0.06, 0.0), (0.09, 0.02)]  # net 0.092 m, length 0.096 m
    assert m.execute(bend, goal=(9.0, 0.0)) == bend and m.clamped == 0
    assert m.velocity == pytest.approx([0.9, 0.2])  # the net displacement over the period


def test_no_instant_reversal_and_no_instant_stop():
    m = motion((1.0, 0.0))
    back = m.execute([(0.0, 0.0), (-0.1, 0.0)], goal=(9.0, 0.0))
    assert back[-1] == pytest.approx((0.075, 0.0))  # still forward, 0.25 m/s slower
    stop = motion((1.0, 0.0))
    assert stop.execute([(0.0, 0.0)], goal=(9.0, 0.0))[-1] == pytest.approx((0.075, 0.0))
    assert stop.clamped == 1


def test_a_turn_sharper_than_the_window_is_clamped_toward_the_command():
    m = motion((1.0, 0.0))
    driven = m.execute([(0.0, 0.0), (0.0, 0.1)], goal=(9.0, 9.0))  # 90 degrees left
    v = np.array(driven[-1]) / DT
    assert np.linalg.norm(v - [1.0, 0.0]) == pytest.approx(0.25)
    # the change points at the command: (-1, 1) / sqrt(2)
    assert v == pytest.approx([1 - 0.25 / math.sqrt(2), 0.25 / math.sqrt(2)])


def test_the_speed_limit_cuts_a_longer_command():
    m = motion((1.0, 0.0))
    driven = m.execute([(0.0, 0.0), (0.09, 0.0), (0.09, 0.5)], goal=(9.0, 9.0))
    assert driven[-1] == pytest.approx((0.09, 0.01)) and m.clamped == 0  # 0.1 m along it
    assert cut_to_length([(0, 0), (3, 4)], 2.5) == [(0.0, 0.0), pytest.approx((1.5, 2.0))]


def test_a_clamped_drive_through_the_goal_ends_there():
    m = motion((1.0, 0.0))
    # 0.03 m short of the goal at 1 m/s: stopping on it is beyond the model; the clamped
    # drive (0.075 m) passes through it, and the run is over there
    driven = m.execute([(0.0, 0.0), (0.03, 0.0)], goal=(0.03, 0.0))
    assert driven == [(0.0, 0.0), (0.03, 0.0)]
    miss = motion((1.0, 0.0)).execute([(0.0, 0.0), (0.03, 0.01)], goal=(0.03, 0.01))
    assert miss[-1] != (0.03, 0.01)  # not on its line: it overshoots and must come back


def test_the_model_refuses_nonsense_limits():
    with pytest.raises(ValueError):
        RobotModel(1.0, 0.0)
    with pytest.raises(ValueError):
        RobotModel(-1.0, 2.5)
