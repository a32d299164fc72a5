"""The global map of the paper's planner (Gupta & Jaiswal 2013, Section 6.2.2), step by
step, and our two options of it.

| step | the paper | module |
|---|---|---|
| 1 | inputs (6.2.1.1), the grid | :mod:`~.pipeline` (``PlanningGeometry``), :mod:`~.grid` |
| 2 | modify obstacles (6.2.2.2) | :mod:`~.grown`, :mod:`~.geometry`, :mod:`~.ragged` |
| 3 | convex hull (6.2.2.3) | :mod:`~.grown` |
| 4 | scan-line fill (6.2.2.4) | :mod:`~.scanline` |
| 5 | wavefront potentials (6.2.2.1) | :mod:`~.potentials`, :mod:`~.field` |
| 6-7 | "Procedure Find Path", A* (6.2.2.5) | :mod:`~.findpath`, :mod:`~.astar` |

:mod:`~potplan.globalmap.pipeline` runs steps 2-4 (``field_from_geometry``) and says
every deviation from the paper.  Our options, in :mod:`potplan.globalmap.ours`: exact
path-length potentials in place of the move count (the planner's default) and raster
growth of occupancy-grid maps.

Imports: numpy, numba, shapely; nothing of potplan outside this package (the global map
is potplan's bottom layer; :mod:`potplan.localmap` builds on it, never the reverse).  The paper's
step modules import nothing from ``ours``; the two assembly modules that pick an option
by the config (:mod:`~potplan.globalmap.field`: the wave; :mod:`~potplan.globalmap.pipeline`:
raster layers) do.
"""
