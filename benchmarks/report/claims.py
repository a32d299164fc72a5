"""The paper's claims, each judged by a stated rule that can come out against it.

Claims name *roles*, not planners: the registry tags each run's planner and the records
carry the tags.  Every claim judges the paper's method as written (role ``paper``,
``potplan-paper``) and, on a second line by the same rule, our extension (role
``ours``, ``potplan``); an opponent is never a planner under test (roles ``paper``,
``ours``, ``paper-variant``).  Every rule says which metric it compares, in which
information setting both sides were, and on which test; no verdict other than "not
tested" is given on runs that could not decide it ("insufficient evidence", with about
how many runs it needs), nor on a planner whose solved runs used over half of a time
limit ("limit-bound": the claim is then not decided at all, since the refused comparison
could turn it).  Success is compared on runs paired by scene (McNemar), times on paired
runs (Wilcoxon), Holm over the opponents of a claim.
"""

from __future__ import annotations

import math
from collections import defaultdict

from potplan.problem import FailureCode

from .misreadings import misreading_claim, misreads_of
from .paired import limit_bound, mcnemar_runs, paired, refusal, subject_refusal, wilcoxon_runs
from .realtime import never_stops_claim, realtime_claim
from .stats import holm, pairs_needed
from .time_split import time_split_claim
from .verdict import (
    ALPHA,
    CERTAINTY_GRID,
    HIT_AND_LEAVE,
    INSUFFICIENT,
    PAPER,
    SUBJECTS,
    TRADITIONAL,
    Claim,
    Judgement,
    compute_time,
    fmt,
    insufficient,
    median,
    names,
    of,
    opponents_of,
    runs_for_interval,
    tally,
    verdict_of,
    wilson_half_width,
)

#: an 8-direction grid path is at most 1/cos(22.5 deg) (about 8.2%) longer than the
#: straight segment it replaces (Nash & Koenig 2013, "Any-angle path planning")
OCTILE_BOUND = 1.0 / math.cos(math.pi / 8)
#: MovingAI prints optimal lengths to 5 significant digits
SCENARIO_TOLERANCE = 1e-5
_STUCK = {FailureCode.THICKER_THAN_SENSOR_RANGE.value, FailureCode.TRAPPED.value,
          FailureCode.OUT_OF_STEPS.value, FailureCode.LOCAL_MINIMUM.value}
OFFLINE = ("known static map, offline: each planner solves the static scene once on the "
           "map it is given (compute_s: that solve)")
ONLINE = ("known static map, moving obstacles sensed online (dynamic sets): potplan "
          "plans on the static map and replans every cycle on what it senses; HIMM is "
          "given no map and builds its certainty grid from its sonar as it drives (the "
          "paper's description of HIMM); compute_s: all of each drive's control cycles")


def judge_claims(records) -> list:
    """Every claim of the paper the suite tests, in the paper's order, each judged on the
    paper's method and on our extension.  The misreading claim has the ``noisy`` set (a
    faulty sonar, no bumper) to itself: the others are judged on the scenes with a
    faultless sensor.  The ``human`` row (kind ``replay``: a recording) is no planner and
    takes part in no claim."""
    records = [r for r in records if not r.replayed]
    clean = [r for r in records if misreads_of(r) is None]
    static = [r for r in clean if not r.dynamic]
    dynamic = of(clean, dynamic=True)
    return [
        judged("3.1, 6.3.1", THICK_TEXT, THICK_RULE, thick_rule, of(clean, sets={"thick"})),
        judged(*misreading_claim(records)),
        judged("6.3.3", "Without a certainty grid to maintain, the planner is faster (and "
               "helps the robot move faster) than histogram-grid (HIMM) planning.",
               online_rule_text(CERTAINTY_GRID),
               lambda rs, subject: online_faster(rs, subject, CERTAINTY_GRID), dynamic,
               ONLINE),
        judged("abstract, 6.2.3", *realtime_claim(dynamic)),
        judged("6.3.4", *never_stops_claim(clean)),
        judged("6.3.5", SHORTEST_TEXT, SHORTEST_RULE, shortest_rule, static),
        judged("7", "The algorithm is faster than the traditional algorithms.",
               offline_rule_text(TRADITIONAL),
               lambda rs, subject: offline_faster(rs, subject, TRADITIONAL), static, OFFLINE),
        judged("7 (time split)", *time_split_claim(static)),
    ]


def judged(section, text, rule, judge, records, setting: str = "") -> Claim:
    """A claim row: ``judge(records, role)`` on the paper's method and on our extension."""
    (paper, _), (ours, _) = SUBJECTS
    mine = judge(records, paper)
    theirs = judge(records, ours) if of(records, role=ours) else None
    return Claim(section, text, rule, mine.figures, mine.verdict, theirs, setting)


def _split_bound(opponents: dict) -> tuple[dict, list[str]]:
    """The opponents judged and the sentences of those refused as limit-bound."""
    kept, refused = {}, []
    for o, rs in opponents.items():
        if limit_bound(rs):
            refused.append(refusal(o, rs))
        else:
            kept[o] = rs
    return kept, refused


# -- 3.1 / 6.3.1 --
THICK_TEXT = ("Hit-and-leave planners get stuck on obstacles thicker than the sensor range; "
              "this planner does not.")
THICK_RULE = (f"`thick` set, runs paired by scene: above the sensor range, the subject must "
              f"succeed significantly more often than each planner of role `{HIT_AND_LEAVE}` "
              "(McNemar, Holm); the control: on members thinner than the sensor range "
              "(`below-range` tag) the hit-and-leave planner must succeed (else its failures "
              "above the range are not the range's doing and the comparison does not hold "
              "against it); supported if it holds against all, not supported if against none, "
              "else mixed")


def _below_range(r) -> bool:
    return "below-range" in {str(t) for t in r.scene_tags}


def thick_rule(thick, subject) -> Judgement:
    """3.1 / 6.3.1 on the ``thick`` set, against *each* hit-and-leave planner (see
    :data:`THICK_RULE`); the figures name each opponent's stuck failures."""
    mine = of(thick, role=subject)
    opponents = {o: of(thick, o) for o in opponents_of(thick, HIT_AND_LEAVE)}
    if not mine or not opponents:
        return Judgement("needs runs of the subject and of a hit-and-leave planner on the "
                         "thick set", "not tested")
    refused = subject_refusal(mine)
    if refused:
        return Judgement(refused, "limit-bound")
    opponents, bound = _split_bound(opponents)
    above = [r for r in mine if not _below_range(r)]
    tests = {o: mcnemar_runs(paired(above, [r for r in rs if not _below_range(r)]))
             for o, rs in opponents.items()}
    adj = dict(zip(tests, holm([t[0] for t in tests.values()])))
    holds, parts, small = [], [], []
    thicker = FailureCode.THICKER_THAN_SENSOR_RANGE.value
    for o, rs in opponents.items():
        p, only_mine, only_theirs, why = tests[o]
        hi = [r for r in rs if not _below_range(r)]
        lo = [r for r in rs if _below_range(r)]
        stuck = sum(r.reason_code in _STUCK for r in hi if not r.succeeded)
        control = bool(lo) and all(r.succeeded for r in lo)
        more = not why and adj[o] < ALPHA and only_mine > only_theirs
        if why or not lo:
            small.append(o)
        holds.append(more and control)
        parts.append(f"{o} above the range {tally(hi)} ({stuck} stuck, "
                     f"{sum(r.reason_code == thicker for r in hi if not r.succeeded)} "
                     f"detected as 'thicker than "
                     f"the sensor range'), control below the range {tally(lo)}: "
                     + (f"{why}" if why else f"McNemar {only_mine} vs {only_theirs} discordant, "
                        f"Holm p = {adj[o]:.3g}")
                     + (", holds" if holds[-1] else ", undecided (no member below the range: "
                        "the control is missing)" if not lo else ", does not hold"
                        + ("" if control else " (it failed the control)")))
    figures = (f"{names(sorted({r.planner for r in mine}))} solved {tally(above)} above the "
               f"range; " + "; ".join(parts + bound))
    if bound:  # a refused opponent could turn any verdict: none is drawn
        return Judgement(figures, "limit-bound")
    decided = [h for o, h in zip(opponents, holds) if o not in small]
    if not decided:
        n = len({(r.scene_key or r.scene, r.index) for r in above})
        need = pairs_needed(len(opponents))
        return Judgement(figures, insufficient(n, need, "paired runs above the range and a "
                                               "passed control below it"))
    return Judgement(figures, verdict_of(decided))


# -- 6.3.3 and 7: faster, each in one information setting --
def offline_rule_text(role) -> str:
    return (f"{OFFLINE}; against each offline planner (sampling, grid) of role `{role}`: "
            "compute time of runs both solved, paired by scene, Wilcoxon; success paired, "
            "McNemar; Holm over the opponents; faster needs compute significantly lower and "
            "success not significantly lower; supported if faster than every opponent, not "
            "supported if than none, else mixed")


def online_rule_text(role) -> str:
    return (f"{ONLINE}; against each planner of role `{role}`: compute per control cycle "
            "(compute_s over cycles) and time to goal of the drives both completed, paired by "
            "scene, Wilcoxon; success paired, McNemar; Holm over the opponents per test; "
            "faster needs per-cycle compute and time to goal significantly lower and success "
            "not significantly lower; supported if faster than every opponent, not supported "
            "if than none, else mixed")


def _faster(records, subject, opponents: dict, metrics) -> Judgement:
    """The shared core: ``metrics`` is [(label, value(run) for solved runs, unit scale,
    unit)], each compared paired (Wilcoxon, Holm); success paired (McNemar, Holm)."""
    mine = of(records, role=subject)
    if not mine or not opponents:
        return Judgement("needs runs of the subject and of an opponent in this setting",
                         "not tested")
    refused = subject_refusal(mine)
    if refused:
        return Judgement(refused, "limit-bound")
    opponents, bound = _split_bound(opponents)
    rows = {}
    for o, rs in opponents.items():
        pr = paired(mine, rs)
        rows[o] = (pr, [wilcoxon_runs(pr, v) for _, v, _, _ in metrics], mcnemar_runs(pr))
    adj_m = [dict(zip(rows, holm([rows[o][1][k][2] for o in rows])))
             for k in range(len(metrics))]
    adj_s = dict(zip(rows, holm([rows[o][2][0] for o in rows])))
    holds, parts, undecided = [], [], 0
    for o, (pr, tests, (_, only_mine, only_theirs, why_s)) in rows.items():
        quick, bits = True, []
        for k, (label, _, scale, unit) in enumerate(metrics):
            xs, ys, _, why = tests[k]
            lower = not why and adj_m[k][o] < ALPHA and median(xs) < median(ys)
            quick = quick and lower
            bits.append(f"{label} {fmt(median(xs) * scale, 1)} vs {fmt(median(ys) * scale, 1)} "
                        f"{unit} over {len(xs)} pairs ("
                        + (why if why else f"Wilcoxon Holm p = {adj_m[k][o]:.3g}") + ")")
            undecided += bool(why)
        worse = not why_s and adj_s[o] < ALPHA and only_mine < only_theirs
        holds.append(quick and not worse)
        parts.append(f"{o}: " + ", ".join(bits) + f"; success {tally([a for a, _ in pr])} vs "
                     f"{tally([b for _, b in pr])} paired"
                     + (f" (McNemar Holm p = {adj_s[o]:.3g})" if not why_s else "")
                     + f": {'faster' if holds[-1] else 'not shown faster'}")
    figures = "; ".join(parts + bound)
    if bound:  # a refused opponent could turn any verdict: none is drawn
        return Judgement(figures, "limit-bound")
    if undecided and not any(holds):
        n = max(len(pr) for pr, _, _ in rows.values())
        return Judgement(figures, insufficient(n, pairs_needed(len(rows)), "paired runs"))
    return Judgement(figures, verdict_of(holds))


def offline_faster(static, subject, role) -> Judgement:
    """Claim 7 in the offline setting: the subject against each offline planner
    (``sampling`` or ``grid`` kind) of ``role``, on compute time."""
    opponents = {o: of(static, o) for o in opponents_of(static, role)
                 if all(r.kind in ("sampling", "grid") for r in of(static, o))}
    return _faster(static, subject, opponents,
                   [("median compute", _solved(compute_time), 1e3, "ms")])


def online_faster(dynamic, subject, role) -> Judgement:
    """6.3.3 in the online setting (dynamic sets): per-cycle compute and time to goal."""
    opponents = {o: of(dynamic, o) for o in opponents_of(dynamic, role)}
    return _faster(dynamic, subject, opponents,
                   [("median compute per cycle", _solved(_per_cycle), 1e3, "ms"),
                    ("median time to goal", _solved(lambda r: r.time_to_goal_s), 1, "s")])


def _per_cycle(r) -> float:
    cycles = r.sim_time_s / r.control_period_s if (
        math.isfinite(r.sim_time_s) and math.isfinite(r.control_period_s)
        and r.control_period_s > 0) else math.nan
    return compute_time(r) / cycles if cycles and math.isfinite(cycles) else r.cycle_mean_s


def _solved(value):
    return lambda r: value(r) if r.succeeded else math.nan


# -- 6.3.5: the shortest path among the available paths --
SHORTEST_TEXT = "A* finds the shortest path among the available paths."
SHORTEST_RULE = ("the subject's certified length equals the grid graph's optimum (MovingAI "
                 f"octile length, within {SCENARIO_TOLERANCE:g} relative) on every solved "
                 "scenario: supported if all, not supported if none, else mixed; decided only "
                 "when the share at the optimum is known to +-15 points (Wilson); the ratio to "
                 "the continuous optimum is reported, not judged (an 8-direction grid path may "
                 f"be up to {100 * (OCTILE_BOUND - 1):.1f}% longer per straight stretch)")


def shortest_rule(static, subject) -> Judgement:
    """6.3.5, "A* finds the shortest path among the available paths", tested where the
    available paths are known independently: on MovingAI scenarios the optimum of the
    8-connected grid graph is the scenario's octile length (``grid_optimum_m``), and the
    subject's certified path must equal it (within the files' 5-digit precision).  The
    ratio to the continuous optimum (reference ``exact``) is reported beside it, with
    the grid's known bound (:data:`OCTILE_BOUND`)."""
    mine = [r for r in of(static, role=subject) if r.succeeded]
    grid = [r for r in mine if math.isfinite(r.grid_optimum_m) and r.grid_optimum_m > 0
            and math.isfinite(r.length_m)]
    plane = [r.length_ratio for r in mine if r.reference_kind == "exact"
             and math.isfinite(r.length_ratio)]
    by_planner = defaultdict(list)
    for r in grid:
        by_planner[r.planner].append(r.length_m / r.grid_optimum_m)
    plane_text = (f"ratio to the continuous optimum: median {fmt(median(plane))}, max "
                  f"{fmt(max(plane, default=math.nan))} over {len(plane)} solved runs "
                  f"(grid bound {OCTILE_BOUND:.3f} per straight stretch)")
    if not grid:
        return Judgement("no solved MovingAI scenario; " + plane_text, "not tested")
    equal = [x <= 1 + SCENARIO_TOLERANCE for xs in by_planner.values() for x in xs]
    figures = "; ".join(
        f"{p}: {sum(x <= 1 + SCENARIO_TOLERANCE for x in xs)}/{len(xs)} solved scenarios at "
        f"the grid optimum (worst ratio {max(xs):.6f})" for p, xs in sorted(by_planner.items()))
    k, n = sum(equal), len(equal)
    if all(equal) and wilson_half_width(k, n) > 0.15:  # a counterexample decides at any n
        return Judgement(f"{figures}; {plane_text}", insufficient(n, runs_for_interval(k, n),
                                                                  "solved scenarios"))
    return Judgement(f"{figures}; {plane_text}", verdict_of(equal))


__all__ = ["INSUFFICIENT", "PAPER", "judge_claims", "judged"]
