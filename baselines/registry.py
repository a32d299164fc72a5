"""The planner registry: one name -> entry point + frozen default config, like gymnasium's.

The registry is a leaf: it imports nothing of the planners it names (gymnasium's
``envs/registration.py``).  Entries point to it:

- the built-in planners are registered in one place,
  :func:`baselines.builtin.register_builtins`,
  imported by name and called on the first lookup;
- third-party planners come in by a plugin file (``benchmark run --plugin FILE.py``,
  :func:`load_plugin_file`) or by the ``potplan.planners`` entry-point group of an
  installed package (:func:`load_entry_points`; the entry point names a module that
  registers on import, or a callable taking no arguments that does).

A user adds a planner with one call::

    from baselines.registry import PlannerKind, register
    register("myrrt", factory=lambda si, problem, config: og.RRT(si),
             kind=PlannerKind.SAMPLING, description="my RRT")

``factory(si, problem, config)`` returns an ``ob.Planner`` for the ``SpaceInformation``
``si``; ``problem`` is a :class:`potplan.problem.Problem` (or None on a bare OMPL
problem: the planner then asks ``si``'s validity checker); ``config`` is the
registered frozen dataclass (or a replacement of it).  ``factory`` may also be a
``"module:callable"`` string, imported when the planner is first made.

Names are lower case (letters, digits, ``+ . _ -``).  A name is registered once: a
user planner under a built-in name is an error, and so is a second registration of a
user name unless ``replace=True``.  A failing import of the built-ins or of an entry
point raises :class:`RegistryError` and leaves the registry as it was before.
"""

from __future__ import annotations

import dataclasses
import difflib
import enum
import hashlib
import importlib
import importlib.util
import json
import re
import sys
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from potplan.errors import PotplanError

#: the function that registers the built-in planners (imported by name on first lookup)
BUILTIN_ENTRY = "baselines.builtin:register_builtins"
#: the entry-point group third-party packages register planners under
ENTRY_POINT_GROUP = "potplan.planners"
_NAME = re.compile(r"[a-z0-9][a-z0-9+._-]*")


class RegistryError(PotplanError):
    """A registration that cannot be made, or an entry that cannot be loaded."""


class UnknownPlannerError(RegistryError):
    """A planner name that is not registered; the message suggests the closest name."""


class PlannerKind(enum.Enum):
    """How the harness runs a planner (it dispatches on this, never on config types).

    GRID : plans on a grid of the static map (the paper's planner); in scenes with
        moving obstacles it runs potplan's sub-goal local map (paper 6.2.3) with its
        config, which must then be a ``potplan.PotentialAStarConfig``.
    SAMPLING : any ``ob.Planner`` solved through OMPL; in scenes with moving obstacles it
        replans from the current position when the path ahead is blocked.
    REACTIVE : a ``baselines.reactive.ReactivePlanner``: drives a controller with a range
        sensor; in scenes with moving obstacles its controller is stepped every cycle.
    LOCAL : a velocity-space local planner on the static map (``baselines.dwa``); in
        scenes with moving obstacles its controller is stepped every cycle with the
        perception model's observations.
    REPLAY : not a planner: a recorded walk replayed (``baselines.human``, the ``human``
        row of crowd episodes); a sweep runs it only on scenes with a recorded walk.
    """

    GRID = "grid"
    SAMPLING = "sampling"
    REACTIVE = "reactive"
    LOCAL = "local"
    REPLAY = "replay"


@dataclass(frozen=True)
class PlannerSpec:
    """A registered planner.

    name : registry name (used on the command line and in every record).
    factory : ``factory(si, problem, config) -> ob.Planner``, or ``"module:callable"``.
    config : default configuration (a frozen dataclass instance) or None.
    kind : :class:`PlannerKind`, what the harness dispatches on.
    description : one line for ``benchmark list``.
    tags : roles the report's claim rules select planners by (e.g. ``paper``,
        ``hit-and-leave``), never by name.
    simplify : run OMPL's path simplifier on the solution (a separate name, so raw and
        simplified results are both reported).
    deterministic : the same seed gives the same path (False for anytime planners whose
        result depends on how many iterations fit in the time limit).
    dims : state dimensions the planner handles (the harness skips other scenes).
    rotating : the dimensions in which it plans for a rotating robot (SE(2) in 2, SE(3)
        in 3); default: both for SAMPLING planners (they only ask OMPL's checkers),
        none for the others (translation only).  Other rigid-body scenes are "not
        applicable" to it: never run, never counted as a failure.
    meshes : whether it plans among 3D mesh obstacles (SAMPLING: yes; the others take
        the map as convex shapes).
    translating : whether it plans for a translating robot (False: rotating ones only).
    limitation : empty for planners expected to solve every ``basic`` scene; otherwise
        the documented reason some scenes defeat the algorithm.
    expected_failures : the ``basic`` scenes (keys such as ``basic/wall.yaml``) where the
        limitation shows with the default config; the contract tests require an honest,
        explained failure on exactly these and a certified solution on every other.
    source : where it was registered: ``builtin``, ``plugin FILE`` or ``entry point
        NAME``, or ``user`` for a direct call.
    """

    name: str
    factory: Callable[..., Any] | str
    config: Any = None
    kind: PlannerKind = PlannerKind.SAMPLING
    description: str = ""
    tags: frozenset[str] = field(default_factory=frozenset)
    simplify: bool = False
    deterministic: bool = True
    dims: tuple[int, ...] = (2, 3)
    limitation: str = ""
    expected_failures: tuple[str, ...] = ()
    source: str = "user"
    rotating: tuple[int, ...] = ()
    meshes: bool = False
    translating: bool = True

    def not_applicable(self, dim: int, rotates: bool, meshes: bool) -> str:
        """Why the planner does not run on such a scene ('' when it does)."""
        if dim not in self.dims:
            return f"{self.name} does not plan in {dim}D"
        if not rotates and not self.translating:
            return f"{self.name} plans for a rotating robot only"
        if rotates and dim not in self.rotating:
            return (f"{self.name} plans for a translating robot only (no "
                    f"{'SE(2)' if dim == 2 else 'SE(3)'})")
        if meshes and not self.meshes:
            return f"{self.name} does not plan among mesh obstacles"
        return ""

    @property
    def simulated(self) -> bool:
        """Whether a run of this planner is a simulated drive (reactive, local): its wall
        time includes the simulator, so the harness gives it a separate budget."""
        return self.kind in (PlannerKind.REACTIVE, PlannerKind.LOCAL)

    def config_dict(self, config=None) -> dict:
        config = self.config if config is None else config
        if config is None:
            return {}
        return {k: v.value if isinstance(v, enum.Enum) else v
                for k, v in dataclasses.asdict(config).items()}

    def config_hash(self, config=None) -> str:
        """Eight hex digits of the config's canonical JSON (part of every run id)."""
        text = json.dumps(self.config_dict(config), sort_keys=True, default=repr)
        return hashlib.sha256(text.encode()).hexdigest()[:8]

    def resolve_factory(self) -> Callable[..., Any]:
        """The factory callable (imports a ``"module:callable"`` string)."""
        if callable(self.factory):
            return self.factory
        module, _, attr = self.factory.partition(":")
        try:
            obj = importlib.import_module(module)
            for part in attr.split("."):
                obj = getattr(obj, part)
        except (ImportError, AttributeError) as e:
            raise RegistryError(f"planner {self.name!r}: cannot load its factory "
                                f"{self.factory!r}: {e}") from None
        return obj

    def make(self, si, problem=None, config=None):
        """Instantiate the planner for ``si`` (and the task ``problem``, if any)."""
        return self.resolve_factory()(si, problem, config if config is not None else self.config)


_REGISTRY: dict[str, PlannerSpec] = {}
_ALIASES: dict[str, str] = {}  # an old name -> the registered name it now has
_VARIANTS: dict[str, PlannerSpec] = {}  # variants built by get(), not listed by names()
_BUILTIN: set[str] = set()
_state = {"loaded": False, "loading": None}  # loading: the source being loaded, if any


def register(name: str, factory: Callable[..., Any] | str, config: Any = None,
             description: str = "", *, kind: PlannerKind = PlannerKind.SAMPLING,
             tags=(), simplify: bool = False, deterministic: bool = True,
             dims: tuple[int, ...] = (2, 3), limitation: str = "",
             expected_failures: tuple[str, ...] = (), replace: bool = False,
             rotating: tuple[int, ...] | None = None,
             meshes: bool | None = None, translating: bool = True) -> PlannerSpec:
    """Register a planner under ``name``; returns its spec.

    Raises
    ------
    RegistryError
        If the name is malformed, built in, or taken (unless ``replace``), if ``factory``
        is neither callable nor ``"module:callable"``, if ``kind`` is no
        :class:`PlannerKind`, or if the config is not a frozen dataclass instance.
    """
    loading = _state["loading"]
    if loading is None:
        _ensure_loaded()
        loading = "user"
    if not isinstance(name, str) or not _NAME.fullmatch(name):
        raise RegistryError(f"planner name {name!r}: use lower-case letters, digits and "
                            "'+ . _ -' (it goes on the command line)")
    if name in _BUILTIN and loading != "builtin":
        raise RegistryError(f"planner {name!r} is a built-in planner; register yours under "
                            "another name")
    if name in _REGISTRY and not replace:
        raise RegistryError(f"planner {name!r} is already registered (by "
                            f"{_REGISTRY[name].source}); pass replace=True to replace it")
    if not callable(factory) and not (isinstance(factory, str) and ":" in factory):
        raise RegistryError(f"factory of {name!r} must be callable or 'module:callable'")
    if not isinstance(kind, PlannerKind):
        raise RegistryError(f"kind of {name!r} must be a PlannerKind, got {kind!r}")
    if config is not None and not (dataclasses.is_dataclass(config)
                                   and not isinstance(config, type)
                                   and type(config).__dataclass_params__.frozen):
        raise RegistryError(f"config of {name!r} must be a frozen dataclass instance")
    if expected_failures and not limitation:
        raise RegistryError(f"{name!r}: expected_failures need a limitation that explains them")
    sampling = kind is PlannerKind.SAMPLING
    rotating = tuple(dims) if rotating is None and sampling else tuple(rotating or ())
    spec = PlannerSpec(name, factory, config, kind, description, frozenset(tags), simplify,
                       deterministic, tuple(dims), limitation, tuple(sorted(expected_failures)),
                       loading, rotating, sampling if meshes is None else bool(meshes),
                       translating)
    _REGISTRY[name] = spec
    if loading == "builtin":
        _BUILTIN.add(name)
    return spec


def alias(old: str, name: str) -> None:
    """Let ``old`` (a planner's former name) stand for the registered ``name``: stored
    results, ``--planners`` and ``replay`` keep working after a rename."""
    if old in _REGISTRY:
        raise RegistryError(f"alias {old!r}: a planner is registered under that name")
    _ALIASES[old] = name


def canonical(name: str) -> str:
    """The registered name ``name`` stands for (itself unless it is an old name)."""
    _ensure_loaded()
    return _ALIASES.get(name, name)


def unregister(name: str) -> None:
    """Remove a user planner (built-in planners cannot be removed)."""
    if name in _BUILTIN:
        raise RegistryError(f"planner {name!r} is built in and cannot be unregistered")
    _REGISTRY.pop(name, None)


def get(name: str) -> PlannerSpec:
    """The spec registered under ``name``, or of the variant ``name`` names
    (``base[field=value;...]``, :mod:`baselines.variants`).

    Raises
    ------
    UnknownPlannerError
        With a did-you-mean suggestion.
    """
    _ensure_loaded()
    if name in _ALIASES:
        return get(_ALIASES[name])
    if name not in _REGISTRY and "[" in name:  # a variant: built from its name
        from .variants import base_of, variant_spec

        if name not in _VARIANTS:
            _VARIANTS[name] = variant_spec(name, get(base_of(name)))
        return _VARIANTS[name]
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
    _ensure_loaded()
    return list(_REGISTRY)


def specs() -> list[PlannerSpec]:
    _ensure_loaded()
    return list(_REGISTRY.values())


def with_tag(tag: str) -> list[str]:
    """Names of the registered planners that carry ``tag``, in registration order."""
    return [s.name for s in specs() if tag in s.tags]


def is_builtin(name: str) -> bool:
    _ensure_loaded()
    return name in _BUILTIN


# -- loading ----------------------------------------------------------------------------------
def _transaction(source: str, load: Callable[[], Any]) -> Any:
    """Run ``load`` with registrations attributed to ``source``; on failure undo them."""
    before, builtin_before, outer = dict(_REGISTRY), set(_BUILTIN), _state["loading"]
    _state["loading"] = source
    try:
        return load()
    except Exception as e:
        _REGISTRY.clear(), _REGISTRY.update(before)
        _BUILTIN.clear(), _BUILTIN.update(builtin_before)
        if isinstance(e, RegistryError):
            raise
        # a plugin's own error: reported with where it came from
        raise RegistryError(f"{source} failed to load: {type(e).__name__}: {e}") from e
    finally:
        _state["loading"] = outer


def _ensure_loaded() -> None:
    if _state["loaded"] or _state["loading"] is not None:
        return
    module, _, name = BUILTIN_ENTRY.partition(":")
    _transaction("builtin", lambda: getattr(importlib.import_module(module), name)())
    _state["loaded"] = True
    load_entry_points()


def load_entry_points(group: str = ENTRY_POINT_GROUP) -> list[str]:
    """Load every installed package's planners of the entry-point group; returns the
    names they registered."""
    from importlib.metadata import entry_points

    added: list[str] = []
    for ep in sorted(entry_points(group=group), key=lambda e: e.name):
        if any(s.source == f"entry point {ep.name}" for s in _REGISTRY.values()):
            continue

        def load(ep=ep):
            before = set(_REGISTRY)
            obj = ep.load()
            if callable(obj) and not isinstance(obj, type(sys)):
                obj()
            return [n for n in _REGISTRY if n not in before]

        added += _transaction(f"entry point {ep.name}", load)
    return added


def load_plugin_file(path, code: bytes | None = None) -> list[str]:
    """Import a Python file that calls :func:`register`; returns the names it added.

    With ``code``, those bytes are what runs (the file's content as read and hashed by
    the caller: what was checked is what is executed, even if the file changes after).

    Raises
    ------
    RegistryError
        If the file does not exist, fails to import, or registers nothing.
    """
    _ensure_loaded()
    p = Path(path)
    if not p.is_file():
        raise RegistryError(f"--plugin {path}: no such file")
    source = f"plugin {p}"
    resolved = str(p.resolve())
    if any(s.source == source for s in _REGISTRY.values()):
        return [s.name for s in _REGISTRY.values() if s.source == source]

    def load():
        before = set(_REGISTRY)
        module_name = "potplan_plugin_" + hashlib.sha256(resolved.encode()).hexdigest()[:10]
        spec = importlib.util.spec_from_file_location(module_name, resolved)
        if spec is None or spec.loader is None:
            raise RegistryError(f"--plugin {path}: not a Python file")
        module = importlib.util.module_from_spec(spec)
        sys.modules[module_name] = module
        try:
            if code is None:
                spec.loader.exec_module(module)
            else:
                exec(compile(code, resolved, "exec"), module.__dict__)  # noqa: S102
        except BaseException:
            sys.modules.pop(module_name, None)
            raise
        added = [n for n in _REGISTRY if n not in before]
        if not added:
            raise RegistryError(f"--plugin {path}: the file registered no planner (call "
                                "baselines.registry.register in it)")
        return added

    return _transaction(source, load)
