"""The report's reading aids: glossaries, per-scene tables, cautions where a sample is
too small for the test shown, and where the data files are (and how to open them in
Planner Arena).  Each returns blocks of :mod:`benchmarks.report.blocks`."""

from __future__ import annotations

import math
from collections import defaultdict

from .analysis import holm_reach, scene_label
from .blocks import Links, Table, Text, Warning
from .verdict import ALPHA, compute_time, median

#: the set table's columns, in order, with what each means
SET_COLUMNS = [
    ("planner", "the registered planner (see the planner glossary)"),
    ("runs", "its runs in the set: scenes times repeats"),
    ("success", "share of runs whose path is certified: every segment passes the exact swept "
                "check of the inflated robot against the obstacles; among moving obstacles, "
                "the robot reached the goal and no driven step collided"),
    ("success 95% CI", "Wilson score interval of the success rate"),
    ("certified of claimed", "of the runs where the planner claimed a solution, the share "
                             "that certified; below 100% it returned colliding paths"),
    ("compute s (median, solved)", "the planner's own deciding over solved runs: OMPL's "
                                   "solve, or a reactive planner's controller calls without "
                                   "the simulator's sensing and collision checks"),
    ("compute IQR s", "interquartile range of that compute time"),
    ("time to goal s (median, solved)", "compute, then driving the path at 1 m/s; among "
                                        "moving obstacles the drive's simulated time"),
    ("length ratio (median)", "certified length over the scene's reference length (1 is "
                              "optimal; the reference kind is in runs.csv)"),
    ("runs with a ratio", "solved runs whose scene has a reference: the ratio's n"),
    ("min clearance m (median)", "closest approach of the robot to an obstacle on the path"),
    ("time to failure s (median)", "wall time of the failed runs: how long a failure takes"),
    ("failed runs", "how many runs failed (the time to failure's n)"),
]


def set_table(s) -> Table:
    """A set's table: one row per planner, columns as :data:`SET_COLUMNS`."""
    from .verdict import fmt

    rows = []
    for r in s.rows:
        ci = f"{fmt(r.success_ci[0], pct=True)}-{fmt(r.success_ci[1], pct=True)}"
        rows.append([r.planner, r.runs, fmt(r.success, pct=True), ci,
                     fmt(r.certified_rate, pct=True), fmt(r.median_time, 4),
                     fmt(r.iqr_time, 4), fmt(r.median_goal, 2), fmt(r.median_ratio), r.n_ratio,
                     fmt(r.median_clearance), fmt(r.median_failure, 3), r.n_failure])
    return Table([c for c, _ in SET_COLUMNS], rows, wide=True)


def limit_bound_caution(s) -> Warning | None:
    """A caution naming the planners of a set that are limit-bound there (a solved run
    used over half of a limit: :func:`benchmarks.report.paired.limit_bound`), with the
    limit to rerun with; None when there is none."""
    from .paired import limit_bound, suggested_limit

    bound = []
    for p in s.order:
        runs = [r for r in s.records if r.planner == p]
        if limit_bound(runs):
            bound.append(f"{p} (rerun with --time-limit {suggested_limit(runs):g})")
    if not bound:
        return None
    return Warning("limit-bound here: " + ", ".join(bound) + ": a solved run used over half "
                   "of its time limit, so on a slower or busier machine some of its successes "
                   "would be timeouts; the claims do not decide on it.")


def glossary(records, order: list[str]) -> list:
    """The planners of the report (one line each, from the registry) and the columns."""
    from baselines import registry

    info = {}
    for r in records:
        info.setdefault(r.planner, r)
    rows = []
    for p in order:
        r = info[p]
        try:
            spec = registry.get(p)
            what, limit = spec.description, spec.limitation or "-"
        except registry.RegistryError:
            what, limit = "not registered in this process (a plugin's planner)", "-"
        rows.append([p, r.kind or "-", ", ".join(sorted(r.tags)) or "-", what, limit])
    return [Text("Each planner as registered (baselines/builtin.py); kind says how it "
                 "plans (grid: offline on an occupancy grid; sampling: OMPL; reactive: "
                 "drives with a range sensor; local: a local planner on the known map), "
                 "roles are the tags the claim rules select by."),
            Table(["planner", "kind", "roles", "what it is", "known limitation"], rows,
                  left={1, 2, 3, 4}),
            Text("Columns of the scene-set tables:"),
            Table(["column", "meaning"], [list(c) for c in SET_COLUMNS], left={1})]


def per_scene_table(records, order: list[str]) -> Table:
    """Scenes by planners: solved of runs and, if any solved, the median compute time."""
    cells: dict[tuple[str, str], list] = defaultdict(list)
    scenes: list[str] = []
    for r in records:
        name = scene_label(r.scene)
        if name not in scenes:
            scenes.append(name)
        cells[(name, r.planner)].append(r)
    rows = []
    for name in sorted(scenes):
        row = [name]
        for p in order:
            rs = cells.get((name, p), [])
            ok = [compute_time(r) for r in rs if r.succeeded]
            t = median(ok)
            row.append("-" if not rs else f"{len(ok)}/{len(rs)}" +
                       (f" ({t:.2g} s)" if math.isfinite(t) else ""))
        rows.append(row)
    return Table(["scene", *order], rows, wide=True)


def pairwise_caution(s) -> Warning | None:
    """A caution when a metric's pairwise tests cannot come out significant: too few
    runs for a single test, or for Holm's correction over that many pairs."""
    parts = []
    for metric, tests, reach, (lo, hi) in holm_reach(s.comparisons):
        n = f"n = {lo}" if lo == hi else f"n = {lo} to {hi}"
        if tests == 0:
            parts.append(f"{metric}: {n} runs per planner is too few for any single test")
        elif reach >= ALPHA:
            parts.append(f"{metric}: with {n} runs and {tests} comparisons the smallest "
                         f"Holm-corrected p any data could give is {reach:.2g}")
    if not parts:
        return None
    return Warning("no pairwise difference can be significant at p < 0.05 here (" +
                   "; ".join(parts) + "). A 'no significant difference' below says nothing "
                   "about the planners; rerun with more runs (--preset full, or --runs N).")


def small_sample_caution(rows: list, what: str) -> Warning | None:
    """A caution for a table whose verdict column says 'sample too small' in some rows."""
    small = sum("too small" in str(r) for r in rows)
    if not small:
        return None
    return Warning(f"in {small} of {len(rows)} {what} the sample is too small for the test "
                   "shown; there the rule cannot tell the planners apart.")


#: the files of a results folder a reader may want, with what each is
DATA_FILES = [
    ("runs.jsonl", "every run's full record, one JSON object per line (the store)"),
    ("runs.jsonl.gz", "every run's full record, gzip-compressed (benchmark report reads it)"),
    ("runs.csv", "one row per run, for spreadsheets and pandas"),
    ("runs.parquet", "the same as a typed Parquet table"),
    ("meta.json", "the sweep's provenance: command, versions, machine, limits, seed"),
    ("ompl", "OMPL benchmark logs, one per scene (ompl_benchmark_statistics reads them)"),
    ("report.md", "this report as Markdown"),
]


def data_section(files: list[tuple[str, str]]) -> list:
    """Links to the data files that exist (``files``: (name, relative address)) and how
    to open the results in Planner Arena."""
    what = dict(DATA_FILES)
    out = [Links([(name, href, what.get(name, "")) for name, href in files])] if files else \
        [Text("The data files were not found next to this report.")]
    return out + [Text(
        "To open these results in Planner Arena (OMPL's benchmark viewer): "
        "pip install 'potplan[arena]', then `benchmark arena DIR` (DIR: the folder of this "
        "report) builds DIR/arena.db from the OMPL logs with OMPL's ompl_benchmark_statistics "
        "and serves Planner Arena on http://127.0.0.1:8888/ (--port P for another port, "
        "--db-only to write the database only). By hand: `ompl_benchmark_statistics "
        "DIR/ompl/*.log -d arena.db`, then open arena.db under Planner Arena's \"Change "
        "database\". In that database 'solved' is certified success as here (the planner's "
        "own claim is 'claimed solution'), the members of a scene family are one problem "
        "with their parameters as problem parameters, and RRT* and BIT* have progress data "
        "(best cost over time).")]


def generalisation(records) -> list:
    """For each planner trained on scenes (its config's ``training_scenes``): success on
    those scenes and on every other scene, apart (an evolved controller's results on
    its own training scenes say little about other scenes)."""
    from .stats import wilson
    from .verdict import fmt

    rows = []
    for p in sorted({r.planner for r in records if r.config.get("training_scenes")}):
        rs = [r for r in records if r.planner == p]
        train = set(rs[0].config["training_scenes"])
        for label, part in (("training scenes", [r for r in rs if r.scene_key in train]),
                            ("held-out scenes", [r for r in rs if r.scene_key not in train])):
            ok = sum(r.succeeded for r in part)
            lo, hi = wilson(ok, len(part))
            rows.append([p, label, len({r.scene for r in part}), len(part),
                         fmt(ok / len(part), pct=True) if part else "-",
                         f"{fmt(lo, pct=True)}-{fmt(hi, pct=True)}" if part else "-"])
    if not rows:
        return []
    return [Text("Planners evolved on training scenes, their success on those scenes and on "
                 "all others (held out of their training) apart."),
            Table(["planner", "scenes", "n scenes", "runs", "success", "95% CI"], rows,
                  left={1})]


#: what each perception model named in a record means, for the reader
PERCEPTION_WORDS = {"sensor": "their polygons while within sensor range and in sight",
                    "oracle": "every polygon with its velocity",
                    "sonar": "the echoes of the scene's sonar ring, misreadings included",
                    "range-sensor": "their own range readings"}


def perception_line(records) -> Text | None:
    """How the planners of a set's dynamic runs perceived the moving obstacles (the
    perception model each record names), or None without dynamic runs."""
    by_model = defaultdict(set)
    for r in records:
        if r.dynamic and r.perception:
            by_model[r.perception].add(r.planner)
    if not by_model:
        return None
    parts = [f"{', '.join(sorted(ps))}: {m} ({PERCEPTION_WORDS.get(m, 'as named')})"
             for m, ps in sorted(by_model.items())]
    return Text("Moving obstacles were perceived as: " + "; ".join(parts) + ".")
