"""The scene loader's rigid-body parts: a rotating robot's poses and mesh shapes.

``robot: {polygon: [...], rotates: true}`` makes the robot a rigid body whose states
carry an orientation: ``start``/``goal`` are ``[x, y, theta]`` (SE(2)) or
``[x, y, z, qx, qy, qz, qw]`` (SE(3), a unit quaternion in OMPL's order; given within
1e-6 of unit length and normalised).  ``mesh: {file: F, frame: file|assimp, origin: ...}``
is a triangle mesh (:mod:`benchmarks.world.meshes`) as an obstacle or as the robot;
``origin`` (robot only) is the mesh point that is the robot's reference point, a vector
or ``vertex-mean`` (OMPL.app's robot centre).  In a planar scene a mesh maps to the
plane by its footprint: an obstacle becomes the footprint's convex pieces (polygons),
the robot the footprint's outline (holes filled; a footprint in separate parts is
refused, :func:`robot_mesh`).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..errors import SceneError
from .fields import FieldReader, join_field, type_name
from .limits import LoadLimits
from .meshes import MeshFrame, MeshShape, footprint_polygons, load_mesh, shifted, vertex_mean
from .scene import PolygonShape

#: how far a unit quaternion may be from unit length as written
QUATERNION_TOLERANCE = 1e-6
#: a planar mesh robot's footprint: gaps up to this fraction of its size are closed
JOIN_FRACTION = 0.01
#: what the robot's reference point of a mesh may be named as
VERTEX_MEAN = "vertex-mean"


def state_length(dim: int, rotates: bool) -> int:
    """How many numbers a start or goal has: 2/3 translating, 3 (SE(2)) or 7 (SE(3))."""
    if not rotates:
        return dim
    return 3 if dim == 2 else 7


def parse_pose(r: FieldReader, value, field: str, dim: int, rotates: bool):
    """A start or goal: its position and, for a rotating robot, its orientation."""
    if not rotates:
        return r.vector(value, field, dim)
    n = state_length(dim, rotates)
    what = "[x, y, theta]" if dim == 2 else "[x, y, z, qx, qy, qz, qw]"
    if not isinstance(value, list) or len(value) != n:
        got = f"{len(value)} numbers" if isinstance(value, list) else type_name(value)
        r.fail(field, f"a rotating robot's pose is {n} numbers {what}, got {got}")
        return None
    q = [r.number(v, f"{field}[{i}]") for i, v in enumerate(value)]
    if any(v is None for v in q):
        return None
    if rotates and dim == 3:
        norm = math.sqrt(sum(v * v for v in q[3:]))
        if abs(norm - 1.0) > QUATERNION_TOLERANCE:
            r.fail(field, f"(qx, qy, qz, qw) is not a unit quaternion (norm {norm:.6g})")
            return None
        q = (*q[:3], *(v / norm for v in q[3:]))
    return tuple(float(v) for v in q)


def _mesh_block(r: FieldReader, inner, field: str, *, robot: bool):
    keys = {"file": True, "frame": False}
    if robot:
        keys["origin"] = False
    m = r.mapping(inner, field, keys)
    if m is None:
        return None
    file = r.string(m["file"], join_field(field, "file"))
    frame = m.get("frame", MeshFrame.FILE.value)
    if frame not in {f.value for f in MeshFrame}:
        r.fail(join_field(field, "frame"), f"expected one of "
               f"{', '.join(f.value for f in MeshFrame)}, got {frame!r}")
        return None
    return (file, MeshFrame(frame), m.get("origin")) if file else None


def _read(r: FieldReader, file: str, field: str, frame: MeshFrame, base: Path,
          limits: LoadLimits) -> MeshShape | None:
    try:
        return load_mesh(base, file, r.path, join_field(field, "file"), frame, limits)
    except SceneError as e:
        r.problems.extend(e.problems)
        return None


def robot_mesh(r: FieldReader, inner, dim: int, base: Path, limits: LoadLimits):
    """The robot's shape from its ``mesh`` block: a 3D mesh about its origin, or in a
    planar scene ``(the footprint's outline as a polygon (holes filled), the mesh's
    z-range)``.  A footprint in parts has its gaps narrower than :data:`JOIN_FRACTION`
    of its size closed (a morphological closing: the robot only grows, so no colliding
    motion becomes free; OMPL.app's ``Barriers`` robot is three boxes 0.07-0.17 apart);
    parts farther apart are refused (one polygon per robot)."""
    block = _mesh_block(r, inner, "robot.mesh", robot=True)
    if block is None:
        return None
    file, frame, origin = block
    mesh = _read(r, file, "robot.mesh", frame, base, limits)
    if mesh is None:
        return None
    if origin is None:
        offset = np.zeros(3)
    elif origin == VERTEX_MEAN:
        offset = vertex_mean(mesh)
    else:
        vec = r.vector(origin, "robot.mesh.origin", 3)
        if vec is None:
            return None
        offset = np.asarray(vec)
    mesh = shifted(mesh, offset)
    if dim == 3:
        return mesh
    parts = footprint_polygons(mesh)
    if not parts:
        r.fail("robot.mesh", f"{file}: the mesh's footprint on the plane is empty")
        return None
    if len(parts) > 1:  # gaps under 1% of the size closed: a bigger robot (conservative)
        import shapely

        union = shapely.unary_union(parts)
        x0, y0, x1, y1 = union.bounds
        eps = JOIN_FRACTION / 2 * max(x1 - x0, y1 - y0)
        joined = union.buffer(eps, join_style="mitre").buffer(-eps, join_style="mitre")
        parts = [p for p in getattr(joined, "geoms", [joined]) if p.area > 0]
        if len(parts) != 1:
            r.fail("robot.mesh", f"{file}: the footprint has {len(parts)} separate parts "
                   "(a robot is one body)")
            return None
    outline = np.asarray(parts[0].exterior.coords)[:-1]
    z = np.asarray(mesh.vertices)[:, 2]
    return (PolygonShape(tuple((float(x), float(y)) for x, y in outline)),
            (float(z.min()), float(z.max())))


def obstacle_mesh(r: FieldReader, inner, field: str, dim: int, base: Path,
                  limits: LoadLimits, robot_z: tuple[float, float] | None):
    """An obstacle's ``mesh`` block: the mesh (3D), or in a planar scene the convex
    pieces of its footprint over the robot's z-range ``robot_z`` (a tuple of
    polygons: the obstacle list takes them all)."""
    block = _mesh_block(r, inner, field, robot=False)
    if block is None:
        return None
    file, frame, _ = block
    mesh = _read(r, file, field, frame, base, limits)
    if mesh is None or dim == 3:
        return mesh
    from .shapes import convex_parts

    pieces = []
    for poly in footprint_polygons(mesh, robot_z):
        pieces.extend(PolygonShape(tuple((float(x), float(y)) for x, y in piece))
                      for piece in convex_parts(poly))
    if not pieces:
        r.fail(field, f"{file}: no triangle of the mesh meets the robot's height")
        return None
    return tuple(pieces)


def rigid_problems(r: FieldReader, rotates: bool, moving, agents, human) -> None:
    """What a rotating robot does not support yet: moving obstacles, agents, walks."""
    if not rotates:
        return
    for key, value in (("moving_obstacles", moving), ("agents", agents), ("human", human)):
        if value:
            r.fail(key, "not supported with a rotating robot (robot.rotates: true): the "
                   "dynamic execution loop drives a translating robot")


def read_rotates(r: FieldReader, value) -> tuple[object, bool]:
    """Split ``rotates`` off the robot block: (the shape block, rotates)."""
    if not isinstance(value, dict) or "rotates" not in value:
        return value, False
    rest = {k: v for k, v in value.items() if k != "rotates"}
    flag = value["rotates"]
    if not isinstance(flag, bool):
        r.fail("robot.rotates", f"expected true or false, got {type_name(flag)}")
        return rest, False
    return rest, flag
