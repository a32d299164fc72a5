"""Recorded pedestrian trajectories (the ETH/UCY format) as episodes among real crowds.

Format, as the trajectory-prediction literature distributes the ETH (BIWI: Pellegrini,
Ess, Schindler & van Gool, ICCV 2009) and UCY (Lerner, Chrysanthou & Lischinski,
Eurographics 2007) sequences: one sample per line, ``frame pedestrian_id x y`` separated
by whitespace, positions in metres, a sample every 10 frames = 0.4 s (25 frames a
second, :data:`FRAME_S`).  Any file of that format loads; the shipped ones are in
``scenes/crowds/`` with their README.

An episode follows the protocol of SocNavBench and CrowdNav-style evaluations: one
pedestrian is replaced by the robot (its first position is the robot's start, its last
the goal, its first frame the episode's t = 0; its own walk is the scene's ``human``,
replayed as the ``human`` row), and every other pedestrian is replayed
as a disc of :data:`PEDESTRIAN_RADIUS_M` (interpolated linearly between its samples,
present from its first to its last frame only).  The robot is a disc of the same radius
(a circumscribed polygon, as every circle here).  The recorded scenes give no map of
their walls, so the workspace is the box around every sample of the file plus
:data:`MARGIN_M`, with no static obstacle.

A pedestrian makes an episode when it travels at least :data:`MIN_TRAVEL_M` from its
first to its last sample and the robot at its start overlaps no other pedestrian there
at t = 0 (people walking in groups start side by side); :func:`episodes` lists the
others with the reason.  ``FILE.txt#ID`` names one episode, ``FILE.txt`` all of them.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from potplan.problem import Perception

from ..errors import FieldProblem, SceneError
from .limits import DEFAULT_LIMITS, LoadLimits, read_text_limited
from .scene import (
    CircleShape,
    MovingObstacle,
    PolygonShape,
    Robot,
    Scene,
    Sensor,
    Trajectory,
    Workspace,
)

#: seconds per frame (the datasets' 25 frames a second; a sample every 10 frames)
FRAME_S = 0.04
#: a pedestrian's (and the robot's) disc (m)
PEDESTRIAN_RADIUS_M = 0.3
#: an episode's least distance from start to goal (m)
MIN_TRAVEL_M = 2.0
#: room around the samples (m)
MARGIN_M = 1.0
#: the sensor of an episode: a 5 m range, as a robot's lidar in a crowd (the suite's
#: default 2 m sonar would see a walker 2 s ahead at most); map-based planners perceive
#: the pedestrians through it (``Perception.LIDAR``: partial outlines, occlusion, no
#: identities)
SENSOR_RANGE_M = 5.0
#: how long an episode replays the others: three times the replaced pedestrian's own
#: time plus 10 s, at most the execution loop's 60 s of simulated time (those who appear
#: later are left out: the robot is at the goal or out of time by then)
def horizon_s(human_s: float) -> float:
    return min(3.0 * human_s + 10.0, 60.0)


#: the most sample lines a file may hold
MAX_ROWS = 1_000_000
#: problems listed of one file before the rest are counted
MAX_LISTED = 20


@dataclass(frozen=True)
class Track:
    """One pedestrian's samples: frames (increasing) and positions."""

    ident: int
    frames: np.ndarray
    xy: np.ndarray

    @property
    def travel_m(self) -> float:
        return float(np.linalg.norm(self.xy[-1] - self.xy[0]))


def is_pedestrian_file(path) -> bool:
    return Path(path).suffix == ".txt"


def read_tracks(path, limits: LoadLimits = DEFAULT_LIMITS) -> dict[int, Track]:
    """Every pedestrian's track, validated: each line four finite numbers, frames and
    identities whole and >= 0, a pedestrian's frames strictly increasing.

    Raises
    ------
    SceneError
        With one problem per bad line (the first :data:`MAX_LISTED`, then a count).
    """
    return _read_tracks(str(path), Path(path).stat().st_mtime_ns if Path(path).exists()
                        else 0, limits)


@functools.lru_cache(maxsize=4)
def _read_tracks(path: str, mtime_ns: int, limits: LoadLimits) -> dict[int, Track]:
    del mtime_ns  # part of the cache key only
    text = read_text_limited(Path(path), limits, "pedestrian file")
    rows, problems = [], []
    for n, line in enumerate(text.splitlines(), 1):
        if not line.strip():
            continue
        if len(rows) >= MAX_ROWS:
            raise SceneError(FieldProblem(path, f"line {n}", f"over {MAX_ROWS:,} samples"))
        why = _row_problem(line)
        if why:
            problems.append(FieldProblem(path, f"line {n}", why))
            continue
        f, i, x, y = (float(v) for v in line.split())
        rows.append((int(f), int(i), x, y, n))
    if not rows and not problems:
        problems.append(FieldProblem(path, "", "no samples (expected lines of "
                                               "'frame pedestrian_id x y')"))
    by_id: dict[int, list] = {}
    for f, i, x, y, n in rows:
        by_id.setdefault(i, []).append((f, x, y, n))
    for i, samples in by_id.items():
        for (f0, *_), (f1, _, _, n) in zip(samples, samples[1:]):
            if f1 <= f0:
                problems.append(FieldProblem(path, f"line {n}", f"pedestrian {i}: frame "
                                             f"{f1} is not after its frame {f0}"))
    if problems:
        extra = len(problems) - MAX_LISTED
        listed = problems[:MAX_LISTED]
        if extra > 0:
            listed.append(FieldProblem(path, "", f"and {extra} more bad lines"))
        raise SceneError(listed)
    return {i: Track(i, np.array([s[0] for s in ss], dtype=np.int64),
                     np.array([(s[1], s[2]) for s in ss], dtype=float))
            for i, ss in by_id.items()}


def _row_problem(line: str) -> str:
    parts = line.split()
    if len(parts) != 4:
        return f"expected 'frame pedestrian_id x y' (4 numbers), got {len(parts)} fields"
    try:
        f, i, x, y = (float(v) for v in parts)
    except ValueError:
        return f"not a number: {next(v for v in parts if not _is_number(v))!r}"
    if not all(math.isfinite(v) for v in (f, i, x, y)):
        return "numbers must be finite"
    if f < 0 or i < 0 or f != int(f) or i != int(i):
        return "frame and pedestrian_id must be whole numbers >= 0"
    if abs(x) > 1e5 or abs(y) > 1e5:
        return "a position over 100 km from the origin"
    return ""


def _is_number(v: str) -> bool:
    try:
        float(v)
        return True
    except ValueError:
        return False


def episodes(path, limits: LoadLimits = DEFAULT_LIMITS,
             radius: float = PEDESTRIAN_RADIUS_M) -> tuple[list[int], dict[int, str]]:
    """The pedestrians that make an episode (in order of their first frame, then id),
    and why each other one does not."""
    tracks = read_tracks(path, limits)
    ok, skipped = [], {}
    for t in sorted(tracks.values(), key=lambda t: (int(t.frames[0]), t.ident)):
        if len(t.frames) < 2 or t.travel_m < MIN_TRAVEL_M:
            skipped[t.ident] = f"travels {t.travel_m:.2f} m (< {MIN_TRAVEL_M:g} m)"
            continue
        crowded = _start_neighbour(tracks, t, radius)
        if crowded is not None:
            skipped[t.ident] = f"starts within {2 * radius:g} m of pedestrian {crowded}"
            continue
        ok.append(t.ident)
    return ok, skipped


def _position(track: Track, frame: float) -> np.ndarray | None:
    """The track's interpolated position at ``frame`` (None outside its frames)."""
    if frame < track.frames[0] or frame > track.frames[-1]:
        return None
    return np.array([np.interp(frame, track.frames, track.xy[:, k]) for k in (0, 1)])


def _start_neighbour(tracks, me: Track, radius: float) -> int | None:
    f0 = me.frames[0]
    for other in tracks.values():
        if other.ident == me.ident:
            continue
        p = _position(other, f0)
        # the discs are circumscribed polygons: up to their tolerance wider
        if p is not None and float(np.linalg.norm(p - me.xy[0])) < 2 * (radius + 0.01):
            return other.ident
    return None


def episode_scene(path, ident: int, limits: LoadLimits = DEFAULT_LIMITS,
                  radius: float = PEDESTRIAN_RADIUS_M) -> Scene:
    """The episode of pedestrian ``ident`` (see the module docstring).

    Raises
    ------
    SceneError
        If the file does not load, or ``ident`` is no episode of it (with the reason).
    """
    tracks = read_tracks(path, limits)
    ok, skipped = episodes(path, limits, radius)
    if ident not in ok:
        why = skipped.get(ident, "no such pedestrian")
        raise SceneError(FieldProblem(str(path), f"pedestrian {ident}", f"not an episode: {why}"))
    me = tracks[ident]
    f0 = int(me.frames[0])
    allxy = np.vstack([t.xy for t in tracks.values()])
    lo, hi = allxy.min(axis=0) - MARGIN_M, allxy.max(axis=0) + MARGIN_M
    disc = CircleShape((0.0, 0.0), radius)
    duration = (int(me.frames[-1]) - f0) * FRAME_S
    last = f0 + horizon_s(duration) / FRAME_S
    movers = []
    for other in sorted(tracks.values(), key=lambda t: t.ident):
        if other.ident == ident or other.frames[-1] < f0 or other.frames[0] > last:
            continue  # the robot's own, gone before the episode, or after its horizon
        times = (other.frames - f0) * FRAME_S
        waypoints = tuple((float(t), (float(x), float(y)))
                          for t, (x, y) in zip(times, other.xy))
        movers.append(MovingObstacle(disc, _recorded(waypoints),
                                     (float(times[0]), float(times[-1]))))
    robot = Robot(PolygonShape(tuple(map(tuple, disc.outline()))))
    walked = tuple((float((f - f0) * FRAME_S), (float(x), float(y)))
                   for f, (x, y) in zip(me.frames, me.xy))
    human = _recorded(walked)
    stem = Path(path).stem
    return Scene(
        name=f"{stem}-ped{ident}", workspace=Workspace(tuple(map(float, lo)),
                                                       tuple(map(float, hi))), robot=robot,
        start=tuple(map(float, me.xy[0])), goal=tuple(map(float, me.xy[-1])),
        description=f"{stem}: pedestrian {ident} replaced by the robot ({me.travel_m:.1f} m "
                    f"in {duration:.1f} s as walked), {len(movers)} others replayed",
        tags=("crowd", "replayed", f"sequence:{stem}", f"pedestrian:{ident}",
              f"human_time_s:{duration:g}"),
        moving_obstacles=tuple(movers),
        sensor=Sensor(max_range=SENSOR_RANGE_M, perception=Perception.LIDAR),
        human=human, path=f"{path}#{ident}")


def _recorded(waypoints) -> Trajectory:
    """A recorded walk as a trajectory that declares its own fastest speed (people may
    walk past the loader's default cap on a noisy sample)."""
    fastest = Trajectory(waypoints, "hold").fastest
    return Trajectory(waypoints, "hold", max(fastest, 1e-9))
