"""A sweep's end: its report is written by a forked child while the tables and logs are
written (``benchmarks.cli.sweep._ReportChild``); the report links the data files that
exist once they are written, a failure to write it is one line with the runs kept, and
a fault in it is not hidden."""

from __future__ import annotations

import os
import signal
import time

import matplotlib.pyplot  # noqa: F401 - loaded before the fork, as in a sweep's runner
import pytest

import benchmarks.report as report_package
from benchmarks.cli.sweep import _ReportChild
from benchmarks.harness.store import ResultStore
from benchmarks.report import render
from benchmarks.report.render import data_files

from support import SCENES, bench, rec, records


def stored_folder(path):
    store = ResultStore(path / "runs.jsonl")
    for r in [rec("potplan", "basic", index=0), rec("rrt", "basic", "timeout", index=0)]:
        store.append(r)
    return path


def test_the_report_lists_the_data_files_once_the_sweep_has_written_them(tmp_path,
                                                                         monkeypatch):
    folder = stored_folder(tmp_path)
    finished = folder / "finish-called"  # made just before finish(): the tables are written
    seen = []

    def listing(folder_, report):  # the forked child's: when it lists the files
        seen.append(finished.exists())
        (folder_ / "listed-after-finish").write_text(str(seen[-1]))
        return data_files(folder_, report)

    monkeypatch.setattr(render, "data_files", listing)
    child = _ReportChild(folder, {})
    time.sleep(3.0)  # long enough to draw the report of two runs: yet it must wait
    (folder / "runs.csv").write_text("run_id\n")  # the parent's tables
    (folder / "ompl").mkdir()
    finished.touch()
    html = child.finish()
    assert (folder / "listed-after-finish").read_text() == "True"
    text = html.read_text()
    assert html == folder / "report.html" and (folder / "report.md").exists()
    assert "href='runs.csv'" in text and "href='ompl/'" in text
    assert "href='runs.parquet'" not in text  # not written: not linked
    with pytest.raises(ChildProcessError):  # the child was reaped
        os.waitpid(-1, os.WNOHANG)


def test_a_fault_in_the_report_reaches_the_sweep_with_its_traceback(tmp_path, monkeypatch):
    def broken(*args, **kwargs):
        raise ValueError("a bug in the report")

    monkeypatch.setattr(report_package, "write_report", broken)  # the forked child's
    child = _ReportChild(stored_folder(tmp_path), {})
    with pytest.raises(RuntimeError, match="ValueError: a bug in the report"):
        child.finish()


def test_a_stopped_report_writes_nothing_and_leaves_no_process(tmp_path):
    child = _ReportChild(stored_folder(tmp_path), {})
    child.stop()
    assert not (tmp_path / "report.html").exists()
    with pytest.raises(ChildProcessError):
        os.waitpid(-1, os.WNOHANG)


def test_a_report_that_cannot_be_written_is_one_line_and_keeps_the_runs(tmp_path):
    out = tmp_path / "out"
    (out / "report.html").mkdir(parents=True)  # where the report must go: a folder
    res = bench("run", str(SCENES / "basic" / "wall.yaml"), "--planners", "rrtconnect",
                "--out", str(out), "-q")
    assert res.returncode == 1, res.stderr
    (line,) = res.stderr.strip().splitlines()
    assert "cannot write the sweep's tables and report" in line and "Traceback" not in line
    assert len(records(out)) == 1 and (out / "runs.csv").exists()


def test_a_report_process_killed_without_a_word_is_not_taken_for_a_report(tmp_path,
                                                                          monkeypatch):
    def killed(*args, **kwargs):
        os.kill(os.getpid(), signal.SIGKILL)

    monkeypatch.setattr(report_package, "write_report", killed)
    child = _ReportChild(stored_folder(tmp_path), {})
    with pytest.raises(RuntimeError, match="wrote no report"):
        child.finish()
