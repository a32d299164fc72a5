"""The house refactor (issue 9) changed structure, not results.

``resources/basic_sweep_before_refactor.json`` holds the `basic` set's runs as the
harness computed them before the refactor (commit bc45b46; see resources/README.md).
The same runs (same scene, planner, seed, generous time limit) through today's harness
must give the same status and the very same path, for every planner that repeats under
one seed.

Since then one change of results was deliberate: issue 11 gave potplan's A* exact
distance potentials (``potentials="exact"``), so among the grid's shortest paths it
follows another one.  For the planners on them (:data:`EXACT_POTENTIALS`) the status
and the grid path's length must stay; a smoothed path must be no longer than before
plus the grid's rounding.  And issue 28 gave them the direct connection (ours,
``potplan.globalmap.ours.direct``): where the neighbour set's shortest moves from the
start to the goal are free, that is the path, whose length is the neighbour set's
distance between the start and the goal themselves, within the grid's rounding of the
grid path's (which joins them to cell centres).
"""

from __future__ import annotations

import json
from pathlib import Path

from baselines import registry
from benchmarks.harness.isolation import run_many
from benchmarks.harness.records import RunSpec, RunStatus, run_seed
from benchmarks.world.scenesets import resolve

from resources.make_basic_golden import TIME_LIMIT_S, path_sha
from support import SCENES

EXACT_POTENTIALS = {"potplan", "potplan-exact", "potplan+smooth"}

GOLDEN = json.loads((Path(__file__).parent / "resources" /
                     "basic_sweep_before_refactor.json").read_text())


def test_basic_sweep_gives_the_same_records_as_before_the_refactor():
    sources = {src.key: src for src in resolve("basic", SCENES)}
    assert sorted({g["scene"] for g in GOLDEN}) == sorted(sources)
    specs = []
    for g in GOLDEN:
        assert registry.get(g["planner"]).deterministic
        # the seed is the sweep's own: sweep seed 1 and the scene's key
        assert run_seed(1, g["scene"], g["planner"], 0) == g["seed"]
        specs.append(RunSpec(sources[g["scene"]].id, g["planner"], 0, g["seed"], TIME_LIMIT_S,
                             4096, "basic", g["scene"]))
    records = {(r.scene_key, r.planner): r for r in run_many(specs, jobs=2)}
    differences = []
    for g in GOLDEN:
        r = records[(g["scene"], g["planner"])]
        now = (r.status.value, len(r.path), path_sha(r.path))
        before = (g["status"], g["states"], g["path_sha"])
        if g["planner"] in EXACT_POTENTIALS:
            assert r.status.value == g["status"], (g["scene"], g["planner"])
            if r.status is RunStatus.SOLVED and "smooth" in g["planner"]:
                assert r.length_m <= g["length_m"] * (1 + 1e-3), (g["scene"], r.length_m)
            elif r.status is RunStatus.SOLVED and r.counters.get("direct"):
                cell = 10.0 / 200  # the basic scenes: 10 m rooms, 200 cells a side
                assert abs(r.length_m - g["length_m"]) <= 2 * 2**0.5 * cell, g["scene"]
            elif r.status is RunStatus.SOLVED:
                assert abs(r.length_m - g["length_m"]) <= 1e-6 * g["length_m"], g["scene"]
            continue
        if now != before:
            differences.append(f"{g['scene']} {g['planner']}: before {before}, now {now}")
        elif r.status is RunStatus.SOLVED:
            assert abs(r.length_m - g["length_m"]) <= 1e-9
    assert not differences, "\n".join(differences)
