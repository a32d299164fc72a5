"""The planner registry: one name -> factory + default config, like gymnasium's envs.

The CLI and the tests iterate this registry, so a planner registered here gets the
contract and determinism tests and appears in ``benchmark list`` and ``benchmark run``.
A user adds a planner with one call::

    from baselines.registry import register
    register("myplanner", factory=lambda si, geometry, config: MyPlanner(si),
             description="my planner")

``factory(si, geometry, config)`` returns an ``ob.Planner`` for the
``SpaceInformation`` ``si``.  ``geometry`` is the scene (or None when the planner is
used on a bare OMPL problem); ``config`` is the registered frozen dataclass (or a
replacement of it).
"""

from __future__ import annotations

import dataclasses
import difflib
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any


class UnknownPlannerError(KeyError):
    """A planner name that is not registered; the message suggests the closest name."""

    def __str__(self) -> str:
        return self.args[0]


@dataclass(frozen=True)
class PlannerSpec:
    """A registered planner.

    name : registry name (lower case, used on the command line).
    factory : ``factory(si, geometry, config) -> ob.Planner``.
    config : default configuration (a frozen dataclass instance) or None.
    description : one line for ``benchmark list``.
    simplify : run OMPL's path simplifier on the solution (a separate name, so raw and
        simplified results are both reported).
    deterministic : the same seed gives the same path (all registered planners are
        deterministic given OMPL's seed or their config's seed; kept for users' planners).
    dims : state dimensions the planner handles (the harness skips other scenes).
    limitation : empty for planners expected to solve every ``basic`` scene; otherwise
        the documented reason some basic scenes defeat the algorithm (the contract tests
        then require an honest, explained failure there instead of a solution).
    """

    name: str
    factory: Callable[..., Any]
    config: Any = None
    description: str = ""
    simplify: bool = False
    deterministic: bool = True
    dims: tuple[int, ...] = (2, 3)
    limitation: str = ""

    def config_dict(self) -> dict:
        return dataclasses.asdict(self.config) if self.config is not None else {}

    def make(self, si, geometry=None, config=None):
        """Instantiate the planner for ``si``."""
        return self.factory(si, geometry, config if config is not None else self.config)


_REGISTRY: dict[str, PlannerSpec] = {}


def register(name: str, factory: Callable[..., Any], config: Any = None, description: str = "",
             *, simplify: bool = False, deterministic: bool = True,
             dims: tuple[int, ...] = (2, 3), limitation: str = "",
             replace: bool = False) -> PlannerSpec:
    """Register a planner under ``name``; returns its spec.

    Raises
    ------
    ValueError
        If the name is taken (unless ``replace``) or the config is not a frozen dataclass.
    """
    if name in _REGISTRY and not replace:
        raise ValueError(f"planner {name!r} is already registered")
    if config is not None and not (dataclasses.is_dataclass(config)
                                   and type(config).__dataclass_params__.frozen):
        raise ValueError(f"config of {name!r} must be a frozen dataclass instance")
    spec = PlannerSpec(name, factory, config, description, simplify, deterministic, dims,
                       limitation)
    _REGISTRY[name] = spec
    return spec


def unregister(name: str) -> None:
    _REGISTRY.pop(name, None)


def get(name: str) -> PlannerSpec:
    """The spec registered under ``name``.

    Raises
    ------
    UnknownPlannerError
        With a did-you-mean suggestion.
    """
    _load_builtin()
    try:
        return _REGISTRY[name]
    except KeyError:
        close = difflib.get_close_matches(name, list(_REGISTRY), n=1)
        hint = f" (did you mean '{close[0]}'?)" if close else ""
        raise UnknownPlannerError(
            f"unknown planner '{name}'{hint}; registered: {', '.join(sorted(_REGISTRY))}"
        ) from None


def names() -> list[str]:
    """Registered planner names in registration order."""
    _load_builtin()
    return list(_REGISTRY)


def specs() -> list[PlannerSpec]:
    _load_builtin()
    return list(_REGISTRY.values())


_loaded = False


def _load_builtin() -> None:
    global _loaded
    if not _loaded:
        _loaded = True
        from . import ompl_family, potplan_entry, reactive_entry  # noqa: F401  (register)
