"""Process isolation: every run in a fresh forked child under hard limits.

One forked child process per run, so that

- OMPL's seed is set before OMPL creates any generator (``ou.RNG.setSeed`` only works
  then), which makes a run reproducible from its own seed alone;
- a planner that hangs is killed ``grace_s`` after its time limit (its own ``ptc``
  fires first), one that exhausts memory meets ``RLIMIT_AS``, one that raises or
  segfaults or aborts ends only its own process; each is recorded with its status and
  message and the sweep goes on.

The parent never creates OMPL objects, so every child starts from the same clean state;
the child sends its record back as one JSON line through a pipe.
"""

from __future__ import annotations

import faulthandler
import gc
import os
import resource
import select
import signal
import socket
import time
import traceback
from dataclasses import dataclass, field

from potplan.problem import FailureCode

from .execute import execute, preload, preload_planners, warm_scene
from .records import RunRecord, RunSpec, RunStatus

#: where this process's runs run (a record's ``host``; the sweep's machine is in its meta,
#: but on a cluster each run's worker may be another machine)
HOST = socket.gethostname()


@dataclass
class _Child:
    spec: RunSpec
    pid: int
    fd: int
    started: float
    chunks: list = field(default_factory=list)


def _start(spec: RunSpec) -> _Child:
    warm_scene(spec.scene)  # what the child would build for its map, built here once
    r, w = os.pipe()
    pid = os.fork()
    if pid == 0:  # child
        os.close(r)
        faulthandler.disable()  # a crash is recorded by the parent, not dumped on the terminal
        code = 0
        try:
            limit = spec.memory_limit_mb * 1024 * 1024
            resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
            try:
                rec = execute(spec)
            except MemoryError:
                rec = RunRecord.for_spec(spec, RunStatus.MEMORY, "out of memory (limit "
                                         f"{spec.memory_limit_mb} MB)", FailureCode.MEMORY.value)
            except BaseException as e:  # a planner that raises ends its run, not the sweep
                tb = traceback.format_exception_only(type(e), e)[-1].strip()
                rec = RunRecord.for_spec(spec, RunStatus.ERROR, tb, FailureCode.ERROR.value)
            data = (rec.to_json() + "\n").encode()
            view = memoryview(data)
            while view:
                n = os.write(w, view)
                view = view[n:]
            os.close(w)  # the parent reads its end now, not after this process's teardown
        except BaseException:
            code = 3
        finally:
            os._exit(code)
    os.close(w)
    return _Child(spec, pid, r, time.monotonic())


def _finish(child: _Child, killed: bool, zombies: list) -> RunRecord:
    """The run's record: the line the child sent, or why there is none.  A child that
    sent a whole record is reaped later (``zombies``, :func:`_reap`): its teardown then
    overlaps the next run instead of delaying it."""
    data = b"".join(child.chunks)
    spec = child.spec
    problem = None
    if not killed and data.strip():
        try:
            rec = RunRecord.from_json(data.decode().strip().splitlines()[-1])
        except (ValueError, TypeError) as e:
            problem = f"unreadable result from the worker: {e}"
        else:
            os.close(child.fd)
            zombies.append(child.pid)
            return rec
    _, status = os.waitpid(child.pid, 0)
    os.close(child.fd)
    if killed:
        return RunRecord.for_spec(spec, RunStatus.TIMEOUT,
                                  f"killed {time.monotonic() - child.started:.1f} s after start "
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


def _reap(zombies: list, block: bool = False) -> None:
    """Collect the exit of children whose records are in (``block``: wait for all)."""
    for pid in list(zombies):
        try:
            done, _ = os.waitpid(pid, 0 if block else os.WNOHANG)
        except ChildProcessError:
            done = pid
        if done:
            zombies.remove(pid)


def run_many(specs, jobs: int = 1, grace_s: float = 2.0, on_record=None) -> list[RunRecord]:
    """Run specs in up to ``jobs`` concurrent isolated children; calls ``on_record(rec)``
    as each finishes (in finishing order).  Returns all records when there is no
    ``on_record`` (with one, none are kept: a long sweep's memory stays flat)."""
    preload()
    pending = list(specs)
    preload_planners(s.planner for s in pending)
    running: dict[int, _Child] = {}
    zombies: list[int] = []
    out: list[RunRecord] = []
    gc.freeze()  # what exists now is never scanned by a child's collector (fewer copied pages)

    def done(child, killed):
        rec = _finish(child, killed, zombies)
        rec.host = rec.host or HOST
        if on_record is None:
            out.append(rec)
        else:
            on_record(rec)

    try:
        while pending or running:
            _reap(zombies)
            while pending and len(running) < max(1, jobs):
                c = _start(pending.pop(0))
                running[c.fd] = c
            now = time.monotonic()
            deadline = min(c.started + c.spec.wall_limit_s + grace_s for c in running.values())
            ready, _, _ = select.select(list(running), [], [], max(0.0, deadline - now))
            for fd in ready:
                c = running[fd]
                chunk = os.read(fd, 1 << 16)
                if chunk:
                    c.chunks.append(chunk)
                else:
                    del running[fd]
                    done(c, killed=False)
            now = time.monotonic()
            for fd, c in list(running.items()):
                if now > c.started + c.spec.wall_limit_s + grace_s:
                    os.kill(c.pid, signal.SIGKILL)
                    del running[fd]
                    done(c, killed=True)
    finally:  # interrupted: take no orphan along
        for c in running.values():
            try:
                os.kill(c.pid, signal.SIGKILL)
                os.waitpid(c.pid, 0)
            except OSError:
                pass
        _reap(zombies, block=True)
        gc.unfreeze()
    return out
