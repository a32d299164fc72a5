"""The generated report: self-contained, escaped, honest about n, verdicts from data."""

from __future__ import annotations

import math
import os
import re
import subprocess
import sys
from html.parser import HTMLParser

from baselines import registry
from benchmarks.harness.store import ResultStore
from benchmarks.report import write_report
from benchmarks.report.analysis import compare, judge_claims, table_rows

from support import REPO, SCENES, rec, runs


class Collector(HTMLParser):
    def __init__(self):
        super().__init__()
        self.srcs, self.hrefs, self.ids, self.tags = [], [], set(), []

    def handle_starttag(self, tag, attrs):
        self.tags.append(tag)
        for k, v in attrs:
            if k == "src":
                self.srcs.append(v)
            elif k == "href":
                self.hrefs.append(v)
            elif k == "id":
                self.ids.add(v)


def verdicts(records) -> dict:
    return {c.section: c for c in judge_claims(records)}


def test_tables_say_over_how_many_runs():
    rows = table_rows([rec("a", "s", index=0), rec("a", "s", "failed", index=1),
                       rec("b", "s", index=0)])
    assert [r.planner for r in rows] == ["b", "a"]  # sorted by success, then time
    a = rows[1]
    # times over solved runs only: the failed run's time is not a speed
    assert a.runs == 2 and a.solved == 1 and a.n_ratio == 1 and a.n_time == 1


def test_pairwise_tests_run_only_where_the_samples_can_reach_significance():
    small = [rec(p, "s", index=i) for p in "ab" for i in range(3)]
    assert all("sample too small" in c.verdict and math.isnan(c.p) for c in compare(small))
    big = [rec("a", "s", index=i) for i in range(6)] + \
        [rec("b", "s", "failed", time_s=0.001, index=i) for i in range(6)]
    by = {c.metric: c for c in compare(big)}
    assert by["success"].verdict.startswith("a succeeds more")  # McNemar on 6 pairs
    # b's failures are fast, but a failed run's time is no speed: no time sample for b
    assert by["compute time"].verdict.startswith("sample too small")


def test_report_is_self_contained_and_escaped(tmp_path):
    evil = tmp_path / "evil.yaml"
    text = (SCENES / "basic" / "wall.yaml").read_text()
    evil.write_text(text.replace("name: basic-wall", "name: <script>alert(1)</script>"))
    out = tmp_path / "r"
    env = {**os.environ, "POTPLAN_SCENES": str(SCENES)}
    res = subprocess.run([sys.executable, "-m", "benchmarks", "run", str(evil), "--planners",
                          "rrtconnect,potplan,bug-sensor", "--out", str(out)], cwd=REPO, env=env,
                         capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr
    html = (out / "report.html").read_text()
    assert "<script>alert(1)</script>" not in html and "&lt;script&gt;" in html
    assert "<script" not in html.lower()
    p = Collector()
    p.feed(html)
    assert p.srcs and all(s.startswith(("data:image/png;base64,", "data:image/gif;base64,",
                                        "data:image/svg+xml;base64,")) for s in p.srcs)
    assert not re.search(r"(src|href)=['\"]https?://", html)
    # every link is an anchor of this page or a data file next to it
    anchors = [h[1:] for h in p.hrefs if h.startswith("#")]
    assert anchors and set(anchors) <= p.ids
    files = [h for h in p.hrefs if not h.startswith("#")]
    assert {"runs.jsonl", "runs.csv", "runs.parquet", "meta.json", "ompl/"} <= set(files)
    assert all((out / h).exists() for h in files)
    for needle in ("Provenance", "The paper's claims", "git commit", "pairwise comparisons",
                   "Wilson 95%", "over solved runs only"):
        assert needle in html, needle
    md = (out / "report.md").read_text()
    assert "## The paper's claims" in md and "| potplan |" in md


def test_report_command_regenerates_without_running(tmp_path):
    out = tmp_path / "r"
    ResultStore(out / "runs.jsonl").path.parent.mkdir(parents=True)
    store = ResultStore(out / "runs.jsonl")
    for r in [rec("potplan", "basic", index=i) for i in range(3)]:
        store.append(r)
    env = {**os.environ, "POTPLAN_SCENES": str(SCENES)}
    res = subprocess.run([sys.executable, "-m", "benchmarks", "report", str(out), "-o",
                          str(tmp_path / "x.html")], cwd=REPO, env=env, capture_output=True,
                         text=True, timeout=300)
    assert res.returncode == 0, res.stderr
    assert (tmp_path / "x.html").exists() and (tmp_path / "x.md").exists()
    missing = subprocess.run([sys.executable, "-m", "benchmarks", "report", str(tmp_path / "no")],
                             cwd=REPO, env=env, capture_output=True, text=True, timeout=60)
    assert missing.returncode == 2 and "no runs.jsonl" in missing.stderr


def test_write_report_in_process(tmp_path):
    store = ResultStore(tmp_path / "runs.jsonl")
    for r in [rec("potplan", "basic", index=0), rec("rrt", "basic", "timeout", index=0)]:
        store.append(r)
    html, md = write_report(tmp_path, thumbnails=False)
    text = html.read_text()
    assert "timeout" in text and ">-<" in text  # missing data shown as such


def test_pairwise_comparisons_rank_only_significant_differences():
    from benchmarks.report.analysis import compare

    fast = [rec("a", "s", time_s=0.01 + 0.001 * i, index=i) for i in range(10)]
    slow = [rec("b", "s", time_s=1.0 + 0.01 * i, index=i) for i in range(10)]
    # c: paired with a, as often a little faster as a little slower
    same = [rec("c", "s", time_s=0.01 + 0.001 * i + (0.0005 if i % 2 else -0.0005), index=i)
            for i in range(10)]
    by = {(c.metric, c.a, c.b): c for c in compare(fast + slow + same)}
    assert by[("compute time", "a", "b")].verdict == "a faster"
    assert by[("compute time", "a", "c")].verdict == "no significant difference"
    assert by[("success", "a", "b")].verdict == "no significant difference"
    assert all(c.p_holm >= c.p for c in by.values() if math.isfinite(c.p))


def dyn(planner, status="solved", collisions=0, p95=0.01, index=0):
    r = rec(planner, "dynamic", status, index=index)
    r.dynamic, r.collisions, r.cycle_p95_s, r.control_period_s = True, collisions, p95, 0.1
    r.stopped_fraction = 0.1
    return r


def test_report_survives_runs_that_measured_nothing(tmp_path):
    store = ResultStore(tmp_path / "runs.jsonl")
    crashed = rec("potplan", "dynamic", "crash", index=0)
    crashed.dynamic, crashed.time_s = True, math.nan
    for r in [crashed, rec("bug2", "dynamic", "error", index=0)]:
        store.append(r)
    html, _ = write_report(tmp_path, thumbnails=False)
    claims = {c.section: c for c in judge_claims(store.records())}
    title = claims["abstract, 6.2.3"]
    assert title.verdict == "not tested" and title.ours.verdict != "supported"
    assert "crash" in html.read_text()


def test_a_dynamic_set_gets_replays_of_the_paper_planner_and_the_best_other(tmp_path):
    import base64
    import io

    from PIL import Image

    store = ResultStore(tmp_path / "runs.jsonl")
    for planner in ("potplan", "dwa"):
        r = rec(planner, "dynamic")
        r.scene = str(SCENES / "dynamic" / "one-crosser.yaml")
        r.dynamic, r.control_period_s = True, 0.1
        r.cycle_positions = [[0.8 + 0.1 * k, 5.0] for k in range(12)]
        r.collision_cycles = [3] if planner == "dwa" else []
        store.append(r)
    html = write_report(tmp_path)[0].read_text()
    (gif,) = re.findall(r"data:image/gif;base64,([A-Za-z0-9+/=]+)", html)
    with Image.open(io.BytesIO(base64.b64decode(gif))) as im:
        assert im.n_frames == 12
    assert "Replays: the paper's planner and the set's best other planner" in html


def test_scene_families_are_plotted_against_their_parameter():
    from benchmarks.report.figures import family_parameters, family_plot
    from benchmarks.world.loader import load_scene

    crossers = [load_scene(SCENES / "dynamic-families" / f"crossers-2-v{v}.yaml")
                for v in ("0.3", "1.5")]
    assert family_parameters(crossers[0]) == [("crossers", "crossers", 2.0),
                                              ("crossers", "speed", 0.3)]
    assert family_parameters(load_scene(SCENES / "basic" / "wall.yaml")) == []
    loaded = [(sc, [rec("potplan", "dynamic-families", index=k)]) for k, sc in enumerate(crossers)]
    assert family_plot(loaded, ["potplan"]).startswith("data:image/svg+xml;base64,")
    assert family_plot([(load_scene(SCENES / "basic" / "wall.yaml"), [])], ["potplan"]) is None


def test_which_planner_when_names_the_best_and_says_when_the_data_cannot_tell():
    from benchmarks.report.when import which_planner_when

    class Scene:  # a family member: what which_planner_when needs of a scene
        def __init__(self, x):
            self.x = x

    def params(scene):
        return [("block", "thickness", scene.x)]

    thin, thick = Scene(0.5), Scene(4.0)
    loaded = [(thin, runs("potplan", "thick", 10, 10) + runs("bug1", "thick", 10, 10,
                                                              time_s=0.5)),
              (thick, runs("potplan", "thick", 10, 10) + runs("bug1", "thick", 10, 0))]
    for _, rs in loaded:
        for r in rs:
            r.time_to_goal_s = r.time_s
    rows = {w.value: w for w in which_planner_when(loaded, params)}
    assert rows[4.0].best == "potplan" and "significantly more than bug1" in rows[4.0].evidence
    assert rows[0.5].best == "potplan" and "significantly faster" in rows[0.5].evidence
    # the same success and times drawn from one distribution: no winner the data supports
    tie = [(thin, runs("potplan", "thick", 10, 10) + runs("bug1", "thick", 10, 10))]
    assert "no significant difference" in which_planner_when(tie, params)[0].evidence
    few = [(thin, runs("potplan", "thick", 2, 2) + runs("bug1", "thick", 2, 0))]
    assert "sample too small" in which_planner_when(few, params)[0].evidence


def test_the_shipped_example_report_regenerates_from_its_runs(monkeypatch):
    # reports/example ships its runs (runs.jsonl.gz) and meta.json; the report is a
    # function of them (the date shown is the sweep's): bash reports/make_example.sh
    # rewrites all of it at the current commit
    from benchmarks.report.render import markdown_report

    monkeypatch.setenv("POTPLAN_SCENES", str(SCENES))
    example = REPO / "reports" / "example"
    assert (example / "runs.jsonl.gz").exists() and (example / "meta.json").exists()
    assert markdown_report(example) == (example / "report.md").read_text(encoding="utf-8"), \
        "reports/example is stale: run bash reports/make_example.sh"


def test_the_html_report_is_a_function_of_the_runs(tmp_path):
    store = ResultStore(tmp_path / "runs.jsonl")
    for r in runs("potplan", "basic", 6, 5) + runs("bug1", "basic", 6, 3):
        store.append(r)
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    a, _ = write_report(tmp_path, tmp_path / "a" / "report.html")
    b, _ = write_report(tmp_path, tmp_path / "b" / "report.html", jobs=1)
    assert a.read_bytes() == b.read_bytes()
    assert "href='../runs.jsonl'" in a.read_text()  # links are relative to the report


def test_no_two_planners_of_one_panel_look_alike():
    from benchmarks.report.styles import panel_styles, planner_groups

    order = registry.names()
    records = [rec(p, "basic") for p in order]
    for r in records:
        r.kind = registry.get(r.planner).kind.value
    groups = planner_groups(order, records)
    assert sorted(p for _, ps in groups for p in ps) == sorted(order)  # each drawn once
    assert all(len(ps) <= 8 for _, ps in groups)  # a panel's planners have 8 colours
    for _, ps in groups:
        styles = panel_styles(ps)
        assert len({s.color for s in styles.values()}) == len(ps)
    many = panel_styles([f"p{k}" for k in range(20)])  # a plugin-heavy group: style cycles
    assert len({(s.color, s.linestyle) for s in many.values()}) == 20
    assert dict(groups)["OMPL's planners + path simplifier"] == [
        p for p in order if registry.get(p).simplify]


def test_a_caution_says_when_holm_over_many_pairs_leaves_nothing_to_find():
    from benchmarks.report.analysis import SetSection, compare, table_rows
    from benchmarks.report.sections import pairwise_caution

    planners = ["potplan", "rrt", "bug1", "prm", "rrtstar", "bitstar", "himm", "apf"]
    few = [r for k, p in enumerate(planners) for r in runs(p, "basic", 6, 6 - k % 2)]
    s = SetSection("basic", few, table_rows(few), compare(few), [])
    caution = pairwise_caution(s)
    assert caution is not None and "no pairwise difference can be significant" in caution.text
    assert "28 comparisons" in caution.text  # 8 planners: 28 pairs per metric
    many = [r for p in planners[:2] for r in runs(p, "basic", 40, 40 if p == "potplan" else 30)]
    s = SetSection("basic", many, table_rows(many), compare(many), [])
    assert pairwise_caution(s) is None  # 40 runs each: a difference can be found


def test_a_set_with_moving_obstacles_says_how_each_planner_perceived_them():
    from benchmarks.report.sections import perception_line

    a, b, c = rec("potplan", "noisy"), rec("edge-detect", "noisy"), rec("bug2", "basic")
    for r, model in ((a, "sonar"), (b, "range-sensor")):
        r.dynamic, r.perception = True, model
    text = perception_line([a, b, c]).text
    assert "potplan: sonar (the echoes of the scene's sonar ring" in text
    assert "edge-detect: range-sensor" in text and "bug2" not in text
    assert perception_line([c]) is None  # no moving obstacles, nothing to say


def test_the_solved_fraction_curve_is_exact_where_drawn_and_thinned_for_many_runs():
    from benchmarks.report.figures import cdf_steps

    assert cdf_steps([0.1, 0.2, 0.4], 4) == ([0.0, 0.1, 0.2, 0.4], [0.0, 0.25, 0.5, 0.75])
    import numpy as np

    ts = sorted(np.random.default_rng(0).exponential(1.0, 5000).tolist())
    xs, ys = cdf_steps(ts, 10_000, most=100)
    assert len(xs) == 101 and ys[-1] == 0.5 and xs[-1] == ts[-1]  # 5,000 of 10,000 solved
    for x, y in zip(xs[1:], ys[1:]):  # each drawn step: the share solved within its time
        assert y == sum(t <= x for t in ts) / 10_000


def test_png_figures_are_cropped_as_a_tight_savefig_would_crop_them():
    """``png_uri`` draws once and crops to the tight box: the same size as matplotlib's
    ``bbox_inches="tight"`` (within a pixel of rounding); a figure with an artist outside
    its canvas is left to matplotlib, which grows the canvas to keep it."""
    import base64
    import io

    from matplotlib.figure import Figure
    from PIL import Image

    from benchmarks.report.styles import png_uri

    def size(uri):
        return Image.open(io.BytesIO(base64.b64decode(uri.split(",", 1)[1]))).size

    def tight(fig):
        buf = io.BytesIO()
        fig.savefig(buf, format="png", dpi=100, bbox_inches="tight")
        return Image.open(buf).size

    inside = Figure(figsize=(4, 3))
    inside.subplots().plot([0, 1], [0, 1])
    got, want = size(png_uri(inside, dpi=100)), tight(inside)
    assert all(abs(g - w) <= 1 for g, w in zip(got, want)) and got[0] < 400
    outside = Figure(figsize=(4, 3))
    ax = outside.subplots()
    ax.plot([0, 1], [0, 1])
    ax.text(0.5, -0.6, "a legend hanging below the figure", transform=ax.transAxes)
    got, want = size(png_uri(outside, dpi=100)), tight(outside)
    assert got == want and got[1] > 300  # taller than the canvas: nothing cut off


def test_the_provenance_says_which_machines_the_runs_ran_on():
    """A cluster sweep's runs may run on unlike machines: the report names each with its
    runs and warns that times compare only within one; one machine is just named;
    records of before the field say nothing."""
    from benchmarks.report.analysis import analyse

    def hosts_row(records):
        rows = dict(analyse(records, {}).provenance)
        return rows.get("runs ran on")

    a, b, c = (rec("bug2", "basic", index=k) for k in range(3))
    assert hosts_row([a, b]) is None
    a.host, b.host, c.host = "node-1", "node-2", "node-2"
    assert hosts_row([a]) == "node-1 (1 run)"
    many = hosts_row([a, b, c])
    assert many.startswith("2 machines: node-1 (1 run), node-2 (2 runs)")
    assert "compare fairly only within one machine" in many


def test_the_report_reads_paths_only_of_the_runs_it_draws(tmp_path, monkeypatch):
    """A corpus whose every scenario is a scene of its own: of the scenes the report
    draws, the first runs of each planner are read with their per-step lists (in one
    read); every other run is held as its numbers only."""
    import benchmarks.report.render as render
    from benchmarks.report.figures import DRAWN_SCENES

    store = ResultStore(tmp_path / "runs.jsonl")
    scen = SCENES / "movingai" / "arena.map.scen"
    for line in range(1, DRAWN_SCENES + 5):
        for i in range(render.DRAWN_PER_PLANNER + 1):
            r = rec("potplan", "movingai", index=i)
            r.run_id, r.scene = f"{line}-{i}", f"{scen}#{line}"
            r.scene_key = f"movingai/arena.map.scen#{line}"
            r.path = [[1.5, 1.5], [2.5, 2.5]]
            store.append(r)
    asked, seen = [], {}
    read = render.whole_records
    monkeypatch.setattr(render, "whole_records",
                        lambda folder, ids: asked.append(set(ids)) or read(folder, ids))

    class Blank(dict):  # a blank figure of each kind
        def __missing__(self, key):
            return {"set": [], "thumb": "data:,"}.get(key[0])

    monkeypatch.setattr(render, "_draw_figures",  # what would be drawn, not drawn
                        lambda model, loaded, drawn, *_: seen.update(drawn) or Blank())
    write_report(tmp_path)
    (ids,) = asked  # one read for every scene drawn
    (items,) = seen.values()
    assert len(items) == DRAWN_SCENES
    for scene, rs in items:
        line = scene.path.rsplit("#", 1)[1]
        first = {f"{line}-{i}" for i in range(render.DRAWN_PER_PLANNER)}
        assert first <= ids
        assert {r.run_id for r in rs if r.path} == first  # the fourth: numbers only
    assert len(ids) == DRAWN_SCENES * render.DRAWN_PER_PLANNER


def test_a_thumbnail_draws_a_large_map_in_blocks_no_finer_than_its_pixels(tmp_path):
    # a 600^2 MovingAI map in a report's thumbnail: drawn in 2x2 blocks (at most
    # THUMBNAIL_CELLS a side, about a panel's pixels), a block shown blocked when any of
    # its cells is, so the one wall cell stays visible
    from matplotlib.figure import Figure

    from benchmarks.report.thumbnails import THUMBNAIL_CELLS
    from benchmarks.world.draw import draw_grid
    from benchmarks.world.movingai import scenes_from_scen

    n = 600
    rows = ["." * n] * n
    rows[10] = "." * 21 + "@" + "." * (n - 22)
    (tmp_path / "big.map").write_text(f"type octile\nheight {n}\nwidth {n}\nmap\n"
                                      + "\n".join(rows) + "\n")
    (tmp_path / "big.map.scen").write_text("version 1\n0\tbig.map\t600\t600\t1\t1\t5\t1\t4\n")
    scene = scenes_from_scen(tmp_path / "big.map.scen")[0]
    ax = Figure().subplots()
    draw_grid(ax, scene.grid, None, THUMBNAIL_CELLS)
    shown = ax.get_images()[0].get_array()
    assert shown.shape == (300, 300)
    assert int((~shown.mask).sum()) == 1
