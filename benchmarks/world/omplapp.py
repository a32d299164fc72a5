"""OMPL.app problems: ``benchmark run path/to/Maze_planar.cfg`` (or a folder of them).

An OMPL.app problem file is an INI file (``ompl/omplapp``, ``resources/2D`` and
``resources/3D``): ``[problem]`` names the robot and world meshes (COLLADA, read in
Assimp's frame as OMPL.app reads them, :class:`~benchmarks.world.meshes.MeshFrame`), the
start and goal (``start.x``, ``start.y``, ``start.theta`` in the plane; ``start.z`` and
``start.axis.x/y/z`` with ``start.theta`` as an axis and angle in 3D) and the volume
bounds of the robot's reference point; ``[benchmark]`` gives ``time_limit``,
``mem_limit`` and ``run_count``, used for the problem unless the command line says
otherwise; ``[planner]`` names OMPL planners, mapped to the registry where it has them
(:data:`OMPL_NAMES`), the others named in one line.  The robot's reference point is the
mean of its mesh's vertices (OMPL.app's ``RigidBodyGeometry::getRobotCenter``); a planar
problem's meshes map to the plane by their footprint (:mod:`benchmarks.world.meshes`).

A ``.path`` file beside the ``.cfg`` (same stem; one state per line, ``x y theta`` or
``x y z qx qy qz qw``, OMPL's ``PathGeometric::printAsMatrix``) is a known solution: when
the certifier passes it, its reference-point travel becomes the problem's
``reference_length``, an upper bound (else it is ignored, which ``benchmark check``
says).  Kinodynamic problems (``control = ...``) are refused with that reason.

OMPL.app's resources are under Rice University's licence, which forbids redistribution:
the suite ships none of them; point it at your own copy.
"""

from __future__ import annotations

import configparser
import functools
import hashlib
import math
from pathlib import Path

from ..errors import FieldProblem, SceneError
from .limits import DEFAULT_LIMITS, LoadLimits, read_text_limited
from .poses import quat_from_axis_angle, travelled
from .scene import BenchmarkDefaults, Scene

#: OMPL.app's planner names (``[planner]`` keys) -> the registry's names
OMPL_NAMES = {"rrt": "rrt", "rrtconnect": "rrtconnect", "rrtstar": "rrtstar", "prm": "prm",
              "bitstar": "bitstar"}


def is_cfg(path) -> bool:
    return Path(path).suffix == ".cfg"


def _fail(path, field: str, message: str) -> SceneError:
    return SceneError(FieldProblem(str(path), field, message))


def _sections(path: Path, text: str):
    """The ``[problem]`` and ``[benchmark]`` options and the ``[planner]`` names in file
    order (OMPL.app repeats planner keys, e.g. two ``aps=``: a plain INI reader keeps one)."""
    parser = configparser.ConfigParser(strict=False, interpolation=None,
                                       inline_comment_prefixes=("#", ";"))
    try:
        parser.read_string(text, source=str(path))
    except configparser.Error as e:
        raise _fail(path, "", f"not an OMPL.app problem file: {str(e).splitlines()[0]}"
                    ) from None
    if not parser.has_section("problem"):
        raise _fail(path, "[problem]", "missing section")
    planners, section = [], None
    for raw in text.splitlines():
        line = raw.split("#", 1)[0].strip()
        if line.startswith("[") and line.endswith("]"):
            section = line[1:-1].strip()
        elif section == "planner" and "=" in line:
            key = line.split("=", 1)[0].strip()
            if key and "." not in key and key not in planners:
                planners.append(key)
    bench = dict(parser["benchmark"]) if parser.has_section("benchmark") else {}
    return dict(parser["problem"]), bench, tuple(planners)


def _number(path, problem: dict, key: str, default: float | None = None) -> float:
    raw = problem.get(key)
    if raw is None:
        if default is not None:
            return default
        raise _fail(path, f"[problem] {key}", "missing")
    try:
        value = float(raw)
    except ValueError:
        raise _fail(path, f"[problem] {key}", f"expected a number, got {raw!r}") from None
    if not math.isfinite(value):
        raise _fail(path, f"[problem] {key}", "must be finite")
    return value


def _pose(path, problem: dict, which: str, planar: bool) -> list[float]:
    x, y = (_number(path, problem, f"{which}.{a}") for a in "xy")
    theta = _number(path, problem, f"{which}.theta", 0.0)
    if planar:
        return [x, y, theta]
    z = _number(path, problem, f"{which}.z")
    axis = [_number(path, problem, f"{which}.axis.{a}", d) for a, d in zip("xyz", (1, 0, 0))]
    return [x, y, z, *quat_from_axis_angle(axis, theta)]


def _benchmark(path, bench: dict, planners: tuple[str, ...]) -> BenchmarkDefaults:
    def value(key, cast):
        if key not in bench:
            return None
        try:
            v = cast(float(bench[key]))
        except ValueError:
            raise _fail(path, f"[benchmark] {key}", f"expected a number, got {bench[key]!r}"
                        ) from None
        if not v > 0 or not math.isfinite(v):
            raise _fail(path, f"[benchmark] {key}", "must be a positive number")
        return v

    return BenchmarkDefaults(value("time_limit", float), value("mem_limit", int),
                             value("run_count", int), planners)


def scene_data(path: Path, problem: dict) -> dict:
    """The OMPL.app problem as the scene format's plain data (validated by the loader)."""
    for key in ("robot", "world"):
        if not problem.get(key):
            raise _fail(path, f"[problem] {key}", "missing (a mesh file)")
    if problem.get("control"):
        raise _fail(path, "[problem] control", f"{problem['control']!r}: kinodynamic "
                    "problems (OMPL.app's control planning) are not supported")
    planar = "start.z" not in problem
    axes = "xy" if planar else "xyz"
    lo = [_number(path, problem, f"volume.min.{a}") for a in axes]
    hi = [_number(path, problem, f"volume.max.{a}") for a in axes]
    return {
        "name": problem.get("name") or path.stem,
        "description": f"OMPL.app problem {path.name}",
        "tags": ["omplapp", "se2" if planar else "se3"],
        "workspace": {"min": lo, "max": hi},
        "robot": {"mesh": {"file": problem["robot"], "frame": "assimp",
                           "origin": "vertex-mean"}, "rotates": True},
        "start": _pose(path, problem, "start", planar),
        "goal": _pose(path, problem, "goal", planar),
        "obstacles": [{"mesh": {"file": problem["world"], "frame": "assimp"}}],
    }


def read_path_file(path: Path, state_len: int,
                   limits: LoadLimits = DEFAULT_LIMITS) -> list[tuple[float, ...]]:
    """The states of an OMPL ``.path`` file (one per line, ``state_len`` numbers)."""
    text = read_text_limited(path, limits, "path file")
    states = []
    for k, line in enumerate(text.splitlines(), start=1):
        if not line.strip():
            continue
        try:
            values = tuple(float(v) for v in line.split())
        except ValueError:
            raise _fail(path, f"line {k}", "expected numbers") from None
        if len(values) != state_len or not all(math.isfinite(v) for v in values):
            raise _fail(path, f"line {k}", f"expected {state_len} finite numbers")
        states.append(values)
    return states


def load_cfg(path, limits: LoadLimits = DEFAULT_LIMITS) -> Scene:
    """The scene of an OMPL.app problem file (see the module docstring)."""
    path = Path(path)
    text = read_text_limited(path, limits, "problem file")
    beside = path.with_suffix(".path")
    solution = hashlib.sha256(beside.read_bytes()).hexdigest() if beside.is_file() else ""
    return _load(str(path), text, solution, limits)


@functools.lru_cache(maxsize=16)
def _load(path_str: str, text: str, solution: str, limits: LoadLimits) -> Scene:
    """One import per file content (``solution``: the ``.path`` file's digest, part of the
    key; its certification is the costly part)."""
    import dataclasses

    from .loader import parse_scene
    from .rigid import world_for

    del solution  # part of the cache key only
    path = Path(path_str)
    problem, bench, planners = _sections(path, text)
    scene = parse_scene(scene_data(path, problem), str(path), base=path.parent,
                        limits=limits)
    scene = dataclasses.replace(scene, benchmark=_benchmark(path, bench, planners))
    beside = path.with_suffix(".path")
    if beside.is_file():
        states = read_path_file(beside, scene.space.state_len, limits)
        if len(states) >= 2 and world_for(scene).path_valid(states):
            scene = dataclasses.replace(scene, reference_length=travelled(scene.space, states))
        else:
            scene = dataclasses.replace(scene, description=scene.description + (
                f"; its {beside.name} did not certify (no reference)"))
    return scene


def registry_planners(scene: Scene) -> tuple[list[str], list[str]]:
    """(registry names, OMPL names without one) of a problem's ``[planner]`` section."""
    names = scene.benchmark.planners if scene.benchmark is not None else ()
    known = [OMPL_NAMES[n] for n in names if n in OMPL_NAMES]
    return list(dict.fromkeys(known)), [n for n in names if n not in OMPL_NAMES]
