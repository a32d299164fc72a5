"""Matplotlib drawings of scenes and paths (used by ``benchmark show``, ``plan`` and the
report).  Object-oriented matplotlib (``Figure``): importing this selects no backend."""

from __future__ import annotations

import numpy as np
import shapely
from matplotlib.colors import ListedColormap
from matplotlib.figure import Figure
from matplotlib.patches import Polygon as MplPolygon
from matplotlib.patches import Rectangle

from potplan.globalmap.geometry import convex_hull_2d

from .scene import Scene, shape_points

OBSTACLE_COLOR = "#555555"
CSPACE = "#1f77b4"
MOVING = "#ff7f0e"


def cspace_outlines(scene: Scene):
    """Outlines of the union of the C-space obstacles of the static 2D polygon obstacles
    (a grid layer's are drawn by :func:`draw_grid`)."""
    from potplan.globalmap.geometry import grow_polygon

    robot = scene.robot.points()
    grown = [grow_polygon(shape_points(o), robot) for o in scene.obstacles]
    union = shapely.union_all(grown) if grown else shapely.Polygon()
    for g in getattr(union, "geoms", [union]):
        if g.geom_type == "Polygon" and not g.is_empty:
            yield np.asarray(g.exterior.coords)
            for hole in g.interiors:
                yield np.asarray(hole.coords)


def robot_outline(scene: Scene, q) -> np.ndarray:
    """The robot's outline in the plane posed at state ``q`` (turned for a rotating
    robot; a 3D robot's top view: the hull of its posed points)."""
    from .poses import place

    pts = place(scene.space, scene.robot.points(), q)
    return convex_hull_2d(pts[:, :2]) if scene.dim == 3 else pts


#: a grid drawn with more cells than this along an axis is drawn in blocks of cells (a
#: block blocked when any of its cells is): a figure has about that many pixels anyway
MAX_DRAWN_CELLS = 1024


def draw_scene(ax, scene: Scene, *, cspace: bool = True, t: float = 0.0,
               max_cells: int = MAX_DRAWN_CELLS) -> None:
    """Obstacles (filled), C-space obstacles (dashed; not for a rotating robot, whose
    C-space obstacles depend on its angle), robot at start and goal, moving obstacles at
    time ``t`` with their trajectories.  3D scenes are drawn from above.  A grid is
    drawn with at most ``max_cells`` cells a side (:func:`pooled`)."""
    cspace = cspace and not scene.rotates
    lo, hi = scene.workspace.min, scene.workspace.max
    ax.add_patch(Rectangle(lo[:2], hi[0] - lo[0], hi[1] - lo[1], fill=False, lw=1.2,
                           ec="black"))
    if scene.grid is not None:
        draw_grid(ax, scene.grid, scene.robot.points() if cspace and scene.dim == 2 else None,
                  max_cells)
    for shape in scene.obstacles:
        pts = shape_points(shape)
        if scene.dim == 3:
            # seen from above: darker the higher the obstacle reaches
            top = (pts[:, 2].max() - lo[2]) / max(hi[2] - lo[2], 1e-9)
            ax.add_patch(MplPolygon(convex_hull_2d(pts[:, :2]), closed=True, fc=OBSTACLE_COLOR,
                                    ec="black", lw=0.5, alpha=0.25 + 0.5 * min(top, 1.0)))
        else:
            ax.add_patch(MplPolygon(pts, closed=True, fc=OBSTACLE_COLOR, ec="black", lw=0.5))
    if cspace and scene.dim == 2:
        for ring in cspace_outlines(scene):
            ax.plot(ring[:, 0], ring[:, 1], ls="--", lw=0.7, color=CSPACE)
    for mo in scene.moving_obstacles:
        pts = mo.points_at(t)[:, :2]
        if scene.dim == 3:
            pts = convex_hull_2d(pts)
        if mo.present_at(t):  # its path is drawn either way
            ax.add_patch(MplPolygon(pts, closed=True, fc=MOVING, ec="black", alpha=0.6,
                                    lw=0.5))
        way = np.array([w[1] for w in mo.trajectory.waypoints])[:, :2]
        ref = shape_points(mo.shape)[:, :2].mean(axis=0)
        ax.plot(way[:, 0] + ref[0], way[:, 1] + ref[1], ":", color=MOVING, lw=1.2)
        ax.annotate("", xy=way[-1] + ref, xytext=way[-2] + ref if len(way) > 1 else way[-1] + ref,
                    arrowprops={"arrowstyle": "->", "color": MOVING})
    for q, color, label in ((scene.start, "tab:green", "start"), (scene.goal, "tab:red", "goal")):
        ax.add_patch(MplPolygon(robot_outline(scene, q), closed=True, fc=color, ec="black",
                                alpha=0.8, lw=0.5))
        ax.plot(q[0], q[1], "o" if label == "start" else "*", color="black", ms=3)
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_aspect("equal")
    ax.set_title(scene.name + (" (top view)" if scene.dim == 3 else ""), fontsize=9)


def pooled(mask: np.ndarray, limit: int = MAX_DRAWN_CELLS) -> tuple[np.ndarray, int]:
    """``mask`` [x, y] in square blocks of ``k`` cells (``k`` the smallest factor that
    keeps both axes within ``limit``; 1: unchanged), a block True when any cell is."""
    k = max(1, -(-max(mask.shape) // limit))
    if k == 1:
        return mask, 1
    nx, ny = -(-mask.shape[0] // k), -(-mask.shape[1] // k)
    padded = np.zeros((nx * k, ny * k), dtype=bool)
    padded[:mask.shape[0], :mask.shape[1]] = mask
    return padded.reshape(nx, k, ny, k).any(axis=(1, 3)), k


def draw_grid(ax, grid, robot=None, max_cells: int = MAX_DRAWN_CELLS) -> None:
    """A grid layer as one image; with ``robot``, its C-space obstacle's outline as one
    contour: the cells whose centre lies in the union of the blocked cells grown by the
    robot (:func:`potplan.globalmap.ours.raster_layers.grow_layer`, exact at cell centres; the
    outline is drawn through cell centres, so it is accurate to half a cell).  A grid
    over ``max_cells`` a side is drawn in blocks of cells (:func:`pooled`), its outline
    then accurate to half a block."""
    from potplan.globalmap.ours.raster_layers import footprint_kernel, grow_layer

    layer = grid.layer()
    blocked = layer.blocked  # [x, y]
    (ox, oy), s = layer.lo, layer.cell
    nx, ny = blocked.shape
    extent = (ox, ox + nx * s, oy, oy + ny * s)
    shown, k = pooled(blocked, max_cells)
    ax.imshow(np.ma.masked_where(~shown.T, shown.T), origin="lower",
              extent=(ox, ox + shown.shape[0] * k * s, oy, oy + shown.shape[1] * k * s),
              cmap=ListedColormap([OBSTACLE_COLOR]), interpolation="nearest", aspect="auto")
    ax.set_xlim(extent[0], extent[1])
    ax.set_ylim(extent[2], extent[3])
    if robot is None or not blocked.any():
        return
    grown, k = pooled(grow_layer(blocked, footprint_kernel(robot, s)), max_cells)
    if grown.all():
        return
    xs = ox + (np.arange(grown.shape[0]) + 0.5) * k * s
    ys = oy + (np.arange(grown.shape[1]) + 0.5) * k * s
    ax.contour(xs, ys, grown.T.astype(np.float32), levels=[0.5], colors=CSPACE,
               linewidths=0.7, linestyles="--")


def draw_path(ax, states, color: str = "tab:purple", label: str | None = None,
              scene: Scene | None = None, **kw) -> None:
    """The reference point's polyline; for a rotating robot of ``scene`` also its outline
    at poses along OMPL's interpolation (:func:`draw_outlines`)."""
    pts = np.asarray(states, dtype=float)
    if len(pts):
        ax.plot(pts[:, 0], pts[:, 1], "-", color=color, lw=kw.pop("lw", 1.5), label=label,
                **kw)
        ax.plot(pts[:, 0], pts[:, 1], ".", color=color, ms=3)
        if scene is not None and scene.rotates:
            draw_outlines(ax, scene, states, color)


def draw_outlines(ax, scene: Scene, states, color, count: int = 24) -> None:
    """The robot's outline at about ``count`` poses spread along the path by arc length
    of its reference point and turns (OMPL's interpolation between the states)."""
    from .poses import interpolate, turn_angle

    states = [tuple(map(float, q)) for q in states]
    radius = float(np.linalg.norm(scene.robot.points(), axis=1).max())
    k = scene.space.position_dim
    sweeps = [np.linalg.norm(np.subtract(b[:k], a[:k])) + radius * turn_angle(scene.space, a, b)
              for a, b in zip(states, states[1:])]
    total = float(sum(sweeps)) or 1.0
    for (a, b), sweep in zip(zip(states, states[1:]), sweeps):
        n = max(1, int(round(count * sweep / total)))
        for j in range(n):
            q = interpolate(scene.space, a, b, j / n)
            ax.add_patch(MplPolygon(robot_outline(scene, q), closed=True, fill=False,
                                    ec=color, lw=0.5, alpha=0.6))
    ax.add_patch(MplPolygon(robot_outline(scene, states[-1]), closed=True, fill=False,
                            ec=color, lw=0.8, alpha=0.9))


def save_figure(fig, path) -> None:
    fig.savefig(path, dpi=130, bbox_inches="tight")


def new_figure(scene: Scene):
    ext = np.asarray(scene.workspace.max[:2]) - np.asarray(scene.workspace.min[:2])
    w = 6.0
    h = max(2.0, min(12.0, w * ext[1] / ext[0]))
    fig = Figure(figsize=(w, h))
    ax = fig.subplots()
    return fig, ax
