"""The report's analysis: tables, pairwise tests and the paper's claims, as data.

:func:`analyse` turns a sweep's records and provenance into a :class:`ReportModel`;
:mod:`benchmarks.report.figures` draws it and :mod:`benchmarks.report.render` writes
the same model as HTML and as Markdown.  Nothing here draws or formats a page.

Rules, stated once and used everywhere:

- Planners in a table are sorted by success rate (descending), then median time of all
  runs (ascending).
- Pairwise comparisons per scene set: Mann-Whitney U on times (all runs) and on length
  ratios (solved runs), Fisher's exact test on success; p-values Holm-corrected over all
  pairs of the set for each metric; a difference is reported only when the corrected
  p < 0.05, otherwise "no significant difference".
- The paper's claims are judged by :func:`judge_claims` from the same data.  Claims
  name *roles*, not planners: the registry tags each run's planner (``paper``,
  ``paper-hit-and-leave``, ``certainty-grid``, ``traditional``; see
  :mod:`baselines.builtin`) and the records carry the tags, so a renamed or added
  planner takes part by its tags.
"""

from __future__ import annotations

import json
import math
import statistics
from collections import defaultdict
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from potplan.problem import FailureCode

from ..harness.records import RunRecord
from ..harness.store import ResultStore
from .stats import fisher_exact, holm, mann_whitney, pairs, too_small, wilson
from .time_split import time_split_claim
from .verdict import Claim, fmt

ALPHA = 0.05
#: the roles the claims use (registry tags carried by each record)
PAPER, PAPER_HIT_AND_LEAVE, CERTAINTY_GRID, TRADITIONAL = (
    "paper", "paper-hit-and-leave", "certainty-grid", "traditional")


def median(xs):
    xs = [x for x in xs if x is not None and math.isfinite(x)]
    return statistics.median(xs) if xs else math.nan


def iqr(xs):
    xs = [x for x in xs if x is not None and math.isfinite(x)]
    if len(xs) < 2:
        return math.nan
    q1, q3 = np.percentile(xs, [25, 75])
    return float(q3 - q1)


@dataclass
class Row:
    planner: str
    runs: int
    solved: int
    certified_rate: float
    success_ci: tuple
    median_time: float
    iqr_time: float
    n_time: int
    median_ratio: float
    n_ratio: int
    median_clearance: float
    n_clearance: int

    @property
    def success(self) -> float:
        return self.solved / self.runs if self.runs else math.nan


def table_rows(records: list[RunRecord]) -> list[Row]:
    by = defaultdict(list)
    for r in records:
        by[r.planner].append(r)
    rows = []
    for planner, rs in by.items():
        ok = [r for r in rs if r.succeeded]
        times = [r.time_s for r in ok if math.isfinite(r.time_s)]  # solved runs only
        ratios = [r.length_ratio for r in ok if math.isfinite(r.length_ratio)]
        clear = [r.clearance_min_m for r in ok if math.isfinite(r.clearance_min_m)]
        certified = sum(r.certified for r in rs if r.solved)
        claimed = sum(r.solved for r in rs)
        rows.append(Row(planner, len(rs), len(ok),
                        certified / claimed if claimed else math.nan,
                        wilson(len(ok), len(rs)), median(times), iqr(times), len(times),
                        median(ratios), len(ratios), median(clear), len(clear)))
    rows.sort(key=lambda r: (-r.success, r.median_time if math.isfinite(r.median_time)
                             else math.inf, r.planner))
    return rows


# -- pairwise comparisons --
@dataclass
class Comparison:
    metric: str
    a: str
    b: str
    p: float
    p_holm: float
    verdict: str


def compare(records: list[RunRecord]) -> list[Comparison]:
    by = defaultdict(list)
    for r in records:
        by[r.planner].append(r)
    names = sorted(by)
    out = []
    metrics = {  # metric -> (values of a planner's runs, word for the smaller one)
        # times of successful runs only: a failure's (often short) time is no speed
        "time": (lambda rs: [r.time_s for r in rs if r.succeeded and math.isfinite(r.time_s)],
                 "faster"),
        "length ratio": (lambda rs: [r.length_ratio for r in rs if r.succeeded and
                                     math.isfinite(r.length_ratio)], "shorter"),
    }
    for metric, (get, word) in metrics.items():
        raw = []
        for a, b in pairs(names):
            xa, xb = get(by[a]), get(by[b])
            small = too_small("mann-whitney", len(xa), len(xb))
            p = math.nan if small else mann_whitney(xa, xb)
            raw.append((a, b, p, median(xa), median(xb), small))
        adj = holm([x[2] for x in raw])
        for (a, b, p, ma, mb, small), ph in zip(raw, adj):
            if small:
                verdict = f"sample too small for a test ({small})"
            elif math.isnan(p):
                verdict = "not enough data"
            elif ph < ALPHA:
                verdict = f"{a if ma < mb else b} {word}"
            else:
                verdict = "no significant difference"
            out.append(Comparison(metric, a, b, p, ph, verdict))
    raw = []
    for a, b in pairs(names):
        sa = sum(r.succeeded for r in by[a])
        sb = sum(r.succeeded for r in by[b])
        small = too_small("fisher", len(by[a]), len(by[b]))
        p = math.nan if small else fisher_exact(sa, len(by[a]) - sa, sb, len(by[b]) - sb)
        raw.append((a, b, p, sa / len(by[a]), sb / len(by[b]), small))
    adj = holm([x[2] for x in raw])
    for (a, b, p, ra, rb, small), ph in zip(raw, adj):
        if small:
            verdict = f"sample too small for a test ({small})"
        else:
            verdict = (f"{a if ra > rb else b} succeeds more" if ph < ALPHA
                       else "no significant difference")
        out.append(Comparison("success", a, b, p, ph, verdict))
    return out


# -- the paper's claims --
def _of(records, planner=None, sets=None, dynamic=None, role=None):
    return [r for r in records if (planner is None or r.planner == planner)
            and (role is None or role in r.tags)
            and (sets is None or r.set_name in sets)
            and (dynamic is None or r.dynamic == dynamic)]


def planners_with(records, role: str) -> list[str]:
    """Names of the planners in ``records`` that play ``role``, sorted."""
    return sorted({r.planner for r in records if role in r.tags})


def _names(planners: list[str]) -> str:
    return ", ".join(planners) or "-"


def _rate(rs):
    return sum(r.succeeded for r in rs) / len(rs) if rs else math.nan


def judge_claims(records: list[RunRecord]) -> list[Claim]:
    claims = []
    # 6.3.1 / 3.1: hit-and-leave gets stuck on thick obstacles; the paper's planner does not
    bug = _of(records, role=PAPER_HIT_AND_LEAVE, sets={"thick"})
    pp = _of(records, role=PAPER, sets={"thick"})
    bug_names, pp_names = _names(planners_with(bug, PAPER_HIT_AND_LEAVE)), _names(
        planners_with(pp, PAPER))
    if bug and pp:
        sb, sp = sum(r.succeeded for r in bug), sum(r.succeeded for r in pp)
        p = fisher_exact(sp, len(pp) - sp, sb, len(bug) - sb)
        stuck = sum(r.reason_code == FailureCode.THICKER_THAN_SENSOR_RANGE.value for r in bug)
        verdict = ("supported" if p < ALPHA and sp / len(pp) > sb / len(bug) else
                   "mixed" if sp / len(pp) > sb / len(bug) else "not supported")
        figures = (f"thick set: {bug_names} solved {sb}/{len(bug)} ({stuck} detected as "
                   f"'thicker than the sensor range'), {pp_names} solved {sp}/{len(pp)}; "
                   f"Fisher p = {p:.3g}")
    else:
        verdict, figures = "not tested", ("needs runs of the paper's planner and of the "
                                          "paper's hit-and-leave on the thick set")
    claims.append(Claim("3.1, 6.3.1", "Hit-and-leave planners get stuck on obstacles thicker "
                        "than the sensor range; this planner does not.",
                        "success on `thick`, the paper's hit-and-leave (role "
                        f"`{PAPER_HIT_AND_LEAVE}`) vs the paper's planner (role `{PAPER}`), "
                        "Fisher's exact test", figures, verdict))
    # 6.3.2: edge detection: not benchmarked
    claims.append(Claim("3.2, 6.3.2", "No edge detection, so no collisions from sensor "
                        "misreadings.", "no edge-detection planner is in the suite",
                        "-", "not tested"))
    # 6.3.3: no certainty grid -> faster than HIMM
    static = [r for r in records if not r.dynamic]
    claims.append(_faster_claim(static, CERTAINTY_GRID, "6.3.3",
                                "Without a certainty grid to maintain, the planner is faster "
                                "than histogram-grid (HIMM) planning."))
    claims.append(realtime_claim(_of(records, dynamic=True)))
    # 6.3.5: A* finds the shortest path
    ppo = [r for r in _of(static, role=PAPER) if r.succeeded]
    if ppo:
        mr = median([r.length_ratio for r in ppo])
        better = []
        for name in sorted({r.planner for r in static} - set(planners_with(ppo, PAPER))):
            other = [r.length_ratio for r in _of(static, name) if r.succeeded and
                     math.isfinite(r.length_ratio)]
            mine = [r.length_ratio for r in ppo if math.isfinite(r.length_ratio)]
            p = mann_whitney(mine, other)
            if other and median(other) < mr and p < ALPHA:
                better.append(name)
        verdict = ("not supported" if mr > 1.10 else "mixed" if better else "supported")
        figures = (f"{_names(planners_with(ppo, PAPER))} median length ratio to the exact "
                   f"optimum {mr:.3f} over {len(ppo)} "
                   f"solved runs; significantly shorter: {', '.join(better) or 'none'}")
    else:
        verdict, figures = "not tested", "no solved runs of the paper's planner"
    claims.append(Claim("6.3.5", "A* finds the shortest path among the available paths.",
                        "length ratio to the exact shortest path on static scenes: supported "
                        "if the median is within 10% and no planner is significantly shorter "
                        "(Mann-Whitney), mixed if some is, not supported above 10%",
                        figures, verdict))
    # 7: faster than traditional algorithms
    claims.append(_faster_claim(static, TRADITIONAL, "7", "The algorithm is faster than "
                                "the traditional algorithms."))
    claims.append(time_split_claim(_of(static, role=PAPER)))
    return claims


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
    ppd = _of(dyn, role=PAPER)
    if not ppd:
        return Claim("6.3.4", text, rule, "needs runs of the paper's planner on dynamic "
                     "scenes", "not tested")
    mine = set(planners_with(ppd, PAPER))
    collisions = sum(r.collisions for r in ppd)
    rate = _rate(ppd)
    p95 = max((r.cycle_p95_s for r in ppd if math.isfinite(r.cycle_p95_s)), default=math.nan)
    period = min((r.control_period_s for r in ppd if math.isfinite(r.control_period_s)),
                 default=math.nan)
    stopped = median([r.stopped_fraction for r in ppd])
    arrival = median([r.arrival_ratio for r in ppd if r.succeeded])
    others = {p: _of(dyn, p) for p in sorted({r.planner for r in dyn} - mine)}
    best = max(others, key=lambda p: (_rate(others[p]), p), default=None)
    problems = []
    if collisions:
        problems.append(f"{collisions} colliding control cycles")
    if best is not None:
        n_ok = sum(r.succeeded for r in others[best])
        lo, hi = wilson(n_ok, len(others[best]))
        best_text = f"best other {best} {fmt(_rate(others[best]), pct=True)} " \
                    f"(95% CI {fmt(lo, pct=True)}-{fmt(hi, pct=True)})"
        if rate < lo:
            problems.append("success below the best other planner's interval")
    else:
        best_text = "no other planner ran"
    if not (math.isfinite(p95) and math.isfinite(period) and p95 <= period):
        problems.append("cycle time over the control period (or not measured)")
    if rate == 0:
        problems.append("never reached the goal without a collision")
    verdict = ("supported" if not problems else
               "not supported" if collisions or rate == 0 else "mixed")
    figures = (f"{_names(sorted(mine))}: {collisions} colliding cycles, success "
               f"{fmt(rate, pct=True)} ({len(ppd)} runs) vs {best_text}; cycle p95 up to "
               f"{fmt(p95 * 1e3, 1)} ms (period {fmt(period * 1e3, 0)} ms); stood still "
               f"{fmt(stopped, pct=True)} of the time (median); arrival time over the "
               f"space-time oracle's {fmt(arrival, 2)} (median of solved runs)"
               + (f"; failed: {'; '.join(problems)}" if problems else ""))
    return Claim("6.3.4", text, rule, figures, verdict)


def _compute_times(records) -> list[float]:
    """Compute times (``compute_s``: the planner's own deciding, without a reactive
    planner's simulated sensing and collision checks) of the solved runs; records from
    before that field use their solve time."""
    out = []
    for r in records:
        if r.succeeded:
            t = r.compute_s if math.isfinite(r.compute_s) else r.time_s
            if math.isfinite(t):
                out.append(t)
    return out


def _faster_claim(records, role, section, text) -> Claim:
    """The paper's planner against each planner playing ``role``, on compute time of
    solved runs (like for like: neither side's time includes the simulator)."""
    mine = _names(planners_with(records, PAPER))
    m = _compute_times(_of(records, role=PAPER))
    present = [o for o in planners_with(records, role) if o not in planners_with(records, PAPER)]
    if not m or not present:
        return Claim(section, text, f"compute time, the paper's planner vs role `{role}`",
                     "-", "not tested")
    raw = [mann_whitney(m, _compute_times(_of(records, o))) for o in present]
    adj = holm(raw)
    faster, slower = [], []
    for o, p in zip(present, adj):
        mo = median(_compute_times(_of(records, o)))
        if p < ALPHA and median(m) < mo:
            faster.append(o)
        elif p < ALPHA:
            slower.append(o)
    verdict = ("supported" if len(faster) == len(present) else
               "not supported" if not faster else "mixed")
    figures = (f"median compute time {median(m) * 1e3:.1f} ms over {len(m)} solved static "
               f"runs; significantly faster than: {', '.join(faster) or 'none'}; slower "
               f"than: {', '.join(slower) or 'none'} (Mann-Whitney, Holm)")
    return Claim(section, text, f"compute time (compute_s: the planner's own deciding, a "
                 f"reactive planner's simulated sensing and collision checks excluded) of "
                 f"solved static runs, {mine} vs {', '.join(present)}", figures, verdict)




# -- the model of a report --
@dataclass
class SetSection:
    """One scene set: its table, pairwise comparisons and failures by reason."""

    name: str
    records: list
    rows: list  # of Row, in table order
    comparisons: list  # of Comparison
    failures: list  # of (planner, status, reason code, message, runs)

    @property
    def order(self) -> list[str]:
        return [r.planner for r in self.rows]


@dataclass
class ReportModel:
    """Everything a report says, before it is drawn or written."""

    provenance: list  # of (label, value)
    claims: list  # of Claim
    sets: list  # of SetSection
    runs: int


def load(folder) -> tuple[list[RunRecord], dict]:
    """The records (once per run id) and provenance of a results folder."""
    folder = Path(folder)
    records = ResultStore(folder / "runs.jsonl").records()
    meta_path = folder / "meta.json"
    meta = json.loads(meta_path.read_text()) if meta_path.exists() else {}
    wanted = meta.get("planners")
    if wanted:
        records = [r for r in records if r.planner in wanted]
    return records, meta


def provenance_rows(meta: dict, runs: int) -> list[tuple[str, object]]:
    return [("suite version", meta.get("suite_version")), ("git commit", meta.get("git_commit")),
            ("versions", ", ".join(f"{k} {v}" for k, v in meta.get("versions", {}).items())),
            ("machine", ", ".join(f"{k}: {v}" for k, v in meta.get("machine", {}).items())),
            ("command", meta.get("command")), ("seed", meta.get("seed")),
            ("runs per planner and scene", meta.get("runs")),
            ("time limit", f"{meta.get('time_limit_s')} s (dynamic executions "
                           f"{meta.get('dynamic_time_limit_s')} s)"),
            ("memory limit", f"{meta.get('memory_limit_mb')} MB"), ("date", meta.get("date")),
            ("plugins", ", ".join(meta.get("plugins", [])) or "none"),
            ("runs in this report", runs)]


def failures_by_reason(records) -> list[tuple]:
    """(planner, status, reason code, message, runs) of the failed runs, sorted."""
    counts: dict[tuple, int] = defaultdict(int)
    for r in records:
        if not r.succeeded:
            counts[(r.planner, r.status.value, r.reason_code, r.message[:90])] += 1
    return [(*k, n) for k, n in sorted(counts.items())]


def analyse(records: list[RunRecord], meta: dict) -> ReportModel:
    """The report's content: provenance, claim verdicts, and a section per scene set."""
    by_set = defaultdict(list)
    for r in records:
        by_set[r.set_name or "(no set)"].append(r)
    sets = [SetSection(name, rs, table_rows(rs), compare(rs), failures_by_reason(rs))
            for name, rs in sorted(by_set.items())]
    return ReportModel(provenance_rows(meta, len(records)), judge_claims(records), sets,
                       len(records))


def summary_rows(records) -> list[tuple[str, Row]]:
    """(set name, table row) for every planner of every set: the end-of-sweep summary."""
    by_set = defaultdict(list)
    for r in records:
        by_set[r.set_name].append(r)
    return [(name, row) for name, rs in sorted(by_set.items()) for row in table_rows(rs)]
