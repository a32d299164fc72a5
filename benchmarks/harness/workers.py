"""Long-lived workers (``benchmark run --isolation worker``, our extension of the
harness): ``jobs`` forked processes run the sweep's runs one after another.

The default isolation (:mod:`benchmarks.harness.isolation`, a fresh child per run) pays,
for every run, the fork of a runner that holds every kernel and scene, the child's
copy-on-write faults on what it touches, and its teardown: 15-30 ms a run here, more
than many short planning queries take.  A corpus of thousands of such runs spends most
of its time on that.  In worker mode a worker is forked once and runs run after run;
what the default guarantees is kept this way:

- **Seeds.**  Every run calls ``ou.RNG.setSeed`` first (:func:`benchmarks.harness.
  execute.execute`), which restarts OMPL's seed generator, and creates its own
  ``SimpleSetup``, space, planner and samplers after it, so its random numbers come from
  its own seed alone, whatever ran before it in the worker: ``benchmark replay`` of a
  run of a worker sweep (in a fresh child) reproduces it (tested, run by run).
- **Limits.**  The parent kills a worker whose run is past its wall limit plus grace
  (``timeout``); a worker that dies (signal, abort) takes only the run it was running
  (``crash``); both are replaced by a new worker.  The address-space limit is set as the
  worker's soft limit before each run; a worker whose run met it (``memory``) or raised
  (``error``), or whose address space grew by more than :data:`GROWTH_MB` since it
  started, leaves after sending the record and is replaced, so no run inherits a full
  or damaged heap.
- **Fairness.**  Every planner's runs go through the same workers in the sweep's order;
  a run after the first in a worker finds warm caches, whichever planner it belongs to.
  The sweep's ``meta.json`` records the isolation (``isolation``), and the report says it.

Protocol: the parent writes a run's index into the sweep's spec list (which the worker
inherited at its fork) as one line on the worker's task pipe; the worker answers with
one line, ``K`` (it takes another run) or ``X`` (it leaves now) followed by the run's
record as JSON.  A closed task pipe tells a worker to leave.
"""

from __future__ import annotations

import faulthandler
import os
import resource
import select
import signal
import time
from dataclasses import dataclass, field

from .child import lost_record, record_line, write_all
from .records import RunRecord, RunStatus

#: a worker whose address space grew by more than this since its start is replaced
GROWTH_MB = 512

#: statuses after which a worker is replaced (its heap may be full or damaged)
_LEAVE_AFTER = frozenset({RunStatus.MEMORY, RunStatus.ERROR})


@dataclass
class _Worker:
    pid: int
    task: int  # the parent's end of the task pipe
    result: int  # the parent's end of the result pipe
    index: int | None = None  # the run it is running
    started: float = 0.0
    buffer: bytearray = field(default_factory=bytearray)


def _vm_size_mb() -> float:
    """This process's address space (what ``RLIMIT_AS`` limits), in MB."""
    with open("/proc/self/statm") as f:
        return int(f.read().split()[0]) * os.sysconf("SC_PAGE_SIZE") / 2**20


def _worker_main(specs: list, task: int, result: int) -> None:
    """The worker's loop: read an index, run that spec, answer with its record."""
    faulthandler.disable()  # a crash is recorded by the parent, not dumped on the terminal
    start_mb = _vm_size_mb()
    hard = resource.getrlimit(resource.RLIMIT_AS)[1]
    pending = b""
    while True:
        while b"\n" not in pending:
            chunk = os.read(task, 4096)
            if not chunk:
                return  # no more runs
            pending += chunk
        line, pending = pending.split(b"\n", 1)
        spec = specs[int(line)]
        limit = spec.memory_limit_mb * 2**20
        resource.setrlimit(resource.RLIMIT_AS, (limit if hard == resource.RLIM_INFINITY
                                                else min(limit, hard), hard))
        data, status = record_line(spec)
        resource.setrlimit(resource.RLIMIT_AS, (hard, hard))
        leave = status in _LEAVE_AFTER or _vm_size_mb() - start_mb > GROWTH_MB
        write_all(result, (b"X" if leave else b"K") + data)
        if leave:
            return


def _spawn(specs: list, others) -> _Worker:
    """A new worker; ``others``: the workers alive, whose pipe ends it must not hold (a
    task pipe stays open while any process holds its write end)."""
    task_r, task_w = os.pipe()
    result_r, result_w = os.pipe()
    pid = os.fork()
    if pid == 0:  # the worker
        for fd in [task_w, result_r] + [x for o in others for x in (o.task, o.result)]:
            os.close(fd)
        code = 0
        try:
            _worker_main(specs, task_r, result_w)
        except BaseException:  # noqa: BLE001 - a broken pipe or a bug: the parent records it
            code = 3
        finally:
            os._exit(code)
    os.close(task_r)
    os.close(result_w)
    return _Worker(pid, task_w, result_r)


def _close(w: _Worker, kill: bool = False) -> int:
    """End ``w`` (killed first with ``kill``); its wait status."""
    if kill:
        try:
            os.kill(w.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
    for fd in (w.task, w.result):
        try:
            os.close(fd)
        except OSError:
            pass
    _, status = os.waitpid(w.pid, 0)
    return status


def _answer(w: _Worker, specs: list) -> tuple[RunRecord | None, bool]:
    """The record in ``w``'s buffer once its line is whole, and whether ``w`` leaves."""
    if b"\n" not in w.buffer:
        return None, False
    line = bytes(w.buffer).split(b"\n", 1)[0]
    del w.buffer[:]
    spec = specs[w.index]
    try:
        rec = RunRecord.from_json(line[1:].decode())
    except (ValueError, TypeError) as e:
        return lost_record(spec, 0, problem=f"unreadable result from the worker: {e}"), True
    return rec, line[:1] != b"K"


def run_in_workers(specs: list, jobs: int, grace_s: float, deliver) -> None:
    """Run ``specs`` in order on up to ``jobs`` long-lived workers; ``deliver(rec)`` as
    each run ends.  A worker is forked when there is a run for it (at the start, and to
    replace one that left or was killed)."""
    queue = list(range(len(specs)))
    queue.reverse()  # pop() from the end takes the sweep's order
    idle: list[_Worker] = []
    busy: dict[int, _Worker] = {}

    def give(w: _Worker) -> None:
        if not queue:
            _close(w)
            return
        w.index, w.started = queue.pop(), time.monotonic()
        try:
            write_all(w.task, b"%d\n" % w.index)
        except OSError:  # it died between runs: the run goes back, the worker is replaced
            queue.append(w.index)
            _close(w, kill=True)
            return
        busy[w.result] = w

    try:
        while queue or busy:
            while queue and len(busy) < jobs:
                give(idle.pop() if idle else _spawn(specs, idle + list(busy.values())))
            if not busy:
                continue
            now = time.monotonic()
            deadline = min(w.started + specs[w.index].wall_limit_s + grace_s
                           for w in busy.values())
            ready, _, _ = select.select(list(busy), [], [], max(0.0, deadline - now))
            for fd in ready:
                w = busy[fd]
                chunk = os.read(fd, 1 << 16)
                if not chunk:  # it died during its run
                    del busy[fd]
                    deliver(lost_record(specs[w.index], _close(w)))
                    continue
                w.buffer += chunk
                rec, leaves = _answer(w, specs)
                if rec is None:
                    continue
                del busy[fd]
                if leaves:
                    _close(w)
                elif queue:
                    give(w)  # its next run first: storing this record overlaps it
                else:
                    idle.append(w)
                deliver(rec)
            now = time.monotonic()
            for fd, w in list(busy.items()):
                if now > w.started + specs[w.index].wall_limit_s + grace_s:
                    del busy[fd]
                    _close(w, kill=True)
                    deliver(lost_record(specs[w.index], 0, now - w.started))
    finally:  # done or interrupted: every worker ends, none is left behind
        for w in list(busy.values()) + idle:
            _close(w, kill=w.result in busy)
