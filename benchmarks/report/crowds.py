"""The drives among moving obstacles, by the measures crowd-navigation studies compare
(:mod:`benchmarks.harness.proximity`): one table per scene set with dynamic runs.

A planner's row: its drives, success (certified: at the goal, no colliding cycle), the
drives with any collision, the mean stopped fraction, the median over drives of the
minimum distance to a moving obstacle, the mean time within Hall's intimate distance
(0.45 m), the median minimum time to collision, the median path irregularity and jerk,
the largest per-drive 95th percentile of the control cycle's compute time, the most
moving obstacles within the sensor's range in one cycle, and the largest 95th percentile
over the cycles with 30 or more in range.  Every
drive counts (failed ones too: a collision is where nearness matters most), so a planner
that gave up early is near nobody for a shorter time: read the success column with it.
The ``human`` row is the recorded person a crowd episode's robot replaces: not bound by
the robot's speed limit, and its "collisions" are overlaps of the crowd's disc model.
"""

from __future__ import annotations

import math

from .blocks import Table, Text
from .verdict import fmt, median

COLUMNS = ["planner", "drives", "success", "with collisions", "stopped (mean)",
           "min distance m (median)", "intimate s (mean)", "min TTC s (median)",
           "irregularity rad/m (median)", "jerk m/s³ (median)", "cycle p95 ms (max)",
           "most in range", "cycle p95 ms, 30+ in range (max)"]


def _mean(xs) -> float:
    xs = [x for x in xs if math.isfinite(x)]
    return sum(xs) / len(xs) if xs else math.nan


def crowd_rows(records, order: list[str]) -> list[list]:
    """One row per planner of ``order`` with drives in ``records`` (its runs on the scenes
    that are dynamic, a run the harness killed before it recorded its drive included)."""
    dynamic = {r.scene for r in records if r.dynamic}
    rows = []
    for p in order:
        rs = [r for r in records if r.planner == p and r.scene in dynamic]
        if not rs:
            continue
        p95 = max((r.cycle_p95_s for r in rs if math.isfinite(r.cycle_p95_s)),
                  default=math.nan)
        crowded = max((r.cycle_p95_crowded_s for r in rs
                       if math.isfinite(r.cycle_p95_crowded_s)), default=math.nan)
        rows.append([p, len(rs), fmt(sum(r.succeeded for r in rs) / len(rs), pct=True),
                     sum(r.collisions > 0 for r in rs),
                     fmt(_mean([r.stopped_fraction for r in rs]), pct=True),
                     fmt(median([r.min_distance_m for r in rs]), 2),
                     fmt(_mean([r.intimate_s for r in rs]), 1),
                     fmt(median([r.min_ttc_s for r in rs]), 2),
                     fmt(median([r.path_irregularity for r in rs]), 2),
                     fmt(median([r.jerk_mps3 for r in rs]), 2),
                     fmt(p95 * 1e3, 1), max(r.max_in_range for r in rs),  # 0 if killed
                     fmt(crowded * 1e3, 1)])
    return rows


def crowd_section(records, order: list[str]) -> list:
    """The set's table of the module docstring (nothing when it has no dynamic runs or
    its records predate the measures)."""
    rows = crowd_rows(records, order)
    measured = any(math.isfinite(r.min_ttc_s) for r in records if r.dynamic)
    if not rows or not measured:
        return []
    note = ("Among the moving obstacles: every drive counts, failed ones too. Distances are "
            "between outlines (0: overlapping); time to collision extrapolates each pair at "
            "its current velocities as bounding discs, capped at 10 s; irregularity is "
            "heading change per metre; jerk is differenced over 0.4 s samples.")
    if any(r.replayed for r in records):
        note += (" The human row is the recorded pedestrian the robot replaces: not bound by "
                 "the robot's 1 m/s, and its collisions are overlaps of the 0.3 m discs "
                 "(people walking side by side).")
    return [Text(note), Table(COLUMNS, rows, wide=True)]
