"""The potplan benchmark suite: world model, harness, report and the ``benchmark`` CLI.

Layers, imports pointing downward only::

    benchmarks.cli      one module per ``benchmark`` subcommand (the only place that prints)
    benchmarks.report   analysis -> figures -> render (HTML, Markdown)
    benchmarks.harness  run records, execution + scoring, isolation, store, dynamic loop
    benchmarks.world    scenes, loader, MovingAI, collision world, OMPL builder, references

This package uses :mod:`potplan` and :mod:`baselines`; neither of them imports it.
:mod:`benchmarks.errors` (the error types every layer raises) is imported by all.
"""

__version__ = "0.1.0"
