"""Triangle meshes of robots and worlds (COLLADA, STL, OBJ, PLY) for rigid-body scenes.

A scene names a mesh as ``mesh: {file: env.dae}``; the file resolves inside the folder
of the file that names it (as ``grid.map`` does) and is read with ``trimesh`` (COLLADA
through ``pycollada``).  What a hostile or broken file can do is bounded before and
after reading: its size (:attr:`~benchmarks.world.limits.LoadLimits.max_file_bytes`),
XML entity declarations in COLLADA (refused unread: no entity expansion), the number of
faces (:attr:`~benchmarks.world.limits.LoadLimits.max_mesh_faces`), and every vertex
finite.  Every failure is a :class:`~benchmarks.errors.SceneError` naming file and field.

Frames. ``frame: file`` (the default) takes the coordinates as written, node transforms
applied.  ``frame: assimp`` turns them as Assimp, and so OMPL.app, reads the file: a
COLLADA document declaring ``Z_UP`` (or ``X_UP``) is rotated to Assimp's Y-up frame
(``Z_UP``: (x, y, z) -> (x, z, -y)); the OMPL.app importer uses it, so its problems'
start, goal and bounds hold as OMPL.app states them.

Planar problems use 3D meshes as OMPL.app does (the robot moves in the plane z = 0):
they map to the plane by their **footprint**, the union of the triangles projected on
z = 0, of the world's triangles whose z-range overlaps the robot's (a triangle entirely
above or below the robot cannot touch it).  The footprint is conservative against
OMPL.app's own mesh-against-mesh check: robot and world footprints that do not overlap
cannot touch in 3D; it also counts the inside of a closed mesh as solid (OMPL.app's BVH
check tests surfaces only).
"""

from __future__ import annotations

import enum
import hashlib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import FieldProblem, SceneError
from .limits import DEFAULT_LIMITS, LoadLimits, map_allowed

#: file endings the loader reads (trimesh's names for them)
MESH_TYPES = {".dae": "dae", ".stl": "stl", ".obj": "obj", ".ply": "ply"}


class MeshFrame(str, enum.Enum):
    """How a mesh file's coordinates are taken (see the module docstring)."""

    FILE = "file"
    ASSIMP = "assimp"


# Assimp's ColladaLoader: a document's up axis turned to +Y (row-major, acting on columns)
_TO_Y_UP = {
    "Z_UP": np.array([[1.0, 0, 0], [0, 0, 1.0], [0, -1.0, 0]]),
    "X_UP": np.array([[0, -1.0, 0], [1.0, 0, 0], [0, 0, 1.0]]),
}


@dataclass(frozen=True)
class MeshShape:
    """A triangle mesh obstacle of a 3D scene (or a 3D robot's mesh).

    ``file`` as the scene wrote it, ``frame`` how it was read, ``sha256`` of the file's
    bytes (what two scenes compare by); ``vertices`` (n, 3) and ``faces`` (m, 3) arrays,
    read-only, not compared (the digest stands for them).
    """

    file: str
    sha256: str
    frame: MeshFrame = MeshFrame.FILE
    vertices: np.ndarray = field(default=None, compare=False, repr=False)
    faces: np.ndarray = field(default=None, compare=False, repr=False)
    dim = 3
    kind = "mesh"

    def points(self) -> np.ndarray:
        return self.vertices

    def to_dict(self) -> dict:
        m = {"file": self.file}
        if self.frame is not MeshFrame.FILE:
            m["frame"] = self.frame.value
        return {"mesh": m}

    @property
    def radius(self) -> float:
        """The largest distance of a vertex from the origin (the reference point)."""
        return float(np.linalg.norm(self.vertices, axis=1).max())


def _problem(path, field_name: str, message: str) -> SceneError:
    return SceneError(FieldProblem(str(path), field_name, message))


def resolve_mesh(base: Path, reference: str, path: str, field_name: str) -> Path:
    """The mesh file a scene at ``path`` (folder ``base``) names; refused outside the
    scene's folder tree and the scenes folder, or with an ending the loader cannot read."""
    if not map_allowed(base, reference):
        raise _problem(path, field_name, f"{reference!r} is outside the scene's folder")
    target = Path(base) / reference
    if target.suffix.lower() not in MESH_TYPES:
        raise _problem(path, field_name, f"{reference!r}: a mesh must be one of "
                       f"{', '.join(sorted(MESH_TYPES))}")
    return target


def _read_bytes(target: Path, limits: LoadLimits, field_name: str) -> bytes:
    try:
        size = target.stat().st_size
    except FileNotFoundError:
        raise _problem(target, field_name, "mesh file not found") from None
    except OSError as e:
        raise _problem(target, field_name, f"cannot read: {e.strerror}") from None
    if size > limits.max_file_bytes:
        raise _problem(target, field_name, f"{size:,} bytes is over the limit of "
                       f"{limits.max_file_bytes:,} bytes")
    try:
        return target.read_bytes()
    except OSError as e:
        raise _problem(target, field_name, f"cannot read: {e.strerror}") from None


def _up_axis(data: bytes) -> str:
    head = data[:4096].decode("utf-8", "replace")
    for axis in ("X_UP", "Y_UP", "Z_UP"):
        if f">{axis}<" in head.replace(" ", ""):
            return axis
    return "Y_UP"


def _parse(data: bytes, file_type: str, target: Path, field_name: str):
    import io

    import trimesh

    if file_type == "dae" and b"<!ENTITY" in data:
        raise _problem(target, field_name, "COLLADA with XML entity declarations is refused")
    try:
        loaded = trimesh.load(io.BytesIO(data), file_type=file_type, force="mesh",
                              process=False)
    except Exception as e:  # noqa: BLE001 (any reader error: a broken file, one line)
        first = str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__
        raise _problem(target, field_name, f"not a readable {file_type} mesh: {first}"
                       ) from None
    vertices = np.asarray(getattr(loaded, "vertices", ()), dtype=float).reshape(-1, 3)
    faces = np.asarray(getattr(loaded, "faces", ()), dtype=np.int64).reshape(-1, 3)
    return vertices, faces


def load_mesh(base: Path, reference: str, path: str, field_name: str,
              frame: MeshFrame = MeshFrame.FILE,
              limits: LoadLimits = DEFAULT_LIMITS) -> MeshShape:
    """Read the mesh file ``reference`` named in ``field_name`` of the scene at ``path``.

    Raises
    ------
    SceneError
        One problem naming the mesh file and the field: missing, unreadable, too large,
        over the face limit, empty, non-finite vertices, faces naming absent vertices.
    """
    target = resolve_mesh(base, reference, path, field_name)
    data = _read_bytes(target, limits, field_name)
    file_type = MESH_TYPES[target.suffix.lower()]
    vertices, faces = _parse(data, file_type, target, field_name)
    if len(faces) == 0:
        raise _problem(target, field_name, "the mesh has no triangles")
    if len(faces) > limits.max_mesh_faces:
        raise _problem(target, field_name, f"{len(faces):,} triangles is over the limit of "
                       f"{limits.max_mesh_faces:,}")
    if not np.isfinite(vertices).all():
        raise _problem(target, field_name, "a vertex coordinate is not a finite number")
    if faces.min() < 0 or faces.max() >= len(vertices):
        raise _problem(target, field_name, "a triangle names a vertex the mesh lacks")
    if frame is MeshFrame.ASSIMP and file_type == "dae":
        turn = _TO_Y_UP.get(_up_axis(data))
        if turn is not None:
            vertices = vertices @ turn.T
    vertices.setflags(write=False)
    faces.setflags(write=False)
    return MeshShape(reference, hashlib.sha256(data).hexdigest(), frame, vertices, faces)


def vertex_mean(mesh: MeshShape) -> np.ndarray:
    """The mean of the distinct vertices (OMPL.app's robot centre,
    ``RigidBodyGeometry::getRobotCenter`` over Assimp's joined vertices)."""
    return np.unique(np.asarray(mesh.vertices), axis=0).mean(axis=0)


def shifted(mesh: MeshShape, offset) -> MeshShape:
    """The mesh with ``offset`` subtracted from every vertex (a robot about its centre)."""
    v = np.asarray(mesh.vertices) - np.asarray(offset, dtype=float)
    v.setflags(write=False)
    return MeshShape(mesh.file, mesh.sha256, mesh.frame, v, mesh.faces)


def footprint(mesh: MeshShape, z_range: tuple[float, float] | None = None):
    """The union of the mesh's triangles projected on z = 0 (a shapely geometry), only of
    the triangles whose z-range meets ``z_range`` (all of them with None).  Triangles
    seen edge-on (vertical walls) count as their projected segment, thickened by a
    millionth of the mesh's size so the union keeps them."""
    import shapely

    tri = np.asarray(mesh.vertices)[np.asarray(mesh.faces)]  # (m, 3, 3)
    if z_range is not None:
        zlo, zhi = tri[:, :, 2].min(axis=1), tri[:, :, 2].max(axis=1)
        tri = tri[(zhi >= z_range[0]) & (zlo <= z_range[1])]
    if len(tri) == 0:
        return shapely.Polygon()
    xy = tri[:, :, :2]
    u, v = xy[:, 1] - xy[:, 0], xy[:, 2] - xy[:, 0]
    area = 0.5 * np.abs(u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0])
    scale = float(np.ptp(xy.reshape(-1, 2), axis=0).max()) or 1.0
    flat = area > 1e-12 * scale * scale
    polys = shapely.polygons(np.concatenate([xy[flat], xy[flat][:, :1]], axis=1))
    edge_on = []
    for t in xy[~flat]:
        pair = max(((a, b) for a in range(3) for b in range(a + 1, 3)),
                   key=lambda ab: float(np.linalg.norm(t[ab[0]] - t[ab[1]])))
        seg = shapely.LineString([t[pair[0]], t[pair[1]]])
        if seg.length > 0:
            edge_on.append(seg.buffer(1e-6 * scale, cap_style="flat", quad_segs=1))
    return shapely.unary_union(list(polys) + edge_on).buffer(0)


def footprint_polygons(mesh: MeshShape, z_range=None) -> list:
    """:func:`footprint` as a list of shapely polygons (holes kept), largest first."""
    geom = footprint(mesh, z_range)
    parts = list(getattr(geom, "geoms", [geom]))
    parts = [p for p in parts if p.geom_type == "Polygon" and p.area > 0]
    return sorted(parts, key=lambda p: -p.area)


def z_span(mesh: MeshShape) -> tuple[float, float]:
    z = np.asarray(mesh.vertices)[:, 2]
    return float(z.min()), float(z.max())

