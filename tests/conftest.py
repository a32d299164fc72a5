"""Shared fixtures: repository paths and a valid base scene to break in error tests."""

from __future__ import annotations

import atexit
import copy
import os
from pathlib import Path

import pytest
from ompl import util as ou

# one OMPL seed for the whole run, set before OMPL creates any generator
ou.RNG.setSeed(20130501)
ou.setLogLevel(ou.LOG_WARN)

REPO = Path(__file__).resolve().parent.parent
SCENES = REPO / "scenes"
RESOURCES = Path(__file__).resolve().parent / "resources"

os.environ.setdefault("POTPLAN_SCENES", str(SCENES))


def _silence_exit_leak_report() -> None:
    # nanobind reports OMPL objects alive at interpreter teardown; not a test result.
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, 2)


atexit.register(_silence_exit_leak_report)

BASE_2D = {
    "name": "t",
    "workspace": {"min": [0, 0], "max": [10, 10]},
    "robot": {"polygon": [[-0.2, -0.2], [0.2, -0.2], [0.2, 0.2], [-0.2, 0.2]]},
    "start": [1, 1],
    "goal": [9, 9],
    "obstacles": [
        {"rectangle": {"min": [4, 4], "max": [6, 6]}},
        {"polygon": [[1, 6], [3, 6], [2, 8]]},
    ],
}


@pytest.fixture
def base2d():
    return copy.deepcopy(BASE_2D)
