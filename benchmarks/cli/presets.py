"""Sweep presets of ``benchmark run``: what runs when no scene is named, and how often.

- ``quick`` (the default; under 3 minutes on 2 cores): the sets basic, cluttered,
  thick, bugtrap, dynamic, movingai and noisy, one run per planner and scene, the
  planners of :func:`default_planners`; of each
  difficulty family (scenes tagged ``family:F``) only the members tagged ``quick`` (the
  first seed of each parameter value; none of the clutter and bugtrap families, whose
  hand-made scenes run; see ``scenes/generate.py``); of a MovingAI set the first
  scenario of each bucket of each map.
- ``full``: every shipped set and every family member, with its expected duration
  printed before it starts.  Runs per scene: a run whose result depends on its seed
  (:func:`uses_seed`: OMPL's sampling planners; reactive and local planners under a
  faulty sensor; potplan hearing moving obstacles through a faulty sonar) gets enough
  for :data:`TARGET_RUNS` runs per set (a Wilson 95% interval at n = 96 is at most +-10
  points wide), at least :data:`FULL_RUNS`; any other gets 1 (another seed repeats the
  same path: repeated runs would only fake precision, so its interval is as narrow as
  the set's number of scenes allows, stated by its n).

A preset filters sets and folders only: a scene file named on the command line always
runs.
"""

from __future__ import annotations

import enum
import math
from pathlib import Path

from baselines.registry import PlannerKind
from potplan.problem import Perception

from ..world.problem import scene_perception, sensor_config

QUICK_SETS = ("basic", "cluttered", "thick", "bugtrap", "dynamic", "movingai", "noisy")
FULL_RUNS = 3
TARGET_RUNS = 96
#: a run's mean wall time by planner kind, on static and on dynamic scenes (s; measured
#: on the quick sweep of reports/example on 2 cores); the duration estimate takes the
#: smaller of this and the run's wall limit
TYPICAL_S = {("grid", False): 0.03, ("sampling", False): 0.25, ("reactive", False): 0.3,
             ("local", False): 0.5, ("grid", True): 0.6, ("sampling", True): 0.9,
             ("reactive", True): 0.85, ("local", True): 0.5}
#: per run: forking the worker, loading and certifying (s)
OVERHEAD_S = 0.07


class Preset(str, enum.Enum):
    QUICK = "quick"
    FULL = "full"


#: roles and planners that run only in ``--preset full`` (or when named): variants of
#: potplan beside the two the claims judge, OMPL's path simplifier after each sampling
#: planner, the anytime planners (they use the whole limit on every scene) and Khatib's APF
#: (an anchor of ours, not a planner the paper compares itself with)
FULL_ONLY_TAGS = frozenset({"paper-variant"})
#: (potplan-se2 plans only for rotating robots, which no quick set has)
FULL_ONLY_NAMES = frozenset({"bitstar", "rrtstar", "apf", "potplan-se2"})


def default_planners(preset: Preset, specs) -> list[str]:
    """The planners a sweep runs when ``--planners`` is not given: every registered one
    in ``full``; in ``quick`` all but :data:`FULL_ONLY_TAGS`, :data:`FULL_ONLY_NAMES` and
    the ``+simplify`` entries (the report judges every claim without them)."""
    if preset is Preset.FULL:
        return [s.name for s in specs]
    return [s.name for s in specs if not (s.tags & FULL_ONLY_TAGS) and not s.simplify
            and s.name not in FULL_ONLY_NAMES]


def default_sets(preset: Preset, all_sets: list[str]) -> list[str]:
    """The sets a sweep runs when none is named."""
    if preset is Preset.FULL:
        return list(all_sets)
    return [s for s in QUICK_SETS if s in all_sets]


def uses_seed(spec, scene, perception: Perception = Perception.SENSOR) -> bool:
    """Whether a run's result depends on its seed: a sampling planner's always; a
    reactive or local planner's under a faulty sensor (noise or misreadings: seeded);
    a map-based planner's (potplan) when it hears a dynamic scene's moving obstacles
    through a faulty sonar (``perception`` sonar, the scene's own or the sweep's);
    otherwise never (potplan draws nothing at random)."""
    if spec.kind is PlannerKind.SAMPLING:
        return True
    s = sensor_config(scene)
    if s is None or not (s.noise_sigma > 0 or s.misreads):
        return False
    if spec.simulated:
        return True
    return scene.is_dynamic and scene_perception(scene, perception) is Perception.SONAR


def runs_per_scene(preset: Preset, seeded: bool, scenes_in_set: int) -> int:
    """Runs of one planner per scene when ``--runs`` is not given (see the module)."""
    if preset is not Preset.FULL or not seeded:
        return 1
    return max(FULL_RUNS, math.ceil(TARGET_RUNS / max(1, scenes_in_set)))


class SceneFilter:
    """Which scenes of the sets a preset runs: a family member outside the quick subset,
    or a MovingAI scenario after its bucket's first, is skipped by ``quick`` unless its
    file was named."""

    def __init__(self, preset: Preset, scenarios_chosen: bool = False):
        self.preset = preset
        self.scenarios_chosen = scenarios_chosen  # --sample/--buckets chose them
        self._buckets: set[tuple] = set()

    def keeps(self, src, scene, named_file: bool) -> bool:
        if self.preset is Preset.FULL or named_file:
            return True
        tags = {str(t) for t in scene.tags}
        if any(t.startswith("family:") for t in tags):
            return "quick" in tags
        # a MovingAI scenario: ".../MAP.scen#LINE", named MAP-bB-lLINE
        if "#" in src.id and not self.scenarios_chosen:
            bucket = (src.id.split("#")[0], scene.name.rsplit("-", 2)[-2])
            if bucket in self._buckets:
                return False
            self._buckets.add(bucket)
        return True


def is_named_file(arg: str) -> bool:
    return "#" in arg or Path(arg).is_file()


def expected_duration_s(specs, kinds: dict[str, str], jobs: int,
                        dynamic: frozenset = frozenset()) -> tuple[float, float]:
    """(expected, upper bound) wall time of a sweep in seconds on ``jobs`` workers: each
    run's typical time by its planner's kind and whether its scene (id) is in ``dynamic``
    (:data:`TYPICAL_S`), capped at its wall limit; the bound lets every run use its whole
    limit."""
    typical = bound = 0.0
    for s in specs:
        limit = s.wall_limit_s
        guess = TYPICAL_S.get((kinds.get(s.planner, ""), s.scene in dynamic), limit)
        typical += min(limit, guess) + OVERHEAD_S
        bound += limit + OVERHEAD_S
    jobs = max(1, jobs)
    return typical / jobs, bound / jobs
