"""Execute one run in this process and score it: one scoring function for every run.

A run has two phases.  *Produce*: a static scene is one ``SimpleSetup.solve`` under the
run's time limit (plus OMPL's simplifier for ``+simplify`` entries); a scene with moving
obstacles is one drive through the execution loop (:mod:`benchmarks.harness.dynamic`).
Either gives an :class:`Outcome`: the path, whether the planner claims to have reached
the goal, its OMPL status, its reason (words and typed code) and counters, and the
time it took.  *Score* (:func:`score`): certification (static: every segment passes
the exact swept check; dynamic: the robot reached the goal and no driven sub-step
collided), the run status, path metrics and the reference ratio.  A colliding or
unfinished path is never a success.

This module runs inside the isolated child (:mod:`benchmarks.harness.isolation`); the
parent never creates OMPL objects.
"""

from __future__ import annotations

import dataclasses
import math
import resource
import time
from dataclasses import dataclass, field

from potplan.problem import FailureCode, report_of

from ..errors import SceneError
from ..world.ompl_setup import OmplStatus
from .records import RunRecord, RunSpec, RunStatus

_SCENES: dict = {}


def remember_scene(scene_id: str, scene) -> None:
    """Keep a loaded scene in the parent, so forked workers need not parse it again."""
    _SCENES[scene_id] = scene


def scene_of(scene_id: str):
    """The scene a run names: remembered in this process, else loaded.

    Raises
    ------
    SceneError
        If it does not load (a run records it as ``invalid``).
    """
    from ..world.scenesets import SceneSource

    scene = _SCENES.get(scene_id)
    return scene if scene is not None else SceneSource.from_id(scene_id).load()


def prepare_scene(scene_id: str, scene) -> None:
    """Before forking runs of ``scene``: compute its reference and, for a 2D dynamic
    scene, its space-time oracle once (cached in this process, so every forked child
    inherits them) and remember the scene."""
    from ..world.oracle import earliest_arrival
    from ..world.reference import reference

    reference(scene)
    if scene.is_dynamic and scene.dim == 2 and not scene.agents:
        earliest_arrival(scene)
    remember_scene(scene_id, scene)


def warm_scene(scene_id: str) -> None:
    """Before forking a run of a remembered grid scene: its blocked cells and the judge's
    raster of them, built once in this process (cached per grid) so that every child of
    the map's runs inherits them instead of building them again."""
    scene = _SCENES.get(scene_id)
    if scene is not None and scene.grid is not None:
        from ..world.raster import grid_raster

        grid_raster(scene.grid)


def preload() -> None:
    """Import and warm everything a run needs, in the parent, before any fork.

    Children then inherit loaded modules and compiled kernels instead of paying for them
    on every run.  Nothing here creates an OMPL object, so OMPL's random number generator
    is still unstarted and each child's ``ou.RNG.setSeed`` takes effect.
    """
    from baselines import registry
    from potplan.planner import warm_up

    from ..world import ompl_setup, reference, rigid, scenesets  # noqa: F401
    from ..world.raster import warm_raster
    from . import anytime, dynamic, metrics  # noqa: F401

    registry.names()
    warm_up()
    warm_raster()  # the judge's grid kernels: a grid scene's first check costs no compile


def preload_planners(names) -> None:
    """Import the factories of these planners in this process, before any fork (a child
    would otherwise import the module on every run).  A factory that cannot be loaded is
    left to the run, which records why."""
    from baselines import registry

    for name in sorted(set(names)):
        try:
            registry.get(name).resolve_factory()
        except Exception:  # noqa: BLE001 - the run records it
            continue


@dataclass
class Outcome:
    """What one run produced, before scoring."""

    reached: bool = False  # the planner claims a path to the goal
    path: list = field(default_factory=list)
    ompl_status: OmplStatus = OmplStatus.UNKNOWN
    reason: str = ""
    reason_code: FailureCode | None = None
    counters: dict = field(default_factory=dict)
    timed_out: bool = False
    time_s: float = math.nan
    cpu_s: float = math.nan
    state_checks: int = 0
    motion_checks: int = 0
    dynamic: dict | None = None  # collisions, replans, sim time, cycles (dynamic runs)
    world: object = None  # the collision world the path is certified in (static runs)
    progress: list = field(default_factory=list)  # anytime planners: OMPL's progress samples
    raw_path: list = field(default_factory=list)  # +simplify: the planner's path before it
    simplification_s: float = math.nan


def execute(spec: RunSpec, scored: bool = True) -> RunRecord:
    """Run one planner on one scene in this process (the child); certify and score it
    (not ``scored``: the record as the run left it, unscored: a warm-up's)."""
    from ompl import util as ou

    ou.RNG.setSeed(spec.seed)  # first thing: before the run creates any OMPL object
    ou.setLogLevel(ou.LOG_NONE)
    from baselines import registry

    try:
        scene = scene_of(spec.scene)
    except SceneError as e:
        return RunRecord.for_spec(spec, RunStatus.INVALID, "; ".join(str(p) for p in e.problems),
                                  FailureCode.INVALID_INPUT.value)
    planner_spec = registry.get(spec.planner)
    config = planner_spec.config
    if config is not None and hasattr(config, "seed"):
        config = dataclasses.replace(config, seed=spec.seed)
    rec = RunRecord.for_spec(spec, RunStatus.FAILED)
    rec.kind, rec.tags = planner_spec.kind.value, sorted(planner_spec.tags)
    rec.scene_tags = [str(t) for t in scene.tags]
    rec.config = planner_spec.config_dict(config)
    refused = planner_spec.not_applicable(scene.dim, scene.rotates, scene.has_meshes)
    if refused:
        rec.status, rec.reason_code = RunStatus.INVALID, FailureCode.INVALID_INPUT.value
        rec.message = refused
        return rec
    if not applicable(planner_spec, scene):
        from baselines.human import NOT_APPLICABLE

        rec.status, rec.reason_code = RunStatus.INVALID, FailureCode.INVALID_INPUT.value
        rec.message = f"{spec.planner}: {NOT_APPLICABLE}"
        return rec
    if scene.is_dynamic:
        outcome = _produce_dynamic(spec, scene, planner_spec, config, rec)
    else:
        outcome = _produce_static(spec, scene, planner_spec, config)
    return score(rec, outcome, scene) if scored else rec


def applicable(planner_spec, scene) -> bool:
    """Whether the planner runs on the scene at all: its dimension, a rotating robot or
    mesh obstacles it does not plan for (:meth:`baselines.registry.PlannerSpec.not_applicable`),
    and for the ``human`` row (:attr:`baselines.registry.PlannerKind.REPLAY`) a recorded
    walk to replay."""
    from baselines.registry import PlannerKind

    if planner_spec.not_applicable(scene.dim, scene.rotates, scene.has_meshes):
        return False
    return planner_spec.kind is not PlannerKind.REPLAY or scene.human is not None


def _produce_static(spec: RunSpec, scene, planner_spec, config) -> Outcome:
    from ompl import base as ob

    from ..world.ompl_setup import make_setup, path_states
    from ..world.problem import scene_problem
    from .anytime import sampler_for

    ss = make_setup(scene)
    planner = planner_spec.make(ss.getSpaceInformation(), scene_problem(scene), config)
    ss.setPlanner(planner)
    ss.setup()
    world = ss.world
    checks0 = world.state_checks, world.segment_checks
    limit = spec.time_limit_s
    if spec.sim_limit_s and hasattr(planner, "set_compute_limit"):
        # a simulated drive: the time limit bounds its own compute, the simulation budget
        # its wall time (baselines.reactive.DriveBudget)
        planner.set_compute_limit(spec.time_limit_s)
        limit = spec.wall_limit_s
    t0, c0 = time.perf_counter(), time.process_time()
    with sampler_for(planner) as progress:
        status = OmplStatus.of(ss.solve(ob.timedPlannerTerminationCondition(limit)))
    exact = ss.haveExactSolutionPath()
    raw, t_simplify = [], math.nan
    if exact and planner_spec.simplify:  # as OMPL's Benchmark: time it apart from the solve
        raw = path_states(ss.getSolutionPath(), scene.space)
        t1 = time.perf_counter()
        ss.simplifySolution()
        t_simplify = time.perf_counter() - t1
    out = Outcome(time_s=time.perf_counter() - t0, cpu_s=time.process_time() - c0,
                  progress=progress.samples, raw_path=raw, simplification_s=t_simplify)
    out.state_checks = world.state_checks - checks0[0]
    out.motion_checks = world.segment_checks - checks0[1]
    out.ompl_status, out.reached, out.timed_out = status, exact, status is OmplStatus.TIMEOUT
    out.world = world
    report = report_of(planner)
    if report is not None:
        out.reason, out.counters, out.reason_code = report.reason, report.counters, report.code
    if exact:
        out.path = path_states(ss.getSolutionPath(), scene.space)
    elif getattr(planner, "trajectory", None):  # a reactive planner's drive before failing
        out.path = [tuple(s) for s in planner.trajectory]
    return out


def _produce_dynamic(spec: RunSpec, scene, planner_spec, config, rec: RunRecord) -> Outcome:
    from baselines.registry import PlannerKind
    from potplan.problem import Perception

    from ..world.problem import scene_problem
    from .dynamic import DynamicConfig, DynamicEnd, run_dynamic
    from .human import replay_human

    cfg = DynamicConfig(perception=Perception(spec.perception))
    t0, c0 = time.perf_counter(), time.process_time()
    if planner_spec.kind is PlannerKind.REPLAY:
        res = replay_human(scene, cfg)
    else:
        from ..world.agents import live_crowd

        scene, crowd = live_crowd(scene)  # reacting agents: moving obstacles made as it drives
        res = run_dynamic(scene, scene_problem(scene), planner_spec, config, spec.seed,
                          spec.time_limit_s, cfg, crowd)
    out = Outcome(time_s=time.perf_counter() - t0, cpu_s=time.process_time() - c0)
    out.reached, out.path, out.reason = res.reached, list(res.trajectory), res.message
    out.timed_out = res.end is DynamicEnd.WALL_TIME
    out.reason_code = res.reason_code
    out.counters = dict(res.misreads)  # SONAR perception: the sonar's misreadings
    out.dynamic = _dynamic_fields(res, cfg, scene)
    if planner_spec.kind is PlannerKind.REPLAY:  # a recording: nothing was computed
        out.dynamic.update(dict.fromkeys(("compute_s", "cycle_mean_s", "cycle_p95_s",
                                          "cycle_max_s", "over_period_fraction",
                                          "cycle_p95_crowded_s"), math.nan))
    return out


def _dynamic_fields(res, cfg, scene) -> dict:
    """The record's dynamic fields of one drive (the loop's or a replayed walk's)."""
    from .proximity import crowd_metrics

    fields = {"collisions": res.collisions, "replans": res.replans,
              "sim_time_s": res.sim_time_s, "control_period_s": cfg.control_period_s,
              "stopped_s": res.stopped_s, "clamped_cycles": res.clamped,
              "agent_positions": res.agent_positions,
              "accel_limit_mps2": (math.nan if res.perception == "recorded"
                                   else cfg.max_accel_mps2),
              "cycle_positions": [list(map(float, q)) for q in res.cycle_positions],
              "collision_cycles": list(res.collision_cycles),
              "cycle_plans": res.cycle_plans, "subgoals": [list(g) for g in res.subgoals],
              "stopped_fraction": res.stopped_s / res.sim_time_s if res.sim_time_s else 0.0,
              "perception": res.perception, **res.cycle_stats(cfg.control_period_s),
              "compute_s": float(sum(res.cycles)), "travel_s": res.sim_time_s,
              **crowd_metrics(scene, res.knots)}
    if scene.agents:  # they react: no oracle; the static shortest path at full speed
        from ..world.reference import reference

        fields["arrival_basis"] = "static path"
        fields["free_arrival_s"] = reference(scene).length / cfg.speed_mps
    elif scene.dim == 2:  # the space-time oracle of the same speed and period
        from ..world.oracle import earliest_arrival

        arrival = earliest_arrival(scene, cfg.speed_mps, cfg.control_period_s)
        if arrival.solvable:
            fields["oracle_arrival_s"] = arrival.time_s
            fields["arrival_basis"] = "oracle"
    return fields


def score(rec: RunRecord, out: Outcome, scene) -> RunRecord:
    """Certify ``out`` and fill ``rec``: status, metrics, reference, reason."""
    from ..world.rigid import world_for
    from .metrics import path_length, path_metrics, smoothness, turning_angle

    rec.time_s, rec.cpu_s = out.time_s, out.cpu_s
    rec.state_checks, rec.motion_checks = out.state_checks, out.motion_checks
    rec.ompl_status = out.ompl_status.value if out.dynamic is None else ""
    rec.message, rec.counters = out.reason, out.counters
    rec.path = [list(map(float, q)) for q in out.path]
    rec.space = scene.space.value
    _set_reference(rec, scene)
    rec.solved = out.reached
    if out.dynamic is None:
        if out.reached:
            m = path_metrics(out.world or world_for(scene), out.path)
            rec.certified = m.certified
            rec.length_m, rec.segments = m.length_m, m.segments
            rec.clearance_min_m, rec.clearance_mean_m = m.clearance_min_m, m.clearance_mean_m
            rec.smoothness, rec.turning_rad = m.smoothness, m.turning_rad
            rec.state_length = m.state_length
            rec.length_ratio = _ratio(rec.length_m, rec.reference_length_m)
        _set_simplification(rec, out)
        rec.progress = out.progress  # anytime planners: OMPL's progress samples
        _set_times(rec, out)
    else:
        rec.dynamic = True
        for k, v in out.dynamic.items():
            setattr(rec, k, v)
        rec.length_m = path_length(out.path)
        rec.segments = max(0, len(out.path) - 1)
        rec.smoothness, rec.turning_rad = smoothness(out.path), turning_angle(out.path)
        rec.certified = out.reached and rec.collisions == 0
        if rec.certified:
            rec.length_ratio = _ratio(rec.length_m, rec.reference_length_m)
            rec.arrival_ratio = _ratio(rec.sim_time_s, rec.free_arrival_s
                                       if rec.arrival_basis == "static path"
                                       else rec.oracle_arrival_s)
            rec.time_to_goal_s = rec.sim_time_s  # computing and driving interleave
    rec.status, code = _status(rec, out)
    rec.reason_code = code.value
    rec.peak_memory_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    return rec


#: the robot's speed limit for travel times of static runs (the dynamic runs' default)
SPEED_MPS = 1.0


def _set_simplification(rec: RunRecord, out: Outcome) -> None:
    """A ``+simplify`` run: the simplifier's time, and the planner's own path before it
    (its length only if that path is certified too, so no uncertified length is logged
    as OMPL's "solution length")."""
    from .metrics import path_length

    rec.simplification_s = out.simplification_s
    if len(out.raw_path) >= 2 and out.world is not None and out.world.path_valid(out.raw_path):
        space = getattr(out.world, "space", None)
        if space is not None and space.rotates:
            from ..world.poses import state_path_length, travelled

            rec.raw_length_m = travelled(space, out.raw_path)
            rec.raw_state_length = state_path_length(space, out.raw_path)
        else:
            rec.raw_length_m = path_length(out.raw_path)


def _set_times(rec: RunRecord, out: Outcome) -> None:
    """Like-for-like times of a static run: ``compute_s`` is what the planner spent
    deciding (a reactive planner reports the sum of its controller calls, without the
    simulated sensing and collision checks, in ``counters["compute_s"]``; an offline
    planner's is its solve), ``travel_s`` the drive along the certified path at
    :data:`SPEED_MPS` plus any time the robot stood still to measure (a planner's
    ``stopped_s`` counter), ``time_to_goal_s`` both in sequence."""
    rec.compute_s = float(out.counters.get("compute_s", out.time_s))
    if rec.certified and math.isfinite(rec.length_m):
        # a planner that stops to measure (edge detection) stands still that long too
        rec.travel_s = rec.length_m / SPEED_MPS + float(out.counters.get("stopped_s", 0.0))
        rec.time_to_goal_s = rec.compute_s + rec.travel_s


def _status(rec: RunRecord, out: Outcome) -> tuple[RunStatus, FailureCode]:
    if rec.certified:
        return RunStatus.SOLVED, FailureCode.NONE
    if rec.solved:  # claimed, but a segment or driven sub-step collides
        if out.dynamic is None:
            rec.message = "the planner's solution collides under the exact swept check"
        return RunStatus.FAILED, FailureCode.COLLISION
    if out.timed_out:  # by the compute limit, or by a simulated drive's wall budget
        sim = out.reason_code is FailureCode.SIM_BUDGET
        return RunStatus.TIMEOUT, FailureCode.SIM_BUDGET if sim else FailureCode.TIMEOUT
    if out.reason_code is not None and out.reason_code is not FailureCode.NONE:
        return RunStatus.FAILED, out.reason_code
    return RunStatus.FAILED, _code_of_status(out.ompl_status)


def _code_of_status(status: OmplStatus) -> FailureCode:
    return {OmplStatus.INVALID_START: FailureCode.INVALID_START,
            OmplStatus.INVALID_GOAL: FailureCode.INVALID_GOAL,
            OmplStatus.UNRECOGNIZED_GOAL_TYPE: FailureCode.UNSUPPORTED_GOAL,
            OmplStatus.INFEASIBLE: FailureCode.NO_PATH,
            OmplStatus.TIMEOUT: FailureCode.TIMEOUT}.get(status, FailureCode.NOT_FOUND)


def _set_reference(rec: RunRecord, scene) -> None:
    from ..world.reference import reference

    ref = reference(scene)
    rec.reference_length_m, rec.reference_kind = ref.length, ref.kind
    rec.reference_lower_m, rec.grid_optimum_m = ref.lower, ref.grid_optimum


def _ratio(length: float, ref: float) -> float:
    return length / ref if math.isfinite(ref) and ref > 0 else math.nan
