"""An imported problem's own benchmark settings in a sweep (OMPL.app's ``[benchmark]`` and
``[planner]``, :mod:`benchmarks.world.omplapp`): used where the command line says nothing."""

from __future__ import annotations

#: the least address space a run of an OMPL.app problem gets: OMPL's mem_limit counts the
#: planner's memory, ours the whole child process (Python, OMPL, numba: about 1.5 GB)
MIN_CFG_MEMORY_MB = 2048



def problem_defaults(scene, args, limit: float, runs: int) -> tuple[float, int, int]:
    """(time limit, memory limit, runs) of a scene's runs: an OMPL.app problem's own
    ``[benchmark]`` values where the command line gave none."""
    own, given = scene.benchmark, getattr(args, "given", set())
    memory = args.memory_limit
    if own is None:
        return limit, memory, runs
    if own.time_limit_s is not None and "time_limit" not in given:
        limit = own.time_limit_s
    if own.mem_limit_mb is not None and "memory_limit" not in given:
        memory = max(own.mem_limit_mb, MIN_CFG_MEMORY_MB)
    if own.run_count is not None and "runs" not in given:
        runs = own.run_count
    return limit, memory, runs


def problem_planners(sources) -> tuple[list[str], list[str]]:
    """The registry planners an all-OMPL.app sweep's ``[planner]`` sections name, and the
    names without a registry planner (None, [] when any scene is not such a problem)."""
    from ..world.omplapp import registry_planners

    if not sources or any(scene.benchmark is None for _, scene in sources):
        return [], []
    known, unknown = [], []
    for _, scene in sources:
        k, u = registry_planners(scene)
        known += [n for n in k if n not in known]
        unknown += [n for n in u if n not in unknown]
    return known, unknown
