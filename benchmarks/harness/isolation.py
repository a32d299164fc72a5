"""Process isolation: every run in a fresh forked child under hard limits.

One forked child process per run, so that

- OMPL's seed is set first in the run, before the run creates any OMPL object
  (``ou.RNG.setSeed`` restarts OMPL's seed generator, so a warm child's run equals a
  cold child's: tested), which makes a run reproducible from its own seed alone;
- a planner that hangs is killed ``grace_s`` after its time limit (its own ``ptc``
  fires first), one that exhausts memory meets ``RLIMIT_AS``, one that raises or
  segfaults or aborts ends only its own process; each is recorded with its status and
  message and the sweep goes on.

The parent never creates OMPL objects, so every child starts from the same clean state;
the child sends its record back as one JSON line through a pipe.  This is
:attr:`Isolation.RUN`, the default, whose child first solves a canned problem with the
run's planner so that the run's solve is warm (ours, :mod:`benchmarks.harness.warm_child`;
:attr:`Isolation.COLD` skips it); :attr:`Isolation.WORKER` (our extension) runs the
runs one after another in long-lived workers instead (:mod:`benchmarks.harness.workers`).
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
from dataclasses import dataclass, field

from .child import lost_record, record_line, write_all
from .execute import preload, preload_planners, warm_scene
from .records import Isolation, RunRecord, RunSpec  # noqa: F401 (Isolation re-exported)
from .warm_child import prepare_warm_ups, warm_up_child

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


def _start(spec: RunSpec, warm: bool) -> _Child:
    """Fork the run's child (``warm``: it solves the canned problem first,
    :mod:`benchmarks.harness.warm_child`)."""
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
            if warm:
                warm_up_child(spec)
            write_all(w, record_line(spec)[0])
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
    return lost_record(spec, status, time.monotonic() - child.started if killed else None,
                       problem)


def _reap(zombies: list, block: bool = False) -> None:
    """Collect the exit of children whose records are in (``block``: wait for all)."""
    for pid in list(zombies):
        try:
            done, _ = os.waitpid(pid, 0 if block else os.WNOHANG)
        except ChildProcessError:
            done = pid
        if done:
            zombies.remove(pid)


def run_many(specs, jobs: int = 1, grace_s: float = 2.0, on_record=None,
             isolation: Isolation = Isolation.RUN) -> list[RunRecord]:
    """Run specs in up to ``jobs`` concurrent isolated children; calls ``on_record(rec)``
    as each finishes (in finishing order).  Returns all records when there is no
    ``on_record`` (with one, none are kept: a long sweep's memory stays flat)."""
    preload()
    pending = list(specs)
    preload_planners(s.planner for s in pending)
    out: list[RunRecord] = []

    def deliver(rec: RunRecord) -> None:
        rec.host = rec.host or HOST
        if on_record is None:
            out.append(rec)
        else:
            on_record(rec)

    if isolation is Isolation.RUN:
        prepare_warm_ups()
    gc.freeze()  # what exists now is never scanned by a child's collector (fewer copied pages)
    try:
        if isolation is Isolation.WORKER:
            from .workers import run_in_workers

            run_in_workers(pending, max(1, jobs), grace_s, deliver)
        else:
            _run_forked(pending, max(1, jobs), grace_s, deliver, isolation is Isolation.RUN)
    finally:
        gc.unfreeze()
    return out


def _run_forked(pending: list, jobs: int, grace_s: float, deliver, warm: bool) -> None:
    """A fresh child per run, ``jobs`` at a time (``warm``: each warmed up first)."""
    running: dict[int, _Child] = {}
    zombies: list[int] = []

    finished: list[tuple[_Child, bool]] = []

    def done(child, killed):
        finished.append((child, killed))

    try:
        while pending or running or finished:
            _reap(zombies)
            while pending and len(running) < jobs:
                c = _start(pending.pop(0), warm)
                running[c.fd] = c
            while finished:  # stored once the next runs have started: storing overlaps them
                deliver(_finish(*finished.pop(0), zombies))
            if not running:
                continue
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
    finally:  # interrupted: no orphan is taken along, and what finished is stored
        for c in running.values():
            try:
                os.kill(c.pid, signal.SIGKILL)
                os.waitpid(c.pid, 0)
            except OSError:
                pass
        try:
            while finished:
                deliver(_finish(*finished.pop(0), zombies))
        finally:
            _reap(zombies, block=True)
