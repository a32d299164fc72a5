"""The result store, in-process and line by line: what a resume after ``kill -9``, a
report and a replay rest on (``benchmarks/harness/store.py``).

Each test names the behaviour a user depends on; the expected bytes and records are
worked out from the store's documented format (one JSON line per run, run id first,
per-step lists last)."""

from __future__ import annotations

import gc
import gzip
import os
import stat

import pytest

from benchmarks.errors import UsageError
from benchmarks.harness import store as store_module
from benchmarks.harness.records import RunRecord, RunStatus, SchemaError
from benchmarks.harness.store import (
    HEAVY_FIELDS,
    ResultStore,
    SweepLock,
    collector_paused,
    runs_path,
)


def record(run_id: str, index: int = 0, **kw) -> RunRecord:
    kw.setdefault("length_m", 2.5)
    return RunRecord(run_id, "s.yaml", "set", "rrt", index, 1, RunStatus.SOLVED,
                     **{"certified": True, **kw})


def heavy(run_id: str, index: int = 0) -> RunRecord:
    return record(run_id, index, path=[[0.0, 0.0], [1.0, 1.0]],
                  cycle_positions=[[0.0, 0.0], [0.5, 0.5]], cycle_plans=[[[0.0, 0.0]]],
                  subgoals=[[1.0, 1.0]], progress=[{"time REAL": 0.1}],
                  counters={"expanded": 3})


# -- where the runs are ---------------------------------------------------------------------
def test_runs_path_prefers_the_live_store_then_the_shipped_one(tmp_path):
    assert runs_path(tmp_path) is None
    (tmp_path / "runs.jsonl.gz").write_bytes(gzip.compress(b""))
    assert runs_path(tmp_path) == tmp_path / "runs.jsonl.gz"
    (tmp_path / "runs.jsonl").write_text("")
    assert runs_path(str(tmp_path)) == tmp_path / "runs.jsonl"


# -- the line format ------------------------------------------------------------------------
def test_a_stored_line_starts_with_its_run_id():
    line = record("abc-1").to_json()
    assert line.startswith('{"run_id":"abc-1"')
    assert store_module._run_id_of(line) == "abc-1"
    assert store_module._run_id_of('{"run_id":""}') == ""
    assert store_module._run_id_of('{"other":"x","run_id":"abc"}') is None
    assert store_module._run_id_of('{"run_id":"cut-before-its-end') is None
    assert store_module._run_id_of("") is None


def test_a_lite_line_ends_before_the_per_step_lists():
    line = heavy("h").to_json()
    lite = store_module._without_heavy(line)
    assert lite == line[:line.index(',"cycle_positions":')] + "}"
    parsed = RunRecord.from_json(lite)
    assert parsed.run_id == "h" and parsed.counters == {"expanded": 3}
    assert parsed.path == [] and parsed.cycle_positions == []
    # a record of the older field order (path last, after the counters): only path is cut
    old = '{"run_id":"o","cycle_positions":[[0,0]],"counters":{"a":1},"path":[[0,0]]}'
    assert store_module._without_heavy(old) == \
        '{"run_id":"o","cycle_positions":[[0,0]],"counters":{"a":1}}'
    # nothing heavy in it: the line as it is
    bare = '{"run_id":"b","counters":{}}'
    assert store_module._without_heavy(bare) == bare
    assert store_module._without_heavy('{"path":[1]}') == '{"path":[1]}'  # nothing before


def test_the_collector_is_paused_while_reading_and_restored_after():
    assert gc.isenabled()
    with collector_paused():
        assert not gc.isenabled()
    assert gc.isenabled()
    gc.disable()
    try:
        with collector_paused():
            assert not gc.isenabled()
        assert not gc.isenabled()  # it was off before: it stays off
    finally:
        gc.enable()
    with pytest.raises(RuntimeError), collector_paused():
        raise RuntimeError("a read that fails")
    assert gc.isenabled()


# -- appending ------------------------------------------------------------------------------
def test_append_writes_one_line_per_record_and_creates_the_file(tmp_path):
    store = ResultStore(tmp_path / "runs.jsonl")
    assert store.records() == [] and store.done_ids() == set()  # no file yet: no records
    store.append(record("a"))
    store.append(record("b", 1))
    text = store.path.read_text()
    assert text == record("a").to_json() + "\n" + record("b", 1).to_json() + "\n"
    assert stat.S_IMODE(os.stat(store.path).st_mode) == 0o644 & ~_umask()


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def test_append_after_a_cut_line_starts_a_line_of_its_own(tmp_path):
    store = ResultStore(tmp_path / "runs.jsonl")
    store.append(record("a"))
    with open(store.path, "a") as f:
        f.write('{"run_id":"cut","sce')  # a harness killed mid-write
    store.append(record("b", 1))
    lines = store.path.read_text().split("\n")
    assert lines == [record("a").to_json(), '{"run_id":"cut","sce', record("b", 1).to_json(), ""]
    assert [r.run_id for r in store.records()] == ["a", "b"]
    assert store.done_ids() == {"a", "b"}


def test_append_to_a_file_of_only_a_cut_line(tmp_path):
    path = tmp_path / "runs.jsonl"
    path.write_text('{"run_id":"cut"')
    ResultStore(path).append(record("b"))
    assert path.read_text() == '{"run_id":"cut"\n' + record("b").to_json() + "\n"


def test_append_to_an_empty_file_adds_no_blank_line(tmp_path):
    path = tmp_path / "runs.jsonl"
    path.write_text("")
    ResultStore(path).append(record("b"))
    assert path.read_text() == record("b").to_json() + "\n"


# -- reading --------------------------------------------------------------------------------
def test_records_are_read_once_per_run_id_first_stored_wins(tmp_path):
    store = ResultStore(tmp_path / "runs.jsonl")
    store.append(record("a", length_m=1.0))
    store.append(record("b", 1))
    store.append(record("a", length_m=9.0))  # a retried job stored it again
    for lite in (False, True):
        got = store.records(lite=lite)
        assert [(r.run_id, r.length_m) for r in got] == [("a", 1.0), ("b", 2.5)]
    assert store.done_ids() == {"a", "b"}


def test_a_cut_line_followed_by_the_same_run_whole_reads_the_whole_one(tmp_path):
    path = tmp_path / "runs.jsonl"
    whole = heavy("a").to_json()
    path.write_text(whole[:-20] + "\n\n" + whole + "\n")  # cut, a blank line, then whole
    store = ResultStore(path)
    (full,) = store.records()
    assert full.path == [[0.0, 0.0], [1.0, 1.0]]
    (lite,) = store.records(lite=True)
    assert lite.run_id == "a" and lite.path == []
    assert store.done_ids() == {"a"}


def test_a_lite_read_never_takes_the_head_of_a_cut_line_for_a_record(tmp_path):
    path = tmp_path / "runs.jsonl"
    line = heavy("a").to_json()
    # cut inside the per-step lists: the head up to them is a valid lite record
    cut = line[:line.index(',"cycle_positions":') + 25]
    path.write_text(cut + "\n" + record("b").to_json() + "\n")
    store = ResultStore(path)
    assert [r.run_id for r in store.records(lite=True)] == ["b"]
    assert [r.run_id for r in store.records()] == ["b"]
    assert store.done_ids() == {"b"}  # the cut run is run again on resume


def test_a_line_whose_id_is_not_first_is_still_read_and_deduplicated(tmp_path):
    import json

    path = tmp_path / "runs.jsonl"
    fields = json.loads(record("x", length_m=1.0).to_json())
    rid = fields.pop("run_id")
    reordered = json.dumps({**fields, "run_id": rid})  # written by another tool
    path.write_text(reordered + "\n" + record("x", length_m=9.0).to_json() + "\n")
    got = ResultStore(path).records()
    assert [(r.run_id, r.length_m) for r in got] == [("x", 1.0)]
    assert ResultStore(path).done_ids() == {"x"}


def test_a_duplicate_whose_id_is_not_first_is_skipped_and_reading_goes_on(tmp_path):
    import json

    path = tmp_path / "runs.jsonl"
    fields = json.loads(record("x", length_m=9.0).to_json())
    rid = fields.pop("run_id")
    reordered = json.dumps({**fields, "run_id": rid})
    path.write_text(record("x", length_m=1.0).to_json() + "\n" + reordered + "\n"
                    + record("y", 1).to_json() + "\n")
    got = ResultStore(path).records()
    assert [(r.run_id, r.length_m) for r in got] == [("x", 1.0), ("y", 2.5)]
    assert [r.run_id for r in ResultStore(path).iter_records(only={"y"})] == ["y"]


def test_only_reads_the_run_ids_asked(tmp_path):
    store = ResultStore(tmp_path / "runs.jsonl")
    for k, rid in enumerate("abc"):
        store.append(heavy(rid, k))
    assert [r.run_id for r in store.iter_records(only={"c", "a"})] == ["a", "c"]
    assert list(store.iter_records(only=set())) == []


def test_a_lite_read_drops_every_per_step_list_but_keeps_what_whole_asks_for(tmp_path):
    store = ResultStore(tmp_path / "runs.jsonl")
    for k, rid in enumerate("abc"):
        store.append(heavy(rid, k))
    recs = list(store.iter_records(lite=True, whole=lambda r: r.run_id == "b"))
    a, b, c = recs
    for r in (a, c):
        assert all(getattr(r, name) == [] for name in HEAVY_FIELDS)
        assert r.progress == [{"time REAL": 0.1}] and r.counters == {"expanded": 3}
    assert b.path == [[0.0, 0.0], [1.0, 1.0]] and b.subgoals == [[1.0, 1.0]]
    assert b.cycle_plans == [[[0.0, 0.0]]]


def test_places_read_back_the_same_records_plain_and_compressed(tmp_path):
    store = ResultStore(tmp_path / "runs.jsonl")
    for k, rid in enumerate("abcd"):
        store.append(heavy(rid, k))
    located = list(store.locate())
    assert [r.run_id for _, r in located] == list("abcd")
    lines = store.path.read_bytes().splitlines(keepends=True)
    assert [p for p, _ in located] == [sum(map(len, lines[:k])) for k in range(4)]
    places = [located[3][0], located[1][0]]
    assert [r.run_id for r in store.read_at(places)] == ["d", "b"]
    (back,) = store.read_at([located[2][0]])
    assert back.path == [[0.0, 0.0], [1.0, 1.0]]
    (lite,) = store.read_at([located[2][0]], lite=True)
    assert lite.path == [] and lite.counters == {"expanded": 3}
    gz = tmp_path / "shipped" / "runs.jsonl.gz"
    gz.parent.mkdir()
    gz.write_bytes(gzip.compress(store.path.read_bytes()))
    shipped = ResultStore(runs_path(gz.parent))
    assert [p for p, _ in shipped.locate()] == [p for p, _ in located]
    assert [r.run_id for r in shipped.read_at(places)] == ["d", "b"]
    assert [r.run_id for r in shipped.records()] == list("abcd")


def test_a_record_of_another_schema_is_refused_naming_file_and_line(tmp_path):
    path = tmp_path / "runs.jsonl"
    other = record("new").to_json().replace('"schema_version":2', '"schema_version":99')
    assert '"schema_version":99' in other
    path.write_text(record("a").to_json() + "\n" + other + "\n")
    with pytest.raises(SchemaError, match=rf"^{path}: line 2: .*schema"):
        ResultStore(path).records()
    with pytest.raises(SchemaError, match=rf"^{path}: line 2: "):
        ResultStore(path).records(lite=True)
    places = [p for p, _ in ResultStore(tmp_path / "none.jsonl").locate()]
    assert places == []
    with pytest.raises(SchemaError, match=rf"^{path}: a line: "):
        list(ResultStore(path).read_at([len(record("a").to_json()) + 1]))


def test_lines_are_decoded_with_their_byte_offsets(tmp_path):
    path = tmp_path / "runs.jsonl"
    path.write_bytes(b"ab\n\xff\ncd")
    assert list(ResultStore(path)._lines()) == [(0, "ab\n", False), (3, "\ufffd\n", False),
                                                (5, "cd", True)]


# -- one writer -----------------------------------------------------------------------------
def test_a_second_writer_is_refused_naming_the_holder_and_the_lock_frees_on_exit(tmp_path):
    with SweepLock(tmp_path) as lock:
        assert lock.path == tmp_path / ".lock"
        assert (tmp_path / ".lock").read_text() == f'{{"pid": {os.getpid()}}}'
        with pytest.raises(UsageError, match=rf"pid {os.getpid()}\) is writing"):
            SweepLock(tmp_path).__enter__()
    with SweepLock(tmp_path):  # released: the next sweep takes it
        pass
    lock = SweepLock(tmp_path)
    lock.__exit__(None, None, None)  # never entered: nothing to release
    with lock:
        pass
    lock.__exit__(None, None, None)  # released twice: the second is a no-op


def test_the_refusal_names_the_folder_and_the_way_out(tmp_path):
    with SweepLock(tmp_path), pytest.raises(UsageError) as e:
        SweepLock(tmp_path).__enter__()
    assert str(e.value) == (f"{tmp_path}: another benchmark run (pid {os.getpid()}) is "
                            "writing this results folder; wait for it or use another --out")
    assert stat.S_IMODE(os.stat(tmp_path / ".lock").st_mode) == 0o644 & ~_umask()


def test_an_unreadable_holder_is_a_question_mark(tmp_path):
    fd = os.open(tmp_path / "x", os.O_RDWR | os.O_CREAT)
    try:
        os.write(fd, b"not json")
        assert store_module._read_holder(fd) == "?"
        os.ftruncate(fd, 0)
        assert store_module._read_holder(fd) == "?"
        os.lseek(fd, 0, os.SEEK_SET)
        os.write(fd, b'{"pid": 42}')
        assert store_module._read_holder(fd) == "42"
    finally:
        os.close(fd)
    assert store_module._read_holder(10_000) == "?"  # a closed descriptor
