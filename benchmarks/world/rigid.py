"""The certifier of rotating robots and mesh worlds (python-fcl): :class:`RigidWorld`.

A state of a rigid body is a pose (:mod:`benchmarks.world.poses`); a motion between two
states is OMPL's interpolation of the state space (SE(2): x, y linear and theta along the
shorter arc; SE(3): position linear and rotation by slerp).  Both are a translation
linear in ``t`` plus a turn about one axis at a constant rate, so a body point ``p``
follows ``c(t) + R(t) p`` with acceleration at most ``|p| Δ²`` (``Δ`` the total turn).

**Convex pieces (polygon, box and convex robots): a swept-volume enclosure with a
proven bound.**  On a sub-interval of length ``h`` (in ``t``) the linear interpolation
of a point's end positions is within ``|p| (Δh)²/8`` of its true position at every
instant (the interpolation error of a curve whose second derivative is at most
``|p| Δ²``; Peano's kernel), and a point of a convex piece is the same convex
combination of the piece's vertices at every instant, so the volume the piece sweeps
lies in the convex hull of the piece at both ends grown by ``δ = r (Δh)²/8`` (``r`` the
robot's largest vertex distance from its reference point).  The certifier tests that
hull with every edge moved out by δ (2D, :func:`grown_convex`) or grown by the cube of
half-side δ (3D), both containing the δ-grown hull, against the obstacles with fcl;
free proves the sub-interval free, else it bisects.  A pose found in collision at a
bisection point proves the motion collides.  The bisection stops at
``δ <= graze_tol`` (``1e-7`` of the workspace's size) and then calls the motion
colliding: **conservative**, by at most that tolerance (a motion that clears an obstacle
by less is refused).  For a pure translation (``Δ = 0``) the hull is the swept volume
itself: exact, as :class:`~benchmarks.world.collision.CollisionWorld`.

**Mesh robots (3D): conservative advancement with a proven bound.**  Every point moves
at most ``μ = |Δc| + r Δ`` per unit of ``t``; with fcl's exact BVH distance ``d`` between
the posed robot mesh and the world (every static obstacle as triangles), nothing can
touch before ``t + d/μ``; the motion is stepped so, a pose in collision proves it
colliding, and a distance under ``graze_tol`` is called a collision (conservative).
Meshes are surfaces, as in OMPL.app's FCL checker: a robot entirely inside a closed
obstacle mesh does not collide with it.

fcl's ``continuousCollide`` was not used: its conservative-advancement result is a time
of contact within a tolerance with no bound this code could state, and its screw motion
differs from OMPL's SE(3) interpolation whenever translation and rotation axis are not
parallel.
"""

from __future__ import annotations

import math

import fcl
import numpy as np

from .collision import _SOLVER, CollisionWorld, _collide, convex3d, prism
from .meshes import MeshShape
from .poses import Space, interpolate, place, rotation_2d, rotation_3d, turn_angle
from .scene import Scene
from .shapes import hull_2d, small_hull_2d

#: the grazing tolerance as a fraction of the workspace's largest side
GRAZE_FRACTION = 1e-7
#: the cube that encloses the δ-ball in 3D
_CUBE = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], float)


def grown_convex(hull: np.ndarray, delta: float) -> np.ndarray:
    """The convex polygon ``hull`` (counter-clockwise, no collinear vertices) with every
    edge moved out by ``delta`` (mitred corners): it contains the hull grown by the
    δ-disc (each of its half-planes contains it)."""
    e = np.roll(hull, -1, axis=0) - hull
    n = np.stack([e[:, 1], -e[:, 0]], axis=1) / np.linalg.norm(e, axis=1)[:, None]
    c = (n * hull).sum(axis=1) + delta
    n0, c0 = np.roll(n, 1, axis=0), np.roll(c, 1)
    det = n0[:, 0] * n[:, 1] - n0[:, 1] * n[:, 0]
    x = (c0 * n[:, 1] - c * n0[:, 1]) / det
    y = (n0[:, 0] * c - n[:, 0] * c0) / det
    return np.stack([x, y], axis=1)


def world_for(scene: Scene):
    """The certifier of ``scene``: :class:`RigidWorld` for a rotating robot or a mesh,
    else the translating robot's :class:`~benchmarks.world.collision.CollisionWorld`."""
    if scene.rotates or scene.has_meshes:
        return RigidWorld(scene)
    return CollisionWorld(scene)


def _bvh(vertices, faces) -> fcl.BVHModel:
    m = fcl.BVHModel()
    m.beginModel(len(vertices), len(faces))
    m.addSubModel(np.asarray(vertices, float), np.asarray(faces, np.int64))
    m.endModel()
    return m


def _triangles(shape):
    """(vertices, triangles) of a 3D obstacle, for the mesh robot's BVH world."""
    from .shapes import hull_3d

    if isinstance(shape, MeshShape):
        return np.asarray(shape.vertices), np.asarray(shape.faces)
    v, f = hull_3d(shape.points())  # a box's corners or a convex point set
    return v, np.asarray(f)


class RigidWorld(CollisionWorld):
    """Collision queries of a rotating robot (SE(2), SE(3)) or a mesh world.

    States are tuples of the scene's :class:`~benchmarks.world.poses.Space`; the
    interface is :class:`~benchmarks.world.collision.CollisionWorld`'s (``is_valid``,
    ``valid_many``, ``segment_valid``, ``path_valid``, ``clearance``,
    ``first_collision``), static scenes only.  ``sub_intervals`` counts the enclosures
    tested (the certifier's work).
    """

    def __init__(self, scene: Scene):
        if scene.is_dynamic:
            raise ValueError("RigidWorld certifies static scenes (no moving obstacles)")
        super().__init__(scene)
        self.space = scene.space
        self.pos_dim = self.space.position_dim
        self.mesh_robot = isinstance(scene.robot.shape, MeshShape)
        pts = scene.robot.points()
        self.radius = float(np.linalg.norm(pts, axis=1).max())
        self.graze_tol = GRAZE_FRACTION * float(np.max(self.hi - self.lo))
        self.sub_intervals = 0
        if self.mesh_robot:
            rob = scene.robot.shape
            self._robot = [fcl.CollisionObject(_bvh(rob.vertices, rob.faces), fcl.Transform())]
            parts = [_triangles(o) for o in scene.obstacles]
            self._world_mesh = None
            if parts:
                offsets = np.cumsum([0] + [len(v) for v, _ in parts[:-1]])
                verts = np.vstack([v for v, _ in parts])
                faces = np.vstack([np.asarray(f) + k for (_, f), k in zip(parts, offsets)])
                self._world_mesh = fcl.CollisionObject(_bvh(verts, faces), fcl.Transform())

    # -- poses --------------------------------------------------------------------------
    def in_bounds(self, q) -> bool:
        return all(lo <= float(x) <= hi for x, lo, hi in zip(q[: self.pos_dim], self._lo,
                                                             self._hi))

    def _transform(self, q) -> fcl.Transform:
        if self.space is Space.SE2:
            rot = np.eye(3)
            rot[:2, :2] = rotation_2d(q[2])
            return fcl.Transform(rot, [q[0], q[1], 0.0])
        if self.space is Space.SE3:
            return fcl.Transform(rotation_3d(q[3:]), list(q[:3]))
        t = np.zeros(3)
        t[: self.dim] = q
        return fcl.Transform(t)

    def _robot_hits(self, q) -> bool:
        tf = self._transform(q)
        if self.mesh_robot:
            obj = self._robot[0]
            obj.setTransform(tf)
            return self._world_mesh is not None and _collide(obj, self._world_mesh)
        posed = self._posed_pieces(q) if self._raster is not None else self.robot_pieces
        for obj, piece in zip(self._robot, posed):
            obj.setTransform(tf)
            if self._hits_static(obj, piece[:, :2] if self._raster is not None else None):
                return True
        return False

    def is_valid(self, q, t: float = 0.0) -> bool:
        """True when the reference point is in bounds and the robot posed at ``q`` is free."""
        self.state_checks += 1
        return self.in_bounds(q) and not self._robot_hits(q)

    def valid_many(self, states, t: float = 0.0) -> np.ndarray:
        states = np.asarray(states, dtype=float).reshape(-1, self.space.state_len)
        return np.fromiter((self.is_valid(tuple(q)) for q in states), dtype=bool,
                           count=len(states))

    def batch_checker(self):
        return None  # no vectorised tests of a rotating robot: valid_many asks fcl

    def first_collision(self, q, t: float = 0.0) -> str | None:
        if not self.in_bounds(q):
            return "the workspace bounds"
        if not self._robot_hits(q):
            return None
        if self.mesh_robot:
            return "the world mesh"
        if self._raster is not None and any(self._raster.hits(p[:, :2])
                                            for p in self._posed_pieces(q)):
            return "the grid layer"
        tf = self._transform(q)
        for obj in self._robot:
            obj.setTransform(tf)
            for label, sobj in zip(self._labels, self._static):
                if _collide(obj, sobj):
                    return label
        return "an obstacle"

    # -- motions ------------------------------------------------------------------------
    def _posed_pieces(self, q) -> list[np.ndarray]:
        return [place(self.space, piece, q) for piece in self.robot_pieces]

    def _enclosure(self, p0: np.ndarray, p1: np.ndarray, delta: float):
        """(fcl object, 2D vertices or None) of the enclosure of a sub-interval."""
        pts = np.vstack([p0, p1])
        if self.dim == 2:
            hull = np.asarray(small_hull_2d(pts.tolist()), dtype=float)
            if len(hull) < 3:
                hull = hull_2d(np.vstack([pts, pts + 1e-12]))
            if delta > 0:
                hull = grown_convex(hull, delta)
            return fcl.CollisionObject(prism(hull), fcl.Transform()), hull
        pts = (pts[:, None, :] + max(delta, 1e-12) * _CUBE[None]).reshape(-1, 3)
        return fcl.CollisionObject(convex3d(pts), fcl.Transform()), None

    def _enclosure_free(self, a_pieces, b_pieces, delta: float) -> bool:
        self.sub_intervals += 1
        return not any(self._hits_static(*self._enclosure(p0, p1, delta))
                       for p0, p1 in zip(a_pieces, b_pieces))

    def _pieces_motion_free(self, a, b) -> bool:
        turn = turn_angle(self.space, a, b)
        stack = [(0.0, 1.0, self._posed_pieces(a), self._posed_pieces(b))]
        while stack:
            t0, t1, p0, p1 = stack.pop()
            delta = self.radius * (turn * (t1 - t0)) ** 2 / 8.0
            if self._enclosure_free(p0, p1, delta):
                continue
            if delta == 0.0:
                return False  # a translation: the hull is the swept volume, exactly
            tm = 0.5 * (t0 + t1)
            qm = interpolate(self.space, a, b, tm)
            if self._robot_hits(qm):
                return False  # a pose in collision: proven
            if delta <= self.graze_tol:
                return False  # within the grazing tolerance: conservative
            pm = self._posed_pieces(qm)
            stack.append((tm, t1, pm, p1))
            stack.append((t0, tm, p0, pm))
        return True

    def _mesh_distance(self, q) -> float:
        obj = self._robot[0]
        obj.setTransform(self._transform(q))
        if self._world_mesh is None:
            return math.inf
        return float(fcl.distance(obj, self._world_mesh, fcl.DistanceRequest(),
                                  fcl.DistanceResult()))

    def _mesh_motion_free(self, a, b) -> bool:
        speed = (math.dist(a[: self.pos_dim], b[: self.pos_dim])
                 + self.radius * turn_angle(self.space, a, b))
        t = 0.0
        while True:
            q = interpolate(self.space, a, b, t)
            self.sub_intervals += 1
            if self._robot_hits(q):
                return False
            if t >= 1.0 or speed == 0.0:
                return True
            d = self._mesh_distance(q)
            if d <= self.graze_tol:
                return False  # conservative: within the grazing tolerance
            t = min(1.0, t + d / speed)

    def segment_valid(self, q0, q1, t0=None, t1=None) -> bool:
        """OMPL's motion from ``q0`` to ``q1`` is free (see the module docstring:
        exact for translations, conservative within ``graze_tol`` for rotations)."""
        self.segment_checks += 1
        a, b = tuple(map(float, q0)), tuple(map(float, q1))
        if not (self.in_bounds(a) and self.in_bounds(b)):
            return False
        if self._robot_hits(a) or self._robot_hits(b):
            return False
        if self.mesh_robot:
            return self._mesh_motion_free(a, b)
        return self._pieces_motion_free(a, b)

    def segment_valid_at(self, q0, q1, t: float) -> bool:
        return self.segment_valid(q0, q1)

    def path_valid(self, states, times=None) -> bool:
        states = [tuple(map(float, s)) for s in states]
        if len(states) == 1:
            return self.is_valid(states[0])
        return all(self.segment_valid(a, b) for a, b in zip(states, states[1:]))

    def path_valid_at(self, states, t: float) -> bool:
        return self.path_valid(states)

    def with_obstacles(self, polygons):
        raise NotImplementedError("a rotating robot's world has no moving obstacles")

    # -- distances ----------------------------------------------------------------------
    def clearance(self, q, t: float = 0.0) -> float:
        """Distance from the robot posed at ``q`` to the nearest obstacle: GEOS's exact
        polygon distance in 2D (fcl's GJK distance is unreliable between prisms, see
        :meth:`CollisionWorld.clearance`), fcl's in 3D (exact between meshes)."""
        if self.dim == 2:
            return self._clearance_posed_2d(q)
        if self.mesh_robot:
            return max(self._mesh_distance(q), 0.0)
        best = math.inf
        tf = self._transform(q)
        for obj in self._robot:
            obj.setTransform(tf)
            if self._static:
                data = fcl.DistanceData(request=fcl.DistanceRequest(gjk_solver_type=_SOLVER))
                self._manager.distance(obj, data, fcl.defaultDistanceCallback)
                best = min(best, data.result.min_distance)
        return max(best, 0.0)

    def _clearance_posed_2d(self, q) -> float:
        import shapely

        if self._clearance is None:
            from .scene import shape_polygon

            polys = [shape_polygon(o) for o in self.scene.obstacles]
            self._clearance = (shapely.STRtree(polys), polys) if polys else ()
        grid = math.inf
        if self._raster is not None:  # the grid map: its raster, piece by piece
            grid = min(self._raster.clearance(p[:, :2]) for p in self._posed_pieces(q))
        if not self._clearance:
            return grid
        tree, polys = self._clearance
        robot = shapely.Polygon(place(self.space, self.scene.robot.points(), q))
        near = tree.query_nearest(robot, return_distance=True)
        return min(grid, float(near[1][0]) if len(near[1]) else math.inf)
