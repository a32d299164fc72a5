"""Load and validate scene files (YAML), reporting every problem with its field path.

``load_scene(path)`` returns a :class:`~benchmarks.world.scene.Scene` or raises
:class:`~benchmarks.errors.SceneError` whose ``problems`` list every problem found,
each printable as one line: ``scenes/x.yaml: obstacles[3].polygon: self-intersecting``.
Only safe YAML loading is used.  Files larger than :attr:`LoadLimits.max_file_bytes`
are refused before they are read, and grid layers larger than
:attr:`LoadLimits.max_grid_cells` before their rows are allocated.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import yaml

from potplan.problem import Perception

from ..errors import FieldProblem, SceneError
from .fields import AXES, FieldReader, join_field, simple_polygon, type_name
from .limits import DEFAULT_LIMITS, LoadLimits, map_allowed, read_text_limited
from .loader_rigid import obstacle_mesh, parse_pose, read_rotates, rigid_problems, robot_mesh
from .moving import parse_agents, parse_human, parse_present, parse_trajectory
from .scene import (
    BLOCKED_CHARS,
    FREE_CHARS,
    MISREAD_RATES,
    BoxShape,
    CircleShape,
    ConvexShape,
    Grid,
    MovingObstacle,
    PolygonShape,
    RectangleShape,
    Robot,
    Scene,
    Sensor,
    Workspace,
    scene_to_dict,
)

SCENE_FORMAT_VERSION = 1
# the C implementation of PyYAML's safe loader when available (same rules, faster)
_SAFE_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
_SAFE_DUMPER = getattr(yaml, "CSafeDumper", yaml.SafeDumper)



_TOP_KEYS = {
    "name": True,
    "version": False,
    "description": False,
    "tags": False,
    "workspace": True,
    "robot": True,
    "start": True,
    "goal": True,
    "obstacles": False,
    "grid": False,
    "moving_obstacles": False,
    "sensor": False,
    "reference_length": False,
    "human": False,
    "agents": False,
}
_SHAPES_2D = ("polygon", "rectangle", "circle")
_SHAPES_3D = ("box", "convex")


def _shape(r: FieldReader, value, field: str, dim: int, mesh=None):
    """One shape; with ``mesh`` (``(base, limits, robot_z)``) also a ``mesh`` block,
    which in a planar scene gives a tuple of polygons (its footprint's pieces)."""
    tagged = r.one_of(value, field, _SHAPES_2D + _SHAPES_3D + (("mesh",) if mesh else ()))
    if tagged is None:
        return None
    kind, inner = tagged
    f = join_field(field, kind)
    if kind == "mesh":
        return obstacle_mesh(r, inner, f, dim, *mesh)
    if (kind in _SHAPES_2D) != (dim == 2):
        r.fail(f, f"a {3 if dim == 2 else 2}D shape in a {dim}D scene")
        return None
    if kind == "polygon":
        pts = r.points(inner, f, 2, 3)
        if pts is None or not simple_polygon(r, pts, f):
            return None
        return PolygonShape(tuple(pts))
    if kind in ("rectangle", "box"):
        m = r.mapping(inner, f, {"min": True, "max": True})
        if m is None:
            return None
        lo, hi = r.vector(m["min"], f + ".min", dim), r.vector(m["max"], f + ".max", dim)
        if lo is None or hi is None:
            return None
        for k in range(dim):
            if hi[k] <= lo[k]:
                r.fail(f, f"zero area: max.{AXES[k]} <= min.{AXES[k]}")
                return None
        return RectangleShape(lo, hi) if kind == "rectangle" else BoxShape(lo, hi)
    if kind == "circle":
        m = r.mapping(inner, f, {"center": True, "radius": True, "tolerance": False})
        if m is None:
            return None
        c = r.vector(m["center"], f + ".center", 2)
        rad = r.number(m["radius"], f + ".radius", positive=True)
        tol = r.number(m.get("tolerance", 0.01), f + ".tolerance", positive=True)
        if c is None or rad is None or tol is None:
            return None
        return CircleShape(c, rad, tol)
    # convex 3D point set
    pts = r.points(inner, f, 3, 4)
    if pts is None:
        return None
    from .shapes import hull_3d

    try:
        hull_3d(np.asarray(pts))
    except ValueError:
        r.fail(f, "zero volume (the points are coplanar)")
        return None
    return ConvexShape(tuple(pts))


def _robot(r: FieldReader, value, dim: int, base: Path, limits: LoadLimits):
    """(the robot or None, the z-range of a planar robot's mesh or None)."""
    value, rotates = read_rotates(r, value)
    shape = _robot_shape(r, value, dim, base, limits)
    z_range = None
    if isinstance(shape, tuple):  # a planar mesh robot: (footprint polygon, z-range)
        shape, z_range = shape
    return (None if shape is None else Robot(shape, rotates)), z_range


def _robot_shape(r: FieldReader, value, dim: int, base: Path, limits: LoadLimits):
    choices = ("polygon", "mesh") if dim == 2 else ("box", "convex", "mesh")
    tagged = r.one_of(value, "robot", ("polygon", "box", "convex", "mesh"))
    if tagged is None:
        return None
    kind, inner = tagged
    f = f"robot.{kind}"
    if kind == "mesh":
        return robot_mesh(r, inner, dim, base, limits)
    if kind not in choices:
        r.fail(f, f"a {'3' if dim == 2 else '2'}D robot in a {dim}D scene")
        return None
    if kind == "polygon":
        pts = r.points(inner, f, 2, 3)
        if pts is None or not simple_polygon(r, pts, f):
            return None
        return PolygonShape(tuple(pts))
    if kind == "box":
        size = r.vector(inner, f, 3)
        if size is None:
            return None
        if min(size) <= 0:
            r.fail(f, "every box size must be > 0")
            return None
        half = tuple(s / 2 for s in size)
        return BoxShape(tuple(-h for h in half), half)
    return _shape(r, {"convex": inner}, "robot", dim)


def _workspace(r: FieldReader, value) -> Workspace | None:
    m = r.mapping(value, "workspace", {"min": True, "max": True})
    if m is None:
        return None
    lo = r.vector(m["min"], "workspace.min", None)
    hi = r.vector(m["max"], "workspace.max", None)
    if lo is None or hi is None:
        return None
    if len(lo) != len(hi):
        r.fail("workspace", f"min has {len(lo)} coordinates and max has {len(hi)} (2D/3D mismatch)")
        return None
    for k in range(len(lo)):
        if hi[k] <= lo[k]:
            r.fail("workspace", f"empty: max.{AXES[k]} <= min.{AXES[k]}")
            return None
    return Workspace(lo, hi)


def _grid(r: FieldReader, value, base: Path, limits: LoadLimits) -> Grid | None:
    m = r.mapping(value, "grid", {"origin": True, "cell_size": True, "rows": False, "map": False})
    if m is None:
        return None
    origin = r.vector(m["origin"], "grid.origin", 2)
    size = r.number(m["cell_size"], "grid.cell_size", positive=True)
    if ("rows" in m) == ("map" in m):
        r.fail("grid", "needs exactly one of 'rows' or 'map'")
        return None
    source = None
    if "map" in m:
        source = r.string(m["map"], "grid.map")
        if source is None:
            return None
        from .movingai import read_map

        if not map_allowed(base, source):
            r.fail("grid.map", f"{source!r} lies outside the scene's folder and the scenes "
                               "folder; a scene may only reference maps inside them")
            return None
        try:
            rows = read_map(base / source, limits)
        except SceneError as e:
            # report at the scene's field, naming the referenced file
            r.fail("grid.map", e.problems[0].message if e.path == str(base / source)
                   else str(e.problems[0]))
            return None
    else:
        rows = m["rows"]
        if not isinstance(rows, list) or not rows:
            r.fail("grid.rows", "expected a non-empty list of strings")
            return None
        if not all(isinstance(row, str) for row in rows):
            r.fail("grid.rows", "every row must be a string")
            return None
        width = len(rows[0])
        if len(rows) * width > limits.max_grid_cells:
            r.fail("grid.rows", f"{width}x{len(rows)} cells exceed the limit of "
                   f"{limits.max_grid_cells:,} cells")
            return None
        for i, row in enumerate(rows):
            if len(row) != width:
                r.fail(f"grid.rows[{i}]", f"has {len(row)} cells, row 0 has {width} "
                       "(rows of unequal length)")
                return None
            bad = set(row) - BLOCKED_CHARS - FREE_CHARS
            if bad:
                r.fail(f"grid.rows[{i}]", f"unknown cell character {sorted(bad)[0]!r} "
                       f"(free: {''.join(sorted(FREE_CHARS))}, blocked: "
                       f"{''.join(sorted(BLOCKED_CHARS))})")
                return None
    if origin is None or size is None:
        return None
    return Grid(origin, size, tuple(rows), source)


def _sensor(r: FieldReader, value) -> Sensor | None:
    m = r.mapping(value, "sensor", dict.fromkeys(("beams", "max_range", "beam_width_deg",
                                                  "noise_sigma", "guard", "perception",
                                                  "latency_s", *MISREAD_RATES), False))
    if m is None:
        return None
    d = Sensor()
    beams = r.integer(m.get("beams", d.beams), "sensor.beams", minimum=1)
    rng = r.number(m.get("max_range", d.max_range), "sensor.max_range", positive=True)
    width = r.number(m.get("beam_width_deg", d.beam_width_deg), "sensor.beam_width_deg",
                     positive=True)
    sigma = r.number(m.get("noise_sigma", d.noise_sigma), "sensor.noise_sigma", nonneg=True)
    rates = []
    for k in MISREAD_RATES:
        v = r.number(m.get(k, 0.0), f"sensor.{k}", nonneg=True)
        if v is not None and v > 1:
            r.fail(f"sensor.{k}", f"is a probability, must be at most 1 (got {v:g})")
            v = None
        rates.append(v)
    guard = m.get("guard", True)
    if not isinstance(guard, bool):
        r.fail("sensor.guard", f"expected true or false, got {type_name(guard)}")
        return None
    names = [p.value for p in Perception]
    perception = m.get("perception")
    if perception is not None and perception not in names:
        r.fail("sensor.perception", f"expected one of {', '.join(names)}, got {perception!r}")
    latency = r.number(m.get("latency_s", 0.0), "sensor.latency_s", nonneg=True)
    if None in (beams, rng, width, sigma, latency, *rates) or \
            perception not in (None, *names):
        return None
    return Sensor(beams, rng, width, sigma, *rates, guard, perception and Perception(perception),
                  latency)


def parse_scene(data, path: str = "<scene>", *, base: Path | None = None,
                limits: LoadLimits = DEFAULT_LIMITS, check_collisions: bool = True) -> Scene:
    """Validate plain data (as from YAML) and build a :class:`Scene`.

    Parameters
    ----------
    data : object
        The parsed YAML document.
    path : str
        File name used in error messages.
    base : Path, optional
        Folder that relative references (``grid.map``) resolve against.
    limits : LoadLimits
    check_collisions : bool
        Also check that the robot at start and goal overlaps no obstacle (needs the
        collision world; off only for the round-trip of a scene being built).

    Raises
    ------
    SceneError
        Listing every problem found.
    """
    r = FieldReader(path)
    base = base if base is not None else Path(path).parent
    if not isinstance(data, dict):
        r.fail("", f"expected a mapping at the top level, got {type_name(data)}")
        raise SceneError(r.problems)
    m = r.mapping(data, "", _TOP_KEYS)
    if m is None:
        raise SceneError(r.problems)

    name = r.string(m["name"], "name")
    version = r.integer(m.get("version", SCENE_FORMAT_VERSION), "version", minimum=1)
    if version is not None and version > SCENE_FORMAT_VERSION:
        r.fail("version", f"format version {version} is newer than this suite reads "
               f"({SCENE_FORMAT_VERSION})")
    description = r.string(m.get("description", ""), "description")
    tags = m.get("tags", [])
    if not isinstance(tags, list) or not all(isinstance(t, str) for t in tags):
        r.fail("tags", "expected a list of strings")
        tags = []
    ws = _workspace(r, m["workspace"])
    if ws is None:
        raise SceneError(r.problems)
    dim = ws.dim
    robot, robot_z = _robot(r, m["robot"], dim, base, limits)
    rotates = robot is not None and robot.rotates
    start = parse_pose(r, m["start"], "start", dim, rotates)
    goal = parse_pose(r, m["goal"], "goal", dim, rotates)
    for label, q in (("start", start), ("goal", goal)):
        if q is not None and not ws.contains(q[:dim]):
            r.fail(label, f"{list(q[:dim])} is outside the workspace "
                   f"{list(ws.min)}..{list(ws.max)}")

    obstacles = []
    raw_obs = m.get("obstacles", [])
    if not isinstance(raw_obs, list):
        r.fail("obstacles", f"expected a list, got {type_name(raw_obs)}")
        raw_obs = []
    for i, o in enumerate(raw_obs):
        shape = _shape(r, o, f"obstacles[{i}]", dim, (base, limits, robot_z))
        if isinstance(shape, tuple):  # a planar mesh: its footprint's pieces
            obstacles.extend(shape)
        elif shape is not None:
            obstacles.append(shape)

    grid = None
    if "grid" in m:
        if dim != 2:
            r.fail("grid", "grid layers are 2D; this scene is 3D")
        else:
            grid = _grid(r, m["grid"], base, limits)

    moving = []
    raw_mov = m.get("moving_obstacles", [])
    if not isinstance(raw_mov, list):
        r.fail("moving_obstacles", f"expected a list, got {type_name(raw_mov)}")
        raw_mov = []
    for i, mo in enumerate(raw_mov):
        f = f"moving_obstacles[{i}]"
        mm = r.mapping(mo, f, {"shape": True, "trajectory": True, "present": False})
        if mm is None:
            continue
        shape = _shape(r, mm["shape"], f + ".shape", dim)
        traj = parse_trajectory(r, mm["trajectory"], f + ".trajectory", dim)
        present = (parse_present(r, mm["present"], f + ".present") if "present" in mm
                   else None)
        if shape is not None and traj is not None and present is not False:
            moving.append(MovingObstacle(shape, traj, present))

    sensor = _sensor(r, m["sensor"]) if "sensor" in m else None
    ref = None
    if m.get("reference_length") is not None:
        ref = r.number(m["reference_length"], "reference_length", nonneg=True)

    human = parse_human(r, m["human"], dim, start, goal) if "human" in m else None
    agents = parse_agents(r, m["agents"], dim) if "agents" in m else ()
    rigid_problems(r, rotates, moving or raw_mov, agents, human)

    if r.problems:
        raise SceneError(r.problems)
    scene = Scene(
        name=name, version=version, description=description, tags=tuple(tags),
        workspace=ws, robot=robot, start=start, goal=goal, obstacles=tuple(obstacles),
        grid=grid, moving_obstacles=tuple(moving), sensor=sensor, reference_length=ref,
        human=human, agents=agents, path=path,
    )
    if check_collisions:
        _check_endpoints(r, scene)
        if r.problems:
            raise SceneError(r.problems)
    return scene


def _check_endpoints(r: FieldReader, scene: Scene) -> None:
    """Start and goal must be free for the robot's full shape (at t=0 for moving ones).

    A grid scene without moving obstacles is asked of potplan's compiled exact tests
    first (cheap on a large grid), requiring a clearance of 1e-9; only an end point
    that fails them builds the fcl world, which decides (touching is a collision there)
    and names what it hits.
    """
    from .collision import static_batch_checker
    from .rigid import world_for

    # a grid scene's fcl world is slow to build: the batch tests first
    if scene.grid is not None and not scene.moving_obstacles and not scene.rotates:
        ends = np.array([scene.start, scene.goal], dtype=float)
        if static_batch_checker(scene, tol=-1e-9).states_free(ends).all():
            return
    if scene.agents:
        from .agents import agent_problems

        for f, why in agent_problems(scene):
            r.fail(f, why)
    world = world_for(scene)
    for label in ("start", "goal"):
        q = getattr(scene, label)
        hit = world.first_collision(q, t=0.0)
        if hit is not None:
            r.fail(label, f"the robot at {list(q)} collides with {hit}")


def load_scene(path, limits: LoadLimits = DEFAULT_LIMITS) -> Scene:
    """Load and validate one YAML scene file.

    Raises
    ------
    SceneError
        With one problem per malformed field (file, field path, message).

    Examples
    --------
    >>> import tempfile, pathlib
    >>> f = pathlib.Path(tempfile.mkdtemp()) / "x.yaml"
    >>> _ = f.write_text("name: x\\nworkspace: {min: [0, 0], max: [1, 1]}\\n"
    ...                  "robot: {polygon: [[0, 0], [0.1, 0], [0, 0.1]]}\\n"
    ...                  "start: [0.1, 0.1]\\ngoal: [0.9, 0.9]\\n")
    >>> load_scene(f).dim
    2
    """
    p = Path(path)
    text = read_text_limited(p, limits, "scene file")
    try:
        data = yaml.load(text, Loader=_SAFE_LOADER)
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        where = f" (line {mark.line + 1}, column {mark.column + 1})" if mark else ""
        problem = getattr(e, "problem", None) or str(e).splitlines()[0]
        raise SceneError(FieldProblem(str(p), "", f"not valid YAML{where}: {problem}")) from None
    return parse_scene(data, str(p), base=p.parent, limits=limits)


def dump_scene(scene: Scene) -> str:
    """The scene as YAML text; ``parse_scene(yaml.safe_load(dump_scene(s)))`` equals ``s``."""
    return yaml.dump(scene_to_dict(scene), Dumper=_SAFE_DUMPER, sort_keys=False,
                     default_flow_style=None, width=100)
