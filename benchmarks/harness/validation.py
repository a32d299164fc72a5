"""What a stored run record may hold: each field's type, finiteness and size.

Results folders travel (``reports/example`` ships with the repository; people send each
other sweeps to report, replay and export), so a record is read as untrusted input:
:func:`check_fields` checks a parsed line against the declared field types of
:class:`~benchmarks.harness.records.RunRecord` before a record is built from it, and
names the first field that fails (:class:`RecordFault`).  The store skips such a record
and says so (:class:`~benchmarks.harness.store.ResultStore`'s ``unused``); nothing
downstream (tables, tests, claims, logs, drawings) ever sees a string where a number
belongs.

The rules, per declared type:

- ``str``: a string of at most :data:`MAX_TEXT` characters;
- ``int``: an integer (not a boolean) within 64 bits;
- ``float``: a number (not a boolean); NaN means "not measured" and is allowed
  everywhere; an infinity only in :data:`UNBOUNDED` (a clearance with nothing in
  range, the reference of an unreachable goal), never a negative one;
- ``bool``: ``true`` or ``false``;
- ``RunStatus``: one of the statuses' names; ``solved`` only with ``certified`` true
  (only a certified path is a success, :class:`~benchmarks.harness.records.RunStatus`);
- ``list``: at most :data:`MAX_ITEMS` items, each as :data:`ITEMS` says for that field
  (points are lists of finite numbers);
- ``dict``: at most :data:`MAX_KEYS` string keys; ``counters`` hold numbers, ``config``
  JSON values nested at most :data:`MAX_DEPTH` deep.

A stored line longer than :data:`MAX_LINE_BYTES` is not parsed at all.
"""

from __future__ import annotations

import dataclasses
import functools
import math

from ..errors import PotplanError

#: the longest stored line read (a crowd run's drive, 600 cycles of 100 agents, is ~2 MB)
MAX_LINE_BYTES = 64 * 1024 * 1024
#: the longest string field (messages are a line or a traceback's last lines)
MAX_TEXT = 1 << 20
#: the most items of a list field (path states, cycles)
MAX_ITEMS = 1 << 20
#: the most keys of a dict field (a planner's config, its counters)
MAX_KEYS = 4096
#: the deepest nesting of a config value
MAX_DEPTH = 4
#: float fields that may be +inf: nothing in range, or no way to the goal
UNBOUNDED = frozenset({
    "clearance_min_m", "clearance_mean_m", "reference_length_m", "reference_lower_m",
    "grid_optimum_m", "length_ratio", "min_distance_m", "min_ttc_s", "oracle_arrival_s",
    "free_arrival_s", "arrival_ratio"})
_INT64 = 1 << 63
_INFINITE = (math.inf, -math.inf)


class RecordFault(PotplanError):
    """One field of a stored record that the schema does not allow.

    ``field`` names it (``path[3][1]`` for an item); ``str()`` is ``field: problem``.
    """

    def __init__(self, field: str, problem: str):
        self.field, self.problem = field, problem
        self.run_id = ""  # the record's, when it has a readable one
        super().__init__(f"{field}: {problem}")


def _shown(v) -> str:
    text = repr(v)
    return text if len(text) <= 40 else text[:37] + "..."


def _text(name: str, v) -> None:
    if type(v) is not str:
        raise RecordFault(name, f"expected a string, got {_shown(v)}")
    if len(v) > MAX_TEXT:
        raise RecordFault(name, f"{len(v):,} characters, over the limit of {MAX_TEXT:,}")


def _integer(name: str, v) -> None:
    if type(v) is not int:
        raise RecordFault(name, f"expected a whole number, got {_shown(v)}")
    if not -_INT64 <= v < _INT64:
        raise RecordFault(name, "outside 64 bits")


def _number(name: str, v, unbounded: bool = False) -> None:
    t = type(v)
    if t is float:
        if v in _INFINITE and not (unbounded and v > 0):
            raise RecordFault(name, f"must be finite, got {v}")
        return
    if t is not int:
        raise RecordFault(name, f"expected a number, got {_shown(v)}")


def _flag(name: str, v) -> None:
    if type(v) is not bool:
        raise RecordFault(name, f"expected true or false, got {_shown(v)}")


def _sized(name: str, v, limit: int, what: str) -> None:
    if len(v) > limit:
        raise RecordFault(name, f"{len(v):,} {what}, over the limit of {limit:,}")


def _point(name: str, p) -> None:
    if type(p) is not list or not 1 <= len(p) <= 16:
        raise RecordFault(name, f"expected a point (a list of numbers), got {_shown(p)}")
    for x in p:
        t = type(x)
        if t is not float and t is not int:
            raise RecordFault(name, f"expected a number, got {_shown(x)}")
    if not math.isfinite(math.fsum(p)):  # an infinity or NaN among them
        raise RecordFault(name, f"must be finite, got {_shown(p)}")


def _points(name: str, v) -> None:
    if type(v) is not list:
        raise RecordFault(name, f"expected a list of points, got {_shown(v)}")
    _sized(name, v, MAX_ITEMS, "items")
    for k, p in enumerate(v):
        try:
            _point("", p)
        except RecordFault as e:  # the item's name is made only when it fails
            raise RecordFault(f"{name}[{k}]", e.problem) from None


def _point_lists(name: str, v) -> None:
    for k, ps in enumerate(v):
        _points(f"{name}[{k}]", ps)


def _texts(name: str, v) -> None:
    for k, x in enumerate(v):
        if type(x) is not str or len(x) > MAX_TEXT:
            _text(f"{name}[{k}]", x)


def _integers(name: str, v) -> None:
    for k, x in enumerate(v):
        if type(x) is not int:
            _integer(f"{name}[{k}]", x)


def _progress(name: str, v) -> None:
    for k, sample in enumerate(v):
        _numbers_dict(f"{name}[{k}]", sample)


def _numbers_dict(name: str, v) -> None:
    if type(v) is not dict:
        raise RecordFault(name, f"expected an object, got {_shown(v)}")
    _sized(name, v, MAX_KEYS, "keys")
    for k, x in v.items():
        t = type(x)
        if t is int or t is bool or (t is float and x != -math.inf):
            continue  # a counter may be a flag, +inf (none found) or NaN
        _number(f"{name}.{k}", x, unbounded=True)


_SCALARS = (type(None), bool, int, float)


def _json_value(name: str, v, depth: int = 0) -> None:
    t = type(v)
    if t in _SCALARS:
        return
    if t is str:
        _text(name, v)
        return
    if depth >= MAX_DEPTH or t not in (list, dict):
        raise RecordFault(name, f"not a config value: {_shown(v)}")
    _sized(name, v, MAX_KEYS, "items")
    for k, x in (v.items() if t is dict else enumerate(v)):
        tx = type(x)
        if tx in _SCALARS or (tx is str and len(x) <= MAX_TEXT):
            continue
        _json_value(f"{name}.{k}" if t is dict else f"{name}[{k}]", x, depth + 1)


def _config(name: str, v) -> None:
    if type(v) is not dict:
        raise RecordFault(name, f"expected an object, got {_shown(v)}")
    _json_value(name, v, 0)


#: how each list field's items are checked (the whole list, after its length)
ITEMS = {
    "tags": _texts, "scene_tags": _texts,
    "collision_cycles": _integers,
    "progress": _progress,
    "path": _points, "cycle_positions": _points, "subgoals": _points,
    "cycle_plans": _point_lists, "agent_positions": _point_lists,
}
#: how each dict field is checked
DICTS = {"counters": _numbers_dict, "config": _config}


@functools.cache
def _plan(cls, statuses: frozenset[str]) -> tuple[frozenset, frozenset, frozenset, frozenset,
                                                  dict]:
    """(float fields, int fields, str fields, bool fields, field -> its full check) of a
    dataclass whose status may be one of ``statuses``: a plain value of the declared type
    is decided by a lookup or two, the rest by the field's own check."""
    kinds = {f.name: str(f.type) for f in dataclasses.fields(cls)}
    checks = {}
    for name, kind in kinds.items():
        if kind == "float":
            checks[name] = functools.partial(_number, unbounded=name in UNBOUNDED)
        elif kind == "list":
            checks[name] = functools.partial(_list, check=ITEMS.get(name))
        elif kind == "dict":
            checks[name] = DICTS.get(name, _config)
        else:
            checks[name] = {"str": _text, "int": _integer, "bool": _flag}.get(
                kind, functools.partial(_status, statuses=statuses))
    by = {k: frozenset(n for n, t in kinds.items() if t == k)
          for k in ("float", "int", "str", "bool")}
    return by["float"], by["int"], by["str"], by["bool"], checks


def _list(name: str, v, check) -> None:
    if type(v) is not list:
        raise RecordFault(name, f"expected a list, got {_shown(v)}")
    _sized(name, v, MAX_ITEMS, "items")
    if check is not None:
        check(name, v)


def _status(name: str, v, statuses: frozenset[str]) -> None:
    if type(v) is not str or v not in statuses:
        raise RecordFault(name, f"not a status ({', '.join(sorted(statuses))}): {_shown(v)}")


def check_fields(d: dict, cls, statuses: frozenset[str]) -> None:
    """Check the fields of a parsed record of dataclass ``cls`` (names already known to
    be its fields) against their declared types; ``statuses``: the allowed status names.

    Raises
    ------
    RecordFault
        For the first field that fails, naming it.
    """
    floats, ints, texts, flags, checks = _plan(cls, statuses)
    for name, v in d.items():
        t = type(v)
        if t is float:
            if name in floats and v not in _INFINITE:
                continue
        elif t is int:
            if name in floats or name in ints and -_INT64 <= v < _INT64:
                continue
        elif t is str:
            if name in texts and len(v) <= MAX_TEXT:
                continue
        elif t is bool and name in flags:
            continue
        checks[name](name, v)
    if d.get("status") == "solved" and d.get("certified") is not True:
        raise RecordFault("certified", "a solved run must be certified (only a certified "
                                       "path is a success)")
