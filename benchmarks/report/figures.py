"""The report's figures: per-set plots and per-scene thumbnails, as PNG data URIs.

Drawn with matplotlib's object-oriented API (``matplotlib.figure.Figure``), so no
backend is selected and nothing global changes when a report is written from a
library call; the CLI picks the Agg backend in its entry point.
"""

from __future__ import annotations

import base64
import io
import math
from collections import defaultdict
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from ..harness.records import RunRecord
from .stats import wilson
from .verdict import compute_time, median

COLORS = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2",
          "#7f7f7f", "#bcbd22", "#17becf", "#393b79", "#637939", "#8c6d31", "#843c39",
          "#7b4173", "#3182bd", "#e6550d", "#31a354", "#756bb1", "#636363"]


def _rate(rs) -> float:
    return sum(r.succeeded for r in rs) / len(rs) if rs else math.nan


def _png(fig) -> str:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=80, bbox_inches="tight")
    return "data:image/png;base64," + base64.b64encode(buf.getvalue()).decode()


def set_plots(records: list[RunRecord], order: list[str]) -> list[tuple[str, str]]:
    """(title, PNG data URI) of each plot of one scene set, planners in ``order``."""
    out = []
    by = {p: [r for r in records if r.planner == p] for p in order}
    fig = Figure(figsize=(15, max(3, 0.28 * len(order) + 1)))
    axes = fig.subplots(1, 3)
    times = [[r.time_s for r in by[p] if math.isfinite(r.time_s)] or [math.nan] for p in order]
    axes[0].boxplot(times, orientation="horizontal", tick_labels=order)
    axes[0].set_xscale("log")
    axes[0].set_xlabel("time [s] (all runs)")
    ratios = [[r.length_ratio for r in by[p] if r.succeeded and
               math.isfinite(r.length_ratio)] or [math.nan] for p in order]
    axes[1].boxplot(ratios, orientation="horizontal", tick_labels=order)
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
    out.append(("Time, length ratio and success per planner", _png(fig)))
    fig = Figure(figsize=(7, 4))
    ax = fig.subplots()
    for k, p in enumerate(order):
        ts = sorted(compute_time(r) for r in by[p] if r.succeeded)
        if ts:
            ax.step([0] + ts, np.arange(len(ts) + 1) / len(by[p]), where="post",
                    color=COLORS[k % len(COLORS)], label=p)
    ax.set_xscale("symlog", linthresh=1e-3)
    ax.set_xlabel("compute time [s] (a reactive planner's simulation excluded)")
    ax.set_ylabel("fraction of runs solved")
    if ax.get_lines():
        ax.legend(fontsize=6, ncol=2)
    out.append(("Solved runs against compute time (cumulative, as Planner Arena draws it)",
                _png(fig)))
    sizes = scene_sizes(records)
    if len(set(sizes.values())) >= 3:
        fig = Figure(figsize=(7, 4))
        ax = fig.subplots()
        for k, p in enumerate(order):
            pts = defaultdict(list)
            for r in by[p]:
                if r.scene in sizes and r.succeeded and math.isfinite(compute_time(r)):
                    pts[sizes[r.scene]].append(compute_time(r))
            if len(pts) >= 2:
                xs = sorted(pts)
                ax.plot(xs, [median(pts[x]) for x in xs], "o-", ms=3, lw=1,
                        color=COLORS[k % len(COLORS)], label=p)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("scene size: obstacle vertices + blocked grid cells")
        ax.set_ylabel("median compute time of solved runs [s]")
        if ax.get_lines():
            ax.legend(fontsize=6, ncol=2)
        out.append(("Compute time against scene size", _png(fig)))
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
        axes[1].boxplot(p95, orientation="horizontal", tick_labels=order)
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
        out.append(("Collisions and compute time per control cycle", _png(fig)))
    return out


def scene_sizes(records: list[RunRecord]) -> dict[str, int]:
    """Size of each scene of the records: obstacle vertices plus blocked grid cells."""
    from ..world.scene import shape_points

    out = {}
    for scene, _ in scenes_of(records):
        n = sum(len(shape_points(o)) for o in scene.obstacles)
        if scene.grid is not None:
            n += int(scene.grid.blocked().sum())
        out[scene.path if scene.path else scene.name] = n
    return out


def scene_thumbnail(scene, records: list[RunRecord], order: list[str]) -> str:
    """One scene with every planner's path over potplan's potential field."""
    from ..world.draw import draw_scene

    fig = Figure(figsize=(4.2, 4.2 * min(2.0, max(0.4, float(
        (scene.workspace.max[1] - scene.workspace.min[1]) /
        (scene.workspace.max[0] - scene.workspace.min[0]))))))
    ax = fig.subplots()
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
                label=p + ("" if r.succeeded else f" ({r.status.value})"))
        if not r.succeeded:
            ax.plot(pts[-1, 0], pts[-1, 1], "x", color=color, ms=7, mew=2)
    if ax.get_legend_handles_labels()[0]:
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
        grid = f.distance_grid()  # cells to the goal, NaN where blocked or unreached
        ax.imshow(grid.T, origin="lower", cmap="viridis", alpha=0.35,
                  extent=(geo.lo[0], geo.lo[0] + spec.shape[0] * spec.resolution,
                          geo.lo[1], geo.lo[1] + spec.shape[1] * spec.resolution))
    except Exception:  # noqa: BLE001 - a thumbnail without a heat map is still a thumbnail
        return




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
    pooled), one line per planner (the first ``most`` of ``order``): the success rate
    with its Wilson 95% band (upper panel) and the median compute time of solved runs
    (lower panel, log scale); None without families."""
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
    grid[0, 0].set_ylabel("success rate (95% band)", fontsize=8)
    grid[1, 0].set_ylabel("median compute (s)", fontsize=8)
    handles, labels = grid[0, 0].get_legend_handles_labels()
    fig.legend(handles[::-1], labels[::-1], loc="lower center", ncol=min(len(labels), 8),
               fontsize=7)
    fig.subplots_adjust(bottom=0.12 if groups == 1 else 0.07, hspace=0.45)
    return _png(fig)


def _family_panels(top, bottom, cell, order) -> None:
    for k, p in reversed(list(enumerate(order))):  # the leader drawn on top
        xs = sorted(x for (q, x) in cell if q == p)
        if not xs:
            continue
        color, lw = COLORS[k % len(COLORS)], 2.2 if k == 0 else 1
        runs = [cell[(p, x)] for x in xs]
        top.plot(xs, [_rate(rs) for rs in runs], "o-", ms=4, lw=lw, color=color, label=p,
                 zorder=10 - k)
        band = [wilson(sum(r.succeeded for r in rs), len(rs)) for rs in runs]
        top.fill_between(xs, [b[0] for b in band], [b[1] for b in band], color=color,
                         alpha=0.08, lw=0)
        times = [median([compute_time(r) for r in rs if r.succeeded]) for rs in runs]
        shown = [(x, t) for x, t in zip(xs, times) if math.isfinite(t) and t > 0]
        if shown:
            bottom.plot(*zip(*shown), "o-", ms=3, lw=lw, color=color, zorder=10 - k)
    top.set_ylim(-0.05, 1.05)
    if any(line.get_xydata().size for line in bottom.get_lines()):
        bottom.set_yscale("log")
    for ax in (top, bottom):
        ax.tick_params(labelsize=7)


def scenes_of(records):
    """(scene, its records) for every scene of the records that still loads, in the order
    of the scene keys.  A scene is loaded from where the sweep read it or, when that path
    is gone (results moved to another machine, a shipped example), by its key under the
    scenes folder."""
    from ..errors import SceneError
    from ..world.scenesets import SceneSource, scenes_root

    by = defaultdict(list)
    for r in records:
        by[(r.scene_key or r.scene, r.scene)].append(r)
    for (key, scene_id), rs in sorted(by.items()):
        if not Path(scene_id.split("#")[0]).exists() and key != scene_id:
            scene_id = str(scenes_root() / key)
        try:
            scene = SceneSource.from_id(scene_id).load()
        except (SceneError, OSError, ValueError):
            continue
        yield scene, rs


def scene_animation(scene, records: list[RunRecord], order: list[str]) -> str | None:
    """A small GIF (data URI) of a dynamic scene: the paper's planner and the best other
    planner of the set (the first in ``order``, the table's order), both driving at once;
    None when neither has a recorded drive."""
    from ..world.animate import Drive, gif_bytes

    paper = [r for r in records if "paper" in r.tags and r.cycle_positions]
    best = next((p for p in order if all("paper" not in r.tags for r in records
                                         if r.planner == p)), None)
    others = [r for r in records if r.planner == best and r.cycle_positions]
    drives = [Drive(f"{r.planner} ({r.status.value})", r.cycle_positions, r.collision_cycles,
                    r.cycle_plans, r.subgoals)
              for r in paper[:1] + others[:1]]
    if not drives:
        return None
    period = next(r.control_period_s for r in paper[:1] + others[:1])
    data = gif_bytes(scene, drives, period, scene.name, max_frames=40)
    return "data:image/gif;base64," + base64.b64encode(data).decode()


_TASKS: list = []  # the drawing tasks a forked worker of draw_many runs (by index)


def _run_task(i: int):
    return _TASKS[i]()


def draw_many(tasks: list, jobs: int = 1, heavy=()) -> list:
    """The results of zero-argument drawing tasks, in order, drawn in up to ``jobs``
    forked processes (matplotlib draws in one thread; the figures are independent).  The
    tasks whose indices are in ``heavy`` are started first, so the workers end together."""
    global _TASKS
    if jobs <= 1 or len(tasks) < 2:
        return [t() for t in tasks]
    import multiprocessing

    first = set(heavy)
    order = sorted(range(len(tasks)), key=lambda i: (i not in first, i))
    _TASKS = list(tasks)  # inherited by the forked workers: nothing is pickled but indices
    try:
        with multiprocessing.get_context("fork").Pool(min(jobs, len(tasks))) as pool:
            done = pool.map(_run_task, order, chunksize=1)
    finally:
        _TASKS = []
    out = [None] * len(tasks)
    for i, result in zip(order, done):
        out[i] = result
    return out
