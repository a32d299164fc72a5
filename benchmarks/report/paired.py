"""Runs paired by scene, the paired tests on them, and time limits that bind.

Two planners' runs are *paired* when they ran the same scene with the same run index
(every planner meets the same scenes of a sweep; a deterministic planner's seed changes
nothing): success is then compared with McNemar's exact test on the discordant pairs and
times with Wilcoxon's signed-rank test, which use the pairing that Fisher's and
Mann-Whitney's tests throw away.

A planner is *limit-bound* in a set of runs when one of its solved runs used more than
half of a limit (its compute over the time limit, or its wall time over the wall
limit): a machine twice as slow, or busier, would turn such runs into timeouts, so a
verdict resting on them depends on the machine.  Anytime planners (role ``anytime``)
refine their path until the limit by design and are never limit-bound.
"""

from __future__ import annotations

import math

from .stats import mcnemar_exact, too_small, wilcoxon_paired
from .verdict import compute_time

ANYTIME = "anytime"


def run_key(r) -> tuple:
    return (r.scene_key or r.scene, r.index)


def paired(a, b) -> list[tuple]:
    """(a's run, b's run) for every (scene, run index) both ran, in key order."""
    xa = {run_key(r): r for r in a}
    xb = {run_key(r): r for r in b}
    return [(xa[k], xb[k]) for k in sorted(set(xa) & set(xb), key=str)]


def mcnemar_runs(pairs, hit=lambda r: r.succeeded) -> tuple[float, int, int, str | None]:
    """McNemar on paired runs: (p, pairs where only the first hit, pairs where only the
    second hit, why the test cannot reach significance with these pairs or None)."""
    only_a = sum(hit(x) and not hit(y) for x, y in pairs)
    only_b = sum(hit(y) and not hit(x) for x, y in pairs)
    small = too_small("mcnemar", len(pairs))
    return (math.nan if small else mcnemar_exact(only_a, only_b)), only_a, only_b, small


def wilcoxon_runs(pairs, value) -> tuple[list, list, float, str | None]:
    """Wilcoxon on ``value`` of the pairs where both values are finite: (first side's
    values, second side's, p, why the test cannot reach significance or None)."""
    xs, ys = [], []
    for a, b in pairs:
        va, vb = value(a), value(b)
        if va is not None and vb is not None and math.isfinite(va) and math.isfinite(vb):
            xs.append(va)
            ys.append(vb)
    small = too_small("wilcoxon", len(xs))
    return xs, ys, (math.nan if small else wilcoxon_paired(xs, ys)), small


def solved_compute(r) -> float:
    """A solved run's compute time (nan for a failed one)."""
    return compute_time(r) if r.succeeded else math.nan


def used_share(r) -> float:
    """The largest share of one of its limits a run used: compute over the time limit,
    wall time over the wall limit (the larger of time and simulation limits)."""
    shares = []
    c = compute_time(r)
    if math.isfinite(c) and r.time_limit_s > 0:
        shares.append(c / r.time_limit_s)
    wall = max(r.time_limit_s, r.sim_limit_s or 0.0)
    if math.isfinite(r.time_s) and wall > 0:
        shares.append(r.time_s / wall)
    return max(shares, default=0.0)


def limit_bound(runs) -> bool:
    """Whether any solved run of these runs used more than half of a limit (anytime
    planners never are)."""
    return any(r.succeeded and ANYTIME not in r.tags and used_share(r) > 0.5 for r in runs)


def suggested_limit(runs) -> float:
    """A time limit under which the runs' largest use would be at most a quarter."""
    worst = max((compute_time(r) for r in runs if r.succeeded
                 and math.isfinite(compute_time(r))), default=0.0)
    return max(1.0, math.ceil(4 * worst))


def subject_refusal(runs) -> str | None:
    """The refusal to print when the planner(s) judged by a claim are limit-bound in
    ``runs``, else None."""
    if not limit_bound(runs):
        return None
    return refusal(", ".join(sorted({r.planner for r in runs})) or "-", runs)


def refusal(planner: str, runs) -> str:
    """The sentence a claim prints instead of judging a limit-bound planner."""
    return (f"{planner} is limit-bound (a solved run used over half its time limit): rerun "
            f"with --time-limit {suggested_limit(runs):g}")
