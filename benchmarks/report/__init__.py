"""The report: which planner wins where, and do the paper's claims hold.

Holds: statistics (:mod:`.stats`), the analysis as data (:mod:`.analysis`: tables,
pairwise tests, claim verdicts), figures (:mod:`.figures`) and rendering of the same
document as HTML and Markdown (:mod:`.render`).  ``write_report(DIR)`` reads
``DIR/runs.jsonl`` and ``DIR/meta.json`` and writes ``report.html`` and ``report.md``.

May import: :mod:`benchmarks.harness` (records, store), :mod:`benchmarks.world`
(scenes, drawing), :mod:`potplan` (heat maps), numpy, matplotlib.  Never imports
:mod:`benchmarks.cli`.
"""

__all__ = ["write_report"]


def __getattr__(name: str):
    """``write_report``, imported on first use: :mod:`.analysis` and :mod:`.stats` load
    without matplotlib (``benchmark run`` prints its summary through them)."""
    if name != "write_report":
        raise AttributeError(f"module 'benchmarks.report' has no attribute {name!r}")
    from .render import write_report

    return write_report
