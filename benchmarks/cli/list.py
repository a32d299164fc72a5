"""``benchmark list``: registered planners and scene sets, one line each."""

from __future__ import annotations

from baselines import registry

from ..world.scenesets import resolve, scenes_root, set_description, set_names
from ._common import load_plugins, plugin_argument, read_plugins


def add_parser(sub, name: str) -> None:
    p = sub.add_parser(name, help="list registered planners and scene sets",
                       description="List the registered planners (name, kind, dimensions, "
                                   "description, and where a planner that is not built in "
                                   "came from) and the scene sets found in the scenes folder "
                                   "(name, scene count, what the set tests).")
    plugin_argument(p)


def run(args) -> int:
    load_plugins(read_plugins(args.plugin))
    print("planners:")
    for spec in registry.specs():
        dims = "/".join(f"{d}D" for d in spec.dims)
        origin = "" if spec.source == "builtin" else f"  [{spec.source}]"
        print(f"  {spec.name:22s} {spec.kind.value:9s} {dims:6s} {spec.description}{origin}")
    root = scenes_root()
    print(f"scene sets ({root}):")
    for name in set_names(root):
        print(f"  {name:10s} {len(resolve(name, root)):4d}  {set_description(name, root)}")
    return 0
