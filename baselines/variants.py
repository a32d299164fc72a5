"""Planner variants: a registered planner with some config fields set, named by them.

A variant's name is its base planner's followed by its settings in brackets,
``potplan[directions=16;resolution=0.05]``: the name says the whole difference, so any
process (a forked run, a Dask worker, a resumed sweep, ``benchmark replay``) rebuilds the
same variant from its name alone (:func:`variant_spec`, which
:func:`baselines.registry.get` calls for a bracketed name).  Values are checked against
the config dataclass: an unknown field (with a did-you-mean), a value of the wrong type,
or one the config's own validation refuses, is a one-line :class:`VariantError`.

A *grid* (:func:`expand`) is several values per field, ``potplan[resolution=0.05,0.1;
directions=8,16]``: every combination is one variant, in the order the values are given.
"""

from __future__ import annotations

import dataclasses
import difflib
import enum
import itertools
import types
import typing

from potplan.errors import PotplanError


class VariantError(PotplanError):
    """A variant or grid that cannot be built (unknown field, bad value): ``where`` (the
    variant or text), the ``field`` at fault ('' when none), and the ``detail``."""

    def __init__(self, where: str, detail: str, field: str = ""):
        self.where, self.detail, self.field = where, detail, field
        super().__init__(f"{where}: {field + ': ' if field else ''}{detail}")


def split_planners(text: str) -> list[str]:
    """``a,b[x=1,2;y=3],c`` -> ``['a', 'b[x=1,2;y=3]', 'c']``: commas outside brackets."""
    out, depth, cur = [], 0, []
    for ch in text:
        if ch == "[":
            depth += 1
        elif ch == "]":
            depth -= 1
            if depth < 0:
                raise VariantError(text, "']' without '['")
        if ch == "," and depth == 0:
            out.append("".join(cur).strip())
            cur = []
        else:
            cur.append(ch)
    if depth:
        raise VariantError(text, "'[' without ']'")
    out.append("".join(cur).strip())
    return [p for p in out if p]


def parse_grid(item: str) -> tuple[str, dict[str, list[str]]]:
    """``base[f=v1,v2;g=w]`` -> (base, {f: [v1, v2], g: [w]}) (values still text)."""
    base, bracket, rest = item.partition("[")
    base = base.strip()
    if not bracket:
        return base, {}
    if not rest.endswith("]"):
        raise VariantError(item, "expected NAME[field=value,...;field=value,...]")
    grid: dict[str, list[str]] = {}
    for part in filter(None, (p.strip() for p in rest[:-1].split(";"))):
        field, eq, values = part.partition("=")
        vals = [v.strip() for v in values.split(",")]
        if not eq or not field.strip() or not all(vals):
            raise VariantError(item, f"'{part}' is not field=value[,value...]")
        if field.strip() in grid:
            raise VariantError(item, "given twice", field.strip())
        grid[field.strip()] = vals
    return base, grid


def variant_name(base: str, settings: dict[str, str]) -> str:
    """The canonical name: fields in the order given, ``;``-separated."""
    if not settings:
        return base
    return f"{base}[{';'.join(f'{k}={v}' for k, v in settings.items())}]"


def expand(item: str) -> list[tuple[str, dict[str, str]]]:
    """Every variant of a grid item, as (name, settings); a plain name is itself."""
    base, grid = parse_grid(item)
    if not grid:
        return [(base, {})]
    fields = list(grid)
    return [(variant_name(base, dict(zip(fields, combo))), dict(zip(fields, combo)))
            for combo in itertools.product(*(grid[f] for f in fields))]


def configured(config, settings: dict[str, str], where: str):
    """``config`` with ``settings`` (text) converted to its fields' types and applied;
    its validation runs.  ``where`` names the variant in errors."""
    if config is None or not dataclasses.is_dataclass(config):
        raise VariantError(where, "this planner has no config to vary")
    hints = typing.get_type_hints(type(config))
    fields = [f.name for f in dataclasses.fields(config)]
    values = {}
    for name, text in settings.items():
        if name not in fields:
            close = difflib.get_close_matches(name, fields, n=1)
            hint = f" (did you mean '{close[0]}'?)" if close else ""
            raise VariantError(where, f"unknown field{hint}; fields: {', '.join(fields)}",
                               name)
        values[name] = convert(text, hints[name], where, name)
    try:
        return dataclasses.replace(config, **values)
    except (ValueError, TypeError) as e:
        field = next((f for f in settings if str(e).startswith(f)), "")
        raise VariantError(where, str(e), field) from None


def convert(text: str, kind, where: str, field: str):
    """``text`` as a value of the annotated type ``kind`` (bool, int, float, str, an
    enum by value, Optional of one of those)."""
    args = typing.get_args(kind)
    if typing.get_origin(kind) in (typing.Union, types.UnionType):
        if text.lower() == "none" and type(None) in args:
            return None
        kind = next(a for a in args if a is not type(None))
    try:
        if kind is bool:
            if text.lower() not in ("true", "false"):
                raise ValueError
            return text.lower() == "true"
        if isinstance(kind, type) and issubclass(kind, enum.Enum):
            return kind(text)
        if kind in (int, float, str):
            return kind(text)
    except ValueError:
        allowed = f" (one of {', '.join(str(m.value) for m in kind)})" \
            if isinstance(kind, type) and issubclass(kind, enum.Enum) else ""
        raise VariantError(where, f"'{text}' is not a valid {getattr(kind, '__name__', kind)}"
                           f"{allowed}", field) from None
    raise VariantError(where, f"a field of type {kind} cannot be set from the command line",
                       field)


def variant_spec(name: str, base_spec):
    """The :class:`~baselines.registry.PlannerSpec` of variant ``name`` of ``base_spec``."""
    _, grid = parse_grid(name)
    if any(len(v) != 1 for v in grid.values()):
        raise VariantError(name, "one value per field in a variant (a grid is expanded "
                           "by --planners)")
    settings = {k: v[0] for k, v in grid.items()}
    config = configured(base_spec.config, settings, name)
    extra = ", ".join(f"{k} = {v}" for k, v in settings.items())
    return dataclasses.replace(base_spec, name=name, config=config,
                               description=f"{base_spec.description} ({extra})",
                               source=f"variant of {base_spec.name}")


def settings_of(name: str) -> dict[str, str]:
    """A variant's settings from its name (empty for a plain planner)."""
    _, grid = parse_grid(name)
    return {k: v[0] for k, v in grid.items() if len(v) == 1}


def base_of(name: str) -> str:
    return name.partition("[")[0]
