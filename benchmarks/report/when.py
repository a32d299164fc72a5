""""Which planner, when": per scene family and parameter value, the best planner by a
stated rule, and whether the data can tell it from the runner-up.

Rule (:data:`RULE`): the highest success rate wins; among equal rates the lower median
time to goal (``time_to_goal_s``: compute, then drive the path; over solved runs)
wins.  The winner is "significantly better" than the runner-up only if Fisher's exact
test on their successes gives p < 0.05, or, at equal success, Mann-Whitney on their
times to goal of solved runs does; otherwise the row says "no significant difference"
(or that the sample is too small for either test).  A family's other parameters are
pooled: the row for ``depth = 3`` holds every mouth width.
"""

from __future__ import annotations

import math
from collections import defaultdict
from dataclasses import dataclass

from .stats import mann_whitney, too_small, wilson
from .verdict import ALPHA, compute_time, fisher_runs, median

RULE = ("highest success rate, ties broken by the lower median time to goal of solved "
        "runs; 'significant' if Fisher's exact test on success (or, at equal success, "
        "Mann-Whitney on time to goal) against the runner-up gives p < 0.05")


@dataclass
class WhenRow:
    family: str
    parameter: str
    value: float
    best: str
    success: float
    success_ci: tuple
    time_to_goal_s: float
    runner_up: str
    evidence: str  # "significantly better than X (...)", "no significant difference", ...
    runs: int


def _time_to_goal(r) -> float:
    return r.time_to_goal_s if math.isfinite(r.time_to_goal_s) else compute_time(r)


def _rank_key(planner, rs):
    ok = sum(r.succeeded for r in rs)
    t = median([_time_to_goal(r) for r in rs if r.succeeded])
    return (-(ok / len(rs)), t if math.isfinite(t) else math.inf, planner)


def _evidence(a, ra, b, rb) -> str:
    sa, sb = sum(r.succeeded for r in ra), sum(r.succeeded for r in rb)
    if sa * len(rb) != sb * len(ra):  # different rates: Fisher on success
        p, small = fisher_runs(ra, rb)
        if small:
            return f"sample too small for a test ({small})"
        return (f"succeeds significantly more than {b} (Fisher p = {p:.3g})" if p < ALPHA
                else f"no significant difference from {b} (Fisher p = {p:.3g})")
    xa = [_time_to_goal(r) for r in ra if r.succeeded]
    xb = [_time_to_goal(r) for r in rb if r.succeeded]
    small = too_small("mann-whitney", len(xa), len(xb))
    if small:
        return f"same success as {b}; sample too small for a time test ({small})"
    p = mann_whitney(xa, xb)
    return (f"same success as {b}, significantly faster to the goal (Mann-Whitney p = "
            f"{p:.3g})" if p < ALPHA else f"no significant difference from {b} "
            f"(Mann-Whitney p = {p:.3g})")


def which_planner_when(loaded, parameters) -> list[WhenRow]:
    """One row per (family, parameter, value) over ``loaded`` = [(scene, records)];
    ``parameters(scene)`` gives a scene's [(family, name, value)]."""
    cells = defaultdict(lambda: defaultdict(list))  # (family, name, x) -> planner -> runs
    for scene, rs in loaded:
        for family, name, x in parameters(scene):
            for r in rs:
                cells[(family, name, x)][r.planner].append(r)
    rows = []
    for (family, name, x), by in sorted(cells.items()):
        ranked = sorted(by, key=lambda p: _rank_key(p, by[p]))
        best = ranked[0]
        rb = by[best]
        ok = sum(r.succeeded for r in rb)
        if len(ranked) > 1:
            evidence = _evidence(best, rb, ranked[1], by[ranked[1]])
        else:
            evidence = "the only planner"
        rows.append(WhenRow(family, name, x, best, ok / len(rb), wilson(ok, len(rb)),
                            median([_time_to_goal(r) for r in rb if r.succeeded]),
                            ranked[1] if len(ranked) > 1 else "-", evidence,
                            sum(len(v) for v in by.values())))
    return rows
