"""Helpers shared by the subcommands."""

from __future__ import annotations

import os
from pathlib import Path

from ..errors import UsageError
from ..world.scene import Scene
from ..world.scenesets import resolve


def load_one(arg: str) -> Scene:
    """The single scene named by a command-line argument."""
    sources = resolve(arg)
    if len(sources) != 1:
        raise UsageError(f"{arg}: names {len(sources)} scenes; give one scene file "
                         "(or FILE.scen#LINE)")
    return sources[0].load()


def output_path(arg: str) -> Path:
    """An output file path whose folder exists and is writable."""
    p = Path(arg)
    folder = p.parent if str(p.parent) else Path(".")
    if not folder.is_dir():
        raise UsageError(f"{arg}: folder {folder} does not exist")
    if not os.access(folder, os.W_OK) or (p.exists() and not os.access(p, os.W_OK)):
        raise UsageError(f"{arg}: not writable")
    return p


def positive_float(text: str) -> float:
    import argparse
    import math

    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not (v > 0 and math.isfinite(v)):
        raise argparse.ArgumentTypeError(f"must be a positive number, got {text!r}")
    return v


def plugin_argument(parser, checked: bool = False) -> None:
    """``--plugin FILE`` (repeatable); with ``checked`` (a command reading a folder
    written elsewhere) also ``--plugin-changed-ok``."""
    parser.add_argument("--plugin", action="append", default=[], metavar="FILE.py",
                        help="import a Python file that registers planners with "
                             "baselines.registry.register (repeatable; default none)"
                        + ("; its content must be that of a plugin the stored sweep used "
                           "(meta.json records each one's sha256)" if checked else ""))
    if checked:
        parser.add_argument("--plugin-changed-ok", action="store_true",
                            help="load a --plugin file even if its content differs from "
                                 "every plugin the stored sweep recorded")


def read_plugins(files) -> list:
    """(:class:`~benchmarks.harness.folder.PluginFile`, bytes) of each file, read once."""
    from ..harness.folder import PluginFile

    return [PluginFile.read(f) for f in files]


def load_plugins(read: list) -> list:
    """Import each plugin :func:`read_plugins` read, running exactly the bytes hashed;
    returns their :class:`~benchmarks.harness.folder.PluginFile` records (for the
    provenance)."""
    from baselines import registry

    for plugin, data in read:
        registry.load_plugin_file(plugin.path, code=data)
    return [plugin for plugin, _ in read]
