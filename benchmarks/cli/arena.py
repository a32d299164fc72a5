"""``benchmark arena [DIR]``: a results folder in Planner Arena.

Builds ``DIR/arena.db`` from ``DIR/ompl/*.log`` with OMPL's own
``ompl_benchmark_statistics`` (from the ``ompl`` wheel), then starts Planner Arena
(``pip install 'potplan[arena]'``, the ``plannerarena`` package: a Shiny app) on it at
``http://127.0.0.1:PORT`` until Ctrl-C.  ``--db-only`` just writes the database.
"""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
from pathlib import Path

from ..errors import UsageError

#: how Planner Arena is started: its app object served by Shiny on a chosen port
#: (``plannerarena``'s own entry point always takes 8888); the database comes from the
#: ``DATABASE`` environment variable, which the app reads when imported
_SERVE = ("import sys; from shiny._main import run_app; from plannerarena.app import app; "
          "run_app(app, host='127.0.0.1', port=int(sys.argv[1]))")


def add_parser(sub, name: str) -> None:
    p = sub.add_parser(name, help="open a results folder in Planner Arena",
                       description="Build DIR/arena.db from DIR/ompl/*.log with OMPL's "
                                   "ompl_benchmark_statistics and start Planner Arena on it "
                                   "at http://127.0.0.1:PORT (pip install 'potplan[arena]'); "
                                   "Ctrl-C stops it.")
    p.add_argument("folder", metavar="DIR", nargs="?", default="results",
                   help="results folder (default ./results)")
    p.add_argument("--db-only", action="store_true",
                   help="only write DIR/arena.db (Planner Arena not needed)")
    p.add_argument("--port", type=int, default=8888, help="local port (default 8888)")


def statistics_script() -> str:
    """The ``ompl_benchmark_statistics`` entry point of the installed ompl wheel."""
    beside = Path(sys.executable).parent / "ompl_benchmark_statistics"
    found = str(beside) if beside.exists() else shutil.which("ompl_benchmark_statistics")
    if not found:
        raise UsageError("ompl_benchmark_statistics not found: it comes with the ompl wheel "
                         "(pip install ompl)")
    return found


def build_database(folder: Path) -> tuple[Path, int]:
    """``folder/arena.db`` from ``folder/ompl/*.log`` (rebuilt from scratch), and the
    number of logs."""
    logs = sorted((folder / "ompl").glob("*.log"))
    if not logs:
        raise UsageError(f"{folder}: no ompl/*.log (run `benchmark run --out {folder}` first)")
    db = folder / "arena.db"
    db.unlink(missing_ok=True)
    res = subprocess.run([statistics_script(), *map(str, logs), "-d", str(db)],
                         capture_output=True, text=True)
    if res.returncode != 0 or not db.exists():
        last = (res.stderr.strip().splitlines() or ["no message"])[-1]
        raise UsageError(f"{folder}/ompl: ompl_benchmark_statistics failed: {last}")
    return db, len(logs)


def run(args) -> int:
    folder = Path(args.folder)
    db, n_logs = build_database(folder)
    print(f"wrote {db} ({n_logs} logs)")
    if args.db_only:
        return 0
    try:
        import plannerarena  # noqa: F401
    except ImportError:
        raise UsageError("Planner Arena is not installed: pip install 'potplan[arena]' (or "
                         "use --db-only and open arena.db elsewhere)") from None
    print(f"Planner Arena on http://127.0.0.1:{args.port}/ (database {db}); Ctrl-C stops it",
          flush=True)
    env = {**os.environ, "DATABASE": str(db.resolve())}
    proc = subprocess.Popen([sys.executable, "-c", _SERVE, str(args.port)], env=env)

    def stop(signum, frame):  # a terminated `benchmark arena` takes its server along
        raise KeyboardInterrupt

    signal.signal(signal.SIGTERM, stop)
    try:
        return proc.wait()
    except KeyboardInterrupt:
        return 0
    finally:
        if proc.poll() is None:
            proc.terminate()
            try:
                proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                proc.kill()
