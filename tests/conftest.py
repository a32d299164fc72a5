"""Fixtures every test gets: a seed of its own, quiet OMPL, and a base scene to break.

Shared helpers (paths, the CLI runner, record readers, free ports) live in
``tests/support.py``; test files import them from there, never from this file.
"""

from __future__ import annotations

import atexit
import os
import random
import zlib

import numpy as np
import pytest
from ompl import util as ou

from support import SCENES, base_2d

ou.setLogLevel(ou.LOG_WARN)
os.environ.setdefault("POTPLAN_SCENES", str(SCENES))


def _silence_exit_leak_report() -> None:
    # nanobind reports OMPL objects alive at interpreter teardown; not a test result.
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, 2)


atexit.register(_silence_exit_leak_report)


def seed_of(nodeid: str) -> int:
    """The seed a test's random state starts from: a function of its node id only, so
    a test draws the same numbers alone, in any order and in any xdist worker."""
    return zlib.crc32(nodeid.encode()) or 1  # OMPL ignores a seed of 0


def seed_everything(seed: int) -> None:
    """Seed OMPL, numpy's legacy global generator and ``random``.

    OMPL derives every generator it creates from one seed generator; ``ou.RNG.setSeed``
    re-seeds that generator even after generators exist (it then logs an error that
    generators already made are not re-seeded, which is the point here: every planner
    and sampler a test creates draws from the test's own seed)."""
    level = ou.getLogLevel()
    ou.setLogLevel(ou.LOG_NONE)
    try:
        ou.RNG.setSeed(seed)
    finally:
        ou.setLogLevel(level)
    np.random.seed(seed)
    random.seed(seed)


@pytest.fixture(autouse=True)
def _seeded(request):
    """Every test starts from the seed of its node id (see :func:`seed_of`)."""
    seed_everything(seed_of(request.node.nodeid))


@pytest.fixture
def base2d():
    return base_2d()
