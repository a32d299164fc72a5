"""Warm children (ours): before its run, a fresh child solves a canned problem with the
run's planner, so that the run's compute time is a warm solve's, as in OMPL's own
``Benchmark``.

OMPL's ``ompl::tools::Benchmark`` runs every run of a planner in one process, one after
another (``planner->clear()`` between them): all but a planner's first run find the
process warm.  The harness's default isolation (:attr:`Isolation.RUN
<benchmarks.harness.records.Isolation>`) forks a fresh child per run from a runner that
holds every kernel and scene; a child's first solve then pays copy-on-write faults on
the interpreter's and the kernels' pages it writes to, and first-touch faults on memory
it allocates, inside the timed solve.  That cost is the fork's, not the planner's: no
long-lived planning process pays it, and it is not even the same for every planner
(``benchmarks/perf/cold_child.py``, at 9e919f5: potplan's first solve of
``basic/boxes`` in a fresh child 3.24 ms and 573 faults, its second 0.83 ms; RRTConnect's
2.39 ms and 114 faults, its second 1.45 ms: a Python planner touches far more pages).

So a fresh child first runs :func:`warm_up_child`: the run's planner, as registered and
with the run's seed, solves the canned problem of the run's dimension (:data:`ROOM_2D`,
:data:`ROOM_3D`: two walls or one box, a robot of its own size) for at most
:data:`WARM_UP_S`, through the same :func:`benchmarks.harness.execute.execute` as a run
but unscored (certifying the canned path would only move the certifier's pages between
the warm-up and the run's solve); its record is dropped.  Then the run itself runs
exactly as in a cold child.  What the isolation guarantees is kept:

- **Nothing of another run reaches it.**  The canned problem is in no scene set, its map
  is not the run's (a planner's cache of per-map work finds nothing of the run's map),
  and every planner gets the same warm-up.
- **Seeds.**  The run calls ``ou.RNG.setSeed`` first and builds its own ``SimpleSetup``
  and planner after it, which restarts OMPL's seed generator, as in a worker
  (:mod:`benchmarks.harness.workers`): its random numbers come from its own seed alone
  (tested: a warm child's record equals a cold child's, run by run).
- **Limits.**  The warm-up runs under the run's address-space limit and inside its wall
  limit plus grace (the warm-up's own budget is at most :data:`WARM_UP_S`).

Deviations, stated: a planner that crashes the process (abort, segfault) on the canned
problem ends its run's child before the run starts, and the run is recorded as a crash;
a planner that does not apply to the canned problem (:func:`benchmarks.harness.execute.
applicable`: the ``human`` replay, planners of rotating robots only) runs cold; a run's
``peak_memory_mb`` is the child's peak, which includes the warm-up's (a room of 8 m at
the planner's resolution: small beside a run's map).  ``--isolation cold`` runs the run
alone in its fresh child, as the harness did before: its compute times include the
fork's first-touch costs, to measure a planner's first solve in a process.
"""

from __future__ import annotations

import dataclasses
import functools

#: the warm-up's time limit (and simulated-drive budget) at most, seconds
WARM_UP_S = 0.05

#: the canned 2D problem: an 8 m room with two walls to pass, a 0.3 m square robot
ROOM_2D = {
    "name": "warm-up-2d", "version": 1, "tags": ["warm-up"],
    "description": "the warm children's canned problem (benchmarks.harness.warm_child)",
    "workspace": {"min": [0.0, 0.0], "max": [8.0, 8.0]},
    "robot": {"polygon": [[-0.15, -0.15], [0.15, -0.15], [0.15, 0.15], [-0.15, 0.15]]},
    "start": [0.7, 1.0], "goal": [7.3, 6.8],
    "obstacles": [{"rectangle": {"min": [2.0, 0.0], "max": [3.0, 5.0]}},
                  {"rectangle": {"min": [5.0, 3.0], "max": [6.0, 8.0]}}],
}

#: the canned 3D problem: a 6 m cube with one box across the way, a 0.3 m box robot
ROOM_3D = {
    "name": "warm-up-3d", "version": 1, "tags": ["warm-up"],
    "description": "the warm children's canned problem (benchmarks.harness.warm_child)",
    "workspace": {"min": [0.0, 0.0, 0.0], "max": [6.0, 6.0, 6.0]},
    "robot": {"box": [0.3, 0.3, 0.3]},
    "start": [0.6, 0.6, 0.6], "goal": [5.4, 5.4, 5.4],
    "obstacles": [{"box": {"min": [2.0, 1.0, 0.0], "max": [4.0, 5.0, 4.5]}}],
}

#: the scene ids the canned problems are remembered under (not files: never loaded)
_IDS = {2: "<warm-up 2d>", 3: "<warm-up 3d>"}


@functools.cache
def canned_scenes() -> dict:
    """The canned scenes by dimension, parsed once."""
    from ..world.loader import parse_scene

    return {2: parse_scene(ROOM_2D, "<warm-up 2d>"), 3: parse_scene(ROOM_3D, "<warm-up 3d>")}


def prepare_warm_ups() -> None:
    """In the runner, before any fork: remember the canned scenes and compute their
    references, so that a child's warm-up parses and computes nothing of them."""
    from .execute import prepare_scene

    for dim, scene in canned_scenes().items():
        prepare_scene(_IDS[dim], scene)


def warm_up_spec(spec):
    """The canned run for ``spec``'s planner, or None when the planner does not apply
    to the canned problem of the run's dimension (the run then runs cold), or the run
    cannot run at all (its scene does not load, its planner is unknown: the run records
    why)."""
    from baselines import registry

    from .execute import applicable, scene_of

    try:
        dim = scene_of(spec.scene).dim
        planner = registry.get(spec.planner)
    except Exception:  # noqa: BLE001 - the run records it
        return None
    if dim not in _IDS or not applicable(planner, canned_scenes()[dim]):
        return None
    return dataclasses.replace(
        spec, scene=_IDS[dim], scene_key=_IDS[dim], set_name="", scene_hash="",
        scene_tags=(), time_limit_s=min(spec.time_limit_s, WARM_UP_S),
        sim_limit_s=min(spec.sim_limit_s, WARM_UP_S))


def warm_up_child(spec) -> None:
    """In a fresh child, before ``spec`` runs: solve the canned problem with its planner
    and drop the record; whatever it raises is dropped with it (the run itself then
    meets the same fault, and records it)."""
    from .execute import execute

    try:
        canned = warm_up_spec(spec)
        if canned is not None:
            execute(canned, scored=False)
    except BaseException:  # noqa: BLE001 - the run records its own faults (as record_line)
        pass


def warm_up_meta(isolation) -> dict | None:
    """What a sweep's ``meta.json`` says of the warm-up (None: its children are not
    warmed, ``isolation`` is not :attr:`Isolation.RUN
    <benchmarks.harness.records.Isolation>`)."""
    from .records import Isolation

    if isolation is not Isolation.RUN:
        return None
    return {"scenes": [ROOM_2D["name"], ROOM_3D["name"]], "limit_s": WARM_UP_S}
