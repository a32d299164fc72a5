"""The dynamic claims, judged on the drives among moving obstacles.

- **The title claim** (abstract, 6.2.3): "avoids moving obstacles in real time".
- **6.3.4**: "the robot does not have to stop for some time in front of the obstacles to
  take readings ... It keeps on moving at its usual pace without stopping at all",
  said against edge detection, which stops to scan.

Each is a rule ``rule(runs, subject)`` applied to the paper's method as written and to
our extension (the subject role).
"""

from __future__ import annotations

import math

from .paired import mcnemar_runs, paired, subject_refusal, wilcoxon_runs
from .stats import holm, pairs_needed
from .verdict import (
    ALPHA,
    Judgement,
    fmt,
    insufficient,
    interval_guard,
    median,
    names,
    of,
    opponents_of,
    others_of,
    rate,
)

EDGE_DETECTION = "edge-detection"

REALTIME_TEXT = "The robot avoids moving obstacles in real time."
REALTIME_RULE = ("dynamic scenes: any colliding control cycle is a counterexample: not "
                 "supported; else supported only with success not significantly below the "
                 "best planner not under test (runs paired by scene, McNemar), cycle p95 "
                 "within the control period, and the success rate known to +-15 points "
                 "(Wilson); success significantly below: not supported; a cycle over the "
                 "period: mixed")


def realtime_claim(dyn):
    """(text, rule, judge, runs) of the title claim."""
    return REALTIME_TEXT, REALTIME_RULE, realtime_rule, dyn


def realtime_rule(dyn, subject) -> Judgement:
    """The title claim on ``subject``'s drives (see :data:`REALTIME_RULE`)."""
    mine = of(dyn, role=subject)
    if not mine:
        return Judgement("needs runs of the subject on dynamic scenes", "not tested")
    refused = subject_refusal(mine)
    if refused:
        return Judgement(refused, "limit-bound")
    collisions = sum(r.collisions for r in mine)
    colliding = sum(r.collisions > 0 for r in mine)
    p95 = max((r.cycle_p95_s for r in mine if math.isfinite(r.cycle_p95_s)), default=math.nan)
    period = min((r.control_period_s for r in mine if math.isfinite(r.control_period_s)),
                 default=math.nan)
    arrival = median([r.arrival_ratio for r in mine if r.succeeded])
    others = {p: of(dyn, p) for p in others_of(dyn)}
    best = max(others, key=lambda p: (rate(others[p]), p), default=None)
    if best is not None:
        pr = paired(mine, others[best])
        p, only_mine, only_best, why = mcnemar_runs(pr)
        below = not why and p < ALPHA and only_mine < only_best
        best_text = (f"best planner not under test {best} {fmt(rate(others[best]), pct=True)}; "
                     f"paired on {len(pr)} scenes "
                     + (why if why else f"McNemar {only_mine} vs {only_best}, p = {p:.3g}"))
    else:
        below, best_text = False, "no planner not under test ran"
    in_time = math.isfinite(p95) and math.isfinite(period) and p95 <= period
    figures = (f"{names(sorted({r.planner for r in mine}))}: {collisions} colliding cycles "
               f"in {colliding} of {len(mine)} drives, success {fmt(rate(mine), pct=True)} vs "
               f"{best_text}; cycle p95 up to {fmt(p95 * 1e3, 1)} ms (period "
               f"{fmt(period * 1e3, 0)} ms); arrival time over the space-time oracle's "
               f"{fmt(arrival, 2)} (median of solved drives"
               + ("; over the static path's where agents react" if any(
                   r.arrival_basis == "static path" for r in mine) else "") + ")")
    if collisions:
        return Judgement(figures, "not supported")
    if below:
        return Judgement(figures, "not supported")
    guard = interval_guard(mine)
    if guard:
        return Judgement(figures, guard)
    return Judgement(figures, "supported" if in_time else "mixed")


NEVER_STOPS_TEXT = ("The robot need not stop in front of obstacles to take readings: it keeps "
                    "moving at its usual pace, unlike edge detection.")
NEVER_STOPS_RULE = ("stopped_fraction (time stood still over the drive) of the dynamic drives, "
                    "paired by scene with each planner of role `edge-detection`, Wilcoxon, Holm: "
                    "supported if the subject stood still significantly less than every "
                    "edge-detection planner, not supported if than none (or it stood still "
                    "significantly more), else mixed; static scenes, where the paper's planner "
                    "drives a path planned offline, are reported beside it")


def never_stops_claim(clean):
    """(text, rule, judge, runs) of 6.3.4."""
    return NEVER_STOPS_TEXT, NEVER_STOPS_RULE, never_stops_rule, clean


def _stopped(r) -> float:
    return r.stopped_fraction


def never_stops_rule(runs, subject) -> Judgement:
    """6.3.4 on ``subject`` (see :data:`NEVER_STOPS_RULE`)."""
    dyn = of(runs, dynamic=True)
    mine = of(dyn, role=subject)
    edges = opponents_of(dyn, EDGE_DETECTION)
    if not mine or not edges:
        return Judgement("needs dynamic runs of the subject and of an edge-detection planner",
                         "not tested")
    tests = {e: wilcoxon_runs(paired(mine, of(dyn, e)), _stopped) for e in edges}
    adj = dict(zip(tests, holm([t[2] for t in tests.values()])))
    static_edges = [r for r in of(runs, dynamic=False) if r.planner in edges]
    holds, worse, parts = [], [], []
    for e, (xs, ys, _, why) in tests.items():
        less = not why and adj[e] < ALPHA and median(xs) < median(ys)
        more = not why and adj[e] < ALPHA and median(xs) > median(ys)
        holds.append(less)
        worse.append(more)
        parts.append(f"{e} stood still {fmt(median(ys), pct=True)} (median) over {len(ys)} "
                     "paired drives, " + (why if why else f"Wilcoxon Holm p = {adj[e]:.3g}"))
    st = [r.stopped_fraction for r in static_edges if math.isfinite(r.stopped_fraction)]
    still = [r.stopped_fraction for r in mine if math.isfinite(r.stopped_fraction)]
    figures = (f"{names(sorted({r.planner for r in mine}))} stood still "
               f"{fmt(median(still), pct=True)} of the time (median; max "
               f"{fmt(max(still, default=math.nan), pct=True)}) "
               f"in {len(mine)} dynamic drives; " + "; ".join(parts)
               + (f"; on static scenes edge detection stood still {fmt(median(st), pct=True)} "
                  f"(median of {len(st)} drives) and the paper's planner drives its offline "
                  f"path without stopping" if st else ""))
    if any(worse):
        return Judgement(figures, "not supported")
    if all(t[3] for t in tests.values()):
        n = max(len(t[0]) for t in tests.values())
        return Judgement(figures, insufficient(n, pairs_needed(len(edges)), "paired drives"))
    verdict = "supported" if all(holds) else "not supported" if not any(holds) else "mixed"
    return Judgement(figures, verdict)
