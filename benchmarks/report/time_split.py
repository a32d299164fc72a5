"""The claim Section 7 of the paper makes about itself: "most part of the total time
consumed is by the A* search", judged from the paper's planner's own timings."""

from __future__ import annotations

from collections import defaultdict

from .verdict import Claim, fmt

STAGES = (("grid_s", "growth and fill"), ("wave_s", "wave"), ("search_s", "A* search"),
          ("certify_s", "certification"))


def time_split_claim(runs) -> Claim:
    """Section 7 about itself: "most part of the total time consumed is by the A* search".

    From the paper's planner's own timings in each solved static run's counters: per set,
    the share of the summed time each stage took.  Supported when the search takes more
    than half in every set, not supported when it takes at most half in every set, mixed
    otherwise.
    """
    text = "Most part of the total time consumed is by the A* search."
    rule = ("share of the paper's planner's solve time spent in A* search (its timings: "
            "growth and fill, wave, search, certification), per set over solved static "
            "runs: supported if above 50% in every set, not supported if at most 50% in "
            "every set, else mixed")
    by_set: dict[str, dict[str, float]] = defaultdict(lambda: defaultdict(float))
    for r in runs:
        if r.succeeded and all(k in r.counters for k, _ in STAGES):
            for k, _ in STAGES:
                by_set[r.set_name][k] += float(r.counters[k])
    shares = {}
    for set_name, sums in sorted(by_set.items()):
        total = sum(sums.values())
        if total > 0:
            shares[set_name] = {k: sums[k] / total for k, _ in STAGES}
    if not shares:
        return Claim("7 (time split)", text, rule, "no solved run with timings", "not tested")
    search = [sh["search_s"] for sh in shares.values()]
    verdict = ("supported" if all(x > 0.5 for x in search) else
               "not supported" if all(x <= 0.5 for x in search) else "mixed")
    figures = "; ".join(
        f"{name}: " + ", ".join(f"{label} {fmt(sh[k], pct=True)}" for k, label in STAGES)
        for name, sh in shares.items())
    return Claim("7 (time split)", text, rule, figures, verdict)
