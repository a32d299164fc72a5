"""The paper's planner: each step against its definition (Section 6.2), and the OMPL planner."""

from __future__ import annotations

import heapq
import math

import numpy as np
import pytest
from ompl import base as ob
from ompl import geometric as og
from ompl import tools as ot

from benchmarks.world.collision import CollisionWorld
from benchmarks.world.loader import parse_scene
from benchmarks.world.ompl_setup import make_setup, path_states, status_name
from benchmarks.world.scenesets import resolve
from potplan import PotentialAStar, PotentialAStarConfig, PotentialField, find_path
from potplan.globalmap.grid import GridSpec, directions_for_angle, neighbourhood
from potplan.globalmap.pipeline import (
    GeometryChecker,
    PlanningGeometry,
    fill_obstacles,
    modify_obstacles,
    obstacle_regions,
)
from potplan.globalmap.potentials import NO_RADIUS, OBSTACLE, OUTSIDE, UNREACHED, Potentials

from support import BASE_2D, REPO, SCENES

# -- neighbour sets (6.2.1.1 (iv), 6.2.2.4) --


def test_angle_resolution_gives_the_neighbour_set():
    assert [directions_for_angle(a) for a in (90, 45, 22.5)] == [4, 8, 16]
    assert neighbourhood(16).size == 16
    assert (1, 2) in neighbourhood(16).offsets
    assert math.isclose(max(neighbourhood(16).lengths), math.sqrt(5))
    # the paper's 3D matrix, in its order
    assert neighbourhood(6, 3).offsets == ((0, 0, 1), (0, 1, 0), (1, 0, 0), (0, 0, -1),
                                           (0, -1, 0), (-1, 0, 0))
    assert neighbourhood(18, 3).size == 18 and neighbourhood(26, 3).size == 26


def test_moves_keep_every_touched_cell_free():
    nb = neighbourhood(16)
    assert nb.touched[nb.offsets.index((1, 1))] == ((0, 1), (1, 0))
    assert set(nb.touched[nb.offsets.index((1, 2))]) == {(0, 1), (1, 1)}
    assert nb.touched[nb.offsets.index((1, 0))] == ()
    n3 = neighbourhood(26, 3)
    assert len(n3.touched[n3.offsets.index((1, 1, 1))]) == 6


@pytest.mark.parametrize("kind", list(Potentials))
def test_no_corner_cutting_in_the_wave(kind):
    occ = np.zeros((3, 3), dtype=bool)
    occ[1, 0] = occ[0, 1] = True  # (0,0) and (1,1) are diagonal, both orthogonals blocked
    f = PotentialField.from_occupancy(occ, 8, potentials=kind)
    pot = f.potentials(f.spec.flat((1, 1)))
    assert pot[f.spec.flat((0, 0))] == UNREACHED


# -- steps 2-4 --

SQUARE = np.array([[-0.2, -0.2], [0.2, -0.2], [0.2, 0.2], [-0.2, 0.2]])
U = np.array([[3, 3], [7, 3], [7, 7], [3, 7], [3, 6.2], [6.2, 6.2], [6.2, 3.8], [3, 3.8]])


def test_modified_obstacles_are_the_minkowski_sum():
    geo = PlanningGeometry((U,), SQUARE, (0, 0), (10, 10))
    (pieces,) = modify_obstacles(geo)
    import shapely

    grown = shapely.union_all([shapely.Polygon(p) for p in pieces])
    # for an axis-aligned polygon and a square robot the sum is the mitred offset
    want = shapely.Polygon(U).buffer(0.2, join_style="mitre")
    assert grown.symmetric_difference(want).area < 1e-9


def test_convex_hull_closes_the_trap_and_exact_keeps_it_open():
    geo = PlanningGeometry((U,), SQUARE, (0, 0), (10, 10))
    spec = GridSpec.covering((0, 0), (10, 10), 0.1, 1)
    inside_trap = spec.flat(spec.cell_of((5.0, 5.0)))
    hull = fill_obstacles(spec, obstacle_regions(modify_obstacles(geo), "convex")).reshape(-1)
    exact = fill_obstacles(spec, obstacle_regions(modify_obstacles(geo), "exact")).reshape(-1)
    assert hull[inside_trap] == OBSTACLE and exact[inside_trap] == UNREACHED
    assert (hull == OBSTACLE).sum() > (exact == OBSTACLE).sum()


# -- step 5: potentials --


@pytest.mark.parametrize("directions", [4, 8, 16])
def test_potentials_follow_the_paper(directions):
    rng = np.random.default_rng(directions)
    occ = rng.random((30, 20)) < 0.25
    occ[0, 0] = occ[29, 19] = False
    f = PotentialField.from_occupancy(occ, directions, potentials=Potentials.WAVEFRONT)
    goal = f.spec.flat((29, 19))
    pot = f.potentials(goal)
    grid = pot.reshape(f.spec.padded_shape)
    assert pot[goal] == 0
    r = f.nb.radius
    assert (grid[r:-r, r:-r][occ] == OBSTACLE).all()
    assert (grid[:r] == OUTSIDE).all() and (grid[:, -r:] == OUTSIDE).all()
    # every reached cell but the goal has a neighbour exactly one lower (wavefront)
    for c in np.flatnonzero((pot > 0) & (pot < UNREACHED)):
        lower = [pot[c + o] for d, o in enumerate(f.offsets)
                 if pot[c + o] == pot[c] - 1 and _allowed(pot, c, d, f)]
        assert lower, c


def dijkstra_all(occ, goal, directions):
    """Reference: every cell's shortest allowed path length to ``goal`` (no corner cutting)."""
    nb = neighbourhood(directions, occ.ndim)
    shape = occ.shape

    def free(c):
        return all(0 <= c[k] < shape[k] for k in range(len(c))) and not occ[c]

    dist = {goal: 0.0}
    todo = [(0.0, goal)]
    while todo:
        d, c = heapq.heappop(todo)
        if d > dist[c]:
            continue
        for v, length, touched in zip(nb.offsets, nb.lengths, nb.touched):
            n = tuple(a + b for a, b in zip(c, v))
            if not free(n) or not all(free(tuple(a + b for a, b in zip(c, t))) for t in touched):
                continue
            if d + length < dist.get(n, math.inf):
                dist[n] = d + length
                heapq.heappush(todo, (d + length, n))
    return dist


@pytest.mark.parametrize("directions,shape", [(8, (30, 20)), (16, (30, 20)), (26, (8, 7, 6))])
def test_exact_potentials_are_the_shortest_path_length_rounded_down(directions, shape):
    rng = np.random.default_rng(directions)
    occ = rng.random(shape) < 0.25
    goal = tuple(s - 1 for s in shape)
    occ[goal] = False
    f = PotentialField.from_occupancy(occ, directions)
    pot = f.potentials(f.spec.flat(goal))
    want = dijkstra_all(occ, goal, directions)
    moves = max(want.values()) / min(f.lengths)
    for idx in np.ndindex(*shape):
        got = int(pot[f.spec.flat(idx)])
        if occ[idx]:
            assert got == OBSTACLE
        elif idx not in want:
            assert got == UNREACHED
        else:  # every step cost is rounded down to 1/scale cell: at most one unit a move
            assert want[idx] - moves / f.scale <= got / f.scale <= want[idx] + 1e-12, idx
    assert f.radius == NO_RADIUS
    cells = f.distance_grid()  # in cells, NaN where blocked or unreached
    assert np.isnan(cells[occ]).all() and cells[goal] == 0.0
    assert np.nanmax(cells) == pytest.approx(max(want.values()), rel=1e-4)


def test_exact_wave_stops_once_the_start_is_settled_and_resumes_farther_out():
    occ = np.zeros((200, 50), dtype=bool)
    f = PotentialField.from_occupancy(occ, 8)
    goal = f.spec.flat((0, 0))
    near, far = f.spec.flat((20, 5)), f.spec.flat((199, 49))
    f.potentials(goal, until=[near])
    first = f.wave_expanded
    assert f.settled(near) and not f.settled(far)
    assert first < occ.size / 5  # the wave stopped about 20 cells out, not at the far end
    assert f.pot[near] / f.scale == pytest.approx(15 + 5 * math.sqrt(2), abs=1e-3)
    path = f.shortest_cells(near, goal)
    assert len(path) == 21 and f.search.expanded == 21  # A* expands only the path
    f.potentials(goal, until=[far])  # the same goal: the wave resumes, not restarts
    assert f.settled(far) and first + f.wave_expanded <= occ.size
    assert f.potentials(goal, until=[near]) is f.pot and f.wave_expanded == 0


def test_astar_on_an_unfinished_wave_is_still_optimal():
    rng = np.random.default_rng(5)
    occ = rng.random((60, 60)) < 0.3
    occ[0, 0] = occ[30, 30] = False
    f = PotentialField.from_occupancy(occ, 8)
    goal, start = f.spec.flat((30, 30)), f.spec.flat((0, 0))
    full = PotentialField.from_occupancy(occ, 8, potentials=Potentials.WAVEFRONT)
    full.potentials(goal)
    want = full.shortest_cells(start, goal)
    f.potentials(goal, until=[start])
    got = f.shortest_cells(start, goal)
    assert (want is None) == (got is None)
    if want is not None:
        assert sum(f.lengths[d] for _, d in got[1:]) == pytest.approx(
            sum(f.lengths[d] for _, d in want[1:]), rel=1e-12)


def _allowed(pot, c, d, f):
    return all(pot[c + t] not in (OBSTACLE, OUTSIDE) for t in
               f.tcells[f.tstart[d]:f.tstart[d + 1]])


# -- step 7: A* returns the shortest path for the neighbour set --


def dijkstra(occ, start, goal, directions):
    """Reference: the shortest allowed path length from start to goal, or None (the
    moves are symmetric, so it is the goal's Dijkstra distance of the start)."""
    return dijkstra_all(occ, goal, directions).get(start)


@pytest.mark.parametrize("directions,shape", [(4, (25, 18)), (8, (25, 18)), (16, (25, 18)),
                                              (6, (9, 8, 7)), (18, (9, 8, 7)),
                                              (26, (9, 8, 7))])
@pytest.mark.parametrize("kind", list(Potentials))
def test_astar_is_optimal_for_its_neighbour_set(directions, shape, kind):
    rng = np.random.default_rng(len(shape) * 100 + directions)
    for _ in range(12):
        occ = rng.random(shape) < 0.3
        start = tuple(int(rng.integers(s)) for s in shape)
        goal = tuple(int(rng.integers(s)) for s in shape)
        occ[start] = occ[goal] = False
        f = PotentialField.from_occupancy(occ, directions, potentials=kind)
        f.potentials(f.spec.flat(goal), until=[f.spec.flat(start)])
        path = f.shortest_cells(f.spec.flat(start), f.spec.flat(goal))
        want = dijkstra(occ, start, goal, directions)
        if want is None:
            assert path is None
            continue
        got = sum(f.lengths[d] for _, d in path[1:])
        assert got == pytest.approx(want, rel=1e-12)


# -- Procedure Find Path: failures, repair, modes --

WORLD_SCENE = {**BASE_2D, "obstacles": [{"rectangle": {"min": [4, 0], "max": [6, 8]}}]}


def _planner_setup(scene_dict, config=None, geometry=True):
    config = config if config is not None else PotentialAStarConfig()
    scene = parse_scene(scene_dict, "t")
    ss = make_setup(scene)
    p = PotentialAStar(ss.getSpaceInformation(), config,
                       geometry=scene.planning_geometry() if geometry else None)
    ss.setPlanner(p)
    return scene, ss, p


def _set_query(ss, start, goal):
    si = ss.getSpaceInformation()
    a, b = si.allocState(), si.allocState()
    for k in range(len(start)):
        a[k], b[k] = start[k], goal[k]
    ss.setStartAndGoalStates(a, b)


def test_path_is_certified_and_exact_at_both_ends():
    scene, ss, p = _planner_setup(WORLD_SCENE)
    assert status_name(ss.solve(5.0)) == "exact_solution"
    states = path_states(ss.getSolutionPath(), 2)
    assert states[0] == scene.start and states[-1] == scene.goal
    assert CollisionWorld(scene).path_valid(states)


def test_invalid_start_and_unreachable_goal():
    scene, ss, p = _planner_setup(WORLD_SCENE)
    _set_query(ss, (5.0, 4.0), (9.0, 9.0))  # inside the wall
    assert status_name(ss.solve(5.0)) == "invalid_start"
    # the goal is boxed in by two walls and the workspace boundary
    walled = {**BASE_2D, "goal": [8.5, 8.5],
              "obstacles": [{"rectangle": {"min": [6, 6], "max": [10, 6.5]}},
                            {"rectangle": {"min": [6, 6], "max": [6.5, 10]}}]}
    scene, ss, p = _planner_setup(walled)
    assert status_name(ss.solve(5.0)) == "infeasible"
    assert "infinite" in p.last_result.reason


def test_terminated_ptc_returns_at_once():
    scene, ss, p = _planner_setup(WORLD_SCENE)
    ss.setup()
    pdef = ss.getProblemDefinition()
    p.setProblemDefinition(pdef)
    status = p.solve(ob.plannerAlwaysTerminatingCondition())
    assert status_name(status) in ("timeout", "exact_solution")
    assert not pdef.hasSolution() or status_name(status) == "exact_solution"


def test_repair_forbids_moves_that_clip_a_grown_obstacle():
    # a thin diagonal wall whose grown outline lies between cell centres in places: some
    # grid moves cross it; the planner must notice and route around, certified
    wall = [[3.02, 2.0], [3.12, 2.0], [7.12, 8.0], [7.02, 8.0]]
    d = {**BASE_2D, "robot": {"polygon": [[-0.01, -0.01], [0.01, -0.01], [0.01, 0.01],
                                          [-0.01, 0.01]]},
         "start": [6.0, 3.0], "goal": [3.0, 7.0], "obstacles": [{"polygon": wall}]}
    scene, ss, p = _planner_setup(d, PotentialAStarConfig(resolution=0.25))
    assert status_name(ss.solve(5.0)) == "exact_solution"
    assert p.last_result.repairs > 0
    assert CollisionWorld(scene).path_valid(path_states(ss.getSolutionPath(), 2))


def test_descent_mode_reaches_the_goal_certified():
    scene, ss, p = _planner_setup(WORLD_SCENE, PotentialAStarConfig(mode="descent"))
    assert status_name(ss.solve(5.0)) == "exact_solution"
    states = path_states(ss.getSolutionPath(), 2)
    assert CollisionWorld(scene).path_valid(states)
    # the descent path is never shorter than A*'s
    _, ss2, _ = _planner_setup(WORLD_SCENE)
    ss2.solve(5.0)
    assert ss.getSolutionPath().length() >= ss2.getSolutionPath().length() - 1e-9


def test_smoothing_shortens_and_stays_certified():
    scene, ss, p = _planner_setup(WORLD_SCENE, PotentialAStarConfig(smooth=True))
    ss.solve(5.0)
    smooth = ss.getSolutionPath().length()
    _, ss2, _ = _planner_setup(WORLD_SCENE)
    ss2.solve(5.0)
    assert smooth < ss2.getSolutionPath().length()
    assert CollisionWorld(scene).path_valid(path_states(ss.getSolutionPath(), 2))


# -- the OMPL planner in plain OMPL code --


def plain_problem():
    space = ob.RealVectorStateSpace(2)
    space.setBounds(0.0, 10.0)
    ss = og.SimpleSetup(space)
    ss.setStateValidityChecker(lambda s: not (4 < s[0] < 6 and s[1] < 8))
    si = ss.getSpaceInformation()
    _set_query(ss, (1.0, 1.0), (9.0, 1.0))
    return ss, si


def test_plans_from_a_lambda_checker_without_geometry():
    ss, si = plain_problem()
    p = PotentialAStar(si, PotentialAStarConfig(resolution=0.1))
    ss.setPlanner(p)
    assert status_name(ss.solve(5.0)) == "exact_solution"
    states = path_states(ss.getSolutionPath(), 2)
    assert states[0] == (1.0, 1.0) and states[-1] == (9.0, 1.0)
    for x, y in states:
        assert not (4 < x < 6 and y < 8)
    assert max(y for _, y in states) >= 8.0


def test_multi_query_reuses_the_potentials_and_clear_drops_them():
    ss, si = plain_problem()
    p = PotentialAStar(si, PotentialAStarConfig(resolution=0.1))
    ss.setPlanner(p)
    ss.solve(5.0)
    first = p.field
    _set_query(ss, (2.0, 5.0), (9.0, 1.0))  # same goal
    assert status_name(ss.solve(5.0)) == "exact_solution"
    assert p.field is first and p.timings["grid_s"] == 0.0 and p.timings["wave_s"] == 0.0
    assert path_states(ss.getSolutionPath(), 2)[0] == (2.0, 5.0)
    p.clear()
    assert p.field is None
    _set_query(ss, (1.0, 1.0), (9.0, 1.0))
    assert status_name(ss.solve(5.0)) == "exact_solution"


def test_generic_mode_fills_the_grid_with_the_checkers_batch_method():
    # without geometry potplan classifies cell centres by the validity checker; the
    # suite's checker offers valid_many, which must give the very grid of the per-cell
    # fallback (a checker without the method) and be called instead of isValid
    scene = parse_scene({**WORLD_SCENE, "obstacles": WORLD_SCENE["obstacles"] + [
        {"polygon": [[1, 6], [3, 6], [2, 8]]}]}, "t")
    fields = []
    for batch in (True, False):
        ss = make_setup(scene)
        si = ss.getSpaceInformation()
        calls = []
        if batch:
            inner = ss.validity_checker.valid_many
            ss.validity_checker.valid_many = \
                lambda pts, calls=calls, inner=inner: calls.append(len(pts)) or inner(pts)
        else:
            world = ss.world
            ss.setStateValidityChecker(lambda st, w=world: w.is_valid((st[0], st[1])))
        p = PotentialAStar(si, PotentialAStarConfig(resolution=0.1))
        ss.setPlanner(p)
        assert status_name(ss.solve(5.0)) == "exact_solution"
        assert CollisionWorld(scene).path_valid(path_states(ss.getSolutionPath(), 2))
        assert (sum(calls) == p.field.spec.cells) if batch else not calls
        fields.append(p.field.blocked_mask)
    assert (fields[0] == fields[1]).all()


def test_a_new_problem_definition_on_the_same_space_reuses_the_map():
    # OMPL's contract: the planner belongs to one SpaceInformation; a new problem
    # definition is a new query on the same map, so the grown and filled grid is kept
    ss, si = plain_problem()
    p = PotentialAStar(si, PotentialAStarConfig(resolution=0.1))
    ss.setPlanner(p)
    ss.solve(5.0)
    grid = p.field
    far = (0.3, 0.3)  # farther from the goal than the first start: the wave resumes
    for start, goal in [(far, (9.0, 1.0)), ((1.0, 1.0), (9.0, 9.0))]:
        pdef = ob.ProblemDefinition(si)
        a, b = si.allocState(), si.allocState()
        a[0], a[1] = start
        b[0], b[1] = goal
        pdef.setStartAndGoalStates(a, b)
        p.setProblemDefinition(pdef)
        assert status_name(p.solve(ob.timedPlannerTerminationCondition(5.0))) == \
            "exact_solution"
        assert p.field is grid and p.timings["grid_s"] == 0.0
        assert p.counters["wave_expanded"] > 0  # resumed (same goal) or new goal
        assert p.counters["wave_cells_per_ms"] == pytest.approx(
            p.counters["wave_expanded"] / (p.timings["wave_s"] * 1e3))
        path = pdef.getSolutionPath()
        assert (path.getState(0)[0], path.getState(0)[1]) == start
    p.clear()
    assert p.field is None


def test_planner_data_exports_the_path():
    ss, si = plain_problem()
    p = PotentialAStar(si, PotentialAStarConfig(resolution=0.1))
    ss.setPlanner(p)
    ss.solve(5.0)
    data = ob.PlannerData(si)
    p.fill_planner_data(data)
    assert data.numVertices() == ss.getSolutionPath().getStateCount()
    assert data.numStartVertices() == 1 and data.numGoalVertices() == 1
    assert data.numEdges() == data.numVertices() - 1
    ss.getPlannerData(ob.PlannerData(si))  # C++ callers get OMPL's base answer, no crash


def test_works_in_ompl_benchmark_next_to_rrtconnect(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # ot.Benchmark writes ompl_<host>_<date>.console here
    ss, si = plain_problem()
    b = ot.Benchmark(ss, "potplan")
    b.addPlanner(PotentialAStar(si, PotentialAStarConfig(resolution=0.1)))
    b.addPlanner(og.RRTConnect(si))
    req = ot.Request()
    req.maxTime, req.runCount, req.displayProgress = 2.0, 3, False
    b.benchmark(req)
    log = tmp_path / "b.log"
    b.saveResultsToFile(str(log))
    text = log.read_text()
    assert "PotentialAStar" in text and "RRTConnect" in text


def test_hundreds_of_queries_in_one_process():
    ss, si = plain_problem()
    p = PotentialAStar(si, PotentialAStarConfig(resolution=0.25))
    ss.setPlanner(p)
    rng = np.random.default_rng(0)
    solved = 0
    for _ in range(300):
        a = (float(rng.uniform(0, 4)), float(rng.uniform(0, 10)))
        _set_query(ss, a, (9.0, 1.0))
        solved += status_name(ss.solve(10.0)) == "exact_solution"
    assert solved == 300


def test_config_is_validated():
    with pytest.raises(ValueError, match="hull"):
        PotentialAStarConfig(hull="round")
    with pytest.raises(ValueError, match="directions"):
        PotentialAStarConfig(directions=7)
    with pytest.raises(ValueError, match="resolution"):
        PotentialAStarConfig(resolution=-1)


# -- shipped scenes: certified or honest failure --

def _hand_made_or_quick(src) -> bool:
    text = src.path.read_text(encoding="utf-8")
    return "family:" not in text or "quick]" in text


#: the hand-made scenes and each family's quick members (every family member would be
#: minutes of planning; the families differ from these only in their parameter)
SHIPPED_2D = [s for name in ("basic", "cluttered", "maze", "narrow", "bugtrap", "thick")
              for s in resolve(name, SCENES) if _hand_made_or_quick(s)]


@pytest.mark.parametrize("source", SHIPPED_2D, ids=lambda s: f"{s.set_name}/{s.path.stem}")
def test_shipped_scene_paths_are_certified_by_the_collision_world(source):
    scene = source.load()
    ss = make_setup(scene)
    p = PotentialAStar(ss.getSpaceInformation(), PotentialAStarConfig(hull="exact"),
                       geometry=scene.planning_geometry())
    ss.setPlanner(p)
    status = status_name(ss.solve(10.0))
    if status == "exact_solution":
        assert ss.world.path_valid(path_states(ss.getSolutionPath(), 2))
    else:  # only a passage narrower than a cell may fail, and it says why
        assert scene.name in ("narrow-gap-1.05", "narrow-passage-width1.05-robotsquare-s0",
                              "narrow-passage-width1.05-robotl-s0"), scene.name
        assert p.last_result.reason


def test_3d_scene():
    scene = resolve(str(SCENES / "3d" / "pillars.yaml"))[0].load()
    ss = make_setup(scene)
    ss.setPlanner(PotentialAStar(ss.getSpaceInformation(), geometry=scene.planning_geometry()))
    assert status_name(ss.solve(20.0)) == "exact_solution"
    assert ss.world.path_valid(path_states(ss.getSolutionPath(), 3))


def test_geometry_checker_segments():
    c = GeometryChecker([np.array([[4.0, 0.0], [6.0, 0.0], [6.0, 8.0], [4.0, 8.0]])],
                        (0, 0), (10, 10))
    assert not c.segment_free((1, 1), (9, 1))
    assert c.segment_free((1, 9), (9, 9))
    assert c.segment_free((4.0, 9.0), (4.0, 8.0))  # touching the corner is free
    assert not c.segment_free((1, 1), (11, 1))  # leaves the workspace


def test_find_path_directly():
    occ = np.zeros((20, 20), dtype=bool)
    occ[10, :15] = True
    f = PotentialField.from_occupancy(occ, 8)

    class Free:
        def state_free(self, q):
            return 0 <= q[0] <= 20 and 0 <= q[1] <= 20

        def segment_free(self, a, b):
            return True

    r = find_path(f, (0.5, 0.5), (19.5, 0.5), Free())
    assert r.solved and r.path[0] == (0.5, 0.5) and r.path[-1] == (19.5, 0.5)
    assert max(y for _, y in r.path) >= 15.5


def test_vectorised_growth_equals_each_obstacles_own_minkowski_sum():
    # the whole map grown in one batch (convex obstacles as themselves, the U decomposed)
    # must be, obstacle by obstacle, the exact sum of geometry.grow_polygon, for a
    # non-convex robot too; the paper's hull of each is the hull of that sum
    import shapely

    from potplan.globalmap.geometry import grow_polygon

    rng = np.random.default_rng(3)
    boxes = [np.array([[x, y], [x + w, y], [x + w, y + h], [x, y + h]])
             for x, y, w, h in rng.uniform([0, 0, 0.1, 0.1], [9, 9, 1, 1], (20, 4))]
    tri = np.array([[1.0, 1.0], [2.0, 1.2], [1.4, 2.0]])
    obstacles = boxes[:10] + [U, tri[::-1]] + boxes[10:]  # one clockwise triangle
    l_robot = np.array([[-0.2, -0.2], [0.3, -0.2], [0.3, -0.05], [-0.05, -0.05],
                        [-0.05, 0.3], [-0.2, 0.3]])
    geo = PlanningGeometry(tuple(obstacles), l_robot, (0, 0), (10, 10))
    grown = modify_obstacles(geo)
    hulls = obstacle_regions(grown, "convex")
    assert len(grown) == len(obstacles) == len(hulls)
    for obs, pieces, hull in zip(obstacles, grown, hulls):
        got = shapely.union_all([shapely.Polygon(p) for p in pieces])
        want = grow_polygon(obs, l_robot, exact=True)
        assert got.symmetric_difference(want).area < 1e-9
        assert shapely.Polygon(hull).symmetric_difference(want.convex_hull).area < 1e-9


@pytest.mark.parametrize("directions", [8, 4])  # the unrolled and the general kernel
def test_a_distance_that_would_overflow_restarts_the_wave_at_a_coarser_scale(directions):
    # a far cell must never be left UNREACHED because its distance passed the limit
    from potplan.globalmap.ours.exact_distance import DistanceWave

    occ = np.zeros((40, 3), dtype=bool)
    f = PotentialField.from_occupancy(occ, directions)
    pot = f.fresh_potentials()
    w = DistanceWave(pot, f.spec.flat((0, 0)), f.offsets, f.tstart, f.tcells, f.lengths,
                     f.padded_shape)
    w.scale = 2**27  # 39 cells at this scale pass the int32 limit of the potentials
    w._start_over()
    assert w.run()
    assert w.restarts == 1 and w.scale == 2**23 and w.expanded > occ.size
    assert pot[f.spec.flat((39, 0))] / w.scale == pytest.approx(39.0)


def test_the_wave_grows_its_queues_and_stays_exact_on_a_large_open_grid():
    # the front of an 800^2 open grid outgrows the buckets' first capacity (1024 entries)
    from potplan.globalmap.ours.exact_distance import DistanceWave

    n = 800
    f = PotentialField.from_occupancy(np.zeros((n, n), dtype=bool), 8)
    pot = f.fresh_potentials()
    w = DistanceWave(pot, f.spec.flat((0, 0)), f.offsets, f.tstart, f.tcells, f.lengths,
                     f.padded_shape)
    first = w.buckets.shape[1]
    assert w.run()
    assert w.expanded == n * n and w.buckets is None  # complete, the frontier released
    assert w.grown >= 1
    i, j = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    octile = np.maximum(i, j) + (math.sqrt(2) - 1) * np.minimum(i, j)  # no obstacle
    got = pot.reshape(f.padded_shape)[1:-1, 1:-1] / w.scale
    assert np.all(got <= octile + 1e-12) and np.all(got >= octile - 2 * n / w.scale)
    assert first == 1024


@pytest.mark.parametrize("shape,directions,kind", [((24, 21, 17), 26, "26"),
                                                  ((90, 70), 8, "octile")])
def test_the_written_out_kernels_give_the_general_kernels_potentials(shape, directions, kind):
    # the unrolled kernels hard-code each move's rule; they must settle exactly what the
    # general kernel settles from the touched-cell lists: stopped at a target, resumed in
    # small budgets (RUNNING), with the buckets grown from a tiny capacity, and complete
    from potplan.globalmap.ours.exact_distance import DistanceWave

    rng = np.random.default_rng(directions)
    occ = rng.random(shape) < 0.25
    goal = tuple(s // 2 for s in shape)
    far = tuple(0 for _ in shape)
    occ[goal] = occ[far] = False
    f = PotentialField.from_occupancy(occ, directions)
    waves = []
    for unrolled in (True, False):
        pot = f.fresh_potentials()
        w = DistanceWave(pot, f.spec.flat(goal), f.offsets, f.tstart, f.tcells, f.lengths,
                         f.padded_shape, unrolled=unrolled)
        w.buckets = w.buckets[:, :64]  # grow from 64 entries
        assert w.kernel == (kind if unrolled else "general")
        assert w.run([f.spec.flat(far)], budget=97)
        waves.append((pot.copy(), w.radius, w.expanded))
        assert w.run()
        waves.append((pot.copy(), w.radius, w.expanded))
        assert w.grown >= 1
    (a, ra, ea), (b, rb, eb), (c, rc, ec), (d, rd, ed) = waves
    assert ra == rc and ea == ec and np.array_equal(a, c)  # stopped at the same point
    assert rb == rd == NO_RADIUS and eb == ed and np.array_equal(b, d)


def test_the_written_out_3d_kernel_is_its_generators_output():
    from potplan.globalmap.ours import unroll

    assert (REPO / "potplan/globalmap/ours/wave26.py").read_text() == unroll.source()


@pytest.mark.parametrize("count", [3, 40])  # few targets tested on each pop, many in rounds
def test_the_wave_stops_once_every_target_is_settled(count):
    rng = np.random.default_rng(count)
    occ = rng.random((120, 120)) < 0.2
    occ[0, 0] = False
    full = PotentialField.from_occupancy(occ, 8)
    whole = full.potentials(full.spec.flat((0, 0))).copy()  # the complete wave
    near = [full.spec.flat((x, y)) for x in range(40) for y in range(40)]
    near = [c for c in near if 0 <= whole[c] < 2**31 - 2]  # reachable (an unreachable
    cells = [int(c) for c in rng.choice(near, count, replace=False)]  # one needs it all)
    f = PotentialField.from_occupancy(occ, 8)
    f.potentials(f.spec.flat((0, 0)), until=cells)
    assert all(f.settled(c) for c in cells) and f.wave_expanded < (~occ).sum() / 2
    assert [int(f.pot[c]) for c in cells] == [int(whole[c]) for c in cells]
