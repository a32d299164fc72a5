"""The report: which planner wins where, and do the paper's claims hold.

Holds: statistics (:mod:`.stats`), the analysis as data (:mod:`.analysis`: tables,
pairwise tests, claim verdicts), figures (:mod:`.figures`) and rendering of the same
document as HTML and Markdown (:mod:`.render`).  ``write_report(DIR)`` reads
``DIR/runs.jsonl`` and ``DIR/meta.json`` and writes ``report.html`` and ``report.md``.

May import: :mod:`benchmarks.harness` (records, store), :mod:`benchmarks.world`
(scenes, drawing), :mod:`potplan` (heat maps), numpy, matplotlib.  Never imports
:mod:`benchmarks.cli`.
"""

from .render import write_report

__all__ = ["write_report"]
