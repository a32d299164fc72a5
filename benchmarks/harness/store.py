"""The result store of a sweep folder: append-only ``runs.jsonl``, one writer at a time.

Each finished run is appended as one JSON line, written with a single ``write`` on an
``O_APPEND`` descriptor and fsynced, so an interrupted sweep loses at most the runs in
flight.  A write that fails (a full disk, an I/O error) is taken back (the file is cut
to where it was) and ends the sweep with :class:`StoreError`: every record before it
stays whole and readable, and resuming runs exactly what is missing.

Reading treats the file as untrusted (results folders travel): it keeps one record per
run id (the first whole one stored), and a line that is not a record of this schema is
skipped and *said*: :attr:`ResultStore.unused` lists each line not used with its reason
(:class:`Unused`: a field of the wrong type or size,
:mod:`benchmarks.harness.validation`; a line that is not JSON; a run id stored before; a
line over the size limit; the last line cut, as by a writer still appending or killed
while writing, which resuming also ignores).

:class:`SweepLock` makes one ``benchmark run`` process the only writer of a folder: a
second one is told which process holds it and stops.
"""

from __future__ import annotations

import contextlib
import fcntl
import gc
import json
import os
from dataclasses import dataclass
from pathlib import Path

from ..errors import SweepInterrupted, UsageError
from .records import RunRecord, SchemaError, UnknownFieldsError
from .validation import MAX_LINE_BYTES, RecordFault

#: a record's per-step lists, which only drawings and replays use (a lite read drops them)
HEAVY_FIELDS = ("path", "cycle_positions", "cycle_plans", "subgoals", "agent_positions")
_RUN_ID = '{"run_id":"'


class StoreError(SweepInterrupted):
    """A record could not be stored (the disk is full, an I/O error): the sweep ends
    (exit 1); what was stored before is whole, and rerunning the command resumes."""


@dataclass(frozen=True)
class Unused:
    """A stored line a read did not use: its line number, the run id it names (if any),
    the field at fault (if one) and why."""

    line: int
    run_id: str
    field: str
    reason: str
    kind: str  # "invalid", "duplicate", "cut" (the last line, being written or cut)

    def __str__(self) -> str:
        where = f"line {self.line}" + (f": {self.field}" if self.field else "")
        return f"{where}: {self.reason}"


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
        #: what the last read did not use (see :meth:`locate`)
        self.unused: list[Unused] = []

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
        What lets a sweep's end group 100,000 runs by scene holding only their places.

        After the iteration, :attr:`unused` lists every line it did not use and why
        (lines of run ids outside ``only`` are not listed: they were not asked for)."""
        seen: dict[str, int] = {}
        unused: list[Unused] = []
        self.unused = unused
        for n, (place, line, last) in enumerate(self._lines(), 1):
            if line is None:
                unused.append(Unused(n, "", "", f"longer than {MAX_LINE_BYTES:,} bytes: not "
                                                "read", "invalid"))
                continue
            if not line.strip():
                continue
            rid = _run_id_of(line)
            if rid is not None and only is not None and rid not in only:
                continue
            if rid is not None and rid in seen:
                unused.append(_duplicate(n, rid, seen[rid]))
                continue
            rec = self._record(n, line, last, lite, unused)
            if rec is None:
                continue
            if rec.run_id in seen or (only is not None and rec.run_id not in only):
                if rec.run_id in seen:
                    unused.append(_duplicate(n, rec.run_id, seen[rec.run_id]))
                continue
            if lite and whole is not None and whole(rec):
                try:
                    rec = RunRecord.from_json(line)
                except RecordFault as e:  # a fault in its per-step lists
                    unused.append(Unused(n, rec.run_id, e.field, e.problem, "invalid"))
                    continue
                except (ValueError, RecursionError):
                    unused.append(_not_json(n, line))
                    continue
            seen[rec.run_id] = n
            yield place, rec

    def _record(self, n: int, line: str, last: bool, lite: bool, unused: list):
        """The record of stored line ``n``, or None (then ``unused`` says why)."""
        if lite and not line.rstrip().endswith("}"):
            unused.append(_cut(n, line) if last else _not_json(n, line))
            return None  # a lite read must not take a cut line's head for whole
        try:
            return self._parse(line, lite, n)
        except (UnknownFieldsError, RecordFault) as e:
            reason = e.problem if isinstance(e, RecordFault) else str(e)
            unused.append(Unused(n, e.run_id or _run_id_of(line) or "", e.field, reason,
                                 "invalid"))
        except (ValueError, TypeError, KeyError, RecursionError):
            unused.append(_cut(n, line) if last else _not_json(n, line))
        return None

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
            if isinstance(e, UnknownFieldsError):
                raise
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
        """(byte offset, text, whether it is the file's last line and ends without a
        line end) of each line; the text is None for a line over
        :data:`~benchmarks.harness.validation.MAX_LINE_BYTES` (skipped unread).

        Raises
        ------
        UsageError
            For a store that is not a regular file (a device or pipe may never end)."""
        if not self.path.exists():
            return
        if not self.path.is_file():
            raise UsageError(f"{self.path}: not a regular file")
        with self._open() as f:
            place = 0
            while True:
                raw = f.readline(MAX_LINE_BYTES + 1)
                if not raw:
                    return
                size = len(raw)
                if size > MAX_LINE_BYTES and not raw.endswith(b"\n"):
                    while raw and not raw.endswith(b"\n"):  # the rest of the long line
                        raw = f.readline(1 << 20)
                        size += len(raw)
                    yield place, None, False
                else:  # a cut line fails later
                    cut = not raw.endswith(b"\n")
                    yield place, raw.decode("utf-8", errors="replace"), cut
                    if cut:  # the end as it was: a writer still appending may finish this
                        return  # line while we read, and its rest is no line of its own
                place += size

    def append(self, rec: RunRecord) -> None:
        """Store one record as one line, fsynced.

        Raises
        ------
        StoreError
            When the line cannot be written whole (``ENOSPC``, ``EIO``, ...): the file is
            cut back to where it was, so no partial line stays behind.
        """
        data = (rec.to_json() + "\n").encode()
        try:
            fd = os.open(self.path, os.O_RDWR | os.O_APPEND | os.O_CREAT | os.O_NOFOLLOW, 0o644)
        except OSError as e:
            raise StoreError(f"{self.path}: cannot open it to store run {rec.run_id} "
                             f"({e.strerror})") from None
        try:
            end = os.lseek(fd, 0, os.SEEK_END)
            if end and os.pread(fd, 1, end - 1) != b"\n":  # a line cut by a killed harness
                data = b"\n" + data
            try:
                _write_all(fd, data)
                os.fsync(fd)
            except OSError as e:
                with contextlib.suppress(OSError):
                    os.ftruncate(fd, end)  # take the partial line back
                raise StoreError(f"{self.path}: cannot store run {rec.run_id} ({e.strerror}); "
                                 "every record before it is kept: free the space or fix the "
                                 "disk, then run the same command again to resume") from None
        finally:
            os.close(fd)


def _write_all(fd: int, data: bytes) -> None:
    """Write ``data`` whole (a full disk may take part of it first, then refuse)."""
    view = memoryview(data)
    while view:
        n = os.write(fd, view)
        view = view[n:]


def _duplicate(n: int, run_id: str, first: int) -> Unused:
    return Unused(n, run_id, "", f"run {run_id} was stored before (line {first}): the first "
                  "is used", "duplicate")


def _cut(n: int, line: str) -> Unused:
    return Unused(n, _run_id_of(line) or "", "", "the last line is cut (a record being "
                  "written, or its writer was killed): not read", "cut")


def _not_json(n: int, line: str) -> Unused:
    return Unused(n, _run_id_of(line) or "", "", "not a whole JSON record (cut by a crash, "
                  "or not written by the suite)", "invalid")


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
        try:
            fd = os.open(self.path, os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW, 0o644)
        except OSError as e:  # ELOOP: a link planted as the lock would be truncated
            raise UsageError(f"{self.path}: cannot take the folder's lock ({e.strerror})"
                             ) from None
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
