"""The collision world (python-fcl): exact checks of the robot's shape against a scene.

Every obstacle becomes one or more convex fcl objects in a single broad-phase manager:
non-convex polygons are split into convex pieces (constrained Delaunay, then merged),
2D shapes are extruded to prisms over ``z in [-1, 1]``, 3D boxes are ``fcl.Box``,
convex point sets are ``fcl.Convex`` hulls; a grid layer is tested on its raster
(:mod:`benchmarks.world.raster`: exact, conservative by 1e-12 of the map's size).  The
robot (its polygon placed at the state) is a set of convex fcl objects as well, so a
state is valid when no robot piece overlaps any obstacle.

``segment_valid(q0, q1)`` is exact for a translating robot: the area swept by a convex
piece moving along a segment is the convex hull of the piece at both ends, which is
checked against the obstacles directly (no sampling).  With times ``t0, t1`` it is
exact against moving obstacles too, by sweeping along the relative motion within each
linear piece of the obstacle's trajectory.
"""

from __future__ import annotations

import copy
import math

import fcl
import numpy as np

from .raster import grid_raster, static_batch_checker
from .scene import BoxShape, Scene, shape_polygon
from .shapes import (
    PolygonClearance,
    convex_parts,
    hull_2d,
    hull_3d,
    small_hull_2d,
    width_2d,
)

Z_HALF = 1.0  # half-height of the prisms that stand in for 2D shapes

# fcl's default libccd GJK reports false contacts for long thin convex pairs (the swept
# hull of a robot piece along a long segment, seen in tests/test_collision.py); fcl's
# own GJK implementation answers those correctly.
_SOLVER = fcl.GJKSolverType.GST_INDEP


def _request() -> fcl.CollisionRequest:
    return fcl.CollisionRequest(gjk_solver_type=_SOLVER)


def _collide(a: fcl.CollisionObject, b: fcl.CollisionObject) -> bool:
    return bool(fcl.collide(a, b, _request(), fcl.CollisionResult()))


def _faces_flat(faces) -> np.ndarray:
    out = []
    for f in faces:
        out.append(len(f))
        out.extend(int(i) for i in f)
    return np.asarray(out, dtype=np.int32)


_PRISM_FACES: dict[int, np.ndarray] = {}


def _prism_faces(n: int) -> np.ndarray:
    """The faces of an n-gon prism (bottom, top, sides), flat as fcl wants them."""
    if n not in _PRISM_FACES:
        faces = [list(range(n - 1, -1, -1)), list(range(n, 2 * n))]
        faces += [[i, (i + 1) % n, n + (i + 1) % n, n + i] for i in range(n)]
        _PRISM_FACES[n] = _faces_flat(faces)
    return _PRISM_FACES[n]


def prism(vertices2d) -> fcl.Convex:
    """A convex 2D polygon (counter-clockwise) extruded to ``z in [-1, 1]``."""
    v = np.asarray(vertices2d, dtype=float)
    n = len(v)
    pts = np.empty((2 * n, 3))
    pts[:n, :2], pts[n:, :2] = v, v
    pts[:n, 2], pts[n:, 2] = -Z_HALF, Z_HALF
    return fcl.Convex(pts, n + 2, _prism_faces(n))


def convex3d(points) -> fcl.Convex:
    """The convex hull of a 3D point set as an ``fcl.Convex``."""
    v, f = hull_3d(points)
    return fcl.Convex(v, len(f), _faces_flat(f))


class CollisionWorld:
    """Exact collision queries of the scene's robot against its obstacles.

    Parameters
    ----------
    scene : Scene

    Attributes
    ----------
    state_checks, segment_checks : int
        Number of ``is_valid`` / ``segment_valid`` queries answered so far.

    Examples
    --------
    >>> from benchmarks.world.scene import Scene, Workspace, Robot, PolygonShape, RectangleShape
    >>> sq = PolygonShape(((-0.1, -0.1), (0.1, -0.1), (0.1, 0.1), (-0.1, 0.1)))
    >>> wall = RectangleShape((0.45, 0.0), (0.55, 0.8))
    >>> s = Scene("doc", Workspace((0, 0), (1, 1)), Robot(sq), (0.2, 0.2), (0.8, 0.2),
    ...           obstacles=(wall,))
    >>> w = CollisionWorld(s)
    >>> w.is_valid((0.2, 0.2)), w.is_valid((0.4, 0.2)), w.segment_valid((0.2, 0.2), (0.8, 0.2))
    (True, False, False)
    """

    def __init__(self, scene: Scene):
        self.scene = scene
        self.dim = scene.dim
        self.lo = np.asarray(scene.workspace.min, dtype=float)
        self.hi = np.asarray(scene.workspace.max, dtype=float)
        self._lo, self._hi = self.lo.tolist(), self.hi.tolist()  # floats: per-query tests
        self.state_checks = 0
        self.segment_checks = 0
        self._labels: list[str] = []
        self._static: list[fcl.CollisionObject] = []
        self._piece_widths: list[float] = []
        for i, shape in enumerate(scene.obstacles):
            for geom, width in self._shape_geometries(shape):
                self._add_static(geom, f"obstacles[{i}]", width)
        # a grid map is its raster (benchmarks.world.raster), not one fcl box per run
        self._raster = grid_raster(scene.grid) if scene.grid is not None else None
        if self._raster is not None:
            self._piece_widths.append(scene.grid.cell_size)
        self._manager = fcl.DynamicAABBTreeCollisionManager()
        self._manager.registerObjects(self._static)
        self._manager.setup()
        self._extra: list[fcl.CollisionObject] = []  # fixed obstacles of a snapshot view
        self._batch = None  # potplan's compiled checkers for valid_many, built on demand
        self._clearance = None  # the judge's exact 2D clearance (built on the first query)

        # robot pieces, as vertex arrays around the reference point and as fcl objects
        if self.dim == 2:
            self.robot_pieces = convex_parts(scene.robot.points())
            geoms = [prism(p) for p in self.robot_pieces]
            self.robot_width = max(width_2d(p) for p in self.robot_pieces)
        else:
            self.robot_pieces = [hull_3d(scene.robot.points())[0]]
            geoms = [convex3d(self.robot_pieces[0])]
            self.robot_width = float(np.ptp(self.robot_pieces[0], axis=0).min())
        self._robot = [fcl.CollisionObject(g, fcl.Transform()) for g in geoms]

        # moving obstacles: convex pieces in their own frame
        self._moving: list[list[tuple[np.ndarray, fcl.CollisionObject]]] = []
        for mo in scene.moving_obstacles:
            pieces = []
            if self.dim == 2:
                for p in convex_parts(shape_polygon(mo.shape)):
                    pieces.append((p, fcl.CollisionObject(prism(p), fcl.Transform())))
                    self._piece_widths.append(width_2d(p))
            else:
                pts = hull_3d(mo.shape.points())[0]
                pieces.append((pts, fcl.CollisionObject(convex3d(pts), fcl.Transform())))
                self._piece_widths.append(float(np.ptp(pts, axis=0).min()))
            self._moving.append(pieces)

    # -- construction helpers --------------------------------------------------------
    def _shape_geometries(self, shape):
        if shape.dim == 2:
            for p in convex_parts(shape_polygon(shape)):
                yield prism(p), width_2d(p)
        elif isinstance(shape, BoxShape):
            lo, hi = np.asarray(shape.min), np.asarray(shape.max)
            yield ("box", lo, hi), float((hi - lo).min())
        elif shape.kind == "mesh":  # a surface of triangles (as OMPL.app's FCL checker)
            model = fcl.BVHModel()
            model.beginModel(len(shape.vertices), len(shape.faces))
            model.addSubModel(np.asarray(shape.vertices, float), np.asarray(shape.faces))
            model.endModel()
            yield model, 0.0
        else:
            pts = shape.points()
            yield convex3d(pts), float(np.ptp(pts, axis=0).min())

    def _add_static(self, geom, label: str, width: float) -> None:
        if isinstance(geom, tuple):  # an axis-aligned box
            _, lo, hi = geom
            size = hi - lo
            obj = fcl.CollisionObject(fcl.Box(*size), fcl.Transform((lo + hi) / 2))
        else:
            obj = fcl.CollisionObject(geom, fcl.Transform())
        self._static.append(obj)
        self._labels.append(label)
        self._piece_widths.append(width)

    def _place(self, obj: fcl.CollisionObject, q) -> None:
        t = np.zeros(3)
        t[: self.dim] = q
        obj.setTranslation(t)

    def _hits_static(self, obj: fcl.CollisionObject, points=None) -> bool:
        """``obj`` meets a static obstacle (a grid map's raster: ``points``, its 2D
        vertices)."""
        if self._raster is not None:
            if points is None:
                raise ValueError("a grid world is asked with the placed shape's vertices")
            if self._raster.hits(points):
                return True
        return self._hits_fcl(obj)

    def _hits_fcl(self, obj: fcl.CollisionObject) -> bool:
        hit_extra = any(_collide(obj, e) for e in self._extra)
        if hit_extra or not self._static:
            return hit_extra
        data = fcl.CollisionData(request=_request())
        self._manager.collide(obj, data, fcl.defaultCollisionCallback)
        return bool(data.result.is_collision)

    def with_obstacles(self, polygons) -> CollisionWorld:
        """A view of this world whose moving obstacles are replaced by fixed ``polygons``
        (a snapshot of what a planner observed): static obstacles, robot and bounds are
        shared with this world, nothing of them is rebuilt.  2D polygons."""
        view = copy.copy(self)
        view._moving = []
        view._extra = [fcl.CollisionObject(prism(p), fcl.Transform())
                       for poly in polygons for p in convex_parts(np.asarray(poly)[:, :2])]
        view.state_checks = view.segment_checks = 0
        return view

    # -- queries -----------------------------------------------------------------------
    def in_bounds(self, q) -> bool:
        return all(lo <= float(x) <= hi for x, lo, hi in zip(q, self._lo, self._hi))

    def moving_offsets(self, t: float) -> list[np.ndarray]:
        """Translation of every moving obstacle at time ``t``."""
        return [mo.trajectory.position(t) for mo in self.scene.moving_obstacles]

    def _present(self, t: float):
        """(index, offset, pieces) of every moving obstacle that exists at time ``t``."""
        return [(k, mo.trajectory.position(t), pieces) for k, (mo, pieces)
                in enumerate(zip(self.scene.moving_obstacles, self._moving)) if mo.present_at(t)]

    def is_valid(self, q, t: float = 0.0) -> bool:
        """True when the reference point is in bounds and the robot at ``q`` is free.

        Moving obstacles are taken at time ``t``.
        """
        self.state_checks += 1
        if not self.in_bounds(q):
            return False
        for obj, piece in zip(self._robot, self.robot_pieces):
            self._place(obj, q)
            if self._hits_static(obj, piece[:, :2] + np.asarray(q, dtype=float)[:2]):
                return False
        if self._moving:
            for _, offset, pieces in self._present(t):
                for _, mobj in pieces:
                    self._place(mobj, offset)
                    for obj in self._robot:
                        if _collide(obj, mobj):
                            return False
        return True

    def valid_many(self, states, t: float = 0.0) -> np.ndarray:
        """``is_valid`` for each row of ``states`` (shape (n, dim)).

        Without moving or snapshot obstacles a 2D static map is answered in one
        vectorised batch by the judge's exact tests (:meth:`batch_checker`: the reference
        point against the exact Minkowski sums of the obstacles and grid rectangles with
        the robot, :mod:`benchmarks.world.shapes`); they agree with fcl's answers except
        exactly on contact, where fcl calls touching a collision and the batch calls it
        free.  Otherwise each state is asked of fcl.
        """
        states = np.asarray(states, dtype=float).reshape(-1, self.dim)
        if not self._moving and not self._extra and self.dim == 2:
            self.state_checks += len(states)
            return self.batch_checker().states_free(states)
        return np.fromiter((self.is_valid(q, t) for q in states), dtype=bool, count=len(states))

    def batch_checker(self):
        """The judge's exact state tests of this world's static map (built once,
        :func:`static_batch_checker`)."""
        if self._batch is None:
            self._batch = static_batch_checker(self.scene)
        return self._batch

    def first_collision(self, q, t: float = 0.0) -> str | None:
        """Label of an obstacle the robot at ``q`` overlaps (for messages), else None."""
        if self.in_bounds(q) and self.is_valid(q, t):
            return None  # the broad phase says free: no obstacle to name
        if self._raster is not None and any(self._raster.hits(p[:, :2] + np.asarray(q)[:2])
                                            for p in self.robot_pieces):
            return "the grid layer"
        for obj in self._robot:
            self._place(obj, q)
            for label, sobj in zip(self._labels, self._static):
                if _collide(obj, sobj):
                    return label
            for k, offset, pieces in self._present(t):
                for _, mobj in pieces:
                    self._place(mobj, offset)
                    if _collide(obj, mobj):
                        return f"moving_obstacles[{k}] at t={t:g}"
        return None

    def _swept(self, piece: np.ndarray, a, b) -> fcl.CollisionObject:
        pts = np.vstack([piece + a, piece + b])
        if self.dim == 2:
            hull = small_hull_2d(pts.tolist())
            if len(hull) < 3:  # a degenerate piece cannot happen; keep fcl safe anyway
                hull = hull_2d(np.vstack([pts, pts + 1e-12]))
            return fcl.CollisionObject(prism(hull), fcl.Transform())
        return fcl.CollisionObject(convex3d(pts), fcl.Transform())

    def segment_valid(self, q0, q1, t0: float | None = None, t1: float | None = None) -> bool:
        """Exact check of the robot translating from ``q0`` to ``q1``.

        Without times, only static obstacles are checked.  With ``t0 < t1`` the robot
        moves at constant velocity over that interval and moving obstacles are checked
        exactly as well.
        """
        self.segment_checks += 1
        q0 = np.asarray(q0, dtype=float)
        q1 = np.asarray(q1, dtype=float)
        if not (self.in_bounds(q0) and self.in_bounds(q1)):
            return False  # the workspace is a box, so both ends in bounds => all in
        for piece in self.robot_pieces:
            if self._raster is not None and self._raster.hits_swept(piece, q0, q1):
                return False
            if (self._static or self._extra) and \
                    self._hits_fcl(self._swept(piece, q0, q1)):
                return False
        if t0 is None or not self._moving:
            return True
        if t1 is None or t1 < t0:
            raise ValueError("segment_valid needs t0 <= t1")
        return self._moving_segment_valid(q0, q1, float(t0), float(t1))

    def segment_valid_at(self, q0, q1, t: float) -> bool:
        """Exact check of the robot sweeping ``q0 -> q1`` with moving obstacles frozen at
        time ``t`` (what a replanner sees in a snapshot)."""
        if not self.segment_valid(q0, q1):
            return False
        q0 = np.asarray(q0, dtype=float)
        q1 = np.asarray(q1, dtype=float)
        return not any(self._relative_sweep_hits(pieces, q0 - offset, q1 - offset)
                       for _, offset, pieces in self._present(t))

    def _relative_sweep_hits(self, pieces, ra, rb) -> bool:
        """The robot sweeping ``ra -> rb`` relative to a moving obstacle hits one of its
        pieces (placed at the origin of the obstacle's frame)."""
        for _, mobj in pieces:
            self._place(mobj, np.zeros(self.dim))
            for piece in self.robot_pieces:
                if _collide(self._swept(piece, ra, rb), mobj):
                    return True
        return False

    def moving_segment_valid(self, q0, q1, t0: float, t1: float) -> bool:
        """The robot translating ``q0 -> q1`` during ``[t0, t1]`` meets no moving
        obstacle (the static map is not asked)."""
        return self._moving_segment_valid(np.asarray(q0, float), np.asarray(q1, float),
                                          float(t0), float(t1))

    def _moving_segment_valid(self, q0, q1, t0: float, t1: float) -> bool:
        for mo, pieces in zip(self.scene.moving_obstacles, self._moving):
            during = mo.present_during(t0, t1)  # only while the obstacle exists
            if during is None:
                continue
            for ta, tb in mo.trajectory.linear_pieces(*during):
                def robot_at(t):
                    return q0 if t1 == t0 else q0 + (q1 - q0) * (t - t0) / (t1 - t0)
                # relative motion robot - obstacle is linear on [ta, tb]
                ra = robot_at(ta) - mo.trajectory.position(ta)
                rb = robot_at(tb) - mo.trajectory.position(tb)
                if self._relative_sweep_hits(pieces, ra, rb):
                    return False
        return True

    def path_valid(self, states, times=None) -> bool:
        """Every segment of a polyline valid (with per-vertex times for moving obstacles)."""
        states = np.asarray(states, dtype=float).reshape(-1, self.dim)
        if len(states) == 1:
            return self.is_valid(states[0], 0.0 if times is None else times[0])
        if times is None and not (self._static or self._extra):  # a raster alone: one call
            self.segment_checks += len(states) - 1
            return all(self.in_bounds(q) for q in states) and not (self._raster is not None and
                any(self._raster.path_hits(p, states) for p in self.robot_pieces))
        ts = [None] * len(states) if times is None else times
        return all(self.segment_valid(states[k], states[k + 1], ts[k], ts[k + 1])
                   for k in range(len(states) - 1))

    def path_valid_at(self, states, t: float) -> bool:
        """Every segment valid with the moving obstacles frozen at time ``t`` (a snapshot,
        as ``benchmark plan`` plans on one)."""
        states = np.asarray(states, dtype=float).reshape(-1, self.dim)
        if len(states) == 1:
            return self.is_valid(states[0], t)
        return all(self.segment_valid_at(a, b, t) for a, b in zip(states, states[1:]))

    def clearance(self, q, t: float = 0.0) -> float:
        """Distance from the robot at ``q`` to the nearest obstacle (0 when touching).

        ``inf`` when the scene has no obstacles.  In 2D the distance is GEOS's exact
        polygon distance (``_clearance_2d``): fcl's GJK distance between two prisms
        with parallel faces returns a vertex-to-vertex distance (1.58 m for a 1.5 m gap
        between aligned squares, tests/test_collision_queries.py).  In 3D it is fcl's.
        """
        if self.dim == 2:
            return self._clearance_2d(q, t)
        best = math.inf
        for obj in self._robot:
            self._place(obj, q)
            if self._static:
                req = fcl.DistanceRequest(gjk_solver_type=_SOLVER)
                data = fcl.DistanceData(request=req)
                self._manager.distance(obj, data, fcl.defaultDistanceCallback)
                best = min(best, data.result.min_distance)
            for _, offset, pieces in self._present(t):
                for _, mobj in pieces:
                    self._place(mobj, offset)
                    req = fcl.DistanceRequest(gjk_solver_type=_SOLVER)
                    best = min(best, fcl.distance(obj, mobj, req, fcl.DistanceResult()))
        return max(best, 0.0)

    def clearance_many(self, states) -> np.ndarray:
        """:meth:`clearance` of each state (a 2D grid map alone: one compiled batch)."""
        if self.dim == 2 and not (self._moving or self.scene.obstacles) and self._raster:
            return self._raster.clearance_many(self.robot_pieces, states)
        return np.array([self.clearance(q) for q in np.reshape(states, (-1, self.dim))])

    def _clearance_2d(self, q, t: float) -> float:
        if self._clearance is None:
            polys = [shape_polygon(o) for o in self.scene.obstacles]
            self._clearance = PolygonClearance(polys, self.scene.robot.points())
        movers = [(shape_polygon(self.scene.moving_obstacles[k].shape), offset)
                  for k, offset, _ in self._present(t)]
        best = self._clearance.at(q, movers)
        if self._raster is not None:
            at = np.asarray(q, dtype=float)[:2]
            for piece in self.robot_pieces:
                best = min(best, self._raster.clearance(piece + at, limit=best))
        return best

    def thinnest_feature(self) -> float:
        """A lower bound on the thickness of every C-space obstacle.

        ``O (+) (-R)`` is at least as thick in every direction as any convex piece of
        ``O`` plus any convex piece of ``R``; sampling a segment more finely than this
        cannot step over a C-space obstacle.
        """
        obstacle = min(self._piece_widths) if self._piece_widths else math.inf
        return obstacle + self.robot_width
