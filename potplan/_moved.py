"""The flat module names of potplan 0.1, kept importable for one release.

``import potplan.pipeline`` (or ``from potplan.local import LocalMap``) gives the module
at its new place (the same module object, so classes and their identity are shared)
with a DeprecationWarning naming that place.  :func:`install` puts the finder on
``sys.meta_path`` once; the package does so on import.
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.util
import sys
import warnings

__all__ = ["MOVED", "install"]

#: old module name -> new module name
MOVED = {
    "potplan.pipeline": "potplan.globalmap.pipeline",
    "potplan.grid": "potplan.globalmap.grid",
    "potplan.geometry": "potplan.globalmap.geometry",
    "potplan.ragged": "potplan.globalmap.ragged",
    "potplan.grown": "potplan.globalmap.grown",
    "potplan.scanline": "potplan.globalmap.scanline",
    "potplan.potentials": "potplan.globalmap.potentials",
    "potplan.field": "potplan.globalmap.field",
    "potplan.astar": "potplan.globalmap.astar",
    "potplan.findpath": "potplan.globalmap.findpath",
    "potplan.distance": "potplan.globalmap.ours.exact_distance",
    "potplan.layers": "potplan.globalmap.ours.raster_layers",
    "potplan.local": "potplan.localmap",
    "potplan.motion": "potplan.localmap.protocol",
    "potplan.predict": "potplan.localmap.ours.predict",
    "potplan.spacetime": "potplan.localmap.ours.spacetime_search",
}


class _Alias(importlib.abc.Loader):
    def __init__(self, new: str):
        self.new = new

    def create_module(self, spec):
        module = importlib.import_module(self.new)
        self.spec = module.__spec__  # the import machinery sets the old name's on it
        return module

    def exec_module(self, module):
        module.__spec__ = self.spec  # already executed at its new place: keep its spec


class _MovedFinder(importlib.abc.MetaPathFinder):
    def find_spec(self, fullname, path=None, target=None):
        new = MOVED.get(fullname)
        if new is None:
            return None
        warnings.warn(f"{fullname} moved to {new}; the old name goes in the next release",
                      DeprecationWarning, stacklevel=2)
        module = importlib.import_module(new)
        return importlib.util.spec_from_loader(fullname, _Alias(new),
                                               is_package=hasattr(module, "__path__"))


def install() -> None:
    """Put the finder of the old names on ``sys.meta_path`` (once)."""
    if not any(isinstance(f, _MovedFinder) for f in sys.meta_path):
        sys.meta_path.append(_MovedFinder())
