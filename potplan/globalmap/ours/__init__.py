"""Our extensions of the paper's global map (6.2.2), not in the paper.

- :mod:`~potplan.globalmap.ours.exact_distance`: exact path-metric potentials (the length
  of the shortest allowed path, Dijkstra with a bucket queue), the planner's default in
  place of the paper's move-count wavefront; A* finds the same path length with both.
- :mod:`~potplan.globalmap.ours.raster_layers`: occupancy-grid maps grown by raster
  operations on the planner's grid (steps 2-4 for a map of cells; no hull).

Imports: the paper's modules of :mod:`potplan.globalmap` (potentials, geometry); the
paper's steps import none of these, only the assembly modules that pick an option by
the config (:mod:`potplan.globalmap.field`, :mod:`potplan.globalmap.pipeline`).
"""
