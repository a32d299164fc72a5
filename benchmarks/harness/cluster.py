"""Sweeps on a Dask cluster, with the same isolation as the local runner.

``benchmark run --cluster local:N`` starts a ``dask.distributed.LocalCluster`` of N
single-threaded worker processes; ``--cluster tcp://HOST:PORT`` connects to a running
scheduler (``dask scheduler`` and ``dask worker tcp://HOST:8786 --nthreads 1 --nworkers
N`` on any machines).  Dask is an extra (``pip install 'potplan[dask]'``); without
``--cluster`` nothing here is imported.

One Dask task per run (:func:`run_task`).  Dask has no per-task timeout and its memory
monitor kills whole workers, so the task never runs a planner in the worker process: it
forks the same isolated child as the local runner (:func:`benchmarks.harness.isolation.
run_many` with one job: the time limit plus grace, the address-space limit, crash and
memory kill recorded as locally).  Workers need no shared filesystem: a task carries
the scene's content (the loaded :class:`~benchmarks.world.scene.Scene`, sent to the
cluster once per scene) and the text of any ``--plugin`` file, and returns the record;
the client stores each record as it arrives, so ``--resume``, the tables, the OMPL logs
and the report are those of a local sweep.  Each task's key is its run id: a task that
runs twice (its worker lost and the task retried elsewhere) is one key, and the client
stores a run id once.
"""

from __future__ import annotations

import hashlib
import itertools
import os
import tempfile
import uuid
import zlib
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path

from ..errors import SweepInterrupted, UsageError
from .export import code_digest
from .records import Isolation, RunRecord, RunSpec

#: how many times the scheduler reruns a task whose worker died (Dask's
#: ``distributed.scheduler.allowed-failures`` is 3; a planner that kills its worker
#: each time is then recorded as a crash, not retried for ever)
ALLOWED_FAILURES = 3
#: tasks in flight per worker: enough to keep every worker busy, few enough that a sweep
#: of 100,000 runs is never all submitted (the client's memory stays flat)
IN_FLIGHT_PER_WORKER = 8
#: settings of the clusters we start (``local:N``): a worker only waits on its run's
#: child, so Dask's own sampling is turned down -- its statistical profiler (every
#: 10 ms), event-loop health tick (20 ms) and system monitor (500 ms) took ~10% of a core
#: per worker on a 2-core machine, time the runs' children then lacked.  A remote
#: cluster's workers take the same settings from their environment (README).
LOCAL_SETTINGS = {
    "distributed.scheduler.allowed-failures": ALLOWED_FAILURES,
    "distributed.worker.profile.enabled": False,
    "distributed.admin.tick.interval": "500ms",
    "distributed.admin.system-monitor.interval": "5s",
}


@dataclass(frozen=True)
class ClusterAddress:
    """Where to run: ``local`` with ``workers`` processes, or a scheduler's address."""

    scheduler: str = ""  # tcp://HOST:PORT; empty for a local cluster
    workers: int = 0

    def __str__(self) -> str:
        return self.scheduler or f"local:{self.workers}"

    @classmethod
    def parse(cls, text: str) -> ClusterAddress:
        """``local:N`` or ``tcp://HOST:PORT`` (also ``tls://``); a one-line error else."""
        if text.startswith("local:"):
            n = text.removeprefix("local:")
            if not n.isdigit() or int(n) < 1:
                raise UsageError(f"--cluster {text}: local:N needs N >= 1 worker processes")
            return cls(workers=int(n))
        scheme, sep, rest = text.partition("://")
        host, colon, port = rest.rpartition(":")
        if not sep or scheme not in ("tcp", "tls") or not colon or not host or \
                not port.isdigit():
            raise UsageError(f"--cluster {text}: expected local:N or tcp://HOST:PORT")
        return cls(scheduler=text)


def _dask():
    try:
        import distributed
    except ImportError:
        raise UsageError("--cluster needs Dask: pip install 'potplan[dask]'") from None
    return distributed


class Cluster:
    """A Dask client on a local or remote cluster; a context manager that closes what
    it started (a local cluster) and only its client otherwise."""

    def __init__(self, address: ClusterAddress):
        distributed = _dask()
        self.address = address
        self.lost = False  # set when the scheduler went away mid-sweep
        self._local = None
        if address.workers:
            import dask

            dask.config.set(LOCAL_SETTINGS)
            self._local = distributed.LocalCluster(
                n_workers=address.workers, threads_per_worker=1, processes=True,
                host="127.0.0.1", dashboard_address="127.0.0.1:0", memory_limit=0)
            self.client = distributed.Client(self._local)
        else:
            try:
                self.client = distributed.Client(address.scheduler, timeout="10s")
            except OSError as e:
                raise UsageError(f"--cluster {address.scheduler}: cannot reach the "
                                 f"scheduler ({e})") from None

    @property
    def dashboard(self) -> str:
        """The scheduler's dashboard address, or '' when it has none (Dask serves one
        only where bokeh is installed)."""
        services = self.client.scheduler_info().get("services", {})
        return self.client.dashboard_link if "dashboard" in services else ""

    def close(self) -> None:
        if self.lost:  # nothing to tell a scheduler that is gone; don't wait on it
            self._quiet_client_logs()
            self.client.close(timeout=2)
        else:
            self.client.close()
        if self._local is not None:
            self._local.close()

    @staticmethod
    def _quiet_client_logs() -> None:
        """The client's reconnection attempts log tracebacks when it closes after its
        scheduler died; the sweep has said what happened in one line."""
        import logging

        for name in ("distributed.client", "distributed.utils", "distributed.core",
                     "distributed.comm"):
            logging.getLogger(name).setLevel(logging.CRITICAL)

    def __enter__(self) -> Cluster:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def run_on_cluster(cluster: Cluster, specs: Iterable[RunSpec], scenes: dict,
                   on_record: Callable[[RunRecord], None], plugins: dict[str, str] | None = None,
                   grace_s: float = 2.0, isolation: Isolation = Isolation.RUN) -> int:
    """Run ``specs`` on ``cluster``; ``scenes`` maps each spec's scene id to its loaded
    scene.  Calls ``on_record`` once per run id as records arrive; returns how many.
    ``isolation``: :attr:`~Isolation.RUN` (warm children) or :attr:`~Isolation.COLD`."""
    from distributed import as_completed

    client = cluster.client
    specs = list(specs)
    used = {s.scene: s.scene_hash for s in specs}
    # each scene is sent once, as a task that returns it (not scattered data: the
    # scheduler keeps a task's inputs, so a scene whose worker died is rebuilt elsewhere);
    # its key names its content (scheduler keys are shared by every client of a cluster)
    shipped = {sid: client.submit(_scene_value, scenes[sid], pure=False,
                                  key=f"scene-{h or uuid.uuid4().hex}-{zlib.crc32(sid.encode())}")
               for sid, h in sorted(used.items())}
    plugins = dict(plugins or {})
    by_key = {f"run-{spec.run_id}": spec for spec in specs}
    pending = iter(by_key.items())
    window = max(IN_FLIGHT_PER_WORKER * max(1, len(client.scheduler_info()["workers"])), 64)

    digest = code_digest()

    def submit(n):
        return [client.submit(run_task, spec, shipped[spec.scene], plugins, grace_s, digest,
                              isolation, key=key, pure=False)
                for key, spec in itertools.islice(pending, n)]

    stored: set[str] = set()
    running = as_completed(submit(window))
    try:
        for fut in running:
            rec = _record_of(fut, by_key[fut.key])
            fut.release()
            if rec.run_id not in stored:  # a retried task is stored once
                stored.add(rec.run_id)
                on_record(rec)
            running.update(submit(1))  # keep the window full, never all runs at once
    except OtherCode as e:
        raise UsageError(f"--cluster {cluster.address}: {e}") from None
    except _lost_scheduler() as e:
        cluster.lost = True
        raise SweepInterrupted(f"--cluster {cluster.address}: lost the "
                               f"scheduler after {len(stored)} of {len(by_key)} runs "
                               f"({type(e).__name__}); the stored runs are kept: run the "
                               f"same command again to resume") from None
    finally:
        if not cluster.lost:
            client.cancel(list(running.futures))
    return len(stored)


def _lost_scheduler() -> tuple[type, ...]:
    """What a client raises when its scheduler is gone: its futures are cancelled
    (``scheduler-connection-lost``; only a lost connection cancels ours) or a call
    finds the connection closed (not any ``OSError``: a full disk while storing a record
    is not a lost scheduler)."""
    from distributed.client import FutureCancelledError
    from distributed.comm.core import CommClosedError

    return FutureCancelledError, CommClosedError


def _record_of(fut, spec: RunSpec) -> RunRecord:
    """The record a finished task returned; a task whose workers kept dying (Dask's
    ``KilledWorker``) is the run's crash."""
    from distributed import KilledWorker

    from potplan.problem import FailureCode

    from .records import RunStatus

    try:
        return RunRecord.from_json(fut.result())
    except KilledWorker as e:
        return RunRecord.for_spec(spec, RunStatus.CRASH, f"its Dask worker died "
                                  f"{ALLOWED_FAILURES + 1} times ({e})", FailureCode.CRASH.value)


# -- in the worker --------------------------------------------------------------------------
def _scene_value(scene):
    return scene


_LOADED_PLUGINS: set[str] = set()  # digests of the plugin texts this worker registered


class OtherCode(Exception):
    """A worker runs other potplan code than the client (raised in the task; its
    message names the worker and both digests)."""


def run_task(spec: RunSpec, scene, plugins: dict[str, str], grace_s: float,
             digest: str, isolation: Isolation = Isolation.RUN) -> str:
    """One run inside a Dask worker: refuse it if this worker's code is not the client's
    (``digest``: :func:`~benchmarks.harness.export.code_digest`; a month-long sweep on
    workers updated half-way would otherwise mix two versions' records under one run
    id), load plugins once per worker process, prepare the scene as the local runner does
    (cached in the worker), then fork the run's isolated child through the local runner
    itself (which warms up before forking).  Returns the record as JSON (what the local
    child sends through its pipe)."""
    from .execute import prepare_scene
    from .isolation import run_many

    if code_digest() != digest:
        import socket

        raise OtherCode(f"the worker on {socket.gethostname()} (pid {os.getpid()}) runs "
                        f"other potplan code (digest {code_digest()}) than this client "
                        f"({digest}): install the same version on every worker")
    _load_plugins(plugins)
    prepare_scene(spec.scene, scene)
    (rec,) = run_many([spec], jobs=1, grace_s=grace_s, isolation=isolation)
    return rec.to_json()


def _load_plugins(plugins: dict[str, str]) -> None:
    """Write each plugin's text to this worker's temporary folder (once) and register it
    as ``--plugin`` would: workers need no copy of the client's files."""
    from baselines import registry

    for name, text in sorted(plugins.items()):
        digest = hashlib.sha256(text.encode()).hexdigest()[:16]
        if digest in _LOADED_PLUGINS:
            continue
        folder = Path(tempfile.gettempdir()) / f"potplan-plugins-{os.getuid()}" / digest
        folder.mkdir(parents=True, exist_ok=True)
        path = folder / Path(name).name
        path.write_text(text, encoding="utf-8")
        registry.load_plugin_file(path)
        _LOADED_PLUGINS.add(digest)
