"""Timing scripts (not tests): each times our code against the alternatives side by side
in one run and prints the ratios.  Run them as ``python benchmarks/perf/NAME.py``."""
