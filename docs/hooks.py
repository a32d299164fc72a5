"""MkDocs hooks: pages that show what the code says, so they cannot drift from it.

``<!-- claims -->`` in a page becomes the table of the paper's claims the report judges,
each with the rule and the information setting the code applies
(:func:`benchmarks.report.claims.judge_claims` on no records: every claim, "not tested").
"""

from __future__ import annotations


def _cell(text: str) -> str:
    return " ".join(str(text).split()).replace("|", "\\|")


def claims_table() -> str:
    from benchmarks.report.claims import judge_claims

    rows = ["| section | the paper says | the rule it is judged by |", "|---|---|---|"]
    for c in judge_claims([]):
        rows.append(f"| {_cell(c.section)} | {_cell(c.text)} | {_cell(c.test)} |")
    return "\n".join(rows)


def on_page_markdown(markdown: str, page, config, files) -> str:
    if "<!-- claims -->" in markdown:
        markdown = markdown.replace("<!-- claims -->", claims_table())
    return markdown
