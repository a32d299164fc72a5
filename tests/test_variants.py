"""Parameter sweeps: planner variants named by their settings, grids, sweep files, and
what the store, the OMPL logs and the report make of them."""

from __future__ import annotations

import json
import sqlite3
import subprocess
import sys
from pathlib import Path

import pytest

from baselines import registry
from baselines.variants import VariantError, expand, split_planners
from benchmarks.cli.planners import load_sweep, planner_names
from benchmarks.errors import UsageError

from support import REPO, SCENES


def test_a_variant_is_its_base_planner_with_the_settings_its_name_gives():
    v = registry.get("potplan[directions=16;resolution=0.05]")
    base = registry.get("potplan")
    assert (v.config.directions, v.config.resolution) == (16, 0.05)
    assert v.kind is base.kind and v.tags == base.tags and v.factory == base.factory
    assert v.config_hash() != base.config_hash()  # its own run ids
    assert "potplan[directions=16;resolution=0.05]" not in registry.names()
    assert registry.get("bug2[variant=bug1]").config.variant == "bug1"


@pytest.mark.parametrize("name,fragment", [
    ("potplan[directon=8]", "directon: unknown field (did you mean 'directions'?)"),
    ("potplan[directions=x]", "directions: 'x' is not a valid int"),
    ("potplan[resolution=-1]", "resolution: resolution must be a positive number"),
    ("rrtconnect[range=0.5]", "range: unknown field; fields: range_fraction, goal_bias"),
    ("potplan[directions]", "'directions' is not field=value"),
])
def test_a_bad_setting_names_its_field(name, fragment):
    with pytest.raises(VariantError) as e:
        registry.get(name)
    assert fragment in str(e.value) and "\n" not in str(e.value)


def test_a_grid_is_every_combination_in_the_order_given():
    items = split_planners("rrt,potplan[resolution=0.05,0.1;directions=8,16],bug2")
    assert items == ["rrt", "potplan[resolution=0.05,0.1;directions=8,16]", "bug2"]
    assert [n for n, _ in expand(items[1])] == [
        "potplan[resolution=0.05;directions=8]", "potplan[resolution=0.05;directions=16]",
        "potplan[resolution=0.1;directions=8]", "potplan[resolution=0.1;directions=16]"]
    assert planner_names("rrtconnect[range_fraction=0.1,0.3],rrtconnect") == [
        "rrtconnect[range_fraction=0.1]", "rrtconnect[range_fraction=0.3]", "rrtconnect"]
    with pytest.raises(UsageError, match="--planners: potplan\\[hull=x\\]"):
        planner_names("potplan[hull=x]")
    with pytest.raises(VariantError, match="without"):
        split_planners("potplan[resolution=0.1")


def test_a_sweep_file_gives_the_same_grid_and_names_its_bad_field(tmp_path):
    f = tmp_path / "sweep.yaml"
    f.write_text("planners:\n  potplan: {resolution: [0.05, 0.1], directions: 16}\n"
                 "  bug2: {}\nscenes: [basic]\n")
    names, scenes = load_sweep(str(f))
    assert names == ["potplan[resolution=0.05;directions=16]",
                     "potplan[resolution=0.1;directions=16]", "bug2"] and scenes == ["basic"]
    for text, fragment in (("planners:\n  potplan: {resolutio: [0.1]}\n",
                            "planners.potplan.resolutio: unknown field"),
                           ("planners:\n  potplan: {directions: [eight]}\n",
                            "planners.potplan.directions: 'eight' is not a valid int"),
                           ("planners:\n  potplann: {}\n", "planners.potplann: unknown planner"),
                           ("planners: [potplan]\n", "planners: expected a mapping"),
                           ("planner: {}\n", "planners: expected a mapping")):
        f.write_text(text)
        with pytest.raises(UsageError) as e:
            load_sweep(str(f))
        assert str(e.value).startswith(f"{f}: ") and fragment in str(e.value), str(e.value)


def test_a_grid_sweep_stores_each_variant_logs_its_settings_and_reports_them(tmp_path):
    out = tmp_path / "r"
    res = subprocess.run([sys.executable, "-m", "benchmarks", "run",
                          str(SCENES / "basic" / "wall.yaml"), str(SCENES / "basic" / "open.yaml"),
                          "--planners", "potplan[resolution=0.05,0.1;directions=8,16],bug2",
                          "--out", str(out), "-q"], cwd=REPO, capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    recs = [json.loads(line) for line in (out / "runs.jsonl").read_text().splitlines()]
    variants = {r["planner"] for r in recs} - {"bug2"}
    assert len(variants) == 4 and len({r["run_id"] for r in recs}) == len(recs) == 10
    by = {r["planner"]: r for r in recs}
    assert by["potplan[resolution=0.1;directions=16]"]["config"]["directions"] == 16
    assert len({by[v]["config_hash"] for v in variants}) == 4
    # OMPL logs: one per scene and settings, the settings as experiment properties, the
    # planner under its base name (Planner Arena filters on the parameters)
    log = (out / "ompl" / "wall--resolution-0.1--directions-16.log").read_text()
    assert "resolution REAL = 0.1" in log and "directions INTEGER = 16" in log
    assert "\npotplan\n" in log
    db = tmp_path / "arena.db"
    stats = Path(sys.executable).parent / "ompl_benchmark_statistics"
    subprocess.run([str(stats), *map(str, (out / "ompl").glob("*.log")), "-d", str(db)],
                   check=True, capture_output=True, cwd=str(tmp_path))
    rows = sqlite3.connect(db).execute("SELECT resolution, directions FROM experiments "
                                       "WHERE resolution IS NOT NULL").fetchall()
    assert sorted(set(rows)) == [(0.05, 8), (0.05, 16), (0.1, 8), (0.1, 16)]
    report = (out / "report.md").read_text()
    assert "## Parameter sweeps" in report and "### potplan: resolution, directions" in report
    assert "| 0.1 | 16 | 2 | 100% |" in report
