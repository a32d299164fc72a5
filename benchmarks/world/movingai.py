"""MovingAI grid benchmarks (.map + .scen) as grid scenes.

Format: N. Sturtevant, "Benchmarks for Grid-Based Pathfinding", IEEE Trans. CIAIG 4(2),
2012 (see ``scenes/movingai/README.md``).  A map cell (x, y), with (0, 0) at the upper
left, becomes the unit square ``[x, x+1] x [H-1-y, H-y]`` of the workspace
``[0, W] x [0, H]``; scenario start and goal are cell centres.  The robot is a small
square (half-size :data:`ROBOT_HALF_SIZE`, under half a cell), so an octile move between
free cell centres that does not cut a corner keeps the robot clear of blocked cells,
and the scenario's optimal length is the reference length of the scene.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from ..errors import FieldProblem, SceneError
from .limits import DEFAULT_LIMITS, LoadLimits, read_text_limited
from .scene import BLOCKED_CHARS, FREE_CHARS, Grid, PolygonShape, Robot, Scene, Workspace

ROBOT_HALF_SIZE = 0.2


@dataclass(frozen=True)
class Scenario:
    """One line of a .scen file."""

    line: int
    bucket: int
    map_name: str
    width: int
    height: int
    start: tuple[int, int]
    goal: tuple[int, int]
    optimal_length: float

    @property
    def reachable(self) -> bool:
        """A length of 0 with start != goal marks an unreachable pair."""
        return self.optimal_length > 0 or self.start == self.goal


def read_map(path, limits: LoadLimits = DEFAULT_LIMITS) -> tuple[str, ...]:
    """Rows of a .map file, top row first; validates header, sizes and characters."""
    p = str(path)
    text = read_text_limited(Path(path), limits, "map file", limits.map_file_bytes)
    lines = text.splitlines()
    header: dict[str, str] = {}
    i = 0
    while i < len(lines) and lines[i].strip() != "map":
        parts = lines[i].split()
        if len(parts) == 2:
            header[parts[0]] = parts[1]
        elif parts:
            raise SceneError(FieldProblem(p, f"line {i + 1}", "unreadable header line "
                                                "(expected 'NAME VALUE'; not a MovingAI map)"))
        i += 1
    if i == len(lines):
        raise SceneError(FieldProblem(p, "header", "no 'map' line (not a MovingAI map)"))
    try:
        height, width = int(header["height"]), int(header["width"])
    except KeyError as e:
        raise SceneError(FieldProblem(p, f"header.{e.args[0]}", "missing")) from None
    except ValueError:
        raise SceneError(FieldProblem(p, "header", "height and width must be integers")) from None
    if height <= 0 or width <= 0:
        raise SceneError(FieldProblem(p, "header", f"empty map ({width}x{height})"))
    if height * width > limits.max_grid_cells:
        raise SceneError(FieldProblem(p, "header", f"{width}x{height} cells exceed the limit of "
                                              f"{limits.max_grid_cells:,} cells"))
    rows = lines[i + 1:i + 1 + height]
    if len(rows) != height:
        raise SceneError(FieldProblem(p, "map", f"{len(rows)} rows, the header says {height}"))
    allowed = BLOCKED_CHARS | FREE_CHARS
    for k, row in enumerate(rows):
        if len(row) != width:
            raise SceneError(FieldProblem(p, f"line {i + 2 + k}",
                                     f"has {len(row)} cells, the header says width {width}"))
        bad = set(row) - allowed
        if bad:
            raise SceneError(FieldProblem(p, f"line {i + 2 + k}",
                                     f"unknown cell character {sorted(bad)[0]!r}"))
    return tuple(rows)


def read_scen(path, limits: LoadLimits = DEFAULT_LIMITS) -> list[Scenario]:
    """Scenario lines of a ``version 1`` .scen file."""
    p = str(path)
    lines = read_text_limited(Path(path), limits, "scenario file").splitlines()
    if not lines or lines[0].split() not in (["version", "1"], ["version", "1.0"]):
        raise SceneError(FieldProblem(p, "line 1", "expected 'version 1'"))
    out = []
    for n, line in enumerate(lines[1:], start=2):
        if not line.strip():
            continue
        cols = line.split("\t") if "\t" in line else line.split()
        if len(cols) != 9:
            raise SceneError(FieldProblem(p, f"line {n}", f"expected 9 columns, got {len(cols)}"))
        try:
            b, w, h, sx, sy, gx, gy = (int(cols[k]) for k in (0, 2, 3, 4, 5, 6, 7))
            opt = float(cols[8])
        except ValueError:
            raise SceneError(FieldProblem(p, f"line {n}", "non-numeric column")) from None
        out.append(Scenario(n, b, cols[1], w, h, (sx, sy), (gx, gy), opt))
    return out


def map_for(scen_path) -> Path:
    """The .map file a .scen file belongs to: the same name without ``.scen``."""
    scen_path = Path(scen_path)
    return scen_path.with_name(scen_path.name.removesuffix(".scen"))


def scenes_from_scen(scen_path, buckets=None, limits: LoadLimits = DEFAULT_LIMITS,
                     include_unreachable: bool = True) -> list[Scene]:
    """One grid scene per scenario line (optionally only the given buckets).

    Scenes are named ``<map>-b<bucket>-l<line>`` and carry the scenario's optimal
    length as ``reference_length`` (0 for an unreachable pair, tagged ``unreachable``).
    """
    scen_path = Path(scen_path)
    map_path = map_for(scen_path)
    if not map_path.exists():
        raise SceneError(FieldProblem(str(scen_path), "map",
                                 f"referenced map {map_path.name} not found"))
    rows = read_map(map_path, limits)
    height, width = len(rows), len(rows[0])
    grid = Grid((0.0, 0.0), 1.0, rows, map_path.name)
    h = ROBOT_HALF_SIZE
    robot = Robot(PolygonShape(((-h, -h), (h, -h), (h, h), (-h, h))))
    ws = Workspace((0.0, 0.0), (float(width), float(height)))
    wanted = None if buckets is None else set(buckets)
    scenes = []
    stem = map_path.stem
    for sc in read_scen(scen_path, limits):
        if wanted is not None and sc.bucket not in wanted:
            continue
        if not sc.reachable and not include_unreachable:
            continue
        where = f"line {sc.line}"
        if (sc.width, sc.height) != (width, height):
            raise SceneError(FieldProblem(str(scen_path), where,
                                     f"map size {sc.width}x{sc.height} != {width}x{height}"))
        for label, (x, y) in (("start", sc.start), ("goal", sc.goal)):
            if not (0 <= x < width and 0 <= y < height):
                raise SceneError(FieldProblem(str(scen_path), where,
                                              f"{label} ({x}, {y}) off the map"))
            if rows[y][x] in BLOCKED_CHARS:
                raise SceneError(FieldProblem(str(scen_path), where,
                                              f"{label} ({x}, {y}) is blocked"))
        tags = ("movingai", stem, f"map:{stem}", f"bucket:{sc.bucket}",
                f"line:{sc.line}") + (() if sc.reachable else ("unreachable",))
        scenes.append(Scene(
            name=f"{stem}-b{sc.bucket}-l{sc.line}",
            description=f"MovingAI {map_path.name} scenario line {sc.line} (bucket {sc.bucket})",
            tags=tags, workspace=ws, robot=robot,
            start=grid.cell_center(*sc.start), goal=grid.cell_center(*sc.goal),
            grid=grid, reference_length=sc.optimal_length, path=f"{scen_path}#{sc.line}",
        ))
    return scenes
