"""What a run's process does with its run, and the record of a run whose process sent
none: shared by both isolations (:mod:`benchmarks.harness.isolation`,
:mod:`benchmarks.harness.workers`)."""

from __future__ import annotations

import os
import signal
import traceback

from potplan.problem import FailureCode

from .execute import execute
from .records import RunRecord, RunSpec, RunStatus


def record_line(spec: RunSpec) -> tuple[bytes, RunStatus]:
    """Execute ``spec`` here (in a child) and return its record as one JSON line, with
    its status: a planner that raises or exhausts memory ends its run, not the sweep."""
    try:
        rec = execute(spec)
    except MemoryError:
        rec = RunRecord.for_spec(spec, RunStatus.MEMORY, "out of memory (limit "
                                 f"{spec.memory_limit_mb} MB)", FailureCode.MEMORY.value)
    except BaseException as e:  # noqa: BLE001 - a planner that raises ends its run
        tb = traceback.format_exception_only(type(e), e)[-1].strip()
        rec = RunRecord.for_spec(spec, RunStatus.ERROR, tb, FailureCode.ERROR.value)
    return (rec.to_json() + "\n").encode(), rec.status


def write_all(fd: int, data: bytes) -> None:
    view = memoryview(data)
    while view:
        n = os.write(fd, view)
        view = view[n:]


def lost_record(spec: RunSpec, status: int, killed_after_s: float | None = None,
                problem: str | None = None) -> RunRecord:
    """The record of a run whose process sent none (or an unreadable one): killed
    ``killed_after_s`` after its start (``timeout``), or dead with wait ``status``."""
    if killed_after_s is not None:
        return RunRecord.for_spec(spec, RunStatus.TIMEOUT,
                                  f"killed {killed_after_s:.1f} s after start "
                                  f"(wall limit {spec.wall_limit_s:g} s plus grace)",
                                  FailureCode.TIMEOUT.value)
    if problem is not None:
        return RunRecord.for_spec(spec, RunStatus.CRASH, problem, FailureCode.CRASH.value)
    if os.WIFSIGNALED(status):
        sig = os.WTERMSIG(status)
        name = signal.Signals(sig).name if sig in signal.Signals._value2member_map_ else sig
        return RunRecord.for_spec(spec, RunStatus.CRASH, f"worker died from signal {name}",
                                  FailureCode.CRASH.value)
    return RunRecord.for_spec(spec, RunStatus.CRASH, f"worker exited with code "
                              f"{os.WEXITSTATUS(status)} and no result", FailureCode.CRASH.value)
