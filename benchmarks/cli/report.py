"""``benchmark report DIR [-o FILE]``: regenerate the report from stored results."""

from __future__ import annotations

import errno
import sys
from pathlib import Path

from ..errors import UsageError
from ..harness.store import runs_path
from ..report.intake import reading_lines


def add_parser(sub, name: str) -> None:
    p = sub.add_parser(name, help="write the comparison report of a results folder",
                       description="Write a self-contained HTML report (images embedded) and "
                                   "a Markdown summary from DIR/runs.jsonl and DIR/meta.json, "
                                   "without re-running anything.")
    p.add_argument("folder", metavar="DIR", nargs="?", default="results",
                   help="results folder (default ./results)")
    p.add_argument("-o", "--output", default=None,
                   help="HTML file to write (default DIR/report.html; the .md goes beside)")
    p.add_argument("--no-thumbnails", action="store_true",
                   help="leave out the per-scene drawings (faster for huge sweeps)")


def run(args) -> int:
    from ..report import write_report  # matplotlib: only when a report is written

    folder = Path(args.folder)
    if runs_path(folder) is None:
        raise UsageError(f"{folder}: no runs.jsonl (run `benchmark run --out {folder}` first)")
    if args.output:
        parent = Path(args.output).parent
        try:
            parent.mkdir(parents=True, exist_ok=True)
        except OSError as e:
            raise UsageError(f"-o {args.output}: cannot create {parent} ({e.strerror})") from None
    try:
        html, md = write_report(folder, args.output, thumbnails=not args.no_thumbnails,
                                on_reading=print_reading)
    except OSError as e:  # a read-only folder (write the report elsewhere with -o), EIO
        where = e.filename or folder
        raise UsageError(f"{where}: {e.strerror or e}"
                         + ("; write the report elsewhere with -o FILE" if e.errno in
                            (errno.EROFS, errno.EACCES, errno.EPERM, errno.ENOSPC) else "")
                         ) from None
    print(f"wrote {html} and {md}")
    return 0


def print_reading(reading) -> None:
    """One line per stored line not used, on the error stream (the report lists all)."""
    for line in reading_lines(reading):
        print(line, file=sys.stderr)
