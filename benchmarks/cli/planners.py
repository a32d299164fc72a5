"""Which planners a sweep runs: names, variants and parameter grids.

``--planners 'rrtconnect[range_fraction=0.1,0.2,0.4],potplan[resolution=0.05,0.1;
directions=8,16]'`` runs every combination as its own variant
(:mod:`baselines.variants`), or the same grid from a YAML file, ``--sweep sweep.yaml``::

    planners:
      rrtconnect: {range_fraction: [0.1, 0.2, 0.4]}
      potplan: {resolution: [0.05, 0.1], directions: [8, 16]}
      bug2: {}                  # as registered
    scenes: [basic, thick]      # optional; scenes named on the command line win

Every variant is checked against its planner's config dataclass before any run: an
unknown field or a bad value is a one-line error naming the file and field (exit 2).
"""

from __future__ import annotations

from pathlib import Path

import yaml

from baselines import registry
from baselines.variants import VariantError, expand, split_planners

from ..errors import UsageError


def planner_names(arg: str) -> list[str]:
    """The planners of ``--planners``: registered names, ``all``, or grids of variants,
    each checked (an unknown name gets a suggestion, a bad setting its field)."""
    if arg == "all":
        return registry.names()
    names: list[str] = []
    try:
        items = split_planners(arg)
        for item in items:
            for name, _ in expand(item):
                registry.get(name)
                name = registry.canonical(name)  # an old name runs under its new one
                if name not in names:
                    names.append(name)
    except VariantError as e:
        raise UsageError(f"--planners: {e}") from None
    return names


def load_sweep(path: str) -> tuple[list[str], list[str]]:
    """(planners, scenes) of a sweep file; scenes may be empty."""
    where = Path(path)
    try:
        data = yaml.safe_load(where.read_text(encoding="utf-8"))
    except OSError as e:
        raise UsageError(f"{path}: cannot read it ({e.strerror})") from None
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        line = f" (line {mark.line + 1})" if mark is not None else ""
        raise UsageError(f"{path}: not valid YAML{line}") from None
    if not isinstance(data, dict) or not isinstance(data.get("planners"), dict):
        raise UsageError(f"{path}: planners: expected a mapping of planner names to their "
                         f"fields' values")
    unknown = sorted(set(data) - {"planners", "scenes"})
    if unknown:
        raise UsageError(f"{path}: {unknown[0]}: unknown key (expected planners, scenes)")
    names: list[str] = []
    for base, grid in data["planners"].items():
        names += _grid_names(path, str(base), grid)
    scenes = data.get("scenes") or []
    if not isinstance(scenes, list) or not all(isinstance(s, str) for s in scenes):
        raise UsageError(f"{path}: scenes: expected a list of set names or paths")
    return names, scenes


def _grid_names(path: str, base: str, grid) -> list[str]:
    if grid is None:
        grid = {}
    if not isinstance(grid, dict):
        raise UsageError(f"{path}: planners.{base}: expected a mapping of fields to values")
    text = {}
    for field, values in grid.items():
        values = values if isinstance(values, list) else [values]
        if not values:
            raise UsageError(f"{path}: planners.{base}.{field}: no values")
        text[str(field)] = [_text(v) for v in values]
    item = base if not text else \
        f"{base}[{';'.join(f'{k}=' + ','.join(v) for k, v in text.items())}]"
    out = []
    try:
        for name, _ in expand(item):
            registry.get(name)
            out.append(name)
    except VariantError as e:
        field = f"planners.{base}" + (f".{e.field}" if e.field else "")
        raise UsageError(f"{path}: {field}: {e.detail}") from None
    except registry.UnknownPlannerError as e:
        raise UsageError(f"{path}: planners.{base}: {e}") from None
    return out


def _text(v) -> str:
    return "true" if v is True else "false" if v is False else str(v)
