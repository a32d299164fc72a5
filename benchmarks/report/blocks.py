"""A report as a list of blocks, and its two writers: self-contained HTML and Markdown.

The blocks (:class:`Heading`, :class:`Text`, :class:`Warning`, :class:`Links`,
:class:`Table`, :class:`Image`, :class:`Gallery`, :class:`Details`, :class:`Contents`)
are what :mod:`benchmarks.report.render` assembles; :func:`to_html` and
:func:`to_markdown` write the same blocks, so the two files never say different things.
HTML: images embedded as data URIs (no network), every text from scenes, configs and
messages escaped, a Content-Security-Policy that lets the page load and run nothing
else (:data:`CSP`), headings with ids and a table of contents linking them.  Markdown:
the same headings, text and tables (figures left out), with links GitHub's own heading
ids resolve (:func:`slug` makes the ids GitHub makes), and no raw HTML tag from data.
"""

from __future__ import annotations

import html
import re
from dataclasses import dataclass, field

CSS = """body{font-family:sans-serif;margin:2em auto;max-width:1300px;padding:0 1em;
color:#222;line-height:1.4}
table{border-collapse:collapse;margin:0.6em 0;font-size:13px}
td,th{border:1px solid #ccc;padding:3px 7px;text-align:right}
th{background:#f0f0f0}td:first-child,th:first-child{text-align:left}
td.l,th.l{text-align:left}.wide{overflow-x:auto;max-width:100%}
.supported{color:#1a7f37;font-weight:bold}.not{color:#b42318;font-weight:bold}
.mixed{color:#9a6700;font-weight:bold}.untested{color:#666}
td.supported,td.not,td.mixed,td.untested{text-align:center;white-space:nowrap}
.warning{background:#fff4ce;border-left:5px solid #9a6700;padding:6px 10px;margin:0.6em 0}
nav.toc{background:#f7f7f7;border:1px solid #ddd;padding:4px 14px;margin:1em 0;
display:inline-block;min-width:320px}nav.toc ul{margin:2px 0;padding-left:18px}
figure{margin:1em 0}figcaption{font-weight:bold;margin-bottom:4px}
img{max-width:100%;height:auto}.thumbs{display:flex;flex-wrap:wrap;gap:8px}
.thumbs figure{margin:0;width:640px;max-width:100%}.thumbs figcaption{font-weight:normal}
summary{cursor:pointer;font-weight:bold;margin:0.4em 0}
code{background:#f4f4f4;padding:0 3px}"""

VERDICT_CLASS = {"supported": "supported", "not supported": "not", "mixed": "mixed"}


@dataclass
class Heading:
    level: int
    text: str
    anchor: str = ""  # set by :func:`number_headings`


@dataclass
class Text:
    text: str


@dataclass
class Bullets:
    """A list of one-line items; ``**text**`` is bold in both formats."""

    items: list


@dataclass
class Warning:
    """A caution a reader must not miss (a sample too small for the test shown)."""

    text: str


@dataclass
class Links:
    """A list of links (label, relative address, what it is)."""

    items: list


@dataclass
class Table:
    columns: list[str]
    rows: list[list]
    left: set = field(default_factory=set)  # indices of left-aligned (text) columns
    verdict_column: int | None = None  # a column whose cells are claim verdicts
    wide: bool = False  # may be wider than the page (scrolls in HTML)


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


@dataclass
class Contents:
    """The table of contents: every level-2 and level-3 heading after it."""

    entries: list = field(default_factory=list)  # (level, text, anchor)


def slug(text: str) -> str:
    """GitHub's heading id: lower case, punctuation dropped, spaces to hyphens."""
    return re.sub(r"[^\w\- ]", "", text.strip().lower()).replace(" ", "-")


def number_headings(doc: list) -> list:
    """Give every heading a unique anchor (GitHub's rule for repeats: ``-1``, ``-2``)
    and fill the :class:`Contents` block with the level-2 and level-3 headings."""
    seen: dict[str, int] = {}
    entries = []
    for b in _walk(doc):
        if isinstance(b, Heading):
            base = slug(b.text)
            k = seen.get(base, 0)
            seen[base] = k + 1
            b.anchor = base if k == 0 else f"{base}-{k}"
            if b.level in (2, 3):
                entries.append((b.level, b.text, b.anchor))
    for b in doc:
        if isinstance(b, Contents):
            b.entries = entries
    return doc


def _walk(doc):
    for b in doc:
        yield b
        if isinstance(b, Details):
            yield from _walk(b.body)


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
    table = f"<table><thead><tr>{head}</tr></thead><tbody>" + "".join(body) + \
        "</tbody></table>"
    return f"<div class='wide'>{table}</div>" if t.wide else table


def _html_contents(c: Contents) -> str:
    items, level = [], 2
    for lv, text, anchor in c.entries:
        if lv > level:
            items.append("<ul>")
        elif lv < level:
            items.append("</ul>")
        level = lv
        items.append(f"<li><a href='#{_attr(anchor)}'>{_esc(text)}</a></li>")
    items += ["</ul>"] * (level - 2)
    return "<nav class='toc'><strong>Contents</strong><ul>" + "".join(items) + "</ul></nav>"


def _html_block(b) -> str:
    if isinstance(b, Heading):
        anchor = f" id='{_attr(b.anchor)}'" if b.anchor else ""
        return f"<h{b.level}{anchor}>{_esc(b.text)}</h{b.level}>"
    if isinstance(b, Text):
        return f"<p>{_esc(b.text)}</p>"
    if isinstance(b, Bullets):
        return "<ul>" + "".join(f"<li>{_bold(_esc(x))}</li>" for x in b.items) + "</ul>"
    if isinstance(b, Warning):
        return f"<p class='warning' role='note'><strong>Caution:</strong> {_esc(b.text)}</p>"
    if isinstance(b, Links):
        return "<ul>" + "".join(f"<li><a href='{_attr(href)}'>{_esc(label)}</a>: {_esc(what)}"
                                f"</li>" for label, href, what in b.items) + "</ul>"
    if isinstance(b, Table):
        return _html_table(b)
    if isinstance(b, Image):
        return (f"<figure><figcaption>{_esc(b.title)}</figcaption>"
                f"<img alt='{_attr(b.title)}' src='{_attr(b.uri)}'></figure>")
    if isinstance(b, Gallery):
        caption = f"<p>{_esc(b.caption)}</p>" if b.caption else ""
        return caption + "<div class='thumbs'>" + "".join(
            f"<figure><figcaption>{_esc(i.title)}</figcaption><img alt='{_attr(i.title)}' "
            f"src='{_attr(i.uri)}'></figure>" for i in b.images) + "</div>"
    if isinstance(b, Details):
        return (f"<details><summary>{_esc(b.summary)}</summary>"
                + "".join(_html_block(x) for x in b.body) + "</details>")
    if isinstance(b, Contents):
        return _html_contents(b)
    raise TypeError(f"unknown block {type(b).__name__}")


def _bold(html: str) -> str:
    import re

    return re.sub(r"\*\*(.+?)\*\*", r"<strong>\1</strong>", html)


#: what the page may load and run: nothing but its own inline styles and data-URI
#: images (the report is self-contained; a string that slipped past escaping could
#: still neither run a script nor reach the network)
CSP = "default-src 'none'; img-src data:; style-src 'unsafe-inline'; form-action 'none'"


def to_html(doc: list) -> str:
    return ("<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>"
            f"<meta http-equiv='Content-Security-Policy' content=\"{CSP}\">"
            "<meta name='viewport' content='width=device-width, initial-scale=1'>"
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
    if isinstance(b, Warning):
        return [f"> **Caution:** {b.text}", ""]
    if isinstance(b, Bullets):
        return [f"- {x}" for x in b.items] + [""]
    if isinstance(b, Links):
        return [f"- [{label}]({href}): {what}" for label, href, what in b.items] + [""]
    if isinstance(b, Table):
        return _md_table(b)
    if isinstance(b, (Image, Gallery)):
        return []  # figures are in the HTML report
    if isinstance(b, Details):  # one with nothing but figures is left out, as they are
        body = [x for blk in b.body for x in _md_block(blk)]
        return [f"**{b.summary}**", ""] + body if body else []
    if isinstance(b, Contents):
        return ["**Contents**", ""] + [f"{'  ' * (lv - 2)}- [{text}](#{anchor})"
                                       for lv, text, anchor in b.entries] + [""]
    raise TypeError(f"unknown block {type(b).__name__}")


#: the start of an HTML tag, comment or declaration (``<`` then a letter, ``/``, ``!``
#: or ``?``): Markdown renderers pass raw HTML through, so it is written as ``&lt;``
_TAG_START = re.compile(r"<(?=[A-Za-z/!?])")


def to_markdown(doc: list) -> str:
    """The blocks as Markdown; text that would open an HTML tag (a planner named
    ``<script>``) is written with ``&lt;``, which renderers show as ``<``."""
    text = "\n".join(line for b in doc for line in _md_block(b)).rstrip() + "\n"
    return _TAG_START.sub("&lt;", text)
