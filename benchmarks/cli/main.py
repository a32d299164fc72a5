"""``benchmark``: the command-line entry point (one module per subcommand).

Bad input (a malformed scene, an unknown name, an unusable option value, a plugin that
fails to load) is printed as one line per problem on stderr and exits with code 2 (every
such error derives from :class:`potplan.errors.PotplanError`); no traceback reaches the
user.  OMPL's log lines and nanobind's exit-time "leaked instance" notices are
suppressed unless ``--verbose``.
"""

from __future__ import annotations

import argparse
import os
import sys

from .. import __version__
from ..errors import PotplanError, SceneError, SweepInterrupted
from . import arena, check, plan, replay, report, show, train_ga
from . import list as list_cmd
from . import run as run_cmd

COMMANDS = {"run": run_cmd, "report": report, "list": list_cmd, "replay": replay,
            "check": check, "show": show, "plan": plan, "arena": arena,
            "train-ga": train_ga}
#: commands that draw nothing: they answer without importing matplotlib
NO_DRAWING = frozenset({"check", "list", "arena", "train-ga"})


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="benchmark",
        description="potplan: benchmark mobile-robot path planners (Gupta & Jaiswal's "
                    "potential field + A*, OMPL's RRT family, bug, HIMM) on scene sets.",
    )
    parser.add_argument("--version", action="version", version=f"potplan {__version__}")
    parser.add_argument("-v", "--verbose", action="store_true",
                        help="show OMPL's log and tracebacks (default: off)")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for name, module in COMMANDS.items():
        module.add_parser(sub, name)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run one command; returns the exit code (0 ok, 1 no result, 2 bad input)."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command not in NO_DRAWING:
        _configure_matplotlib()
    from ..world.ompl_setup import set_ompl_verbosity

    set_ompl_verbosity(args.verbose)
    try:
        return int(COMMANDS[args.command].run(args) or 0)
    except SceneError as e:
        for p in e.problems:
            print(p, file=sys.stderr)
        return 2
    except SweepInterrupted as e:
        print(f"benchmark {args.command}: {e}", file=sys.stderr)
        return 1
    except PotplanError as e:
        print(f"benchmark {args.command}: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130


def _configure_matplotlib() -> None:
    import matplotlib

    matplotlib.use("Agg")  # the CLI draws to files only; libraries never pick a backend
    # names from scenes and results folders are drawn as text, never parsed as mathtext
    matplotlib.rcParams["text.parse_math"] = False


def entry() -> None:
    """Console-script entry: run, flush, and leave without interpreter teardown.

    Leaving through ``os._exit`` skips nanobind's shutdown report of OMPL objects
    still referenced at exit ("leaked instance" lines), which is noise to users.
    """
    code = main()
    verbose = "-v" in sys.argv[1:] or "--verbose" in sys.argv[1:]
    sys.stdout.flush()
    sys.stderr.flush()
    if verbose:
        sys.exit(code)
    os._exit(code)
