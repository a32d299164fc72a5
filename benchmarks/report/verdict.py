"""What a claim rule returns (:class:`Claim`), how the report prints a number
(:func:`fmt`), a run's compute time and Fisher's test on two groups of runs, and the
selections the claim modules share (by role: the registry tags
each run's planner, and the records carry the tags)."""

from __future__ import annotations

import math
import statistics
from dataclasses import dataclass

from .stats import ALPHA as ALPHA  # re-exported: the claim modules import it from here
from .stats import fisher_exact, too_small

#: the roles the claims use (registry tags carried by each record)
PAPER, PAPER_HIT_AND_LEAVE, HIT_AND_LEAVE, CERTAINTY_GRID, TRADITIONAL = (
    "paper", "paper-hit-and-leave", "hit-and-leave", "certainty-grid", "traditional")


def fmt(x, digits=3, pct=False) -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "-"
    if pct:
        return f"{100 * x:.0f}%"
    return f"{x:.{digits}f}"


def compute_time(r) -> float:
    """A run's compute time; records from before that field use their solve time."""
    return r.compute_s if math.isfinite(r.compute_s) else r.time_s


def fisher_runs(a, b, hit=lambda r: r.succeeded, hit_b=None) -> tuple[float, str | None]:
    """Fisher's exact p on the runs of two groups for which ``hit`` holds (default: their
    successes; ``hit_b``, when given, for the second group), or (nan, why the test cannot
    reach significance with these group sizes)."""
    small = too_small("fisher", len(a), len(b))
    if small:
        return math.nan, small
    sa, sb = sum(map(hit, a)), sum(map(hit_b or hit, b))
    return fisher_exact(sa, len(a) - sa, sb, len(b) - sb), None


def median(xs):
    xs = [x for x in xs if x is not None and math.isfinite(x)]
    return statistics.median(xs) if xs else math.nan


@dataclass
class Claim:
    section: str
    text: str
    test: str
    figures: str
    verdict: str


def of(records, planner=None, sets=None, dynamic=None, role=None):
    """The records of one planner / sets / kind of scene / role (None: any)."""
    return [r for r in records if (planner is None or r.planner == planner)
            and (role is None or role in r.tags)
            and (sets is None or r.set_name in sets)
            and (dynamic is None or r.dynamic == dynamic)]


def planners_with(records, role: str) -> list[str]:
    """Names of the planners in ``records`` that play ``role``, sorted."""
    return sorted({r.planner for r in records if role in r.tags})


def names(planners: list[str]) -> str:
    return ", ".join(planners) or "-"


def rate(rs):
    return sum(r.succeeded for r in rs) / len(rs) if rs else math.nan


def tally(rs) -> str:
    """``solved/runs`` of some runs."""
    return f"{sum(r.succeeded for r in rs)}/{len(rs)}"


def verdict_of(holds: list[bool]) -> str:
    """supported if the rule holds against every opponent, not supported if against none,
    mixed otherwise (the claims that compare the paper's planner with several)."""
    return ("supported" if all(holds) else "not supported" if not any(holds) else "mixed")
