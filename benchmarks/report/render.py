"""Assemble a :class:`~benchmarks.report.analysis.ReportModel` into one document
(blocks of :mod:`benchmarks.report.blocks`) and write it as HTML and as Markdown.

Reading order: a summary line and the table of contents; the paper's claims; which
planner wins where; per scene set its table, figures, per-scene table, pairwise tests
(with a caution wherever the sample is too small for them) and failures by reason with
their scenes; the glossary of planners and columns; the data files and how to open them
in Planner Arena; the provenance.  Both files are written from the same blocks, so they
never say different things.
"""

from __future__ import annotations

import os
from pathlib import Path

from ..harness.folder import write_atomic
from .analysis import ALPHA, ReportModel, analyse, fmt, read_folder, whole_records
from .blocks import (
    Bullets,
    Contents,
    Details,
    Gallery,
    Heading,
    Image,
    Table,
    Text,
    number_headings,
    to_html,
    to_markdown,
)
from .crowds import crowd_section
from .intake import reading_tables
from .sections import (
    DATA_FILES,
    data_section,
    generalisation,
    glossary,
    limit_bound_caution,
    pairwise_caution,
    per_scene_table,
    perception_line,
    set_table,
    small_sample_caution,
)
from .sweeps import sweep_section


def document(model: ReportModel, thumbnails: bool = True, jobs: int = 1,
             figures: bool = True, files: list | None = None, whole=None,
             scenes: dict | None = None) -> list:
    """The report as blocks, in reading order; per-scene drawings in ``jobs`` processes.
    Without ``figures`` no figure is drawn (the Markdown report, which has none, is the
    same either way).  ``files``: (name, relative address) of the data files to link, or
    a callable that returns them (asked after the figures are drawn).
    ``whole(run ids) -> {run id: record}``: the records of the scenes drawn read with
    their paths and drives (the model's may be read without them).  ``scenes``: scene id
    -> scene, those already loaded (a sweep's; the others are loaded here)."""
    from .figures import scenes_of, scenes_to_draw

    planners = list(dict.fromkeys(p for s in model.sets for p in s.order))
    doc: list = [Heading(1, "potplan benchmark report"),
                 Text(f"{model.runs} runs of {len(planners)} planners on "
                      f"{sum(len({r.scene for r in s.records}) for s in model.sets)} scenes in "
                      f"{len(model.sets)} scene sets. Success is certified success "
                      f"throughout: a colliding or unfinished path is a failure."
                      + _not_used(model.reading)),
                 Contents()]
    doc += answers(model)
    doc += [Heading(2, "The paper's claims"),
            Text("Gupta & Jaiswal (IJCA 70(5), 2013): the abstract, Sections 3, 6.2.3, "
                 "6.3.1-6.3.5 and 7. Each claim is judged on the paper's method as written "
                 "(role `paper`, potplan-paper) and, on its second line by the same rule, on "
                 "our extension (role `ours`, potplan); the verdicts are derived from the runs "
                 "below by the rule stated in the row. 'not tested': no runs for it; "
                 "'insufficient evidence': the runs at hand cannot decide it (how many it needs "
                 "is given); 'limit-bound': a planner's solved run used over half a time limit, "
                 "so a slower machine could flip the verdict."),
            Table(["section", "claim", "judged", "measured", "verdict"], claim_rows(model.claims),
                  left={1, 2, 3}, verdict_column=4),
            Details("The rule and the information setting of each claim",
                    [Table(["section", "test and rule", "setting"],
                           [[c.section, c.test, c.setting or "as each planner is registered"]
                            for c in model.claims], left={1, 2})])]
    loaded = {s.name: list(scenes_of(s.records, scenes)) for s in model.sets}
    drawn = {name: scenes_to_draw(items) for name, items in loaded.items()}
    if whole is not None and figures and thumbnails:
        drawn = _with_paths(drawn, whole)
    figs = _draw_figures(model, loaded, drawn, thumbnails, jobs) if figures else {}
    doc += _which_planner_when(model, loaded, figs)
    records = [r for s in model.sets for r in s.records]
    split = generalisation(records)
    if split:
        doc += [Heading(2, "Trained planners: training and held-out scenes"), *split]
    doc += sweep_section(records, figures)
    doc += [Heading(2, "Scene sets"),
            Text("Planners are sorted by success rate, then median compute time. Compute, "
                 "time to goal, length ratio and clearance are over solved runs only (a "
                 "planner that never succeeded has none); the wall time of failed runs is its "
                 "own column. The columns are explained in the glossary at the end. Pairwise "
                 "tests are run only where the samples can reach p < 0.05.")]
    for s in model.sets:
        doc += _set_section(s, loaded, drawn, figs, thumbnails and figures)
    doc += [Heading(2, "Planners and columns"), *glossary(records, planners)]
    files = files() if callable(files) else files  # listed once the figures are drawn
    doc += [Heading(2, "Data files and Planner Arena"), *data_section(files or [])]
    doc += [Heading(2, "Provenance"),
            Table(["what", "value"],
                  [[k, v if v is not None else "-"] for k, v in model.provenance], left={1}),
            *reading_tables(model.reading)]
    return number_headings(doc)


def _not_used(reading) -> str:
    if not reading.count:
        return ""
    return (f" The results folder also holds {reading.count:,} stored record(s) this report "
            "does not use (each listed, with its reason, under Provenance).")


def claim_rows(claims) -> list[list]:
    """Two rows a claim: the paper's method, then our extension (if it was run)."""
    rows = []
    for c in claims:
        rows.append([c.section, c.text, "the paper's method", c.figures, c.verdict])
        if c.ours is not None:
            rows.append(["", "", "our extension", c.ours.figures, c.ours.verdict])
    return rows


def answers(model: ReportModel) -> list:
    """The report's first section: each claim's verdict for the paper's method and for
    our extension, and per set the winner with its evidence, one line each."""
    lines = [f"**{c.section}** {c.text} Paper's method: **{c.verdict}**"
             + (f"; our extension: **{c.ours.verdict}**." if c.ours is not None else ".")
             for c in model.claims]
    winners = [f"**{s.name}**: {w}" for s in model.sets if (w := set_winner(s))]
    return [Heading(2, "Answers"), Text("Claims (details in the next section):"),
            Bullets(lines), Text("Per set, the planner first by the table's order (success, "
                                 "with its Wilson 95% interval, then median compute), against "
                                 "the runner-up:"),
            Bullets(winners)]


def set_winner(s) -> str:
    """One line: the set's first planner and whether it beats the runner-up on success
    (McNemar on runs paired by scene) or, at equal success, on compute (Wilcoxon).  The
    ``human`` row (a recording, kind ``replay``) is no planner: it wins nothing."""
    from .paired import mcnemar_runs, paired, solved_compute, wilcoxon_runs

    replayed = {r.planner for r in s.records if r.replayed}
    rows = [row for row in s.rows if row.planner not in replayed]
    if not rows:
        return ""
    first = rows[0]
    head = (f"{first.planner} {first.solved}/{first.runs} (95% CI "
            f"{fmt(first.success_ci[0], pct=True)}-{fmt(first.success_ci[1], pct=True)}), "
            f"median compute {fmt(first.median_time * 1e3, 1)} ms")
    if len(rows) < 2:
        return head + "; no other planner"
    second = rows[1]
    of = {p: [r for r in s.records if r.planner == p] for p in (first.planner, second.planner)}
    pr = paired(of[first.planner], of[second.planner])
    p, a, b, why = mcnemar_runs(pr)
    if not why and p < ALPHA:
        return head + f"; succeeds more than {second.planner} (McNemar {a} vs {b}, p = {p:.3g})"
    xs, ys, pw, why_w = wilcoxon_runs(pr, solved_compute)
    if not why_w and pw < ALPHA:
        word = "faster" if sorted(xs)[len(xs) // 2] < sorted(ys)[len(ys) // 2] else "slower"
        return head + (f"; as successful as {second.planner} and {word} on {len(xs)} runs "
                       f"both solved (Wilcoxon p = {pw:.3g})")
    return head + (f"; not distinguishable from {second.planner} on these runs ("
                   + (why or f"McNemar p = {p:.3g}") + ")")


def reachable(comparisons) -> list:
    """The comparisons whose test could reach significance after Holm over its metric's
    tests (the smallest p the test can give with its pairs, times the tests run)."""
    from .analysis import TESTS
    from .stats import smallest_p

    tested = {m: sum(c.tested for c in comparisons if c.metric == m) for m in TESTS}
    return [c for c in comparisons if c.tested
            and smallest_p(TESTS[c.metric], c.n_a) * tested[c.metric] <= ALPHA]


def _present(block) -> list:
    return [] if block is None else [block]


def _not_applicable(s):
    if not s.not_applicable:
        return None
    return Text("Not applicable here (never run, not counted as failures): " + "; ".join(
        f"{name} ({why.removeprefix(name + ' ')})" for name, why in s.not_applicable) + ".")


def _set_section(s, loaded, drawn, figs, drawings: bool) -> list:
    """One scene set: table, figures, per-scene table, pairwise tests, failures, drawings."""
    out = [Heading(3, s.name), *_present(perception_line(s.records)),
           *_present(limit_bound_caution(s)), set_table(s), *_present(_not_applicable(s)),
           *crowd_section(s.records, s.order)]
    out += [Image(title, uri) for title, uri in figs.get(("set", s.name), [])]
    out.append(Details(f"Per scene: solved of runs (median compute time of solved runs), "
                       f"{len({r.scene for r in s.records})} scenes",
                       [per_scene_table(s.records, s.order)]))
    sig = [c for c in s.comparisons if c.p_holm < ALPHA]
    out += _present(pairwise_caution(s))
    shown = reachable(s.comparisons)
    rest = len(s.comparisons) - len(shown)
    note = Text(f"{rest} of the {len(s.comparisons)} pairwise comparisons are not listed: "
                "with the paired runs at hand (and Holm's correction over the set's pairs) "
                "their test could not reach p < 0.05 whatever the data.") if rest else None
    if shown:
        out.append(Details(
            f"Pairwise comparisons ({len(sig)} significant of the {len(shown)} that could be; "
            f"runs paired by scene; Holm-corrected p < {ALPHA})",
            [Table(["metric", "A", "B", "pairs", "p", "p (Holm)", "result"],
                   [[c.metric, c.a, c.b, c.n_a, fmt(c.p, 4), fmt(c.p_holm, 4), c.verdict]
                    for c in shown], left={6}), *_present(note)]))
    elif note is not None:
        out.append(note)
    if s.failures:
        out.append(Details("Failed runs by reason, with their scenes", [
            Table(["planner", "status", "reason code", "reason", "runs", "scenes (runs)"],
                  [list(f) for f in s.failures], left={3, 5})]))
    if drawings:  # folded: a drawing per scene would make the page its drawings
        scenes = [scene for scene, _ in drawn[s.name]]
        total = len(loaded[s.name])
        body = [Gallery([Image(sc.name, figs[("thumb", s.name, k)])
                         for k, sc in enumerate(scenes)],
                        "Each scene, one panel per planner group: every planner's first path "
                        "(a cross marks where a failed one ended), over potplan's potential "
                        "field.")]
        animations = [Image(sc.name, anim) for k, sc in enumerate(scenes)
                      if (anim := figs.get(("replay", s.name, k))) is not None]
        if animations:
            body.append(Gallery(animations, "Replays: the paper's planner and the set's best "
                                "other planner driving each scene at once (red crosses: "
                                "colliding control cycles)."))
        which = f"each of the {total} scenes" if len(scenes) == total else \
            f"{len(scenes)} of the {total} scenes (those where the planners' success differs most)"
        out.append(Details(f"Drawings: the paths on {which}"
                           + (" and replays of the drives" if animations else ""), body))
    return out


def _draw_figures(model, loaded, drawn, thumbnails: bool, jobs: int) -> dict:
    """Every figure of the report, drawn in ``jobs`` processes at once, by key: per set
    its plots ``("set", name)`` and family plot ``("family", name)``; with
    ``thumbnails`` per scene k a thumbnail ``("thumb", name, k)`` and, for a 2D dynamic
    scene, a replay ``("replay", name, k)`` (None when no drive was recorded)."""
    from functools import partial

    from .figures import draw_many, family_plot, set_plots
    from .thumbnails import scene_animation, scene_thumbnail

    keys, tasks, heavy = [], [], []
    for s in model.sets:
        keys += [("set", s.name), ("family", s.name)]
        tasks += [partial(set_plots, s.records, s.order, loaded[s.name]),
                  partial(family_plot, loaded[s.name], s.order)]
        for k, (scene, rs) in enumerate(drawn[s.name] if thumbnails else []):
            keys.append(("thumb", s.name, k))
            tasks.append(partial(scene_thumbnail, scene, rs, s.order))
            if scene.is_dynamic and scene.dim == 2:
                heavy.append(len(tasks))
                keys.append(("replay", s.name, k))
                tasks.append(partial(scene_animation, scene, rs, s.order))
    return dict(zip(keys, draw_many(tasks, jobs, heavy)))


def _which_planner_when(model, loaded, figs: dict) -> list:
    """The section after the claims: per family and parameter value, the best planner by
    :data:`benchmarks.report.when.RULE`, and the family plots (from ``figs``)."""
    from .figures import family_parameters
    from .when import RULE, which_planner_when

    rows, plots = [], []
    for s in model.sets:
        for w in which_planner_when(loaded[s.name], family_parameters):
            ci = f"{fmt(w.success_ci[0], pct=True)}-{fmt(w.success_ci[1], pct=True)}"
            rows.append([s.name, w.family, w.parameter, f"{w.value:g}", w.best,
                         fmt(w.success, pct=True), ci, fmt(w.time_to_goal_s, 3), w.evidence,
                         w.runs])
        uri = figs.get(("family", s.name))
        if uri is not None:
            plots.append(Image(f"{s.name}: success rate and median compute time against each "
                               "family parameter (the family's other parameters pooled)", uri))
    out = [Heading(2, "Which planner, when")]
    if not rows:
        return out + [Text("No scene of a difficulty family in this sweep (families: "
                           "`benchmark run --preset full`, or a family's scenes by name).")]
    return out + [Text(f"Per scene family and parameter value, the best planner by this rule: "
                       f"{RULE}. Success intervals are Wilson 95%."),
                  *_present(small_sample_caution(rows, "family rows")),
                  Table(["set", "family", "parameter", "value", "best", "success", "95% CI",
                         "median time to goal (s)", "against the runner-up", "runs"], rows,
                        left={8}), *plots]


def data_files(folder: Path, report: Path) -> list[tuple[str, str]]:
    """(name, address relative to the report) of the data files in ``folder``."""
    out = []
    for name, _ in DATA_FILES:
        path = report.with_suffix(".md") if name == "report.md" else folder / name
        if name == "report.md" or path.exists():
            rel = os.path.relpath(path, report.parent).replace(os.sep, "/")
            out.append((name, rel + ("/" if path.is_dir() else "")))
    return out


def markdown_report(folder) -> str:
    """The Markdown report of a results folder, without drawing anything (what
    :func:`write_report` writes as ``report.md``)."""
    folder = Path(folder)
    records, meta, reading = read_folder(folder, drawn_per_planner=0)  # no drawing
    return to_markdown(document(analyse(records, meta, reading), figures=False,
                                files=data_files(folder, folder / "report.html")))


#: runs of each planner on each scene drawn read with their paths and drives (the
#: drawings show the first that has one); the others are read without them
DRAWN_PER_PLANNER = 3


def _with_paths(drawn: dict, whole) -> dict:
    """``drawn`` ({set: [(scene, records)]}) with the first :data:`DRAWN_PER_PLANNER`
    records of each planner on each scene read whole, in one read for all of them: the
    report of a corpus of 100,000 one-run scenarios holds the paths of the few scenes
    it draws, not of every scene."""
    wanted = set()
    for items in drawn.values():
        for _, rs in items:
            shown: dict[str, int] = {}
            for r in rs:
                if shown.setdefault(r.planner, 0) < DRAWN_PER_PLANNER:
                    shown[r.planner] += 1
                    wanted.add(r.run_id)
    got = whole(wanted) if wanted else {}
    return {name: [(scene, [got.get(r.run_id, r) for r in rs]) for scene, rs in items]
            for name, items in drawn.items()}


def write_report(folder, output=None, thumbnails: bool = True,
                 jobs: int | None = None, on_reading=None,
                 scenes: dict | None = None, files_ready=None) -> tuple[Path, Path]:
    """Write ``report.html`` and ``report.md`` for a results folder; returns both paths.
    Per-scene drawings are made in ``jobs`` processes (default: up to 2, the CPU count if
    lower); the documents do not depend on it.  ``on_reading(reading)``, if given, is
    told what the folder held that the report does not use, before anything is drawn.
    ``scenes``: scene id -> scene, those the caller has loaded (a sweep's), not loaded
    again.  ``files_ready()``, if given, returns once the folder's data files are all
    written (a sweep writes its tables while its report is drawn): the report links
    those that exist then."""
    jobs = jobs if jobs is not None else min(2, os.cpu_count() or 1)
    folder = Path(folder)
    records, meta, reading = read_folder(folder, drawn_per_planner=0)  # numbers only
    if on_reading is not None:
        on_reading(reading)
    html_path = Path(output) if output else folder / "report.html"
    md_path = html_path.with_suffix(".md")

    def files():
        if files_ready is not None:
            files_ready()
        return data_files(folder, html_path)

    doc = document(analyse(records, meta, reading), thumbnails, jobs, files=files,
                   whole=lambda ids: whole_records(folder, ids), scenes=scenes)
    write_atomic(html_path, to_html(doc))  # never through a link planted in the folder
    write_atomic(md_path, to_markdown(doc))
    return html_path, md_path
