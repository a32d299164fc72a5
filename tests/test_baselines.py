"""The baselines on their own: sensor, bug family, HIMM/VFH, APF (paper 3.1, 6.1)."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from ompl import base as ob
from ompl import geometric as og

from baselines.apf import ApfConfig, ApfPlanner
from baselines.bug import BugConfig, BugPlanner
from baselines.himm import (
    CV_MAX,
    HimmConfig,
    HimmPlanner,
    HistogramGrid,
    polar_histogram,
    select_direction,
    smooth,
)
from baselines.reactive import problem_inputs
from baselines.sensor import PolygonCaster, RangeSensor, SensorConfig, ValidityCaster
from benchmarks.world.loader import load_scene, parse_scene
from benchmarks.world.ompl_setup import make_setup, status_name
from benchmarks.world.problem import scene_problem
from potplan.problem import FailureCode

from support import BASE_2D, SCENES

# -- the range sensor --

POLYS = [np.array([[3.0, 3.0], [5.0, 3.0], [4.0, 6.0]]),
         np.array([[6.0, 1.0], [8.0, 1.0], [8.0, 2.0], [6.0, 2.0]])]


def test_ray_casting_matches_shapely():
    caster = PolygonCaster(POLYS)
    rng = np.random.default_rng(0)
    union = shapely.union_all([shapely.Polygon(p) for p in POLYS])
    for _ in range(200):
        o = rng.uniform(0, 10, 2)
        if union.contains(shapely.Point(o)):
            continue
        angles = rng.uniform(0, 2 * np.pi, 8)
        got = caster.cast(o, angles, 5.0)
        for a, d in zip(angles, got):
            ray = shapely.LineString([o, o + 5.0 * np.array([np.cos(a), np.sin(a)])])
            inter = ray.intersection(union.boundary)
            want = 5.0 if inter.is_empty else min(5.0, shapely.Point(o).distance(inter))
            assert d == pytest.approx(want, abs=1e-9)


def test_moving_obstacles_are_seen_where_they_are_at_time_t():
    caster = PolygonCaster([], lambda t: [np.array([[2.0, -1], [3, -1], [3, 1], [2, 1]]) +
                                          [t, 0.0]])
    assert caster.cast((0.0, 0.0), np.array([0.0]), 5.0, t=0.0)[0] == pytest.approx(2.0)
    assert caster.cast((0.0, 0.0), np.array([0.0]), 5.0, t=1.5)[0] == pytest.approx(3.5)


def test_noise_comes_from_the_seed_only():
    cfg = SensorConfig(beams=8, max_range=5.0, noise_sigma=0.05)
    a = RangeSensor(cfg, PolygonCaster(POLYS), np.random.default_rng(7)).read((1.0, 1.0))
    b = RangeSensor(cfg, PolygonCaster(POLYS), np.random.default_rng(7)).read((1.0, 1.0))
    c = RangeSensor(cfg, PolygonCaster(POLYS), np.random.default_rng(8)).read((1.0, 1.0))
    assert np.array_equal(a.ranges, b.ranges) and not np.array_equal(a.ranges, c.ranges)
    assert (a.ranges >= 0).all() and (a.ranges <= 5.0).all()


def test_sonar_misreadings_have_their_rates_and_their_kinds_and_come_from_the_seed():
    wall = [np.array([[2.0, -50], [3.0, -50], [3.0, 50], [2.0, 50]])]
    caster = PolygonCaster(wall)
    true = RangeSensor(SensorConfig(beams=1, beam_width_deg=1.0, max_range=5.0), caster,
                       np.random.default_rng(0)).read((0.0, 0.0)).ranges[0]
    assert true == pytest.approx(2.0)

    def many(**rates):
        s = RangeSensor(SensorConfig(beams=1, beam_width_deg=1.0, max_range=5.0, **rates),
                        caster, np.random.default_rng(3))
        return np.array([s.read((0.0, 0.0)).ranges[0] for _ in range(4000)]), s

    d, s = many(dropout_rate=0.25)  # no echo: the wall is not there
    assert set(np.round(d, 9)) == {2.0, 5.0} and np.mean(d == 5.0) == pytest.approx(0.25, abs=0.03)
    assert s.misreads["dropouts"] == int((d == 5.0).sum())
    d, _ = many(specular_rate=0.5)  # reflected away: far longer than the true range
    long = d[d != 2.0]
    assert (long >= 4.0 - 1e-9).all() and np.mean(d != 2.0) == pytest.approx(0.5, abs=0.03)
    d, _ = many(crosstalk_rate=0.1)  # a ghost: shorter than the true range
    assert (d <= 2.0 + 1e-9).all() and np.mean(d < 2.0) == pytest.approx(0.1, abs=0.02)
    a, _ = many(dropout_rate=0.2, specular_rate=0.2, crosstalk_rate=0.2)
    b, _ = many(dropout_rate=0.2, specular_rate=0.2, crosstalk_rate=0.2)
    assert np.array_equal(a, b)  # the same seed, the same misreadings
    with pytest.raises(ValueError):
        SensorConfig(dropout_rate=1.5)


def test_an_unguarded_robot_collides_where_its_readings_miss_the_obstacle(tmp_path):
    from benchmarks.harness.execute import execute
    from benchmarks.harness.records import RunSpec, RunStatus

    text = (SCENES / "basic" / "wall.yaml").read_text()
    scenes = {}
    for name, block in (("guarded-blind", "{dropout_rate: 1.0}"),
                        ("unguarded-blind", "{dropout_rate: 1.0, guard: false}"),
                        ("unguarded-clean", "{guard: false}")):
        f = tmp_path / f"{name}.yaml"
        f.write_text(text.split("sensor:")[0].rstrip() + f"\nsensor: {block}\n")
        scenes[name] = execute(RunSpec(str(f), "bug2", 0, 1, 5.0, 4096, "basic",
                                       sim_limit_s=30.0))
    # a blind robot behind a bumper never collides (the simulator refuses the step) ...
    assert scenes["guarded-blind"].reason_code != FailureCode.COLLISION.value
    # ... one that trusts its (empty) readings drives into the wall: a collision
    blind = scenes["unguarded-blind"]
    assert blind.status is RunStatus.FAILED and blind.reason_code == FailureCode.COLLISION.value
    assert "collision" in blind.message and blind.counters["dropouts"] > 0
    # with readings it can trust it reaches the goal on them alone
    assert scenes["unguarded-clean"].status is RunStatus.SOLVED


def test_beam_width_reports_the_nearest_echo_in_the_cone():
    # a wall whose nearest corner (2, 0.3) is 8.5 degrees off the beam's axis, in range
    wall = [np.array([[2.0, 0.3], [3.0, 0.3], [3.0, 5.0], [2.0, 5.0]])]

    def beam(width):
        return RangeSensor(SensorConfig(beams=1, beam_width_deg=width, max_range=5.0),
                           PolygonCaster(wall), np.random.default_rng(0)).read((0.0, 0.0))

    assert beam(1.0).ranges[0] == 5.0  # its half-angle, 0.5 degrees, misses the wall
    assert beam(1e-4).ranges[0] == 5.0
    # a 30-degree cone holds the corner: the nearest echo in it, not the axis
    assert beam(30.0).ranges[0] == pytest.approx(math.hypot(2.0, 0.3), abs=0.05)


def test_validity_caster_estimates_distance_within_a_step():
    space = ob.RealVectorStateSpace(2)
    space.setBounds(0.0, 10.0)
    ss = og.SimpleSetup(space)
    ss.setStateValidityChecker(lambda s: s[0] < 4.0)
    caster = ValidityCaster(ss.getSpaceInformation(), 0.01, robot_radius=0.0)
    d = caster.cast((1.0, 5.0), np.array([0.0, math.pi / 2]), 5.0)
    assert d[0] == pytest.approx(3.0, abs=0.011) and d[1] == 5.0


# -- running a reactive planner on a scene --


def drive(planner_cls, config, scene, time_limit=30.0):
    ss = make_setup(scene)
    obstacles, radius, sensor = problem_inputs(scene_problem(scene))
    p = planner_cls(ss.getSpaceInformation(), config, obstacles, radius, sensor)
    ss.setPlanner(p)
    status = status_name(ss.solve(time_limit))
    assert len(p.trajectory) >= 1
    assert ss.world.path_valid(p.trajectory)  # what it drove never collides
    if status == "exact_solution":
        assert p.trajectory[0] == scene.start and p.trajectory[-1] == scene.goal
    else:
        assert p.last_reason
    return status, p


def scene(path):
    return load_scene(SCENES / path)


CONVEX = "thick/block.yaml"
CONCAVE = "bugtrap/u-facing.yaml"


@pytest.mark.parametrize("variant", ["bug2", "bug1"])
@pytest.mark.parametrize("path", [CONVEX, CONCAVE, "basic/discs.yaml"])
def test_bug1_and_bug2_reach_the_goal_around_convex_and_concave_obstacles(variant, path):
    status, p = drive(BugPlanner, BugConfig(variant=variant), scene(path))
    assert status == "exact_solution", p.last_reason
    assert p.counters["hits"] >= 1


def test_bug1_circumnavigates_before_leaving():
    _, p1 = drive(BugPlanner, BugConfig(variant="bug1"), scene(CONVEX))
    _, p2 = drive(BugPlanner, BugConfig(variant="bug2"), scene(CONVEX))
    assert p1.counters["steps"] > 1.8 * p2.counters["steps"]


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_sensor_limited_variant_fails_on_thick_obstacles_where_bug2_succeeds(seed):
    thick = scene("thick/block.yaml")  # 4 m block, 1 m sensor
    status, p = drive(BugPlanner, BugConfig(variant="sensor", seed=seed), thick)
    assert status == "approximate_solution"  # drove, did not arrive
    assert "thicker than the 1 m sensor range" in p.last_reason
    assert p.last_reason_code is FailureCode.THICKER_THAN_SENSOR_RANGE  # typed, for the report
    assert p.counters["steps"] < 5000  # detected after one loop, not run forever
    status2, _ = drive(BugPlanner, BugConfig(variant="bug2", seed=seed), thick)
    assert status2 == "exact_solution"


def test_sensor_limited_variant_turns_at_random_from_the_seed():
    firsts = set()
    for seed in range(8):
        _, p = drive(BugPlanner, BugConfig(variant="sensor", seed=seed), scene("basic/wall.yaml"))
        firsts.add(p.trajectory[min(120, len(p.trajectory) - 1)][1] > 5.0)
    assert firsts == {True, False}


# the goal is boxed in by two walls and the workspace boundary
ENCLOSED = {**BASE_2D, "start": [1.0, 1.0], "goal": [8.5, 8.5], "sensor": {"max_range": 2.0},
            "obstacles": [{"rectangle": {"min": [6, 6], "max": [10, 6.5]}},
                          {"rectangle": {"min": [6, 6], "max": [6.5, 10]}}]}


@pytest.mark.parametrize("variant", ["bug2", "bug1", "sensor"])
def test_unreachable_goal_is_a_detected_failure(variant):
    status, p = drive(BugPlanner, BugConfig(variant=variant), parse_scene(ENCLOSED, "enclosed"))
    assert status == "approximate_solution"  # drove, did not arrive
    assert "unreachable" in p.last_reason or "leave point" in p.last_reason


# -- HIMM --


def test_himm_update_rule_on_hand_built_readings():
    g = HistogramGrid((0.0, 0.0), (2.0, 1.0), 0.1)
    g.cv[5:9, 5] = 4  # cells along the axis between the sensor and the echo
    g.update_scan((0.05, 0.55), [0.0], [1.2], max_range=2.0)  # echo at x = 1.25
    hit = g.index((1.25, 0.55))
    assert g.cv[hit] == 3  # I+ = 3, no occupied neighbours for the GRO to add
    assert (g.cv[5:9, 5] == 3).all()  # I- = 1 on the axis
    assert g.cv[0, 5] == 0  # never below 0
    g.cv[hit[0] + 1, hit[1]] = 10  # an occupied neighbour: the GRO grows the cell faster
    g.update_scan((0.05, 0.55), [0.0], [1.2], max_range=2.0)
    assert g.cv[hit] == min(CV_MAX, round(3 + 3 + 0.5 * 10))
    for _ in range(10):
        g.update_scan((0.05, 0.55), [0.0], [1.2], max_range=2.0)
    assert g.cv[hit] == CV_MAX  # capped at 15
    g.update_scan((0.05, 0.55), [0.0], [2.0], max_range=2.0)  # no echo: the axis is decremented
    assert g.cv[hit] == CV_MAX - 1


def test_polar_histogram_on_a_known_grid():
    g = HistogramGrid((0.0, 0.0), (3.3, 3.3), 0.1)
    g.cv[25, 16] = 15  # one cell due east of the robot at (1.65, 1.65)
    cv, centers = g.window((1.65, 1.65), 33)
    d_max = math.sqrt(2) * 16 * 0.1
    h = polar_histogram(cv, centers, (1.65, 1.65), 5.0, d_max)
    assert len(h) == 72 and np.flatnonzero(h).tolist() == [0]
    dist = math.dist(g.lo + (np.array([25, 16]) + 0.5) * g.cell, (1.65, 1.65))
    assert h[0] == pytest.approx(15**2 * (d_max - dist))
    hs = smooth(h, 5)
    assert hs[0] == pytest.approx(6 * h[0] / 11) and hs[5] == pytest.approx(h[0] / 11)
    assert hs[6] == 0 and hs[-5] == pytest.approx(h[0] / 11)


def test_valley_selection():
    h = np.zeros(72)
    h[0:10] = 100.0  # blocked toward the target (sector 3)
    k = select_direction(h, 3, threshold=50.0, s_max=18)
    assert k == pytest.approx((10 + 28) / 2) or k == pytest.approx((71 - 18 + 71) / 2 % 72)
    assert select_direction(np.zeros(72), 40, 50.0, 18) == 40.0
    assert select_direction(np.full(72, 100.0), 40, 50.0, 18) is None


@pytest.mark.parametrize("path", ["basic/wall.yaml", "basic/boxes.yaml", "basic/discs.yaml",
                                  "cluttered/sparse-1.yaml", "cluttered/sparse-2.yaml"])
def test_himm_vfh_reaches_the_goal(path):
    status, p = drive(HimmPlanner, HimmConfig(), scene(path))
    assert status == "exact_solution", p.last_reason
    assert p.counters["grid_updates"] > 0


def test_himm_detects_a_trap():
    status, p = drive(HimmPlanner, HimmConfig(), scene("bugtrap/u-facing.yaml"))
    assert status == "approximate_solution" and "trapped" in p.last_reason


# -- APF --


def test_apf_reaches_the_goal_in_open_space():
    status, _ = drive(ApfPlanner, ApfConfig(), scene("cluttered/sparse-1.yaml"))
    assert status == "exact_solution"


def test_apf_reports_a_local_minimum_as_failure_not_success():
    status, p = drive(ApfPlanner, ApfConfig(), scene("basic/wall.yaml"))
    assert status == "approximate_solution" and "local minimum" in p.last_reason
    # it stopped in front of the wall, far from the goal
    assert math.dist(p.trajectory[-1], (9.2, 5.0)) > 3.0


def test_configs_are_validated():
    with pytest.raises(ValueError):
        BugConfig(variant="bug3")
    with pytest.raises(ValueError):
        HimmConfig(window=32)
    with pytest.raises(ValueError):
        ApfConfig(eta=0)


def test_many_queries_in_one_process():
    # reading the query through PlannerInputStates is safe over repeated solves
    sc = parse_scene({**BASE_2D, "obstacles": [], "start": [1, 1], "goal": [2, 2]}, "tiny")
    ss = make_setup(sc)
    si = ss.getSpaceInformation()
    obstacles, radius, sensor = problem_inputs(scene_problem(sc))
    ss.setPlanner(BugPlanner(si, BugConfig(), obstacles, radius, sensor))
    for k in range(120):
        a, b = si.allocState(), si.allocState()
        a[0], a[1], b[0], b[1] = 1.0 + 0.01 * k, 1.0, 2.0, 2.0
        ss.setStartAndGoalStates(a, b)
        assert status_name(ss.solve(2.0)) == "exact_solution"
        assert abs(ss.getSolutionPath().getState(0)[0] - (1.0 + 0.01 * k)) < 1e-12


# -- the two budgets of a simulated drive (evidence issue: like-for-like compute) --


def test_a_drive_is_bounded_by_its_own_compute_and_by_a_separate_simulation_budget():
    sc = scene(CONVEX)
    ss = make_setup(sc)
    obstacles, radius, sensor = problem_inputs(scene_problem(sc))
    p = BugPlanner(ss.getSpaceInformation(), BugConfig(variant="bug1"), obstacles, radius, sensor)
    ss.setPlanner(p)
    p.set_compute_limit(1e-9)  # nothing left to decide with: the compute budget ends it
    assert status_name(ss.solve(30.0)) == "timeout"
    assert p.last_reason_code is FailureCode.TIMEOUT and "compute budget" in p.last_reason
    p.set_compute_limit(30.0)  # ample compute, but the simulation budget (ptc) runs out
    assert status_name(ss.solve(1e-6)) == "timeout"
    assert p.last_reason_code is FailureCode.SIM_BUDGET
    p.set_compute_limit(math.inf)  # plain OMPL use: the ptc is the only limit
    assert status_name(ss.solve(1e-6)) == "timeout"
    assert p.last_reason_code is FailureCode.TIMEOUT
    assert status_name(ss.solve(30.0)) == "exact_solution"
    c = p.counters  # the simulator's sensing and checks are the world's time, not compute
    assert c["world_s"] > 0 and c["compute_s"] > 0


def test_the_harness_gives_simulated_drives_a_separate_budget(tmp_path):
    from benchmarks.harness.execute import execute
    from benchmarks.harness.records import RunSpec, RunStatus

    src = str(SCENES / CONVEX)
    tight = execute(RunSpec(src, "bug1", 0, 1, 1e-9, 4096, "thick", CONVEX, sim_limit_s=30.0))
    assert tight.status is RunStatus.TIMEOUT and "compute budget" in tight.message
    ok = execute(RunSpec(src, "bug1", 0, 1, 5.0, 4096, "thick", CONVEX, sim_limit_s=30.0))
    assert ok.status is RunStatus.SOLVED and ok.sim_limit_s == 30.0
    assert 0 < ok.compute_s < ok.time_s  # the simulator's share is not the planner's
    dwa = execute(RunSpec(src, "dwa", 0, 1, 5.0, 4096, "thick", CONVEX, sim_limit_s=30.0))
    assert 0 < dwa.compute_s < dwa.time_s and dwa.counters["world_s"] > 0
    # the run id names the separate budget: a sweep with another budget is another sweep
    a = RunSpec(src, "bug1", 0, 1, 5.0, 4096, "thick", CONVEX)
    assert a.run_id != RunSpec(src, "bug1", 0, 1, 5.0, 4096, "thick", CONVEX,
                               sim_limit_s=30.0).run_id


def test_anytime_planners_record_ompl_progress_and_simplify_entries_their_raw_path():
    from benchmarks.harness.execute import execute
    from benchmarks.harness.records import RunSpec

    src = str(SCENES / "basic" / "wall.yaml")
    # an anytime planner refines until its limit: the limit is the experiment here, and
    # 2 s is 100x what RRT* needs for its first path on this scene (~10 ms) and 40 of
    # OMPL's 0.05 s progress periods, so no machine's speed decides the assertions
    star = execute(RunSpec(src, "rrtstar", 0, 3, 2.0, 4096, "basic"))
    assert star.succeeded and len(star.progress) >= 2
    times = [s["time REAL"] for s in star.progress]
    costs = [s["best cost REAL"] for s in star.progress if math.isfinite(s["best cost REAL"])]
    assert all(b - a >= 0.049 for a, b in zip(times, times[1:]))  # OMPL's 0.05 s period
    assert costs == sorted(costs, reverse=True)  # an anytime planner's best cost only falls
    assert star.length_m <= costs[-1] + 1e-9  # its final path is its best
    assert not math.isfinite(star.simplification_s)
    simp = execute(RunSpec(src, "rrtconnect+simplify", 0, 3, 0.4, 4096, "basic"))
    assert simp.succeeded and simp.progress == []  # RRT-Connect has no progress properties
    assert 0 < simp.simplification_s < simp.time_s
    assert simp.raw_length_m >= simp.length_m - 1e-9  # the simplifier only shortens


def test_edge_detection_stops_to_scan_and_its_stops_count_in_its_travel_time():
    from benchmarks.harness.execute import SPEED_MPS, execute
    from benchmarks.harness.records import RunSpec, RunStatus

    src = str(SCENES / "basic" / "wall.yaml")
    r = execute(RunSpec(src, "edge-detect", 0, 1, 5.0, 4096, "basic", sim_limit_s=30.0))
    assert r.status is RunStatus.SOLVED
    stops, stopped = r.counters["stops"], r.counters["stopped_s"]
    assert stops >= 1 and stopped == pytest.approx(stops * 3 * 0.5)  # 3 scans of 0.5 s
    assert r.travel_s == pytest.approx(r.length_m / SPEED_MPS + stopped)
    free = execute(RunSpec(str(SCENES / "basic" / "open.yaml"), "edge-detect", 0, 1, 5.0,
                           4096, "basic", sim_limit_s=30.0))
    assert free.succeeded and free.counters["stops"] == 0  # nothing in the way: no stop


def test_find_edges_names_both_ends_of_the_obstacle_ahead():
    from baselines.edge import find_edges

    a = np.radians(np.arange(0, 360, 22.5))
    r = np.full(16, 4.0)
    r[[14, 15, 0, 1, 2]] = [1.3, 1.1, 1.0, 1.1, 1.25]  # a wall ahead, five beams wide
    (la, lr), (ra, rr) = find_edges(a, r, 4.0, 0.0, 0.5)
    assert round(np.degrees(la)) == 45 and lr == 1.25
    assert round(np.degrees(ra)) == 315 and rr == 1.3
    assert find_edges(a, np.full(16, 1.0), 4.0, 0.0, 0.5) is None  # walled in: no edge
    r[8] = 1.0  # another obstacle behind, not joined to the one ahead
    assert find_edges(a, r, 4.0, 0.0, 0.5)[0][1] == 1.25


def test_wall_following_goes_to_the_nearest_wall_first():
    from benchmarks.harness.execute import execute
    from benchmarks.harness.records import RunSpec, RunStatus

    r = execute(RunSpec(str(SCENES / "basic" / "wall.yaml"), "wall-follow", 0, 1, 5.0, 4096,
                        "basic", sim_limit_s=30.0))
    assert r.status is RunStatus.SOLVED and r.counters["walls"] == 1


def _ga_problems():
    from baselines import ga
    from benchmarks.world.problem import scene_problem

    return [scene_problem(load_scene(SCENES / key)) for key in ga.TRAINING[:1]]


def test_ga_training_is_reproducible_from_its_seed():
    from baselines import ga

    problems = _ga_problems()
    a = ga.evolve(problems, seed=5, population=4, generations=2, max_steps=150)
    b = ga.evolve(problems, seed=5, population=4, generations=2, max_steps=150)
    assert a == b  # same seed, same chromosome and fitness
    assert len(a[0]) == ga.N_FEEDBACK and all(0 <= g < len(ga.ATTITUDES_DEG) for g in a[0])
    # the fitness reported is the chromosome's own
    assert a[1] == pytest.approx(ga.drive(a[0], ga.arena_of(problems[0]), 150))


def test_ga_chromosome_maps_each_feedback_to_an_attitude():
    from baselines import ga

    with pytest.raises(ValueError):
        ga.GaConfig(genome=(0,) * 5)
    with pytest.raises(ValueError):
        ga.GaConfig(genome=(9,) * ga.N_FEEDBACK)
    # a chromosome of "turn right" everywhere drives away from the goal: it cannot be a
    # better fitness than the plain "go for the goal" on an open field
    arena = ga.arena_of(_ga_problems()[0])
    assert ga.drive((0,) * ga.N_FEEDBACK, arena) >= ga.drive((4,) * ga.N_FEEDBACK, arena)


def test_the_shipped_ga_genome_is_what_its_command_wrote():
    """The shipped chromosome drives its training scenes to exactly the fitness its
    header records (the number ``train-ga`` printed and wrote), it is the planner's
    default, and its header names the training scenes it was evolved on.  (Rerunning the
    documented 30 x 40 evolution takes minutes; ``test_train_ga_writes_the_same_genome_
    from_the_same_seed`` holds the command's determinism.)"""
    import numpy as np

    from baselines import ga, ga_genome

    assert len(ga_genome.GENOME) == ga.N_FEEDBACK
    assert ga.GaConfig().genome == tuple(ga_genome.GENOME)
    arenas = [ga.arena_of(scene_problem(load_scene(SCENES / key))) for key in ga.TRAINING]
    fitness = float(np.mean([ga.drive(ga_genome.GENOME, a) for a in arenas]))
    assert fitness == ga_genome.FITNESS
    assert all(f"- {key}" in ga_genome.__doc__ for key in ga.TRAINING)
    # a chromosome that never steers around anything does worse on the same scenes
    plain = float(np.mean([ga.drive((0,) * ga.N_FEEDBACK, a) for a in arenas]))
    assert plain < fitness
