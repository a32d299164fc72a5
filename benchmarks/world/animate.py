"""Animated replays of dynamic runs (``benchmark replay RUN_ID --animate out.gif``, and
the small animations in the report).

One frame per control cycle (every ``stride``-th cycle for long runs): the static and
moving obstacles at that time, each robot, the trail it drove, and the cycles whose
certification failed marked with a cross; for potplan also its sub-goals (diamonds) and
the local path it planned that cycle (dashed); in a scene of reacting agents each drive's
own agents (discs outlined in its colour), as its run recorded them.  Written with
matplotlib's Pillow writer.
"""

from __future__ import annotations

import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from matplotlib.animation import FuncAnimation, PillowWriter
from matplotlib.patches import Circle
from matplotlib.patches import Polygon as MplPolygon

from .draw import draw_scene, new_figure

MAX_FRAMES = 240
COLORS = ("tab:purple", "tab:blue", "tab:green", "tab:brown")


@dataclass
class Drive:
    """One robot's drive: its positions at t = k * period and the cycles that collided."""

    label: str
    positions: list
    collision_cycles: list = field(default_factory=list)
    plans: list = field(default_factory=list)  # local path planned at each cycle (potplan)
    subgoals: list = field(default_factory=list)
    agents: list = field(default_factory=list)  # reacting agents: [x, y] per cycle (social)


def animate_runs(scene, drives: list[Drive], period_s: float, out, title: str = "",
                 fps: int = 10, dpi: int = 60, max_frames: int = MAX_FRAMES) -> int:
    """Write the GIF of one or more drives in the same scene; returns the frame count."""
    tracks = [np.asarray(d.positions, dtype=float) for d in drives]
    length = max(len(p) for p in tracks)
    stride = max(1, int(np.ceil(length / max_frames)))
    frames = list(range(0, length, stride))
    if frames[-1] != length - 1:
        frames.append(length - 1)
    hits = [{int(k) + 1 for k in d.collision_cycles} for d in drives]  # cycle k ends at k+1
    robot = scene.robot.points()[:, :2]
    radius = scene.agents[0].radius if scene.agents else 0.3
    fig, ax = new_figure(scene)
    ax.set_xticks([])  # no axis ticks in a replay: most of a frame's drawing time
    ax.set_yticks([])

    def draw(k):
        _clear(ax)
        draw_scene(ax, scene, cspace=False, t=k * period_s)
        for d, pos, hit, color in zip(drives, tracks, hits, COLORS):
            j = min(k, len(pos) - 1)
            ax.plot(pos[:j + 1, 0], pos[:j + 1, 1], "-", color=color, lw=1.2, label=d.label)
            bad = sorted(i for i in hit if i <= j)
            if bad:
                ax.plot(pos[bad, 0], pos[bad, 1], "x", color="red", ms=8, mew=2)
            ax.add_patch(MplPolygon(robot + pos[j], closed=True, fc=color, ec="black", lw=0.8))
            _draw_plan(ax, d, j, color)
            _draw_agents(ax, d, j, color, radius)
        if len(drives) > 1:
            ax.legend(loc="upper left", fontsize=6)
        ax.set_title(f"{title}  t = {k * period_s:.1f} s", fontsize=8)

    anim = FuncAnimation(fig, draw, frames=frames)
    anim.save(str(out), writer=PillowWriter(fps=max(1, round(fps / stride))), dpi=dpi)
    return len(frames)


def _clear(ax) -> None:
    """The last frame's drawing removed (its artists and legend), the axes themselves
    kept: ``ax.clear()`` rebuilt the axes, their ticks and spines every frame, more than
    half of a frame's time, for the same picture (every frame draws its whole content and
    sets the limits, aspect and title again)."""
    for artist in [*ax.lines, *ax.patches, *ax.collections, *ax.texts, *ax.images]:
        artist.remove()
    if ax.get_legend() is not None:
        ax.get_legend().remove()


def _draw_plan(ax, drive: Drive, j: int, color) -> None:
    """The sub-goals (diamonds) and the local path planned at cycle ``j`` (dashed)."""
    if drive.subgoals:
        g = np.asarray(drive.subgoals, dtype=float)
        ax.plot(g[:, 0], g[:, 1], "D", color=color, ms=3, alpha=0.6)
    if j < len(drive.plans) and drive.plans[j]:
        p = np.vstack([drive.positions[j], np.asarray(drive.plans[j], dtype=float)])
        ax.plot(p[:, 0], p[:, 1], "--", color=color, lw=0.9, alpha=0.9)


def _draw_agents(ax, drive: Drive, j: int, color, radius: float) -> None:
    """The drive's own agents at cycle ``j`` (discs outlined in its colour: each run's
    agents moved as its robot made them)."""
    if drive.agents:
        for x, y in drive.agents[min(j, len(drive.agents) - 1)]:
            ax.add_patch(Circle((x, y), radius, fc="none", ec=color, lw=1.0))


def animate_run(scene, drive: Drive, period_s: float, out, fps: int = 10) -> int:
    """Write the GIF of one drive (titled by its label); returns the number of frames."""
    return animate_runs(scene, [drive], period_s, out, drive.label, fps)


def gif_bytes(scene, drives: list[Drive], period_s: float, title: str = "",
              max_frames: int = 60) -> bytes:
    """A small GIF of the drives, as bytes (for embedding in a report)."""
    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "a.gif"
        animate_runs(scene, drives, period_s, path, title, dpi=50, max_frames=max_frames)
        return path.read_bytes()
