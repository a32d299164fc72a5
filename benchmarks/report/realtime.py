"""Claim 6.3.4 ("the robot need not stop; it avoids moving obstacles in real time"),
judged on the dynamic runs."""

from __future__ import annotations

import math

from .stats import wilson
from .verdict import PAPER, Claim, fmt, median, names, of, planners_with, rate


def realtime_claim(dyn) -> Claim:
    """6.3.4 on the dynamic runs, by a rule that can fail.

    Supported only when the paper's planner had no colliding control cycle, its success
    rate lies at or above the lower end of the Wilson 95% interval of the best other
    planner's, and its per-cycle compute time (p95 of every run) is within the control
    period; any collision, or no success at all, makes it "not supported" (the robot did
    not avoid); otherwise "mixed", naming what failed.  The fraction of time the robot
    stood still is reported (the claim says it need not stop).
    """
    text = ("The robot need not stop in front of obstacles: it keeps moving and avoids "
            "moving obstacles in real time.")
    rule = ("dynamic scenes: supported only with 0 colliding cycles, success at least the "
            "lower Wilson 95% bound of the best other planner, and cycle p95 within the "
            "control period; any collision or no success: not supported; else mixed")
    ppd = of(dyn, role=PAPER)
    if not ppd:
        return Claim("6.3.4", text, rule, "needs runs of the paper's planner on dynamic "
                     "scenes", "not tested")
    mine = set(planners_with(ppd, PAPER))
    collisions = sum(r.collisions for r in ppd)
    success = rate(ppd)
    p95 = max((r.cycle_p95_s for r in ppd if math.isfinite(r.cycle_p95_s)), default=math.nan)
    period = min((r.control_period_s for r in ppd if math.isfinite(r.control_period_s)),
                 default=math.nan)
    stopped = median([r.stopped_fraction for r in ppd])
    arrival = median([r.arrival_ratio for r in ppd if r.succeeded])
    others = {p: of(dyn, p) for p in sorted({r.planner for r in dyn} - mine)}
    best = max(others, key=lambda p: (rate(others[p]), p), default=None)
    problems = []
    if collisions:
        problems.append(f"{collisions} colliding control cycles")
    if best is not None:
        n_ok = sum(r.succeeded for r in others[best])
        lo, hi = wilson(n_ok, len(others[best]))
        best_text = f"best other {best} {fmt(rate(others[best]), pct=True)} " \
                    f"(95% CI {fmt(lo, pct=True)}-{fmt(hi, pct=True)})"
        if success < lo:
            problems.append("success below the best other planner's interval")
    else:
        best_text = "no other planner ran"
    if not (math.isfinite(p95) and math.isfinite(period) and p95 <= period):
        problems.append("cycle time over the control period (or not measured)")
    if success == 0:
        problems.append("never reached the goal without a collision")
    verdict = ("supported" if not problems else
               "not supported" if collisions or success == 0 else "mixed")
    figures = (f"{names(sorted(mine))}: {collisions} colliding cycles, success "
               f"{fmt(success, pct=True)} ({len(ppd)} runs) vs {best_text}; cycle p95 up to "
               f"{fmt(p95 * 1e3, 1)} ms (period {fmt(period * 1e3, 0)} ms); stood still "
               f"{fmt(stopped, pct=True)} of the time (median); arrival time over the "
               f"space-time oracle's {fmt(arrival, 2)} (median of solved runs)"
               + (f"; failed: {'; '.join(problems)}" if problems else ""))
    return Claim("6.3.4", text, rule, figures, verdict)
