"""Registry entries for the paper's planner (potplan.PotentialAStar).

``potplan`` is the paper's default: convex hulls, 8 directions, A*.  The variants make
the paper's options benchmarkable on their own: the exact Minkowski sum instead of the
hull, the paper's descent motion rule instead of A*, and any-angle smoothing.
"""

from __future__ import annotations

from potplan import PotentialAStar, PotentialAStarConfig

from .registry import register


def _factory(si, scene, config: PotentialAStarConfig):
    geometry = scene.planning_geometry() if scene is not None else None
    return PotentialAStar(si, config, geometry=geometry)


register("potplan", _factory, PotentialAStarConfig(),
         "Gupta & Jaiswal 2013: grown obstacles, convex hulls, scan-line fill, wavefront, A*")
register("potplan-exact", _factory, PotentialAStarConfig(hull="exact"),
         "potplan with the exact Minkowski sum instead of the convex hull")
register("potplan-descent", _factory, PotentialAStarConfig(mode="descent"),
         "potplan moving by the paper's descent rule (lower potential, F_P/F_S repulsion)")
register("potplan+smooth", _factory, PotentialAStarConfig(hull="exact", smooth=True),
         "potplan (exact sum) with certified any-angle shortcutting")
