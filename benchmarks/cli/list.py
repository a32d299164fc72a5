"""``benchmark list``: registered planners and scene sets, one line each."""

from __future__ import annotations

from baselines import registry

from ..scenesets import resolve, scenes_root, set_description, set_names


def add_parser(sub, name: str) -> None:
    sub.add_parser(name, help="list registered planners and scene sets",
                   description="List the registered planners (name, dimensions, description) "
                               "and the scene sets found in the scenes folder (name, scene "
                               "count, what the set tests).")


def run(args) -> int:
    del args
    print("planners:")
    for spec in registry.specs():
        dims = "/".join(f"{d}D" for d in spec.dims)
        print(f"  {spec.name:22s} {dims:6s} {spec.description}")
    root = scenes_root()
    print(f"scene sets ({root}):")
    for name in set_names(root):
        print(f"  {name:10s} {len(resolve(name, root)):4d}  {set_description(name, root)}")
    return 0
