"""The paper's claims, each judged by a stated rule that can come out against it.

Claims name *roles*, not planners: the registry tags each run's planner (``paper``,
``hit-and-leave``, ``certainty-grid``, ``traditional``; see :mod:`baselines.builtin`)
and the records carry the tags, so a renamed or added planner takes part by its tags.
Every rule says which metric it compares (compute time, success, length ratio), and
where a test's samples are too small to reach significance it says so: such an
opponent counts as "not shown", never as a win.
"""

from __future__ import annotations

import math
from collections import defaultdict

from potplan.problem import FailureCode

from .misreadings import misreading_claim, misreads_of
from .realtime import realtime_claim
from .stats import holm, too_small, wilcoxon_paired
from .time_split import time_split_claim
from .verdict import (
    ALPHA,
    CERTAINTY_GRID,
    HIT_AND_LEAVE,
    PAPER,
    TRADITIONAL,
    Claim,
    compute_time,
    fisher_runs,
    fmt,
    median,
    names,
    of,
    planners_with,
    rate,
    tally,
    verdict_of,
)

#: an 8-direction grid path is at most 1/cos(22.5 deg) (about 8.2%) longer than the
#: straight segment it replaces (Nash & Koenig 2013, "Any-angle path planning")
OCTILE_BOUND = 1.0 / math.cos(math.pi / 8)
#: MovingAI prints optimal lengths to 5 significant digits
SCENARIO_TOLERANCE = 1e-5
_STUCK = {FailureCode.THICKER_THAN_SENSOR_RANGE.value, FailureCode.TRAPPED.value,
          FailureCode.OUT_OF_STEPS.value, FailureCode.LOCAL_MINIMUM.value}


def judge_claims(records) -> list:
    """Every claim of the paper the suite tests, in the paper's order.  The misreading
    claim has the ``noisy`` set (a faulty sonar, no bumper) to itself: the others are
    judged on the scenes with a faultless sensor."""
    clean = [r for r in records if misreads_of(r) is None]
    static = [r for r in clean if not r.dynamic]
    return [
        thick_claim(of(clean, sets={"thick"})),
        misreading_claim(records),
        faster_claim(static, CERTAINTY_GRID, "6.3.3", "Without a certainty grid to "
                     "maintain, the planner is faster than histogram-grid (HIMM) planning."),
        realtime_claim(of(clean, dynamic=True)),
        shortest_claim(static),
        faster_claim(static, TRADITIONAL, "7", "The algorithm is faster than the "
                     "traditional algorithms."),
        time_split_claim(of(static, role=PAPER)),
    ]


def _opponents(records, role) -> list[str]:
    mine = set(planners_with(records, PAPER))
    return [o for o in planners_with(records, role) if o not in mine]


# -- 3.1 / 6.3.1 --
def thick_claim(thick) -> Claim:
    """3.1 / 6.3.1 on the ``thick`` set, against *each* hit-and-leave planner.

    The claim holds against planner X when the paper's planner succeeds significantly
    more often than X on the same scenes (Fisher's exact test, Holm over the opponents).
    Supported if it holds against every hit-and-leave planner in the sweep, not
    supported if against none, mixed otherwise; the figures name each, with how many of
    X's failures were "stuck" (thicker than the sensor range, trapped, out of steps).
    """
    text = ("Hit-and-leave planners get stuck on obstacles thicker than the sensor range; "
            "this planner does not.")
    rule = (f"success on `thick`, the paper's planner (role `{PAPER}`) vs each planner of "
            f"role `{HIT_AND_LEAVE}` on the same scenes, Fisher's exact test, Holm; holds "
            "against X if the paper's planner succeeds significantly more; supported if "
            "against all, not supported if against none, else mixed")
    mine = of(thick, role=PAPER)
    opponents = _opponents(thick, HIT_AND_LEAVE)
    if not mine or not opponents:
        return Claim("3.1, 6.3.1", text, rule, "needs runs of the paper's planner and of a "
                     "hit-and-leave planner on the thick set", "not tested")
    tests = [fisher_runs(mine, of(thick, o)) for o in opponents]
    adj = holm([p for p, _ in tests])
    holds, parts = [], []
    thicker = FailureCode.THICKER_THAN_SENSOR_RANGE.value
    for o, (_, small), ph in zip(opponents, tests, adj):
        theirs = of(thick, o)
        stuck = sum(r.reason_code in _STUCK for r in theirs if not r.succeeded)
        ok = not small and ph < ALPHA and rate(mine) > rate(theirs)
        holds.append(ok)
        parts.append(f"{o} {tally(theirs)} ({stuck} stuck, of which "
                     f"{sum(r.reason_code == thicker for r in theirs)} detected as "
                     f"'thicker than the sensor range'): "
                     + (f"sample too small ({small})" if small else
                        f"Holm p = {ph:.3g}, {'holds' if ok else 'does not hold'}"))
    figures = (f"{names(planners_with(mine, PAPER))} solved {tally(mine)}; " + "; ".join(parts)
               + f". Holds against: {names([o for o, h in zip(opponents, holds) if h])}")
    if all(s for _, s in tests):
        return Claim("3.1, 6.3.1", text, rule, figures, "not tested")
    return Claim("3.1, 6.3.1", text, rule, figures, verdict_of(holds))


# -- 6.3.3 and 7: faster --
def _paired_compute(mine, theirs) -> tuple[list[float], list[float]]:
    """Compute times of the runs (scene, run index) both sides solved, paired."""
    def by_run(rs):
        out = {}
        for r in rs:
            t = compute_time(r)
            if r.succeeded and math.isfinite(t):
                out[(r.scene_key or r.scene, r.index)] = t
        return out

    a, b = by_run(mine), by_run(theirs)
    common = sorted(set(a) & set(b))
    return [a[k] for k in common], [b[k] for k in common]


def _on_common_scenes(mine, theirs):
    """Both sides' runs restricted to the scenes both attempted."""
    scenes = {r.scene_key or r.scene for r in mine} & {r.scene_key or r.scene for r in theirs}
    return ([r for r in mine if (r.scene_key or r.scene) in scenes],
            [r for r in theirs if (r.scene_key or r.scene) in scenes])


def faster_claim(records, role, section, text) -> Claim:
    """The paper's planner is faster than each planner playing ``role``.

    Like for like: compute time (``compute_s``: the planner's own deciding; a reactive
    planner's simulated sensing and collision checks are the world's), paired on the runs
    both solved (Wilcoxon signed-rank), and success on the scenes both attempted
    (Fisher); Holm over the opponents per test.  "Faster than X" needs both: compute
    significantly lower *and* success not significantly lower.  Supported if faster
    than every opponent, not supported if than none, else mixed.
    """
    rule = (f"compute time (compute_s) of static runs both solved, paired, Wilcoxon "
            f"signed-rank; success on the scenes both attempted, Fisher; Holm over the "
            f"role `{role}` planners; faster needs lower compute and success not lower")
    mine = of(records, role=PAPER)
    opponents = _opponents(records, role)
    if not mine or not opponents:
        return Claim(section, text, rule, f"needs runs of the paper's planner and of role "
                     f"`{role}`", "not tested")
    rows = []
    for o in opponents:
        a, b = _on_common_scenes(mine, of(records, o))
        x, y = _paired_compute(a, b)
        small_w = too_small("wilcoxon", len(x))
        p_w = math.nan if small_w else wilcoxon_paired(x, y)
        p_f, _ = fisher_runs(a, b)
        rows.append((o, a, b, x, y, p_w, small_w, p_f))
    adj_w, adj_f = holm([r[5] for r in rows]), holm([r[7] for r in rows])
    holds, parts = [], []
    for (o, a, b, x, y, _, small_w, _), pw, pf in zip(rows, adj_w, adj_f):
        ratio = median([yi / xi for xi, yi in zip(x, y) if xi > 0])
        quicker = not small_w and pw < ALPHA and median(x) < median(y)
        worse = math.isfinite(pf) and pf < ALPHA and rate(a) < rate(b)
        holds.append(quicker and not worse)
        parts.append(f"{o}: {len(x)} commonly solved, median compute "
                     f"{fmt(median(x) * 1e3, 1)} vs {fmt(median(y) * 1e3, 1)} ms (theirs/ours "
                     f"{fmt(ratio, 2)}x), "
                     + (f"paired test not run ({small_w})" if small_w else f"Wilcoxon Holm p "
                        f"= {pw:.3g}") + f"; success {tally(a)} vs {tally(b)}"
                     + (f", Fisher Holm p = {pf:.3g}" if math.isfinite(pf) else "")
                     + f": {'faster' if holds[-1] else 'not shown faster'}")
    if all(r[6] for r in rows):
        return Claim(section, text, rule, "; ".join(parts), "not tested")
    return Claim(section, text, rule, "; ".join(parts), verdict_of(holds))


# -- 6.3.5: the shortest path among the available paths --
def shortest_claim(static) -> Claim:
    """6.3.5, "A* finds the shortest path among the available paths", tested where the
    available paths are known independently: on MovingAI scenarios the optimum of the
    8-connected grid graph is the scenario's octile length (``grid_optimum_m``), and the
    paper's planner's certified path must equal it (within the files' 5-digit
    precision).  Supported if every solved run does, not supported if none
    does, mixed otherwise.  The ratio to the continuous optimum (reference ``exact``) is
    reported beside it, with the grid's known bound (:data:`OCTILE_BOUND`): a grid path
    is not the shortest path in the plane, and that is not what the paper claims.
    """
    text = "A* finds the shortest path among the available paths."
    rule = ("the paper's planner's certified length equals the grid graph's optimum "
            f"(MovingAI octile length, within {SCENARIO_TOLERANCE:g} relative) on every "
            "solved scenario: supported if all, not supported if none, else mixed; the "
            "ratio to the continuous optimum is reported, not judged (an 8-direction grid "
            f"path may be up to {100 * (OCTILE_BOUND - 1):.1f}% longer per straight stretch)")
    mine = [r for r in of(static, role=PAPER) if r.succeeded]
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
        return Claim("6.3.5", text, rule, "no solved MovingAI scenario of the paper's planner; "
                     + plane_text, "not tested")
    equal = [x <= 1 + SCENARIO_TOLERANCE for xs in by_planner.values() for x in xs]
    figures = "; ".join(
        f"{p}: {sum(x <= 1 + SCENARIO_TOLERANCE for x in xs)}/{len(xs)} solved scenarios at "
        f"the grid optimum (worst ratio {max(xs):.6f})" for p, xs in sorted(by_planner.items()))
    return Claim("6.3.5", text, rule, f"{figures}; {plane_text}", verdict_of(equal))
