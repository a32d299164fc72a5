"""``benchmark check PATH...``: validate scene files and folders, list every problem."""

from __future__ import annotations

import sys
from pathlib import Path

from ..errors import SceneError
from ..world.loader import load_scene
from ..world.scenesets import is_pedestrian_file, iter_scene_files


def add_parser(sub, name: str) -> None:
    p = sub.add_parser(name, help="validate scene files or folders",
                       description="Validate scene files (.yaml), MovingAI scenario files "
                                   "(.scen) and pedestrian trajectory files (.txt, the ETH/UCY "
                                   "format: one line per bad row), or every such file under a "
                                   "folder, and print every "
                                   "problem found as 'FILE: FIELD: PROBLEM'. A 2D scene with "
                                   "moving obstacles must also be solvable: the space-time "
                                   "oracle must find a certified arrival within 60 s, and no "
                                   "moving obstacle may move faster than 3 m/s unless its "
                                   "trajectory declares max_speed; each moving obstacle's "
                                   "fastest speed is printed, and whether a blind robot "
                                   "driving the static shortest path at full speed is hit "
                                   "(if not, the scene is a control: it needs no avoidance). "
                                   "Exit code 2 if any file has a problem.")
    p.add_argument("paths", nargs="+", metavar="PATH", help="scene files or folders")
    p.add_argument("-q", "--quiet", action="store_true", help="print problems only")


def check_file(path: Path) -> tuple[list[str], str]:
    """Problems of one file, one line each (empty when the file is valid), and what the
    check found worth saying of a valid one (each moving obstacle's fastest speed)."""
    try:
        if path.suffix == ".scen":
            from ..world.movingai import scenes_from_scen

            scenes_from_scen(path)
            return [], ""
        if is_pedestrian_file(path):
            return [], _episodes_said(path)
        if path.suffix == ".cfg":
            return [], _cfg_said(path)
        scene = load_scene(path)
        if scene.agents:
            from ..world.blind import blind_drive

            said = (f"{len(scene.agents)} agents react (Social Force): no space-time "
                    f"oracle, arrival is scored against the static shortest path; "
                    f"{blind_drive(scene).describe()}")
            return [], "; ".join(x for x in (speeds(scene), said) if x)
        if scene.is_dynamic and scene.dim == 2:
            from ..world.blind import blind_drive

            said = "; ".join(x for x in (speeds(scene), blind_drive(scene).describe()) if x)
            return _oracle_problems(path, scene), said
        return [], speeds(scene)
    except SceneError as e:
        return [str(p) for p in e.problems], ""


def _cfg_said(path: Path) -> str:
    """An OMPL.app problem: its space, its ``.path`` reference, the planners it names."""
    from ..world.omplapp import load_cfg, registry_planners

    scene = load_cfg(path)
    known, unknown = registry_planners(scene)
    ref = (f"its .path certified, reference {scene.reference_length:.2f} m"
           if scene.reference_length is not None else
           "no reference (no .path beside it, or it did not certify)")
    said = f"{scene.space.value}, {len(scene.obstacles)} obstacle pieces; {ref}"
    if known or unknown:
        said += f"; [planner]: {', '.join(known) or 'none'} in the registry"
        said += f", not: {', '.join(unknown)}" if unknown else ""
    return said


def _episodes_said(path: Path) -> str:
    from ..world.pedestrians import episodes, read_tracks

    ok, skipped = episodes(path)
    reasons: dict[str, int] = {}
    for why in skipped.values():
        key = why.split(" (")[0].split(" of pedestrian")[0]
        key = "too short" if key.startswith("travels") else key
        reasons[key] = reasons.get(key, 0) + 1
    left = "; ".join(f"{n} {why}" for why, n in sorted(reasons.items()))
    return (f"{len(read_tracks(path))} pedestrians, {len(ok)} episodes"
            + (f" (left out: {left})" if left else ""))


def speeds(scene) -> str:
    """Each moving obstacle's fastest speed, in the order of the scene's list."""
    if not scene.moving_obstacles:
        return ""
    fastest = [m.trajectory.fastest for m in scene.moving_obstacles]
    return "fastest moving obstacle speeds (m/s): " + " ".join(f"{v:.2f}" for v in fastest)


def _check_all(files: list[Path]):
    """``check_file`` of every file, in order; on several cores, in worker processes
    (the space-time oracle of a dynamic scene takes about half a second)."""
    import multiprocessing
    import os

    jobs = min(len(files), os.cpu_count() or 1)
    if jobs < 2:
        yield from map(check_file, files)
        return
    with multiprocessing.get_context("fork").Pool(jobs) as pool:
        yield from pool.imap(check_file, files, chunksize=1)


def _oracle_problems(path: Path, scene) -> list[str]:
    from ..world.oracle import earliest_arrival

    arrival = earliest_arrival(scene)
    if arrival.solvable:
        return []
    why = ("no arrival" if arrival.time_s == float("inf") else
           f"the oracle's path ({arrival.time_s:.1f} s) failed the exact swept check")
    return [f"{path}: moving_obstacles: not shown solvable: {why} within 60 s at "
            f"{arrival.resolution_m:.3f} m and {arrival.step_s:g} s steps (space-time oracle)"]


def run(args) -> int:
    files = list(iter_scene_files(args.paths))
    bad = 0
    for f, (problems, said) in zip(files, _check_all(files)):
        if problems:
            bad += 1
            for line in problems:
                print(line, file=sys.stderr)
        elif not args.quiet:
            print(f"{f}: ok" + (f"; {said}" if said else ""))
    if not args.quiet:
        print(f"checked {len(files)} file(s): {len(files) - bad} ok, {bad} with problems")
    return 2 if bad else 0
