"""Sweep progress people can read.

On a terminal, one line that redraws itself (tqdm): the current scene set, done/total,
elapsed and ETA, runs per second and how many runs have not been solved so far.  Not on
a terminal (CI logs, ``nohup``, a pipe): a plain line every ``every`` runs (about 20 over
the sweep, at least one per 100 runs) and at the end.  ``--verbose`` adds a line per run
(above the bar on a terminal); ``--quiet`` shows no progress (the summary still prints).
"""

from __future__ import annotations

import shutil
import sys
import time
from pathlib import Path


def eta_text(seconds: float) -> str:
    """``42 s``, ``3 min``, ``2.5 h``."""
    if seconds < 120:
        return f"{seconds:.0f} s"
    return f"{seconds / 60:.0f} min" if seconds < 7200 else f"{seconds / 3600:.1f} h"


def run_line(rec) -> str:
    """One run, as ``--verbose`` prints it."""
    name = Path(rec.scene.split("#")[0]).stem + ("#" + rec.scene.split("#")[1]
                                                  if "#" in rec.scene else "")
    return (f"{rec.set_name}/{name} {rec.planner} #{rec.index} {rec.status.value} "
            f"{rec.time_s:.3f} s")


class Progress:
    """Called once per finished run (see the module docstring); :meth:`close` at the end."""

    def __init__(self, total: int, quiet: bool = False, verbose: bool = False,
                 stream=None, every: int | None = None):
        self.total, self.done, self.failed = total, 0, 0
        self.quiet, self.verbose = quiet, verbose
        self.stream = stream or sys.stdout
        self.every = every or max(1, min(100, total // 20))
        self.t0 = time.monotonic()
        self.bar = None
        if not quiet and self.stream.isatty():
            from tqdm import tqdm

            # a terminal that reports no size (a bare pty) gets 100 x 20: tqdm draws
            # nothing in 0 columns or rows
            size = shutil.get_terminal_size((100, 20))
            self.bar = tqdm(total=total, unit="run", file=self.stream,
                            ncols=min(size.columns or 100, 120), nrows=size.lines or 20,
                            smoothing=0.1, bar_format="{desc}: {percentage:3.0f}%|{bar}| "
                            "{n_fmt}/{total_fmt} [{elapsed}<{remaining}, {rate_fmt}"
                            "{postfix}]")

    def __call__(self, rec) -> None:
        self.done += 1
        self.failed += not rec.succeeded
        if self.quiet:
            return
        if self.bar is not None:
            if self.verbose:
                self.bar.write(f"[{self.done}/{self.total}] {run_line(rec)}")
            self.bar.set_description_str(rec.set_name, refresh=False)
            self.bar.set_postfix_str(f"{self.failed} unsolved", refresh=False)
            self.bar.update()
            return
        if self.verbose:
            print(f"[{self.done}/{self.total}] {run_line(rec)}", file=self.stream, flush=True)
        elif self.done % self.every == 0 or self.done == self.total:
            print(self.status_line(rec.set_name), file=self.stream, flush=True)

    def status_line(self, set_name: str) -> str:
        """``[done/total] rate, ETA, unsolved so far, current set`` for a log."""
        elapsed = max(1e-9, time.monotonic() - self.t0)
        rate = self.done / elapsed
        eta = (self.total - self.done) / rate if rate > 0 else 0.0
        return (f"[{self.done}/{self.total}] {rate:.1f} runs/s, ETA {eta_text(eta)}, "
                f"{self.failed} unsolved so far, set {set_name}")

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
