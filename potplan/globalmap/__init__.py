"""The global map of the paper's planner (Gupta & Jaiswal 2013, Section 6.2.2), step by
step, and our two options of it.

=====  =====================================  =========================================
step   paper                                  module
=====  =====================================  =========================================
1      inputs (6.2.1.1), the grid             :mod:`~potplan.globalmap.pipeline`
                                              (``PlanningGeometry``),
                                              :mod:`~potplan.globalmap.grid`
2      modify obstacles (6.2.2.2)             :mod:`~potplan.globalmap.grown`,
                                              :mod:`~potplan.globalmap.geometry`,
                                              :mod:`~potplan.globalmap.ragged`
3      convex hull (6.2.2.3)                  :mod:`~potplan.globalmap.grown`
4      scan-line fill (6.2.2.4)               :mod:`~potplan.globalmap.scanline`
5      wavefront potentials (6.2.2.1)         :mod:`~potplan.globalmap.potentials`,
                                              :mod:`~potplan.globalmap.field`
6-7    "Procedure Find Path", A* (6.2.2.5)    :mod:`~potplan.globalmap.findpath`,
                                              :mod:`~potplan.globalmap.astar`
=====  =====================================  =========================================

:mod:`~potplan.globalmap.pipeline` runs steps 2-4 (``field_from_geometry``) and says
every deviation from the paper.  Our options, in :mod:`potplan.globalmap.ours`: exact
path-length potentials in place of the move count (the planner's default) and raster
growth of occupancy-grid maps.

Imports: numpy, numba, shapely; within potplan only :mod:`potplan.errors`.  The paper's
step modules import nothing from ``ours``; the two assembly modules that pick an option
by the config (:mod:`~potplan.globalmap.field`: the wave; :mod:`~potplan.globalmap.pipeline`:
raster layers) do.
"""
