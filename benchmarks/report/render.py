"""Write a :class:`~benchmarks.report.analysis.ReportModel` as HTML and as Markdown.

The model becomes one document, a list of blocks (:class:`Heading`, :class:`Text`,
:class:`Table`, :class:`Image`, :class:`Details`), and two renderers write that same
document: :func:`to_html` (self-contained: images embedded as data URIs, no network;
every text from scenes, configs and messages HTML-escaped) and :func:`to_markdown`
(the same headings, text and tables; images are left out).  So the two files never say
different things.
"""

from __future__ import annotations

import html
from dataclasses import dataclass, field
from pathlib import Path

from .analysis import ALPHA, ReportModel, analyse, fmt, load

CSS = """body{font-family:sans-serif;margin:2em;max-width:1300px;color:#222}
table{border-collapse:collapse;margin:0.6em 0;font-size:13px}
td,th{border:1px solid #ccc;padding:3px 7px;text-align:right}
th{background:#f0f0f0}td:first-child,th:first-child{text-align:left}
td.l,th.l{text-align:left}
.supported{color:#1a7f37;font-weight:bold}.not{color:#b42318;font-weight:bold}
.mixed{color:#9a6700;font-weight:bold}.untested{color:#666}
img{max-width:100%}.thumbs img{width:380px;margin:4px}
code{background:#f4f4f4;padding:0 3px}"""

VERDICT_CLASS = {"supported": "supported", "not supported": "not", "mixed": "mixed"}


@dataclass
class Heading:
    level: int
    text: str


@dataclass
class Text:
    text: str


@dataclass
class Table:
    columns: list[str]
    rows: list[list]
    left: set = field(default_factory=set)  # indices of left-aligned (text) columns
    verdict_column: int | None = None  # a column whose cells are claim verdicts


@dataclass
class Image:
    title: str
    uri: str


@dataclass
class Details:
    summary: str
    body: list


@dataclass
class Gallery:
    images: list  # of Image
    caption: str = ""  # a figure's words stay with it (the Markdown has no figures)


def document(model: ReportModel, thumbnails: bool = True, jobs: int = 1,
             figures: bool = True) -> list:
    """The report as blocks, in reading order; per-scene drawings in ``jobs`` processes.
    Without ``figures`` no figure is drawn (the Markdown report, which has none, is the
    same either way)."""
    from .figures import scenes_of

    doc: list = [Heading(1, "potplan benchmark report"), Heading(2, "Provenance"),
                 Table(["what", "value"],
                       [[k, v if v is not None else "-"] for k, v in model.provenance],
                       left={1})]
    doc += [Heading(2, "The paper's claims"),
            Text("Gupta & Jaiswal (IJCA 70(5), 2013), Sections 6.3.1-6.3.5 and 7. Each verdict "
                 "is derived from the runs below by the rule stated in its row."),
            Table(["section", "claim", "test and rule", "measured", "verdict"],
                  [[c.section, c.text, c.test, c.figures, c.verdict] for c in model.claims],
                  left={1, 2, 3}, verdict_column=4)]
    loaded = {s.name: list(scenes_of(s.records)) for s in model.sets}
    figs = _draw_figures(model, loaded, thumbnails, jobs) if figures else {}
    doc += _which_planner_when(model, loaded, figs)
    doc += [Heading(2, "Scene sets"),
            Text("Planners are sorted by success rate, then median compute time. Success "
                 "counts certified solutions only (a path that collides under the exact swept "
                 "check is a failure). Compute time is the planner's own deciding (a reactive "
                 "planner's simulated sensing and collision checks are the world's, not its); "
                 "time to goal adds driving the path at 1 m/s. Compute, time to goal, length "
                 "ratio (to the reference) and clearance are over solved runs only; the wall "
                 "time of failed runs (time to failure) is its own column; n says how "
                 "many. Pairwise tests are run only where the samples can reach p < 0.05; "
                 "elsewhere the row says the sample is too small.")]
    for s in model.sets:
        doc += [Heading(3, s.name), _set_table(s)]
        doc += [Image(title, uri) for title, uri in figs.get(("set", s.name), [])]
        sig = [c for c in s.comparisons if c.p_holm < ALPHA]
        doc.append(Details(
            f"Pairwise comparisons ({len(sig)} significant of {len(s.comparisons)}; "
            f"Holm-corrected p < {ALPHA})",
            [Table(["metric", "A", "B", "p", "p (Holm)", "result"],
                   [[c.metric, c.a, c.b, fmt(c.p, 4), fmt(c.p_holm, 4), c.verdict]
                    for c in s.comparisons], left={5})]))
        if s.failures:
            doc.append(Details("Failed runs by reason", [
                Table(["planner", "status", "reason code", "reason", "runs"],
                      [list(f) for f in s.failures], left={3})]))
        if thumbnails and figures:
            scenes = [scene for scene, _ in loaded[s.name]]
            doc.append(Gallery([Image(sc.name, figs[("thumb", s.name, k)])
                                for k, sc in enumerate(scenes)]))
            animations = [Image(sc.name, anim) for k, sc in enumerate(scenes)
                          if (anim := figs.get(("replay", s.name, k))) is not None]
            if animations:
                doc.append(Gallery(animations, "Replays: the paper's planner and the set's "
                                   "best other planner driving each scene at once (red "
                                   "crosses: colliding control cycles)."))
    return doc


def _draw_figures(model, loaded, thumbnails: bool, jobs: int) -> dict:
    """Every figure of the report, drawn in ``jobs`` processes at once, by key: per set
    its plots ``("set", name)`` and family plot ``("family", name)``; with
    ``thumbnails`` per scene k a thumbnail ``("thumb", name, k)`` and, for a 2D dynamic
    scene, a replay ``("replay", name, k)`` (None when no drive was recorded)."""
    from functools import partial

    from .figures import draw_many, family_plot, scene_animation, scene_thumbnail, set_plots

    keys, tasks, heavy = [], [], []
    for s in model.sets:
        keys += [("set", s.name), ("family", s.name)]
        tasks += [partial(set_plots, s.records, s.order),
                  partial(family_plot, loaded[s.name], s.order)]
        for k, (scene, rs) in enumerate(loaded[s.name] if thumbnails else []):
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
                  Table(["set", "family", "parameter", "value", "best", "success", "95% CI",
                         "median time to goal (s)", "against the runner-up", "runs"], rows,
                        left={8}), *plots]


def _set_table(s) -> Table:
    rows = []
    for r in s.rows:
        ci = f"{fmt(r.success_ci[0], pct=True)}-{fmt(r.success_ci[1], pct=True)}"
        rows.append([r.planner, r.runs, fmt(r.success, pct=True), ci,
                     fmt(r.certified_rate, pct=True), fmt(r.median_time, 4),
                     fmt(r.iqr_time, 4), fmt(r.median_goal, 2), fmt(r.median_ratio), r.n_ratio,
                     fmt(r.median_clearance), fmt(r.median_failure, 3), r.n_failure])
    return Table(["planner", "runs", "success", "Wilson 95% CI", "certified / claimed",
                  "median compute s (solved)", "IQR s", "median time to goal s (solved)",
                  "length ratio", "n", "min clearance m", "median time to failure s",
                  "failed"], rows)


# -- HTML --
def _esc(x) -> str:
    """Text content (quotes stay readable)."""
    return html.escape(str(x), quote=False)


def _attr(x) -> str:
    """An attribute value (every quote escaped)."""
    return html.escape(str(x), quote=True)


def _html_table(t: Table) -> str:
    head = "".join(f"<th class='l'>{_esc(c)}</th>" if k in t.left else f"<th>{_esc(c)}</th>"
                   for k, c in enumerate(t.columns))
    body = []
    for row in t.rows:
        cells = []
        for k, v in enumerate(row):
            if k == t.verdict_column:
                cells.append(f"<td class='{VERDICT_CLASS.get(v, 'untested')}'>{_esc(v)}</td>")
            elif k in t.left:
                cells.append(f"<td class='l'>{_esc(v)}</td>")
            else:
                cells.append(f"<td>{_esc(v)}</td>")
        body.append("<tr>" + "".join(cells) + "</tr>")
    return f"<table><tr>{head}</tr>" + "".join(body) + "</table>"


def _html_block(b) -> str:
    if isinstance(b, Heading):
        return f"<h{b.level}>{_esc(b.text)}</h{b.level}>"
    if isinstance(b, Text):
        return f"<p>{_esc(b.text)}</p>"
    if isinstance(b, Table):
        return _html_table(b)
    if isinstance(b, Image):
        return f"<h4>{_esc(b.title)}</h4><img alt='{_attr(b.title)}' src='{_attr(b.uri)}'>"
    if isinstance(b, Gallery):
        caption = f"<p>{_esc(b.caption)}</p>" if b.caption else ""
        return caption + "<div class='thumbs'>" + "".join(
            f"<img alt='{_attr(i.title)}' src='{_attr(i.uri)}'>" for i in b.images) + "</div>"
    if isinstance(b, Details):
        return (f"<details><summary>{_esc(b.summary)}</summary>"
                + "".join(_html_block(x) for x in b.body) + "</details>")
    raise TypeError(f"unknown block {type(b).__name__}")


def to_html(doc: list) -> str:
    return ("<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>"
            f"<title>potplan benchmark report</title><style>{CSS}</style></head><body>\n"
            + "\n".join(_html_block(b) for b in doc) + "\n</body></html>")


# -- Markdown --
def _md_cell(v) -> str:
    return str(v).replace("|", "\\|").replace("\n", " ")


def _md_table(t: Table) -> list[str]:
    lines = ["| " + " | ".join(_md_cell(c) for c in t.columns) + " |",
             "|" + "---|" * len(t.columns)]
    for row in t.rows:
        cells = [f"**{_md_cell(v)}**" if k == t.verdict_column else _md_cell(v)
                 for k, v in enumerate(row)]
        lines.append("| " + " | ".join(cells) + " |")
    return lines + [""]


def _md_block(b) -> list[str]:
    if isinstance(b, Heading):
        return ["#" * b.level + " " + b.text, ""]
    if isinstance(b, Text):
        return [b.text, ""]
    if isinstance(b, Table):
        return _md_table(b)
    if isinstance(b, (Image, Gallery)):
        return []  # figures are in the HTML report
    if isinstance(b, Details):
        return [f"**{b.summary}**", ""] + [x for blk in b.body for x in _md_block(blk)]
    raise TypeError(f"unknown block {type(b).__name__}")


def to_markdown(doc: list) -> str:
    return "\n".join(line for b in doc for line in _md_block(b)).rstrip() + "\n"


def markdown_report(folder) -> str:
    """The Markdown report of a results folder, without drawing anything (what
    :func:`write_report` writes as ``report.md``)."""
    records, meta = load(Path(folder))
    return to_markdown(document(analyse(records, meta), figures=False))


def write_report(folder, output=None, thumbnails: bool = True,
                 jobs: int | None = None) -> tuple[Path, Path]:
    """Write ``report.html`` and ``report.md`` for a results folder; returns both paths.
    Per-scene drawings are made in ``jobs`` processes (default: up to 2, the CPU count if
    lower); the documents do not depend on it."""
    import os

    jobs = jobs if jobs is not None else min(2, os.cpu_count() or 1)
    folder = Path(folder)
    records, meta = load(folder)
    html_path = Path(output) if output else folder / "report.html"
    md_path = html_path.with_suffix(".md")
    doc = document(analyse(records, meta), thumbnails, jobs)
    html_path.write_text(to_html(doc), encoding="utf-8")
    md_path.write_text(to_markdown(doc), encoding="utf-8")
    return html_path, md_path
