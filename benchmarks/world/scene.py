"""The scene model: workspace, robot, start/goal, static and moving obstacles.

A :class:`Scene` is an immutable value (frozen dataclasses holding tuples), so two
scenes compare equal exactly when every field does; the file a scene came from is
carried along but excluded from comparison.  Loading and validation live in
:mod:`benchmarks.world.loader`; this module only describes the data and turns it back into
plain YAML-ready dictionaries (:func:`scene_to_dict`).

Coordinates are metres in a right-handed frame; 2D scenes use (x, y), 3D scenes
(x, y, z).  The workspace bounds apply to the robot's reference point (they are the
bounds of the OMPL state space); obstacles may extend past them.
"""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import dataclass, field

import numpy as np
from shapely.geometry import Polygon as ShapelyPolygon

from .meshes import MeshShape
from .moving import MAX_SPEED_MPS, TRAJECTORY_MODES, Agent, Trajectory  # noqa: F401 (re-exported)
from .sensing import MISREAD_RATES, Sensor  # noqa: F401 (re-exported)

Vec = tuple[float, ...]

#: Characters of a grid layer (MovingAI convention) that block the robot, and those free.
BLOCKED_CHARS, FREE_CHARS = frozenset("@OTW"), frozenset(".GS")
_ROWS = "\x00rows\x00"  # content_hash: where the grid's rows go in its text


@dataclass(frozen=True)
class PolygonShape:
    """A simple 2D polygon (convex or not, no holes), vertices in order."""

    vertices: tuple[Vec, ...]
    dim = 2
    kind = "polygon"

    def outline(self) -> np.ndarray:
        return np.asarray(self.vertices, dtype=float)

    def to_dict(self) -> dict:
        return {"polygon": [list(v) for v in self.vertices]}


@dataclass(frozen=True)
class RectangleShape:
    """An axis-aligned 2D rectangle ``[min, max]``."""

    min: Vec
    max: Vec
    dim = 2
    kind = "rectangle"

    def outline(self) -> np.ndarray:
        (x0, y0), (x1, y1) = self.min, self.max
        return np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], dtype=float)

    def to_dict(self) -> dict:
        return {"rectangle": {"min": list(self.min), "max": list(self.max)}}


@dataclass(frozen=True)
class CircleShape:
    """A 2D disc, represented for collision as a circumscribed regular polygon.

    ``tolerance`` is the largest distance between the polygon's boundary and the
    circle: the polygon contains the disc (it is conservative) and is at most
    ``tolerance`` larger anywhere.
    """

    center: Vec
    radius: float
    tolerance: float = 0.01
    dim = 2
    kind = "circle"

    def segments(self) -> int:
        # circumscribed n-gon: apothem r, circumradius r / cos(pi/n) <= r + tol
        n = math.ceil(math.pi / math.acos(self.radius / (self.radius + self.tolerance)))
        return max(n, 8)

    def outline(self) -> np.ndarray:
        n = self.segments()
        big = self.radius / math.cos(math.pi / n)
        ang = 2 * math.pi * np.arange(n) / n
        return np.c_[self.center[0] + big * np.cos(ang), self.center[1] + big * np.sin(ang)]

    def to_dict(self) -> dict:
        return {"circle": {"center": list(self.center), "radius": self.radius,
                           "tolerance": self.tolerance}}


@dataclass(frozen=True)
class BoxShape:
    """An axis-aligned 3D box ``[min, max]``."""

    min: Vec
    max: Vec
    dim = 3
    kind = "box"

    def points(self) -> np.ndarray:
        lo, hi = self.min, self.max
        return np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])
                         for z in (lo[2], hi[2])], dtype=float)

    def to_dict(self) -> dict:
        return {"box": {"min": list(self.min), "max": list(self.max)}}


@dataclass(frozen=True)
class ConvexShape:
    """The convex hull of a 3D point set."""

    point_set: tuple[Vec, ...]
    dim = 3
    kind = "convex"

    def points(self) -> np.ndarray:
        from .shapes import hull_3d

        return hull_3d(np.asarray(self.point_set, dtype=float))[0]

    def to_dict(self) -> dict:
        return {"convex": [list(p) for p in self.point_set]}


Shape = PolygonShape | RectangleShape | CircleShape | BoxShape | ConvexShape | MeshShape


def shape_polygon(shape: Shape) -> ShapelyPolygon:
    """The 2D shape as a shapely polygon (circles as their circumscribed polygon)."""
    return ShapelyPolygon(shape.outline())


def shape_points(shape: Shape) -> np.ndarray:
    """Vertices of the shape: the 2D outline, or the 3D convex point set."""
    return shape.outline() if shape.dim == 2 else shape.points()


@dataclass(frozen=True)
class Workspace:
    """Axis-aligned bounds of the robot's reference point."""

    min: Vec
    max: Vec

    @property
    def dim(self) -> int:
        return len(self.min)

    @property
    def extent(self) -> np.ndarray:
        return np.asarray(self.max) - np.asarray(self.min)

    def contains(self, q) -> bool:
        q = np.asarray(q, dtype=float)
        return bool(np.all(q >= np.asarray(self.min)) and np.all(q <= np.asarray(self.max)))


@dataclass(frozen=True)
class Robot:
    """The robot's shape around its reference point (the origin of these coordinates).

    2D: a simple polygon.  3D: a box of the given size centred on the reference point,
    a convex point set, or a triangle mesh (:class:`~benchmarks.world.meshes.MeshShape`).
    ``rotates``: a rigid body whose states carry an orientation (SE(2): ``[x, y, theta]``;
    SE(3): ``[x, y, z, qx, qy, qz, qw]``, a unit quaternion in OMPL's order); otherwise
    it translates (R^2, R^3) and the shape keeps its orientation.
    """

    shape: PolygonShape | BoxShape | ConvexShape | MeshShape
    rotates: bool = False

    @property
    def dim(self) -> int:
        return self.shape.dim

    def points(self) -> np.ndarray:
        return shape_points(self.shape)

    def to_dict(self) -> dict:
        if isinstance(self.shape, BoxShape):
            size = np.asarray(self.shape.max) - np.asarray(self.shape.min)
            out = {"box": [float(s) for s in size]}
        else:
            out = self.shape.to_dict()
        return {**out, "rotates": True} if self.rotates else out

    def min_width(self) -> float:
        from .shapes import width_2d

        if self.dim == 2:
            return width_2d(self.points())
        return float(np.ptp(self.points(), axis=0).min())


@dataclass(frozen=True)
class Grid:
    """An occupancy-grid layer: ``rows[0]`` is the top row (MovingAI convention).

    Cell (col, row) covers ``[ox + col*s, ox + (col+1)*s] x [oy + (H-1-row)*s,
    oy + (H-row)*s]`` where ``(ox, oy)`` is ``origin`` (the lower-left corner), ``s``
    the cell size and ``H`` the number of rows.  ``source`` is the referenced
    MovingAI .map file as written in the scene, if any.
    """

    origin: Vec
    cell_size: float
    rows: tuple[str, ...]
    source: str | None = field(default=None, compare=False)

    @property
    def shape(self) -> tuple[int, int]:
        return len(self.rows), len(self.rows[0]) if self.rows else 0

    def blocked(self) -> np.ndarray:
        """Boolean array (rows, cols), True where the cell blocks; row 0 on top (from the
        rows' bytes at once); computed once per grid and read-only (a map's scenes share
        their grid, and a run's child inherits the array its runner computed)."""
        if "_blocked" not in self.__dict__:
            table = np.zeros(256, dtype=bool)
            table[[ord(c) for c in BLOCKED_CHARS]] = True
            data = "".join(self.rows).encode("latin-1", errors="replace")
            arr = table[np.frombuffer(data, dtype=np.uint8)].reshape(len(self.rows), -1)
            arr.flags.writeable = False
            self.__dict__["_blocked"] = arr  # a frozen dataclass: set past __setattr__
        return self.__dict__["_blocked"]

    def layer(self):
        """The grid as a :class:`potplan.globalmap.ours.raster_layers.OccupancyLayer` (x-major, y
        up)."""
        from potplan.globalmap.ours.raster_layers import OccupancyLayer

        return OccupancyLayer(self.blocked()[::-1].T, tuple(self.origin), self.cell_size)

    def cell_center(self, col: int, row: int) -> Vec:
        h = len(self.rows)
        s = self.cell_size
        return (self.origin[0] + (col + 0.5) * s, self.origin[1] + (h - row - 0.5) * s)

    def to_dict(self) -> dict:
        d: dict = {"origin": list(self.origin), "cell_size": self.cell_size}
        if self.source:
            d["map"] = self.source
        else:
            d["rows"] = list(self.rows)
        return d


def grid_rectangles(grid: Grid) -> list[tuple[float, float, float, float]]:
    """Blocked cells merged into few rectangles ``(x0, y0, x1, y1)`` whose union is
    exactly the blocked cells (:func:`benchmarks.world.shapes.cell_rectangles`, the
    judge's own: potplan's layer code is not used to build what certifies it)."""
    from .shapes import cell_rectangles

    rects = cell_rectangles(grid.blocked()[::-1].T, grid.origin, grid.cell_size)
    return [tuple(r) for r in rects.tolist()]




@dataclass(frozen=True)
class MovingObstacle:
    """A shape (in its own frame) translated along a trajectory.

    ``present`` is the closed time interval ``(from, until)`` during which the obstacle
    exists (a pedestrian of a recorded sequence between its first and last frame); None:
    always.  Outside it the obstacle is nowhere: nothing collides with it, nobody sees it.
    """

    shape: Shape
    trajectory: Trajectory
    present: tuple[float, float] | None = None

    def points_at(self, t: float) -> np.ndarray:
        return shape_points(self.shape) + self.trajectory.position(t)

    def present_at(self, t: float) -> bool:
        return self.present is None or self.present[0] <= t <= self.present[1]

    def present_mask(self, times) -> np.ndarray:
        """:meth:`present_at` at many times at once."""
        ts = np.asarray(times, dtype=float)
        if self.present is None:
            return np.ones(ts.shape, dtype=bool)
        return (ts >= self.present[0]) & (ts <= self.present[1])

    def present_during(self, t0: float, t1: float) -> tuple[float, float] | None:
        """The part of ``[t0, t1]`` the obstacle exists in (None if it is absent all of it)."""
        if self.present is None:
            return t0, t1
        a, b = max(t0, self.present[0]), min(t1, self.present[1])
        return (a, b) if a <= b else None

    def to_dict(self) -> dict:
        out = {"shape": self.shape.to_dict(), "trajectory": self.trajectory.to_dict()}
        if self.present is not None:
            out["present"] = list(self.present)
        return out



@dataclass(frozen=True)
class BenchmarkDefaults:
    """An imported problem's own benchmark settings (OMPL.app's ``[benchmark]`` and
    ``[planner]``), used unless the command line says otherwise: time limit (s), memory
    limit (MB), runs, and the OMPL planner names it lists."""

    time_limit_s: float | None = None
    mem_limit_mb: int | None = None
    run_count: int | None = None
    planners: tuple[str, ...] = ()


@dataclass(frozen=True)
class Scene:
    """One planning problem.  See ``scenes/README.md`` for the file format.

    ``agents`` : pedestrians that react (:class:`Agent`; simulated by the loop: no oracle).
    ``human`` : how a person walked it (a crowd episode's replaced pedestrian, start at
    t = 0 to goal), replayed as the ``human`` row; None: no one did.
    """

    name: str
    workspace: Workspace
    robot: Robot
    start: Vec
    goal: Vec
    version: int = 1
    description: str = ""
    tags: tuple[str, ...] = ()
    obstacles: tuple[Shape, ...] = ()
    grid: Grid | None = None
    moving_obstacles: tuple[MovingObstacle, ...] = ()
    sensor: Sensor | None = None
    reference_length: float | None = None
    human: Trajectory | None = None
    agents: tuple[Agent, ...] = ()
    path: str | None = field(default=None, compare=False)
    benchmark: BenchmarkDefaults | None = field(default=None, compare=False)

    @property
    def dim(self) -> int:
        return self.workspace.dim

    @property
    def is_dynamic(self) -> bool:
        return bool(self.moving_obstacles or self.agents)

    @property
    def rotates(self) -> bool:
        """A rigid body with orientation (SE(2)/SE(3) states, :attr:`Robot.rotates`)."""
        return self.robot.rotates

    @property
    def space(self):
        """The robot's state space (:class:`benchmarks.world.poses.Space`)."""
        from .poses import Space

        return Space.of(self.dim, self.robot.rotates)

    @property
    def has_meshes(self) -> bool:
        """Whether any obstacle (or the robot) is a triangle mesh (3D scenes only: a
        planar problem's meshes are their footprints' polygons)."""
        return isinstance(self.robot.shape, MeshShape) or any(
            isinstance(o, MeshShape) for o in self.obstacles)

    def planning_geometry(self, t: float = 0.0, *, moving: bool = True):
        """The paper's planner inputs (:class:`potplan.PlanningGeometry`) for this scene.

        A grid layer becomes a :class:`potplan.globalmap.ours.raster_layers.OccupancyLayer`
        (grown by raster operations on an aligned planner grid;
        :meth:`potplan.globalmap.pipeline.PlanningGeometry.polygons` gives its merged
        blocked rectangles); moving obstacles are taken at time ``t`` (left
        out with ``moving=False``).
        """
        from potplan.globalmap.pipeline import PlanningGeometry

        obstacles = [shape_points(o) for o in self.obstacles]
        hint, layers = None, ()
        if self.grid is not None:
            layers = (self.grid.layer(),)
            if tuple(self.grid.origin) == tuple(self.workspace.min):
                hint = self.grid.cell_size
        if moving:
            obstacles += [m.points_at(t) for m in self.moving_obstacles if m.present_at(t)]
        return PlanningGeometry(tuple(obstacles), self.robot.points(),
                                tuple(self.workspace.min), tuple(self.workspace.max), hint,
                                layers)


def scene_to_dict(scene: Scene) -> dict:
    """The scene as plain YAML-ready data (:func:`benchmarks.world.loader.parse_scene`
    inverts it)."""
    d: dict = {
        "name": scene.name,
        "version": scene.version,
        "description": scene.description,
        "tags": list(scene.tags),
        "workspace": {"min": list(scene.workspace.min), "max": list(scene.workspace.max)},
        "robot": scene.robot.to_dict(),
        "start": list(scene.start),
        "goal": list(scene.goal),
        "obstacles": [o.to_dict() for o in scene.obstacles],
    }
    if scene.grid is not None:
        d["grid"] = scene.grid.to_dict()
    if scene.moving_obstacles:
        d["moving_obstacles"] = [m.to_dict() for m in scene.moving_obstacles]
    if scene.sensor is not None:
        d["sensor"] = scene.sensor.to_dict()
    if scene.reference_length is not None:
        d["reference_length"] = scene.reference_length
    if scene.human is not None:
        d["human"] = scene.human.to_dict()
    if scene.agents:
        d["agents"] = [a.to_dict() for a in scene.agents]
    return d


def content_hash(scene: Scene) -> str:
    """Twelve hex digits of the scene's content: every field that changes a run (grid
    rows inlined even when they come from a map file; not the file's path or name).  The
    rows' JSON text is built once per grid (a corpus's scenarios of a map share it)."""
    d = scene_to_dict(scene)
    d.pop("name", None)
    if scene.grid is not None:
        d["grid"] = {**scene.grid.to_dict(), "rows": _ROWS}
        d["grid"].pop("map", None)
    digests = [s.sha256 for s in (scene.robot.shape, *scene.obstacles)
               if isinstance(s, MeshShape)]
    if digests:  # a mesh stands in the scene by its file name: its content counts
        d["mesh_sha256"] = digests
    text = json.dumps(d, sort_keys=True, separators=(",", ":"), default=float)
    head, rows, tail = text.partition(json.dumps(_ROWS))
    h = hashlib.sha256(head.encode())
    if rows:  # the text json.dumps writes for the rows inline, hashed in its place
        g = scene.grid.__dict__
        h.update(g.get("_rows") or g.setdefault("_rows", json.dumps(
            list(scene.grid.rows), separators=(",", ":")).encode()))
    h.update(tail.encode())
    return h.hexdigest()[:12]
