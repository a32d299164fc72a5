"""Helpers shared by the subcommands."""

from __future__ import annotations

import os
from pathlib import Path

from ..errors import UsageError
from ..scene import Scene
from ..scenesets import resolve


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
