"""The result store of a sweep folder: append-only ``runs.jsonl``, one writer at a time.

Each finished run is appended as one JSON line, written with a single ``write`` on an
``O_APPEND`` descriptor and fsynced, so an interrupted sweep loses at most the runs in
flight.  Reading skips a line cut by a crash of the harness itself and keeps one record
per run id (the first stored), so a run stored twice (a retried job, two processes) is
counted once everywhere records are read.

:class:`SweepLock` makes one ``benchmark run`` process the only writer of a folder: a
second one is told which process holds it and stops.
"""

from __future__ import annotations

import contextlib
import fcntl
import gc
import json
import os
from pathlib import Path

from ..errors import UsageError
from .records import RunRecord, SchemaError

#: a record's per-step lists, which only drawings and replays use (a lite read drops them)
HEAVY_FIELDS = ("path", "cycle_positions", "cycle_plans", "subgoals", "agent_positions")
_RUN_ID = '{"run_id":"'


def _run_id_of(line: str) -> str | None:
    """The run id at the head of a stored line (records are written with it first), or
    None when the line does not start so (then the parsed record says)."""
    if not line.startswith(_RUN_ID):
        return None
    end = line.find('"', len(_RUN_ID))
    return line[len(_RUN_ID):end] if end > 0 else None


def _without_heavy(line: str) -> str:
    """A stored line cut before its per-step lists, which records write last (from
    ``cycle_positions`` on; in a record of the older field order, only ``path``, its
    last field, is cut), so a lite read never parses them."""
    heavy = line.find(',"cycle_positions":')
    if heavy < 0 or heavy < line.rfind(',"counters":'):
        heavy = line.rfind(',"path":')
    return line[:heavy] + "}" if heavy > 0 else line


@contextlib.contextmanager
def collector_paused():
    """Python's cyclic garbage collector paused while records are read into a list:
    records hold no reference cycles, and reading 100,000 of them the collector walked
    the growing list again and again (a quarter of the read: 10.8 -> 7.9 s)."""
    was = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was:
            gc.enable()


def runs_path(folder) -> Path | None:
    """Where a results folder's runs are: ``runs.jsonl``, else a shipped, compressed
    ``runs.jsonl.gz`` (reports/example); None when it has neither."""
    for name in ("runs.jsonl", "runs.jsonl.gz"):
        if (Path(folder) / name).exists():
            return Path(folder) / name
    return None


class ResultStore:
    """Append-only JSON-lines store of run records (one line per finished run)."""

    def __init__(self, path):
        self.path = Path(path)

    def done_ids(self) -> set[str]:
        """The run ids of the records stored whole (a line cut by a crash is none)."""
        return {r.run_id for r in self.iter_records(lite=True)}

    def records(self, lite: bool = False) -> list[RunRecord]:
        """Every stored record, once per run id, in store order (see :meth:`iter_records`)."""
        with collector_paused():
            return list(self.iter_records(lite))

    def iter_records(self, lite: bool = False, only: set[str] | None = None, whole=None):
        """The stored records one at a time, once per run id (the first stored), in store
        order; with ``lite`` without the bulky per-step lists (:data:`HEAVY_FIELDS`: what
        only drawings use) except for the records ``whole(record)`` asks for, with ``only``
        just those run ids.  The file is read line by line: a sweep of 100,000 runs is
        never all in memory.

        Raises
        ------
        SchemaError
            For a record written by another schema version (the message names the file
            and line).
        """
        for _, rec in self.locate(lite, only, whole):
            yield rec

    def locate(self, lite: bool = False, only: set[str] | None = None, whole=None):
        """(place, record) for each record :meth:`iter_records` yields: its place is the
        line's byte offset in the (uncompressed) file, which :meth:`read_at` reads back.
        What lets a sweep's end group 100,000 runs by scene holding only their places."""
        seen: set[str] = set()
        for n, (place, line) in enumerate(self._lines(), 1):
            if not line.strip():
                continue
            rid = _run_id_of(line)
            if rid is not None and (rid in seen or (only is not None and rid not in only)):
                continue
            if lite and not line.rstrip().endswith("}"):
                continue  # cut by a crash: a lite read must not take its head for whole
            try:
                rec = self._parse(line, lite, n)
            except (ValueError, TypeError, KeyError):
                continue  # a line cut by a crash of the harness itself
            if rec.run_id in seen or (only is not None and rec.run_id not in only):
                continue
            seen.add(rec.run_id)
            if lite and whole is not None and whole(rec):
                rec = RunRecord.from_json(line)
            yield place, rec

    def read_at(self, places, lite: bool = False):
        """The records stored at ``places`` (from :meth:`locate`), in that order.  In a
        compressed store a place behind the last one read is found by reading from the
        start again (the shipped example only)."""
        with self._open() as f:
            for place in places:
                f.seek(place)
                yield self._parse(f.readline().decode("utf-8"), lite, None)

    def _parse(self, line: str, lite: bool, n: int | None) -> RunRecord:
        try:
            rec = RunRecord.from_json(_without_heavy(line) if lite else line)
        except SchemaError as e:
            where = f"line {n}" if n is not None else "a line"
            raise SchemaError(f"{self.path}: {where}: {e}") from None
        if lite:
            for name in HEAVY_FIELDS:
                setattr(rec, name, [])
        return rec

    def _open(self):
        if self.path.suffix == ".gz":  # a shipped, compressed store (reports/example)
            import gzip

            return gzip.open(self.path, "rb")
        return open(self.path, "rb")

    def _lines(self):
        """(byte offset, text) of each line of the store."""
        if not self.path.exists():
            return
        with self._open() as f:
            place = 0
            for raw in f:
                yield place, raw.decode("utf-8", errors="replace")  # a cut line fails later
                place += len(raw)

    def append(self, rec: RunRecord) -> None:
        data = (rec.to_json() + "\n").encode()
        if self.path.exists() and self.path.stat().st_size:
            with open(self.path, "rb") as f:  # a line cut by a killed harness: end it
                f.seek(-1, os.SEEK_END)
                if f.read(1) != b"\n":
                    data = b"\n" + data
        fd = os.open(self.path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
        try:
            os.write(fd, data)
            os.fsync(fd)
        finally:
            os.close(fd)


class SweepLock:
    """An exclusive lock on a results folder while a sweep writes it (``DIR/.lock``).

    The lock is the kernel's (``flock``): it is released when the holder exits, however
    it exits, so a killed sweep never leaves a stale lock.

    Raises
    ------
    UsageError
        On entry, when another process holds the folder (the message names its pid).
    """

    def __init__(self, folder):
        self.path = Path(folder) / ".lock"
        self._fd: int | None = None

    def __enter__(self) -> SweepLock:
        fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = _read_holder(fd)
            os.close(fd)
            raise UsageError(f"{self.path.parent}: another benchmark run (pid {holder}) is "
                             "writing this results folder; wait for it or use another "
                             "--out") from None
        os.ftruncate(fd, 0)
        os.write(fd, json.dumps({"pid": os.getpid()}).encode())
        self._fd = fd
        return self

    def __exit__(self, *exc) -> None:
        if self._fd is not None:
            os.close(self._fd)  # closing releases the flock
            self._fd = None


def _read_holder(fd: int) -> str:
    try:
        os.lseek(fd, 0, os.SEEK_SET)
        return str(json.loads(os.read(fd, 256).decode() or "{}").get("pid", "?"))
    except (OSError, ValueError):
        return "?"
