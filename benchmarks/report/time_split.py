"""The claim Section 7 of the paper makes about itself: "most part of the total time
consumed is by the A* search", judged from the planner's own timings."""

from __future__ import annotations

from collections import defaultdict

from .stats import ALPHA, pairs_needed, sign_test, too_small
from .verdict import PAPER, Judgement, fmt, insufficient, of

STAGES = (("grid_s", "growth and fill"), ("wave_s", "wave"), ("search_s", "A* search"),
          ("certify_s", "certification"))

TEXT = "Most part of the total time consumed is by the A* search."
RULE = ("per set, of the subject's solved static runs with timings (growth and fill, wave, "
        "A* search, certification): the runs where A* search took over half the solve, "
        "sign test against half, in each set with enough runs for it: supported if "
        "significantly more than half in every such set, not supported if in none, else "
        "mixed; no set with enough runs: insufficient evidence. The summed shares are "
        "reported. Our extension's search stage reads its path off the exact potentials "
        "and runs A* only to repair a path (potplan.globalmap.ours.readoff), so its stage "
        "is named search, not A* search")


def time_split_claim(static):
    """(text, rule, judge, runs) of the claim."""
    return TEXT, RULE, time_split_rule, static


def time_split_rule(runs, subject) -> Judgement:
    """The Section 7 time split on ``subject`` (see :data:`RULE`)."""
    by_set: dict[str, list[dict]] = defaultdict(list)
    for r in of(runs, role=subject):
        if r.succeeded and all(k in r.counters for k, _ in STAGES):
            by_set[r.set_name].append({k: float(r.counters[k]) for k, _ in STAGES})
    if not by_set:
        return Judgement("no solved run with timings", "not tested")
    parts, sides, n_max, small = [], [], 0, 0
    # the search stage: A* in the paper's method, our extension's own search otherwise
    search, short = ("A* search", "A*") if subject == PAPER else ("search", "search")
    labels = dict(STAGES, search_s=search)
    for name, timings in sorted(by_set.items()):
        totals = {k: sum(t[k] for t in timings) for k, _ in STAGES}
        whole = sum(totals.values()) or 1.0
        above = sum(t["search_s"] > 0.5 * sum(t.values()) for t in timings)
        below = len(timings) - above
        n_max = max(n_max, len(timings))
        why = too_small("sign", len(timings))
        p = float("nan") if why else sign_test(above, below)
        small += bool(why)
        if not why:
            sides.append("not shown" if p >= ALPHA else "above" if above > below else "below")
        parts.append(f"{name}: " + ", ".join(f"{labels[k]} {fmt(totals[k] / whole, pct=True)}"
                                             for k, _ in STAGES)
                     + f"; {short} over half in {above} of {len(timings)} runs"
                     + (f" ({why})" if why else f" (sign test p = {p:.3g})"))
    figures = "; ".join(parts) + (f"; {small} set(s) too small to decide" if small else "")
    if not sides:
        return Judgement(figures, insufficient(n_max, pairs_needed(1), "solved runs a set"))
    verdict = ("supported" if all(s == "above" for s in sides) else
               "not supported" if "above" not in sides else "mixed")
    return Judgement(figures, verdict)
