"""Animated replays of dynamic runs (``benchmark replay RUN_ID --animate out.gif``).

One frame per control cycle (every ``stride``-th cycle for long runs): the static and
moving obstacles at that time, the robot, the trail it drove, and the cycles whose
certification failed marked with a red cross.  Written with matplotlib's Pillow writer.
"""

from __future__ import annotations

import numpy as np
from matplotlib.animation import FuncAnimation, PillowWriter
from matplotlib.patches import Polygon as MplPolygon

from .draw import draw_scene, new_figure

MAX_FRAMES = 240


def animate_run(scene, positions, period_s: float, collision_cycles, out, title: str = "",
                fps: int = 10) -> int:
    """Write the GIF of a drive; returns the number of frames."""
    positions = np.asarray(positions, dtype=float)
    stride = max(1, int(np.ceil(len(positions) / MAX_FRAMES)))
    frames = list(range(0, len(positions), stride))
    if frames[-1] != len(positions) - 1:
        frames.append(len(positions) - 1)
    hits = {int(k) + 1 for k in collision_cycles}  # cycle k ends at position k + 1
    robot = scene.robot.points()[:, :2]
    fig, ax = new_figure(scene)

    def draw(k):
        ax.clear()
        draw_scene(ax, scene, cspace=False, t=k * period_s)
        ax.plot(positions[:k + 1, 0], positions[:k + 1, 1], "-", color="tab:purple", lw=1.2)
        bad = sorted(i for i in hits if i <= k)
        if bad:
            ax.plot(positions[bad, 0], positions[bad, 1], "x", color="red", ms=8, mew=2)
        ax.add_patch(MplPolygon(robot + positions[k], closed=True, fc="tab:purple",
                                ec="black", lw=0.8))
        ax.set_title(f"{title}  t = {k * period_s:.1f} s"
                     + (f"  collisions {len(bad)}" if bad else ""), fontsize=8)

    anim = FuncAnimation(fig, draw, frames=frames)
    anim.save(str(out), writer=PillowWriter(fps=max(1, fps // stride) if stride > 1 else fps),
              dpi=60)
    return len(frames)
