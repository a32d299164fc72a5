"""Our extensions of the paper's local map (6.2.3), not in the paper.

- :mod:`~potplan.localmap.ours.predict`: each observed obstacle's velocity and the
  region it may sweep over a horizon.
- :mod:`~potplan.localmap.ours.swept`: the paper's cycle around those swept regions
  (``potplan-swept``).
- :mod:`~potplan.localmap.ours.spacetime_search`: a search over (cell, time step)
  against predicted motion, and :mod:`~potplan.localmap.ours.spacetime`, the local map
  that drives with it (``potplan``, the default).

Imports: the paper's modules (:mod:`potplan.globalmap`, :mod:`potplan.localmap`'s
protocol, subgoals and snapshot); nothing of the paper imports these.
"""
