"""Progress of an anytime planner during its solve, sampled as OMPL's ``Benchmark`` does.

OMPL's ``Benchmark`` starts a thread beside each solve that reads the planner's progress
properties every ``Request::timeBetweenUpdates`` (0.05 s by default) and logs each
sample as ``time REAL`` plus the properties (``best cost REAL``, ``iterations INTEGER``,
...); Planner Arena's Progress tab plots them.  :class:`ProgressSampler` is that thread
for one run: the solve releases Python's lock while OMPL plans, so a Python thread
reads the planner's bound accessors (``progress_properties`` of the OMPL planners in
:mod:`baselines.ompl_family`) while it runs.  Reading a counter the planner is writing
is the same unsynchronised read OMPL's own thread makes.

The samples are the planner's own view (its best cost is the cost of a path the
exact check has not seen); :mod:`benchmarks.harness.ompl_logs` writes a run's best cost
only when the run's final path is certified.
"""

from __future__ import annotations

import math
import threading
import time

#: OMPL's ``Benchmark::Request::timeBetweenUpdates`` default
PERIOD_S = 0.05
TIME = "time REAL"


class ProgressSampler:
    """Sample ``properties`` (``"name TYPE"`` -> reader) every ``period_s`` while the
    ``with`` block runs; ``samples`` holds one dict per sample, ``time REAL`` first."""

    def __init__(self, properties: dict, period_s: float = PERIOD_S):
        self.properties = dict(properties)
        self.period_s = period_s
        self.samples: list[dict] = []
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="progress", daemon=True)
        self._t0 = 0.0

    def __enter__(self) -> ProgressSampler:
        if self.properties:
            self._t0 = time.perf_counter()
            self._thread.start()
        return self

    def __exit__(self, *exc) -> None:
        if self.properties:
            self._stop.set()
            self._thread.join()

    def _run(self) -> None:
        while not self._stop.wait(self.period_s):
            row = {TIME: time.perf_counter() - self._t0}
            for name, read in self.properties.items():
                row[name] = _number(read)
            self.samples.append(row)


def _number(read) -> float:
    try:
        v = float(read())
    except Exception:  # noqa: BLE001 - a property the planner cannot give yet is missing
        return math.nan
    return v if math.isfinite(v) else math.nan


def sampler_for(planner) -> ProgressSampler:
    """A sampler of the planner's progress properties (none: a sampler that does
    nothing, so every solve can run inside one)."""
    return ProgressSampler(getattr(planner, "progress_properties", None) or {})
