"""The claim rules: each verdict made to come out every way on synthetic runs, the paper's
method as written judged (our extension on the second line), evidence guards, paired
tests and limit-bound refusals."""

from __future__ import annotations

import pytest

from benchmarks.report.analysis import judge_claims
from benchmarks.report.paired import limit_bound
from benchmarks.report.stats import mcnemar_exact, pairs_needed
from potplan.problem import FailureCode

from support import dynamic_run, noisy_runs, rec, runs

PAPER, OURS = "potplan-paper", "potplan"


def verdicts(records) -> dict:
    return {c.section: c for c in judge_claims(records)}


def claim(records, section):
    return verdicts(records)[section]


# -- who is judged --------------------------------------------------------------------------
def test_every_claim_judges_the_paper_method_and_puts_our_extension_beside_it():
    stuck = dict(code=FailureCode.THICKER_THAN_SENSOR_RANGE.value)
    thick = runs(PAPER, "thick", 10, 10) + runs(OURS, "thick", 10, 0) + \
        runs("bug-sensor", "thick", 10, 0, **stuck) + _control("bug-sensor", 4, 4)
    c = claim(thick, "3.1, 6.3.1")
    assert c.verdict == "supported" and PAPER in c.figures and "potplan solved" not in c.figures
    assert c.ours is not None and c.ours.verdict == "not supported" and OURS in c.ours.figures
    # without runs of our extension there is no second line
    assert claim(runs(PAPER, "thick", 10, 10), "3.1, 6.3.1").ours is None


def test_a_variant_of_the_planner_under_test_is_never_its_opponent():
    # potplan-exact (role paper-variant) succeeds everywhere; the best *other* planner is
    # the one the title claim compares with, and it must not be a potplan variant
    clean = [_dyn(PAPER, index=i) for i in range(50)]
    others = [_dyn("dwa", "failed" if i % 2 else "solved", index=i) for i in range(50)]
    variant = [_dyn("potplan-exact", index=i) for i in range(50)]
    c = claim(clean + others + variant, "abstract, 6.2.3")
    assert "not under test dwa" in c.figures and "potplan-exact" not in c.figures
    # succeeding significantly *more* than the best other planner is no failure
    assert "McNemar 25 vs 0" in c.figures and c.verdict == "supported"


# -- 3.1 with its control ---------------------------------------------------------------------
def _control(planner, n, solved):
    out = runs(planner, "thick", n, solved)
    for k, r in enumerate(out):
        r.index = 100 + k
        r.scene_tags = ["thick", "below-range"]
    return out


def test_the_thick_claim_needs_failures_above_the_range_and_a_passed_control_below():
    stuck = dict(code=FailureCode.THICKER_THAN_SENSOR_RANGE.value)
    pp = runs(PAPER, "thick", 10, 10)
    bug = runs("bug-sensor", "thick", 10, 0, **stuck)
    assert claim(pp + bug + _control("bug-sensor", 4, 4), "3.1, 6.3.1").verdict == "supported"
    # the opponent fails below the range too: its failures are not the range's doing
    c = claim(pp + bug + _control("bug-sensor", 4, 1), "3.1, 6.3.1")
    assert c.verdict == "not supported" and "failed the control" in c.figures
    # no member below the range at all: the rule cannot decide
    c = claim(pp + bug, "3.1, 6.3.1")
    assert c.verdict.startswith("insufficient evidence") and "control is missing" in c.figures
    # Bug1 solves thick scenes: the general claim is contradicted against it
    c = claim(pp + bug + _control("bug-sensor", 4, 4) + runs("bug1", "thick", 10, 10)
              + _control("bug1", 4, 4), "3.1, 6.3.1")
    assert c.verdict == "mixed"
    # too few paired runs for McNemar after Holm
    few = runs(PAPER, "thick", 3, 3) + runs("bug-sensor", "thick", 3, 0) + \
        _control("bug-sensor", 2, 2)
    assert claim(few, "3.1, 6.3.1").verdict.startswith("insufficient evidence")
    assert claim([], "3.1, 6.3.1").verdict == "not tested"


# -- 6.3.3 (online, dynamic) and 7 (offline, static) -------------------------------------------
def _drive(planner, index, compute_s, goal_s, solved=True):
    r = _dyn(planner, "solved" if solved else "failed", index=index)
    r.compute_s, r.time_to_goal_s, r.sim_time_s = compute_s, goal_s, 10.0
    return r


def test_the_himm_claim_compares_per_cycle_compute_and_time_to_goal_online():
    pp = [_drive(PAPER, i, 0.01 * (1 + 0.01 * i), 9.0 + 0.01 * i) for i in range(10)]
    slow = [_drive("himm", i, 0.5 * (1 + 0.01 * i), 12.0 + 0.01 * i) for i in range(10)]
    c = claim(pp + slow, "6.3.3")
    assert c.verdict == "supported" and "known static map" in c.setting
    assert "per cycle" in c.figures and "time to goal" in c.figures
    # lower compute but a slower drive: not "faster" (the paper says it moves faster)
    slow_drive = [_drive("himm", i, 0.5, 8.0 - 0.01 * i) for i in range(10)]
    assert claim(pp + slow_drive, "6.3.3").verdict == "not supported"
    # faster on what both solved but solving far less: not faster
    weak = [_drive(PAPER, i, 0.01, 9.0, solved=i < 2) for i in range(10)]
    assert claim(weak + slow, "6.3.3").verdict != "supported"
    few = [_drive(PAPER, i, 0.01, 9.0) for i in range(4)] + \
        [_drive("himm", i, 0.5, 12.0) for i in range(4)]
    assert claim(few, "6.3.3").verdict.startswith("insufficient evidence")
    # static runs are not this setting: no verdict from them
    assert claim(runs(PAPER, "basic", 10, 10) + runs("himm", "basic", 10, 10, time_s=0.5),
                 "6.3.3").verdict == "not tested"


def test_claim_7_compares_offline_planners_on_the_static_map():
    pp = runs(PAPER, "basic", 10, 10, time_s=0.01)
    c = claim(pp + runs("rrt", "basic", 10, 10, time_s=0.5), "7")
    assert c.verdict == "supported" and "offline" in c.setting
    assert claim(pp + runs("rrt", "basic", 10, 10, time_s=0.001), "7").verdict == \
        "not supported"
    mixed = pp + runs("rrt", "basic", 10, 10, time_s=0.5) + \
        runs("prm", "basic", 10, 10, time_s=0.001)
    c = claim(mixed, "7")
    assert c.verdict == "mixed" and "rrt:" in c.figures and "prm:" in c.figures
    # a reactive planner's simulated drive is another setting: not an opponent here
    assert claim(pp + runs("bug2", "basic", 10, 10, time_s=0.5), "7").verdict == "not tested"


# -- the title claim and 6.3.4 ---------------------------------------------------------------
def _dyn(planner, status="solved", collisions=0, p95=0.01, index=0, stopped=0.1):
    return dynamic_run(planner, index, status, collisions, p95, stopped=stopped)


def test_the_title_claim_can_come_out_every_way():
    others = [_dyn("himm-vff", index=i) for i in range(50)]
    clean = [_dyn(PAPER, index=i) for i in range(50)]
    assert claim(clean + others, "abstract, 6.2.3").verdict == "supported"
    # one colliding cycle is a counterexample, at any sample size
    hit = [_dyn(PAPER, collisions=1 if i == 0 else 0, index=i) for i in range(3)]
    assert claim(hit + others, "abstract, 6.2.3").verdict == "not supported"
    # no collision but significantly less success than the best planner not under test
    few = [_dyn(PAPER, "failed" if i < 25 else "solved", index=i) for i in range(50)]
    assert claim(few + others, "abstract, 6.2.3").verdict == "not supported"
    slow = [_dyn(PAPER, p95=0.25, index=i) for i in range(50)]
    assert claim(slow + others, "abstract, 6.2.3").verdict == "mixed"
    # 5 clean drives cannot support it: their success rate is not known to +-15 points
    c = claim(clean[:5] + others, "abstract, 6.2.3")
    assert c.verdict.startswith("insufficient evidence (n = 5; needs about")


def test_the_human_row_is_no_opponent_of_any_claim():
    # the recorded people succeed in every episode, the planners in half: were the human
    # row a planner not under test, the paper's method would be significantly below it
    half = [_dyn(PAPER, "failed" if i % 2 else "solved", index=i) for i in range(50)]
    others = [_dyn("himm-vff", "failed" if i % 2 else "solved", index=i) for i in range(50)]
    people = [_dyn("human", index=i) for i in range(50)]
    assert people[0].kind == "replay"
    with_people = claim(half + others + people, "abstract, 6.2.3")
    assert with_people.verdict == claim(half + others, "abstract, 6.2.3").verdict
    assert "human" not in with_people.figures and "himm-vff" in with_people.figures


def test_never_stops_is_judged_from_the_stopped_fraction_against_edge_detection():
    edge = [_dyn("edge-detect", index=i, stopped=0.3 + 0.001 * i) for i in range(10)]
    still = [_dyn(PAPER, index=i, stopped=0.01 * i) for i in range(10)]
    c = claim(still + edge, "6.3.4")
    assert c.verdict == "supported" and "stood still" in c.figures
    # standing still more than edge detection: contradicted
    more = [_dyn(PAPER, index=i, stopped=0.5 + 0.001 * i) for i in range(10)]
    assert claim(more + edge, "6.3.4").verdict == "not supported"
    c = claim(still[:5] + edge[:5], "6.3.4")
    assert c.verdict.startswith("insufficient evidence")
    assert claim(still, "6.3.4").verdict == "not tested"  # no edge detection ran


# -- 6.3.5 ---------------------------------------------------------------------------------------
def test_the_shortest_path_claim_is_judged_on_the_grid_graph_optimum():
    def grid(ratios):
        out = runs(PAPER, "movingai", len(ratios), len(ratios))
        for r, x in zip(out, ratios):
            r.grid_optimum_m, r.length_m = 10.0, 10.0 * x
        return out

    plane = runs(PAPER, "basic", 6, 6, ratio=1.06)
    for r in plane:
        r.reference_kind = "exact"
    c = claim(grid([1.0, 1.000004] * 10) + plane, "6.3.5")
    assert c.verdict == "supported" and "1.060" in c.figures and "1.082" in c.figures
    assert claim(grid([1.0, 1.02, 1.0]), "6.3.5").verdict == "mixed"  # a counterexample
    assert claim(grid([1.03, 1.02]), "6.3.5").verdict == "not supported"
    # three scenarios at the optimum do not show "every": too few to support
    assert claim(grid([1.0] * 3), "6.3.5").verdict.startswith("insufficient evidence")
    assert claim(plane, "6.3.5").verdict == "not tested"


# -- the time split of Section 7 -------------------------------------------------------------------
def _timed(set_name, split, n=8, planner=PAPER):
    out = []
    for i in range(n):
        r = rec(planner, set_name, index=i)
        r.counters = dict(zip(("grid_s", "wave_s", "search_s", "certify_s"), split))
        out.append(r)
    return out


def test_the_time_split_claim_can_come_out_each_way():
    search_heavy, wave_heavy = (0.1, 0.1, 0.7, 0.1), (0.1, 0.6, 0.2, 0.1)
    verdict = lambda rs: claim(rs, "7 (time split)")  # noqa: E731
    assert verdict(_timed("basic", search_heavy) + _timed("thick", search_heavy)).verdict == \
        "supported"
    assert verdict(_timed("basic", search_heavy) + _timed("thick", wave_heavy)).verdict == \
        "mixed"
    c = verdict(_timed("basic", wave_heavy))
    assert c.verdict == "not supported" and "wave 60%" in c.figures
    assert verdict(_timed("basic", search_heavy, n=4)).verdict.startswith("insufficient")
    # judged on the paper's method: our extension's timings do not decide the first line
    c = verdict(_timed("basic", wave_heavy) + _timed("basic", search_heavy, planner=OURS))
    assert c.verdict == "not supported" and c.ours.verdict == "supported"
    assert verdict([rec(PAPER, "basic")]).verdict == "not tested"


# -- 3.2 -------------------------------------------------------------------------------------------
def _noisy(planner, level, n, collided=0, solved=None, layout="basic-wall"):
    return noisy_runs(planner, level, n, collided, solved, layout,
                      scene_tags=("noisy", "family:noisy"))


def test_the_misreading_claim_can_come_out_each_way():
    verdict = lambda rs: claim(rs, "3.2, 6.3.2").verdict  # noqa: E731
    immune = _noisy(PAPER, 0.0, 12) + _noisy(PAPER, 0.3, 12)
    edge_collides = _noisy("edge-detect", 0.0, 12) + _noisy("edge-detect", 0.3, 12, collided=9)
    assert verdict(immune + edge_collides) == "supported"
    assert verdict(immune + _noisy("edge-detect", 0.0, 12) + _noisy("edge-detect", 0.3, 12)) \
        == "mixed"
    hurt = _noisy(PAPER, 0.0, 12) + _noisy(PAPER, 0.3, 12, collided=1)
    assert verdict(hurt + edge_collides) == "not supported"
    falls = _noisy(PAPER, 0.0, 12) + _noisy(PAPER, 0.3, 12, solved=2)
    assert verdict(falls + edge_collides) == "not supported"
    few = _noisy(PAPER, 0.0, 2) + _noisy(PAPER, 0.3, 2) + _noisy("edge-detect", 0.3, 2,
                                                                 collided=2)
    assert verdict(few).startswith("insufficient evidence")
    assert verdict(edge_collides) == "not tested"


def test_a_collision_the_faultless_control_also_has_is_not_laid_on_misreadings():
    verdict = lambda rs: claim(rs, "3.2, 6.3.2").verdict  # noqa: E731
    edge_collides = _noisy("edge-detect", 0.0, 12) + _noisy("edge-detect", 0.3, 12, collided=9)
    crowded = dict(layout="dynamic-traffic")
    moving = _noisy(PAPER, 0.0, 12) + _noisy(PAPER, 0.3, 12) + \
        _noisy(PAPER, 0.0, 2, collided=2, solved=0, **crowded) + \
        _noisy(PAPER, 0.3, 2, collided=2, solved=0, **crowded)
    assert verdict(moving + edge_collides) == "supported"
    caused = moving + _noisy(PAPER, 0.0, 2, layout="dynamic-one-crosser") + \
        _noisy(PAPER, 0.3, 2, collided=1, layout="dynamic-one-crosser")
    assert verdict(caused + edge_collides) == "not supported"


# -- evidence: limits, guards, paired tests --------------------------------------------------------
def test_a_planner_that_used_over_half_its_limit_is_limit_bound_and_not_judged():
    pp = runs(PAPER, "basic", 10, 10, time_s=0.01)
    rrt = runs("rrt", "basic", 10, 10, time_s=0.3)
    for r in pp + rrt:
        r.time_limit_s = 1.0
    assert not limit_bound(pp) and not limit_bound(rrt)
    rrt[3].time_s = rrt[3].compute_s = 0.7  # one solved run over half of 1 s
    assert limit_bound(rrt)
    c = claim(pp + rrt, "7")
    assert c.verdict == "limit-bound" and "rerun with --time-limit" in c.figures
    # an anytime planner uses its whole limit by design: never limit-bound
    star = runs("rrtstar", "basic", 10, 10, time_s=1.0)
    for r in star:
        r.time_limit_s = 1.0
    assert not limit_bound(star)


def test_mcnemar_uses_the_pairing_that_fisher_throws_away():
    # 8 scenes: A solves all, B fails 7 of them: 7 discordant pairs, all one way
    assert mcnemar_exact(7, 0) < 0.05
    assert mcnemar_exact(4, 3) == pytest.approx(1.0)
    assert pairs_needed(1) == 6 and pairs_needed(3) == 7


def test_one_limit_bound_opponent_leaves_the_claim_undecided():
    # faster than rrt, but rrtconnect's solved runs used over half the limit: it could be
    # faster than the paper's planner on a faster machine, so nothing is decided
    pp = runs(PAPER, "basic", 10, 10, time_s=0.01)
    rrt = runs("rrt", "basic", 10, 10, time_s=0.3)
    rrtc = runs("rrtconnect", "basic", 10, 10, time_s=0.3)
    for r in pp + rrt + rrtc:
        r.time_limit_s = 1.0
    assert claim(pp + rrt + rrtc, "7").verdict == "supported"
    rrtc[0].time_s = 0.8
    c = claim(pp + rrt + rrtc, "7")
    assert c.verdict == "limit-bound" and "rrtconnect is limit-bound" in c.figures


def test_a_set_names_its_limit_bound_planners():
    from benchmarks.report.analysis import SetSection, compare, table_rows
    from benchmarks.report.sections import limit_bound_caution

    rrt = runs("rrt", "basic", 6, 6, time_s=0.3)
    for r in rrt:
        r.time_limit_s = 1.0
    s = SetSection("basic", rrt, table_rows(rrt), compare(rrt), [])
    assert limit_bound_caution(s) is None
    rrt[2].time_s = 0.9
    caution = limit_bound_caution(s)
    assert caution is not None and "rrt (rerun with --time-limit 4)" in caution.text


# -- sub-rules that must each hold on their own (mutants of issue 30) -------------------------
def test_faster_needs_success_not_significantly_lower_too():
    # the paper's planner is faster on the 10 scenes both solve, but fails 10 scenes the
    # opponent solves: 0 vs 10 discordant pairs, significantly less success: not faster
    pp = runs(PAPER, "basic", 20, 10, time_s=0.01)
    rrt = runs("rrt", "basic", 20, 20, time_s=0.5)
    c = claim(pp + rrt, "7")
    assert "Wilcoxon Holm p = 0.00195" in c.figures  # faster on what both solved ...
    assert c.verdict == "not supported"  # ... but it solves far less
    online = [_drive(PAPER, i, 0.01, 9.0, solved=i < 10) for i in range(20)] + \
        [_drive("himm", i, 0.5, 12.0) for i in range(20)]
    assert claim(online, "6.3.3").verdict == "not supported"


def test_the_thick_claim_needs_the_paper_to_succeed_more_not_less():
    # significantly *fewer* successes than bug-sensor above the range must not "hold"
    worse = runs(PAPER, "thick", 10, 0) + runs("bug-sensor", "thick", 10, 10) + \
        _control("bug-sensor", 4, 4)
    c = claim(worse, "3.1, 6.3.1")
    assert "McNemar 0 vs 10 discordant" in c.figures and c.verdict == "not supported"


def test_success_rising_under_misreadings_is_not_a_fall():
    # under misreadings the paper's planner succeeds *more* than on the control (24 of 24
    # vs 2 of 12): a significant difference, in the direction that cannot contradict it
    up = _noisy(PAPER, 0.0, 12, solved=2) + _noisy(PAPER, 0.3, 24)
    edge_collides = _noisy("edge-detect", 0.0, 12) + _noisy("edge-detect", 0.3, 24,
                                                            collided=18)
    assert claim(up + edge_collides, "3.2, 6.3.2").verdict == "supported"


def test_times_are_compared_only_on_the_scenes_both_ran():
    # rrt also ran 10 other scenes, fast; they have no pair and must not count
    pp = runs(PAPER, "basic", 10, 10, time_s=0.01)
    rrt = runs("rrt", "basic", 10, 10, time_s=0.5) + [
        rec("rrt", "basic", time_s=0.0001, index=100 + i) for i in range(10)]
    c = claim(pp + rrt, "7")
    assert "over 10 pairs" in c.figures and c.verdict == "supported"


def test_standing_still_more_than_one_edge_detector_contradicts_never_stops():
    # less than one edge-detection planner, significantly more than another: that one
    # stops less than the paper's planner, so "unlike edge detection" is contradicted
    still = [_dyn(PAPER, index=i, stopped=0.05 + 0.001 * i) for i in range(10)]
    slow_edge = [_dyn("edge-detect", index=i, stopped=0.3 + 0.001 * i) for i in range(10)]
    quick_edge = [_dyn("edge-detect", index=i, stopped=0.001 * i) for i in range(10)]
    for r in quick_edge:
        r.planner = "edge-quick"  # another planner of role edge-detection (a plugin's)
    assert claim(still + slow_edge + quick_edge, "6.3.4").verdict == "not supported"
    assert claim(still + slow_edge, "6.3.4").verdict == "supported"


def test_the_thick_claims_figures_and_refusals_say_exactly_what_was_measured():
    stuck = dict(code=FailureCode.THICKER_THAN_SENSOR_RANGE.value)
    pp = runs(PAPER, "thick", 10, 10)
    bug = runs("bug-sensor", "thick", 10, 2, **stuck)  # 8 failures, each detected
    for r in bug[2:5]:
        r.reason_code = FailureCode.NOT_FOUND.value  # 3 failures that are not "stuck"
    c = claim(pp + bug + _control("bug-sensor", 4, 4), "3.1, 6.3.1")
    assert "potplan-paper solved 10/10 above the range" in c.figures
    assert ("bug-sensor above the range 2/10 (5 stuck, 5 detected as 'thicker than the "
            "sensor range'), control below the range 4/4: McNemar 8 vs 0 discordant") \
        in c.figures
    assert c.verdict == "supported" and c.figures.endswith(", holds")
    few = runs(PAPER, "thick", 3, 3) + runs("bug-sensor", "thick", 3, 0) + \
        _control("bug-sensor", 2, 2)
    assert claim(few, "3.1, 6.3.1").verdict == (
        "insufficient evidence (n = 3; needs about 6 paired runs above the range and a passed "
        "control below it)")
    # a limit-bound subject or opponent: refused, with the limit to rerun with
    for r in pp + bug:
        r.time_limit_s = 1.0
    bug[0].time_s = 0.9
    c = claim(pp + bug + _control("bug-sensor", 4, 4), "3.1, 6.3.1")
    assert c.verdict == "limit-bound"
    assert "bug-sensor is limit-bound (a solved run used over half its time limit): rerun " \
        "with --time-limit 4" in c.figures
    pp[0].time_s = 0.8
    c = claim(pp + bug + _control("bug-sensor", 4, 4), "3.1, 6.3.1")
    assert c.verdict == "limit-bound" and c.figures.startswith("potplan-paper is limit-bound")


def test_the_faster_claims_figures_name_each_opponent_and_test():
    pp = runs(PAPER, "basic", 10, 10, time_s=0.01)
    rrt = runs("rrt", "basic", 10, 10, time_s=0.5)
    c = claim(pp + rrt, "7")
    assert c.figures == ("rrt: median compute 10.5 vs 522.5 ms over 10 pairs (Wilcoxon Holm p "
                         "= 0.00195); success 10/10 vs 10/10 paired (McNemar Holm p = 1): "
                         "faster")
    few = runs(PAPER, "basic", 4, 4) + runs("rrt", "basic", 4, 4, time_s=0.5)
    c = claim(few, "7")
    assert c.verdict == "insufficient evidence (n = 4; needs about 6 paired runs)"
    assert "4 pairs: the smallest p-value Wilcoxon can give is 0.125" in c.figures
