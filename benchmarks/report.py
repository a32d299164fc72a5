"""The comparison report: which planner wins where, and do the paper's claims hold.

``write_report(DIR)`` reads ``DIR/runs.jsonl`` and ``DIR/meta.json`` and writes a
self-contained HTML file (images embedded as data URIs; no network, no server) and a
Markdown summary beside it.  Every text taken from scenes, configs or messages is
HTML-escaped.  Every statistic says over how many runs it was taken; missing data is
shown as "-".

Rules, stated once and used everywhere:

- Planners in a table are sorted by success rate (descending), then median time of all
  runs (ascending).
- Pairwise comparisons per scene set: Mann-Whitney U on times (all runs) and on length
  ratios (solved runs), Fisher's exact test on success; p-values Holm-corrected over all
  pairs of the set for each metric; a difference is reported only when the corrected
  p < 0.05, otherwise "no significant difference".
- The paper's claims are judged by the rules in :data:`CLAIMS` from the same data.
"""

from __future__ import annotations

import base64
import html
import io
import json
import math
import statistics
from collections import defaultdict
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .runner import ResultStore, RunRecord
from .stats import fisher_exact, holm, mann_whitney, pairs, wilson

ALPHA = 0.05
COLORS = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2",
          "#7f7f7f", "#bcbd22", "#17becf", "#393b79", "#637939", "#8c6d31", "#843c39",
          "#7b4173", "#3182bd", "#e6550d", "#31a354", "#756bb1", "#636363"]


def esc(x) -> str:
    return html.escape(str(x), quote=True)


def fmt(x, digits=3, pct=False) -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "-"
    if pct:
        return f"{100 * x:.0f}%"
    return f"{x:.{digits}f}"


def median(xs):
    xs = [x for x in xs if x is not None and math.isfinite(x)]
    return statistics.median(xs) if xs else math.nan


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

    @property
    def success(self) -> float:
        return self.solved / self.runs if self.runs else math.nan


def table_rows(records: list[RunRecord]) -> list[Row]:
    by = defaultdict(list)
    for r in records:
        by[r.planner].append(r)
    rows = []
    for planner, rs in by.items():
        ok = [r for r in rs if r.status == "solved"]
        times = [r.time_s for r in rs if math.isfinite(r.time_s)]
        ratios = [r.length_ratio for r in ok if math.isfinite(r.length_ratio)]
        clear = [r.clearance_min_m for r in ok if math.isfinite(r.clearance_min_m)]
        certified = sum(r.certified for r in rs if r.solved)
        claimed = sum(r.solved for r in rs)
        rows.append(Row(planner, len(rs), len(ok),
                        certified / claimed if claimed else math.nan,
                        wilson(len(ok), len(rs)), median(times), iqr(times), len(times),
                        median(ratios), len(ratios), median(clear), len(clear)))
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


def compare(records: list[RunRecord]) -> list[Comparison]:
    by = defaultdict(list)
    for r in records:
        by[r.planner].append(r)
    names = sorted(by)
    out = []
    metrics = {  # metric -> (values of a planner's runs, word for the smaller one)
        "time": (lambda rs: [r.time_s for r in rs if math.isfinite(r.time_s)], "faster"),
        "length ratio": (lambda rs: [r.length_ratio for r in rs if r.status == "solved" and
                                     math.isfinite(r.length_ratio)], "shorter"),
    }
    for metric, (get, word) in metrics.items():
        raw = []
        for a, b in pairs(names):
            xa, xb = get(by[a]), get(by[b])
            raw.append((a, b, mann_whitney(xa, xb), median(xa), median(xb)))
        adj = holm([p for _, _, p, _, _ in raw])
        for (a, b, p, ma, mb), ph in zip(raw, adj):
            if math.isnan(p):
                verdict = "not enough data"
            elif ph < ALPHA:
                verdict = f"{a if ma < mb else b} {word}"
            else:
                verdict = "no significant difference"
            out.append(Comparison(metric, a, b, p, ph, verdict))
    raw = []
    for a, b in pairs(names):
        sa = sum(r.status == "solved" for r in by[a])
        sb = sum(r.status == "solved" for r in by[b])
        raw.append((a, b, fisher_exact(sa, len(by[a]) - sa, sb, len(by[b]) - sb),
                    sa / len(by[a]), sb / len(by[b])))
    adj = holm([x[2] for x in raw])
    for (a, b, p, ra, rb), ph in zip(raw, adj):
        verdict = (f"{a if ra > rb else b} succeeds more" if ph < ALPHA
                   else "no significant difference")
        out.append(Comparison("success", a, b, p, ph, verdict))
    return out


# -- the paper's claims --
@dataclass
class Claim:
    section: str
    text: str
    test: str
    figures: str
    verdict: str


def _of(records, planner=None, sets=None, dynamic=None):
    return [r for r in records if (planner is None or r.planner == planner)
            and (sets is None or r.set_name in sets)
            and (dynamic is None or r.dynamic == dynamic)]


def _rate(rs):
    return sum(r.status == "solved" for r in rs) / len(rs) if rs else math.nan


def judge_claims(records: list[RunRecord]) -> list[Claim]:
    claims = []
    # 6.3.1 / 3.1: hit-and-leave gets stuck on thick obstacles; potplan does not
    bug, pp = _of(records, "bug-sensor", {"thick"}), _of(records, "potplan", {"thick"})
    if bug and pp:
        sb, sp = sum(r.status == "solved" for r in bug), sum(r.status == "solved" for r in pp)
        p = fisher_exact(sp, len(pp) - sp, sb, len(bug) - sb)
        stuck = sum("thicker than" in r.message for r in bug)
        verdict = ("supported" if p < ALPHA and sp / len(pp) > sb / len(bug) else
                   "mixed" if sp / len(pp) > sb / len(bug) else "not supported")
        figures = (f"thick set: bug-sensor solved {sb}/{len(bug)} ({stuck} detected as "
                   f"'thicker than the sensor range'), potplan solved {sp}/{len(pp)}; "
                   f"Fisher p = {p:.3g}")
    else:
        verdict, figures = "not tested", "needs bug-sensor and potplan runs on the thick set"
    claims.append(Claim("3.1, 6.3.1", "Hit-and-leave planners get stuck on obstacles thicker "
                        "than the sensor range; this planner does not.",
                        "success on `thick`, bug-sensor vs potplan (Fisher's exact test)",
                        figures, verdict))
    # 6.3.2: edge detection: not benchmarked
    claims.append(Claim("3.2, 6.3.2", "No edge detection, so no collisions from sensor "
                        "misreadings.", "no edge-detection planner is in the suite",
                        "-", "not tested"))
    # 6.3.3: no certainty grid -> faster than HIMM
    static = [r for r in records if not r.dynamic]
    claims.append(_faster_claim(static, "potplan", ["himm"], "6.3.3",
                                "Without a certainty grid to maintain, the planner is faster "
                                "than histogram-grid (HIMM) planning."))
    # 6.3.4: keeps moving in real time among moving obstacles
    dyn = _of(records, dynamic=True)
    ppd = _of(dyn, "potplan")
    if ppd:
        over = max((r.over_period_fraction for r in ppd if math.isfinite(r.over_period_fraction)),
                   default=math.nan)
        p95 = max((r.cycle_p95_s for r in ppd if math.isfinite(r.cycle_p95_s)), default=math.nan)
        others = sorted({r.planner for r in dyn} - {"potplan"})
        rates = {p: _rate(_of(dyn, p)) for p in others}
        med = statistics.median(rates.values()) if rates else math.nan
        rt = math.isfinite(over) and over <= 0.05  # no measured cycles: not shown real time
        ok = _rate(ppd) > 0 and (_rate(ppd) >= med if math.isfinite(med) else True)
        verdict = "supported" if rt and ok else "mixed" if rt or ok else "not supported"
        figures = (f"dynamic sets: potplan cycle time p95 up to {fmt(p95 * 1e3, 1)} ms, cycles "
                   f"over the control period at most {fmt(over, pct=True)}; potplan success "
                   f"{100 * _rate(ppd):.0f}% ({len(ppd)} runs) vs median of the others "
                   f"{fmt(med, pct=True)}")
    else:
        verdict, figures = "not tested", "needs potplan runs on dynamic scenes"
    claims.append(Claim("6.3.4", "The robot need not stop in front of obstacles: it keeps "
                        "moving and avoids moving obstacles in real time.",
                        "dynamic scenes: compute time per control cycle against the period "
                        "(at most 5% of cycles over it) and success above zero and at least "
                        "the median planner's", figures, verdict))
    # 6.3.5: A* finds the shortest path
    ppo = [r for r in _of(static, "potplan") if r.status == "solved"]
    if ppo:
        mr = median([r.length_ratio for r in ppo])
        better = []
        for name in sorted({r.planner for r in static} - {"potplan"}):
            other = [r.length_ratio for r in _of(static, name) if r.status == "solved" and
                     math.isfinite(r.length_ratio)]
            mine = [r.length_ratio for r in ppo if math.isfinite(r.length_ratio)]
            p = mann_whitney(mine, other)
            if other and median(other) < mr and p < ALPHA:
                better.append(name)
        verdict = ("not supported" if mr > 1.10 else "mixed" if better else "supported")
        figures = (f"potplan median length ratio to the exact optimum {mr:.3f} over {len(ppo)} "
                   f"solved runs; significantly shorter: {', '.join(better) or 'none'}")
    else:
        verdict, figures = "not tested", "no solved potplan runs"
    claims.append(Claim("6.3.5", "A* finds the shortest path among the available paths.",
                        "length ratio to the exact shortest path on static scenes: supported "
                        "if the median is within 10% and no planner is significantly shorter "
                        "(Mann-Whitney), mixed if some is, not supported above 10%",
                        figures, verdict))
    # 7: faster than traditional algorithms
    trad = ["bug2", "bug1", "himm", "apf", "rrt", "rrtconnect", "prm"]
    claims.append(_faster_claim(static, "potplan", trad, "7", "The algorithm is faster than "
                                "the traditional algorithms."))
    return claims


def _faster_claim(records, mine, others, section, text) -> Claim:
    m = [r.time_s for r in _of(records, mine) if math.isfinite(r.time_s)]
    present = [o for o in others if _of(records, o)]
    if not m or not present:
        return Claim(section, text, f"planning time, {mine} vs {', '.join(others)}", "-",
                     "not tested")
    raw = [mann_whitney(m, [r.time_s for r in _of(records, o) if math.isfinite(r.time_s)])
           for o in present]
    adj = holm(raw)
    faster, slower = [], []
    for o, p in zip(present, adj):
        mo = median([r.time_s for r in _of(records, o)])
        if p < ALPHA and median(m) < mo:
            faster.append(o)
        elif p < ALPHA:
            slower.append(o)
    verdict = ("supported" if len(faster) == len(present) else
               "not supported" if not faster else "mixed")
    figures = (f"median time {median(m) * 1e3:.1f} ms over {len(m)} static runs; significantly "
               f"faster than: {', '.join(faster) or 'none'}; slower than: "
               f"{', '.join(slower) or 'none'} (Mann-Whitney, Holm)")
    return Claim(section, text, f"planning time on static scenes, {mine} vs "
                 f"{', '.join(present)}", figures, verdict)


# -- figures --
def _png(fig) -> str:
    import matplotlib.pyplot as plt

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=80, bbox_inches="tight")
    plt.close(fig)
    return "data:image/png;base64," + base64.b64encode(buf.getvalue()).decode()


def set_plots(records: list[RunRecord], order: list[str]) -> list[tuple[str, str]]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = []
    by = {p: [r for r in records if r.planner == p] for p in order}
    fig, axes = plt.subplots(1, 3, figsize=(15, max(3, 0.28 * len(order) + 1)))
    times = [[r.time_s for r in by[p] if math.isfinite(r.time_s)] or [math.nan] for p in order]
    axes[0].boxplot(times, orientation="horizontal", tick_labels=order)
    axes[0].set_xscale("log")
    axes[0].set_xlabel("time [s] (all runs)")
    ratios = [[r.length_ratio for r in by[p] if r.status == "solved" and
               math.isfinite(r.length_ratio)] or [math.nan] for p in order]
    axes[1].boxplot(ratios, orientation="horizontal", tick_labels=order)
    axes[1].set_xlabel("length / optimal (solved runs)")
    axes[1].set_yticklabels([])
    rates = [_rate(by[p]) for p in order]
    cis = [wilson(sum(r.status == "solved" for r in by[p]), len(by[p])) for p in order]
    y = np.arange(len(order)) + 1
    axes[2].barh(y, rates, color="#4c72b0")
    axes[2].errorbar(rates, y, xerr=[[max(0.0, r - c[0]) for r, c in zip(rates, cis)],
                                     [max(0.0, c[1] - r) for r, c in zip(rates, cis)]],
                     fmt="none", ecolor="black", capsize=2)
    axes[2].set_yticks(y)
    axes[2].set_yticklabels([])
    axes[2].set_xlim(0, 1)
    axes[2].set_xlabel("success rate (Wilson 95%)")
    for ax in axes:
        ax.invert_yaxis()
    out.append(("Time, length ratio and success per planner", _png(fig)))
    fig, ax = plt.subplots(figsize=(7, 4))
    for k, p in enumerate(order):
        ts = sorted(r.time_s for r in by[p] if r.status == "solved")
        if ts:
            ax.step([0] + ts, np.arange(len(ts) + 1) / len(by[p]), where="post",
                    color=COLORS[k % len(COLORS)], label=p)
    ax.set_xscale("symlog", linthresh=1e-3)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("fraction of runs solved")
    if ax.get_lines():
        ax.legend(fontsize=6, ncol=2)
    out.append(("Solved runs against time (cumulative, as Planner Arena draws it)", _png(fig)))
    sizes = scene_sizes(records)
    if len(set(sizes.values())) >= 3:
        fig, ax = plt.subplots(figsize=(7, 4))
        for k, p in enumerate(order):
            pts = defaultdict(list)
            for r in by[p]:
                if r.scene in sizes and math.isfinite(r.time_s):
                    pts[sizes[r.scene]].append(r.time_s)
            if len(pts) >= 2:
                xs = sorted(pts)
                ax.plot(xs, [median(pts[x]) for x in xs], "o-", ms=3, lw=1,
                        color=COLORS[k % len(COLORS)], label=p)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("scene size: obstacle vertices + blocked grid cells")
        ax.set_ylabel("median time [s]")
        if ax.get_lines():
            ax.legend(fontsize=6, ncol=2)
        out.append(("Time against scene size", _png(fig)))
    if any(r.dynamic for r in records):
        fig, axes = plt.subplots(1, 2, figsize=(12, max(3, 0.28 * len(order) + 1)))
        coll = [sum(r.collisions for r in by[p]) / max(1, len(by[p])) for p in order]
        axes[0].barh(y, coll, color="#dd8452")
        axes[0].set_yticks(y)
        axes[0].set_yticklabels(order)
        axes[0].set_xlabel("colliding steps per run (mean)")
        p95 = [[r.cycle_p95_s * 1e3 for r in by[p] if math.isfinite(r.cycle_p95_s)]
               or [math.nan] for p in order]
        axes[1].boxplot(p95, orientation="horizontal", tick_labels=order)
        axes[1].axvline(100, color="red", ls="--", label="control period")
        axes[1].set_xlabel("compute time per control cycle, p95 [ms]")
        axes[1].set_yticklabels([])
        axes[1].legend(fontsize=7)
        for ax in axes:
            ax.invert_yaxis()
        out.append(("Collisions and compute time per control cycle", _png(fig)))
    return out


def scene_sizes(records: list[RunRecord]) -> dict[str, int]:
    """Size of each scene of the records: obstacle vertices plus blocked grid cells."""
    from .scene import shape_points

    out = {}
    for scene, _ in _scenes_of(records):
        n = sum(len(shape_points(o)) for o in scene.obstacles)
        if scene.grid is not None:
            n += int(scene.grid.blocked().sum())
        out[scene.path if scene.path else scene.name] = n
    return out


def scene_thumbnail(scene, records: list[RunRecord], order: list[str]) -> str:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .draw import draw_scene

    fig, ax = plt.subplots(figsize=(4.2, 4.2 * min(2.0, max(0.4, float(
        (scene.workspace.max[1] - scene.workspace.min[1]) /
        (scene.workspace.max[0] - scene.workspace.min[0]))))))
    if scene.dim == 2:
        _heat_map(ax, scene)
    draw_scene(ax, scene)
    for k, p in enumerate(order):
        rs = [r for r in records if r.planner == p and r.path]
        if not rs:
            continue
        r = rs[0]
        pts = np.asarray(r.path, dtype=float)
        color = COLORS[k % len(COLORS)]
        ax.plot(pts[:, 0], pts[:, 1], "-", lw=1.0, color=color,
                label=p + ("" if r.status == "solved" else f" ({r.status})"))
        if r.status != "solved":
            ax.plot(pts[-1, 0], pts[-1, 1], "x", color=color, ms=7, mew=2)
    ax.legend(fontsize=5, loc="upper left", bbox_to_anchor=(1.0, 1.0))
    ax.set_title(scene.name, fontsize=8)
    return _png(fig)


def _heat_map(ax, scene) -> None:
    """potplan's potential field (to the goal) under the paths."""
    try:
        from potplan.pipeline import field_from_geometry

        geo = scene.planning_geometry(moving=False)
        res = float(np.max(np.asarray(geo.hi) - np.asarray(geo.lo))) / 100
        f, _ = field_from_geometry(geo, geo.cell_hint or res, 8)
        spec = f.spec
        goal = spec.flat(spec.cell_of(scene.goal))
        if f.blocked_mask[goal]:
            return
        f.potentials(goal)
        grid = f.potential_grid().astype(float)
        grid[(grid < 0) | (grid >= 2**31 - 2)] = np.nan
        ax.imshow(grid.T, origin="lower", cmap="viridis", alpha=0.35,
                  extent=(geo.lo[0], geo.lo[0] + spec.shape[0] * spec.resolution,
                          geo.lo[1], geo.lo[1] + spec.shape[1] * spec.resolution))
    except Exception:  # noqa: BLE001 - a thumbnail without a heat map is still a thumbnail
        return


# -- writing --
CSS = """body{font-family:sans-serif;margin:2em;max-width:1300px;color:#222}
table{border-collapse:collapse;margin:0.6em 0;font-size:13px}
td,th{border:1px solid #ccc;padding:3px 7px;text-align:right}
th{background:#f0f0f0}td:first-child,th:first-child{text-align:left}
.supported{color:#1a7f37;font-weight:bold}.not{color:#b42318;font-weight:bold}
.mixed{color:#9a6700;font-weight:bold}.untested{color:#666}
img{max-width:100%}.thumbs img{width:380px;margin:4px}
code{background:#f4f4f4;padding:0 3px}"""


def load(folder) -> tuple[list[RunRecord], dict]:
    folder = Path(folder)
    records = ResultStore(folder / "runs.jsonl").records()
    meta_path = folder / "meta.json"
    meta = json.loads(meta_path.read_text()) if meta_path.exists() else {}
    wanted = meta.get("planners")
    if wanted:
        records = [r for r in records if r.planner in wanted]
    return records, meta


def write_report(folder, output=None, thumbnails: bool = True) -> tuple[Path, Path]:
    """Write ``report.html`` and ``report.md`` for a results folder; returns both paths."""
    folder = Path(folder)
    records, meta = load(folder)
    html_path = Path(output) if output else folder / "report.html"
    md_path = html_path.with_suffix(".md")
    by_set = defaultdict(list)
    for r in records:
        by_set[r.set_name or "(no set)"].append(r)
    h: list[str] = []
    md: list[str] = []
    h.append(f"<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>"
             f"<title>potplan benchmark report</title><style>{CSS}</style></head><body>")
    h.append("<h1>potplan benchmark report</h1>")
    md.append("# potplan benchmark report\n")
    prov = [("suite version", meta.get("suite_version")), ("git commit", meta.get("git_commit")),
            ("versions", ", ".join(f"{k} {v}" for k, v in meta.get("versions", {}).items())),
            ("machine", ", ".join(f"{k}: {v}" for k, v in meta.get("machine", {}).items())),
            ("command", meta.get("command")), ("seed", meta.get("seed")),
            ("runs per planner and scene", meta.get("runs")),
            ("time limit", f"{meta.get('time_limit_s')} s (dynamic executions "
                           f"{meta.get('dynamic_time_limit_s')} s)"),
            ("memory limit", f"{meta.get('memory_limit_mb')} MB"), ("date", meta.get("date")),
            ("runs in this report", len(records))]
    h.append("<h2>Provenance</h2><table>" + "".join(
        f"<tr><th>{esc(k)}</th><td style='text-align:left'>{esc(v if v is not None else '-')}"
        "</td></tr>" for k, v in prov) + "</table>")
    md += ["## Provenance\n", "| | |", "|---|---|"] + [f"| {k} | {v if v is not None else '-'} |"
                                                   for k, v in prov] + [""]
    claims = judge_claims(records)
    h.append("<h2>The paper's claims</h2><p>Gupta &amp; Jaiswal (IJCA 70(5), 2013), Sections "
             "6.3.1-6.3.5 and 7. Each verdict is derived from the runs below by the rule "
             "stated in its row.</p><table><tr><th>section</th><th>claim</th><th>test and "
             "rule</th><th>measured</th><th>verdict</th></tr>")
    md += ["## The paper's claims\n", "| section | claim | test and rule | measured | verdict |",
           "|---|---|---|---|---|"]
    for c in claims:
        cls = {"supported": "supported", "not supported": "not", "mixed": "mixed"}.get(
            c.verdict, "untested")
        h.append(f"<tr><td>{esc(c.section)}</td><td style='text-align:left'>{esc(c.text)}</td>"
                 f"<td style='text-align:left'>{esc(c.test)}</td><td style='text-align:left'>"
                 f"{esc(c.figures)}</td><td class='{cls}'>{esc(c.verdict)}</td></tr>")
        md.append(f"| {c.section} | {c.text} | {c.test} | {c.figures} | **{c.verdict}** |")
    h.append("</table>")
    md.append("")
    h.append("<h2>Scene sets</h2><p>Planners are sorted by success rate, then median time. "
             "Success counts certified solutions only (a path that collides under the exact "
             "swept check is a failure). Times are over all runs; length ratio (to the "
             "optimal reference) and clearance over solved runs; n says how many.</p>")
    for set_name in sorted(by_set):
        rs = by_set[set_name]
        rows = table_rows(rs)
        order = [r.planner for r in rows]
        h.append(f"<h3>{esc(set_name)}</h3><table><tr><th>planner</th><th>runs</th>"
                 "<th>success</th><th>Wilson 95% CI</th><th>certified / claimed</th>"
                 "<th>median time s</th><th>IQR s</th><th>length ratio</th><th>n</th>"
                 "<th>min clearance m</th><th>n</th></tr>")
        md += [f"## {set_name}\n", "| planner | runs | success | 95% CI | median time s | "
               "length ratio (n) |", "|---|---|---|---|---|---|"]
        for r in rows:
            ci = f"{fmt(r.success_ci[0], pct=True)}-{fmt(r.success_ci[1], pct=True)}"
            h.append(f"<tr><td>{esc(r.planner)}</td><td>{r.runs}</td><td>"
                     f"{fmt(r.success, pct=True)}</td><td>{ci}</td><td>"
                     f"{fmt(r.certified_rate, pct=True)}</td><td>{fmt(r.median_time, 4)}</td>"
                     f"<td>{fmt(r.iqr_time, 4)}</td><td>{fmt(r.median_ratio)}</td>"
                     f"<td>{r.n_ratio}</td><td>{fmt(r.median_clearance)}</td>"
                     f"<td>{r.n_clearance}</td></tr>")
            md.append(f"| {r.planner} | {r.runs} | {fmt(r.success, pct=True)} | {ci} | "
                      f"{fmt(r.median_time, 4)} | {fmt(r.median_ratio)} ({r.n_ratio}) |")
        h.append("</table>")
        md.append("")
        for title, uri in set_plots(rs, order):
            h.append(f"<h4>{esc(title)}</h4><img alt='{esc(title)}' src='{uri}'>")
        comps = compare(rs)
        sig = [c for c in comps if c.p_holm < ALPHA]
        h.append(f"<details><summary>Pairwise comparisons ({len(sig)} significant of "
                 f"{len(comps)}; Holm-corrected p &lt; {ALPHA})</summary><table><tr>"
                 "<th>metric</th><th>A</th><th>B</th><th>p</th><th>p (Holm)</th><th>result"
                 "</th></tr>" + "".join(
                     f"<tr><td>{esc(c.metric)}</td><td>{esc(c.a)}</td><td>{esc(c.b)}</td>"
                     f"<td>{fmt(c.p, 4)}</td><td>{fmt(c.p_holm, 4)}</td>"
                     f"<td style='text-align:left'>{esc(c.verdict)}</td></tr>" for c in comps)
                 + "</table></details>")
        failures = defaultdict(int)
        for r in rs:
            if r.status != "solved":
                failures[(r.planner, r.status, r.message[:90])] += 1
        if failures:
            h.append("<details><summary>Failed runs by reason</summary><table><tr><th>planner"
                     "</th><th>status</th><th>reason</th><th>runs</th></tr>" + "".join(
                         f"<tr><td>{esc(p)}</td><td>{esc(s)}</td><td style='text-align:left'>"
                         f"{esc(m)}</td><td>{n}</td></tr>"
                         for (p, s, m), n in sorted(failures.items())) + "</table></details>")
        if thumbnails:
            h.append("<div class='thumbs'>")
            for scene, srs in _scenes_of(rs):
                h.append(f"<img alt='{esc(scene.name)}' src='"
                         f"{scene_thumbnail(scene, srs, order)}'>")
            h.append("</div>")
    h.append("</body></html>")
    html_path.write_text("\n".join(h), encoding="utf-8")
    md_path.write_text("\n".join(md) + "\n", encoding="utf-8")
    return html_path, md_path


def _scenes_of(records):
    from .errors import SceneError
    from .scenesets import SceneSource

    by = defaultdict(list)
    for r in records:
        by[r.scene].append(r)
    for scene_id, rs in sorted(by.items()):
        try:
            scene = SceneSource.from_id(scene_id).load()
        except (SceneError, OSError, ValueError):
            continue
        yield scene, rs
