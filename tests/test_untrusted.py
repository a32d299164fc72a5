"""Results folders from someone else (issue 29): no code named by a folder runs unless the
user names it, no stored record is dropped without a word, a full or failing disk loses
nothing already stored, and the HTML report stays inert for hostile text."""

from __future__ import annotations

import json
import math
import os
import shutil
import subprocess
import sys
from html.parser import HTMLParser
from pathlib import Path

import pytest

from benchmarks.harness.records import RunRecord, RunStatus
from benchmarks.harness.store import ResultStore
from benchmarks.harness.validation import MAX_TEXT, RecordFault

from support import REPO, SCENES, bench, cli_env, rec, records

PLUGIN = REPO / "examples" / "my_planners.py"


@pytest.fixture(scope="module")
def sweep(tmp_path_factory):
    """A small sweep with a plugin's planner: RRT-Connect and the example plugin's
    straight-rrt on the basic set (14 runs)."""
    out = tmp_path_factory.mktemp("untrusted") / "sweep"
    res = bench("run", "basic", "--planners", "rrtconnect,straight-rrt", "--plugin", PLUGIN,
                "--out", out, "-q")
    assert res.returncode == 0, res.stderr
    return out


def copy_of(folder: Path, tmp_path: Path) -> Path:
    out = tmp_path / "copy"
    shutil.copytree(folder, out)
    return out


def run_id_of(folder: Path, planner: str) -> str:
    return next(r["run_id"] for r in records(folder) if r["planner"] == planner)


def one_line(res) -> str:
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in res.stderr, res.stderr
    return lines[0]


# -- no code runs without being asked ------------------------------------------------------
def test_meta_records_each_plugins_sha256_beside_its_path(sweep):
    import hashlib

    (plugin,) = json.loads((sweep / "meta.json").read_text())["plugins"]
    assert plugin == {"path": str(PLUGIN),
                      "sha256": hashlib.sha256(PLUGIN.read_bytes()).hexdigest()}


def hostile_copy(sweep: Path, tmp_path: Path, plugins) -> tuple[Path, Path, Path]:
    """(a copy of ``sweep`` whose meta.json names ``plugins(evil)``, the evil plugin, the
    marker file it writes when imported)."""
    folder = copy_of(sweep, tmp_path)
    marker = tmp_path / "marker"
    evil = tmp_path / "evil.py"
    evil.write_text(f"open({str(marker)!r}, 'w').write('ran')\n")
    meta = json.loads((folder / "meta.json").read_text())
    meta["plugins"] = plugins(evil)
    (folder / "meta.json").write_text(json.dumps(meta))
    return folder, evil, marker


def test_a_hostile_meta_json_cannot_make_replay_import_anything(sweep, tmp_path):
    folder, evil, marker = hostile_copy(
        sweep, tmp_path, lambda evil: [str(evil), {"path": str(evil), "sha256": "0" * 64}])
    builtin = bench("replay", run_id_of(folder, "rrtconnect"), "--out", folder)
    assert builtin.returncode == 0, builtin.stdout + builtin.stderr  # replayed, nothing loaded
    plugin_run = bench("replay", run_id_of(folder, "straight-rrt"), "--out", folder)
    assert plugin_run.returncode == 2
    line = one_line(plugin_run)
    assert "planner 'straight-rrt' is not registered here" in line
    assert str(evil) in line and "--plugin FILE" in line  # says what the sweep used
    assert not marker.exists()


def test_replay_loads_a_plugin_given_only_if_its_content_is_the_recorded_one(sweep, tmp_path):
    rid = run_id_of(sweep, "straight-rrt")
    same = bench("replay", rid, "--out", sweep, "--plugin", PLUGIN)
    assert same.returncode == 0 and "reproduced" in same.stdout, same.stdout + same.stderr
    marker = tmp_path / "marker"
    changed = tmp_path / "my_planners.py"
    changed.write_text(PLUGIN.read_text() + f"\nopen({str(marker)!r}, 'w').write('ran')\n")
    refused = bench("replay", rid, "--out", sweep, "--plugin", changed)
    assert refused.returncode == 2
    line = one_line(refused)
    assert f"--plugin {changed}" in line and "sha256" in line and "--plugin-changed-ok" in line
    assert not marker.exists()
    allowed = bench("replay", rid, "--out", sweep, "--plugin", changed, "--plugin-changed-ok")
    assert allowed.returncode == 0, allowed.stderr
    assert marker.exists()  # the user asked for it


def test_resuming_with_a_plugin_of_other_content_is_refused(sweep, tmp_path):
    folder = copy_of(sweep, tmp_path)
    changed = tmp_path / "my_planners.py"
    changed.write_text(PLUGIN.read_text() + "\n# the same planners, other code\n")
    args = ["run", "basic", "--planners", "rrtconnect,straight-rrt", "--out", folder, "-q"]
    refused = bench(*args, "--plugin", changed)
    assert refused.returncode == 2 and "--plugin-changed-ok" in one_line(refused)
    assert len(records(folder)) == 14  # nothing ran
    ok = bench(*args, "--plugin", PLUGIN)
    assert ok.returncode == 0, ok.stderr  # the recorded content: resumes (nothing missing)
    assert len(records(folder)) == 14


def test_the_report_imports_no_plugin_of_the_folder(sweep, tmp_path):
    folder, evil, marker = hostile_copy(sweep, tmp_path,
                                        lambda evil: [{"path": str(evil), "sha256": "0" * 64}])
    res = bench("report", folder, "--no-thumbnails")
    assert res.returncode == 0, res.stderr
    assert not marker.exists()
    assert f"{evil} (sha256 000000000000)" in (folder / "report.md").read_text()


@pytest.mark.parametrize("meta, field", [
    ("{not json", "not JSON"),
    ('["a list"]', "expected a JSON object"),
    ('{"planners": "rrt"}', "planners: expected a list of planner names"),
    ('{"plugins": [{"path": 3}]}', "plugins: expected a list of {path, sha256} objects"),
    ('{"seed": "one"}', "seed: expected a whole number"),
])
def test_a_broken_meta_json_is_one_line_naming_file_and_field(sweep, tmp_path, meta, field):
    folder = copy_of(sweep, tmp_path)
    (folder / "meta.json").write_text(meta)
    for command in (["report", folder], ["replay", run_id_of(folder, "rrtconnect"),
                                         "--out", folder]):
        res = bench(*command)
        assert res.returncode == 2, (command, res.stderr)
        assert f"{folder / 'meta.json'}: {field}" in one_line(res)


# -- the store's reader validates each record ----------------------------------------------
def good() -> dict:
    return json.loads(RunRecord("r", "s.yaml", "basic", "rrt", 0, 1, RunStatus.SOLVED,
                                certified=True, length_m=2.5, path=[[0.0, 0.0], [1.0, 2.0]],
                                tags=["planner"], config={"range": 0.5},
                                counters={"states": 3}).to_json())


@pytest.mark.parametrize("field, value, says", [
    ("length_m", "not a number", "length_m: expected a number, got 'not a number'"),
    ("length_m", True, "length_m: expected a number, got True"),
    ("time_s", math.inf, "time_s: must be finite, got inf"),
    ("clearance_min_m", -math.inf, "clearance_min_m: must be finite, got -inf"),
    ("index", 1.5, "index: expected a whole number, got 1.5"),
    ("index", 2**70, "index: outside 64 bits"),
    ("planner", 7, "planner: expected a string, got 7"),
    ("message", "x" * (MAX_TEXT + 1), "message: 1,048,577 characters, over the limit"),
    ("certified", "yes", "certified: expected true or false, got 'yes'"),
    ("status", "won", "status: not a status"),
    ("tags", "planner", "tags: expected a list, got 'planner'"),
    ("tags", ["ok", 3], "tags[1]: expected a string, got 3"),
    ("path", [[0.0, 0.0], [1.0, "x"]], "path[1]: expected a number, got 'x'"),
    ("path", [[0.0, 0.0], [math.nan, 1.0]], "path[1]: must be finite"),
    ("path", [[0.0, 0.0], 5], "path[1]: expected a point"),
    ("counters", {"states": "3"}, "counters.states: expected a number, got '3'"),
    ("config", {"a": {"b": {"c": {"d": [1]}}}}, "config.a.b.c.d: not a config value"),
    ("config", [], "config: expected an object, got []"),
])
def test_a_field_of_the_wrong_type_or_size_is_named(field, value, says):
    d = good()
    d[field] = value
    with pytest.raises(RecordFault) as e:
        RunRecord.from_json(json.dumps(d))
    assert str(e.value).startswith(says), str(e.value)
    assert e.value.field == says.split(":")[0]


def test_not_measured_and_unbounded_values_stay_valid():
    d = good()
    d.update(time_s=math.nan, clearance_min_m=math.inf, reference_length_m=math.inf,
             length_m=3)  # an int where a float is declared
    r = RunRecord.from_json(json.dumps(d))
    assert math.isnan(r.time_s) and r.clearance_min_m == math.inf and r.length_m == 3


def test_a_solved_run_that_is_not_certified_is_not_a_record():
    d = good()
    d["certified"] = False
    with pytest.raises(RecordFault, match="^certified: a solved run must be certified"):
        RunRecord.from_json(json.dumps(d))


def test_the_store_skips_each_bad_line_and_says_which_and_why(tmp_path):
    path = tmp_path / "runs.jsonl"
    bad_type = {**good(), "run_id": "bad-type", "length_m": "not a number"}
    unknown = {**good(), "run_id": "unknown", "surprise": 1}
    lines = [json.dumps({**good(), "run_id": "a"}), json.dumps(bad_type), "{not json",
             "[" * 100_000, json.dumps(unknown), json.dumps({**good(), "run_id": "a"}),
             json.dumps({**good(), "run_id": "b"}),
             json.dumps({**good(), "run_id": "c"}, separators=(",", ":"))[:50]]
    path.write_text("\n".join(lines))  # the last line cut, as by a writer still appending
    store = ResultStore(path)
    for lite in (False, True):
        assert [r.run_id for r in store.records(lite=lite)] == ["a", "b"]
        said = [(u.line, u.run_id, u.field, u.kind) for u in store.unused]
        assert said == [(2, "bad-type", "length_m", "invalid"), (3, "", "", "invalid"),
                        (4, "", "", "invalid"), (5, "unknown", "surprise", "invalid"),
                        (6, "a", "", "duplicate"), (8, "c", "", "cut")], lite
    assert "expected a number, got 'not a number'" in str(store.unused[0])
    assert store.done_ids() == {"a", "b"}  # resuming runs "bad-type", "unknown" and "c" again


def test_a_line_over_the_size_limit_is_skipped_unread(tmp_path, monkeypatch):
    from benchmarks.harness import store as store_module

    monkeypatch.setattr(store_module, "MAX_LINE_BYTES", 4096)
    path = tmp_path / "runs.jsonl"
    huge = {**good(), "run_id": "huge", "path": [[0.0, 0.0]] * 2000}
    path.write_text("\n".join([json.dumps(huge), json.dumps(good())]) + "\n")
    store = ResultStore(path)
    assert [r.run_id for r in store.records()] == ["r"]
    (u,) = store.unused
    assert u.line == 1 and "longer than 4,096 bytes" in u.reason


def report_folder(tmp_path: Path, extra: list[str]) -> Path:
    """A results folder of 34 runs of the sweep its meta.json describes, plus the lines
    ``extra`` appended after them."""
    out = tmp_path / "r"
    out.mkdir()
    store = ResultStore(out / "runs.jsonl")
    for i in range(17):
        store.append(rec("rrtconnect", "basic", index=i))
        store.append(rec("potplan", "basic", "solved" if i % 2 else "failed", index=i))
    wall = str(SCENES / "basic" / "wall.yaml")
    (out / "meta.json").write_text(json.dumps({"planners": ["rrtconnect", "potplan"],
                                               "scene_ids": [wall], "seed": 1}))
    with open(out / "runs.jsonl", "a") as f:
        f.write("".join(line + "\n" for line in extra))
    return out


def test_the_report_names_every_record_it_did_not_use(tmp_path):
    ghost = json.loads(rec("ghost", "basic", index=0).to_json())
    broken = json.loads(rec("rrtconnect", "basic", index=40).to_json())
    broken["length_m"] = "not a number"
    out = report_folder(tmp_path, [json.dumps(ghost), json.dumps(broken)])
    res = bench("report", out, "--no-thumbnails")
    assert res.returncode == 0, res.stderr
    err = res.stderr.strip().splitlines()
    assert f"{out / 'runs.jsonl'}: line 36: length_m: expected a number, got 'not a number' " \
           "(skipped)" in err
    assert any("1 record(s) not of this sweep" in line for line in err)
    md = (out / "report.md").read_text()
    assert "34 runs of 2 planners" in md
    assert "holds 2 stored record(s) this report does not use" in md
    assert "| stored records not used | 2: 1 not a valid record, 1 not of this sweep" in md
    assert "| 36 | rrtconnect-basic-40-0.01-solved | length_m | expected a number" in md
    assert "| planner ghost: not among the sweep's planners | 1 |" in md


def test_the_report_of_a_store_being_appended_reads_the_whole_records(tmp_path):
    cut = rec("rrtconnect", "basic", index=50).to_json()[:-40]
    out = report_folder(tmp_path, [])
    with open(out / "runs.jsonl", "a") as f:
        f.write(cut)  # no line end: the writer is still writing it
    res = bench("report", out, "--no-thumbnails")
    assert res.returncode == 0, res.stderr
    assert "line 35: the last line is cut" in res.stderr
    md = (out / "report.md").read_text()
    assert "34 runs of 2 planners" in md and "1 the last line cut" in md


def test_a_report_read_while_a_sweep_appends_sees_only_whole_records(tmp_path):
    """A writer appending records as fast as it can while ``benchmark report`` reads."""
    out = report_folder(tmp_path, [])
    writer = subprocess.Popen([sys.executable, "-c", APPENDER, str(out / "runs.jsonl")],
                              cwd=REPO, env=cli_env())
    try:
        res = bench("report", out, "--no-thumbnails")
    finally:
        writer.kill()
        writer.wait()
    assert res.returncode == 0, res.stderr
    skipped = [line for line in res.stderr.splitlines() if "(skipped)" in line]
    assert all("the last line is cut" in line for line in skipped), skipped
    total = len(ResultStore(out / "runs.jsonl").records(lite=True))
    md = (out / "report.md").read_text()
    shown = int(md.split(" runs of ")[0].rsplit("\n", 1)[-1])
    assert 34 <= shown <= total


def test_a_line_finished_while_it_is_read_is_not_read_as_two(tmp_path, monkeypatch):
    """The reader meets the head of a record at the end of the file; the writer then
    finishes it: the reader stops at the cut line (its rest is no line of its own)."""
    import io

    first = json.dumps({**good(), "run_id": "a"}, separators=(",", ":")) + "\n"
    late = json.dumps({**good(), "run_id": "late"}, separators=(",", ":")) + "\n"

    class Growing(io.BytesIO):
        chunks = [first.encode(), late[:30].encode(), late[30:].encode()]

        def readline(self, size=-1):
            return self.chunks.pop(0) if self.chunks else b""

    (tmp_path / "runs.jsonl").write_text(first + late)
    monkeypatch.setattr(ResultStore, "_open", lambda self: Growing())
    store = ResultStore(tmp_path / "runs.jsonl")
    assert [r.run_id for r in store.records()] == ["a"]
    assert [(u.line, u.kind) for u in store.unused] == [(2, "cut")]


APPENDER = """
import sys
from benchmarks.harness.store import ResultStore
sys.path.insert(0, "tests")
from support import rec
store = ResultStore(sys.argv[1])
for i in range(100, 100000):
    store.append(rec("rrtconnect", "basic", index=i))
"""


# -- faults at the store's edges -----------------------------------------------------------
#: ``benchmark ARGS`` with the store's appends failing after K whole ones: ENOSPC (the
#: disk takes half of the next record, then refuses) or EIO (the fsync fails)
FAULTY_DISK = """
import errno, os, sys
mode, after = sys.argv[1], int(sys.argv[2])
real_write, real_fsync = os.write, os.fsync
seen = {"writes": 0}

def is_store(fd):
    try:
        return os.readlink(f"/proc/self/fd/{fd}").endswith("runs.jsonl")
    except OSError:
        return False

def write(fd, data):
    if is_store(fd):
        seen["writes"] += 1
        if mode == "ENOSPC" and seen["writes"] == after + 1:
            return real_write(fd, bytes(data[: len(data) // 2]))
        if mode == "ENOSPC" and seen["writes"] > after + 1:
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
    return real_write(fd, data)

def fsync(fd):
    if mode == "EIO" and is_store(fd) and seen["writes"] > after:
        raise OSError(errno.EIO, os.strerror(errno.EIO))
    return real_fsync(fd)

os.write, os.fsync = write, fsync
from benchmarks.cli.main import main
sys.exit(main(sys.argv[3:]))
"""


@pytest.mark.parametrize("mode, says", [("ENOSPC", "No space left on device"),
                                        ("EIO", "Input/output error")])
def test_a_failing_disk_ends_the_sweep_keeping_every_record_and_resume_finishes(
        tmp_path, mode, says):
    out = tmp_path / "r"
    args = ["run", "basic", "--planners", "rrtconnect", "--out", str(out), "-q", "--jobs", "1"]
    res = subprocess.run([sys.executable, "-c", FAULTY_DISK, mode, "3", *args], cwd=REPO,
                         env=cli_env(), capture_output=True, text=True, timeout=600)
    assert res.returncode == 1, res.stderr
    line = one_line(res)
    assert line.startswith("benchmark run: ") and says in line
    assert "every record before it is kept" in line
    text = (out / "runs.jsonl").read_text()
    assert text.endswith("\n") and len(text.splitlines()) == 3  # no partial line left
    stored = ResultStore(out / "runs.jsonl")
    assert len(stored.records()) == 3 and stored.unused == []
    again = bench(*[a for a in args if a != "-q"])  # space freed: the same command
    assert again.returncode == 0, again.stderr
    assert "resuming: 3 of 7 runs already" in again.stdout
    assert len(stored.records()) == 7 and stored.unused == []  # each run once


def test_a_read_only_results_folder_is_refused_before_any_run(tmp_path):
    """A read-only mount (EROFS injected at ``open``: root ignores permission bits)."""
    out = tmp_path / "ro"
    out.mkdir()
    code = (READ_ONLY + "from benchmarks.cli.main import main\n"
            "sys.exit(main(sys.argv[2:]))\n")
    res = subprocess.run([sys.executable, "-c", code, str(out), "run", "basic", "--planners",
                          "rrtconnect", "--out", str(out)], cwd=REPO, env=cli_env(),
                         capture_output=True, text=True, timeout=300)
    assert res.returncode == 2, res.stderr
    line = one_line(res)
    assert f"--out {out}: the results folder is not writable (Read-only file system)" in line
    assert "nothing was run" in line and res.stdout == ""
    assert list(out.iterdir()) == []


READ_ONLY = """
import errno, os, sys
folder = os.path.realpath(sys.argv[1])
real_open = os.open

def refusing_open(path, flags, *args, **kw):
    writes = flags & (os.O_WRONLY | os.O_RDWR | os.O_CREAT)
    if writes and os.path.realpath(os.path.dirname(os.fspath(path))) == folder:
        raise OSError(errno.EROFS, os.strerror(errno.EROFS), os.fspath(path))
    return real_open(path, flags, *args, **kw)

os.open = refusing_open
"""


# -- the HTML report stays inert -----------------------------------------------------------
PAYLOADS = ["<script>document.title='PWNED'</script>",
            "<img src=x onerror=\"document.title='PWNED'\">",
            "' onmouseover='document.title=1' x='", "\" autofocus onfocus=\"alert(1)",
            "$\\frac{x$", "javascript:alert(1)", "<a href='https://example.com/x'>link</a>"]


def hostile_folder(tmp_path: Path) -> Path:
    out = tmp_path / "hostile"
    out.mkdir()
    store = ResultStore(out / "runs.jsonl")
    names = [f"p{k}{p}" for k, p in enumerate(PAYLOADS)]
    for i in range(4):
        for k, name in enumerate(names):
            r = rec(name, PAYLOADS[k % len(PAYLOADS)], "solved" if (i + k) % 2 else "failed",
                    message=PAYLOADS[(k + 1) % len(PAYLOADS)], code=PAYLOADS[k], index=i)
            r.tags = ["paper", PAYLOADS[(k + 2) % len(PAYLOADS)]]
            r.scene_tags = [PAYLOADS[(k + 3) % len(PAYLOADS)]]
            r.config = {"x": PAYLOADS[(k + 4) % len(PAYLOADS)]}
            r.host = PAYLOADS[(k + 5) % len(PAYLOADS)]
            r.scene = f"{SCENES}/basic/wall.yaml#{PAYLOADS[k]}"
            store.append(r)
    (out / "meta.json").write_text(json.dumps({
        "planners": names, "command": PAYLOADS[0], "machine": {"hostname": PAYLOADS[1]},
        "plugins": [{"path": PAYLOADS[2], "sha256": PAYLOADS[3]}], "seed": 1,
        "versions": {"potplan": PAYLOADS[4]}}))
    with open(out / "runs.jsonl", "a") as f:  # a skipped line, its reason shown
        f.write(json.dumps({**json.loads(rec("x", "basic").to_json()),
                            "run_id": PAYLOADS[0], "length_m": PAYLOADS[1]}) + "\n")
    return out


class Elements(HTMLParser):
    def __init__(self):
        super().__init__()
        self.found = []

    def handle_starttag(self, tag, attrs):
        self.found.append((tag, dict(attrs)))


@pytest.fixture(scope="module")
def hostile_report(tmp_path_factory):
    out = hostile_folder(tmp_path_factory.mktemp("hostile"))
    res = bench("report", out)
    assert res.returncode == 0, res.stderr
    return out


def test_every_hostile_string_is_escaped_and_nothing_external_is_loaded(hostile_report):
    html = (hostile_report / "report.html").read_text()
    parser = Elements()
    parser.feed(html)
    tags = {t for t, _ in parser.found}
    assert not tags & {"script", "iframe", "object", "embed", "base", "link", "form"}, tags
    for tag, attrs in parser.found:
        assert not any(a.startswith("on") or a == "autofocus" for a in attrs), (tag, attrs)
        if tag == "img":
            assert attrs["src"].startswith("data:image/"), attrs
        if tag == "a":
            href = attrs["href"]  # a heading, or a data file beside the report
            assert href.startswith("#") or (":" not in href.split("/")[0]
                                            and not href.startswith("//")), href
    assert "url(" not in html and "@import" not in html
    assert "&lt;script&gt;document.title=" in html  # shown, as text
    assert "Content-Security-Policy" in html
    md = (hostile_report / "report.md").read_text()
    assert "<script" not in md and "<img" not in md and "&lt;script>" in md


def test_the_hostile_report_runs_nothing_in_a_browser(hostile_report):
    from test_browser import _chromium

    if _chromium() is None:
        pytest.fail("no Chromium on PATH (Debian: apt-get install chromium); .ci/run "
                    "installs it")
    sync_api = pytest.importorskip("playwright.sync_api", reason="in the [test] extra")
    page_url = (hostile_report / "report.html").as_uri()
    with sync_api.sync_playwright() as p:
        browser = p.chromium.launch(executable_path=_chromium(),
                                    args=["--no-sandbox", "--disable-gpu"])
        page = browser.new_page()
        requests, dialogs = [], []
        page.on("request", lambda r: requests.append(r.url))
        page.on("dialog", lambda d: (dialogs.append(d.message), d.dismiss()))
        page.goto(page_url, wait_until="load")
        page.mouse.move(300, 300)
        page.keyboard.press("Tab")
        title = page.title()
        browser.close()
    assert title == "potplan benchmark report" and dialogs == []
    assert all(u == page_url or u.startswith("data:") for u in requests), requests
    assert os.path.getsize(hostile_report / "report.html") > 0


# -- links and devices planted in a folder -------------------------------------------------
def test_outputs_replace_links_planted_in_the_folder_and_never_write_through_them(
        tmp_path):
    out = report_folder(tmp_path, [])
    target = tmp_path / "bashrc"
    target.write_text("precious\n")
    for name in ("report.html", "report.md"):
        (out / name).symlink_to(target)
    res = bench("report", out, "--no-thumbnails")
    assert res.returncode == 0, res.stderr
    assert target.read_text() == "precious\n"
    assert not (out / "report.html").is_symlink() and "<html" in (out / "report.html").read_text()


def test_the_logs_folder_is_replaced_as_a_set_never_through_a_planted_link(tmp_path):
    # write_folder (a sweep's OMPL logs): the new set replaces the old, a link planted in
    # the folder's place is replaced (its target untouched), and a failure while writing
    # leaves the old folder whole, with nothing of the new one left behind
    from benchmarks.harness.folder import write_folder

    victim = tmp_path / "home"
    victim.mkdir()
    (victim / "keep.txt").write_text("precious\n")
    logs = tmp_path / "out" / "ompl"
    logs.parent.mkdir()
    logs.symlink_to(victim)
    paths = write_folder(logs, [("a.log", "A\n"), ("b.log", "B\n")])
    assert paths == [logs / "a.log", logs / "b.log"]
    assert not logs.is_symlink() and sorted(p.name for p in logs.iterdir()) == ["a.log", "b.log"]
    assert (victim / "keep.txt").read_text() == "precious\n" and len(list(victim.iterdir())) == 1
    write_folder(logs, [("c.log", "C\n")])
    assert [p.name for p in logs.iterdir()] == ["c.log"]  # the old set is gone

    def failing():
        yield "d.log", "D\n"
        raise OSError(28, "No space left on device")

    with pytest.raises(OSError):
        write_folder(logs, failing())
    assert [p.name for p in logs.iterdir()] == ["c.log"] and (logs / "c.log").read_text() == "C\n"
    assert sorted(p.name for p in logs.parent.iterdir()) == ["ompl"]  # nothing left behind


@pytest.mark.parametrize("planted, says", [(".lock", "cannot take the folder's lock"),
                                           ("runs.jsonl", "a symbolic link")])
def test_a_sweep_refuses_a_lock_or_store_that_is_a_link(tmp_path, planted, says):
    out = tmp_path / "r"
    out.mkdir()
    target = tmp_path / "bashrc"
    target.write_text("precious\n")
    (out / planted).symlink_to(target)
    res = bench("run", "scenes/basic/open.yaml", "--planners", "rrtconnect", "--out", out)
    assert res.returncode == 2 and says in one_line(res)
    assert target.read_text() == "precious\n"
    assert not (out / "runs.csv").exists()  # nothing ran


def test_a_device_named_as_a_folder_file_or_scene_is_refused_unread(tmp_path):
    from benchmarks.errors import SceneError, UsageError
    from benchmarks.harness.folder import read_meta
    from benchmarks.world.limits import DEFAULT_LIMITS, read_text_limited

    with pytest.raises(SceneError, match="/dev/zero: not a regular file"):
        read_text_limited(Path("/dev/zero"), DEFAULT_LIMITS)
    (tmp_path / "meta.json").symlink_to("/dev/zero")
    (tmp_path / "runs.jsonl").symlink_to("/dev/zero")
    with pytest.raises(UsageError, match="meta.json: not a regular file"):
        read_meta(tmp_path)
    with pytest.raises(UsageError, match="runs.jsonl: not a regular file"):
        ResultStore(tmp_path / "runs.jsonl").records()
