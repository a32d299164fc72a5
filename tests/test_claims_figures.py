"""The dynamic claims' rules (``benchmarks/report/realtime.py``) called directly on
drives built by hand: each verdict and each figure the report prints is worked out
here from the data (the figures are what a reader checks a verdict against, so a wrong
count, median or period in them is a wrong report)."""

from __future__ import annotations

import math

import pytest

from benchmarks.report.realtime import never_stops_rule, realtime_rule

from support import dynamic_run as drive
from support import noisy_runs, rec

PAPER = "potplan-paper"


def mine(n=40, **kw):
    """n clean drives of the paper's method: cycle p95 10 + i ms, arrival 1.0 + 0.1 i."""
    return [drive(PAPER, i, p95=0.01 + 0.001 * i, arrival=1.0 + 0.1 * i, **kw) for i in range(n)]


def himm(n=40, failed=0):
    return [drive("himm-vff", i, "failed" if i < failed else "solved") for i in range(n)]


# -- the title claim ------------------------------------------------------------------------
def test_the_title_claim_prints_what_it_judged():
    j = realtime_rule(mine() + himm(), "paper")
    assert j.verdict == "supported"
    # p95: the largest of 10..49 ms; arrival: the median of 1.0..4.9 = (2.9 + 3.0) / 2
    assert j.figures == (
        "potplan-paper: 0 colliding cycles in 0 of 40 drives, success 100% vs best planner "
        "not under test himm-vff 100%; paired on 40 scenes McNemar 0 vs 0, p = 1; cycle p95 "
        "up to 49.0 ms (period 100 ms); arrival time over the space-time oracle's 2.95 "
        "(median of solved drives)")


def test_colliding_cycles_are_counted_per_cycle_and_per_drive():
    runs = mine()
    runs[3].collisions, runs[5].collisions = 2, 1
    j = realtime_rule(runs + himm(), "paper")
    assert j.verdict == "not supported"
    assert j.figures.startswith("potplan-paper: 3 colliding cycles in 2 of 40 drives,")


def test_the_arrival_median_is_over_solved_drives_only_and_nan_p95_is_skipped():
    runs = mine()
    for r in runs[:2]:  # two failed drives: their arrival ratio is not a figure
        r.status, r.solved, r.certified = type(r.status)("failed"), False, False
        r.arrival_ratio = 100.0
    runs[39].cycle_p95_s = math.nan  # a drive that measured no cycle
    j = realtime_rule(runs + himm(), "paper")
    # solved: i = 2..39, arrival 1.2..4.9 (median (3.0 + 3.1) / 2); p95 up to 48 ms
    assert "arrival time over the space-time oracle's 3.05" in j.figures
    assert "cycle p95 up to 48.0 ms" in j.figures
    assert "success 95% vs" in j.figures


def test_a_cycle_over_the_shortest_period_is_mixed():
    runs = mine(period=0.05)  # p95 up to 49 ms: within a 50 ms period
    assert realtime_rule(runs + himm(), "paper").verdict == "supported"
    runs[0].control_period_s = 0.04  # the shortest period is what a cycle must meet
    j = realtime_rule(runs + himm(), "paper")
    assert j.verdict == "mixed" and "(period 40 ms)" in j.figures
    runs[0].control_period_s = math.nan  # an unmeasured period is skipped
    assert "(period 50 ms)" in realtime_rule(runs + himm(), "paper").figures


def test_the_best_planner_not_under_test_is_the_most_successful_then_by_name():
    j = realtime_rule(mine() + himm(failed=10)
                      + [drive("bug2", i) for i in range(40)], "paper")
    assert "best planner not under test bug2 100%" in j.figures
    tie = realtime_rule(mine() + [drive("apf", i) for i in range(40)]
                        + [drive("dwa", i) for i in range(40)], "paper")
    assert "best planner not under test dwa 100%" in tie.figures
    alone = realtime_rule(mine(), "paper")
    assert "vs no planner not under test ran;" in alone.figures
    assert alone.verdict == "supported"


def test_success_significantly_below_the_best_is_not_supported_and_above_is_not_below():
    worse = mine()
    for r in worse[:20]:
        r.status, r.solved, r.certified = type(r.status)("failed"), False, False
    j = realtime_rule(worse + himm(), "paper")
    assert j.verdict == "not supported" and "McNemar 0 vs 20, p = 1.91e-06" in j.figures
    # the other way round: the paper's method solves 20 scenes himm-vff fails
    better = realtime_rule(mine() + himm(failed=20), "paper")
    assert better.verdict == "supported" and "McNemar 20 vs 0" in better.figures


def test_the_title_claim_is_not_tested_without_drives_and_refused_when_limit_bound():
    assert realtime_rule(himm(), "paper").verdict == "not tested"
    bound = mine()
    for r in bound:
        r.compute_s = r.time_s = 15.0  # three quarters of its 20 s limit
    j = realtime_rule(bound + himm(), "paper")
    assert j.verdict == "limit-bound" and j.figures.startswith("potplan-paper is limit-bound")


def test_too_few_clean_drives_are_insufficient_evidence():
    j = realtime_rule(mine(5) + himm(), "paper")
    assert j.verdict.startswith("insufficient evidence (n = 5; needs about")


# -- 6.3.4: never stops ---------------------------------------------------------------------
def edges(name="edge-detect", n=10, base=0.3, tags=None):
    return [drive(name, i, stopped=base + 0.001 * i, tags=tags) for i in range(n)]


def still(n=10, base=0.0, step=0.01):
    return [drive(PAPER, i, stopped=base + step * i) for i in range(n)]


def test_never_stops_prints_what_it_judged():
    j = never_stops_rule(still() + edges(), "paper")
    assert j.verdict == "supported"
    # medians 0.045 and 0.3045; all 10 pairs one way: two-sided exact p = 2 / 2**10
    assert j.figures == (
        "potplan-paper stood still 4% of the time (median; max 9%) in 10 dynamic drives; "
        "edge-detect stood still 30% (median) over 10 paired drives, Wilcoxon Holm p = "
        "0.00195")


def test_static_edge_detection_drives_are_reported_beside_it():
    static = [drive("edge-detect", i, stopped=0.2) for i in range(4)]
    for r in static:
        r.dynamic = False
    j = never_stops_rule(still() + edges() + static, "paper")
    assert j.figures.endswith(
        "; on static scenes edge detection stood still 20% (median of 4 drives) and the "
        "paper's planner drives its offline path without stopping")
    assert j.verdict == "supported"


def test_holm_adjusts_over_every_edge_detection_planner():
    tagged = sorted(edges()[0].tags)
    other = edges("edge-b", tags=tagged)
    j = never_stops_rule(still() + edges() + other, "paper")
    assert j.verdict == "supported"
    assert j.figures.count("Wilcoxon Holm p = 0.00391") == 2  # 2 x 0.00195, both


def test_never_stops_is_mixed_when_only_some_edge_detectors_stand_still_more():
    tagged = sorted(edges()[0].tags)
    # edge-b stands still about as much as the paper's method: no significant difference
    alike = [drive("edge-b", i, stopped=0.01 * i + (0.001 if i % 2 else -0.001), tags=tagged)
             for i in range(10)]
    j = never_stops_rule(still() + edges() + alike, "paper")
    assert j.verdict == "mixed", j.figures


def test_never_stops_is_not_supported_when_it_stands_still_more_than_any():
    tagged = sorted(edges()[0].tags)
    calm = edges("edge-b", base=0.0, tags=tagged)  # 0..0.9%: less than the paper's 0..9%
    j = never_stops_rule(still(base=0.001) + edges() + calm, "paper")
    assert j.verdict == "not supported"


def test_never_stops_needs_both_sides_and_enough_pairs():
    assert never_stops_rule(still(), "paper").verdict == "not tested"
    assert never_stops_rule(edges(), "paper").verdict == "not tested"
    j = never_stops_rule(still(4) + edges(n=4), "paper")
    assert j.verdict.startswith("insufficient evidence (n = 4; needs about")


# -- 3.2, 6.3.2: misreadings ----------------------------------------------------------------
noisy = noisy_runs


IMMUNE = noisy(PAPER, 0.0, 12) + noisy(PAPER, 0.3, 12)
EDGE_HIT = noisy("edge-detect", 0.0, 12) + noisy("edge-detect", 0.3, 12, collided=9)


def test_the_misreading_claim_prints_what_it_judged():
    from benchmarks.report.misreadings import misreading_rule

    j = misreading_rule(IMMUNE + EDGE_HIT, "paper")
    assert j.verdict == "supported"
    assert j.figures == (
        "potplan-paper: 0 collisions caused by misreadings in 12 runs under misreadings "
        "(static 0/12; 0 colliding, 0 of 12 faultless); success 12/12 under misreadings vs "
        "12/12 faultless (Fisher p = 1.000); it plans on the map in a static scene and reads "
        "no sonar there; edge-detect: 9 collisions caused by misreadings in 12 runs under "
        "misreadings (static 9/12; 9 colliding, 0 of 12 faultless), Holm p = 0.000, more")


def test_misreading_figures_split_static_and_dynamic_and_skip_fouled_layouts():
    from benchmarks.report.misreadings import misreading_rule

    # the edge detector collides on a crowded layout also without misreadings: those
    # collisions are the crowd's, not the sonar's; on the wall layout they are the sonar's
    crowd = (noisy("edge-detect", 0.0, 6, collided=2, layout="crowd", dynamic=True)
             + noisy("edge-detect", 0.3, 6, collided=5, layout="crowd", dynamic=True))
    wall = noisy("edge-detect", 0.0, 6) + noisy("edge-detect", 0.3, 6, collided=6)
    ours = (noisy(PAPER, 0.0, 6) + noisy(PAPER, 0.3, 6)
            + noisy(PAPER, 0.0, 6, layout="crowd", dynamic=True)
            + noisy(PAPER, 0.3, 6, layout="crowd", dynamic=True))
    j = misreading_rule(ours + crowd + wall, "paper")
    assert "in 12 runs under misreadings (static 0/6, dynamic 0/6; 0 colliding, 0 of 12" in \
        j.figures
    assert ("edge-detect: 6 collisions caused by misreadings in 12 runs under misreadings "
            "(static 6/6, dynamic 0/6; 11 colliding, 2 of 12 faultless)") in j.figures
    assert j.verdict == "supported"


def test_misreadings_causing_one_collision_of_the_subject_is_not_supported():
    from benchmarks.report.misreadings import misreading_rule

    hurt = noisy(PAPER, 0.0, 12) + noisy(PAPER, 0.3, 12, collided=1)
    j = misreading_rule(hurt + EDGE_HIT, "paper")
    assert j.verdict == "not supported"
    assert j.figures.startswith("potplan-paper: 1 collisions caused by misreadings in 12")
    # the same collision on a layout whose faultless run collides too is not laid on them
    fouled = noisy(PAPER, 0.0, 12, collided=1) + noisy(PAPER, 0.3, 12, collided=1)
    assert misreading_rule(fouled + EDGE_HIT, "paper").figures.startswith(
        "potplan-paper: 0 collisions caused by misreadings")


def test_success_falling_under_misreadings_is_not_supported_only_when_it_falls():
    from benchmarks.report.misreadings import misreading_rule

    falls = noisy(PAPER, 0.0, 12) + noisy(PAPER, 0.3, 12, solved=2)
    assert misreading_rule(falls + EDGE_HIT, "paper").verdict == "not supported"
    # success higher under misreadings than on the control: nothing fell
    rises = noisy(PAPER, 0.0, 12, solved=2) + noisy(PAPER, 0.3, 12)
    assert misreading_rule(rises + EDGE_HIT, "paper").verdict == "supported"
    slight = noisy(PAPER, 0.0, 12) + noisy(PAPER, 0.3, 12, solved=10)  # not significant
    assert misreading_rule(slight + EDGE_HIT, "paper").verdict == "supported"


def test_misreading_contrast_without_edge_detection_or_with_too_few_runs():
    from benchmarks.report.misreadings import _needed, misreading_rule

    alone = misreading_rule(IMMUNE, "paper")
    assert alone.verdict == "mixed"
    assert alone.figures.endswith("; no planner of role `edge-detection` ran on the noisy set")
    few = noisy(PAPER, 0.0, 2) + noisy(PAPER, 0.3, 2) + noisy("edge-detect", 0.3, 2, collided=2)
    j = misreading_rule(few, "paper")
    assert j.verdict == "insufficient evidence (n = 2; needs about 4 runs under misreadings each)"
    assert "edge-detect: 2 collisions caused by misreadings in 2 runs" in j.figures
    # the most extreme 2x2 table reaches 0.05 with 4 runs a side (p = 0.029), after Holm
    # over 2 planners with 5 (2 x 0.0079), over 3 with 5 (3 x 0.0079)
    assert (_needed(0), _needed(1), _needed(2), _needed(3)) == (4, 4, 5, 5)
    assert misreading_rule(EDGE_HIT, "paper").verdict == "not tested"


def test_misreading_contrast_over_several_edge_detectors_is_mixed_when_one_is_not_shown():
    from benchmarks.report.misreadings import misreading_rule

    tags = sorted(EDGE_HIT[0].tags)
    calm = noisy("edge-b", 0.0, 12, tags=tags) + noisy("edge-b", 0.3, 12, tags=tags)
    j = misreading_rule(IMMUNE + EDGE_HIT + calm, "paper")
    assert j.verdict == "mixed"
    # sorted by name; Holm doubles the smaller p (edge-detect's 0.0003 -> 0.001)
    assert ("; edge-b: 0 collisions caused by misreadings in 12 runs under misreadings "
            "(static 0/12; 0 colliding, 0 of 12 faultless), Holm p = 1.000, not shown; "
            "edge-detect: 9 collisions") in j.figures
    assert j.figures.endswith("Holm p = 0.001, more")


def test_misread_shares_and_layouts_are_read_from_the_scene_tags():
    from benchmarks.report.misreadings import layout_of, misreads_of, split

    r = rec(PAPER, "noisy")
    r.scene_tags = ["noisy", "misreads:0.25", "layout:a"]
    assert misreads_of(r) == 0.25 and layout_of(r) == "a"
    r.scene_tags = ["misreads:lots", "layouts:b"]
    assert misreads_of(r) is None and layout_of(r) == r.scene
    r.scene_tags = []
    assert misreads_of(r) is None
    assert split([], lambda r: True) == "no runs"


# -- Section 7: the time split --------------------------------------------------------------
def timed(set_name, n, search_share, planner=PAPER, total=0.1, solved=None, index0=0):
    """n solved runs whose A* search took ``search_share`` of a ``total`` s solve, the
    rest split evenly over growth/fill, wave and certification."""
    out = []
    for i in range(n):
        status = "solved" if solved is None or i < solved else "failed"
        r = rec(planner, set_name, status, index=index0 + i)
        rest = total * (1 - search_share) / 3
        r.counters = {"grid_s": rest, "wave_s": rest, "search_s": total * search_share,
                      "certify_s": rest}
        out.append(r)
    return out


def test_the_time_split_prints_the_summed_shares_per_set():
    from benchmarks.report.time_split import time_split_rule

    j = time_split_rule(timed("basic", 8, 0.7) + timed("thick", 8, 0.61), "paper")
    assert j.verdict == "supported"
    # 8 of 8 above half: two-sided sign test p = 2 / 2**8
    assert j.figures == (
        "basic: growth and fill 10%, wave 10%, A* search 70%, certification 10%; A* over "
        "half in 8 of 8 runs (sign test p = 0.00781); thick: growth and fill 13%, wave 13%, "
        "A* search 61%, certification 13%; A* over half in 8 of 8 runs (sign test p = "
        "0.00781)")


def test_our_extensions_search_stage_is_not_called_a_star():
    """potplan (our extension) reads its path off the exact potentials and runs A* only
    to repair a path: its figures name the stage "search", the paper's "A* search"."""
    from benchmarks.report.time_split import time_split_rule

    ours = time_split_rule(timed("basic", 8, 0.7, planner="potplan"), "ours")
    assert ours.verdict == "supported" and "A*" not in ours.figures
    assert "wave 10%, search 70%" in ours.figures and "search over half in 8 of 8" in ours.figures


def test_the_time_split_can_come_out_every_way():
    from benchmarks.report.time_split import time_split_rule

    assert time_split_rule(timed("basic", 8, 0.3), "paper").verdict == "not supported"
    mixed = time_split_rule(timed("basic", 8, 0.7) + timed("thick", 8, 0.3), "paper")
    assert mixed.verdict == "mixed"
    # 5 above, 3 below: not significant in that set, so not "above" there
    split = timed("basic", 5, 0.7) + timed("basic", 3, 0.3, index0=5)
    j = time_split_rule(split, "paper")
    assert j.verdict == "not supported" and "A* over half in 5 of 8 runs" in j.figures
    assert "sign test p = 0.727" in j.figures
    # exactly half is not over half
    assert "A* over half in 0 of 8" in time_split_rule(timed("basic", 8, 0.5), "paper").figures


def test_the_time_split_counts_only_solved_runs_with_every_timing():
    from benchmarks.report.time_split import time_split_rule

    runs = timed("basic", 10, 0.7, solved=8)
    del runs[7].counters["certify_s"]  # a run without every stage's timing
    j = time_split_rule(runs, "paper")
    assert "A* over half in 7 of 7 runs" in j.figures and j.verdict == "supported"
    assert time_split_rule(timed("basic", 4, 0.7, solved=0), "paper").verdict == "not tested"
    assert time_split_rule(timed("basic", 4, 0.7, planner="bug2"), "paper").verdict == \
        "not tested"


def test_sets_too_small_for_the_sign_test_are_named_and_skipped():
    from benchmarks.report.time_split import time_split_rule

    j = time_split_rule(timed("basic", 3, 0.7) + timed("thick", 8, 0.7), "paper")
    assert j.verdict == "supported"
    assert j.figures.endswith("; 1 set(s) too small to decide")
    assert "A* over half in 3 of 3 runs (" in j.figures and "basic:" in j.figures
    only_small = time_split_rule(timed("basic", 3, 0.7), "paper")
    assert only_small.verdict == "insufficient evidence (n = 3; needs about 6 solved runs a set)"


# -- pairing and limits (benchmarks/report/paired.py) ---------------------------------------
def limited(planner="potplan-paper", compute=0.1, time_s=None, limit=1.0, sim=0.0,
            status="solved", index=0, tags=None):
    r = rec(planner, "basic", status, index=index)
    r.compute_s, r.time_s = compute, compute if time_s is None else time_s
    r.time_limit_s, r.sim_limit_s = limit, sim
    if tags is not None:
        r.tags = tags
    return r


def test_runs_pair_by_scene_key_then_scene_path():
    from benchmarks.report.paired import paired, run_key

    a = limited(index=0)
    a.scene_key = "basic/wall.yaml"
    b = limited("bug2", index=0)
    b.scene_key = ""
    assert run_key(a) == ("basic/wall.yaml", 0) and run_key(b) == (b.scene, 0)
    c = limited("bug2", index=0)
    c.scene_key = "basic/wall.yaml"
    assert paired([a], [b]) == [] and paired([a], [c, b]) == [(a, c)]


def test_paired_tests_give_no_p_value_where_they_cannot_reach_significance():
    import math as m

    from benchmarks.report.paired import mcnemar_runs, wilcoxon_runs

    pairs = [(limited(index=i), limited("bug2", index=i, status="failed")) for i in range(2)]
    p, only_a, only_b, why = mcnemar_runs(pairs)
    assert m.isnan(p) and (only_a, only_b) == (2, 0) and why
    xs, ys, p, why = wilcoxon_runs(pairs, lambda r: r.compute_s)
    assert m.isnan(p) and why and xs == [0.1, 0.1]


def test_used_share_is_the_larger_of_compute_over_its_limit_and_wall_over_the_wall_limit():
    from benchmarks.report.paired import used_share

    assert used_share(limited(compute=0.4, limit=0.5)) == pytest.approx(0.8)
    # a drive: compute 1 s of a 3 s compute budget, wall 9 s of a 30 s simulation budget
    assert used_share(limited(compute=1.0, time_s=9.0, limit=3.0, sim=30.0)) == \
        pytest.approx(1 / 3)
    assert used_share(limited(compute=1.0, time_s=9.0, limit=3.0, sim=None)) == \
        pytest.approx(3.0)
    assert used_share(limited(compute=math.nan, time_s=0.3, limit=0.5)) == pytest.approx(0.6)
    assert used_share(limited(compute=0.3, time_s=math.nan, limit=0.5)) == pytest.approx(0.6)
    assert used_share(limited(compute=0.3, time_s=0.3, limit=0.0)) == 0.0  # no limit given


def test_limit_bound_is_over_half_a_limit_by_a_solved_non_anytime_run():
    from benchmarks.report.paired import limit_bound

    assert not limit_bound([limited(compute=0.5)])  # exactly half: not over
    assert limit_bound([limited(compute=0.51)])
    assert not limit_bound([limited(compute=0.9, status="failed")])
    assert not limit_bound([limited("rrtstar", compute=0.9, tags=["anytime"])])


def test_the_suggested_limit_gives_four_times_the_worst_solved_compute():
    from benchmarks.report.paired import refusal, subject_refusal, suggested_limit

    assert suggested_limit([]) == 1.0
    assert suggested_limit([limited(compute=0.1)]) == 1.0  # never below 1 s
    assert suggested_limit([limited(compute=2.2), limited(compute=9.0, status="failed")]) == 9
    bound = [limited(compute=0.6), limited("bug2", compute=0.7)]
    assert subject_refusal(bound) == (
        "bug2, potplan-paper is limit-bound (a solved run used over half its time limit): "
        "rerun with --time-limit 3")
    assert subject_refusal([limited(compute=0.1)]) is None
    assert refusal("-", []).startswith("- is limit-bound")


# -- what each dynamic rule says when it cannot judge, and its boundaries --------------
def test_the_dynamic_rules_say_what_they_need():
    j = realtime_rule(himm(), "paper")
    assert (j.figures, j.verdict) == ("needs runs of the subject on dynamic scenes",
                                      "not tested")
    j = never_stops_rule(still(), "paper")
    assert (j.figures, j.verdict) == (
        "needs dynamic runs of the subject and of an edge-detection planner", "not tested")


def test_a_cycle_p95_equal_to_the_period_is_in_time_and_printed_in_ms():
    runs = mine(period=0.5)
    for r in runs:
        r.cycle_p95_s = 0.5
    j = realtime_rule(runs + himm(), "paper")
    assert j.verdict == "supported"
    assert "cycle p95 up to 500.0 ms (period 500 ms)" in j.figures


def test_too_few_pairs_are_named_instead_of_a_p_value():
    j = realtime_rule(mine(5) + himm(), "paper")
    # 5 discordant pairs at most: 2 / 2**5 = 0.0625 is McNemar's smallest p
    assert "paired on 5 scenes 5 pairs: the smallest p-value McNemar can give is 0.0625, " \
        "above 0.05; cycle p95" in j.figures and "McNemar 0 vs 0" not in j.figures
    j = never_stops_rule(still(4) + edges(n=4), "paper")
    assert j.verdict == "insufficient evidence (n = 4; needs about 6 paired drives)"
    assert j.figures.endswith("over 4 paired drives, 4 pairs: the smallest p-value Wilcoxon "
                              "can give is 0.125, above 0.05")  # 2 / 2**4


def test_never_stops_is_not_supported_when_it_stands_still_no_less_than_edge_detection():
    alike = [drive("edge-detect", i, stopped=0.01 * i + (0.001 if i % 2 else -0.001))
             for i in range(10)]
    assert never_stops_rule(still() + alike, "paper").verdict == "not supported"


def test_never_stops_reads_dynamic_drives_only_and_joins_every_edge_detector():
    static_mine = [drive(PAPER, 20 + i, stopped=0.9) for i in range(5)]
    for r in static_mine:
        r.dynamic = False
    tagged = sorted(edges()[0].tags)
    j = never_stops_rule(still() + static_mine + edges() + edges("edge-b", tags=tagged),
                         "paper")
    assert j.figures.startswith("potplan-paper stood still 4% of the time (median; max 9%) "
                                "in 10 dynamic drives; edge-b stood still 30%")
    assert "0.00391; edge-detect stood still 30%" in j.figures
    unmeasured = still()
    for r in unmeasured:
        r.stopped_fraction = math.nan
    j = never_stops_rule(unmeasured + edges(), "paper")
    assert j.figures.startswith("potplan-paper stood still - of the time (median; max -)")


# -- the verdict module's helpers, figure by figure --------------------------------------------
def test_the_runs_a_rate_needs_are_the_first_count_whose_wilson_interval_fits():
    from benchmarks.report.verdict import interval_guard, runs_for_interval

    # Wilson's 95% half width at p = 0.5 first falls to 0.15 at 39 runs (0.1497; 0.1515
    # at 38), at p = 0.9 at 15; a count that already fits is kept; the search grows by
    # 10% a step (at least one run) and stops past 100,000
    assert runs_for_interval(0, 0) == 39 and runs_for_interval(5, 10) == 39
    assert runs_for_interval(9, 10) == 15
    assert runs_for_interval(10, 10) == 10 and runs_for_interval(50, 100) == 100
    assert runs_for_interval(3, 4) == 33  # 30 -> 33: past 29, the least count that fits
    assert runs_for_interval(5, 10, half=0.05) == 414
    assert runs_for_interval(1, 2, half=1e-4) == 103258
    nine = [rec("a", "basic", index=i) for i in range(9)] + [rec("a", "basic", "failed", index=9)]
    assert interval_guard(nine) == "insufficient evidence (n = 10; needs about 15 runs)"
    assert interval_guard([]) == "insufficient evidence (n = 0; needs about 39 runs)"
    assert interval_guard([rec("a", "basic", index=i) for i in range(15)]) is None  # 15/15 fits


def test_the_verdict_helpers_say_what_they_show():
    from benchmarks.report.verdict import fmt, median, names, opponents_of, rate

    assert fmt(1 / 3) == "0.333" and fmt(1 / 3, pct=True) == "33%" and fmt(math.nan) == "-"
    assert fmt(None) == "-"
    assert median([3.0, None, math.nan, 1.0, 2.0]) == 2.0 and math.isnan(median([None]))
    assert names(["a", "b"]) == "a, b" and names([]) == "-"
    assert math.isnan(rate([]))
    assert rate([rec("a", "basic"), rec("a", "basic", "failed", index=1)]) == 0.5
    rrt, bug, ours = rec("rrt", "basic"), rec("bug2", "basic"), rec("potplan-exact", "basic")
    rrt.tags, bug.tags, ours.tags = ["traditional"], ["hit-and-leave"], ["traditional",
                                                                        "paper-variant"]
    assert opponents_of([rrt, bug, ours], "traditional") == ["rrt"]
