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
#: our extension of the paper's method, judged on each claim's second line
OURS = "ours"
PAPER_VARIANT = "paper-variant"
#: the planners under test: never an opponent of one another
UNDER_TEST = frozenset({PAPER, OURS, PAPER_VARIANT})
#: who each claim row judges: the paper's method as written, then our extension
SUBJECTS = ((PAPER, "paper's method"), (OURS, "our extension"))
#: the widest Wilson 95% interval (half-width) a success figure may be judged on
MAX_HALF_WIDTH = 0.15
INSUFFICIENT = "insufficient evidence"


def fmt(x, digits=3, pct=False) -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "-"
    if pct:
        return f"{100 * x:.0f}%"
    return f"{x:.{digits}f}"


def compute_time(r) -> float:
    """A run's compute time; records from before that field use their solve time.  The
    ``human`` row (a replayed recording, kind ``replay``) computed nothing: NaN."""
    if r.replayed:
        return math.nan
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
class Judgement:
    """One subject's result under a claim's rule: what was measured and the verdict."""

    figures: str
    verdict: str


@dataclass
class Claim:
    """A claim of the paper, its rule, and the verdict on the paper's method as written
    (``figures``, ``verdict``); ``ours`` is the same rule applied to our extension
    (role ``ours``), None where the claim does not apply to it; ``setting`` the
    information both sides of its comparison had."""

    section: str
    text: str
    test: str
    figures: str
    verdict: str
    ours: Judgement | None = None
    setting: str = ""


def insufficient(n: int, needed: int, what: str = "runs") -> str:
    """The verdict of a rule whose test cannot decide with ``n``: how many it needs."""
    return f"{INSUFFICIENT} (n = {n}; needs about {needed} {what})"


def wilson_half_width(k: int, n: int) -> float:
    from .stats import wilson

    lo, hi = wilson(k, n)
    return (hi - lo) / 2


def runs_for_interval(k: int, n: int, half: float = MAX_HALF_WIDTH) -> int:
    """About how many runs a success rate like k/n needs for a Wilson 95% interval no
    wider than +-``half`` (the observed rate kept; 0.5 when there are no runs)."""
    p = k / n if n else 0.5
    m = max(n, 1)
    while m < 100_000 and wilson_half_width(round(p * m), m) > half:
        m = max(m + 1, int(m * 1.1))
    return m


def interval_guard(rs) -> str | None:
    """None when the success rate of ``rs`` is known to +-15 points (Wilson), else the
    insufficient-evidence verdict naming the runs it needs."""
    k, n = sum(r.succeeded for r in rs), len(rs)
    if n and wilson_half_width(k, n) <= MAX_HALF_WIDTH:
        return None
    return insufficient(n, runs_for_interval(k, n))



def opponents_of(records, role: str) -> list[str]:
    """The planners of ``role`` that are not under test (never a variant of the planner
    judged), sorted."""
    return sorted({r.planner for r in records if role in r.tags
                   and not UNDER_TEST & set(r.tags)})


def others_of(records) -> list[str]:
    """Every planner in ``records`` not under test, sorted."""
    return sorted({r.planner for r in records if not UNDER_TEST & set(r.tags)})


def of(records, planner=None, sets=None, dynamic=None, role=None):
    """The records of one planner / sets / kind of scene / role (None: any)."""
    return [r for r in records if (planner is None or r.planner == planner)
            and (role is None or role in r.tags)
            and (sets is None or r.set_name in sets)
            and (dynamic is None or r.dynamic == dynamic)]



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
