"""Per-scene drawings of the report: a thumbnail of every planner's path, and a replay.

A thumbnail is small multiples (:mod:`benchmarks.report.styles`): one panel per planner
group, each the scene over potplan's potential field (computed once per scene) with the
group's planners' first paths in colours distinct within the panel, a failed path's end
marked with a cross, and a legend naming each planner with its status.
"""

from __future__ import annotations

import base64
import math

import numpy as np
from matplotlib.figure import Figure

from ..harness.records import RunRecord
from .styles import panel_styles, planner_groups, png_uri

#: a thumbnail's grid is drawn with at most this many cells a side: a panel is 3.3 inches
#: at PNG_DPI 150, about 500 pixels, so a cell more a side would be under a pixel (a
#: 1024^2 map's thumbnail 0.8 -> 0.4 s)
THUMBNAIL_CELLS = 512


def scene_thumbnail(scene, records: list[RunRecord], order: list[str]) -> str:
    """One scene, one panel per planner group, each planner's first path (PNG URI)."""
    from ..world.draw import draw_scene

    groups = planner_groups(order, records) or [("", [])]
    cols = min(2, len(groups))
    rows = math.ceil(len(groups) / cols)
    w = scene.workspace
    aspect = min(2.0, max(0.4, float((w.max[1] - w.min[1]) / (w.max[0] - w.min[0]))))
    fig = Figure(figsize=(3.3 * cols, (3.3 * aspect + 0.4) * rows))
    axes = np.atleast_1d(fig.subplots(rows, cols, squeeze=False).ravel())
    heat = _heat_map(scene) if scene.dim == 2 and not scene.rotates else None
    for ax, (title, planners) in zip(axes, groups):
        if heat is not None:
            ax.imshow(heat[0], origin="lower", cmap="viridis", alpha=0.35, extent=heat[1])
        draw_scene(ax, scene, max_cells=THUMBNAIL_CELLS)
        _paths(ax, records, planners, scene)
        ax.set_title(title, fontsize=8)
        ax.tick_params(labelsize=6)
        if ax.get_legend_handles_labels()[0]:
            # under the tick labels (6 pt plus their pad: 2.2 legend font sizes)
            ax.legend(fontsize=6, loc="upper center", bbox_to_anchor=(0.5, 0.0), ncol=2,
                      frameon=False, borderaxespad=2.2)
    for ax in axes[len(groups):]:
        ax.set_visible(False)
    fig.subplots_adjust(hspace=0.55, wspace=0.4)  # room for the legends under the panels
    return png_uri(fig)


def _paths(ax, records, planners, scene=None) -> None:
    from ..world.draw import draw_outlines

    styles = panel_styles(planners)
    for p in planners:
        rs = [r for r in records if r.planner == p and r.path]
        if not rs:
            continue
        r, style = rs[0], styles[p]
        pts = np.asarray(r.path, dtype=float)
        ok = sum(x.succeeded for x in records if x.planner == p)
        n = sum(1 for x in records if x.planner == p)
        ax.plot(pts[:, 0], pts[:, 1], lw=1.2, label=f"{p} ({ok}/{n} solved)", **style.kw)
        if scene is not None and scene.rotates and r.succeeded:  # the body along the path
            draw_outlines(ax, scene, r.path, style.color, count=12)
        if not r.succeeded:
            ax.plot(pts[-1, 0], pts[-1, 1], "x", color=style.color, ms=7, mew=2)


#: a scene whose field would have more cells is shown without its heat map
MAX_HEAT_CELLS = 1 << 20


def _heat_map(scene):
    """potplan's potential field (cells to the goal) and its extent, or None."""
    try:
        from potplan.globalmap.pipeline import field_from_geometry

        geo = scene.planning_geometry(moving=False)
        res = float(np.max(np.asarray(geo.hi) - np.asarray(geo.lo))) / 100
        res = geo.cell_hint or res
        if np.prod((np.asarray(geo.hi) - np.asarray(geo.lo)) / res) > MAX_HEAT_CELLS:
            return None  # a picture of 300 pixels needs no field of millions of cells
        f, _ = field_from_geometry(geo, res, 8)
        spec = f.spec
        goal = spec.flat(spec.cell_of(scene.goal))
        if f.blocked_mask[goal]:
            return None
        f.potentials(goal)
        grid = f.distance_grid()  # cells to the goal, NaN where blocked or unreached
        return grid.T, (geo.lo[0], geo.lo[0] + spec.shape[0] * spec.resolution,
                        geo.lo[1], geo.lo[1] + spec.shape[1] * spec.resolution)
    except Exception:  # noqa: BLE001 - a thumbnail without a heat map is still a thumbnail
        return None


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
                    r.cycle_plans, r.subgoals, r.agent_positions)
              for r in paper[:1] + others[:1]]
    if not drives:
        return None
    period = next(r.control_period_s for r in paper[:1] + others[:1])
    data = gif_bytes(scene, drives, period, scene.name, max_frames=40)
    return "data:image/gif;base64," + base64.b64encode(data).decode()
