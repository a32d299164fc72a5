"""The report's per-set figures, as SVG data URIs (per-scene drawings:
:mod:`benchmarks.report.thumbnails`).

Drawn with matplotlib's object-oriented API (``matplotlib.figure.Figure``), so no
backend is selected and nothing global changes when a report is written from a
library call; the CLI picks the Agg backend in its entry point.  A plot with a line per
planner is small multiples, one panel per planner group, colours distinct within a
panel (:mod:`benchmarks.report.styles`); plots with one row per planner name the rows.
"""

from __future__ import annotations

import gc
import math
from collections import defaultdict
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from ..harness.records import RunRecord
from .stats import wilson
from .styles import panel_styles, planner_groups, svg_uri
from .verdict import compute_time, median


def _rate(rs) -> float:
    return sum(r.succeeded for r in rs) / len(rs) if rs else math.nan


#: box plots: the box the quartiles, the whiskers the 5th and 95th percentiles, no single
#: markers beyond them (with thousands of runs they would be thousands of marks)
BOX = {"whis": (5, 95), "showfliers": False}


def cdf_steps(ts: list[float], n: int, most: int = 400) -> tuple[list, list]:
    """The steps of the fraction of ``n`` runs solved within each time of the sorted
    ``ts``: every step up to ``most`` of them, else ``most`` evenly spaced ones (the
    curve at the resolution of a plot, not a vertex per run)."""
    k = np.arange(len(ts) + 1)
    if len(ts) > most:
        k = np.unique(np.linspace(0, len(ts), most + 1).round().astype(int))
    xs = [0.0] + [ts[i - 1] for i in k[1:]]
    return xs, (k / max(1, n)).tolist()


def set_plots(records: list[RunRecord], order: list[str], loaded=()) -> list[tuple[str, str]]:
    """(title, SVG data URI) of each plot of one scene set, planners in ``order``;
    ``loaded``: the set's (scene, records) as :func:`scenes_of` gives them (the scene
    sizes are read from them: a corpus's scenes are loaded once per report)."""
    out = []
    by = {p: [r for r in records if r.planner == p] for p in order}
    fig = Figure(figsize=(15, max(3, 0.28 * len(order) + 1)))
    axes = fig.subplots(1, 3)
    times = [[compute_time(r) for r in by[p] if r.succeeded and
              math.isfinite(compute_time(r)) and compute_time(r) > 0] or [math.nan]
             for p in order]
    axes[0].boxplot(times, orientation="horizontal", tick_labels=order, **BOX)
    axes[0].set_xscale("log")
    axes[0].set_xlabel("compute time [s] (solved runs)")
    ratios = [[r.length_ratio for r in by[p] if r.succeeded and
               math.isfinite(r.length_ratio)] or [math.nan] for p in order]
    axes[1].boxplot(ratios, orientation="horizontal", tick_labels=order, **BOX)
    axes[1].set_xlabel("length / optimal (solved runs)")
    axes[1].set_yticklabels([])
    rates = [_rate(by[p]) for p in order]
    cis = [wilson(sum(r.succeeded for r in by[p]), len(by[p])) for p in order]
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
    for ax in axes:
        ax.tick_params(labelsize=8)
        ax.grid(axis="x", alpha=0.3)
    out.append(("Compute time, length ratio and success per planner (boxes: quartiles and "
                "median; whiskers: 5th and 95th percentiles)", svg_uri(fig)))
    groups = planner_groups(order, records)
    fig, axes = _group_axes(groups, sharey=True)
    for ax, (title, planners) in zip(axes, groups):
        styles = panel_styles(planners)
        for p in planners:
            ts = sorted(compute_time(r) for r in by[p] if r.succeeded)
            if ts:
                xs, ys = cdf_steps(ts, len(by[p]))
                ax.step(xs, ys, where="post", label=p, lw=1.4, **styles[p].kw)
        ax.set_xscale("symlog", linthresh=1e-3)
        _panel(ax, title, "compute time [s]")
    axes[0].set_ylabel("fraction of runs solved")
    out.append(("Solved runs against compute time (cumulative, as Planner Arena draws it; "
                "a reactive planner's simulated sensing excluded)", svg_uri(fig)))
    sizes = scene_sizes(loaded)
    if len(set(sizes.values())) >= 3:
        fig, axes = _group_axes(groups, sharey=True)
        for ax, (title, planners) in zip(axes, groups):
            styles = panel_styles(planners)
            for p in planners:
                pts = defaultdict(list)
                for r in by[p]:
                    if r.scene in sizes and r.succeeded and math.isfinite(compute_time(r)):
                        pts[sizes[r.scene]].append(compute_time(r))
                if len(pts) >= 2:
                    xs = sorted(pts)
                    ax.plot(xs, [median(pts[x]) for x in xs], marker="o", ms=3, lw=1.2,
                            label=p, **styles[p].kw)
            ax.set_xscale("log")
            ax.set_yscale("log")
            _panel(ax, title, "scene size: obstacle vertices + blocked cells")
        axes[0].set_ylabel("median compute time, solved runs [s]")
        out.append(("Compute time against scene size", svg_uri(fig)))
    if any(r.dynamic for r in records):
        fig = Figure(figsize=(12, max(3, 0.28 * len(order) + 1)))
        axes = fig.subplots(1, 2)
        coll = [sum(r.collisions for r in by[p]) / max(1, len(by[p])) for p in order]
        axes[0].barh(y, coll, color="#dd8452")
        axes[0].set_yticks(y)
        axes[0].set_yticklabels(order)
        axes[0].set_xlabel("colliding steps per run (mean)")
        p95 = [[r.cycle_p95_s * 1e3 for r in by[p] if math.isfinite(r.cycle_p95_s)]
               or [math.nan] for p in order]
        axes[1].boxplot(p95, orientation="horizontal", tick_labels=order, **BOX)
        periods = sorted({r.control_period_s * 1e3 for r in records
                          if r.dynamic and math.isfinite(r.control_period_s)})
        for k, period in enumerate(periods):
            axes[1].axvline(period, color="red", ls="--",
                            label="control period" if k == 0 else None)
        axes[1].set_xlabel("compute time per control cycle, p95 [ms]")
        axes[1].set_yticklabels([])
        if periods:
            axes[1].legend(fontsize=7)
        for ax in axes:
            ax.invert_yaxis()
        out.append(("Collisions and compute time per control cycle", svg_uri(fig)))
    return out


def _group_axes(groups, sharey: bool = False):
    """A figure with one panel per planner group, up to three in a row."""
    cols = min(3, max(1, len(groups)))
    rows = math.ceil(max(1, len(groups)) / cols)
    fig = Figure(figsize=(3.8 * cols, 3.4 * rows + 0.9))
    axes = list(np.atleast_1d(fig.subplots(rows, cols, squeeze=False, sharey=sharey).ravel()))
    for ax in axes[len(groups):]:
        ax.set_visible(False)
    return fig, axes


def _panel(ax, title: str, xlabel: str) -> None:
    ax.set_title(title, fontsize=9)
    ax.set_xlabel(xlabel, fontsize=8)
    ax.tick_params(labelsize=7)
    ax.grid(alpha=0.3)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=2,
                  frameon=False)


def scene_sizes(loaded) -> dict[str, int]:
    """Size of each scene of ``loaded`` ((scene, records) pairs): obstacle vertices plus
    blocked grid cells."""
    from ..world.scene import shape_points

    out, blocked = {}, {}  # blocked cells by grid: a map's scenarios share their grid
    for scene, _ in loaded:  # (``loaded`` holds every grid: no id is reused meanwhile)
        n = sum(len(shape_points(o)) for o in scene.obstacles)
        if scene.grid is not None:
            g = id(scene.grid)
            if g not in blocked:
                blocked[g] = int(scene.grid.blocked().sum())
            n += blocked[g]
        out[scene.path if scene.path else scene.name] = n
    return out


def family_parameters(scene) -> list[tuple[str, str, float]]:
    """(family, parameter name, value) of each numeric ``name:value`` tag of a scene of
    a family (tag ``family:F``); empty for other scenes."""
    tags = [str(t) for t in scene.tags]
    family = next((t.split(":", 1)[1] for t in tags if t.startswith("family:")), None)
    out = []
    for t in tags if family is not None else []:
        name, _, value = t.partition(":")
        try:
            out.append((family, name, float(value)))
        except ValueError:
            continue
    return out


def family_plot(loaded, order: list[str], most: int = 8) -> str | None:
    """Against each parameter of each scene family (the family's other parameters
    pooled), one line per planner (the first ``most`` of ``order``): the success rate,
    with the Wilson 95% band of the first planner (upper panel), and the median compute
    time of solved runs (lower panel, log scale); None without families."""
    points = defaultdict(lambda: defaultdict(list))  # (family, name) -> (planner, x) -> runs
    for scene, rs in loaded:
        for family, name, x in family_parameters(scene):
            for r in rs:
                points[(family, name)][(r.planner, x)].append(r)
    if not points:
        return None
    fams = sorted(points)
    cols = min(4, len(fams))
    groups = math.ceil(len(fams) / cols)
    fig = Figure(figsize=(max(7.0, 3.6 * cols), 5.0 * groups + 0.6))
    grid = np.atleast_2d(fig.subplots(2 * groups, cols, squeeze=False))
    for i, (family, name) in enumerate(fams):
        top, bottom = grid[2 * (i // cols), i % cols], grid[2 * (i // cols) + 1, i % cols]
        _family_panels(top, bottom, points[(family, name)], order[:most])
        top.set_title(f"{family}: {name}", fontsize=9)
        bottom.set_xlabel(name, fontsize=8)
    for i in range(len(fams), groups * cols):
        grid[2 * (i // cols), i % cols].set_visible(False)
        grid[2 * (i // cols) + 1, i % cols].set_visible(False)
    grid[0, 0].set_ylabel("success rate (band: first planner, 95%)", fontsize=8)
    grid[1, 0].set_ylabel("median compute (s)", fontsize=8)
    handles, labels = grid[0, 0].get_legend_handles_labels()
    fig.legend(handles[::-1], labels[::-1], loc="lower center", ncol=min(len(labels), 8),
               fontsize=7)
    fig.subplots_adjust(bottom=0.12 if groups == 1 else 0.07, hspace=0.45)
    return svg_uri(fig)


def _family_panels(top, bottom, cell, order) -> None:
    styles = panel_styles(order)
    for k, p in reversed(list(enumerate(order))):  # the leader drawn on top
        xs = sorted(x for (q, x) in cell if q == p)
        if not xs:
            continue
        color, lw = styles[p].color, 2.2 if k == 0 else 1
        runs = [cell[(p, x)] for x in xs]
        top.plot(xs, [_rate(rs) for rs in runs], "o-", ms=4, lw=lw, color=color, label=p,
                 zorder=10 - k)
        if k == 0:  # one band, the leader's: eight overlapping bands read as one blot
            band = [wilson(sum(r.succeeded for r in rs), len(rs)) for rs in runs]
            top.fill_between(xs, [b[0] for b in band], [b[1] for b in band], color=color,
                             alpha=0.15, lw=0)
        times = [median([compute_time(r) for r in rs if r.succeeded]) for rs in runs]
        shown = [(x, t) for x, t in zip(xs, times) if math.isfinite(t) and t > 0]
        if shown:
            bottom.plot(*zip(*shown), "o-", ms=3, lw=lw, color=color, zorder=10 - k)
    top.set_ylim(-0.05, 1.05)
    if any(line.get_xydata().size for line in bottom.get_lines()):
        bottom.set_yscale("log")
    for ax in (top, bottom):
        ax.tick_params(labelsize=7)


def scenes_of(records, known: dict | None = None):
    """(scene, its records) for every scene of the records that still loads, in the order
    of the scene keys.  A scene is taken from ``known`` (scene id -> scene: those a sweep
    ran, as it loaded them) or loaded from where the sweep read it or, when that path
    is gone (results moved to another machine, a shipped example), by its key under the
    scenes folder."""
    from ..errors import SceneError
    from ..world.scenesets import SceneSource, scenes_root

    by = defaultdict(list)
    for r in records:
        by[(r.scene_key or r.scene, r.scene)].append(r)
    known = known or {}
    for (key, scene_id), rs in sorted(by.items()):
        if scene_id in known:
            yield known[scene_id], rs
            continue
        if not Path(scene_id.split("#")[0]).exists() and key != scene_id:
            scene_id = str(scenes_root() / key)
        try:
            scene = SceneSource.from_id(scene_id).load()
        except (SceneError, OSError, ValueError):
            continue
        yield scene, rs


#: scenes drawn per set: a corpus of thousands of scenarios gets a readable page and a
#: report that does not take an hour
DRAWN_SCENES = 8


def scenes_to_draw(loaded: list, most: int = DRAWN_SCENES) -> list:
    """The (scene, records) of ``loaded`` to draw: all of them up to ``most``, else the
    ``most`` where the planners' success rates differ most (their variance; ties: the
    earlier), in their order."""
    if len(loaded) <= most:
        return list(loaded)

    def spread(item) -> float:
        by = defaultdict(list)
        for r in item[1]:
            by[r.planner].append(r.succeeded)
        rates = [sum(v) / len(v) for v in by.values()]
        return float(np.var(rates)) if rates else 0.0

    ranked = sorted(range(len(loaded)), key=lambda k: (-spread(loaded[k]), k))[:most]
    return [loaded[k] for k in sorted(ranked)]


_TASKS: list = []  # the drawing tasks a forked worker of draw_many runs (by index)


def _run_task(i: int):
    return _TASKS[i]()


def draw_many(tasks: list, jobs: int = 1, heavy=()) -> list:
    """The results of zero-argument drawing tasks, in order, drawn in up to ``jobs``
    forked processes (matplotlib draws in one thread; the figures are independent).  The
    tasks whose indices are in ``heavy`` are started first, so the workers end together."""
    import matplotlib

    # names and messages from a results folder are text, never mathtext ("$x$", "\\frac"):
    # (a planner named "$\\frac{x$" made the report raise ParseSyntaxException); the forked
    # workers inherit the setting
    with matplotlib.rc_context({"text.parse_math": False}):
        return _draw_many(tasks, jobs, heavy)


def _draw_many(tasks: list, jobs: int, heavy) -> list:
    global _TASKS
    if jobs <= 1 or len(tasks) < 2:
        return [t() for t in tasks]
    import multiprocessing

    first = set(heavy)
    order = sorted(range(len(tasks)), key=lambda i: (i not in first, i))
    _TASKS = list(tasks)  # inherited by the forked workers: nothing is pickled but indices
    # the forked workers' garbage collector would walk every inherited object (100,000
    # records) again and again as the figures churn, copying each page it touches:
    # frozen, it leaves them alone (drawings of a 100,000-run report 37 -> 25 s)
    gc.freeze()
    try:
        with multiprocessing.get_context("fork").Pool(min(jobs, len(tasks))) as pool:
            done = pool.map(_run_task, order, chunksize=1)
    finally:
        gc.unfreeze()
        _TASKS = []
    out = [None] * len(tasks)
    for i, result in zip(order, done):
        out[i] = result
    return out
