"""Parameter sweeps in the report: the variants of one planner side by side, and each
metric against each swept parameter.

A variant (``potplan[resolution=0.05;directions=16]``, :mod:`baselines.variants`) is a
planner of its own everywhere else in the report; here the variants of one base planner
are grouped: a table (one row per variant, its settings as columns, success over all of
its runs, median compute time and length ratio of its solved runs, all sets pooled) and,
for every swept field with numeric values, a figure of success and median compute time
against the field's value, one line per combination of the other fields.
"""

from __future__ import annotations

import math
from collections import defaultdict

from matplotlib.figure import Figure

from baselines.variants import base_of, settings_of

from .blocks import Heading, Image, Table, Text
from .styles import PALETTE, svg_uri
from .verdict import compute_time, fmt, median, rate


def variant_groups(records) -> dict[str, dict[str, list]]:
    """base planner -> variant name -> its runs, for bases with at least one variant."""
    out: dict[str, dict[str, list]] = defaultdict(lambda: defaultdict(list))
    for r in records:
        if settings_of(r.planner):
            out[base_of(r.planner)][r.planner].append(r)
    return {b: dict(v) for b, v in out.items()}


def _row(name: str, runs: list, fields: list[str]) -> list:
    solved = [r for r in runs if r.succeeded]
    s = settings_of(name)
    ratio = median([r.length_ratio for r in solved])
    return [*(s.get(f, "-") for f in fields), len(runs), f"{rate(runs):.0%}",
            fmt(median([compute_time(r) for r in solved]), 4),
            fmt(ratio, 3) if math.isfinite(ratio) else "-"]


def _number(text: str) -> float | None:
    try:
        return float(text)
    except ValueError:
        return None


def sweep_figure(base: str, field: str, variants: dict[str, list]) -> str | None:
    """Success and median compute time against ``field``, a line per combination of the
    other fields; None when the field's values are not numbers or fewer than two."""
    values = {settings_of(n)[field] for n in variants if field in settings_of(n)}
    if len(values) < 2 or any(_number(v) is None for v in values):
        return None
    lines: dict[tuple, list] = defaultdict(list)
    for name, runs in variants.items():
        s = settings_of(name)
        if field in s:
            rest = tuple((k, v) for k, v in s.items() if k != field)
            lines[rest].append((_number(s[field]), runs))
    fig = Figure(figsize=(8.0, 3.0), layout="constrained")
    left, right = fig.subplots(1, 2)
    for k, (rest, points) in enumerate(sorted(lines.items())):
        points.sort(key=lambda p: p[0])
        xs = [x for x, _ in points]
        label = ", ".join(f"{a}={b}" for a, b in rest) or base
        color = PALETTE[k % len(PALETTE)]
        left.plot(xs, [rate(rs) for _, rs in points], marker="o", color=color, label=label)
        right.plot(xs, [median([compute_time(r) for r in rs if r.succeeded]) for _, rs in points],
                   marker="o", color=color, label=label)
    left.set(xlabel=field, ylabel="success", ylim=(-0.05, 1.05), title=f"{base}: success")
    right.set(xlabel=field, ylabel="median compute (s), solved", yscale="log",
              title=f"{base}: compute time")
    right.legend(fontsize=7, loc="best")
    return svg_uri(fig)


def sweep_section(records, figures: bool = True) -> list:
    """The report's parameter-sweep blocks (empty without variants)."""
    groups = variant_groups(records)
    if not groups:
        return []
    out = [Heading(2, "Parameter sweeps"),
           Text("Variants of one planner (its config with the fields shown set), all sets "
                "pooled: success over all runs, compute time and length ratio over solved "
                "runs. Each variant is also a planner of its own in the tables above.")]
    for base, variants in sorted(groups.items()):
        fields = list(dict.fromkeys(f for n in variants for f in settings_of(n)))
        out += [Heading(3, f"{base}: {', '.join(fields)}"),
                Table([*fields, "runs", "success", "median compute (s)", "median length ratio"],
                      [_row(n, rs, fields) for n, rs in variants.items()])]
        for f in fields if figures else ():
            uri = sweep_figure(base, f, variants)
            if uri is not None:
                out.append(Image(f"{base}: success and compute time against {f}", uri))
    return out
