"""What a report reads of a results folder, and every stored record it does not use.

A folder may come from anyone, and nothing is dropped without a word: the store's
reader skips lines that are not records of this schema
(:class:`~benchmarks.harness.store.Unused`: a field of the wrong type, not JSON, stored
twice, the last line cut),
and :func:`sweep_filter` sets aside records that are not of the sweep ``meta.json``
describes (another planner, scene, planner config or scene content).  :class:`Reading`
holds both; the report's provenance lists each skipped line with its reason and counts
the records not of this sweep by reason (:func:`reading_rows`, :func:`reading_tables`),
and ``benchmark report`` prints one line per skipped line (:func:`reading_lines`).
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

#: the lines printed on the terminal before "... and N more" (the report lists them all)
PRINTED = 20

_KINDS = {"invalid": "not a valid record", "cut": "the last line cut",
          "duplicate": "a run stored twice"}


@dataclass
class Reading:
    """What a read of a results folder did not use."""

    store: str = ""  # the store's path, for the lines printed
    unused: list = field(default_factory=list)  # of Unused, in file order
    foreign: Counter = field(default_factory=Counter)  # reason -> records not of the sweep

    @property
    def foreign_count(self) -> int:
        return sum(self.foreign.values())

    @property
    def count(self) -> int:
        return len(self.unused) + self.foreign_count


def sweep_filter(meta: dict):
    """``why(record)``: None for a record of the sweep ``meta`` describes, else the
    reason it is not (a planner, scene, config or scene content the sweep does not have).
    A meta of an older suite, without some of these, constrains only what it has."""
    planners = set(meta.get("planners") or ())
    scene_ids = set(meta.get("scene_ids") or ())
    configs = meta.get("configs") or {}
    scenes = meta.get("scenes") or {}

    def why(r) -> str | None:
        if planners and r.planner not in planners:
            return f"planner {r.planner}: not among the sweep's planners"
        if scene_ids and r.scene not in scene_ids:
            return f"scene {Path(r.scene.split('#')[0]).name}: not among the sweep's scenes"
        config = configs.get(r.planner)
        if config and r.config_hash and r.config_hash != config:
            return f"planner {r.planner}: another config than the sweep's"
        content = scenes.get(r.scene_key)
        if content and r.scene_hash and r.scene_hash != content:
            return f"scene {r.scene_key}: another content than the sweep's"
        return None

    return why


def reading_lines(reading: Reading) -> list[str]:
    """The lines ``benchmark report`` prints: one per skipped line (the first
    :data:`PRINTED`), one for the records not of this sweep."""
    skipped = [u for u in reading.unused if u.kind != "duplicate"]
    out = [f"{reading.store}: {u} (skipped)" for u in skipped[:PRINTED]]
    if len(skipped) > PRINTED:
        out.append(f"{reading.store}: ... and {len(skipped) - PRINTED:,} more skipped lines, "
                   "each listed in the report's provenance")
    twice = sum(u.kind == "duplicate" for u in reading.unused)
    if twice:
        out.append(f"{reading.store}: {twice:,} record(s) of a run stored before (the first "
                   "stored is used)")
    if reading.foreign_count:
        out.append(f"{reading.store}: {reading.foreign_count:,} record(s) not of this sweep "
                   "(not in the report; counted in its provenance)")
    return out


def reading_rows(reading: Reading) -> list[tuple[str, str]]:
    """The provenance's rows about the records not used."""
    if not reading.count:
        return [("stored records not used", "none")]
    kinds = Counter(u.kind for u in reading.unused)
    parts = [f"{n:,} {_KINDS[k]}" for k, n in sorted(kinds.items())]
    if reading.foreign_count:
        parts.append(f"{reading.foreign_count:,} not of this sweep")
    return [("stored records not used", f"{reading.count:,}: " + ", ".join(parts) +
             " (each listed below)")]


def reading_tables(reading: Reading) -> list:
    """Tables of every line skipped and of the records not of this sweep by reason."""
    from .blocks import Details, Table

    out = []
    if reading.unused:
        out.append(Details(f"Stored lines not used ({len(reading.unused):,})", [Table(
            ["line", "run id", "field", "why"],
            [[u.line, u.run_id or "-", u.field or "-", u.reason] for u in reading.unused],
            left={1, 2, 3})]))
    if reading.foreign:
        out.append(Details(f"Records not of this sweep ({reading.foreign_count:,})",
                           [Table(["why", "records"],
                                  [[why, n] for why, n in sorted(reading.foreign.items())],
                                  left={0})]))
    return out
