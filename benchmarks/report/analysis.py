"""The report's analysis: tables, pairwise tests and the paper's claims, as data.

:func:`analyse` turns a sweep's records and provenance into a :class:`ReportModel`;
:mod:`benchmarks.report.figures` draws it and :mod:`benchmarks.report.render` writes
the same model as HTML and as Markdown.  Nothing here draws or formats a page.

Rules, stated once and used everywhere:

- Planners in a table are sorted by success rate (descending), then median compute time
  of solved runs (ascending).  Times, stated by name: ``compute_s`` (the planner's own
  deciding; a reactive planner's simulated sensing and collision checks excluded),
  ``time_to_goal_s`` (compute, then drive the path at the robot's speed) over solved
  runs, and the wall time of failed runs (time to failure) separately, never mixed.
- Pairwise comparisons per scene set, on runs paired by scene and run index: Wilcoxon's
  signed-rank test on compute times and on length ratios (runs both solved), McNemar's
  exact test on success; p-values Holm-corrected over all pairs of the set for each
  metric; a difference is reported only when the corrected p < 0.05, otherwise "no
  significant difference"; the report lists only the pairs whose test could reach it.
- The paper's claims are judged by :func:`benchmarks.report.claims.judge_claims` from
  the same data, by roles (registry tags), each by a rule that can fail.
"""

from __future__ import annotations

import math
from collections import defaultdict
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..harness.folder import plugins_of, read_meta
from ..harness.records import RunRecord
from ..harness.store import ResultStore, collector_paused, runs_path
from .claims import judge_claims
from .intake import Reading, reading_rows, sweep_filter
from .stats import holm, pairs, smallest_p, wilson
from .verdict import ALPHA, compute_time, fmt, median

__all__ = ["ALPHA", "analyse", "compare", "compute_time", "fmt", "judge_claims", "load",
           "median", "read_folder", "table_rows", "whole_records"]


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
    median_goal: float = math.nan  # time to goal of solved runs
    median_failure: float = math.nan  # wall time of failed runs (time to failure)
    n_failure: int = 0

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
        times = [compute_time(r) for r in ok if math.isfinite(compute_time(r))]  # solved runs only
        failed = [r.time_s for r in rs if not r.succeeded and math.isfinite(r.time_s)]
        ratios = [r.length_ratio for r in ok if math.isfinite(r.length_ratio)]
        clear = [r.clearance_min_m for r in ok if math.isfinite(r.clearance_min_m)]
        certified = sum(r.certified for r in rs if r.solved)
        claimed = sum(r.solved for r in rs)
        rows.append(Row(planner, len(rs), len(ok),
                        certified / claimed if claimed else math.nan,
                        wilson(len(ok), len(rs)), median(times), iqr(times), len(times),
                        median(ratios), len(ratios), median(clear), len(clear),
                        median([r.time_to_goal_s for r in ok]), median(failed), len(failed)))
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
    n_a: int = 0
    n_b: int = 0
    tested: bool = True  # False: the samples cannot reach significance, no test run


#: the test behind each compared metric (runs paired by scene and run index)
TESTS = {"compute time": "wilcoxon", "length ratio": "wilcoxon", "success": "mcnemar"}


def holm_reach(comparisons) -> list[tuple[str, int, float, tuple[int, int]]]:
    """Per metric: (metric, tests run, the smallest Holm-adjusted p any data could give,
    (smallest, largest) sample).  Holm multiplies the smallest p by the number of tests,
    so with many pairs and few runs no difference can be significant at all."""
    out = []
    for metric, test in TESTS.items():
        cs = [c for c in comparisons if c.metric == metric]
        run = [c for c in cs if c.tested]
        sizes = [c.n_a for c in cs]
        best = min((smallest_p(test, c.n_a) for c in run), default=1.0)
        if cs:
            out.append((metric, len(run), min(1.0, best * len(run)) if run else 1.0,
                        (min(sizes), max(sizes))))
    return out


def compare(records: list[RunRecord]) -> list[Comparison]:
    """Every pair of planners of a set on each metric, on their runs paired by scene and
    run index: Wilcoxon's signed-rank test on compute time and on length ratio (pairs
    both solved), McNemar's exact test on success; Holm over the pairs of the set per
    metric.  ``n_a`` = ``n_b`` = the pairs a test used; a pair too small to reach
    significance is not tested."""
    from .paired import mcnemar_runs, paired, wilcoxon_runs

    by = defaultdict(list)
    for r in records:
        by[r.planner].append(r)
    names = sorted(by)
    matched = {(a, b): paired(by[a], by[b]) for a, b in pairs(names)}
    out = []
    metrics = {  # metric -> (value of a solved run, word for the smaller one)
        "compute time": (lambda r: compute_time(r) if r.succeeded else math.nan, "faster"),
        "length ratio": (lambda r: r.length_ratio if r.succeeded else math.nan, "shorter"),
    }
    for metric, (get, word) in metrics.items():
        raw = []
        for (a, b), pr in matched.items():
            xa, xb, p, small = wilcoxon_runs(pr, get)
            raw.append((a, b, p, median(xa), median(xb), small, len(xa)))
        adj = holm([x[2] for x in raw])
        for (a, b, p, ma, mb, small, n), ph in zip(raw, adj):
            if small:
                verdict = f"sample too small for a test ({small})"
            elif ph < ALPHA:
                verdict = f"{a if ma < mb else b} {word}"
            else:
                verdict = "no significant difference"
            out.append(Comparison(metric, a, b, p, ph, verdict, n, n, not small))
    raw = []
    for (a, b), pr in matched.items():
        p, only_a, only_b, small = mcnemar_runs(pr)
        raw.append((a, b, p, only_a, only_b, small, len(pr)))
    adj = holm([x[2] for x in raw])
    for (a, b, p, only_a, only_b, small, n), ph in zip(raw, adj):
        if small:
            verdict = f"sample too small for a test ({small})"
        else:
            verdict = (f"{a if only_a > only_b else b} succeeds more ({only_a} vs {only_b} "
                       f"discordant)" if ph < ALPHA else "no significant difference")
        out.append(Comparison("success", a, b, p, ph, verdict, n, n, not small))
    return out


# -- the model of a report --
@dataclass
class SetSection:
    """One scene set: its table, pairwise comparisons and failures by reason."""

    name: str
    records: list
    rows: list  # of Row, in table order
    comparisons: list  # of Comparison
    failures: list  # of (planner, status, reason code, message, runs, scenes)
    not_applicable: list = field(default_factory=list)  # of (planner, why): never run here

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
    reading: Reading = field(default_factory=Reading)  # what was read and not used


def load(folder, drawn_per_planner: int | None = None) -> tuple[list[RunRecord], dict]:
    """The records and provenance of :func:`read_folder`, without what was not used."""
    records, meta, _ = read_folder(folder, drawn_per_planner)
    return records, meta


def read_folder(folder, drawn_per_planner: int | None = None
                ) -> tuple[list[RunRecord], dict, Reading]:
    """The records (once per run id) of the sweep a results folder's ``meta.json``
    describes, its provenance, and what was read but not used (:class:`Reading`:
    lines skipped with their reasons, records not of this sweep by reason).

    With ``drawn_per_planner`` = k, every record is read without its per-step lists
    (``HEAVY_FIELDS``: paths, drives) but the first k of each planner on each scene,
    which the drawings use: the report of a sweep of 100,000 runs then holds their
    numbers, not their paths."""
    folder = Path(folder)
    store = _store_of(folder)
    meta = read_meta(folder)
    why = sweep_filter(meta)
    reading = Reading(str(store.path))

    def keep(r) -> bool:
        reason = why(r)
        if reason is not None:
            reading.foreign[reason] += 1
        return reason is None

    if drawn_per_planner is None:
        with collector_paused():
            records = [r for r in store.iter_records() if keep(r)]
    else:
        shown: dict[tuple, int] = defaultdict(int)

        def drawn(r) -> bool:  # the first k of a planner on a scene, in store order
            if why(r) is not None or shown[r.scene, r.planner] >= drawn_per_planner:
                return False
            shown[r.scene, r.planner] += 1
            return True

        with collector_paused():
            records = [r for r in store.iter_records(lite=True, whole=drawn) if keep(r)]
    reading.unused = list(store.unused)
    return current_roles(records), meta, reading


def _store_of(folder: Path) -> ResultStore:
    """The store of a results folder (``runs.jsonl``, or the shipped ``runs.jsonl.gz``)."""
    return ResultStore(runs_path(folder) or folder / "runs.jsonl")


def whole_records(folder, run_ids: set[str]) -> dict[str, RunRecord]:
    """The records of ``run_ids`` in a results folder read whole (with their per-step
    lists), under their current names and roles (:func:`current_roles`), by run id.  A
    record whose per-step lists do not read is left out (its numbers, read without
    them, stay in the report; it is drawn without a path)."""
    store = _store_of(Path(folder))
    with collector_paused():
        return {r.run_id: r for r in current_roles(list(store.iter_records(only=run_ids)))}


def current_roles(records: list[RunRecord]) -> list[RunRecord]:
    """Records of a built-in planner under its current name and roles.

    A role is the report's reading of a planner, not part of its run: when a planner was
    renamed (``potplan-local-paper`` is now ``potplan-paper``) or its roles changed
    (``potplan`` played ``paper`` until the paper's method as written took that role), a
    stored record whose config is the one now registered under that name takes the
    current name and roles, so an old results folder is judged by today's rules.  A
    record of another config keeps what it stored."""
    from baselines import registry

    current: dict[tuple[str, str], tuple[str, list] | None] = {}
    for r in records:
        key = (r.planner, r.config_hash)
        if key not in current:
            current[key] = None
            name = registry.canonical(r.planner)
            if name in registry.names() and registry.is_builtin(name):
                spec = registry.get(name)
                if spec.config_hash() == r.config_hash:
                    current[key] = (name, sorted(spec.tags))
        now = current[key]
        if now is not None:
            r.planner, r.tags = now
    return records


def _runs_text(meta: dict):
    """``--runs`` as given, else the preset's rule (``meta["runs"]`` is None then)."""
    if meta.get("runs") is not None or "preset" not in meta:
        return meta.get("runs")
    return ("1, or enough for 96 per set where the seed matters" if meta["preset"] == "full"
            else 1)


def provenance_rows(meta: dict, runs: int, hosts: dict[str, int] | None = None,
                    reading: Reading | None = None) -> list[tuple[str, object]]:
    """The provenance table; ``hosts``: runs per machine they ran on (records' ``host``;
    a cluster sweep's runs may have run on unlike machines, whose times differ);
    ``reading``: the stored records not used."""
    return [("suite version", meta.get("suite_version")), ("git commit", meta.get("git_commit")),
            ("versions", ", ".join(f"{k} {v}" for k, v in meta.get("versions", {}).items())),
            ("machine", ", ".join(f"{k}: {v}" for k, v in meta.get("machine", {}).items())),
            *_hosts_row(hosts or {}),
            ("command", meta.get("command")), ("preset", meta.get("preset", "-")),
            ("seed", meta.get("seed")),
            ("runs per planner and scene", _runs_text(meta)),
            ("time limit", _limits_text(meta)),
            ("memory limit", f"{meta.get('memory_limit_mb')} MB"),
            ("isolation", _isolation_text(meta)), ("date", meta.get("date")),
            ("plugins", ", ".join(map(str, plugins_of(meta))) or "none"),
            ("runs in this report", runs), *reading_rows(reading or Reading())]


def _isolation_text(meta: dict) -> str:
    """How the sweep's runs were separated (``benchmark run --isolation``; folders written
    before the option: a fresh child per run)."""
    if meta.get("isolation") == "worker":
        return ("long-lived workers (--isolation worker): each run seeded anew, but a run "
                "after a worker's first finds warm caches, so its compute time is not "
                "comparable with that of a run in a cold child")
    if meta.get("isolation") == "cold":
        return ("every run alone in a fresh forked child (--isolation cold): its solve "
                "pays the fork's first-touch costs, a planner's first solve in a process")
    if meta.get("isolation") == "run" and meta.get("warm_up"):
        return ("every run in a fresh forked child, which first solved a canned problem "
                "with the run's planner (the warm children): each run's solve is warm, as "
                "in OMPL's Benchmark")
    return "every run in a fresh forked child"


def _limits_text(meta: dict) -> str:
    """The sweep's budgets, by who they bound (an offline solve, a simulated drive's
    compute and wall time, a dynamic execution): the report states where planners had
    different budgets."""
    drive = meta.get("drive_time_limit_s") or meta.get("time_limit_s")
    sim = meta.get("sim_time_limit_s")
    return (f"{meta.get('time_limit_s')} s for an offline solve on a static scene; a "
            f"simulated drive on a static scene (reactive, local planners): {drive} s of "
            f"its controller's compute over the whole drive"
            + (f", {sim} s of wall time with the simulator" if sim else "")
            + f"; a dynamic execution {meta.get('dynamic_time_limit_s')} s of wall time")


def _hosts_row(hosts: dict[str, int]) -> list[tuple[str, str]]:
    known = {h: n for h, n in hosts.items() if h}
    if not known:
        return []  # records of before the field
    listed = ", ".join(f"{h} ({n:,} run{'s' if n != 1 else ''})"
                       for h, n in sorted(known.items()))
    if len(known) == 1:
        return [("runs ran on", listed)]
    return [("runs ran on", f"{len(known)} machines: {listed}; times and time-limited "
                            f"outcomes compare fairly only within one machine")]


def scene_label(scene_id: str) -> str:
    """A scene's short name: its file's stem, and ``#line`` for a MovingAI scenario."""
    path, _, line = scene_id.partition("#")
    return Path(path).stem + (f"#{line}" if line else "")


def failures_by_reason(records) -> list[tuple]:
    """(planner, status, reason code, message, runs, scenes) of the failed runs, sorted;
    scenes names each scene with its count of such runs."""
    scenes: dict[tuple, dict[str, int]] = defaultdict(lambda: defaultdict(int))
    for r in records:
        if not r.succeeded:
            scenes[(r.planner, r.status.value, r.reason_code, r.message[:90])][
                scene_label(r.scene)] += 1
    return [(*k, sum(c.values()), ", ".join(f"{s} ({n})" if n > 1 else s
                                            for s, n in sorted(c.items())))
            for k, c in sorted(scenes.items())]


def analyse(records: list[RunRecord], meta: dict, reading: Reading | None = None
            ) -> ReportModel:
    """The report's content: provenance, claim verdicts, and a section per scene set;
    ``reading``: what the folder held that is not used (listed in the provenance)."""
    by_set = defaultdict(list)
    for r in records:
        by_set[r.set_name or "(no set)"].append(r)
    sweep = list(meta.get("planners") or ())
    sets = [SetSection(name, rs, table_rows(rs), compare(rs), failures_by_reason(rs),
                       not_applicable_here(rs, sweep))
            for name, rs in sorted(by_set.items())]
    hosts: dict[str, int] = defaultdict(int)
    for r in records:
        hosts[r.host] += 1
    reading = reading or Reading()
    return ReportModel(provenance_rows(meta, len(records), hosts, reading),
                       judge_claims(records), sets, len(records), reading)


def not_applicable_here(records, planners: list[str]) -> list[tuple[str, str]]:
    """(planner, why) of the sweep's planners that ran on none of a set's scenes because
    none applies to them (a translating planner and rotating robots: not a failure)."""
    from baselines import registry

    from ..world.poses import Space

    present = {r.planner for r in records}
    spaces = {Space(r.space) for r in records if r.space}
    out = []
    for name in planners:
        if name in present or not spaces:
            continue
        try:
            spec = registry.get(name)
        except registry.RegistryError:
            continue
        why = {spec.not_applicable(sp.position_dim, sp.rotates, False) for sp in spaces}
        if all(why):
            out.append((name, sorted(why)[0]))
    return out


def summary_rows(records) -> list[tuple[str, Row]]:
    """(set name, table row) for every planner of every set: the end-of-sweep summary."""
    by_set = defaultdict(list)
    for r in records:
        by_set[r.set_name].append(r)
    return [(name, row) for name, rs in sorted(by_set.items()) for row in table_rows(rs)]
