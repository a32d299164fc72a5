"""The validating reader the scene loader is built on.

:class:`FieldReader` reads typed values out of parsed YAML and collects every problem
with its field path (``obstacles[3].polygon``) and a did-you-mean for misspelt keys,
instead of stopping at the first; the loader raises them together as one
:class:`~benchmarks.errors.SceneError`.
"""

from __future__ import annotations

import difflib
import math

import numpy as np
from shapely.geometry import LinearRing
from shapely.geometry import Polygon as ShapelyPolygon

from ..errors import FieldProblem

AXES = "xyz"


class FieldReader:
    """Collects problems for one file while walking its data."""

    def __init__(self, path: str):
        self.path = path
        self.problems: list[FieldProblem] = []

    def fail(self, field: str, message: str) -> None:
        self.problems.append(FieldProblem(self.path, field, message))

    # -- structure -------------------------------------------------------------
    def mapping(self, value, field: str, keys: dict[str, bool]) -> dict | None:
        """Check a mapping: no unknown key (with did-you-mean), no missing required key."""
        if not isinstance(value, dict):
            self.fail(field, f"expected a mapping, got {type_name(value)}")
            return None
        ok = True
        for k in value:
            if not isinstance(k, str) or k not in keys:
                close = difflib.get_close_matches(str(k), list(keys), n=1)
                hint = f" (did you mean '{close[0]}'?)" if close else ""
                self.fail(join_field(field, str(k)), f"unknown key{hint}")
                ok = False
        for k, required in keys.items():
            if required and k not in value:
                self.fail(join_field(field, k), "missing required field")
                ok = False
        return value if ok else None

    def one_of(self, value, field: str, choices: tuple[str, ...]) -> tuple[str, object] | None:
        """A mapping with exactly one key out of ``choices`` (a tagged shape)."""
        if not isinstance(value, dict):
            self.fail(field, f"expected a mapping with one of {', '.join(choices)}")
            return None
        if len(value) != 1:
            self.fail(field, f"expected exactly one of {', '.join(choices)}, got {len(value)} keys")
            return None
        (key, inner), = value.items()
        if key not in choices:
            close = difflib.get_close_matches(str(key), list(choices), n=1)
            hint = f" (did you mean '{close[0]}'?)" if close else ""
            self.fail(join_field(field, str(key)), f"unknown shape{hint}")
            return None
        return key, inner

    # -- scalars -----------------------------------------------------------------
    def number(self, value, field: str, *, positive=False, nonneg=False) -> float | None:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            self.fail(field, f"expected a number, got {type_name(value)}")
            return None
        v = float(value)
        if math.isnan(v) or math.isinf(v):
            self.fail(field, f"must be finite, got {value}")
            return None
        if positive and v <= 0:
            self.fail(field, f"must be > 0, got {value}")
            return None
        if nonneg and v < 0:
            self.fail(field, f"must be >= 0, got {value}")
            return None
        return v

    def integer(self, value, field: str, *, minimum: int | None = None) -> int | None:
        if isinstance(value, bool) or not isinstance(value, int):
            self.fail(field, f"expected an integer, got {type_name(value)}")
            return None
        if minimum is not None and value < minimum:
            self.fail(field, f"must be >= {minimum}, got {value}")
            return None
        return value

    def string(self, value, field: str) -> str | None:
        if not isinstance(value, str):
            self.fail(field, f"expected a string, got {type_name(value)}")
            return None
        return value

    def vector(self, value, field: str, dim: int | None) -> tuple[float, ...] | None:
        if not isinstance(value, list):
            self.fail(field, f"expected a list of coordinates, got {type_name(value)}")
            return None
        if dim is not None and len(value) != dim:
            self.fail(field, f"has {len(value)} coordinates, the scene is {dim}D")
            return None
        if dim is None and len(value) not in (2, 3):
            self.fail(field, f"expected 2 or 3 coordinates, got {len(value)}")
            return None
        out = [self.number(v, f"{field}[{i}]") for i, v in enumerate(value)]
        return None if any(v is None for v in out) else tuple(out)

    def points(self, value, field: str, dim: int, minimum: int) -> list | None:
        if not isinstance(value, list):
            self.fail(field, f"expected a list of points, got {type_name(value)}")
            return None
        if len(value) < minimum:
            self.fail(field, f"needs at least {minimum} vertices, got {len(value)}")
            return None
        pts = [self.vector(p, f"{field}[{i}]", dim) for i, p in enumerate(value)]
        return None if any(p is None for p in pts) else pts


def join_field(field: str, key: str) -> str:
    return f"{field}.{key}" if field else key


def type_name(value) -> str:
    if value is None:
        return "nothing (null)"
    return {bool: "a boolean", str: "a string", list: "a list", dict: "a mapping",
            int: "an integer", float: "a number"}.get(type(value), type(value).__name__)


# -- shapes --------------------------------------------------------------------
def simple_polygon(r: FieldReader, pts: list, field: str) -> bool:
    """Polygon rules: no duplicate consecutive vertex, nonzero area, not self-intersecting."""
    n = len(pts)
    for i in range(n):
        if pts[i] == pts[(i + 1) % n]:
            j = (i + 1) % n
            what = "the last vertex repeats the first (polygons close implicitly)" if j == 0 \
                else f"vertices {i} and {j} are equal (duplicate consecutive vertex)"
            r.fail(field, what)
            return False
    poly = ShapelyPolygon(pts)
    if abs(poly.area) <= 1e-12 or not np.isfinite(poly.area):
        # a collinear outline also fails is_simple; call it what it is
        r.fail(field, "zero area" if LinearRing(pts).length > 0 and collinear(pts)
               else "self-intersecting")
        return False
    if not LinearRing(pts).is_simple:
        r.fail(field, "self-intersecting")
        return False
    return True


def collinear(pts) -> bool:
    p = np.asarray(pts, dtype=float)
    d = p[1:] - p[0]
    return bool(np.all(np.abs(d[:, 0] * d[-1, 1] - d[:, 1] * d[-1, 0]) <= 1e-12 *
                       max(1.0, float(np.abs(d).max()) ** 2)))
