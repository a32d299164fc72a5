"""A scene as the planners see it: :class:`potplan.problem.Problem`.

The loader's :class:`~benchmarks.world.scene.Scene` is the whole task (file, tags,
reference, moving obstacles' trajectories); a planner gets only the
:class:`~potplan.problem.Problem` built here: the static map as the paper's inputs
(grid layers as their merged blocked rectangles), robot, bounds, start, goal, the
scene's sensor and, for a scene with moving obstacles, the callable that gives their
polygons at time ``t``.
"""

from __future__ import annotations

import dataclasses

from potplan.problem import Perception, Problem, SensorConfig

from .scene import Scene


def sensor_config(scene: Scene) -> SensorConfig | None:
    """The scene's ``sensor`` block as the planners' :class:`SensorConfig` (or None)."""
    s = scene.sensor
    if s is None:
        return None
    fields = dataclasses.asdict(s)
    del fields["perception"]  # the map planners' perception, not the sonar's build
    del fields["latency_s"]  # the lidar perception's, not the planners' sensor
    return SensorConfig(**fields)  # the same fields, and rays_per_beam


def scene_perception(scene: Scene, default: Perception) -> Perception:
    """The perception of map-based planners in ``scene``: its sensor block's
    ``perception`` when it names one, else the sweep's ``default``."""
    named = scene.sensor.perception if scene.sensor is not None else None
    return named if named is not None else Perception(default)


def scene_problem(scene: Scene, *, freeze_at: float | None = None) -> Problem:
    """The planner's view of ``scene``.

    With ``freeze_at`` the moving obstacles are taken at that time and become part of
    the static map (``benchmark plan`` plans on such a snapshot, as its validity checker
    does); otherwise they stay out of the map and are reachable only through
    ``moving_at``.
    """
    frozen = freeze_at is not None
    geometry = scene.planning_geometry(freeze_at or 0.0, moving=frozen)
    moving_at = None
    if scene.moving_obstacles and not frozen:
        obstacles = scene.moving_obstacles

        def moving_at(t: float):
            return [m.points_at(t) for m in obstacles if m.present_at(t)]

    return Problem(scene.name, geometry, tuple(float(v) for v in scene.start),
                   tuple(float(v) for v in scene.goal), sensor_config(scene), moving_at)
